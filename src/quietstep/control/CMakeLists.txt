# qs_control: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_control ${QS_CONTROL_SOURCES})
target_link_libraries(qs_control
  PUBLIC qs_common qs_model qs_gait qs_planning qs_estimation qs_safety qs_mpc qs_wbc qs_behavior qs_perception
  PRIVATE quietstep_warnings)
