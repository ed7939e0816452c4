# The commit of the source tree, refreshed at every build (cmake/build_info.cmake).
set(QS_BUILD_INFO ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(qs_build_info
  COMMAND ${CMAKE_COMMAND} -D SOURCE_DIR=${PROJECT_SOURCE_DIR} -D OUT=${QS_BUILD_INFO} -D VERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${QS_BUILD_INFO}
  COMMENT "" VERBATIM)
add_library(qs_common
  ${QS_BUILD_INFO}
  so3.cpp
  config_reader.cpp
  settings.cpp
  statistics.cpp
  text_format.cpp
  paths.cpp
  robot_io.cpp
  realtime_loop.cpp
  json.cpp
  atomic_file.cpp
)
add_dependencies(qs_common qs_build_info)
target_include_directories(qs_common PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(qs_common PUBLIC Eigen3::Eigen yaml-cpp Threads::Threads PRIVATE quietstep_warnings)
target_compile_definitions(qs_common PRIVATE QUIETSTEP_SOURCE_DIR="${QUIETSTEP_SOURCE_DIR}")
