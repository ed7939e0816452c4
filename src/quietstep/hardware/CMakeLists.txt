# qs_hardware: `quietstep robot`'s 500 Hz loop on a Go1, its operator input, tick log and report;
# see docs/architecture.md.
file(GLOB QS_HARDWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_hardware ${QS_HARDWARE_SOURCES})
target_link_libraries(qs_hardware PUBLIC qs_control qs_go1 PRIVATE quietstep_warnings)
