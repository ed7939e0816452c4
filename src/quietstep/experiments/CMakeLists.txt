# qs_experiments: scenario files, sweeps, the lock-step run with its metrics, logs and summary;
# see docs/architecture.md.
file(GLOB QS_EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_experiments ${QS_EXPERIMENTS_SOURCES})
target_link_libraries(qs_experiments PUBLIC qs_common qs_control qs_robot qs_sim qs_viz PRIVATE quietstep_warnings)
