#include "quietstep/viz/video_recorder.h"

// Headless GL: EGL on Mesa's surfaceless platform, rather than OSMesa. Both render on the CPU
// with llvmpipe here and give byte-identical images (docs/references.md [mujoco]), but
//  - EGL comes from the GL dispatch packages MuJoCo's CMake config already needs (libegl-dev,
//    libgl-dev via GLVND); OSMesa is one more package (libosmesa6-dev) that Mesa has since
//    dropped upstream (removed in Mesa 25), so it has no future on newer Debian releases;
//  - the same EGL code uses a GPU through its render node when one exists, OSMesa never does;
//  - no surface or window is needed: the context is made current with EGL_NO_SURFACE and MuJoCo
//    renders into its own offscreen framebuffer object (mjFB_OFFSCREEN).
// The display is asked for explicitly on the surfaceless platform (EGL_MESA_platform_surfaceless),
// and EGL_PLATFORM=surfaceless is set (if unset) for drivers that only honour the variable: the
// default platform fails without X ("EGL error 0x3001"), and EGL_PLATFORM=device has no device
// without a GPU.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <fcntl.h>
#include <mujoco/mujoco.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace quietstep::viz {

namespace {

std::string eglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "0x%04x", static_cast<unsigned>(e));
      return buf;
    }
  }
}

[[noreturn]] void eglFail(const std::string& what) {
  throw std::runtime_error("video: cannot make a headless GL context: " + what + " failed (" +
                           eglErrorName(eglGetError()) +
                           "); needs Mesa's EGL (libegl-mesa0, libgl1-mesa-dri: scripts/setup-deps.sh)");
}

// eglInitialize/eglTerminate are not reference counted, so one initialisation of the (single)
// surfaceless display is shared by all renderers of the process.
class EglDisplay {
 public:
  static EGLDisplay acquire() {
    std::lock_guard<std::mutex> lock(mutex());
    State& s = state();
    if (s.users == 0) {
      setenv("EGL_PLATFORM", "surfaceless", /*overwrite=*/0);
      EGLDisplay dpy = EGL_NO_DISPLAY;
      const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
      if (client_ext && std::strstr(client_ext, "EGL_MESA_platform_surfaceless"))
        dpy = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (dpy == EGL_NO_DISPLAY) dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY);
      if (dpy == EGL_NO_DISPLAY) eglFail("eglGetDisplay");
      EGLint major = 0, minor = 0;
      if (eglInitialize(dpy, &major, &minor) != EGL_TRUE) eglFail("eglInitialize");
      s.display = dpy;
    }
    ++s.users;
    return s.display;
  }
  static void release() {
    std::lock_guard<std::mutex> lock(mutex());
    State& s = state();
    if (s.users > 0 && --s.users == 0) {
      eglTerminate(s.display);
      s.display = EGL_NO_DISPLAY;
    }
  }

 private:
  struct State {
    EGLDisplay display = EGL_NO_DISPLAY;
    int users = 0;
  };
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static State& state() {
    static State s;
    return s;
  }
};

class EglContext {
 public:
  EglContext() {
    display_ = EglDisplay::acquire();
    try {
      const EGLint attribs[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                                EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8, EGL_COLOR_BUFFER_TYPE, EGL_RGB_BUFFER,
                                EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
      EGLConfig config = nullptr;
      EGLint n = 0;
      if (eglChooseConfig(display_, attribs, &config, 1, &n) != EGL_TRUE) eglFail("eglChooseConfig");
      if (n < 1) throw std::runtime_error("video: cannot make a headless GL context: no EGL config with RGBA8, depth 24, stencil 8 and desktop OpenGL");
      if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) eglFail("eglBindAPI(EGL_OPENGL_API)");
      // No attributes: a compatibility-profile context, which MuJoCo 2.2.2's fixed-function renderer needs.
      context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
      if (context_ == EGL_NO_CONTEXT) eglFail("eglCreateContext");
      makeCurrent();
    } catch (...) {
      if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
      EglDisplay::release();
      throw;
    }
  }
  ~EglContext() {
    if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    EglDisplay::release();
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void makeCurrent() {
    if (eglGetCurrentContext() == context_) return;
    // EGL_API is per thread: a GLFW window elsewhere in the program may have switched it.
    eglBindAPI(EGL_OPENGL_API);
    if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE)
      eglFail("eglMakeCurrent (surfaceless)");
  }

  std::string description() const {
    std::string s = "EGL ";
    if (const char* v = eglQueryString(display_, EGL_VERSION)) s += v;
    // glGetString through EGL, so the library needs no libGL/libOpenGL link of its own.
    using GetString = const unsigned char* (*)(unsigned int);
    auto get = reinterpret_cast<GetString>(eglGetProcAddress("glGetString"));
    if (get) {
      const auto* version = get(0x1F02);   // GL_VERSION
      const auto* renderer = get(0x1F01);  // GL_RENDERER
      if (version) s += std::string(", OpenGL ") + reinterpret_cast<const char*>(version);
      if (renderer) s += std::string(", ") + reinterpret_cast<const char*>(renderer);
    }
    return s;
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

std::string errnoText(int e) { return std::strerror(e); }

// Where `program` would be executed from, or "" (PATH search like execvp).
std::string findProgram(const std::string& program) {
  if (program.find('/') != std::string::npos) return access(program.c_str(), X_OK) == 0 ? program : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
    struct stat st{};
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(candidate.c_str(), X_OK) == 0)
      return candidate;
  }
  return "";
}

std::string formatNumber(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// ffmpeg's arguments that encode raw RGB frames from its stdin into the MP4 of `o`.
std::vector<std::string> encoderArguments(const VideoOptions& o) {
  const std::string size = std::to_string(o.width) + "x" + std::to_string(o.height);
  return {"-hide_banner", "-nostats", "-loglevel", "error", "-y",
          // input: tightly packed RGB frames, top row first (flipped by the renderer)
          "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", size, "-r", formatNumber(o.fps), "-i", "pipe:0",
          // output: H.264 in MP4, playable everywhere
          "-an", "-c:v", "libx264", "-preset", "veryfast", "-crf", std::to_string(o.crf), "-pix_fmt", "yuv420p",
          "-movflags", "+faststart", "-f", "mp4", o.output_path};
}

// An ffmpeg child reading raw RGB frames (or nothing) on its stdin. The pipe is a Unix socket pair so the
// frames can be sent with MSG_NOSIGNAL: a dead ffmpeg gives EPIPE (an exception), never a
// SIGPIPE that would kill the whole program. Its stderr goes to an unlinked temporary file
// that is quoted in error messages.
class FfmpegProcess {
 public:
  // `args`: ffmpeg's arguments after the program name; `output`: the file it writes (for messages).
  FfmpegProcess(const std::string& program, std::vector<std::string> args, const std::string& output, double timeout)
      : output_(output), timeout_(timeout) {
    const std::string exe = findProgram(program);
    if (exe.empty())
      throw std::runtime_error("video: '" + program +
                               "' not found (it encodes the MP4: install the Debian package ffmpeg, scripts/setup-deps.sh)");
    char log_template[] = "/tmp/quietstep-ffmpeg-XXXXXX";
    log_fd_ = mkostemp(log_template, O_CLOEXEC);
    if (log_fd_ < 0) throw std::runtime_error("video: cannot create a temporary file for ffmpeg's messages: " + errnoText(errno));
    unlink(log_template);

    int fds[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
      close(log_fd_);
      throw std::runtime_error("video: socketpair failed: " + errnoText(errno));
    }
    shutdown(fds[0], SHUT_RD);  // we only write; ffmpeg only reads
    shutdown(fds[1], SHUT_WR);

    args.insert(args.begin(), exe);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, log_fd_, 2);
    // The child gets default signal handling for SIGPIPE even if this program ignores it.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t defaults;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGPIPE);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
    const int rc = posix_spawn(&pid_, exe.c_str(), &actions, &attr, argv.data(), environ);
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[1]);
    if (rc != 0) {
      close(fds[0]);
      close(log_fd_);
      pid_ = -1;
      throw std::runtime_error("video: cannot start '" + exe + "': " + errnoText(rc));
    }
    fd_ = fds[0];
  }

  ~FfmpegProcess() {
    if (fd_ >= 0) close(fd_);
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (log_fd_ >= 0) close(log_fd_);
  }
  FfmpegProcess(const FfmpegProcess&) = delete;
  FfmpegProcess& operator=(const FfmpegProcess&) = delete;

  void write(const std::uint8_t* data, size_t size) {
    if (fd_ < 0) throw std::runtime_error("video: write after finish");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_);
    while (size > 0) {
      const ssize_t n = send(fd_, data, size, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) {
        data += n;
        size -= static_cast<size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
          abort();
          throw std::runtime_error("video: ffmpeg accepted no frame data for " + formatNumber(timeout_) + " s (killed); '" +
                                   output_ + "' is incomplete");
        }
        pollfd p{fd_, POLLOUT, 0};
        poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
        continue;
      }
      // EPIPE / ECONNRESET: ffmpeg is gone.
      const int e = errno;
      close(fd_);
      fd_ = -1;
      const int status = waitFor(timeout_);
      throw std::runtime_error("video: ffmpeg stopped while recording '" + output_ + "' (" + describe(status) +
                               (n < 0 ? ", " + errnoText(e) : std::string()) + ")" + messages());
    }
  }

  // Closes the input and waits for the encoder; throws if it failed.
  void finish() {
    if (pid_ <= 0) return;
    if (fd_ >= 0) {
      close(fd_);
      fd_ = -1;
    }
    const int status = waitFor(timeout_);
    if (status == -1) throw std::runtime_error("video: ffmpeg did not finish '" + output_ + "' within " + formatNumber(timeout_) + " s (killed)");
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0))
      throw std::runtime_error("video: ffmpeg failed to write '" + output_ + "' (" + describe(status) + ")" + messages());
  }

 private:
  void abort() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }

  // Waits up to `seconds` for the child; returns its wait status, or -1 after killing it on timeout.
  int waitFor(double seconds) {
    if (pid_ <= 0) return -1;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    int status = 0;
    for (;;) {
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) break;
      if (r < 0 && errno != EINTR) {
        status = -1;
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
        status = -1;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    pid_ = -1;
    return status;
  }

  static std::string describe(int status) {
    if (status == -1) return "timed out";
    if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
    if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
    return "status " + std::to_string(status);
  }

  // ffmpeg's error output (the last few hundred characters), as ": ..." or "".
  std::string messages() const {
    if (log_fd_ < 0) return "";
    const off_t end = lseek(log_fd_, 0, SEEK_END);
    if (end <= 0) return "";
    const off_t start = std::max<off_t>(0, end - 600);
    std::string text(static_cast<size_t>(end - start), '\0');
    const ssize_t n = pread(log_fd_, text.data(), text.size(), start);
    if (n <= 0) return "";
    text.resize(static_cast<size_t>(n));
    std::replace(text.begin(), text.end(), '\n', ' ');
    while (!text.empty() && text.back() == ' ') text.pop_back();
    return ": " + text;
  }

  std::string output_;
  double timeout_;
  pid_t pid_ = -1;
  int fd_ = -1;
  int log_fd_ = -1;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// OffscreenRenderer

struct OffscreenRenderer::Impl {
  const mjModel* model;
  int width;
  int height;
  EglContext egl;  // before the MuJoCo objects: they are freed while it is current
  mjvScene scene;
  mjvCamera camera;
  mjvOption option;
  mjrContext context;
  std::vector<unsigned char> bottom_up;
  RgbImage image;

  Impl(const mjModel* m, int w, int h, const CameraOptions& cam, const RenderQuality& quality)
      : model(m), width(w), height(h) {
    mjv_defaultScene(&scene);
    mjv_defaultCamera(&camera);
    mjv_defaultOption(&option);
    mjr_defaultContext(&context);
    if (cam.track_body.empty()) {
      camera.type = mjCAMERA_FREE;
      for (int i = 0; i < 3; ++i) camera.lookat[i] = cam.lookat[i];
    } else {
      camera.type = mjCAMERA_TRACKING;
      camera.trackbodyid = mj_name2id(m, mjOBJ_BODY, cam.track_body.c_str());
      // Checked in the OffscreenRenderer constructor, before the GL context is made.
    }
    camera.distance = cam.distance;
    camera.azimuth = cam.azimuth;
    camera.elevation = cam.elevation;

    // MuJoCo sizes its offscreen framebuffer from the model's <visual><global offwidth offheight>;
    // a copy of the model with a large enough size is used for the context only.
    mjModel* sized = mj_copyModel(nullptr, m);
    if (!sized) throw std::runtime_error("video: mj_copyModel failed");
    sized->vis.global.offwidth = std::max(sized->vis.global.offwidth, w);
    sized->vis.global.offheight = std::max(sized->vis.global.offheight, h);
    sized->vis.quality.offsamples = quality.multisamples;
    sized->vis.quality.shadowsize = quality.shadow_size;
    mjv_makeScene(m, &scene, 2000);
    scene.flags[mjRND_SHADOW] = quality.shadows ? 1 : 0;
    scene.flags[mjRND_REFLECTION] = quality.reflections ? 1 : 0;
    mjr_makeContext(sized, &context, h > 600 ? mjFONTSCALE_150 : mjFONTSCALE_100);
    mj_deleteModel(sized);
    mjr_setBuffer(mjFB_OFFSCREEN, &context);
    if (context.currentBuffer != mjFB_OFFSCREEN || context.offWidth < w || context.offHeight < h) {
      mjr_freeContext(&context);
      mjv_freeScene(&scene);
      throw std::runtime_error("video: MuJoCo could not make a " + std::to_string(w) + "x" + std::to_string(h) +
                               " offscreen framebuffer");
    }
    bottom_up.resize(static_cast<size_t>(w) * h * 3);
    image.width = w;
    image.height = h;
    image.pixels.assign(bottom_up.size(), 0);
  }

  ~Impl() {
    egl.makeCurrent();
    mjr_freeContext(&context);
    mjv_freeScene(&scene);
  }

  const RgbImage& render(const mjData* d, const std::string& overlay) {
    egl.makeCurrent();
    mjr_setBuffer(mjFB_OFFSCREEN, &context);
    const mjrRect viewport{0, 0, width, height};
    // MuJoCo's tracking camera moves its lookat 20 % of the way to the body's subtree COM per
    // update (smoothing that depends on the frame rate and lags at the first frame); starting
    // each update at the COM makes every frame centred on it.
    if (camera.type == mjCAMERA_TRACKING)
      for (int i = 0; i < 3; ++i) camera.lookat[i] = d->subtree_com[3 * camera.trackbodyid + i];
    // mjv_updateScene takes a non-const mjData: it borrows (and restores) the data's scratch stack.
    mjv_updateScene(model, const_cast<mjData*>(d), &option, nullptr, &camera, mjCAT_ALL, &scene);
    mjr_render(viewport, &scene, &context);
    if (!overlay.empty()) mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, overlay.c_str(), nullptr, &context);
    mjr_readPixels(bottom_up.data(), nullptr, viewport, &context);
    // OpenGL returns the bottom row first; images and ffmpeg's rawvideo want the top row first.
    const size_t row = static_cast<size_t>(width) * 3;
    for (int y = 0; y < height; ++y)
      std::memcpy(&image.pixels[static_cast<size_t>(y) * row], &bottom_up[static_cast<size_t>(height - 1 - y) * row], row);
    return image;
  }
};

OffscreenRenderer::OffscreenRenderer(const mjModel_* model, int width, int height, CameraOptions camera,
                                     RenderQuality quality) {
  if (!model) throw std::runtime_error("video: no model");
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw std::runtime_error("video: image size " + std::to_string(width) + "x" + std::to_string(height) +
                             " out of range (16..8192 pixels)");
  if (!camera.track_body.empty() && mj_name2id(model, mjOBJ_BODY, camera.track_body.c_str()) < 0)
    throw std::runtime_error("video: camera body '" + camera.track_body + "' not found in the model");
  if (!(std::isfinite(camera.distance) && camera.distance > 0.0))
    throw std::runtime_error("video: camera distance must be > 0 m");
  if (quality.multisamples < 0 || quality.multisamples > 16) throw std::runtime_error("video: multisamples must be in [0, 16]");
  if (quality.shadow_size < 64 || quality.shadow_size > 8192) throw std::runtime_error("video: shadow_size must be in [64, 8192]");
  impl_ = std::make_unique<Impl>(model, width, height, camera, quality);
}

OffscreenRenderer::~OffscreenRenderer() = default;

const RgbImage& OffscreenRenderer::render(const mjData_* data, const std::string& overlay) {
  if (!data) throw std::runtime_error("video: no data to render");
  return impl_->render(data, overlay);
}
const RgbImage& OffscreenRenderer::image() const { return impl_->image; }
int OffscreenRenderer::width() const { return impl_->width; }
int OffscreenRenderer::height() const { return impl_->height; }
std::string OffscreenRenderer::glDescription() const {
  impl_->egl.makeCurrent();
  return impl_->egl.description();
}

// ---------------------------------------------------------------------------------------------
// VideoRecorder

namespace {

void validate(const VideoOptions& o) {
  if (o.output_path.empty()) throw std::runtime_error("video: no output path");
  if (o.width % 2 != 0 || o.height % 2 != 0)
    throw std::runtime_error("video: width and height must be even for MP4 (yuv420p), not " + std::to_string(o.width) +
                             "x" + std::to_string(o.height));
  if (!(std::isfinite(o.fps) && o.fps > 0.0 && o.fps <= 240.0)) throw std::runtime_error("video: fps must be in (0, 240]");
  if (o.crf < 0 || o.crf > 51) throw std::runtime_error("video: crf must be in [0, 51]");
  if (!(o.ffmpeg_timeout > 0.0)) throw std::runtime_error("video: ffmpeg timeout must be > 0 s");
}

// Creates (truncates) the output now, so an unwritable path is reported before any work.
void checkWritable(const std::string& path) {
  struct stat st{};
  if (stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw std::runtime_error("video: cannot write '" + path + "': it is a directory");
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("video: cannot write '" + path + "': " + errnoText(errno));
  close(fd);
}

}  // namespace

struct VideoRecorder::Impl {
  VideoOptions options;
  OffscreenRenderer renderer;
  FfmpegProcess ffmpeg;
  bool clock_started = false;
  double t0 = 0.0;          // simulation time of frame 0 of the current clock
  double last_time = 0.0;
  long clock_frames = 0;    // frames written since t0
  int frames = 0;           // frames written in total
  bool finished = false;

  Impl(const mjModel* m, VideoOptions o)
      : options(std::move(o)),
        renderer(m, options.width, options.height, options.camera, options.quality),
        ffmpeg(options.ffmpeg, encoderArguments(options), options.output_path, options.ffmpeg_timeout) {}
};

VideoRecorder::VideoRecorder(const mjModel_* model, VideoOptions options) {
  validate(options);
  const std::string path = options.output_path;
  if (findProgram(options.ffmpeg).empty())  // before the (slower) GL context is made
    throw std::runtime_error("video: '" + options.ffmpeg +
                             "' not found (it encodes the MP4: install the Debian package ffmpeg, scripts/setup-deps.sh)");
  checkWritable(path);
  try {
    impl_ = std::make_unique<Impl>(model, std::move(options));
  } catch (...) {
    // Leave no empty file behind when the recorder could not start.
    std::remove(path.c_str());
    throw;
  }
}

VideoRecorder::~VideoRecorder() {
  if (impl_ && !impl_->finished) {
    try {
      finish();
    } catch (...) {
      // A destructor must not throw; call finish() to see the error.
    }
  }
}

bool VideoRecorder::addFrame(const mjData_* data) {
  Impl& s = *impl_;
  if (s.finished) throw std::runtime_error("video: addFrame after finish");
  if (!data) throw std::runtime_error("video: no data to record");
  const double t = data->time;
  if (!std::isfinite(t)) throw std::runtime_error("video: simulation time is not finite");
  if (!s.clock_started || t < s.last_time) {  // first frame, or the simulation was reset
    s.clock_started = true;
    s.t0 = t;
    s.clock_frames = 0;
  }
  s.last_time = t;
  // Frames 0..k are due by time t when t0 + k/fps <= t (with a tolerance for rounding).
  const long due = static_cast<long>(std::floor((t - s.t0) * s.options.fps + 1e-6)) + 1;
  if (due <= s.clock_frames) return false;
  char overlay[64] = "";
  if (s.options.show_time) std::snprintf(overlay, sizeof overlay, "t = %.2f s", t);
  const RgbImage& image = s.renderer.render(data, overlay);
  for (long k = s.clock_frames; k < due; ++k) {
    s.ffmpeg.write(image.pixels.data(), image.pixels.size());
    ++s.frames;
  }
  s.clock_frames = due;
  return true;
}

void VideoRecorder::finish() {
  Impl& s = *impl_;
  if (s.finished) return;
  s.finished = true;
  s.ffmpeg.finish();
  if (s.frames == 0) {
    // ffmpeg "succeeds" without input but leaves no playable file.
    std::remove(s.options.output_path.c_str());
    throw std::runtime_error("video: no frame was recorded (addFrame was never called); '" + s.options.output_path +
                             "' was not written");
  }
}

int VideoRecorder::framesWritten() const { return impl_->frames; }
const RgbImage& VideoRecorder::lastFrame() const {
  static const RgbImage empty;
  return impl_->frames > 0 ? impl_->renderer.image() : empty;
}
const VideoOptions& VideoRecorder::options() const { return impl_->options; }

// ---------------------------------------------------------------------------------------------
// PPM

void addAudioTrack(const VideoOptions& options, const std::string& wav_path) {
  const std::string& video = options.output_path;
  const std::string muxed = video + ".audio.mp4";
  // The video stream copied as it is, the WAV encoded to AAC; as long as the shorter of the two.
  FfmpegProcess mux(options.ffmpeg,
                    {"-hide_banner", "-nostats", "-loglevel", "error", "-y", "-i", video, "-i", wav_path, "-map",
                     "0:v:0", "-map", "1:a:0", "-c:v", "copy", "-c:a", "aac", "-b:a", "96k", "-shortest", "-movflags",
                     "+faststart", "-f", "mp4", muxed},
                    muxed, options.ffmpeg_timeout);
  try {
    mux.finish();
  } catch (...) {
    std::remove(muxed.c_str());
    throw;
  }
  if (std::rename(muxed.c_str(), video.c_str()) != 0) {
    std::remove(muxed.c_str());
    throw std::runtime_error("video: cannot replace '" + video + "' with its version with sound");
  }
}

void writePpm(const std::string& path, const RgbImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<size_t>(image.width) * image.height * 3)
    throw std::runtime_error("ppm: image has no pixels or the wrong size");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("ppm: cannot write '" + path + "'");
  out << "P6\n" << image.width << " " << image.height << "\n255\n";
  out.write(reinterpret_cast<const char*>(image.pixels.data()), static_cast<std::streamsize>(image.pixels.size()));
  if (!out) throw std::runtime_error("ppm: error writing '" + path + "'");
}

RgbImage readPpm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("ppm: cannot read '" + path + "'");
  std::string magic;
  int maxval = 0;
  RgbImage image;
  in >> magic >> image.width >> image.height >> maxval;
  if (!in || magic != "P6" || image.width <= 0 || image.height <= 0 || maxval != 255)
    throw std::runtime_error("ppm: '" + path + "' is not an 8-bit P6 file");
  in.get();  // the single whitespace after maxval
  image.pixels.resize(static_cast<size_t>(image.width) * image.height * 3);
  in.read(reinterpret_cast<char*>(image.pixels.data()), static_cast<std::streamsize>(image.pixels.size()));
  if (!in) throw std::runtime_error("ppm: '" + path + "' is truncated");
  return image;
}

}  // namespace quietstep::viz
