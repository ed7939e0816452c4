#include "quietstep/sim/terrain.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "quietstep/common/paths.h"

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

}  // namespace

void validateTerrain(const TerrainSpec& s) {
  if (s.type != "blocks" && s.type != "boxes" && s.type != "slippery")
    throw std::invalid_argument("terrain.type must be blocks, boxes or slippery, not '" + s.type + "'");
  auto check = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("terrain.") + what);
  };
  check(s.start >= 0.0 && s.start <= 20.0, "start must be in [0, 20] m");
  check(s.length > 0.0 && s.length <= 50.0, "length must be in (0, 50] m");
  check(s.width > 0.0 && s.width <= 10.0, "width must be in (0, 10] m");
  check(s.count >= 0 && s.count <= 500, "count must be in [0, 500]");
  check(s.max_height >= 0.01 && s.max_height <= 0.2, "max_height must be in [0.01, 0.2] m");
  check(s.friction > 0.0 && s.friction <= 2.0, "friction must be in (0, 2]");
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
  out << "  </worldbody>\n  <keyframe>\n";
  for (const auto& [name, qpos] : robot.keys)
    out << "    <key name=\"" << name << "\" qpos=\"" << qpos << extra_qpos << "\"/>\n";
  out << "  </keyframe>\n</mujoco>\n";
  if (!out) throw std::runtime_error("terrain: failed writing '" + scene.string() + "'");
  return scene.string();
}

}  // namespace quietstep::sim
