# Google Benchmark programs: bench_<name> from bench/<name>.cpp. Run Release (make bench).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE qs_experiments benchmark::benchmark quietstep_warnings)
endforeach()
