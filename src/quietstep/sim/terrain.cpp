#include "quietstep/sim/terrain.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "quietstep/common/paths.h"
#include "quietstep/common/types.h"

namespace quietstep::sim {

namespace fs = std::filesystem;

namespace {

struct Sampler {
  std::mt19937 rng;
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
};

// Wooden blocks: static boxes, 10-30 cm across, up to max_height tall, random yaw.
void writeBlocks(std::ostream& out, const TerrainSpec& s, Sampler& r) {
  for (int i = 0; i < s.count; ++i) {
    const double x = s.start + r.uniform(0.0, s.length), y = r.uniform(-s.width / 2, s.width / 2);
    const double hx = r.uniform(0.05, 0.15), hy = r.uniform(0.05, 0.15), hz = r.uniform(0.01, s.max_height) / 2;
    out << "    <geom name=\"block" << i << "\" type=\"box\" size=\"" << hx << " " << hy << " " << hz << "\" pos=\"" << x
        << " " << y << " " << hz << "\" euler=\"0 0 " << r.uniform(0.0, 3.14159) << "\" rgba=\"0.65 0.5 0.3 1\""
        << " contype=\"1\" conaffinity=\"2\" friction=\"0.8 0.02 0.01\"/>\n";
  }
}

// The robot's MJCF without its keyframes, and the keyframes ("name", "qpos"): free bodies
// change the length of qpos, so the scene inlines the robot and extends every keyframe.
struct RobotText {
  std::string body;
  std::vector<std::pair<std::string, std::string>> keys;
};

RobotText readRobot(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("terrain: cannot read the robot model '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const size_t open = text.find('>', text.find("<mujoco"));
  const size_t keyframe = text.find("<keyframe>"), end = text.rfind("</mujoco>");
  if (open == std::string::npos || keyframe == std::string::npos || end == std::string::npos)
    throw std::runtime_error("terrain: unexpected layout of '" + path + "' (needs <mujoco> and <keyframe>)");
  RobotText robot;
  robot.body = text.substr(open + 1, keyframe - open - 1);
  // Each keyframe is written as <key name="..." qpos="..."/> (tools/gen_go1_mjcf.py).
  const std::string keys = text.substr(keyframe, end - keyframe);
  auto attribute = [&](size_t from, const std::string& name, size_t& after) {
    const size_t begin = keys.find(name + "=\"", from);
    if (begin == std::string::npos) return std::string();
    const size_t value = begin + name.size() + 2, close = keys.find('"', value);
    after = close;
    return keys.substr(value, close - value);
  };
  for (size_t at = keys.find("<key "); at != std::string::npos; at = keys.find("<key ", at + 1)) {
    size_t after = at;
    const std::string name = attribute(at, "name", after);
    const std::string qpos = attribute(after, "qpos", after);
    if (name.empty() || qpos.empty()) throw std::runtime_error("terrain: a keyframe of '" + path + "' has no name or qpos");
    robot.keys.emplace_back(name, qpos);
  }
  return robot;
}

// Cardboard boxes: light free bodies, 15-30 cm, 5-10 cm tall, soft contact (5x softer than the feet).
void writeBoxes(std::ostream& out, const TerrainSpec& s, Sampler& r, std::string& extra_qpos) {
  for (int i = 0; i < s.count; ++i) {
    const double x = s.start + r.uniform(0.0, s.length), y = r.uniform(-s.width / 2, s.width / 2);
    const double hx = r.uniform(0.075, 0.15), hy = r.uniform(0.075, 0.15), hz = r.uniform(0.025, 0.05);
    const double z = hz + r.uniform(0.0, 0.12);  // some start stacked: they settle into a pile
    std::ostringstream q;
    q << " " << x << " " << y << " " << z << " 1 0 0 0";
    extra_qpos += q.str();
    out << "    <body name=\"box" << i << "\" pos=\"" << x << " " << y << " " << z << "\" euler=\"0 0 "
        << r.uniform(0.0, 3.14159) << "\">\n      <freejoint/>\n      <geom type=\"box\" size=\"" << hx << " " << hy
        << " " << hz << "\" mass=\"" << r.uniform(0.2, 0.6) << "\" rgba=\"0.75 0.62 0.45 1\" contype=\"1\""
        << " conaffinity=\"3\" solref=\"0.025 1\" friction=\"0.6 0.02 0.01\"/>\n    </body>\n";
  }
}

// A slippery plate across the path; priority 2 makes its friction the contact's (the feet have 1).
void writeSlipperyPatch(std::ostream& out, const TerrainSpec& s, Sampler& r) {
  const double x = s.start + r.uniform(0.0, 0.5), lx = r.uniform(1.0, 2.0);
  out << "    <geom name=\"slippery\" type=\"box\" size=\"" << lx / 2 << " " << s.width / 2 << " 0.002\" pos=\""
      << x + lx / 2 << " " << r.uniform(-0.2, 0.2) << " 0.002\" rgba=\"0.9 0.9 1 1\" contype=\"1\" conaffinity=\"2\""
      << " priority=\"2\" friction=\"" << s.friction << " 0.005 0.0001\"/>\n";
}

bool isStairType(const std::string& type) { return type == "stairs" || type == "ramp" || type == "course"; }

void writeBox(std::ostream& out, const std::string& name, double x, double z, double hx, double hy, double hz,
              double pitch) {
  out << "      <geom name=\"" << name << "\" type=\"box\" size=\"" << hx << " " << hy << " " << hz << "\" pos=\"" << x
      << " 0 " << z << "\" euler=\"0 " << pitch << " 0\" rgba=\"0.72 0.66 0.55 1\" contype=\"1\" conaffinity=\"2\""
      << " friction=\"1.0 0.005 0.0001\"/>\n";
}

// A plate whose top surface runs from (x0, z0) to (x0 + run, z1) in the structure's frame.
void writeRamp(std::ostream& out, const std::string& name, double x0, double z0, double run, double z1, double hy) {
  constexpr double kThickness = 0.04;
  const double pitch = -std::atan2(z1 - z0, run), length = std::hypot(run, z1 - z0);
  const Vec3 top_centre(x0 + run / 2, 0.0, (z0 + z1) / 2);
  const Vec3 normal(std::sin(pitch), 0.0, std::cos(pitch));  // the box's z axis: the surface normal
  const Vec3 centre = top_centre - 0.5 * kThickness * normal;
  writeBox(out, name, centre.x(), centre.z(), length / 2, hy, kThickness / 2, pitch);
}

// Steps up (risers at x = 0, tread, 2 tread, ...), the top landing, and for the course a ramp down.
void writeStairs(std::ostream& out, const TerrainSpec& spec, const StairGeometry& g) {
  out << "    <body name=\"stairs\" pos=\"" << g.start << " " << g.lateral << " 0\" euler=\"0 0 " << g.yaw << "\">\n";
  const double height = g.steps * g.rise, hy = spec.width / 2;
  double x = 0.0;
  if (spec.type == "ramp") {
    const double run = height / std::tan(g.ramp_slope);
    writeRamp(out, "ramp_up", 0.0, 0.0, run, height, hy);
    x = run;
  } else {
    for (int i = 0; i < g.steps - 1; ++i, x += g.tread) {
      const double h = (i + 1) * g.rise;
      writeBox(out, "step" + std::to_string(i), x + g.tread / 2, h / 2, g.tread / 2, hy, h / 2, 0.0);
    }
  }
  writeBox(out, "landing", x + g.landing / 2, height / 2, g.landing / 2, hy, height / 2, 0.0);
  x += g.landing;
  if (spec.type != "stairs") writeRamp(out, "ramp_down", x, height, height / std::tan(g.ramp_slope), 0.0, hy);
  out << "    </body>\n";
}

}  // namespace

StairGeometry stairGeometry(const TerrainSpec& spec) {
  if (!isStairType(spec.type)) throw std::invalid_argument("stairGeometry: terrain.type '" + spec.type + "' has no stairs");
  StairGeometry g{spec.start, spec.rise, spec.tread, spec.landing, spec.ramp_slope, spec.steps, 0.0, 0.0};
  if (spec.jitter) {
    Sampler r{std::mt19937(spec.seed)};
    g.rise += r.uniform(-0.01, 0.01);
    g.tread += r.uniform(-0.05, 0.05);
    g.start += r.uniform(-0.1, 0.1);
    g.lateral = r.uniform(-0.05, 0.05);
    g.yaw = r.uniform(-3.0, 3.0) * M_PI / 180.0;
  }
  return g;
}

void validateTerrain(const TerrainSpec& s) {
  if (s.type != "blocks" && s.type != "boxes" && s.type != "slippery" && !isStairType(s.type))
    throw std::invalid_argument("terrain.type must be blocks, boxes, slippery, stairs, ramp or course, not '" + s.type +
                                "'");
  auto check = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("terrain.") + what);
  };
  check(s.start >= 0.0 && s.start <= 20.0, "start must be in [0, 20] m");
  check(s.length > 0.0 && s.length <= 50.0, "length must be in (0, 50] m");
  check(s.width > 0.0 && s.width <= 10.0, "width must be in (0, 10] m");
  check(s.count >= 0 && s.count <= 500, "count must be in [0, 500]");
  check(s.max_height >= 0.01 && s.max_height <= 0.2, "max_height must be in [0.01, 0.2] m");
  check(s.friction > 0.0 && s.friction <= 2.0, "friction must be in (0, 2]");
  check(s.rise >= 0.02 && s.rise <= 0.2, "rise must be in [0.02, 0.2] m");
  check(s.tread >= 0.2 && s.tread <= 2.0, "tread must be in [0.2, 2] m");
  check(s.steps >= 1 && s.steps <= 20, "steps must be in [1, 20]");
  check(s.landing >= 0.3 && s.landing <= 20.0, "landing must be in [0.3, 20] m");
  check(s.ramp_slope >= 0.02 && s.ramp_slope <= 0.5, "ramp_slope must be in [0.02, 0.5] rad");
}

std::string writeTerrainScene(const TerrainSpec& spec, const std::string& scene_path) {
  validateTerrain(spec);
  const fs::path scene = fs::absolute(scene_path);
  const RobotText robot = readRobot(projectPath("models/go1/go1.xml"));
  std::ofstream out(scene);
  if (!out) throw std::runtime_error("terrain: cannot write the scene '" + scene.string() + "'");
  Sampler r{std::mt19937(spec.seed)};
  out << "<!-- Generated by quietstep (sim/terrain.cpp): " << spec.type << ", seed " << spec.seed << " -->\n"
      << "<mujoco model=\"go1 " << spec.type << "\">\n<!-- models/go1/go1.xml without its keyframes -->" << robot.body
      << "  <size nconmax=\"500\" njmax=\"2000\"/>\n  <worldbody>\n"
      << "    <light pos=\"0 0 3\" dir=\"0 0 -1\" directional=\"true\"/>\n"
      << "    <geom name=\"floor\" type=\"plane\" size=\"0 0 0.05\" rgba=\"0.35 0.4 0.45 1\" contype=\"1\""
      << " conaffinity=\"2\" friction=\"1.0 0.005 0.0001\"/>\n";
  if (spec.type == "blocks") writeBlocks(out, spec, r);
  std::string extra_qpos;  // the boxes' free joints, after the robot's
  if (spec.type == "boxes") writeBoxes(out, spec, r, extra_qpos);
  if (spec.type == "slippery") writeSlipperyPatch(out, spec, r);
  if (isStairType(spec.type)) writeStairs(out, spec, stairGeometry(spec));
  out << "  </worldbody>\n  <keyframe>\n";
  for (const auto& [name, qpos] : robot.keys)
    out << "    <key name=\"" << name << "\" qpos=\"" << qpos << extra_qpos << "\"/>\n";
  out << "  </keyframe>\n</mujoco>\n";
  if (!out) throw std::runtime_error("terrain: failed writing '" + scene.string() + "'");
  return scene.string();
}

}  // namespace quietstep::sim
