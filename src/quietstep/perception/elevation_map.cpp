#include "quietstep/perception/elevation_map.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace quietstep::perception {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxCellsPerSide = 1000;  // 10⁶ cells: far beyond a robot-centric map
constexpr int kMaxDiscCells = 20;       // bound of normal_radius and max_edge_distance, in cells
constexpr double kMaxCoordinate = 1e9;  // m; keeps world cell indices exact in doubles
constexpr double kOrthonormalTolerance = 1e-6;

[[noreturn]] void throwInvalid(const std::string& what, double value, const std::string& rule) {
  std::ostringstream msg;
  msg.precision(17);
  msg << what << " = " << value << " is invalid (" << rule << ")";
  throw std::invalid_argument(msg.str());
}

// The negated comparisons below also reject NaN. Names are plain C strings so that a passing check
// allocates nothing (fuse, recenter and addMotion run in the control loop).
void requirePositive(const std::string& what, double value) {
  if (!(std::isfinite(value) && value > 0.0)) throwInvalid(what, value, "must be finite and > 0");
}

void requireNonNegative(const char* what, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) throwInvalid(what, value, "must be finite and >= 0");
}

void requireRange(const std::string& what, double value, double min, double max, const std::string& rule) {
  if (!(std::isfinite(value) && value >= min && value <= max)) throwInvalid(what, value, rule);
}

std::int64_t positiveModulo(std::int64_t a, int n) {
  const std::int64_t r = a % n;
  return r < 0 ? r + n : r;
}

void validatePose(const Pose& pose) {
  if (!pose.rotation.allFinite() || !pose.position.allFinite()) {
    throw std::invalid_argument("ElevationMap::fuse: camera_world pose is not finite");
  }
  const double orthonormal_error = (pose.rotation.transpose() * pose.rotation - Mat3::Identity()).cwiseAbs().maxCoeff();
  if (orthonormal_error > kOrthonormalTolerance || pose.rotation.determinant() < 0.0) {
    throw std::invalid_argument("ElevationMap::fuse: camera_world.rotation is not a rotation (|R^T R - I| = " +
                                std::to_string(orthonormal_error) + ")");
  }
}

void validateCloud(const PointCloud& cloud) {
  if (cloud.points.size() != cloud.depth_sigma.size()) {
    throw std::invalid_argument("ElevationMap::fuse: cloud has " + std::to_string(cloud.points.size()) +
                                " points but " + std::to_string(cloud.depth_sigma.size()) + " depth_sigma values");
  }
  if (!std::isfinite(cloud.time)) throwInvalid("ElevationMap::fuse: cloud.time", cloud.time, "must be finite");
  requireNonNegative("ElevationMap::fuse: cloud.lateral_sigma_per_m", cloud.lateral_sigma_per_m);
}

}  // namespace

void validate(const ElevationMapSettings& c) {
  const std::string p = "ElevationMapSettings.";
  requirePositive(p + "resolution", c.resolution);
  requirePositive(p + "length", c.length);
  const double cells = c.length / c.resolution;
  if (!(cells >= 3.0 && cells <= kMaxCellsPerSide && std::abs(cells - std::round(cells)) <= 1e-6)) {
    throwInvalid(p + "length", c.length,
                 "length / resolution must be a whole number of cells in [3, " + std::to_string(kMaxCellsPerSide) +
                     "]");
  }
  requirePositive(p + "min_variance", c.min_variance);
  if (!(std::isfinite(c.max_variance) && c.max_variance > c.min_variance)) {
    throwInvalid(p + "max_variance", c.max_variance, "must be finite and > min_variance");
  }
  requirePositive(p + "mahalanobis_threshold", c.mahalanobis_threshold);
  requireNonNegative("ElevationMapSettings.multi_height_noise", c.multi_height_noise);
  requireNonNegative("ElevationMapSettings.motion_noise_per_m", c.motion_noise_per_m);
  const std::string disc_rule = "must be in [resolution, " + std::to_string(kMaxDiscCells) + " * resolution]";
  requireRange(p + "normal_radius", c.normal_radius, c.resolution, kMaxDiscCells * c.resolution, disc_rule);
  if (!(std::isfinite(c.max_slope) && c.max_slope > 0.0 && c.max_slope < kPi / 2)) {
    throwInvalid(p + "max_slope", c.max_slope, "must be in (0, pi/2) rad");
  }
  requirePositive(p + "max_roughness", c.max_roughness);
  requirePositive(p + "edge_height", c.edge_height);
  requireRange(p + "max_edge_distance", c.max_edge_distance, c.resolution, kMaxDiscCells * c.resolution, disc_rule);
  requireRange(p + "min_edge_distance", c.min_edge_distance, 0.0, c.max_edge_distance,
               "must be in [0, max_edge_distance]");
  if (!(std::isfinite(c.min_normal_support) && c.min_normal_support > 0.0 && c.min_normal_support <= 1.0)) {
    throwInvalid(p + "min_normal_support", c.min_normal_support, "must be in (0, 1]");
  }
}

namespace {

// Integer offsets whose distance (times `resolution`) is at most `radius`, with that distance.
template <typename Offset>
std::vector<Offset> discOffsets(double radius, double resolution, int& max_cells) {
  const double r = radius / resolution;
  max_cells = static_cast<int>(std::floor(r + 1e-9));
  std::vector<Offset> offsets;
  for (int dy = -max_cells; dy <= max_cells; ++dy) {
    for (int dx = -max_cells; dx <= max_cells; ++dx) {
      const double d = std::sqrt(double(dx * dx + dy * dy));
      if (d <= r + 1e-9) offsets.push_back({dx, dy, d * resolution});
    }
  }
  return offsets;
}

}  // namespace

ElevationMap::ElevationMap(ElevationMapSettings config) : config_(config) {
  validate(config_);
  n_ = static_cast<int>(std::llround(config_.length / config_.resolution));
  cells_.assign(static_cast<size_t>(n_) * n_, Cell{});
  column_slot_.resize(n_);
  row_slot_.resize(n_);
  normal_disc_ = discOffsets<Offset>(config_.normal_radius, config_.resolution, normal_cells_);
  edge_disc_ = discOffsets<Offset>(config_.max_edge_distance, config_.resolution, edge_cells_);
  origin_x_ = worldIndex(0.0) - n_ / 2;
  origin_y_ = origin_x_;
  updateSlotTables();
}

// ---- indexing ----

std::int64_t ElevationMap::worldIndex(double coordinate) const {
  return static_cast<std::int64_t>(std::floor(coordinate / config_.resolution));
}

bool ElevationMap::mapIndexOf(double x, double y, int& ix, int& iy) const {
  // In doubles, so that any finite or infinite input is safe; NaN fails every comparison.
  const double fx = std::floor(x / config_.resolution) - static_cast<double>(origin_x_);
  const double fy = std::floor(y / config_.resolution) - static_cast<double>(origin_y_);
  if (!(fx >= 0.0 && fx < n_ && fy >= 0.0 && fy < n_)) return false;
  ix = static_cast<int>(fx);
  iy = static_cast<int>(fy);
  return true;
}

const ElevationMap::Cell& ElevationMap::checkedCell(int ix, int iy) const {
  if (!inside(ix, iy)) {
    throw std::out_of_range("ElevationMap: cell (" + std::to_string(ix) + ", " + std::to_string(iy) +
                            ") is outside the " + std::to_string(n_) + " x " + std::to_string(n_) + " grid");
  }
  return cells_[slot(ix, iy)];
}

void ElevationMap::updateSlotTables() {
  for (int i = 0; i < n_; ++i) {
    column_slot_[i] = static_cast<int>(positiveModulo(origin_x_ + i, n_));
    row_slot_[i] = static_cast<int>(positiveModulo(origin_y_ + i, n_)) * n_;
  }
}

// ---- variance bookkeeping ----

double ElevationMap::cellVariance(const Cell& c) const {
  return std::min(c.stored_variance + motion_variance_, config_.max_variance);
}

void ElevationMap::setVariance(Cell& c, double variance) const {
  c.stored_variance = std::clamp(variance, config_.min_variance, config_.max_variance) - motion_variance_;
}

void ElevationMap::addMotion(double distance) {
  requireNonNegative("ElevationMap::addMotion: distance", distance);
  motion_variance_ += config_.motion_noise_per_m * distance;
  // The offset costs precision (eps * offset) once it is large; fold it into the cells now and then (every
  // max_variance / motion_noise_per_m metres, 100 m by default), which also saturates them.
  if (motion_variance_ > config_.max_variance) {
    for (Cell& c : cells_) c.stored_variance = std::min(c.stored_variance + motion_variance_, config_.max_variance);
    motion_variance_ = 0.0;
  }
}

// ---- moving the grid ----

void ElevationMap::recenter(const Vec3& robot_position_world) {
  for (int axis = 0; axis < 2; ++axis) {
    const double value = robot_position_world[axis];
    if (!(std::abs(value) <= kMaxCoordinate)) {
      throwInvalid(std::string("ElevationMap::recenter: robot_position_world.") + (axis == 0 ? "x" : "y"), value,
                   "must be finite, |value| <= 1e9 m");
    }
  }
  const std::int64_t new_x = worldIndex(robot_position_world.x()) - n_ / 2;
  const std::int64_t new_y = worldIndex(robot_position_world.y()) - n_ / 2;
  // The world columns (then rows) that leave the grid, as an inclusive range.
  if (new_x != origin_x_) {
    const std::int64_t first = new_x > origin_x_ ? origin_x_ : std::max(new_x + n_, origin_x_);
    const std::int64_t last = new_x > origin_x_ ? std::min(new_x, origin_x_ + n_) - 1 : origin_x_ + n_ - 1;
    clearWorldColumns(first, last);
    markDirty({first, last, origin_y_, origin_y_ + n_ - 1});
    origin_x_ = new_x;
  }
  if (new_y != origin_y_) {
    const std::int64_t first = new_y > origin_y_ ? origin_y_ : std::max(new_y + n_, origin_y_);
    const std::int64_t last = new_y > origin_y_ ? std::min(new_y, origin_y_ + n_) - 1 : origin_y_ + n_ - 1;
    clearWorldRows(first, last);
    markDirty({origin_x_, origin_x_ + n_ - 1, first, last});
    origin_y_ = new_y;
  }
  updateSlotTables();
}

void ElevationMap::clearWorldColumns(std::int64_t first, std::int64_t last) {
  if (last - first + 1 >= n_) {
    std::fill(cells_.begin(), cells_.end(), Cell{});
    return;
  }
  for (std::int64_t w = first; w <= last; ++w) {
    const int column = static_cast<int>(positiveModulo(w, n_));
    for (int row = 0; row < n_; ++row) cells_[column + row * n_] = Cell{};
  }
}

void ElevationMap::clearWorldRows(std::int64_t first, std::int64_t last) {
  if (last - first + 1 >= n_) {
    std::fill(cells_.begin(), cells_.end(), Cell{});
    return;
  }
  for (std::int64_t w = first; w <= last; ++w) {
    const int row = static_cast<int>(positiveModulo(w, n_));
    std::fill(cells_.begin() + row * n_, cells_.begin() + (row + 1) * n_, Cell{});
  }
}

void ElevationMap::clear() {
  std::fill(cells_.begin(), cells_.end(), Cell{});
  dirty_count_ = 0;  // every cell is in its default (unknown) state: nothing to recompute
  motion_variance_ = 0.0;
}

// ---- fusion ----

void ElevationMap::fuse(const PointCloud& cloud, const Pose& camera_world) {
  validateCloud(cloud);
  validatePose(camera_world);
  ++scan_;
  last_fuse_ = FuseStats{};
  last_fuse_.time = cloud.time;
  last_fuse_.points = static_cast<int>(cloud.points.size());

  // σ_p² = J_s Σ_S J_sᵀ with J_s = [0 0 1] R (the world-z row of R) and Σ_S = diag(lat², lat², σ_z²).
  const Mat3& R = camera_world.rotation;
  const double lateral_gain = (R(2, 0) * R(2, 0) + R(2, 1) * R(2, 1)) * cloud.lateral_sigma_per_m *
                              cloud.lateral_sigma_per_m;
  const double depth_gain = R(2, 2) * R(2, 2);
  int ix0 = n_, ix1 = -1, iy0 = n_, iy1 = -1;  // map-index bounds of the cells whose height changed
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    const Vec3& p = cloud.points[i];
    const double sigma_z = cloud.depth_sigma[i];
    if (!(p.allFinite() && p.z() > 0.0 && std::isfinite(sigma_z) && sigma_z > 0.0)) {
      ++last_fuse_.invalid;
      continue;
    }
    const Vec3 w = camera_world.apply(p);
    int ix = 0, iy = 0;
    if (!mapIndexOf(w.x(), w.y(), ix, iy)) {
      ++last_fuse_.outside;
      continue;
    }
    const double point_variance = lateral_gain * p.z() * p.z() + depth_gain * sigma_z * sigma_z;
    if (!std::isfinite(point_variance)) {  // an absurd sigma: inf / inf in the Kalman update
      ++last_fuse_.invalid;
      continue;
    }
    if (fusePoint(cells_[slot(ix, iy)], w.z(), point_variance)) {
      ix0 = std::min(ix0, ix), ix1 = std::max(ix1, ix);
      iy0 = std::min(iy0, iy), iy1 = std::max(iy1, iy);
    }
  }
  if (ix1 >= 0) markDirty({origin_x_ + ix0, origin_x_ + ix1, origin_y_ + iy0, origin_y_ + iy1});
}

// Fankhauser's per-cell rules; returns whether the height changed (the surface must be recomputed).
bool ElevationMap::fusePoint(Cell& c, double z, double point_variance) {
  const double cell_variance = cellVariance(c);
  if (!c.known || cell_variance >= config_.max_variance) {
    c.known = true;
    c.height = z;
    setVariance(c, point_variance);
    c.scan = scan_;
    ++last_fuse_.fused;
    return true;
  }
  const double dz = z - c.height;
  const double gate = config_.mahalanobis_threshold;
  if (dz * dz > gate * gate * (cell_variance + point_variance)) {
    if (c.scan == scan_) {
      // Same scan: several surfaces in one cell (a stair nosing above its riser); keep the highest.
      if (dz < 0.0) {
        ++last_fuse_.ignored_lower;
        return false;
      }
      c.height = z;
      setVariance(c, point_variance);
      ++last_fuse_.raised;
      return true;
    }
    // An older cell disagrees: the terrain (or the pose) may have changed; doubt the cell a little.
    setVariance(c, cell_variance + config_.multi_height_noise);
    ++last_fuse_.rejected;
    return false;
  }
  const double gain = cell_variance / (cell_variance + point_variance);
  c.height += gain * dz;
  setVariance(c, cell_variance * point_variance / (cell_variance + point_variance));
  c.scan = scan_;
  ++last_fuse_.fused;
  return true;
}

// ---- dirty regions ----

void ElevationMap::markDirty(const CellBox& box) {
  if (box.empty()) return;
  auto merged = [](const CellBox& a, const CellBox& b) {
    return CellBox{std::min(a.x0, b.x0), std::max(a.x1, b.x1), std::min(a.y0, b.y0), std::max(a.y1, b.y1)};
  };
  auto area = [](const CellBox& b) { return double(b.x1 - b.x0 + 1) * double(b.y1 - b.y0 + 1); };
  // Touching or overlapping boxes merge; otherwise keep a few separate boxes (a fused frame ahead of the
  // robot and the strip leaving behind it should not become one map-sized box).
  for (int i = 0; i < dirty_count_; ++i) {
    const CellBox& d = dirty_[i];
    if (box.x0 <= d.x1 + 1 && d.x0 <= box.x1 + 1 && box.y0 <= d.y1 + 1 && d.y0 <= box.y1 + 1) {
      dirty_[i] = merged(d, box);
      return;
    }
  }
  if (dirty_count_ < kMaxDirtyBoxes) {
    dirty_[dirty_count_++] = box;
    return;
  }
  int best = 0;
  double best_growth = 0.0;
  for (int i = 0; i < dirty_count_; ++i) {
    const double growth = area(merged(dirty_[i], box)) - area(dirty_[i]);
    if (i == 0 || growth < best_growth) best = i, best_growth = growth;
  }
  dirty_[best] = merged(dirty_[best], box);
}

bool ElevationMap::clippedMapBox(const CellBox& world_box, int grow, int& ix0, int& ix1, int& iy0, int& iy1) const {
  const std::int64_t n = n_;
  ix0 = static_cast<int>(std::clamp<std::int64_t>(world_box.x0 - grow - origin_x_, 0, n));
  ix1 = static_cast<int>(std::clamp<std::int64_t>(world_box.x1 + grow - origin_x_, -1, n - 1));
  iy0 = static_cast<int>(std::clamp<std::int64_t>(world_box.y0 - grow - origin_y_, 0, n));
  iy1 = static_cast<int>(std::clamp<std::int64_t>(world_box.y1 + grow - origin_y_, -1, n - 1));
  return ix0 <= ix1 && iy0 <= iy1;
}

// ---- surface ----

void ElevationMap::updateSurface() {
  updateSurfaceIn(dirty_, dirty_count_);
  dirty_count_ = 0;
}

void ElevationMap::recomputeSurface() {
  const CellBox everything{origin_x_, origin_x_ + n_ - 1, origin_y_, origin_y_ + n_ - 1};
  updateSurfaceIn(&everything, 1);
  dirty_count_ = 0;
}

// A height change reaches: the edge flags of its 8-neighbours; the normals within normal_radius; the edge
// distances within max_edge_distance of a changed edge flag. Each layer is finished for every box before
// the next layer starts, because a layer reads the previous one around (not only inside) its box.
void ElevationMap::updateSurfaceIn(const CellBox* boxes, int count) {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  for (int b = 0; b < count; ++b) {
    if (clippedMapBox(boxes[b], 1, x0, x1, y0, y1)) updateEdgeFlags(x0, x1, y0, y1);
  }
  for (int b = 0; b < count; ++b) {
    if (clippedMapBox(boxes[b], normal_cells_, x0, x1, y0, y1)) updateNormals(x0, x1, y0, y1);
  }
  for (int b = 0; b < count; ++b) {
    if (clippedMapBox(boxes[b], 1 + edge_cells_, x0, x1, y0, y1)) updateEdgeDistances(x0, x1, y0, y1);
  }
  for (int b = 0; b < count; ++b) {
    if (clippedMapBox(boxes[b], std::max(normal_cells_, 1 + edge_cells_), x0, x1, y0, y1)) {
      updateSteppability(x0, x1, y0, y1);
    }
  }
}

void ElevationMap::updateEdgeFlags(int ix0, int ix1, int iy0, int iy1) {
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      Cell& c = cells_[slot(ix, iy)];
      c.edge = false;
      if (!c.known) continue;
      for (int dy = -1; dy <= 1 && !c.edge; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (!inside(ix + dx, iy + dy)) continue;
          const Cell& neighbour = cells_[slot(ix + dx, iy + dy)];
          if (neighbour.known && std::abs(neighbour.height - c.height) > config_.edge_height) {
            c.edge = true;
            break;
          }
        }
      }
    }
  }
}

// PCA of the known cell centres (x, y, height) within normal_radius, in coordinates relative to the cell.
void ElevationMap::updateNormals(int ix0, int ix1, int iy0, int iy1) {
  const double res = config_.resolution;
  const int required =
      std::max(3, static_cast<int>(std::ceil(config_.min_normal_support * normal_disc_.size() - 1e-9)));
  Eigen::SelfAdjointEigenSolver<Mat3> eigen;
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      Cell& c = cells_[slot(ix, iy)];
      c.has_normal = false;
      c.normal = Vec3::UnitZ();
      c.slope = 0.0;
      c.roughness = 0.0;
      if (!c.known) continue;
      // Moments as scalars: they stay in registers (a Mat3 accumulator is spilled on every neighbour).
      int count = 0;
      double sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
      for (const Offset& o : normal_disc_) {
        if (!inside(ix + o.dx, iy + o.dy)) continue;
        const Cell& neighbour = cells_[slot(ix + o.dx, iy + o.dy)];
        if (!neighbour.known) continue;
        const double x = o.dx * res, y = o.dy * res, z = neighbour.height - c.height;
        ++count;
        sx += x, sy += y, sz += z;
        sxx += x * x, sxy += x * y, sxz += x * z, syy += y * y, syz += y * z, szz += z * z;
      }
      if (count < required) continue;
      const Vec3 mean = Vec3(sx, sy, sz) / count;
      Mat3 second_moment;
      second_moment << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
      const Mat3 covariance = second_moment / count - mean * mean.transpose();
      eigen.computeDirect(covariance);
      Vec3 normal = eigen.eigenvectors().col(0);  // eigenvalues ascending: the plane's normal
      if (normal.z() < 0.0) normal = -normal;
      if (!(normal.allFinite() && normal.z() > 1e-6)) continue;  // a vertical "plane": no landing
      normal.normalize();
      c.has_normal = true;
      c.normal = normal;
      c.slope = std::acos(std::min(1.0, normal.z()));
      // Mean squared distance from the plane, nᵀ C n (= λ_min, but exact on flat ground, where the
      // closed-form eigenvalue carries ~1e-20 m² of round-off).
      c.roughness = std::sqrt(std::max(0.0, normal.dot(covariance * normal)));
    }
  }
}

// Every edge cell stamps its distance onto the box cells within max_edge_distance (edges are few, so this
// is cheaper than searching around every cell).
void ElevationMap::updateEdgeDistances(int ix0, int ix1, int iy0, int iy1) {
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) cells_[slot(ix, iy)].edge_distance = config_.max_edge_distance;
  }
  const int sx0 = std::max(0, ix0 - edge_cells_), sx1 = std::min(n_ - 1, ix1 + edge_cells_);
  const int sy0 = std::max(0, iy0 - edge_cells_), sy1 = std::min(n_ - 1, iy1 + edge_cells_);
  for (int ey = sy0; ey <= sy1; ++ey) {
    for (int ex = sx0; ex <= sx1; ++ex) {
      if (!cells_[slot(ex, ey)].edge) continue;
      for (const Offset& o : edge_disc_) {
        const int tx = ex + o.dx, ty = ey + o.dy;
        if (tx < ix0 || tx > ix1 || ty < iy0 || ty > iy1) continue;
        double& distance = cells_[slot(tx, ty)].edge_distance;
        distance = std::min(distance, o.distance);
      }
    }
  }
}

void ElevationMap::updateSteppability(int ix0, int ix1, int iy0, int iy1) {
  const ElevationMapSettings& k = config_;
  for (int iy = iy0; iy <= iy1; ++iy) {
    for (int ix = ix0; ix <= ix1; ++ix) {
      Cell& c = cells_[slot(ix, iy)];
      const bool steppable = c.known && c.has_normal && !c.edge && c.edge_distance >= k.min_edge_distance &&
                             c.slope < k.max_slope && c.roughness < k.max_roughness;
      c.steppability = steppable ? std::min(1.0 - c.slope / k.max_slope, 1.0 - c.roughness / k.max_roughness) : 0.0;
    }
  }
}

// ---- queries ----

std::optional<double> ElevationMap::height(double x, double y) const {
  int ix = 0, iy = 0;
  if (!mapIndexOf(x, y, ix, iy)) return std::nullopt;
  const Cell& c = cells_[slot(ix, iy)];
  if (!c.known) return std::nullopt;
  return c.height;
}

std::optional<double> ElevationMap::variance(double x, double y) const {
  int ix = 0, iy = 0;
  if (!mapIndexOf(x, y, ix, iy)) return std::nullopt;
  const Cell& c = cells_[slot(ix, iy)];
  if (!c.known) return std::nullopt;
  return cellVariance(c);
}

std::optional<Vec3> ElevationMap::normal(double x, double y) const {
  int ix = 0, iy = 0;
  if (!mapIndexOf(x, y, ix, iy)) return std::nullopt;
  const Cell& c = cells_[slot(ix, iy)];
  if (!c.known || !c.has_normal) return std::nullopt;
  return c.normal;
}

double ElevationMap::steppability(double x, double y) const {
  int ix = 0, iy = 0;
  if (!mapIndexOf(x, y, ix, iy)) return 0.0;
  const Cell& c = cells_[slot(ix, iy)];
  return c.known ? c.steppability : 0.0;
}

Vec3 ElevationMap::cellCenter(int ix, int iy) const {
  const Cell& c = checkedCell(ix, iy);
  return Vec3((static_cast<double>(origin_x_ + ix) + 0.5) * config_.resolution,
              (static_cast<double>(origin_y_ + iy) + 0.5) * config_.resolution, c.known ? c.height : 0.0);
}

bool ElevationMap::known(int ix, int iy) const { return checkedCell(ix, iy).known; }

CellView ElevationMap::cell(int ix, int iy) const {
  const Cell& c = checkedCell(ix, iy);
  CellView v;
  v.known = c.known;
  if (!c.known) return v;
  v.height = c.height;
  v.variance = cellVariance(c);
  v.has_normal = c.has_normal;
  v.normal = c.normal;
  v.slope = c.slope;
  v.roughness = c.roughness;
  v.edge = c.edge;
  v.edge_distance = c.edge_distance;
  v.steppability = c.steppability;
  return v;
}

std::optional<CellIndex> ElevationMap::cellAt(double x, double y) const {
  CellIndex index;
  if (!mapIndexOf(x, y, index.ix, index.iy)) return std::nullopt;
  return index;
}

void describe(SettingsVisitor& v, ElevationMapSettings& s) {
  v.field("resolution", s.resolution, {0.005, 0.2}, "m per cell");
  v.field("length", s.length, {0.5, 10.0}, "m, side of the robot-centric grid (a whole number of cells)");
  v.field("min_variance", s.min_variance, {1e-12, 1.0}, "m^2, floor of a cell's height variance");
  v.field("max_variance", s.max_variance, {1e-9, 10.0}, "m^2, a cell this uncertain counts as unknown");
  v.field("mahalanobis_threshold", s.mahalanobis_threshold, {0.1, 100.0}, "a measurement further off is an outlier");
  v.field("multi_height_noise", s.multi_height_noise, {0.0, 1.0}, "m^2 added to an old cell that disagrees");
  v.field("motion_noise_per_m", s.motion_noise_per_m, {0.0, 1.0}, "m^2 of height variance per metre travelled");
  v.field("normal_radius", s.normal_radius, {0.005, 0.5}, "m, neighbourhood of a cell's surface normal");
  v.field("max_slope", s.max_slope, {0.01, 1.5}, "rad, steepest steppable surface");
  v.field("max_roughness", s.max_roughness, {1e-4, 0.2}, "m RMS from the local plane, roughest steppable surface");
  v.field("edge_height", s.edge_height, {0.005, 0.5}, "m, a neighbour this much higher or lower makes an edge");
  v.field("min_edge_distance", s.min_edge_distance, {0.0, 0.1}, "m, landings at least this far from an edge");
  v.field("max_edge_distance", s.max_edge_distance, {0.005, 0.5}, "m, edge distances are computed up to this");
  v.field("min_normal_support", s.min_normal_support, {0.01, 1.0}, "share of the normal's disc that must be known");
}

}  // namespace quietstep::perception
