# qs_sim: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_sim ${QS_SIM_SOURCES})
target_link_libraries(qs_sim PUBLIC qs_robot qs_go1 qs_model qs_control qs_viz mujoco::mujoco PRIVATE quietstep_warnings)
