# qs_sim: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_sim ${QS_SIM_SOURCES})
target_link_libraries(qs_sim
  PUBLIC qs_common qs_behavior qs_control qs_go1 qs_perception qs_planning qs_robot qs_viz
  PRIVATE quietstep_warnings)
