# qs_perception: simulated depth camera, elevation map, terrain queries; see docs/architecture.md.
file(GLOB QS_PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_perception ${QS_PERCEPTION_SOURCES})
target_link_libraries(qs_perception PUBLIC qs_common Threads::Threads PRIVATE mujoco::mujoco quietstep_warnings)
