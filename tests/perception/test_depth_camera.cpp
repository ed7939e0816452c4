// The simulated D435 (perception/depth_camera.h) against independent references: an analytic
// ray caster for the floor and boxes of the test scenes, MuJoCo's own camera (pinhole) model and
// site kinematics, the stereo noise formula σ_z = Z² s / (fx B) measured on a wall, the disparity
// lattice, binomial dropout statistics, and MuJoCo rays that do see the robot (legs in view).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "quietstep/perception/depth_camera.h"
#include "quietstep/sim/terrain.h"
#include "support/test_paths.h"

namespace quietstep::perception {
namespace {

namespace fs = std::filesystem;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// An axis-aligned box of the scene, written as a static world geom.
struct Box {
  Vec3 lo, hi;
  Vec3 centre() const { return (lo + hi) / 2; }
  Vec3 half() const { return (hi - lo) / 2; }
};

// Loads MJCF text through a scratch file (MuJoCo 2.2.2 loads files only), named uniquely per
// process and call: ctest runs the tests in parallel. `text` may include go1.xml by GO1_XML.
mjModel* loadModel(std::string text) {
  static std::atomic<int> counter{0};
  const fs::path dir = ::testing::TempDir();
  const fs::path path =
      dir / ("qs_depth_camera_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".xml");
  // <include> is resolved relative to the including file only.
  const std::string marker = "GO1_XML";
  if (const size_t at = text.find(marker); at != std::string::npos)
    text.replace(at, marker.size(), fs::relative(test::go1Model(), dir).string());
  std::ofstream(path) << text;
  char error[1000] = "";
  mjModel* model = mj_loadXML(path.string().c_str(), nullptr, error, sizeof(error));
  fs::remove(path);
  if (model == nullptr) throw std::runtime_error(std::string("test model: ") + error);
  return model;
}

// The Go1 (models/go1/go1.xml) on the floor z = 0, plus `boxes` and any extra MJCF, at the
// "stand" keyframe: trunk at (0, 0, 0.337), level.
class Scene {
 public:
  explicit Scene(const std::vector<Box>& boxes, const std::string& extra_worldbody = "") {
    std::ostringstream xml;
    xml << "<mujoco>\n  <include file=\"GO1_XML\"/>\n  <worldbody>\n"
        << "    <geom name=\"floor\" type=\"plane\" size=\"0 0 0.05\"/>\n";
    for (const Box& b : boxes)
      xml << "    <geom type=\"box\" pos=\"" << b.centre().transpose() << "\" size=\"" << b.half().transpose()
          << "\"/>\n";
    xml << extra_worldbody << "  </worldbody>\n</mujoco>\n";
    model = loadModel(xml.str());
    data = mj_makeData(model);
    mj_resetDataKeyframe(model, data, mj_name2id(model, mjOBJ_KEY, "stand"));
    mj_forward(model, data);
  }
  ~Scene() {
    mj_deleteData(data);
    mj_deleteModel(model);
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  mjModel* model = nullptr;
  mjData* data = nullptr;
};

// Smallest t > 0 with origin + t direction on the floor z = 0 or on a box; +inf on a miss.
// (Slab method; the robot is not part of it: the camera must not see the robot.)
double analyticHit(const Vec3& origin, const Vec3& direction, const std::vector<Box>& boxes) {
  double best = direction.z() < 0.0 ? -origin.z() / direction.z() : kInf;
  for (const Box& b : boxes) {
    double t_enter = -kInf, t_exit = kInf;
    for (int i = 0; i < 3; ++i) {
      const double t1 = (b.lo[i] - origin[i]) / direction[i], t2 = (b.hi[i] - origin[i]) / direction[i];
      t_enter = std::max(t_enter, std::min(t1, t2));
      t_exit = std::min(t_exit, std::max(t1, t2));
    }
    if (t_enter > 0.0 && t_enter <= t_exit) best = std::min(best, t_enter);
  }
  return best;
}

// Distance of a point to the nearest scene surface (the floor plane or a box face).
double surfaceDistance(const Vec3& p, const std::vector<Box>& boxes) {
  double best = std::abs(p.z());
  for (const Box& b : boxes) {
    const Vec3 outside = (p - p.cwiseMax(b.lo).cwiseMin(b.hi));
    const double inside = std::min((p - b.lo).minCoeff(), (b.hi - p).minCoeff());
    best = std::min(best, outside.norm() > 0.0 ? outside.norm() : inside);
  }
  return best;
}

// The exact Z of every pixel from the analytic scene, with the camera's pose and pixel rays
// (pixelRay has z = 1, so the ray parameter is Z).
std::vector<double> analyticDepthImage(const DepthCamera& camera, const mjData* data, const std::vector<Box>& boxes) {
  const Pose world = camera.cameraPoseWorld(data);
  const int width = camera.config().width, height = camera.config().height;
  std::vector<double> depth(width * height);
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col)
      depth[row * width + col] = analyticHit(world.position, world.rotation * camera.pixelRay(col, row), boxes);
  return depth;
}

DepthCameraConfig exactConfig() {
  DepthCameraConfig c;
  c.noise = false;
  return c;
}

// A 13 cm stair step, its riser 1 m ahead of the trunk origin and 0.6 m deep (the paper's step).
const std::vector<Box> kStep = {{Vec3(1.0, -0.5, 0.0), Vec3(1.6, 0.5, 0.13)}};

TEST(DepthCamera, ExactPointsLieOnTheKnownSurfacesAndMatchAnAnalyticRayCaster) {
  Scene scene(kStep);
  DepthCamera camera(scene.model, exactConfig());
  const PointCloud cloud = camera.capture(scene.data, 1.25);
  EXPECT_EQ(cloud.time, 1.25);
  ASSERT_EQ(cloud.points.size(), cloud.depth_sigma.size());

  const Pose world = camera.cameraPoseWorld(scene.data);
  int on_floor = 0, on_riser = 0, on_tread = 0;
  for (const Vec3& p : cloud.points) {
    const Vec3 w = world.apply(p);
    ASSERT_LT(surfaceDistance(w, kStep), 1e-6) << "point " << w.transpose();
    on_floor += std::abs(w.z()) < 1e-6;
    on_riser += std::abs(w.x() - 1.0) < 1e-6;
    on_tread += std::abs(w.z() - 0.13) < 1e-6;
  }
  EXPECT_GT(on_floor, 1000);
  EXPECT_GT(on_riser, 100);
  EXPECT_GT(on_tread, 1000);

  // Pixel by pixel: the depth image is the analytic Z where it is within range, 0 elsewhere.
  const std::vector<double> truth = analyticDepthImage(camera, scene.data, kStep);
  const std::vector<float>& image = camera.depthImage();
  size_t valid = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const bool in_range = truth[i] >= camera.config().min_range && truth[i] <= camera.config().max_range;
    ASSERT_EQ(image[i] > 0.0f, in_range) << "pixel " << i << " true Z " << truth[i];
    if (in_range) {
      EXPECT_NEAR(image[i], truth[i], 1e-6 * truth[i]);  // float storage
    }
    valid += in_range;
  }
  EXPECT_EQ(valid, cloud.points.size());
}

TEST(DepthCamera, DefaultMountSeesTheGroundFromUnderThirtyCentimetresToBeyondOneAndAHalfMetres) {
  Scene scene({});
  DepthCamera camera(scene.model, exactConfig());
  const PointCloud cloud = camera.capture(scene.data, 0.0);
  const Pose world = camera.cameraPoseWorld(scene.data);
  double nearest = kInf, farthest = 0.0;
  for (const Vec3& p : cloud.points) {
    const double ahead = world.apply(p).x() - world.position.x();
    nearest = std::min(nearest, ahead);
    farthest = std::max(farthest, ahead);
  }
  RecordProperty("nearest_ground_ahead_m", std::to_string(nearest));
  RecordProperty("farthest_ground_ahead_m", std::to_string(farthest));
  EXPECT_LT(nearest, 0.3);
  EXPECT_GT(farthest, 1.5);
}

TEST(DepthCamera, NoisyDepthStaysWithinFourSigmaOfTheTruth) {
  Scene scene(kStep);
  DepthCamera camera(scene.model, DepthCameraConfig{});
  camera.capture(scene.data, 0.0);
  const std::vector<double> truth = analyticDepthImage(camera, scene.data, kStep);
  const std::vector<float>& image = camera.depthImage();
  int valid = 0, beyond_4_sigma = 0;
  double worst = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (image[i] == 0.0f) continue;
    const double normalised = std::abs(image[i] - truth[i]) / camera.depthSigma(truth[i]);
    beyond_4_sigma += normalised > 4.0;
    worst = std::max(worst, normalised);
    ++valid;
  }
  ASSERT_GT(valid, 15000);
  RecordProperty("valid", valid);
  RecordProperty("beyond_4_sigma", beyond_4_sigma);
  RecordProperty("worst_sigmas", std::to_string(worst));
  // A Gaussian exceeds 4σ with probability 6.3e-5 (≈ 1.3 of 20k pixels; ≤ 8 with
  // probability 1 - 1e-5) and 6σ with 2e-9.
  EXPECT_LE(beyond_4_sigma, 8);
  EXPECT_LT(worst, 6.0);
}

// MuJoCo's own camera as the reference for the pixel model and the optical frame: a world
// camera placed by hand where the DepthCamera must be, with square pixels (hfov from vfov), and
// MuJoCo's pinhole direction R normalize(((u + ½ - cx) / f, -(v + ½ - cy) / f, -1)).
TEST(DepthCamera, PixelDirectionsMatchMuJoCosCameraModel) {
  DepthCameraConfig config = exactConfig();
  config.width = 160;
  config.height = 90;
  config.vfov = 50 * kDeg;
  config.hfov = 2.0 * std::atan(160.0 / 90.0 * std::tan(config.vfov / 2));
  const double pitch = config.mount_rpy.y();
  // Trunk at (0, 0, 0.337), level: the camera at (0.2, 0, 0.357), its x axis to the robot's right
  // and its up axis tilted forward by the pitch.
  std::ostringstream camera_xml;
  camera_xml << std::setprecision(17)
             << "    <camera name=\"reference\" pos=\"0.2 0 0.357\" fovy=\"50\" xyaxes=\"0 -1 0 " << std::sin(pitch)
             << " 0 " << std::cos(pitch) << "\"/>\n";
  Scene scene({}, camera_xml.str());
  DepthCamera camera(scene.model, config);
  const int cam = mj_name2id(scene.model, mjOBJ_CAMERA, "reference");
  ASSERT_GE(cam, 0);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> mj_rotation(scene.data->cam_xmat + 9 * cam);
  const double f = (config.height / 2.0) / std::tan(scene.model->cam_fovy[cam] * kDeg / 2);
  const Pose world = camera.cameraPoseWorld(scene.data);
  EXPECT_LT((world.position - Vec3(scene.data->cam_xpos + 3 * cam)).norm(), 1e-12);
  double worst = 0.0;
  for (int row = 0; row < config.height; ++row) {
    for (int col = 0; col < config.width; ++col) {
      const Vec3 mj_direction =
          mj_rotation *
          Vec3((col + 0.5 - config.width / 2.0) / f, -(row + 0.5 - config.height / 2.0) / f, -1.0).normalized();
      const Vec3 direction = (world.rotation * camera.pixelRay(col, row)).normalized();
      worst = std::max(worst, (direction - mj_direction).norm());
    }
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_NEAR(camera.fx(), f, 1e-9);
  EXPECT_NEAR(camera.fy(), f, 1e-9);
}

// The pose chain trunk × mount against MuJoCo's kinematics of the MJCF's camera_mount site
// (at the default mount position) for a tilted, turned, displaced trunk.
TEST(DepthCamera, CameraPoseFollowsTheTrunkLikeMuJoCosMountSite) {
  Scene scene({});
  DepthCamera camera(scene.model, exactConfig());
  const Quat q = Quat(Eigen::AngleAxisd(0.7, Vec3::UnitZ()) * Eigen::AngleAxisd(-0.2, Vec3::UnitY()) *
                      Eigen::AngleAxisd(0.1, Vec3::UnitX()));
  const double qpos[7] = {0.4, -0.3, 0.31, q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 7; ++i) scene.data->qpos[i] = qpos[i];
  mj_forward(scene.model, scene.data);
  const int site = mj_name2id(scene.model, mjOBJ_SITE, "camera_mount");
  ASSERT_GE(site, 0);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> site_rotation(scene.data->site_xmat + 9 * site);
  const Pose world = camera.cameraPoseWorld(scene.data);
  EXPECT_LT((world.position - Vec3(scene.data->site_xpos + 3 * site)).norm(), 1e-12);
  // Optical axes in the trunk frame for a 30° nose-down pitch, written out by hand.
  const double s = std::sin(30 * kDeg), c = std::cos(30 * kDeg);
  Mat3 optical_in_trunk;
  optical_in_trunk.col(0) = Vec3(0, -1, 0);   // x right
  optical_in_trunk.col(1) = Vec3(-s, 0, -c);  // y down
  optical_in_trunk.col(2) = Vec3(c, 0, -s);   // z forward, pitched down
  EXPECT_LT((camera.mount().rotation - optical_in_trunk).norm(), 1e-7);
  EXPECT_LT((world.rotation - site_rotation * optical_in_trunk).norm(), 1e-7);
}

// Looking almost straight down from the front of the trunk, the front legs fill part of the
// image: MuJoCo rays that include every group hit robot geoms, the camera's rays never do.
TEST(DepthCamera, NeverSeesTheRobotEvenWithTheLegsInView) {
  Scene scene({});
  DepthCameraConfig config = exactConfig();
  config.mount_rpy = Vec3(0.0, 80 * kDeg, 0.0);
  config.min_range = 0.01;
  DepthCamera camera(scene.model, config);
  const PointCloud cloud = camera.capture(scene.data, 0.0);

  const Pose world = camera.cameraPoseWorld(scene.data);
  const int trunk_root = scene.model->body_rootid[mj_name2id(scene.model, mjOBJ_BODY, "trunk")];
  int robot_hits = 0;
  for (int row = 0; row < config.height; ++row) {
    for (int col = 0; col < config.width; ++col) {
      const Vec3 direction = (world.rotation * camera.pixelRay(col, row)).normalized();
      int geom = -1;
      mj_ray(scene.model, scene.data, world.position.data(), direction.data(), nullptr, 1, -1, &geom);
      robot_hits += geom >= 0 && scene.model->body_rootid[scene.model->geom_bodyid[geom]] == trunk_root;
    }
  }
  RecordProperty("robot_hits", robot_hits);
  EXPECT_GT(robot_hits, 500) << "the legs are not in view: the test proves nothing";
  ASSERT_EQ(cloud.points.size(), static_cast<size_t>(config.width * config.height));  // all on the floor
  for (const Vec3& p : cloud.points) ASSERT_LT(std::abs(world.apply(p).z()), 1e-6);
}

TEST(DepthCamera, RangeLimitsDropPoints) {
  Scene scene(kStep);
  for (bool noise : {false, true}) {
    DepthCameraConfig config;
    config.noise = noise;
    config.min_range = 0.6;
    config.max_range = 1.2;
    DepthCamera camera(scene.model, config);
    const PointCloud cloud = camera.capture(scene.data, 0.0);
    const std::vector<double> truth = analyticDepthImage(camera, scene.data, kStep);
    int near = 0, far = 0;
    for (double z : truth) {
      near += z < 0.6;
      far += z > 1.2 && z < kInf;
    }
    EXPECT_GT(near, 1000);  // both limits are exercised
    EXPECT_GT(far, 1000);
    for (const Vec3& p : cloud.points) {
      ASSERT_GE(p.z(), 0.6);
      ASSERT_LE(p.z(), 1.2);
    }
    if (!noise) {
      for (size_t i = 0; i < truth.size(); ++i)
        ASSERT_EQ(camera.depthImage()[i] > 0.0f, truth[i] >= 0.6 && truth[i] <= 1.2);
    }
  }
}

// A wall facing the camera (level optical axis, trunk level) at depth z: every wall pixel has the
// true depth z. Collects the measured depths of the wall pixels over `frames` frames.
struct WallSamples {
  std::vector<double> depths;  // valid wall pixels, all frames
  int wall_pixels = 0;         // per frame
  double model_sigma = 0.0;    // DepthCamera::depthSigma(z)
};

WallSamples wallSamples(double z, const DepthCameraConfig& base, int frames) {
  DepthCameraConfig config = base;
  config.mount_rpy = Vec3::Zero();
  const double camera_x = config.mount_position.x();  // the trunk origin is at x = 0
  const std::vector<Box> wall = {{Vec3(camera_x + z, -10, 0), Vec3(camera_x + z + 0.1, 10, 10)}};
  Scene scene(wall);
  DepthCamera camera(scene.model, config);
  const std::vector<double> truth = analyticDepthImage(camera, scene.data, wall);
  WallSamples out;
  out.model_sigma = camera.depthSigma(z);
  for (double t : truth) out.wall_pixels += std::abs(t - z) < 1e-9;
  for (int frame = 0; frame < frames; ++frame) {
    const PointCloud cloud = camera.capture(scene.data, frame * 0.1);
    size_t point = 0;  // points are the valid pixels in row-major order
    for (size_t i = 0; i < truth.size(); ++i) {
      if (camera.depthImage()[i] == 0.0f) continue;
      if (std::abs(truth[i] - z) < 1e-9) out.depths.push_back(cloud.points[point].z());
      ++point;
    }
  }
  return out;
}

TEST(DepthCamera, MeasuredNoiseOnAWallMatchesIntelsFormulaAtOneAndTwoMetres) {
  const DepthCameraConfig config;
  for (double z : {1.0, 2.0}) {
    const WallSamples wall = wallSamples(z, config, 4);
    const std::vector<double>& d = wall.depths;
    ASSERT_GT(d.size(), 20000u);  // the σ estimate's relative standard error 1 / sqrt(2 n) is < 0.5 %
    double mean = 0.0, square = 0.0;
    for (double s : d) mean += s;
    mean /= d.size();
    for (double s : d) square += (s - mean) * (s - mean);
    const double sigma = std::sqrt(square / (d.size() - 1));
    const double intel = z * z * config.subpixel / (config.native_fx * config.baseline);  // 3.6 mm, 14.3 mm
    RecordProperty("sigma_mm_at_" + std::to_string(static_cast<int>(z)) + "m", std::to_string(1e3 * sigma));
    RecordProperty("samples_at_" + std::to_string(static_cast<int>(z)) + "m", static_cast<int>(d.size()));
    EXPECT_NEAR(sigma, intel, 0.10 * intel) << "Z = " << z;
    EXPECT_NEAR(sigma, wall.model_sigma, 0.05 * wall.model_sigma) << "Z = " << z;
    // Unbiased up to the second-order term of Z = fB / d: Z (s / d)² = 1e-4 m at 2 m.
    EXPECT_NEAR(mean, z, 4.0 * sigma / std::sqrt(d.size()) + z * std::pow(sigma / z, 2)) << "Z = " << z;
  }
}

TEST(DepthCamera, DepthsLieOnTheDisparityLatticeWithinHalfAStep) {
  Scene scene(kStep);
  DepthCameraConfig config;
  config.subpixel = 0.0;  // quantisation only
  config.dropout = 0.0;
  config.edge_dropout = 0.0;
  DepthCamera camera(scene.model, config);
  const PointCloud cloud = camera.capture(scene.data, 0.0);
  const std::vector<double> truth = analyticDepthImage(camera, scene.data, kStep);
  const double focal_baseline = config.native_fx * config.baseline;
  std::set<long> steps;
  size_t point = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (camera.depthImage()[i] == 0.0f) continue;
    const double steps_measured = focal_baseline / cloud.points[point++].z() / config.disparity_step;
    const double steps_true = focal_baseline / truth[i] / config.disparity_step;
    ASSERT_NEAR(steps_measured, std::round(steps_measured), 1e-9 * steps_measured);
    ASSERT_LE(std::abs(steps_measured - steps_true), 0.5 + 1e-9);
    steps.insert(std::lround(steps_measured));
  }
  EXPECT_EQ(point, cloud.points.size());
  // Each image row sees the floor at its own depth, and adjacent rows differ by far more than one
  // step (~0.5 px): at least one level per row.
  RecordProperty("disparity_levels", static_cast<int>(steps.size()));
  EXPECT_GT(steps.size(), 100u);
}

TEST(DepthCamera, RandomDropoutLosesTheConfiguredFraction) {
  DepthCameraConfig config;
  config.dropout = 0.05;
  const int frames = 4;
  const WallSamples wall = wallSamples(1.0, config, frames);
  const double n = static_cast<double>(wall.wall_pixels) * frames;
  ASSERT_GT(n, 40000.0);
  const double lost = 1.0 - wall.depths.size() / n;
  RecordProperty("lost_fraction", std::to_string(lost));
  RecordProperty("pixels", std::to_string(n));
  EXPECT_NEAR(lost, 0.05, 4.0 * std::sqrt(0.05 * 0.95 / n));  // binomial, 4σ
}

// The far side of a depth jump, from the analytic depth image (the rule of the header).
std::vector<bool> behindEdges(const std::vector<double>& truth, const DepthCameraConfig& config) {
  const double fb = config.native_fx * config.baseline;
  std::vector<bool> edge(truth.size(), false);
  for (int row = 0; row < config.height; ++row) {
    for (int col = 0; col < config.width; ++col) {
      const double z = truth[row * config.width + col];
      if (!(z < kInf)) continue;
      const int neighbours[4][2] = {{col - 1, row}, {col + 1, row}, {col, row - 1}, {col, row + 1}};
      for (const auto& [c, r] : neighbours) {
        if (c < 0 || r < 0 || c >= config.width || r >= config.height) continue;
        const double zn = truth[r * config.width + c];
        if (zn < kInf && fb / zn - fb / z > config.edge_disparity_jump) edge[row * config.width + col] = true;
      }
    }
  }
  return edge;
}

TEST(DepthCamera, EdgeDropoutLosesPixelsBehindDepthEdgesOnly) {
  Scene scene(kStep);  // the floor behind the tread's back and side edges lies far behind it
  DepthCameraConfig config;
  config.dropout = 0.0;
  config.edge_dropout = 1.0;
  DepthCamera camera(scene.model, config);
  camera.capture(scene.data, 0.0);
  const std::vector<double> truth = analyticDepthImage(camera, scene.data, kStep);
  const std::vector<bool> edge = behindEdges(truth, config);
  int edges = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    edges += edge[i];
    if (edge[i]) {
      ASSERT_EQ(camera.depthImage()[i], 0.0f) << "pixel " << i;
    } else if (truth[i] > config.min_range + 0.05 && truth[i] < config.max_range - 0.2) {
      // Away from the range limits (where noise may push a pixel out), everything else is valid.
      ASSERT_GT(camera.depthImage()[i], 0.0f) << "pixel " << i;
    }
  }
  RecordProperty("edge_pixels", edges);
  EXPECT_GT(edges, 50);

  // With probability 0.5 each, over frames: a binomial fraction.
  config.edge_dropout = 0.5;
  DepthCamera half(scene.model, config);
  int lost = 0, seen = 0;
  for (int frame = 0; frame < 10; ++frame) {
    half.capture(scene.data, frame * 0.1);
    for (size_t i = 0; i < truth.size(); ++i) {
      if (!edge[i] || truth[i] > config.max_range - 0.2) continue;
      lost += half.depthImage()[i] == 0.0f;
      ++seen;
    }
  }
  ASSERT_GT(seen, 500);
  RecordProperty("edge_lost_fraction", std::to_string(static_cast<double>(lost) / seen));
  RecordProperty("edge_samples", seen);
  EXPECT_NEAR(static_cast<double>(lost) / seen, 0.5, 4.0 * std::sqrt(0.25 / seen));
}

TEST(DepthCamera, OutputDoesNotDependOnTheThreadCount) {
  Scene scene(kStep);
  DepthCameraConfig one_thread, two_threads;
  one_thread.threads = 1;
  two_threads.threads = 2;
  DepthCamera a(scene.model, one_thread), b(scene.model, two_threads);
  std::vector<float> first_frame;
  for (int frame = 0; frame < 2; ++frame) {
    const PointCloud pa = a.capture(scene.data, 0.1 * frame), pb = b.capture(scene.data, 0.1 * frame);
    ASSERT_EQ(a.depthImage(), b.depthImage());
    ASSERT_EQ(pa.points.size(), pb.points.size());
    for (size_t i = 0; i < pa.points.size(); ++i) ASSERT_EQ(pa.points[i], pb.points[i]);
    ASSERT_EQ(pa.depth_sigma, pb.depth_sigma);
    if (frame == 0) first_frame = a.depthImage();
  }
  EXPECT_NE(first_frame, a.depthImage());  // a new frame draws new noise
  DepthCameraConfig other_seed = one_thread;
  other_seed.seed = 2;
  DepthCamera c(scene.model, other_seed);
  c.capture(scene.data, 0.0);
  EXPECT_NE(first_frame, c.depthImage());
}

TEST(DepthCamera, PointCloudCarriesTheNoiseModel) {
  Scene scene(kStep);
  DepthCamera camera(scene.model, DepthCameraConfig{});
  const PointCloud cloud = camera.capture(scene.data, 0.0);
  for (size_t i = 0; i < cloud.points.size(); ++i)
    ASSERT_DOUBLE_EQ(cloud.depth_sigma[i], camera.depthSigma(cloud.points[i].z()));
  // σ_z ∝ Z²: 3.6 mm at 1 m (docs/references.md [d435]), quantisation adding under 1 %.
  EXPECT_NEAR(camera.depthSigma(1.0), 0.08 / (447.0 * 0.05), 0.01 * 0.0036);
  EXPECT_NEAR(camera.depthSigma(2.0) / camera.depthSigma(1.0), 4.0, 1e-12);
  EXPECT_NEAR(cloud.lateral_sigma_per_m, 1.0 / (std::min(camera.fx(), camera.fy()) * std::sqrt(12.0)), 1e-15);
}

TEST(DepthCameraConfig, EveryFieldIsValidated) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<std::string, std::function<void(DepthCameraConfig&)>>> bad = {
      {"width", [](DepthCameraConfig& c) { c.width = 0; }},
      {"width", [](DepthCameraConfig& c) { c.width = 5000; }},
      {"height", [](DepthCameraConfig& c) { c.height = -1; }},
      {"hfov", [&](DepthCameraConfig& c) { c.hfov = nan; }},
      {"hfov", [](DepthCameraConfig& c) { c.hfov = 3.2; }},
      {"vfov", [](DepthCameraConfig& c) { c.vfov = 0.0; }},
      {"rate", [](DepthCameraConfig& c) { c.rate = 0.0; }},
      {"rate", [](DepthCameraConfig& c) { c.rate = 1000.0; }},
      {"min_range", [](DepthCameraConfig& c) { c.min_range = -0.1; }},
      {"max_range", [](DepthCameraConfig& c) { c.max_range = 0.1; }},  // below min_range
      {"max_range", [&](DepthCameraConfig& c) { c.max_range = nan; }},
      {"subpixel", [](DepthCameraConfig& c) { c.subpixel = -0.01; }},
      {"baseline", [](DepthCameraConfig& c) { c.baseline = 0.0; }},
      {"native_fx", [](DepthCameraConfig& c) { c.native_fx = 0.0; }},
      {"disparity_step", [](DepthCameraConfig& c) { c.disparity_step = -1.0; }},
      {"dropout", [](DepthCameraConfig& c) { c.dropout = 1.5; }},
      {"edge_dropout", [&](DepthCameraConfig& c) { c.edge_dropout = nan; }},
      {"edge_disparity_jump", [](DepthCameraConfig& c) { c.edge_disparity_jump = 0.0; }},
      {"threads", [](DepthCameraConfig& c) { c.threads = 0; }},
      {"mount_position", [](DepthCameraConfig& c) { c.mount_position.y() = 2.0; }},
      {"mount_position", [&](DepthCameraConfig& c) { c.mount_position.z() = nan; }},
      {"mount_rpy", [](DepthCameraConfig& c) { c.mount_rpy.x() = 4.0; }},
      {"robot_geom_group", [](DepthCameraConfig& c) { c.robot_geom_group = 6; }},
  };
  EXPECT_NO_THROW(DepthCameraConfig{}.validate());
  for (const auto& [field, make_bad] : bad) {
    DepthCameraConfig config;
    make_bad(config);
    try {
      config.validate();
      ADD_FAILURE() << field << ": no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("depth_camera." + field)) << e.what();
    }
  }
}

TEST(DepthCamera, RejectsModelsWhereItWouldSeeTheRobotOrMissTheScene) {
  const DepthCameraConfig config;
  Scene scene({});
  EXPECT_THROW(DepthCamera(nullptr, config), std::invalid_argument);
  DepthCameraConfig bad = config;
  bad.width = 0;
  EXPECT_THROW(DepthCamera(scene.model, bad), std::invalid_argument);

  mjModel* no_robot = loadModel("<mujoco><worldbody><geom type=\"plane\" size=\"1 1 0.1\"/></worldbody></mujoco>");
  EXPECT_THAT([&] { DepthCamera(no_robot, config); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("'trunk'")));
  mj_deleteModel(no_robot);

  DepthCameraConfig wrong_group = config;
  wrong_group.robot_geom_group = 0;  // the floor's group; the robot is in group 1
  EXPECT_THAT([&] { DepthCamera(scene.model, wrong_group); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("robot geom 'trunk'")));

  Scene hidden_box({}, "    <geom name=\"hidden\" type=\"box\" size=\"0.1 0.1 0.1\" pos=\"1 0 0.1\" group=\"1\"/>\n");
  EXPECT_THAT([&] { DepthCamera(hidden_box.model, config); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("scene geom 'hidden'")));
}

// The generated terrain scenes inline go1.xml, so the robot keeps its group there; the free
// cardboard boxes (bodies of their own, not the robot's) are scene geoms the camera sees.
// (Only one scene: its mj_makeData takes ~1 s, the scene's njmax/nconmax arena.)
TEST(DepthCamera, WorksOnTheGeneratedTerrainScenes) {
  for (const std::string type : {"boxes"}) {
    sim::TerrainSpec spec;
    spec.type = type;
    spec.start = 0.5;
    spec.length = 1.5;
    spec.width = 1.0;
    const std::string path = sim::writeTerrainScene(
        spec, ::testing::TempDir() + "/qs_depth_camera_terrain_" + type + "_" + std::to_string(::getpid()) + ".xml");
    char error[1000] = "";
    mjModel* model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
    fs::remove(path);
    ASSERT_NE(model, nullptr) << error;
    mjData* data = mj_makeData(model);
    mj_resetDataKeyframe(model, data, mj_name2id(model, mjOBJ_KEY, "stand"));
    mj_forward(model, data);
    DepthCamera camera(model, exactConfig());
    const PointCloud cloud = camera.capture(data, 0.0);
    const Pose world = camera.cameraPoseWorld(data);
    int above_floor = 0;  // on a block or box
    for (const Vec3& p : cloud.points) above_floor += world.apply(p).z() > 0.005;
    EXPECT_GT(above_floor, 100) << type;
    mj_deleteData(data);
    mj_deleteModel(model);
  }
}

TEST(DepthCamera, RejectsANullOrNonFiniteState) {
  Scene scene({});
  DepthCamera camera(scene.model, DepthCameraConfig{});
  EXPECT_THROW(camera.capture(nullptr, 0.0), std::invalid_argument);
  scene.data->xpos[3 * mj_name2id(scene.model, mjOBJ_BODY, "trunk") + 2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT([&] { camera.capture(scene.data, 0.0); },
              ::testing::ThrowsMessage<std::runtime_error>(::testing::HasSubstr("not finite")));
}

}  // namespace
}  // namespace quietstep::perception
