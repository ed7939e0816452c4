# qs_planning: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_PLANNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_planning ${QS_PLANNING_SOURCES})
target_link_libraries(qs_planning PUBLIC qs_common qs_gait PRIVATE quietstep_warnings)
