// Headless rendering of the Go1 on the flat scene (EGL surfaceless, llvmpipe), MP4 recording
// through ffmpeg, the error paths, and the live viewer's keys and "no display" error.
// Small images and few frames: this runs on a 2-core CI machine with no display and no GPU.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "quietstep/viz/live_viewer.h"
#include "quietstep/viz/video_recorder.h"
#include "support/test_paths.h"

namespace quietstep::viz {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

class Go1Scene : public ::testing::Test {
 protected:
  void SetUp() override {
    char error[1000] = "";
    model_.reset(mj_loadXML(test::flatScene().c_str(), nullptr, error, sizeof error));
    ASSERT_TRUE(model_) << error;
    data_.reset(mj_makeData(model_.get()));
    mj_forward(model_.get(), data_.get());
    dir_ = fs::temp_directory_path() / ("quietstep-viz-test-" + std::to_string(getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Moves the robot's free joint (the first joint) horizontally.
  void placeRobot(double x, double y) {
    data_->qpos[0] = x;
    data_->qpos[1] = y;
    mj_forward(model_.get(), data_.get());
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
  fs::path dir_;
};

double variance(const RgbImage& image) {
  double sum = 0.0, sum2 = 0.0;
  for (unsigned char v : image.pixels) {
    sum += v;
    sum2 += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(image.pixels.size());
  return sum2 / n - (sum / n) * (sum / n);
}

// Fraction of pixels whose colour differs by more than `tol` in some channel.
double differingFraction(const RgbImage& a, const RgbImage& b, int tol = 24) {
  size_t differ = 0;
  for (size_t i = 0; i + 2 < a.pixels.size(); i += 3)
    for (int c = 0; c < 3; ++c)
      if (std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c])) > tol) {
        ++differ;
        break;
      }
  return static_cast<double>(differ) / (a.pixels.size() / 3);
}

// Free camera looking at the world origin, where the robot starts.
CameraOptions fixedCamera() {
  CameraOptions c;
  c.track_body = "";
  c.lookat[0] = 0.0;
  c.lookat[1] = 0.0;
  c.lookat[2] = 0.25;
  c.distance = 1.2;
  return c;
}

std::string run(const std::string& command) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (!p) return out;
  char buf[256];
  while (fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

bool haveProgram(const std::string& name) { return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0; }

TEST_F(Go1Scene, RendersTheRobotHeadlessly) {
  OffscreenRenderer renderer(model_.get(), 160, 120, fixedCamera());
  EXPECT_THAT(renderer.glDescription(), HasSubstr("OpenGL"));
  const RgbImage with_robot = renderer.render(data_.get());
  ASSERT_EQ(with_robot.width, 160);
  ASSERT_EQ(with_robot.height, 120);
  ASSERT_EQ(with_robot.pixels.size(), 160u * 120u * 3u);
  EXPECT_GT(variance(with_robot), 100.0) << "blank image";

  placeRobot(50.0, 0.0);  // out of the fixed camera's view: only the floor remains
  const RgbImage floor_only = renderer.render(data_.get());
  const double robot_fraction = differingFraction(with_robot, floor_only);
  EXPECT_GT(robot_fraction, 0.05) << "the robot should cover part of the image";
  EXPECT_LT(robot_fraction, 0.9);
  // The robot stands in the middle of the view.
  const uint8_t* a = with_robot.at(80, 60);
  const uint8_t* b = floor_only.at(80, 60);
  EXPECT_GT(std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]), 30);

  // Rows are top row first: the camera looks down from above the floor, so the bottom row
  // is floor (lit, not black) and the top row is the black background above the horizon.
  auto brightness = [&](int y) {
    int sum = 0;
    for (int x = 0; x < 160; ++x) sum += floor_only.at(x, y)[0] + floor_only.at(x, y)[1] + floor_only.at(x, y)[2];
    return sum / 160;
  };
  EXPECT_LT(brightness(0), 20);
  EXPECT_GT(brightness(119), 150);

  writePpm(path("frame.ppm"), with_robot);
  const RgbImage back = readPpm(path("frame.ppm"));
  EXPECT_EQ(back.width, 160);
  EXPECT_EQ(back.height, 120);
  EXPECT_EQ(back.pixels, with_robot.pixels);
}

TEST_F(Go1Scene, TrackingCameraFollowsTheTrunk) {
  OffscreenRenderer fixed(model_.get(), 160, 120, fixedCamera());
  CameraOptions tracking = fixedCamera();
  tracking.track_body = "trunk";
  OffscreenRenderer follow(model_.get(), 160, 120, tracking);
  const RgbImage at_origin = follow.render(data_.get());
  placeRobot(5.0, -3.0);
  const RgbImage moved = follow.render(data_.get());
  const RgbImage floor_only = fixed.render(data_.get());
  // The robot is still in the middle of the tracking camera's view after moving 5.8 m...
  EXPECT_LT(differingFraction(at_origin, moved), 0.1);
  // ...and gone from the fixed camera's.
  EXPECT_GT(differingFraction(moved, floor_only), 0.05);
}

// A small, quick video: 160 x 120 at 25 fps.
VideoOptions smallVideo(const std::string& output_path) {
  VideoOptions o;
  o.output_path = output_path;
  o.width = 160;
  o.height = 120;
  o.fps = 25.0;
  return o;
}

TEST_F(Go1Scene, RecordsAnMp4WithOneFramePerPeriod) {
  const VideoOptions o = smallVideo(path("run.mp4"));
  VideoRecorder recorder(model_.get(), o);
  int rendered = 0;
  // Frames are due at 0, 0.04, ..., 0.16 s: five in [0, 0.17).
  while (data_->time < 0.17) {
    if (recorder.addFrame(data_.get())) ++rendered;
    mj_step(model_.get(), data_.get());
  }
  EXPECT_EQ(rendered, 5);
  EXPECT_EQ(recorder.framesWritten(), 5);
  EXPECT_GT(variance(recorder.lastFrame()), 100.0);
  recorder.finish();
  recorder.finish();  // idempotent

  ASSERT_TRUE(fs::exists(o.output_path));
  EXPECT_GT(fs::file_size(o.output_path), 500u);
  std::ifstream in(o.output_path, std::ios::binary);
  char header[12] = {};
  in.read(header, sizeof header);
  EXPECT_EQ(std::string(header + 4, 4), "ftyp") << "not an ISO media (MP4) file";

  if (!haveProgram("ffprobe")) GTEST_SKIP() << "ffprobe not installed: frame count not checked";
  const std::string probe = run("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                                "stream=codec_name,width,height,nb_read_frames -of default=noprint_wrappers=1 '" +
                                o.output_path + "'");
  std::map<std::string, std::string> fields;
  std::istringstream lines(probe);
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    if (eq != std::string::npos) fields[line.substr(0, eq)] = line.substr(eq + 1);
  }
  EXPECT_EQ(fields["codec_name"], "h264") << probe;
  EXPECT_EQ(fields["width"], "160");
  EXPECT_EQ(fields["height"], "120");
  EXPECT_EQ(fields["nb_read_frames"], "5");
  const std::string format = run("ffprobe -v error -show_entries format=format_name -of csv=p=0 '" + o.output_path + "'");
  EXPECT_THAT(format, HasSubstr("mp4"));
}

// A 16-bit mono WAV of a 440 Hz tone, written here (the viz library does not write sound).
void writeToneWav(const std::string& path, double seconds, int rate) {
  std::ofstream out(path, std::ios::binary);
  const auto put = [&](std::uint32_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out.put(static_cast<char>((v >> (8 * i)) & 0xFF));
  };
  const std::uint32_t n = static_cast<std::uint32_t>(seconds * rate);
  out.write("RIFF", 4);
  put(36 + 2 * n, 4);
  out.write("WAVEfmt ", 8);
  put(16, 4);
  put(1, 2);
  put(1, 2);
  put(static_cast<std::uint32_t>(rate), 4);
  put(static_cast<std::uint32_t>(2 * rate), 4);
  put(2, 2);
  put(16, 2);
  out.write("data", 4);
  put(2 * n, 4);
  for (std::uint32_t i = 0; i < n; ++i)
    put(static_cast<std::uint16_t>(static_cast<std::int16_t>(8000.0 * std::sin(2.0 * 3.14159265358979 * 440.0 * i / rate))),
        2);
}

TEST_F(Go1Scene, AnAudioTrackIsAddedToTheFinishedVideo) {
  const VideoOptions o = smallVideo(path("sound.mp4"));
  {
    VideoRecorder recorder(model_.get(), o);
    while (data_->time < 1.0) {
      recorder.addFrame(data_.get());
      mj_step(model_.get(), data_.get());
    }
    recorder.finish();
  }
  const std::string wav = path("sound.wav");
  writeToneWav(wav, 1.0, 16000);
  addAudioTrack(o, wav);
  EXPECT_FALSE(fs::exists(o.output_path + ".audio.mp4"));
  if (!haveProgram("ffprobe")) GTEST_SKIP() << "ffprobe not installed: streams not checked";
  const std::string streams =
      run("ffprobe -v error -show_entries stream=codec_type,codec_name -of csv=p=0 '" + o.output_path + "'");
  EXPECT_THAT(streams, HasSubstr("h264,video"));
  EXPECT_THAT(streams, HasSubstr("aac,audio"));
  // A sound file that is not there: ffmpeg's failure is the error, the video stays as it was.
  const auto size = fs::file_size(o.output_path);
  EXPECT_THROW(addAudioTrack(o, path("missing.wav")), std::runtime_error);
  EXPECT_EQ(fs::file_size(o.output_path), size);
}

TEST_F(Go1Scene, FrameClockRepeatsFramesOverGapsAndRestartsOnReset) {
  VideoOptions o;
  o.output_path = path("clock.mp4");
  o.width = 32;
  o.height = 32;
  o.fps = 10.0;
  o.show_time = false;
  VideoRecorder recorder(model_.get(), o);
  data_->time = 1.0;
  EXPECT_TRUE(recorder.addFrame(data_.get()));   // frame 0 of the clock, t0 = 1.0
  EXPECT_FALSE(recorder.addFrame(data_.get()));  // same time: nothing due
  data_->time = 1.05;
  EXPECT_FALSE(recorder.addFrame(data_.get()));
  data_->time = 1.1;
  EXPECT_TRUE(recorder.addFrame(data_.get()));   // frame 1 (1.1 is not exactly 1 + 1/10 in binary)
  EXPECT_EQ(recorder.framesWritten(), 2);
  data_->time = 1.35;
  EXPECT_TRUE(recorder.addFrame(data_.get()));   // frames 2 and 3 (1.2, 1.3): the image is repeated
  EXPECT_EQ(recorder.framesWritten(), 4);
  data_->time = 0.0;                              // reset: a new clock
  EXPECT_TRUE(recorder.addFrame(data_.get()));
  EXPECT_EQ(recorder.framesWritten(), 5);
  recorder.finish();
  EXPECT_THROW(recorder.addFrame(data_.get()), std::runtime_error);
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST_F(Go1Scene, UnwritableOutputIsAClearError) {
  VideoOptions o;
  o.width = 32;
  o.height = 32;
  o.output_path = path("no-such-dir/run.mp4");
  EXPECT_THAT(errorOf([&] { VideoRecorder r(model_.get(), o); }),
              AllOf(HasSubstr("cannot write"), HasSubstr("no-such-dir/run.mp4"), HasSubstr("No such file")));
  o.output_path = dir_.string();
  EXPECT_THAT(errorOf([&] { VideoRecorder r(model_.get(), o); }), HasSubstr("is a directory"));
  o.output_path = "";
  EXPECT_THAT(errorOf([&] { VideoRecorder r(model_.get(), o); }), HasSubstr("no output path"));
}

TEST_F(Go1Scene, BadOptionsAreClearErrors) {
  VideoOptions o;
  o.output_path = path("bad.mp4");
  o.width = 33;
  o.height = 32;
  EXPECT_THAT(errorOf([&] { VideoRecorder r(model_.get(), o); }), HasSubstr("must be even"));
  o.width = 32;
  o.fps = 0.0;
  EXPECT_THAT(errorOf([&] { VideoRecorder r(model_.get(), o); }), HasSubstr("fps"));
  o.fps = 30.0;
  o.camera.track_body = "no_such_body";
  EXPECT_THAT(errorOf([&] { VideoRecorder r(model_.get(), o); }), HasSubstr("'no_such_body' not found"));
  EXPECT_FALSE(fs::exists(o.output_path)) << "a recorder that did not start leaves no file";
}

TEST_F(Go1Scene, NoFrameIsAnErrorAndLeavesNoFile) {
  VideoOptions o;
  o.output_path = path("empty.mp4");
  o.width = 32;
  o.height = 32;
  VideoRecorder recorder(model_.get(), o);
  EXPECT_THAT(errorOf([&] { recorder.finish(); }), HasSubstr("no frame was recorded"));
  EXPECT_FALSE(fs::exists(o.output_path));
}

TEST_F(Go1Scene, MissingFfmpegIsAClearError) {
  VideoOptions o;
  o.output_path = path("missing.mp4");
  o.width = 32;
  o.height = 32;
  o.ffmpeg = "quietstep-no-such-ffmpeg";
  EXPECT_THAT(errorOf([&] { VideoRecorder r(model_.get(), o); }),
              AllOf(HasSubstr("'quietstep-no-such-ffmpeg' not found"), HasSubstr("ffmpeg")));
  EXPECT_FALSE(fs::exists(o.output_path));
}

// An encoder that exits at once: the next frame meets a closed pipe. This must be an exception,
// not a SIGPIPE that kills the test program.
TEST_F(Go1Scene, DeadEncoderIsAnErrorNotASignal) {
  const std::string fake = path("dying-ffmpeg");
  {
    std::ofstream script(fake);
    script << "#!/bin/sh\necho 'fake encoder: giving up' >&2\nexit 3\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  VideoOptions o;
  o.output_path = path("dead.mp4");
  o.width = 160;
  o.height = 120;
  o.fps = 100.0;
  o.ffmpeg = fake;
  VideoRecorder recorder(model_.get(), o);
  usleep(300000);  // let it exit
  const std::string error = errorOf([&] {
    for (int k = 0; k < 20; ++k) {
      data_->time = 0.01 * k;
      recorder.addFrame(data_.get());
    }
    recorder.finish();
  });
  EXPECT_THAT(error, AllOf(HasSubstr("ffmpeg"), HasSubstr("exit status 3"), HasSubstr("fake encoder: giving up")));
}

// An encoder that never reads: the recorder gives up after its timeout instead of hanging.
TEST_F(Go1Scene, StuckEncoderTimesOut) {
  const std::string fake = path("stuck-ffmpeg");
  {
    std::ofstream script(fake);
    script << "#!/bin/sh\nexec sleep 30\n";
  }
  fs::permissions(fake, fs::perms::owner_all);
  VideoOptions o;
  o.output_path = path("stuck.mp4");
  o.width = 160;
  o.height = 120;
  o.fps = 100.0;
  o.ffmpeg = fake;
  o.ffmpeg_timeout = 0.3;
  VideoRecorder recorder(model_.get(), o);
  const auto start = std::chrono::steady_clock::now();
  const std::string error = errorOf([&] {
    for (int k = 0; k < 200; ++k) {  // 11.5 MB: more than any socket buffer
      data_->time = 0.01 * k;
      recorder.addFrame(data_.get());
    }
    recorder.finish();
  });
  EXPECT_THAT(error, HasSubstr("accepted no frame data"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
}

TEST(LiveViewer, WithoutADisplayFailsWithAClearError) {
  const char* saved = std::getenv("DISPLAY");
  const std::string display = saved ? saved : "";
  unsetenv("DISPLAY");
  const std::string expected =
      "quietstep view needs a display (DISPLAY is not set); use quietstep run --video out.mp4 for headless recording";
  EXPECT_EQ(errorOf([] { LiveViewer::requireDisplay(); }), expected);
  // The constructor checks before touching the model or GLFW.
  EXPECT_EQ(errorOf([] { LiveViewer viewer(nullptr, nullptr); }), expected);
  if (saved) setenv("DISPLAY", display.c_str(), 1);
}

// DISPLAY names a server that does not exist: GLFW's error, not a crash or a hang.
TEST_F(Go1Scene, LiveViewerWithAnUnreachableDisplayFailsWithAClearError) {
  const char* saved = std::getenv("DISPLAY");
  const std::string display = saved ? saved : "";
  setenv("DISPLAY", ":987", 1);
  EXPECT_THAT(errorOf([&] { LiveViewer viewer(model_.get(), data_.get()); }),
              AllOf(HasSubstr("cannot initialise GLFW"), HasSubstr(":987"), HasSubstr("--video")));
  if (saved) setenv("DISPLAY", display.c_str(), 1);
  else unsetenv("DISPLAY");
}

TEST(LiveViewer, KeysChangeTheCommandInSteps) {
  ViewerCommand c;
  c.vy = 0.1;
  for (int i = 0; i < 3; ++i) c = applyViewerKey(ViewerKey::kSpeedUp, c);
  EXPECT_EQ(c.vx, 0.3);  // exactly: rounded, not 0.30000000000000004
  EXPECT_EQ(c.vy, 0.1);  // untouched
  c = applyViewerKey(ViewerKey::kSpeedDown, c);
  EXPECT_EQ(c.vx, 0.2);
  c = applyViewerKey(ViewerKey::kTurnLeft, c);
  EXPECT_EQ(c.yaw_rate, 0.2);
  c = applyViewerKey(ViewerKey::kTurnRight, c);
  c = applyViewerKey(ViewerKey::kTurnRight, c);
  EXPECT_EQ(c.yaw_rate, -0.2);
  for (int i = 0; i < 40; ++i) c = applyViewerKey(ViewerKey::kSpeedUp, c);
  EXPECT_EQ(c.vx, 2.0);  // clamped to max_speed
  c = applyViewerKey(ViewerKey::kStop, c);
  EXPECT_EQ(c.vx, 0.0);
  EXPECT_EQ(c.vy, 0.0);
  EXPECT_EQ(c.yaw_rate, 0.0);
}

// Rough cost of one 640x480 frame on this machine (llvmpipe). Not run by default:
//   test_viz --gtest_also_run_disabled_tests --gtest_filter='*Timing*'
TEST_F(Go1Scene, DISABLED_Timing640x480) {
  OffscreenRenderer renderer(model_.get(), 640, 480);
  renderer.render(data_.get(), "t = 0.00 s");  // warm-up (shader compilation)
  const int n = 20;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k) {
    mj_step(model_.get(), data_.get());
    renderer.render(data_.get(), "t = 0.00 s");
  }
  const double ms = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / n;
  std::printf("%s: %.1f ms per 640x480 frame\n", renderer.glDescription().c_str(), ms);
}

}  // namespace
}  // namespace quietstep::viz
