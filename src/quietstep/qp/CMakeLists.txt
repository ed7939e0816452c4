# qs_qp: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_QP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_qp ${QS_QP_SOURCES})
target_link_libraries(qs_qp PUBLIC qs_common PRIVATE quietstep_warnings)
