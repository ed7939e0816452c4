#pragma once
// Off-screen rendering of a MuJoCo simulation and MP4 recording ("seeing the robot").
//
// OffscreenRenderer draws an mjModel/mjData with MuJoCo's mjr_* renderer into an RGB buffer
// through a headless EGL context (no display, no GPU: Mesa's llvmpipe). VideoRecorder adds a
// frame clock and pipes the frames into an `ffmpeg` child process that writes an H.264 MP4.
//
// Neither header pulls in MuJoCo or GL: the models are passed as MuJoCo's C structs, which the
// caller has included anyway. All failures (no GL context, ffmpeg missing or failing, an
// unwritable output) are std::runtime_error with one line naming the problem.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

struct mjModel_;
struct mjData_;

namespace quietstep::viz {

// A camera that follows a body (MuJoCo's tracking camera: it keeps its distance and angles
// and translates with the body).
struct CameraOptions {
  std::string track_body = "trunk";  // "" = a free camera looking at `lookat`
  double distance = 1.6;             // m from the body
  // deg about world z; the camera looks along (cos az, sin az) in the xy-plane: 90 = from the
  // robot's right side (walking along +x), 180 = from the front, 135 = front-right.
  double azimuth = 135.0;
  double elevation = -20.0;          // deg, negative = looking down
  double lookat[3] = {0.0, 0.0, 0.3};  // m, used only without a tracked body
};

// Cost/quality of the software renderer. MuJoCo's defaults are 4x multisampling and a
// 4096-pixel shadow map; on llvmpipe multisampling doubles the time per frame, so it is off here.
struct RenderQuality {
  int multisamples = 0;    // MSAA samples of the offscreen buffer (0 = none, MuJoCo's default is 4)
  int shadow_size = 2048;  // shadow map size in pixels (MuJoCo's default is 4096)
  bool shadows = true;
  bool reflections = true; // the floor's reflectance
};

// Image in row-major order, top row first, 3 bytes (R, G, B) per pixel.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;  // width * height * 3

  const std::uint8_t* at(int x, int y) const { return &pixels[3 * (static_cast<size_t>(y) * width + x)]; }
};

// Renders one model headlessly. Owns its EGL context and MuJoCo's mjvScene/mjrContext; the
// context is made current on every render(), so several renderers can take turns in one
// thread. (A GLFW/GLX window current in the same thread must be released first,
// glfwMakeContextCurrent(nullptr): GLVND does not switch between GLX and EGL by itself; this
// is untested.) Not thread-safe: use one renderer from one thread at a time.
class OffscreenRenderer {
 public:
  // Throws std::runtime_error when width/height are out of range, the tracked body does not
  // exist, or no headless GL context can be made.
  OffscreenRenderer(const mjModel_* model, int width, int height, CameraOptions camera = {},
                    RenderQuality quality = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Draws `data` (positions must be current, i.e. after mj_forward/mj_step). `overlay` is
  // drawn in the top-left corner when not empty. `data` is only read (MuJoCo's scene update
  // borrows its scratch stack and restores it).
  const RgbImage& render(const mjData_* data, const std::string& overlay = "");

  const RgbImage& image() const;
  int width() const;
  int height() const;
  // "EGL 1.5 (Mesa Project), OpenGL 4.5 (Core Profile) Mesa 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string glDescription() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct VideoOptions {
  std::string output_path;   // the .mp4 file (its directory must exist)
  int width = 640;           // pixels; even (yuv420p needs it)
  int height = 480;
  double fps = 30.0;         // frames per second of simulation time (the video plays in real time)
  CameraOptions camera;
  RenderQuality quality;
  bool show_time = true;     // "t = 1.23 s" in the top-left corner
  int crf = 23;              // x264 quality, 0 (lossless) .. 51
  std::string ffmpeg = "ffmpeg";  // the encoder program (PATH is searched)
  double ffmpeg_timeout = 60.0;   // s: a write or the final encode taking longer is an error, never a hang
};

// Records a run to MP4. Call addFrame(d) after every simulation (or control) step; the recorder
// decides from d->time whether a frame is due (t0, t0 + 1/fps, ...). If the simulation advances
// by more than one frame period between calls, the last image is repeated so the video keeps
// simulation time. A time that goes backwards (a reset) restarts the frame clock.
class VideoRecorder {
 public:
  // Opens the output (throws if unwritable), makes the GL context, starts ffmpeg.
  VideoRecorder(const mjModel_* model, VideoOptions options);
  // Finishes the file if finish() was not called (errors are then swallowed: call finish()).
  ~VideoRecorder();
  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;

  // Returns true when at least one frame was written for this call. Throws std::runtime_error
  // if ffmpeg has died (with its error output) or does not accept data within the timeout.
  bool addFrame(const mjData_* data);
  // Closes ffmpeg's input and waits for it; throws if it fails or if no frame was recorded
  // (the empty file is then removed). Only the first call does anything.
  void finish();

  int framesWritten() const;
  const RgbImage& lastFrame() const;  // the last rendered image (empty before the first frame)
  const VideoOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Adds the WAV at `wav_path` as the sound of the finished MP4 at options.output_path (ffmpeg: the
// video copied, the sound encoded to AAC, the file replaced when it worked). Throws
// std::runtime_error with ffmpeg's message when it fails or takes longer than options.ffmpeg_timeout.
void addAudioTrack(const VideoOptions& options, const std::string& wav_path);

// Binary PPM (P6): needs no image library. Throws std::runtime_error if the file cannot be written.
void writePpm(const std::string& path, const RgbImage& image);
// Reads a P6 PPM as written by writePpm (for tests and tools). Throws on a malformed file.
RgbImage readPpm(const std::string& path);

}  // namespace quietstep::viz
