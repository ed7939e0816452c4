#include "quietstep/viz/live_viewer.h"

#include <GLFW/glfw3.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace quietstep::viz {

namespace {

double roundNano(double v) { return std::round(v * 1e9) / 1e9; }

std::string& glfwLastError() {
  static std::string message;
  return message;
}

void onGlfwError(int code, const char* description) {
  glfwLastError() = std::string(description ? description : "unknown error") + " (GLFW error " + std::to_string(code) + ")";
}

}  // namespace

ViewerCommand applyViewerKey(ViewerKey key, ViewerCommand c, const ViewerKeySteps& s) {
  switch (key) {
    case ViewerKey::kSpeedUp: c.vx += s.speed_step; break;
    case ViewerKey::kSpeedDown: c.vx -= s.speed_step; break;
    case ViewerKey::kTurnLeft: c.yaw_rate += s.yaw_step; break;
    case ViewerKey::kTurnRight: c.yaw_rate -= s.yaw_step; break;
    case ViewerKey::kStop: return ViewerCommand{};
  }
  c.vx = roundNano(std::clamp(c.vx, -s.max_speed, s.max_speed));
  c.yaw_rate = roundNano(std::clamp(c.yaw_rate, -s.max_yaw_rate, s.max_yaw_rate));
  return c;
}

void LiveViewer::requireDisplay() {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display)
    throw std::runtime_error(
        "quietstep view needs a display (DISPLAY is not set); use quietstep run --video out.mp4 for headless recording");
}

struct LiveViewer::Impl {
  const mjModel* model;
  const mjData* data;
  LiveViewerOptions options;
  GLFWwindow* window = nullptr;
  mjvCamera camera;
  mjvOption option;
  mjvScene scene;
  mjrContext context;
  const LiveViewerHooks* hooks = nullptr;  // during run()

  // Mouse state, as in MuJoCo's basic.cc.
  bool button_left = false, button_middle = false, button_right = false;
  double last_x = 0.0, last_y = 0.0;
  bool paused = false;
  bool resync = true;  // restart the wall-clock reference (after a pause or a stall)

  Impl(const mjModel* m, const mjData* d, LiveViewerOptions o) : model(m), data(d), options(std::move(o)) {
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit())
      throw std::runtime_error("quietstep view: cannot initialise GLFW: " + glfwLastError() +
                               "; use quietstep run --video out.mp4 for headless recording");
    window = glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
    if (!window) {
      const std::string why = glfwLastError();
      glfwTerminate();
      throw std::runtime_error("quietstep view: cannot open a window: " + why);
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);

    mjv_defaultCamera(&camera);
    mjv_defaultOption(&option);
    mjv_defaultScene(&scene);
    mjr_defaultContext(&context);
    const CameraOptions& c = options.camera;
    const int body = c.track_body.empty() ? -1 : mj_name2id(m, mjOBJ_BODY, c.track_body.c_str());
    if (body >= 0) {
      // MuJoCo's smoothed tracking (the lookat moves 20 % of the way per frame), starting on the body.
      camera.type = mjCAMERA_TRACKING;
      camera.trackbodyid = body;
      for (int i = 0; i < 3; ++i) camera.lookat[i] = d->subtree_com[3 * body + i];
    } else {
      camera.type = mjCAMERA_FREE;
      for (int i = 0; i < 3; ++i) camera.lookat[i] = c.lookat[i];
    }
    camera.distance = c.distance;
    camera.azimuth = c.azimuth;
    camera.elevation = c.elevation;
    mjv_makeScene(m, &scene, 2000);
    mjr_makeContext(m, &context, mjFONTSCALE_150);

    glfwSetWindowUserPointer(window, this);
    glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int) {
      static_cast<Impl*>(glfwGetWindowUserPointer(w))->onKey(key, action);
    });
    glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int, int, int) {
      static_cast<Impl*>(glfwGetWindowUserPointer(w))->onMouseButton();
    });
    glfwSetCursorPosCallback(window, [](GLFWwindow* w, double x, double y) {
      static_cast<Impl*>(glfwGetWindowUserPointer(w))->onMouseMove(x, y);
    });
    glfwSetScrollCallback(window, [](GLFWwindow* w, double, double dy) {
      Impl* self = static_cast<Impl*>(glfwGetWindowUserPointer(w));
      mjv_moveCamera(self->model, mjMOUSE_ZOOM, 0, -0.05 * dy, &self->scene, &self->camera);
    });
  }

  ~Impl() {
    glfwMakeContextCurrent(window);
    mjr_freeContext(&context);
    mjv_freeScene(&scene);
    glfwDestroyWindow(window);
    glfwTerminate();
  }

  void onKey(int key, int action) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    switch (key) {
      case GLFW_KEY_ESCAPE:
      case GLFW_KEY_Q: glfwSetWindowShouldClose(window, GLFW_TRUE); return;
      case GLFW_KEY_P:
        if (action == GLFW_PRESS) {
          paused = !paused;
          resync = true;
        }
        return;
      case GLFW_KEY_UP: command(ViewerKey::kSpeedUp); return;
      case GLFW_KEY_DOWN: command(ViewerKey::kSpeedDown); return;
      case GLFW_KEY_LEFT: command(ViewerKey::kTurnLeft); return;
      case GLFW_KEY_RIGHT: command(ViewerKey::kTurnRight); return;
      case GLFW_KEY_SPACE: command(ViewerKey::kStop); return;
      case GLFW_KEY_G:
        if (action == GLFW_PRESS && hooks && hooks->go) hooks->go();
        return;
      default: return;
    }
  }

  void command(ViewerKey key) {
    if (!hooks) return;
    hooks->set_command(applyViewerKey(key, hooks->get_command(), options.keys));
  }

  void onMouseButton() {
    button_left = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    button_middle = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    button_right = glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    glfwGetCursorPos(window, &last_x, &last_y);
  }

  void onMouseMove(double x, double y) {
    const double dx = x - last_x, dy = y - last_y;
    last_x = x;
    last_y = y;
    if (!button_left && !button_middle && !button_right) return;
    int width = 0, height = 0;
    glfwGetWindowSize(window, &width, &height);
    if (height <= 0) return;
    const bool shift = glfwGetKey(window, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                       glfwGetKey(window, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
    mjtMouse action = mjMOUSE_ZOOM;
    if (button_right) action = shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V;
    else if (button_left) action = shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V;
    mjv_moveCamera(model, action, dx / height, dy / height, &scene, &camera);
  }

  void render(bool finished, bool slow) {
    glfwMakeContextCurrent(window);
    mjrRect viewport{0, 0, 0, 0};
    glfwGetFramebufferSize(window, &viewport.width, &viewport.height);
    mjv_updateScene(model, const_cast<mjData*>(data), &option, nullptr, &camera, mjCAT_ALL, &scene);
    mjr_render(viewport, &scene, &context);

    const ViewerCommand c = hooks->get_command();
    char values[256];
    std::snprintf(values, sizeof values, "%.2f s%s\n%+.2f m/s\n%+.2f m/s\n%+.2f rad/s", data->time,
                  finished ? "  (run over)" : paused ? "  (paused)" : slow ? "  (slower than real time)" : "", c.vx, c.vy,
                  c.yaw_rate);
    std::string titles = "time\nforward\nlateral\nyaw rate";
    std::string content = values;
    if (hooks->status) {
      const std::string extra = hooks->status();
      if (!extra.empty()) {
        titles += "\n";
        content += "\n" + extra;
      }
    }
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, titles.c_str(), content.c_str(), &context);
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, viewport,
                "Up/Down\nLeft/Right\nSpace\nP\nEsc/Q\nmouse",
                "speed +/- 0.1 m/s\nyaw rate +/- 0.2 rad/s\nstop\npause\nquit\nrotate / move / zoom", &context);
    glfwSwapBuffers(window);
  }
};

LiveViewer::LiveViewer(const mjModel_* model, const mjData_* data, LiveViewerOptions options) {
  requireDisplay();
  if (!model || !data) throw std::runtime_error("quietstep view: no model or data");
  if (!(options.control_dt > 0.0)) throw std::runtime_error("quietstep view: control_dt must be > 0 s");
  if (!(options.realtime_factor > 0.0)) throw std::runtime_error("quietstep view: realtime_factor must be > 0");
  impl_ = std::make_unique<Impl>(model, data, std::move(options));
}

LiveViewer::~LiveViewer() = default;

void LiveViewer::run(const LiveViewerHooks& hooks) {
  if (!hooks.step || !hooks.get_command || !hooks.set_command)
    throw std::runtime_error("quietstep view: step, get_command and set_command are required");
  Impl& s = *impl_;
  s.hooks = &hooks;
  struct Reset {
    Impl& s;
    ~Reset() { s.hooks = nullptr; }
  } reset{s};

  using Clock = std::chrono::steady_clock;
  const double dt = s.options.control_dt;
  const double frame_budget = 1.0 / 60.0;  // s of wall time spent stepping per displayed frame, at most
  Clock::time_point wall_ref;
  double sim_ref = 0.0;  // simulated seconds (ticks × dt) at wall_ref
  double simulated = 0.0;
  bool finished = false;
  Clock::time_point slow_since = Clock::now() - std::chrono::hours(1);

  while (!glfwWindowShouldClose(s.window)) {
    const Clock::time_point now = Clock::now();
    if (s.resync) {
      wall_ref = now;
      sim_ref = simulated;
      s.resync = false;
    }
    if (!s.paused && !finished) {
      const double target = sim_ref + std::chrono::duration<double>(now - wall_ref).count() * s.options.realtime_factor;
      while (simulated + dt <= target + 1e-12) {
        if (!hooks.step()) {
          finished = true;
          break;
        }
        simulated += dt;
        if (std::chrono::duration<double>(Clock::now() - now).count() > frame_budget) break;
      }
      // More than 0.1 s behind: the simulation cannot keep up; run as fast as it can from here
      // (and say so for a second).
      if (target - simulated > 0.1 * s.options.realtime_factor) {
        slow_since = now;
        s.resync = true;
      }
    }
    const bool slow = std::chrono::duration<double>(now - slow_since).count() < 1.0;
    s.render(finished, slow);
    if (s.paused || finished) glfwWaitEventsTimeout(1.0 / 60.0);  // no busy loop without vsync
    else glfwPollEvents();
  }
}

}  // namespace quietstep::viz
