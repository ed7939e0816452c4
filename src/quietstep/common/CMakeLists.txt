add_library(qs_common
  so3.cpp
  config_reader.cpp
  settings.cpp
  statistics.cpp
  text_format.cpp
  paths.cpp
  robot_io.cpp
  realtime_loop.cpp
  json.cpp
)
target_include_directories(qs_common PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(qs_common PUBLIC Eigen3::Eigen yaml-cpp Threads::Threads PRIVATE quietstep_warnings)
target_compile_definitions(qs_common PRIVATE QUIETSTEP_SOURCE_DIR="${QUIETSTEP_SOURCE_DIR}")
