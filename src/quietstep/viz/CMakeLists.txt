# qs_viz: see docs/architecture.md. Sources are every .cpp in this folder.
# Off-screen rendering (EGL, surfaceless) and MP4 recording through an ffmpeg child process;
# the live viewer window (GLFW). The public headers include neither MuJoCo nor GL.
file(GLOB QS_VIZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qs_viz ${QS_VIZ_SOURCES})
target_link_libraries(qs_viz PUBLIC qs_common PRIVATE mujoco::mujoco OpenGL::EGL glfw quietstep_warnings)
