# qs_safety: the sensor check, the safety monitor and the command guard; see docs/architecture.md.
file(GLOB QS_SAFETY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_safety ${QS_SAFETY_SOURCES})
target_link_libraries(qs_safety PUBLIC qs_common PRIVATE quietstep_warnings)
