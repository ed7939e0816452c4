# qs_behavior: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_BEHAVIOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_behavior ${QS_BEHAVIOR_SOURCES})
target_link_libraries(qs_behavior PUBLIC qs_common qs_planning PRIVATE quietstep_warnings)
