# qs_wbc: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_WBC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_wbc ${QS_WBC_SOURCES})
target_link_libraries(qs_wbc PUBLIC qs_common qs_qp qs_model PRIVATE quietstep_warnings)
