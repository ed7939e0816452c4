#include "quietstep/perception/depth_camera.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

static_assert(mjNGROUP == 6, "depth_camera.h sizes geomgroup_ for MuJoCo 2.2.2's 6 geom groups");

namespace quietstep::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;

void requireInRange(const char* field, double value, double lo, double hi) {
  if (value >= lo && value <= hi) return;  // false for NaN
  std::ostringstream message;
  message << "depth_camera." << field << " = " << value << " is out of range [" << lo << ", " << hi << "]";
  throw std::invalid_argument(message.str());
}

void requireInRange(const char* field, const Vec3& value, double lo, double hi) {
  for (int i = 0; i < 3; ++i) {
    if (value[i] >= lo && value[i] <= hi) continue;
    std::ostringstream message;
    message << "depth_camera." << field << "[" << i << "] = " << value[i] << " is out of range [" << lo << ", " << hi
            << "]";
    throw std::invalid_argument(message.str());
  }
}

// SplitMix64's finaliser: a counter-based generator, so each pixel's noise depends only on its key.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Two independent uniforms in (0, 1), never 0 (Box-Muller takes a logarithm), from one hash of
// the frame's key and (pixel, stream): 32 bits each, so a Gaussian reaches at most 6.7σ.
struct UniformPair {
  double first, second;
};
enum Stream : std::uint64_t { kDropouts = 0, kGaussian = 1 };
UniformPair uniformPair(std::uint64_t frame_key, int pixel, Stream stream) {
  const std::uint64_t h = mix(frame_key ^ ((static_cast<std::uint64_t>(pixel) << 1) | stream));
  return {(static_cast<double>(h >> 32) + 0.5) * 0x1.0p-32, (static_cast<double>(h & 0xffffffffu) + 0.5) * 0x1.0p-32};
}

double standardGaussian(const UniformPair& u) {
  return std::sqrt(-2.0 * std::log(u.first)) * std::cos(2.0 * kPi * u.second);
}

// Rows 0..rows-1 shared dynamically among `threads` threads (the caller is one of them).
// Each row's result depends only on the row, so the split does not change the output.
template <class RowFunction>
void forEachRow(int rows, int threads, const RowFunction& row_function) {
  std::atomic<int> next_row{0};
  auto worker = [&]() {
    for (int row = next_row++; row < rows; row = next_row++) row_function(row);
  };
  std::vector<std::thread> helpers;
  for (int t = 1; t < std::min(threads, rows); ++t) helpers.emplace_back(worker);
  worker();
  for (std::thread& helper : helpers) helper.join();
}

// The optical axes (x right, y down, z forward) in the camera's forward-left-up axes.
Mat3 opticalInForwardLeftUp() {
  Mat3 r;
  // clang-format off
  r <<  0,  0, 1,
       -1,  0, 0,
        0, -1, 0;
  // clang-format on
  return r;
}

Mat3 rotationFromRollPitchYaw(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vec3::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Vec3::UnitX()))
      .toRotationMatrix();
}

std::string geomLabel(const mjModel* m, int geom) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, geom);
  const char* body = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[geom]);
  return std::string("geom ") + (name ? "'" + std::string(name) + "'" : "#" + std::to_string(geom)) + " (body '" +
         (body ? body : "world") + "', group " + std::to_string(m->geom_group[geom]) + ")";
}

}  // namespace

void DepthCameraConfig::validate() const {
  requireInRange("width", width, 1, 1280);
  requireInRange("height", height, 1, 720);
  requireInRange("hfov", hfov, 0.01, 3.0);
  requireInRange("vfov", vfov, 0.01, 3.0);
  requireInRange("rate", rate, 0.1, 90.0);
  requireInRange("min_range", min_range, 0.01, 20.0);
  requireInRange("max_range", max_range, min_range, 20.0);
  requireInRange("subpixel", subpixel, 0.0, 1.0);
  requireInRange("baseline", baseline, 0.001, 1.0);
  requireInRange("native_fx", native_fx, 1.0, 10000.0);
  requireInRange("disparity_step", disparity_step, 0.0, 1.0);
  requireInRange("dropout", dropout, 0.0, 1.0);
  requireInRange("edge_dropout", edge_dropout, 0.0, 1.0);
  requireInRange("edge_disparity_jump", edge_disparity_jump, 0.01, 1000.0);
  requireInRange("threads", threads, 1, 64);
  requireInRange("mount_position", mount_position, -1.0, 1.0);
  requireInRange("mount_rpy", mount_rpy, -kPi, kPi);
  requireInRange("robot_geom_group", robot_geom_group, 0, mjNGROUP - 1);
}

DepthCamera::DepthCamera(const mjModel* model, const DepthCameraConfig& config) : model_(model), config_(config) {
  config_.validate();
  if (model_ == nullptr) throw std::invalid_argument("depth camera: the MuJoCo model is null");
  trunk_body_ = mj_name2id(model_, mjOBJ_BODY, "trunk");
  if (trunk_body_ < 0) throw std::runtime_error("depth camera: the model has no body 'trunk' to mount the camera on");
  checkRobotGeomGroup();
  geomgroup_[config_.robot_geom_group] = 0;

  mount_.position = config_.mount_position;
  mount_.rotation = rotationFromRollPitchYaw(config_.mount_rpy) * opticalInForwardLeftUp();
  fx_ = (config_.width / 2.0) / std::tan(config_.hfov / 2.0);
  fy_ = (config_.height / 2.0) / std::tan(config_.vfov / 2.0);
  // |dZ/dd| = Z² / (fx B): the disparity noise s and the quantisation's uniform error (step² / 12).
  sigma_per_z2_ =
      std::sqrt(config_.subpixel * config_.subpixel + config_.disparity_step * config_.disparity_step / 12.0) /
      (config_.native_fx * config_.baseline);

  const int pixels = config_.width * config_.height;
  unit_rays_optical_.resize(pixels);
  for (int row = 0; row < config_.height; ++row)
    for (int col = 0; col < config_.width; ++col)
      unit_rays_optical_[row * config_.width + col] = pixelRay(col, row).normalized();
  true_depth_.assign(pixels, 0.0);
  true_disparity_.assign(pixels, 0.0);
  measured_depth_.assign(pixels, 0.0);
  depth_image_.assign(pixels, 0.0f);
}

// The rays must skip the robot and only the robot: a robot geom outside the group would be seen
// (the camera looking at its own legs), a scene geom inside it would be invisible.
void DepthCamera::checkRobotGeomGroup() const {
  const int robot_root = model_->body_rootid[trunk_body_];
  const std::string group = std::to_string(config_.robot_geom_group);
  auto on_robot = [&](int geom) { return model_->body_rootid[model_->geom_bodyid[geom]] == robot_root; };
  for (int geom = 0; geom < model_->ngeom; ++geom)
    if (on_robot(geom) && model_->geom_group[geom] != config_.robot_geom_group)
      throw std::runtime_error("depth camera: robot " + geomLabel(model_, geom) + " is not in robot_geom_group " +
                               group + ": the camera would see the robot");
  for (int geom = 0; geom < model_->ngeom; ++geom)
    if (!on_robot(geom) && model_->geom_group[geom] == config_.robot_geom_group)
      throw std::runtime_error("depth camera: scene " + geomLabel(model_, geom) + " is in robot_geom_group " + group +
                               ": the camera could not see it");
}

Vec3 DepthCamera::pixelRay(int col, int row) const {
  return Vec3((col + 0.5 - config_.width / 2.0) / fx_, (row + 0.5 - config_.height / 2.0) / fy_, 1.0);
}

double DepthCamera::depthSigma(double z) const { return sigma_per_z2_ * z * z; }

Pose DepthCamera::cameraPoseWorld(const mjData* data) const {
  Pose trunk;
  trunk.position = Vec3(data->xpos + 3 * trunk_body_);
  trunk.rotation = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(data->xmat + 9 * trunk_body_);
  Pose camera;
  camera.rotation = trunk.rotation * mount_.rotation;
  camera.position = trunk.apply(mount_.position);
  return camera;
}

PointCloud DepthCamera::capture(const mjData* data, double time) {
  if (data == nullptr) throw std::invalid_argument("depth camera: capture() got a null mjData");
  const Pose camera_world = cameraPoseWorld(data);
  if (!camera_world.position.allFinite() || !camera_world.rotation.allFinite())
    throw std::runtime_error("depth camera: the trunk pose in mjData is not finite");
  castRows(data, camera_world);
  applySensorModel();
  ++frame_;
  return collectPoints(time);
}

void DepthCamera::castRows(const mjData* data, const Pose& camera_world) {
  const int width = config_.width;
  const double focal_baseline = config_.native_fx * config_.baseline;  // px m
  const mjtNum* origin = camera_world.position.data();
  forEachRow(config_.height, config_.threads, [&](int row) {
    for (int pixel = row * width; pixel < (row + 1) * width; ++pixel) {
      const Vec3 direction_world = camera_world.rotation * unit_rays_optical_[pixel];
      int geom = -1;
      // flg_static = 1: the world body's geoms (floor, stairs) are the scene.
      const mjtNum distance = mj_ray(model_, data, origin, direction_world.data(), geomgroup_, 1, -1, &geom);
      const double z = distance >= 0.0 ? distance * unit_rays_optical_[pixel].z() : 0.0;
      true_depth_[pixel] = z;
      true_disparity_[pixel] = z > 0.0 ? focal_baseline / z : 0.0;
    }
  });
}

void DepthCamera::applySensorModel() {
  const int width = config_.width;
  const std::uint64_t frame_key = mix(mix(config_.seed) ^ frame_);
  forEachRow(config_.height, config_.threads, [&](int row) {
    for (int col = 0; col < width; ++col) {
      const int pixel = row * width + col;
      double z = true_depth_[pixel];
      if (z > 0.0 && config_.noise) z = measuredDepth(col, row, frame_key);
      if (z < config_.min_range || z > config_.max_range) z = 0.0;
      measured_depth_[pixel] = z;
      depth_image_[pixel] = static_cast<float>(z);
    }
  });
}

// The stereo measurement of a pixel that has a surface in view; 0 if the pixel is lost.
double DepthCamera::measuredDepth(int col, int row, unsigned long long frame_key) const {
  const int pixel = row * config_.width + col;
  const UniformPair dropouts = uniformPair(frame_key, pixel, kDropouts);
  if (dropouts.first < config_.dropout) return 0.0;
  if (dropouts.second < config_.edge_dropout && behindDepthEdge(col, row)) return 0.0;
  double disparity = true_disparity_[pixel];
  if (config_.subpixel > 0.0)
    disparity += config_.subpixel * standardGaussian(uniformPair(frame_key, pixel, kGaussian));
  if (config_.disparity_step > 0.0) disparity = std::round(disparity / config_.disparity_step) * config_.disparity_step;
  return disparity > 0.0 ? config_.native_fx * config_.baseline / disparity : 0.0;
}

// A 4-neighbour much nearer (in disparity) than this pixel: the far side of a depth edge.
bool DepthCamera::behindDepthEdge(int col, int row) const {
  const int pixel = row * config_.width + col;
  const double threshold = true_disparity_[pixel] + config_.edge_disparity_jump;
  return (col > 0 && true_disparity_[pixel - 1] > threshold) ||
         (col + 1 < config_.width && true_disparity_[pixel + 1] > threshold) ||
         (row > 0 && true_disparity_[pixel - config_.width] > threshold) ||
         (row + 1 < config_.height && true_disparity_[pixel + config_.width] > threshold);
}

PointCloud DepthCamera::collectPoints(double time) const {
  PointCloud cloud;
  cloud.time = time;
  const size_t valid = measured_depth_.size() - std::count(measured_depth_.begin(), measured_depth_.end(), 0.0);
  cloud.points.reserve(valid);
  cloud.depth_sigma.reserve(valid);
  // A point stands for its pixel's footprint: uniform over 1/f rad, so σ = 1 / (f √12) per metre.
  cloud.lateral_sigma_per_m = 1.0 / (std::min(fx_, fy_) * std::sqrt(12.0));
  for (int row = 0; row < config_.height; ++row) {
    for (int col = 0; col < config_.width; ++col) {
      const double z = measured_depth_[row * config_.width + col];
      if (z <= 0.0) continue;
      cloud.points.push_back(z * pixelRay(col, row));
      cloud.depth_sigma.push_back(depthSigma(z));
    }
  }
  return cloud;
}

}  // namespace quietstep::perception
