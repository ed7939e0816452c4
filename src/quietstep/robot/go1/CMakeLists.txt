# qs_go1: the Go1 low-level UDP back-end (sockets only, no MuJoCo); see docs/architecture.md.
file(GLOB QS_GO1_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_go1 ${QS_GO1_SOURCES})
target_link_libraries(qs_go1 PUBLIC qs_common qs_robot_interface Threads::Threads PRIVATE quietstep_warnings)
