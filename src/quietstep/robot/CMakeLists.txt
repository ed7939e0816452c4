# qs_robot: see docs/architecture.md. Sources are every .cpp in this folder.
# RobotInterface alone (robot_interface.h, header only): what the Go1 back-end shares with the
# simulator without MuJoCo.
add_library(qs_robot_interface INTERFACE)
target_link_libraries(qs_robot_interface INTERFACE qs_common)
file(GLOB QS_ROBOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_robot ${QS_ROBOT_SOURCES})
target_link_libraries(qs_robot PUBLIC qs_common qs_robot_interface mujoco::mujoco PRIVATE quietstep_warnings)
