// Elevation map and foothold search on synthetic point clouds with known answers: the Kalman closed form,
// the sensor-noise projection, Fankhauser's outlier and same-scan rules, motion growth, recentering,
// surface layers against a brute-force PCA / edge scan, the incremental surface update against a full
// recompute, a ray-cast staircase with D435 noise, the foothold search against an exhaustive scorer, and
// the terrain profile along a swing against dense sampling.
#include "quietstep/perception/elevation_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "quietstep/perception/foothold_search.h"

namespace quietstep::perception {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------------
// Synthetic clouds

// A camera looking straight down from `height` above (x, y): optical x = world x, y = -world y, z = -world z.
Pose downwardCamera(double x, double y, double height) {
  Pose pose;
  pose.rotation << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  pose.position = Vec3(x, y, height);
  return pose;
}

// A camera at `position` looking along world +x, pitched down by `pitch` (and rolled by `roll` about its axis).
Pose forwardCamera(const Vec3& position, double pitch, double roll = 0.0) {
  const Vec3 forward(std::cos(pitch), 0.0, -std::sin(pitch));
  const Vec3 right(0.0, -1.0, 0.0);
  const Vec3 down = forward.cross(right);
  Mat3 optical;  // columns: optical x (right), y (down), z (forward) in the world
  optical << right, down, forward;
  Pose pose;
  pose.rotation = optical * Eigen::AngleAxisd(roll, Vec3::UnitZ()).toRotationMatrix();
  pose.position = position;
  return pose;
}

// World points seen from `camera`, each with depth sigma `sigma_z`.
PointCloud cloudFromWorld(const std::vector<Vec3>& world, const Pose& camera, double sigma_z,
                          double lateral_sigma_per_m = 0.0, double time = 0.0) {
  PointCloud cloud;
  cloud.time = time;
  cloud.lateral_sigma_per_m = lateral_sigma_per_m;
  for (const Vec3& w : world) {
    cloud.points.push_back(camera.rotation.transpose() * (w - camera.position));
    cloud.depth_sigma.push_back(sigma_z);
  }
  return cloud;
}

using Terrain = std::function<std::optional<double>(double x, double y)>;  // nullopt: a hole

// One point at the centre of every map cell where the terrain is defined.
std::vector<Vec3> cellCentrePoints(const ElevationMap& map, const Terrain& terrain) {
  std::vector<Vec3> points;
  for (int iy = 0; iy < map.cellsPerSide(); ++iy) {
    for (int ix = 0; ix < map.cellsPerSide(); ++ix) {
      const Vec3 c = map.cellCenter(ix, iy);
      if (const std::optional<double> z = terrain(c.x(), c.y())) points.emplace_back(c.x(), c.y(), *z);
    }
  }
  return points;
}

// Fuses the terrain sampled at the cell centres, seen from 2 m straight above the map centre.
void fuseTerrain(ElevationMap& map, const Terrain& terrain, double sigma_z = 0.005) {
  const Vec3 centre = map.cellCenter(map.cellsPerSide() / 2, map.cellsPerSide() / 2);
  const Pose camera = downwardCamera(centre.x(), centre.y(), 2.0);
  map.fuse(cloudFromWorld(cellCentrePoints(map, terrain), camera, sigma_z), camera);
}

// A step up at x = step_x (between cell centres) on flat ground.
constexpr double kStepX = 0.30;
constexpr double kRise = 0.13;
std::optional<double> stepTerrain(double x, double /*y*/) { return x < kStepX ? 0.0 : kRise; }

// The paper's staircase along +x: flat floor, then `steps` risers of `rise` every `tread` from `first_riser`.
struct Staircase {
  double first_riser = 0.6, rise = 0.13, tread = 0.6;
  int steps = 4;

  double heightAt(double x) const {
    if (x < first_riser) return 0.0;
    return rise * std::min(steps, static_cast<int>(std::floor((x - first_riser) / tread)) + 1);
  }
  // Distance along the unit ray o + t d to the first surface (tread or riser), nullopt if none.
  std::optional<double> intersect(const Vec3& o, const Vec3& d) const {
    double best = kInf;
    if (d.z() < 0.0) {
      for (int k = 0; k <= steps; ++k) {
        const double t = (k * rise - o.z()) / d.z();
        if (t > 0.0 && std::abs(heightAt(o.x() + t * d.x()) - k * rise) < 1e-9) best = std::min(best, t);
      }
    }
    if (d.x() > 0.0) {
      for (int k = 1; k <= steps; ++k) {
        const double t = (first_riser + (k - 1) * tread - o.x()) / d.x();
        const double z = o.z() + t * d.z();
        if (t > 0.0 && z >= (k - 1) * rise && z <= k * rise) best = std::min(best, t);
      }
    }
    if (best == kInf) return std::nullopt;
    return best;
  }
};

// A decimated D435 frame by ray casting: Intel's σ_z = Z² s / (fx B) along the ray, range [0.18, 3] m.
PointCloud stairFrame(const Staircase& stairs, const Pose& camera, int width, int height, std::mt19937& rng) {
  const double hfov = 87.0 * kPi / 180.0, vfov = 58.0 * kPi / 180.0;
  const double fx = (width / 2.0) / std::tan(hfov / 2.0), fy = (height / 2.0) / std::tan(vfov / 2.0);
  constexpr double kNativeFx = 447.0, kBaseline = 0.05, kSubpixel = 0.08;
  std::normal_distribution<double> unit(0.0, 1.0);
  PointCloud cloud;
  cloud.lateral_sigma_per_m = 1.0 / kNativeFx;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Vec3 ray_optical = Vec3((u + 0.5 - width / 2.0) / fx, (v + 0.5 - height / 2.0) / fy, 1.0).normalized();
      const std::optional<double> t = stairs.intersect(camera.position, camera.rotation * ray_optical);
      if (!t) continue;
      const Vec3 p = *t * ray_optical;
      const double sigma_z = p.z() * p.z() * kSubpixel / (kNativeFx * kBaseline);
      const double z_measured = p.z() + sigma_z * unit(rng);
      if (z_measured < 0.18 || z_measured > 3.0) continue;
      cloud.points.push_back(p * (z_measured / p.z()));
      cloud.depth_sigma.push_back(sigma_z);
    }
  }
  return cloud;
}

// ---------------------------------------------------------------------------------------------------
// Independent references for the surface layers

int discCount(double radius, double resolution) {
  const double r = radius / resolution;
  const int m = static_cast<int>(std::ceil(r)) + 1;
  int count = 0;
  for (int dy = -m; dy <= m; ++dy) {
    for (int dx = -m; dx <= m; ++dx) count += dx * dx + dy * dy <= r * r + 1e-9 ? 1 : 0;
  }
  return count;
}

struct ReferenceSurface {
  bool has_normal = false;
  Vec3 normal = Vec3::UnitZ();
  double roughness = 0.0;
  double eigen_gap = 0.0;  // λ1 - λ0 of the neighbourhood covariance
};

// PCA of the world-frame cell centres within normal_radius, by Eigen's iterative solver and a two-pass
// covariance.
ReferenceSurface referencePca(const ElevationMap& map, int ix, int iy) {
  const ElevationMapSettings& k = map.config();
  const double r = k.normal_radius / k.resolution;
  std::vector<Vec3> points;
  const int m = static_cast<int>(std::ceil(r));
  for (int dy = -m; dy <= m; ++dy) {
    for (int dx = -m; dx <= m; ++dx) {
      const int jx = ix + dx, jy = iy + dy;
      if (dx * dx + dy * dy > r * r + 1e-9 || jx < 0 || jy < 0 || jx >= map.cellsPerSide() ||
          jy >= map.cellsPerSide() || !map.known(jx, jy)) {
        continue;
      }
      points.push_back(map.cellCenter(jx, jy));
    }
  }
  ReferenceSurface ref;
  const double disc = discCount(k.normal_radius, k.resolution);
  const int required = std::max(3, static_cast<int>(std::ceil(k.min_normal_support * disc - 1e-9)));
  if (static_cast<int>(points.size()) < required) return ref;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& p : points) mean += p;
  mean /= points.size();
  Mat3 covariance = Mat3::Zero();
  for (const Vec3& p : points) covariance += (p - mean) * (p - mean).transpose();
  covariance /= points.size();
  Eigen::SelfAdjointEigenSolver<Mat3> eigen(covariance);
  Vec3 n = eigen.eigenvectors().col(0);
  if (n.z() < 0.0) n = -n;
  if (n.z() <= 1e-6) return ref;
  ref.has_normal = true;
  ref.normal = n.normalized();
  ref.roughness = std::sqrt(std::max(0.0, eigen.eigenvalues()(0)));
  ref.eigen_gap = eigen.eigenvalues()(1) - eigen.eigenvalues()(0);
  return ref;
}

bool referenceEdge(const ElevationMap& map, int ix, int iy) {
  if (!map.known(ix, iy)) return false;
  const double h = map.cellCenter(ix, iy).z();
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int jx = ix + dx, jy = iy + dy;
      if (jx < 0 || jy < 0 || jx >= map.cellsPerSide() || jy >= map.cellsPerSide() || !map.known(jx, jy)) continue;
      if (std::abs(map.cellCenter(jx, jy).z() - h) > map.config().edge_height) return true;
    }
  }
  return false;
}

// Rough terrain: gentle waves, a few blocks of random height, millimetre noise and 15 % holes.
Terrain randomTerrain(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-1.4, 1.4), size(0.08, 0.5), block_height(0.02, 0.16);
  struct Block { double x0, x1, y0, y1, h; };
  std::vector<Block> blocks;
  for (int i = 0; i < 8; ++i) {
    const double x = pos(rng), y = pos(rng);
    blocks.push_back({x, x + size(rng), y, y + size(rng), block_height(rng)});
  }
  const double a = std::uniform_real_distribution<double>(-0.15, 0.15)(rng);
  const double b = std::uniform_real_distribution<double>(-0.15, 0.15)(rng);
  auto noise = std::make_shared<std::mt19937>(seed + 1000);
  return [=](double x, double y) -> std::optional<double> {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::normal_distribution<double> mm(0.0, 0.002);
    if (u(*noise) < 0.15) return std::nullopt;
    double z = a * x + b * y + 0.03 * std::sin(4.0 * x) * std::cos(3.0 * y) + mm(*noise);
    for (const Block& k : blocks) {
      if (x >= k.x0 && x < k.x1 && y >= k.y0 && y < k.y1) z += k.h;
    }
    return z;
  };
}

void expectVecNear(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), tol)
      << "actual " << actual.transpose() << "\nexpected " << expected.transpose();
}

// ---------------------------------------------------------------------------------------------------
// Fusion

TEST(ElevationMap, FlatPlaneFollowsTheKalmanClosedForm) {
  ElevationMap map;
  const double sigma = 0.01, z = 0.3;
  const Pose camera = downwardCamera(0.0, 0.0, 1.3);
  const PointCloud cloud = cloudFromWorld(cellCentrePoints(map, [&](double, double) { return z; }), camera, sigma,
                                          0.004);  // lateral noise: orthogonal to z for a downward camera
  for (int n = 1; n <= 10; ++n) {
    map.fuse(cloud, camera);
    EXPECT_EQ(map.lastFuse().fused, static_cast<int>(cloud.points.size()));
    // n equal measurements of variance σ²: the 1-D Kalman posterior is σ² / n (above min_variance here).
    for (const Vec3& probe : {Vec3(0.0, 0.0, 0), Vec3(-1.49, 1.21, 0), Vec3(0.77, -0.33, 0)}) {
      EXPECT_NEAR(*map.height(probe.x(), probe.y()), z, 1e-15);
      EXPECT_NEAR(*map.variance(probe.x(), probe.y()), sigma * sigma / n, 1e-15 * sigma * sigma);
    }
  }
}

TEST(ElevationMap, NoisyPlaneAveragesLikeTheKalmanFilter) {
  ElevationMap map;
  const double sigma = 0.01, z = 0.1;
  const int scans = 8;
  const Pose camera = downwardCamera(0.0, 0.0, 1.1);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  for (int s = 0; s < scans; ++s) {
    map.fuse(cloudFromWorld(cellCentrePoints(map, [&](double, double) { return z + noise(rng); }), camera, sigma),
             camera);
  }
  double sum_sq = 0.0;
  int cells = 0;
  for (int iy = 0; iy < map.cellsPerSide(); ++iy) {
    for (int ix = 0; ix < map.cellsPerSide(); ++ix) {
      const CellView c = map.cell(ix, iy);
      ASSERT_TRUE(c.known);
      sum_sq += (c.height - z) * (c.height - z);
      ++cells;
    }
  }
  // Without a gate the Kalman filter is the running mean, σ / sqrt(n). The 2.5-σ innovation gate drops
  // the samples that would pull a biased cell back, which raises the RMS: an independent Monte Carlo
  // of these rules (4·10⁵ cells, numpy) gives 1.056 σ / sqrt(n). Over 22 500 cells the RMS estimate
  // has a 0.5 % standard deviation; allow ±3 %.
  const double rms = std::sqrt(sum_sq / cells);
  EXPECT_GT(rms, 0.97 * 1.056 * sigma / std::sqrt(double(scans)));
  EXPECT_LT(rms, 1.03 * 1.056 * sigma / std::sqrt(double(scans)));
}

TEST(ElevationMap, PointVarianceIsTheSensorNoiseProjectedToHeight) {
  ElevationMap map;
  const Pose camera = forwardCamera(Vec3(0.1, 0.2, 0.5), 0.7, 0.4);
  const Vec3 p_optical(0.15, -0.1, 1.2);
  const double sigma_z = 0.006, lateral_per_m = 0.004;
  PointCloud cloud;
  cloud.points = {p_optical};
  cloud.depth_sigma = {sigma_z};
  cloud.lateral_sigma_per_m = lateral_per_m;
  map.fuse(cloud, camera);
  // J_s Σ_S J_sᵀ written out with explicit matrices.
  const Eigen::RowVector3d J = Eigen::RowVector3d(0, 0, 1) * camera.rotation;
  const double lat = lateral_per_m * p_optical.z();
  const Eigen::Vector3d diag(lat * lat, lat * lat, sigma_z * sigma_z);
  const double expected = (J * diag.asDiagonal() * J.transpose())(0, 0);
  ASSERT_GT(expected, map.config().min_variance);
  const Vec3 w = camera.apply(p_optical);
  EXPECT_NEAR(*map.height(w.x(), w.y()), w.z(), 1e-15);
  EXPECT_NEAR(*map.variance(w.x(), w.y()), expected, 1e-18);
}

TEST(ElevationMap, OutlierSpikeOnAnEstablishedCellIsRejected) {
  ElevationMap map;
  const double sigma = 0.01;
  const Pose camera = downwardCamera(0.0, 0.0, 1.0);
  for (int s = 0; s < 5; ++s) fuseTerrain(map, [](double, double) { return 0.0; }, sigma);
  const double x = 0.41, y = -0.23;
  const double variance = *map.variance(x, y);
  EXPECT_NEAR(variance, sigma * sigma / 5, 1e-15);

  map.fuse(cloudFromWorld({Vec3(x, y, 0.2)}, camera, sigma), camera);
  EXPECT_EQ(map.lastFuse().rejected, 1);
  EXPECT_EQ(map.lastFuse().fused, 0);
  EXPECT_EQ(*map.height(x, y), 0.0);
  EXPECT_NEAR(*map.variance(x, y), variance + map.config().multi_height_noise, 1e-18);

  // A point inside the gate is fused by the Kalman rule.
  const double v = *map.variance(x, y), vp = sigma * sigma, zp = 0.004;
  map.fuse(cloudFromWorld({Vec3(x, y, zp)}, camera, sigma), camera);
  EXPECT_EQ(map.lastFuse().fused, 1);
  EXPECT_NEAR(*map.height(x, y), v * zp / (v + vp), 1e-15);
  EXPECT_NEAR(*map.variance(x, y), v * vp / (v + vp), 1e-18);
}

TEST(ElevationMap, WithinOneScanTheHigherPointWinsAndALowerOneIsIgnored) {
  ElevationMap map;
  const Pose camera = downwardCamera(0.0, 0.0, 1.0);
  const double x = -0.51, y = 0.67, sigma_low = 0.005, sigma_high = 0.006;
  PointCloud cloud = cloudFromWorld({Vec3(x, y, 0.0)}, camera, sigma_low);
  const PointCloud high = cloudFromWorld({Vec3(x, y, 0.10), Vec3(x, y, 0.02)}, camera, sigma_high);
  cloud.points.insert(cloud.points.end(), high.points.begin(), high.points.end());
  cloud.depth_sigma.insert(cloud.depth_sigma.end(), high.depth_sigma.begin(), high.depth_sigma.end());
  map.fuse(cloud, camera);
  EXPECT_EQ(map.lastFuse().fused, 1);
  EXPECT_EQ(map.lastFuse().raised, 1);
  EXPECT_EQ(map.lastFuse().ignored_lower, 1);
  EXPECT_NEAR(*map.height(x, y), 0.10, 1e-15);
  EXPECT_NEAR(*map.variance(x, y), sigma_high * sigma_high, 1e-18);

  // Consistent points of one scan are fused: two equal-variance points average.
  ElevationMap fresh;
  fresh.fuse(cloudFromWorld({Vec3(x, y, 0.050), Vec3(x, y, 0.052)}, camera, sigma_low), camera);
  EXPECT_NEAR(*fresh.height(x, y), 0.051, 1e-15);
  EXPECT_NEAR(*fresh.variance(x, y), sigma_low * sigma_low / 2, 1e-18);

  // In a later scan the same disagreement is the old-cell rule: rejected, not raised.
  map.fuse(cloudFromWorld({Vec3(x, y, 0.25)}, camera, sigma_high), camera);
  EXPECT_EQ(map.lastFuse().rejected, 1);
  EXPECT_NEAR(*map.height(x, y), 0.10, 1e-15);
}

TEST(ElevationMap, MotionGrowsEveryVarianceUntilTheCellIsReinitialised) {
  ElevationMap map;
  const double sigma = 0.005;
  fuseTerrain(map, [](double, double) { return 0.05; }, sigma);
  const double q = map.config().motion_noise_per_m;
  map.addMotion(0.5);
  map.addMotion(0.25);
  EXPECT_NEAR(*map.variance(0.3, 0.3), sigma * sigma + 0.75 * q, 1e-18);
  EXPECT_NEAR(*map.variance(-1.2, 1.4), sigma * sigma + 0.75 * q, 1e-18);
  // A cell fused after the motion starts again from its Kalman posterior.
  const Pose camera = downwardCamera(0.0, 0.0, 1.0);
  map.fuse(cloudFromWorld({Vec3(0.31, 0.31, 0.05)}, camera, sigma), camera);
  const double v0 = sigma * sigma + 0.75 * q, vp = sigma * sigma;
  EXPECT_NEAR(*map.variance(0.31, 0.31), v0 * vp / (v0 + vp), 1e-18);
  map.addMotion(0.1);
  EXPECT_NEAR(*map.variance(0.31, 0.31), v0 * vp / (v0 + vp) + 0.1 * q, 1e-18);

  // Saturated at max_variance, the cell carries no information: the next point re-initialises it.
  map.addMotion(1000.0);
  EXPECT_EQ(*map.variance(0.3, 0.3), map.config().max_variance);
  map.fuse(cloudFromWorld({Vec3(0.3, 0.3, 0.4)}, camera, sigma), camera);
  EXPECT_NEAR(*map.height(0.3, 0.3), 0.4, 1e-15);
  EXPECT_NEAR(*map.variance(0.3, 0.3), sigma * sigma, 1e-18);

  EXPECT_THROW(map.addMotion(-0.1), std::invalid_argument);
  EXPECT_THROW(map.addMotion(std::nan("")), std::invalid_argument);
}

TEST(ElevationMap, RecenterKeepsWorldAnchoredHeightsAndClearsTheCellsThatLeave) {
  ElevationMap map;
  auto terrain = [](double x, double y) -> std::optional<double> { return 0.1 * std::sin(3.0 * x) + 0.05 * y; };
  fuseTerrain(map, terrain);
  const int n = map.cellsPerSide();
  EXPECT_EQ(n, 150);
  // Initially the map spans [-1.5, 1.5) in x and y.
  map.recenter(Vec3(0.5, -0.3, 0.4));
  const Vec3 robot_cell = map.cellCenter(n / 2, n / 2);
  EXPECT_NEAR(robot_cell.x(), 0.51, 1e-12);
  EXPECT_NEAR(robot_cell.y(), -0.29, 1e-12);
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const Vec3 c = map.cellCenter(ix, iy);
      const bool was_in_map = c.x() < 1.5 && c.y() > -1.5;
      ASSERT_EQ(map.known(ix, iy), was_in_map) << c.transpose();
      if (was_in_map) {
        ASSERT_NEAR(*map.height(c.x(), c.y()), *terrain(c.x(), c.y()), 1e-12);
      }
    }
  }
  EXPECT_FALSE(map.height(-1.2, 0.0));  // now outside: [-1.0, 2.0) x [-1.8, 1.2)
  // Back to the start: the strips that left are not resurrected.
  map.recenter(Vec3(0.0, 0.0, 0.0));
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const Vec3 c = map.cellCenter(ix, iy);
      const bool never_left = c.x() > -1.0 && c.y() < 1.2;
      ASSERT_EQ(map.known(ix, iy), never_left) << c.transpose();
    }
  }
  // A jump beyond the map length clears everything.
  map.recenter(Vec3(10.0, 0.0, 0.0));
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) ASSERT_FALSE(map.known(ix, iy));
  }
  EXPECT_THROW(map.recenter(Vec3(std::nan(""), 0.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(map.recenter(Vec3(0.0, 1e12, 0.0)), std::invalid_argument);
}

TEST(ElevationMap, QueriesOutsideTheMapOrOnUnknownCellsReturnNothing) {
  ElevationMap map;
  EXPECT_FALSE(map.height(0.0, 0.0));
  EXPECT_FALSE(map.variance(0.0, 0.0));
  EXPECT_FALSE(map.normal(0.0, 0.0));
  EXPECT_EQ(map.steppability(0.0, 0.0), 0.0);
  fuseTerrain(map, [](double x, double) -> std::optional<double> {
    if (x > 0.5) return std::nullopt;
    return 0.0;
  });
  map.updateSurface();
  EXPECT_TRUE(map.height(0.0, 0.0));
  EXPECT_TRUE(map.normal(0.0, 0.0));
  EXPECT_GT(map.steppability(0.0, 0.0), 0.0);
  EXPECT_FALSE(map.height(0.8, 0.0));  // never observed
  EXPECT_EQ(map.steppability(0.8, 0.0), 0.0);
  for (const double x : {1.5001, 3.0, -1.5001, std::nan(""), kInf, -kInf}) {
    EXPECT_FALSE(map.height(x, 0.0)) << x;
    EXPECT_FALSE(map.height(0.0, x)) << x;
    EXPECT_FALSE(map.variance(x, 0.0)) << x;
    EXPECT_FALSE(map.normal(x, 0.0)) << x;
    EXPECT_EQ(map.steppability(x, 0.0), 0.0) << x;
    EXPECT_FALSE(map.cellAt(x, 0.0)) << x;
  }
  EXPECT_TRUE(map.height(-1.4999, 0.0));  // the map is [-1.5, 1.5) square
  EXPECT_THROW(map.cell(-1, 0), std::out_of_range);
  EXPECT_THROW(map.cellCenter(0, 150), std::out_of_range);
  EXPECT_THROW(map.known(150, 3), std::out_of_range);
}

TEST(ElevationMap, InvalidPointsAreCountedAndMalformedInputThrows) {
  ElevationMap map;
  const Pose camera = downwardCamera(0.0, 0.0, 1.0);
  PointCloud cloud = cloudFromWorld({Vec3(0.1, 0.1, 0.0), Vec3(0.2, 0.1, 0.0), Vec3(5.0, 0.0, 0.0)}, camera, 0.01);
  cloud.points.push_back(Vec3(std::nan(""), 0.0, 1.0));
  cloud.depth_sigma.push_back(0.01);
  cloud.points.push_back(Vec3(0.0, 0.0, -1.0));  // behind the camera
  cloud.depth_sigma.push_back(0.01);
  cloud.depth_sigma[1] = 0.0;  // no noise model: unusable
  map.fuse(cloud, camera);
  EXPECT_EQ(map.lastFuse().points, 5);
  EXPECT_EQ(map.lastFuse().fused, 1);
  EXPECT_EQ(map.lastFuse().outside, 1);
  EXPECT_EQ(map.lastFuse().invalid, 3);
  EXPECT_TRUE(map.height(0.1, 0.1));
  EXPECT_FALSE(map.height(0.2, 0.1));
  // A finite but absurd sigma (its variance overflows) must not turn a known cell into NaN.
  PointCloud absurd = cloudFromWorld({Vec3(0.1, 0.1, 0.0)}, camera, 1e200);
  map.fuse(absurd, camera);
  EXPECT_EQ(map.lastFuse().invalid, 1);
  EXPECT_EQ(*map.height(0.1, 0.1), 0.0);
  EXPECT_NEAR(*map.variance(0.1, 0.1), 1e-4, 1e-18);

  auto expectThrowNaming = [&](const PointCloud& c, const Pose& p, const std::string& what) {
    try {
      map.fuse(c, p);
      ADD_FAILURE() << "no exception for " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  PointCloud short_sigma = cloud;
  short_sigma.depth_sigma.pop_back();
  expectThrowNaming(short_sigma, camera, "depth_sigma");
  PointCloud bad_time = cloud;
  bad_time.time = std::nan("");
  expectThrowNaming(bad_time, camera, "cloud.time");
  PointCloud bad_lateral = cloud;
  bad_lateral.lateral_sigma_per_m = -0.1;
  expectThrowNaming(bad_lateral, camera, "lateral_sigma_per_m");
  Pose bad_pose = camera;
  bad_pose.position.x() = kInf;
  expectThrowNaming(cloud, bad_pose, "camera_world");
  bad_pose = camera;
  bad_pose.rotation *= 1.01;
  expectThrowNaming(cloud, bad_pose, "rotation");
  bad_pose = camera;
  bad_pose.rotation.col(0) *= -1.0;  // a reflection
  expectThrowNaming(cloud, bad_pose, "rotation");
}

TEST(ElevationMap, ConfigValidationNamesTheField) {
  auto expectRejected = [](const std::function<void(ElevationMapSettings&)>& edit, const std::string& field) {
    ElevationMapSettings config;
    edit(config);
    try {
      ElevationMap map(config);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("ElevationMapSettings." + field));
    }
  };
  const double nan = std::nan("");
  expectRejected([](auto& c) { c.resolution = 0.0; }, "resolution");
  expectRejected([&](auto& c) { c.resolution = nan; }, "resolution");
  expectRejected([](auto& c) { c.length = -3.0; }, "length");
  expectRejected([](auto& c) { c.length = 3.01; }, "length");  // not a whole number of cells
  expectRejected([](auto& c) { c.length = 0.04; }, "length");  // fewer than 3 cells
  expectRejected([](auto& c) { c.length = 100.0; }, "length"); // 5000 cells per side
  expectRejected([](auto& c) { c.min_variance = 0.0; }, "min_variance");
  expectRejected([](auto& c) { c.max_variance = 1e-6; }, "max_variance");
  expectRejected([&](auto& c) { c.max_variance = kInf; }, "max_variance");
  expectRejected([](auto& c) { c.mahalanobis_threshold = 0.0; }, "mahalanobis_threshold");
  expectRejected([](auto& c) { c.multi_height_noise = -1e-9; }, "multi_height_noise");
  expectRejected([&](auto& c) { c.motion_noise_per_m = nan; }, "motion_noise_per_m");
  expectRejected([](auto& c) { c.normal_radius = 0.01; }, "normal_radius");
  expectRejected([](auto& c) { c.normal_radius = 1.0; }, "normal_radius");
  expectRejected([](auto& c) { c.max_slope = 0.0; }, "max_slope");
  expectRejected([](auto& c) { c.max_slope = 1.6; }, "max_slope");
  expectRejected([](auto& c) { c.max_roughness = 0.0; }, "max_roughness");
  expectRejected([](auto& c) { c.edge_height = -0.03; }, "edge_height");
  expectRejected([](auto& c) { c.min_edge_distance = -0.01; }, "min_edge_distance");
  expectRejected([](auto& c) { c.min_edge_distance = 0.2; }, "min_edge_distance");
  expectRejected([](auto& c) { c.max_edge_distance = 0.01; }, "max_edge_distance");
  expectRejected([](auto& c) { c.min_normal_support = 0.0; }, "min_normal_support");
  expectRejected([](auto& c) { c.min_normal_support = 1.5; }, "min_normal_support");
  EXPECT_NO_THROW({ ElevationMap map{ElevationMapSettings{}}; });
  ElevationMapSettings odd;
  odd.resolution = 0.03;
  odd.length = 2.97;  // 99 cells
  EXPECT_EQ(ElevationMap(odd).cellsPerSide(), 99);
}

// ---------------------------------------------------------------------------------------------------
// Surface

TEST(ElevationMap, StepEdgesAndTheirBandAreNotSteppableTreadsAre) {
  ElevationMap map;
  fuseTerrain(map, stepTerrain);
  map.updateSurface();
  const ElevationMapSettings& k = map.config();
  const int n = map.cellsPerSide();
  int steppable_cells = 0;
  for (int iy = 0; iy < n; ++iy) {
    for (int ix = 0; ix < n; ++ix) {
      const Vec3 c = map.cellCenter(ix, iy);
      const CellView v = map.cell(ix, iy);
      // The two cell columns on either side of the riser are the edge.
      EXPECT_EQ(v.edge, std::abs(c.x() - kStepX) < k.resolution) << c.transpose();
      const double to_edge = std::max(0.0, std::abs(c.x() - kStepX) - 0.5 * k.resolution);
      if (to_edge < k.min_edge_distance) {
        EXPECT_EQ(v.steppability, 0.0) << c.transpose();
      } else {
        EXPECT_NEAR(v.edge_distance, std::min(to_edge, k.max_edge_distance), 1e-12) << c.transpose();
      }
      const bool disc_inside = std::min({c.x(), c.y(), -c.x(), -c.y()}) + 1.5 > k.normal_radius;
      if (to_edge > k.min_edge_distance + k.normal_radius && disc_inside) {
        // Flat tread: vertical normal, no roughness, full score.
        EXPECT_NEAR(v.steppability, 1.0, 1e-9) << c.transpose();
        expectVecNear(v.normal, Vec3::UnitZ(), 1e-9);
        EXPECT_NEAR(v.height, c.x() < kStepX ? 0.0 : kRise, 1e-15);
      }
      steppable_cells += v.steppability > 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(steppable_cells, n * (n - 12));
  EXPECT_EQ(map.steppability(kStepX - 0.01, 0.0), 0.0);
  EXPECT_EQ(map.steppability(kStepX + 0.01, 0.0), 0.0);
  EXPECT_GT(map.steppability(kStepX + 0.2, 0.0), 0.99);
}

TEST(ElevationMap, NormalOfASlopedPlaneIsExact) {
  for (const auto& [a, b] : {std::pair{0.2, -0.1}, std::pair{-0.05, 0.3}, std::pair{0.6, 0.0}, std::pair{1.2, 0.0}}) {
    ElevationMap map;
    fuseTerrain(map, [a = a, b = b](double x, double y) -> std::optional<double> { return a * x + b * y + 0.05; });
    map.updateSurface();
    const Vec3 expected = Vec3(-a, -b, 1.0).normalized();
    const double slope = std::atan(std::hypot(a, b));
    const bool steppable = slope < map.config().max_slope;
    for (const Vec3& probe : {Vec3(0.0, 0.0, 0), Vec3(0.73, -0.41, 0), Vec3(-1.1, 1.2, 0)}) {
      const std::optional<Vec3> normal = map.normal(probe.x(), probe.y());
      ASSERT_TRUE(normal);
      // Exact plane points: only round-off separates PCA from the analytic normal (the brief asks 1e-3).
      EXPECT_LT((*normal - expected).norm(), 1e-9) << "slope (" << a << ", " << b << ")";
      if (steppable) {
        EXPECT_NEAR(map.steppability(probe.x(), probe.y()), 1.0 - slope / map.config().max_slope, 1e-9);
      } else {
        EXPECT_EQ(map.steppability(probe.x(), probe.y()), 0.0);
      }
    }
  }
}

TEST(ElevationMap, SurfaceLayersMatchABruteForceReference) {
  for (unsigned seed : {1u, 2u, 3u}) {
    ElevationMap map;
    fuseTerrain(map, randomTerrain(seed), 0.002);
    map.updateSurface();
    const ElevationMapSettings& k = map.config();
    const int n = map.cellsPerSide();
    std::vector<std::pair<int, int>> edges;
    for (int iy = 0; iy < n; ++iy) {
      for (int ix = 0; ix < n; ++ix) {
        if (referenceEdge(map, ix, iy)) edges.emplace_back(ix, iy);
      }
    }
    ASSERT_GT(edges.size(), 50u) << "the terrain should have block edges";
    int compared_normals = 0, steppable = 0, known = 0;
    for (int iy = 0; iy < n; ++iy) {
      for (int ix = 0; ix < n; ++ix) {
        const CellView v = map.cell(ix, iy);
        if (!v.known) continue;
        ++known;
        ASSERT_EQ(v.edge, referenceEdge(map, ix, iy)) << ix << ", " << iy;
        double edge_distance = k.max_edge_distance;
        for (const auto& [ex, ey] : edges) {
          edge_distance = std::min(edge_distance, std::hypot(ex - ix, ey - iy) * k.resolution);
        }
        ASSERT_NEAR(v.edge_distance, edge_distance, 1e-12) << ix << ", " << iy;
        const ReferenceSurface ref = referencePca(map, ix, iy);
        ASSERT_EQ(v.has_normal, ref.has_normal) << ix << ", " << iy;
        if (ref.has_normal) {
          EXPECT_NEAR(v.roughness, ref.roughness, 1e-9) << ix << ", " << iy;
          if (ref.eigen_gap > 1e-4) {  // the normal is well conditioned
            EXPECT_LT((v.normal - ref.normal).norm(), 1e-6) << ix << ", " << iy;
            ++compared_normals;
          }
        }
        const double ref_slope = std::acos(std::min(1.0, ref.normal.z()));
        const bool ref_steppable = ref.has_normal && !v.edge && edge_distance >= k.min_edge_distance &&
                                   ref_slope < k.max_slope && ref.roughness < k.max_roughness;
        const double expected =
            ref_steppable ? std::min(1.0 - ref_slope / k.max_slope, 1.0 - ref.roughness / k.max_roughness) : 0.0;
        ASSERT_NEAR(v.steppability, expected, 1e-6) << ix << ", " << iy;
        steppable += v.steppability > 0.0 ? 1 : 0;
      }
    }
    EXPECT_GT(compared_normals, known / 2);
    EXPECT_GT(steppable, known / 3);
    EXPECT_LT(steppable, known);
  }
}

void expectSameSurface(const ElevationMap& a, const ElevationMap& b) {
  for (int iy = 0; iy < a.cellsPerSide(); ++iy) {
    for (int ix = 0; ix < a.cellsPerSide(); ++ix) {
      const CellView u = a.cell(ix, iy), v = b.cell(ix, iy);
      ASSERT_EQ(u.known, v.known);
      ASSERT_EQ(u.has_normal, v.has_normal) << ix << ", " << iy;
      ASSERT_EQ(u.edge, v.edge) << ix << ", " << iy;
      ASSERT_EQ(u.normal, v.normal) << ix << ", " << iy;
      ASSERT_EQ(u.roughness, v.roughness) << ix << ", " << iy;
      ASSERT_EQ(u.edge_distance, v.edge_distance) << ix << ", " << iy;
      ASSERT_EQ(u.steppability, v.steppability) << ix << ", " << iy;
    }
  }
}

TEST(ElevationMap, IncrementalSurfaceUpdateEqualsAFullRecompute) {
  ElevationMap map;
  const Staircase stairs;
  std::mt19937 rng(11);
  // Walk towards the stairs and turn a little: frames ahead, strips leaving behind and to the side.
  for (int frame = 0; frame < 25; ++frame) {
    const Vec3 robot(0.06 * frame, 0.013 * frame, 0.0);
    map.recenter(robot);
    map.addMotion(0.06);
    const Pose camera = forwardCamera(robot + Vec3(0.25, 0.0, 0.30), 0.52, 0.05 * std::sin(frame));
    map.fuse(stairFrame(stairs, camera, 106, 60, rng), camera);
    map.updateSurface();
    if (frame % 6 == 5) {
      ElevationMap reference = map;
      reference.recomputeSurface();
      expectSameSurface(map, reference);
    }
  }
}

TEST(ElevationMap, StaircaseSeenByADepthCameraIsMappedAccurately) {
  ElevationMap map;
  const Staircase stairs;
  std::mt19937 rng(5);
  // Approach at 0.6 m/s with a 10 Hz camera (6 cm per frame), 0.30 m above the floor, 30° down.
  Vec3 robot(-0.6, 0.0, 0.0);
  for (int frame = 0; frame < 10; ++frame) {
    robot.x() += 0.06;
    map.recenter(robot);
    map.addMotion(0.06);
    const Pose camera = forwardCamera(robot + Vec3(0.25, 0.0, 0.30), 30.0 * kPi / 180.0);
    const PointCloud cloud = stairFrame(stairs, camera, 106, 60, rng);
    map.fuse(cloud, camera);
  }
  map.updateSurface();
  // Height error of the known cells within 1.5 m of the robot; cells touching a riser are reported
  // separately (a cell straddling the riser rightly takes the nosing height).
  const double res = map.config().resolution;
  double tread_sq = 0.0, all_sq = 0.0;
  int tread_cells = 0, all_cells = 0;
  for (int iy = 0; iy < map.cellsPerSide(); ++iy) {
    for (int ix = 0; ix < map.cellsPerSide(); ++ix) {
      const CellView v = map.cell(ix, iy);
      const Vec3 c = map.cellCenter(ix, iy);
      if (!v.known || std::hypot(c.x() - robot.x(), c.y() - robot.y()) > 1.5) continue;
      const double error = v.height - stairs.heightAt(c.x());
      all_sq += error * error;
      ++all_cells;
      bool near_riser = false;
      for (int s = 0; s < stairs.steps; ++s) {
        near_riser |= std::abs(c.x() - (stairs.first_riser + s * stairs.tread)) < 1.5 * res;
      }
      if (near_riser) continue;
      tread_sq += error * error;
      ++tread_cells;
    }
  }
  const double tread_rms = std::sqrt(tread_sq / tread_cells), all_rms = std::sqrt(all_sq / all_cells);
  std::cout << "[ stairs   ] height RMS error within 1.5 m: " << tread_rms * 1e3 << " mm over " << tread_cells
            << " tread cells, " << all_rms * 1e3 << " mm over all " << all_cells << " known cells\n";
  RecordProperty("tread_rms_mm", std::to_string(tread_rms * 1e3));
  RecordProperty("all_rms_mm", std::to_string(all_rms * 1e3));
  ASSERT_GT(tread_cells, 1000);
  // No worse than one raw D435 measurement at 1.5 m (σ_z = 1.5² · 0.08 / (447 · 0.05) = 8 mm).
  EXPECT_LT(tread_rms, 1.5 * 1.5 * 0.08 / (447.0 * 0.05));

  // The first riser (x = 0.6) is seen head-on: no landing within min_edge_distance of it, the middle
  // of the first tread is steppable.
  const double riser = stairs.first_riser;
  int first_tread_known = 0, first_tread_steppable = 0;
  for (double y = -0.2; y <= 0.2; y += res) {
    for (double x = riser - 0.2; x < riser + 0.2; x += 0.5 * res) {
      if (std::abs(x - riser) < map.config().min_edge_distance - res && map.height(x, y)) {
        EXPECT_EQ(map.steppability(x, y), 0.0) << x << ", " << y;
      }
    }
    for (double x = riser + 0.15; x < riser + 0.45; x += res) {
      if (!map.normal(x, y)) continue;
      ++first_tread_known;
      first_tread_steppable += map.steppability(x, y) > 0.0 ? 1 : 0;
    }
  }
  EXPECT_GT(first_tread_known, 100);
  EXPECT_GT(first_tread_steppable, 0.9 * first_tread_known);
}

// ---------------------------------------------------------------------------------------------------
// Foothold search

// Exhaustive: every cell of the map, scored by the header formula.
FootholdChoice bruteForceFoothold(const ElevationMap& map, double nx, double ny, const FootholdSearchSettings& k,
                                  const std::optional<std::pair<Vec3, double>>& region) {
  auto inRegion = [&](double x, double y) {
    return !region || std::hypot(x - region->first.x(), y - region->first.y()) <= region->second;
  };
  double lowest = kInf;  // the lowest steppable cell of the region: the floor of the height term
  for (int iy = 0; iy < map.cellsPerSide(); ++iy) {
    for (int ix = 0; ix < map.cellsPerSide(); ++ix) {
      const Vec3 c = map.cellCenter(ix, iy);
      const CellView v = map.cell(ix, iy);
      if (std::hypot(c.x() - nx, c.y() - ny) <= k.search_radius && v.known && v.steppability > 0.0 &&
          inRegion(c.x(), c.y()))
        lowest = std::min(lowest, v.height);
    }
  }
  auto cost = [&](const CellView& v, double d) {
    const double above = k.height_weight > 0.0 && lowest < kInf ? std::max(0.0, v.height - lowest) : 0.0;
    return k.distance_weight * d + k.slope_weight * v.slope +
           k.edge_weight * std::max(0.0, k.edge_clearance - v.edge_distance) + k.height_weight * above;
  };
  FootholdChoice best;
  best.position_world = Vec3(nx, ny, 0.0);
  best.score = kInf;
  CellView nominal;
  if (auto index = map.cellAt(nx, ny)) nominal = map.cell(index->ix, index->iy);
  best.known = nominal.known;
  if (nominal.steppability > 0.0 && inRegion(nx, ny)) {
    best.steppable = true;
    best.score = cost(nominal, 0.0);
    best.position_world.z() = nominal.height;
    best.normal_world = nominal.normal;
  }
  double nearest = kInf, nearest_height = 0.0;
  for (int iy = 0; iy < map.cellsPerSide(); ++iy) {
    for (int ix = 0; ix < map.cellsPerSide(); ++ix) {
      const Vec3 c = map.cellCenter(ix, iy);
      const double d = std::hypot(c.x() - nx, c.y() - ny);
      const CellView v = map.cell(ix, iy);
      if (d > k.search_radius || !v.known) continue;
      best.known = true;
      if (d < nearest) nearest = d, nearest_height = v.height;
      if (v.steppability > 0.0 && inRegion(c.x(), c.y()) && cost(v, d) < best.score) {
        best.steppable = true;
        best.adjusted = true;
        best.score = cost(v, d);
        best.position_world = c;
        best.normal_world = v.normal;
      }
    }
  }
  if (!best.steppable && best.known) {
    best.position_world.z() = nominal.known ? nominal.height : nearest_height;
    if (nominal.has_normal) best.normal_world = nominal.normal;
  }
  return best;
}

TEST(FootholdSearch, MatchesAnExhaustiveScorerOnRandomMaps) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-1.7, 1.7), weight(0.0, 2.0), unit(0.0, 1.0);
  int adjusted = 0, kept = 0, fallbacks = 0, unknown = 0;
  for (unsigned seed : {4u, 5u}) {
    ElevationMap map;
    fuseTerrain(map, randomTerrain(seed), 0.002);
    map.updateSurface();
    for (int trial = 0; trial < 400; ++trial) {
      FootholdSearchSettings k;
      k.search_radius = 0.02 + 0.15 * unit(rng);
      k.distance_weight = weight(rng);
      k.slope_weight = 0.2 * weight(rng);
      k.edge_weight = weight(rng);
      k.edge_clearance = 0.1 * unit(rng);
      if (trial % 2 == 0) k.height_weight = 5.0 * unit(rng);
      const double nx = pos(rng), ny = pos(rng);
      std::optional<std::pair<Vec3, double>> region;
      if (trial % 3 == 0) {
        const Vec3 centre(nx + 0.1 * (unit(rng) - 0.5), ny + 0.1 * (unit(rng) - 0.5), 0.3);
        region = std::pair{centre, 0.12 * unit(rng)};
      }
      const FootholdChoice got = searchFoothold(map, nx, ny, k, region);
      const FootholdChoice want = bruteForceFoothold(map, nx, ny, k, region);
      ASSERT_EQ(got.known, want.known) << trial;
      ASSERT_EQ(got.steppable, want.steppable) << trial;
      ASSERT_EQ(got.adjusted, want.adjusted) << trial;
      if (got.steppable) {
        ASSERT_NEAR(got.score, want.score, 1e-12) << trial;  // same formula, same minimum
      } else {
        ASSERT_EQ(got.score, kInf) << trial;
        ASSERT_EQ(want.score, kInf) << trial;
      }
      if (got.steppable) {
        // Ties aside, the same location; in any case one whose own cost is the optimum.
        const std::optional<CellIndex> index = map.cellAt(got.position_world.x(), got.position_world.y());
        ASSERT_TRUE(index);
        EXPECT_GT(map.cell(index->ix, index->iy).steppability, 0.0);
        EXPECT_NEAR(got.position_world.z(), map.cell(index->ix, index->iy).height, 1e-15);
        EXPECT_LE(std::hypot(got.position_world.x() - nx, got.position_world.y() - ny), k.search_radius + 1e-12);
        if (region) {
          EXPECT_LE(std::hypot(got.position_world.x() - region->first.x(), got.position_world.y() - region->first.y()),
                    region->second + 1e-12);
        }
        expectVecNear(got.position_world, want.position_world, 1e-12);
      } else {
        expectVecNear(got.position_world, want.position_world, 0.0);
        EXPECT_EQ(got.score, kInf);
      }
      expectVecNear(got.normal_world, want.normal_world, 0.0);
      adjusted += got.adjusted ? 1 : 0;
      kept += got.steppable && !got.adjusted ? 1 : 0;
      fallbacks += got.known && !got.steppable ? 1 : 0;
      unknown += got.known ? 0 : 1;
    }
  }
  // Every branch was exercised.
  EXPECT_GT(adjusted, 50);
  EXPECT_GT(kept, 50);
  EXPECT_GT(fallbacks, 5);
  EXPECT_GT(unknown, 5);
}

TEST(FootholdSearch, ANominalFootholdOnAStairEdgeMovesOntoATread) {
  ElevationMap map;
  fuseTerrain(map, stepTerrain);
  map.updateSurface();
  const FootholdSearchSettings k;
  for (const double nx : {kStepX - 0.03, kStepX - 0.005, kStepX, kStepX + 0.005, kStepX + 0.03}) {
    const FootholdChoice choice = searchFoothold(map, nx, 0.105, k);
    ASSERT_TRUE(choice.known && choice.steppable && choice.adjusted) << nx;
    const Vec3& p = choice.position_world;
    EXPECT_LE(std::hypot(p.x() - nx, p.y() - 0.105), k.search_radius);
    const CellView v = map.cell(map.cellAt(p.x(), p.y())->ix, map.cellAt(p.x(), p.y())->iy);
    EXPECT_GE(v.edge_distance, map.config().min_edge_distance);
    EXPECT_GE(std::abs(p.x() - kStepX), map.config().min_edge_distance);
    EXPECT_NEAR(p.z(), p.x() < kStepX ? 0.0 : kRise, 1e-15);
    expectVecNear(choice.normal_world, Vec3::UnitZ(), 1e-9);
    // The foot moves straight away from the edge, onto the tread on the nominal's side.
    EXPECT_NEAR(p.y(), 0.11, 1e-12);  // the centre of the nominal's cell row
    if (nx != kStepX) {
      EXPECT_EQ(p.x() < kStepX, nx < kStepX) << nx;
    }
    std::cout << "[ edge     ] nominal x " << nx << " -> " << p.x() << " (z " << p.z() << ", cost " << choice.score
              << ")\n";
  }
  // On the tread, away from the edge, the nominal is kept exactly.
  const FootholdChoice tread = searchFoothold(map, kStepX + 0.3, -0.2, k);
  EXPECT_TRUE(tread.steppable);
  EXPECT_FALSE(tread.adjusted);
  expectVecNear(tread.position_world, Vec3(kStepX + 0.3, -0.2, kRise), 1e-15);
  EXPECT_NEAR(tread.score, 0.0, 1e-6);  // slope_weight * acos(1 - round-off)
}

TEST(FootholdSearch, TheKinematicRegionIsRespected) {
  ElevationMap map;
  fuseTerrain(map, stepTerrain);
  map.updateSurface();
  const FootholdSearchSettings k;
  // Unconstrained, a nominal just below the edge steps back onto the floor ...
  const FootholdChoice free_choice = searchFoothold(map, kStepX - 0.01, 0.0, k);
  ASSERT_TRUE(free_choice.steppable);
  EXPECT_LT(free_choice.position_world.x(), kStepX);
  // ... but if the leg cannot reach back, it goes up onto the tread inside the region.
  const std::pair<Vec3, double> region{Vec3(kStepX + 0.1, 0.0, 0.5), 0.06};
  const FootholdChoice choice = searchFoothold(map, kStepX - 0.01, 0.0, k, region);
  ASSERT_TRUE(choice.steppable && choice.adjusted);
  EXPECT_LE(std::hypot(choice.position_world.x() - region.first.x(), choice.position_world.y()), region.second);
  EXPECT_NEAR(choice.position_world.z(), kRise, 1e-15);
  // A region with nothing steppable: the nominal with the map height, flagged.
  const FootholdChoice none = searchFoothold(map, kStepX + 0.005, 0.0, k, std::pair{Vec3(kStepX, 0.0, 0.0), 0.03});
  EXPECT_TRUE(none.known);
  EXPECT_FALSE(none.steppable);
  EXPECT_FALSE(none.adjusted);
  expectVecNear(none.position_world, Vec3(kStepX + 0.005, 0.0, kRise), 1e-15);
  EXPECT_EQ(none.score, kInf);
}

// Flat walking among loose objects: the top of a box is steppable, but with a height weight a landing
// on the floor nearby wins; without one (the default, for stairs) the foot stays on top.
TEST(FootholdSearch, AHeightWeightPrefersTheFloorToTheTopOfAnObject) {
  // The whole scene 0.2 m up: the term counts the height above the lowest steppable cell, not above z = 0.
  constexpr double kFloor = 0.2;
  ElevationMap map;
  fuseTerrain(map, [](double x, double y) { return std::optional<double>(*stepTerrain(x, y) + kFloor); });
  map.updateSurface();
  FootholdSearchSettings k;
  k.search_radius = 0.2;
  const double nx = kStepX + 0.08;  // on the raised side, clear of its edge band
  const FootholdChoice on_top = searchFoothold(map, nx, 0.0, k);
  ASSERT_TRUE(on_top.steppable);
  EXPECT_FALSE(on_top.adjusted);
  EXPECT_NEAR(on_top.position_world.z(), kFloor + kRise, 1e-12);
  k.height_weight = 3.0;
  const FootholdChoice floor = searchFoothold(map, nx, 0.0, k);
  ASSERT_TRUE(floor.steppable && floor.adjusted);
  EXPECT_NEAR(floor.position_world.z(), kFloor, 1e-12);
  EXPECT_LE(floor.position_world.x(), kStepX - map.config().min_edge_distance);
  EXPECT_LE(std::hypot(floor.position_world.x() - nx, floor.position_world.y()), k.search_radius + 1e-12);
  // Too far to reach the floor within the radius: the top it is.
  const FootholdChoice far = searchFoothold(map, kStepX + 0.4, 0.0, k);
  ASSERT_TRUE(far.steppable);
  EXPECT_FALSE(far.adjusted);
  EXPECT_NEAR(far.position_world.z(), kFloor + kRise, 1e-12);
}

TEST(FootholdSearch, AnUnknownMapKeepsTheNominal) {
  ElevationMap map;
  const FootholdChoice choice = searchFoothold(map, 0.2, -0.1, FootholdSearchSettings{});
  EXPECT_FALSE(choice.known);
  EXPECT_FALSE(choice.adjusted);
  EXPECT_FALSE(choice.steppable);
  expectVecNear(choice.position_world, Vec3(0.2, -0.1, 0.0), 0.0);
  expectVecNear(choice.normal_world, Vec3::UnitZ(), 0.0);
  // Far outside the map too.
  EXPECT_FALSE(searchFoothold(map, 1e6, -1e6, FootholdSearchSettings{}).known);
}

TEST(FootholdSearch, ConfigAndInputValidation) {
  ElevationMap map;
  auto expectRejected = [&](const std::function<void(FootholdSearchSettings&)>& edit, const std::string& field) {
    FootholdSearchSettings k;
    edit(k);
    try {
      searchFoothold(map, 0.0, 0.0, k);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr(field));
    }
  };
  expectRejected([](auto& k) { k.search_radius = 0.0; }, "search_radius");
  expectRejected([](auto& k) { k.search_radius = 5.0; }, "search_radius");
  expectRejected([](auto& k) { k.distance_weight = -1.0; }, "distance_weight");
  expectRejected([](auto& k) { k.slope_weight = std::nan(""); }, "slope_weight");
  expectRejected([](auto& k) { k.edge_weight = -kInf; }, "edge_weight");
  expectRejected([](auto& k) { k.edge_clearance = -0.01; }, "edge_clearance");
  expectRejected([](auto& k) { k.height_weight = -1.0; }, "height_weight");
  expectRejected([](auto& k) { k.edge_clearance = 0.2; }, "max_edge_distance");  // beyond the map's horizon
  EXPECT_THROW(searchFoothold(map, std::nan(""), 0.0, FootholdSearchSettings{}), std::invalid_argument);
  EXPECT_THROW(searchFoothold(map, 0.0, kInf, FootholdSearchSettings{}), std::invalid_argument);
  EXPECT_THROW(searchFoothold(map, 0.0, 0.0, FootholdSearchSettings{}, std::pair{Vec3(0, 0, 0), -1.0}),
               std::invalid_argument);
  EXPECT_THROW(searchFoothold(map, 0.0, 0.0, FootholdSearchSettings{}, std::pair{Vec3(std::nan(""), 0, 0), 1.0}),
               std::invalid_argument);
  EXPECT_NO_THROW(validate(FootholdSearchSettings{}));
}

// ---------------------------------------------------------------------------------------------------
// Terrain along a swing

TEST(MaxHeightAlong, FindsTheStepBetweenLiftOffAndLanding) {
  ElevationMap map;
  EXPECT_FALSE(maxHeightAlong(map, Vec3(0, 0, 0), Vec3(0.5, 0, 0)));
  fuseTerrain(map, stepTerrain);
  EXPECT_NEAR(*maxHeightAlong(map, Vec3(0.0, 0.1, 0.02), Vec3(0.6, 0.1, 0.15)), kRise, 1e-15);
  EXPECT_NEAR(*maxHeightAlong(map, Vec3(0.6, -0.3, 0.0), Vec3(0.0, 0.3, 0.0)), kRise, 1e-15);
  EXPECT_EQ(*maxHeightAlong(map, Vec3(0.0, 0.1, 0.0), Vec3(0.28, 0.1, 0.0)), 0.0);
  EXPECT_EQ(*maxHeightAlong(map, Vec3(0.29, 0.0, 0.0), Vec3(0.29, 0.0, 0.0)), 0.0);  // a point
  EXPECT_NEAR(*maxHeightAlong(map, Vec3(0.0, 0.0, 0.0), Vec3(0.305, 0.0, 0.0)), kRise, 1e-15);  // ends on the tread
  EXPECT_NEAR(*maxHeightAlong(map, Vec3(-5.0, 0.0, 0.0), Vec3(5.0, 0.0, 0.0)), kRise, 1e-15);  // clipped to the map
  EXPECT_FALSE(maxHeightAlong(map, Vec3(2.0, 2.0, 0.0), Vec3(3.0, -2.0, 0.0)));       // outside
  EXPECT_THROW(maxHeightAlong(map, Vec3(std::nan(""), 0, 0), Vec3(0, 0, 0)), std::invalid_argument);
  EXPECT_THROW(maxHeightAlong(map, Vec3(0, 0, 0), Vec3(0, kInf, 0)), std::invalid_argument);
}

TEST(MaxHeightAlong, MatchesDenseSamplingOnRandomMaps) {
  ElevationMap map;
  fuseTerrain(map, randomTerrain(9), 0.002);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> pos(-1.8, 1.8), step(-0.4, 0.4);
  for (int trial = 0; trial < 150; ++trial) {
    const Vec3 a(pos(rng), pos(rng), 0.0);
    const Vec3 b = trial % 10 == 0 ? a + Vec3(step(rng), 0.0, 0.0) : a + Vec3(step(rng), step(rng), 0.0);
    std::optional<double> want;
    const int samples = 100000;
    for (int s = 0; s <= samples; ++s) {
      const Vec3 p = a + (b - a) * (double(s) / samples);
      if (const std::optional<double> h = map.height(p.x(), p.y())) want = want ? std::max(*want, *h) : *h;
    }
    const std::optional<double> got = maxHeightAlong(map, a, b);
    ASSERT_EQ(got.has_value(), want.has_value()) << trial;
    if (got) {
      ASSERT_EQ(*got, *want) << trial;
    }
  }
}

}  // namespace
}  // namespace quietstep::perception
