#pragma once
// `quietstep view`: the simulation in a window, in real time, with MuJoCo's mouse camera
// control (as in its `basic` sample) and keyboard velocity commands. The viewer does not know
// the controller: it advances the simulation through a callback (one control tick per call)
// and reads/sets the velocity command through two more.
//
//   mouse: left drag = rotate, right drag = move, middle drag or scroll = zoom
//          (shift: rotate/move in the horizontal plane)
//   Up / Down     forward speed +/- 0.1 m/s
//   Left / Right  yaw rate +/- 0.2 rad/s (left = counter-clockwise = positive)
//   Space         stop (zero command)
//   P             pause / resume
//   Esc, Q        quit (as does closing the window)
//
// Needs a display (GLFW on X11); without one the constructor throws
// "quietstep view needs a display (DISPLAY is not set); use quietstep run --video out.mp4 for
// headless recording". The header pulls in neither GLFW nor MuJoCo.
#include <functional>
#include <memory>
#include <string>

#include "quietstep/viz/video_recorder.h"

struct mjModel_;
struct mjData_;

namespace quietstep::viz {

// The velocity command the keys change (body frame, as planning::VelocityCommand).
struct ViewerCommand {
  double vx = 0.0;        // m/s forward
  double vy = 0.0;        // m/s left (no key changes it; kept as read)
  double yaw_rate = 0.0;  // rad/s, positive = turning left
};

enum class ViewerKey { kSpeedUp, kSpeedDown, kTurnLeft, kTurnRight, kStop };

struct ViewerKeySteps {
  double speed_step = 0.1;   // m/s per Up/Down press
  double yaw_step = 0.2;     // rad/s per Left/Right press
  double max_speed = 2.0;    // |vx| is clamped to this
  double max_yaw_rate = 2.0; // |yaw_rate| is clamped to this
};

// The command after one key press (pure; what the window does on a key): values are clamped
// to the limits and rounded to 1e-9 so repeated steps give 0.3, not 0.30000000000000004.
ViewerCommand applyViewerKey(ViewerKey key, ViewerCommand command, const ViewerKeySteps& steps = {});

struct LiveViewerOptions {
  int width = 1280;
  int height = 720;
  std::string title = "quietstep";
  CameraOptions camera;           // initial camera (tracks the trunk by default)
  double control_dt = 0.002;      // s of simulation per step() call
  double realtime_factor = 1.0;   // 0.5 = half speed
  ViewerKeySteps keys;
};

struct LiveViewerHooks {
  // Advances the simulation by one control tick (read sensors, tick the controller, write the
  // command, step the robot). Returns false when the run is over (e.g. the robot fell): the
  // window then stays open, frozen, until the user quits. Required.
  std::function<bool()> step;
  // The current command (shown, and the base for key presses) and the new one after a key.
  // Required.
  std::function<ViewerCommand()> get_command;
  std::function<void(const ViewerCommand&)> set_command;
  // Optional extra lines for the overlay (e.g. "mode walk", "mpc 0.3 ms").
  std::function<std::string()> status;
  // Optional: the handler's "go" (key g), e.g. to end a guide-dog pause at the stairs.
  std::function<void()> go;
};

class LiveViewer {
 public:
  // Opens the window for `model`; `data` is what step() advances (it is only read here).
  // Throws std::runtime_error without a display or when GLFW cannot make a window.
  LiveViewer(const mjModel_* model, const mjData_* data, LiveViewerOptions options = {});
  ~LiveViewer();
  LiveViewer(const LiveViewer&) = delete;
  LiveViewer& operator=(const LiveViewer&) = delete;

  // Runs until the user quits. Paces step() to wall-clock time × realtime_factor; when the
  // simulation is slower than that it runs as fast as it can (shown as "slower than real time")
  // and does not try to catch up later. Call from the thread that made the viewer (the main
  // thread). Exceptions thrown by the hooks propagate.
  void run(const LiveViewerHooks& hooks);

  // Throws the "needs a display" error when DISPLAY is unset or empty.
  static void requireDisplay();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quietstep::viz
