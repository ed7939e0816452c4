# qs_gait: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_GAIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_gait ${QS_GAIT_SOURCES})
target_link_libraries(qs_gait PUBLIC qs_common PRIVATE quietstep_warnings)
