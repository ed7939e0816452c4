# qs_mpc: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_MPC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_mpc ${QS_MPC_SOURCES})
target_link_libraries(qs_mpc PUBLIC qs_common qs_qp qs_gait PRIVATE quietstep_warnings)
