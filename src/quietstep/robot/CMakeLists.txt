# qs_robot: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_ROBOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_robot ${QS_ROBOT_SOURCES})
target_link_libraries(qs_robot PUBLIC qs_common mujoco::mujoco PRIVATE quietstep_warnings)
