# qs_estimation: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_ESTIMATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_estimation ${QS_ESTIMATION_SOURCES})
target_link_libraries(qs_estimation PUBLIC qs_common qs_model PRIVATE quietstep_warnings)
