file(GLOB QS_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(quietstep ${QS_APP_SOURCES})
target_link_libraries(quietstep PRIVATE qs_experiments qs_hardware CLI11::CLI11 quietstep_warnings)
