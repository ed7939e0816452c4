# qs_model: see docs/architecture.md. Sources are every .cpp in this folder.
file(GLOB QS_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_model ${QS_MODEL_SOURCES})
target_link_libraries(qs_model PUBLIC qs_common mujoco::mujoco PRIVATE quietstep_warnings)
