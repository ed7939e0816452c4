#pragma once
// A robot-centric 2.5-D elevation map after Fankhauser, Bloesch and Hutter (RA-L 2018, the ANYbotics
// elevation_mapping package), with the surface layers a foothold planner needs.
//
// The grid is square, world-aligned and follows the robot by whole cells (a circular buffer: recentering
// moves no data, it only clears the cells that leave). Each cell holds a height and its variance:
// - fuse(): every point of a depth cloud is projected into its cell with a height variance from the sensor
//   noise, then fused by a 1-D Kalman update with Mahalanobis outlier rejection (Fankhauser's rules:
//   within one scan a higher point replaces the cell, a lower one is ignored; a disagreeing point on a cell
//   from an earlier scan is dropped and inflates the cell's variance by multi_height_noise).
// - addMotion(): odometry drift grows every variance (amortised O(1): one map-wide offset, see Cell).
// - updateSurface(): per known cell, the PCA normal of the cells within normal_radius (grid_map's
//   NormalVectorsFilter), the roughness (RMS distance from that plane), edge cells (a neighbour more than
//   edge_height higher or lower), the distance to the nearest edge and a steppability score. Only cells
//   near what changed since the last call are recomputed.
//
// One deliberate difference from the reference: the Mahalanobis distance uses the innovation variance
// (|z - h| / sqrt(σ_h² + σ_p²)), not σ_h alone. With σ_h alone a cell observed n times rejects ordinary
// sensor noise once n > threshold², so it stops averaging and only inflates its variance.
//
// Not modelled (yet): the horizontal variances and the on-demand "fused" map of the reference, and the
// attitude-uncertainty term J_q Σ_q J_qᵀ of the point variance (the pose comes without a covariance).
// Unknown neighbours never make an edge: a drop-off whose lower side is hidden (descending stairs) is not
// flagged; the course only climbs stairs and descends a ramp.
//
// Const queries may run concurrently; fuse(), updateSurface(), recenter(), addMotion() and clear() need
// exclusive access (no internal locking).
//
// Resolution 2 cm: finer than the foot (radius 2.3 cm) so a stair nosing is placed within ±1 cm and the
// excluded band along a 13 cm riser stays a few cells wide; coarse enough that a decimated frame fills most
// of the cells it sees (in bench_elevation_map, 6 360 points from 0.3 m up land in ~1 600 cells; at 1 cm the
// grazing ground beyond ~1 m would get mostly single points with holes between); 150 × 150 cells for the
// 3 m map. Kim et al. 2020 use 1.5 cm on the smaller Mini Cheetah.
#include <cstdint>
#include <optional>
#include <vector>

#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"
#include "quietstep/perception/point_cloud.h"

namespace quietstep::perception {

struct ElevationMapSettings {  // every field validated (std::invalid_argument naming it)
  double resolution = 0.02;  // m per cell (see the header comment)
  double length = 3.0;       // m, side of the square robot-centric grid; a whole number of cells
  double min_variance = 9e-6, max_variance = 0.01;  // m^2 (Fankhauser's defaults)
  double mahalanobis_threshold = 2.5;
  double multi_height_noise = 9e-7;  // m^2 added to an old cell that disagrees
  // m^2 of height variance per metre travelled: about 1 cm of vertical odometry drift per metre
  // (σ = 1 cm after 1 m), so a tread seen a stride ago is re-observed without being rejected as an outlier.
  double motion_noise_per_m = 1e-4;
  // surface and steppability
  double normal_radius = 0.05;  // m, PCA neighbourhood (21 cells): about the foot's contact patch plus margin
  double max_slope = 0.35;      // rad (20°): landings only where the normals are nearly vertical; ramps pass
  double max_roughness = 0.01;  // m RMS from the local plane; D435 noise after fusion is a few mm
  double edge_height = 0.03;    // m, a neighbour this much higher/lower makes an edge (> noise, > 45° slope)
  double min_edge_distance = 0.05;  // m, a landing at least this far from an edge (foot radius + 2.7 cm)
  double max_edge_distance = 0.10;  // m, edge distances are computed up to this (larger reads as this)
  double min_normal_support = 0.5;  // fraction of the normal disc that must be known for a normal
};

// Throws std::invalid_argument naming the first bad field.
void validate(const ElevationMapSettings& config);
void describe(SettingsVisitor& v, ElevationMapSettings& s);

// Map indices of a cell: 0 <= ix, iy < cellsPerSide(); ix along world x, iy along world y.
struct CellIndex {
  int ix = 0;
  int iy = 0;
};

// Everything the map holds about one cell (a copy).
struct CellView {
  bool known = false;           // observed since it entered the map
  double height = 0.0;          // m, world z
  double variance = 0.0;        // m^2, including the motion growth, at most max_variance
  bool has_normal = false;      // enough known cells within normal_radius for a plane
  Vec3 normal = Vec3::UnitZ();  // world frame, unit, z > 0
  double slope = 0.0;           // rad, angle between the normal and +z
  double roughness = 0.0;       // m, RMS distance of the neighbourhood from its plane
  bool edge = false;            // a known 8-neighbour differs by more than edge_height
  double edge_distance = 0.0;   // m to the nearest edge cell (centre to centre), at most max_edge_distance
  double steppability = 0.0;    // [0, 1], see ElevationMap::steppability
};

// What the last fuse() did with the cloud's points.
struct FuseStats {
  double time = 0.0;      // s, the cloud's time stamp
  int points = 0;         // in the cloud
  int fused = 0;          // initialised a cell or Kalman-fused into it
  int outside = 0;        // outside the map
  int invalid = 0;        // non-finite, not in front of the camera, or a non-positive or absurd sigma
  int rejected = 0;       // disagreed with a cell from an earlier scan (the cell's variance grew)
  int ignored_lower = 0;  // disagreed with, and was lower than, a cell of this scan
  int raised = 0;         // disagreed with, and was higher than, a cell of this scan: the cell took it
};

class ElevationMap {
 public:
  // Centred on the world origin until the first recenter(). Throws std::invalid_argument on a bad config.
  explicit ElevationMap(ElevationMapSettings config = {});

  // Keeps the grid centred on the robot (world-aligned cells, shifted by whole cells; cells leaving are
  // cleared). Only x and y are used; throws std::invalid_argument if they are not finite (or absurdly large).
  void recenter(const Vec3& robot_position_world);
  // Grows every cell's height variance by motion_noise_per_m * distance (odometry drift since the last
  // call). Throws std::invalid_argument unless distance is finite and >= 0.
  void addMotion(double distance);
  // Fuses one cloud (optical frame) seen from `camera_world` (camera -> world pose): per point height
  // variance σ_p² = J_s Σ_S J_sᵀ with J_s = [0 0 1] R and Σ_S = diag(lat², lat², σ_z²), lat =
  // lateral_sigma_per_m * depth; per-cell 1-D Kalman update with Mahalanobis outlier rejection; variances
  // clamped to [min_variance, max_variance]. A cell whose variance reached max_variance carries no
  // information and is re-initialised by its next point. Invalid points are skipped and counted
  // (lastFuse()); a malformed cloud (sizes differ, bad time or lateral sigma) or a non-finite or
  // non-orthonormal pose throws std::invalid_argument.
  void fuse(const PointCloud& cloud, const Pose& camera_world);
  // Recomputes normals, roughness, edges, edge distance and steppability of the cells near what changed
  // (fuse, recenter) since the last call. Call after fuse(); surface queries are stale until then.
  void updateSurface();
  // The same for every cell (reference for the incremental update; ~N² work).
  void recomputeSurface();
  // Forgets everything (all cells unknown); keeps the position.
  void clear();

  // Queries at a world point (x, y); std::nullopt when the cell is outside the map or was never observed.
  std::optional<double> height(double x, double y) const;
  std::optional<double> variance(double x, double y) const;
  // Also std::nullopt when the cell has too few known neighbours for a plane.
  std::optional<Vec3> normal(double x, double y) const;
  // In [0, 1]; 0 when unknown or not steppable (an edge or within min_edge_distance of one, slope >=
  // max_slope, roughness >= max_roughness, no normal). Otherwise min(1 - slope / max_slope,
  // 1 - roughness / max_roughness): 1 on a perfect flat floor.
  double steppability(double x, double y) const;

  // Grid access for tests, figures, the foothold search and the lead's metrics. Cell indices out of
  // range throw std::out_of_range.
  int cellsPerSide() const { return n_; }
  // World x, y of the cell centre; z is the cell height (0 when unknown).
  Vec3 cellCenter(int ix, int iy) const;
  bool known(int ix, int iy) const;
  CellView cell(int ix, int iy) const;
  // The cell containing world (x, y), std::nullopt outside the map.
  std::optional<CellIndex> cellAt(double x, double y) const;
  const FuseStats& lastFuse() const { return last_fuse_; }
  const ElevationMapSettings& config() const { return config_; }

 private:
  // One cell. The variance is stored minus the map-wide motion variance at the time of writing, so that
  // addMotion() is one addition: variance = min(stored_variance + motion_variance_, max_variance).
  struct Cell {
    bool known = false;
    double height = 0.0;
    double stored_variance = 0.0;
    std::uint32_t scan = 0;  // the fuse() that last set the height (0: none)
    bool has_normal = false;
    bool edge = false;
    Vec3 normal = Vec3::UnitZ();
    double slope = 0.0;
    double roughness = 0.0;
    double edge_distance = 0.0;
    double steppability = 0.0;
  };
  // An inclusive rectangle of world cell indices (world cell i spans [i, i + 1) * resolution).
  struct CellBox {
    std::int64_t x0 = 0, x1 = -1, y0 = 0, y1 = -1;
    bool empty() const { return x1 < x0 || y1 < y0; }
  };
  struct Offset {
    int dx = 0, dy = 0;
    double distance = 0.0;  // m
  };
  static constexpr int kMaxDirtyBoxes = 4;

  int slot(int ix, int iy) const { return column_slot_[ix] + row_slot_[iy]; }
  bool inside(int ix, int iy) const { return ix >= 0 && ix < n_ && iy >= 0 && iy < n_; }
  std::int64_t worldIndex(double coordinate) const;
  bool mapIndexOf(double x, double y, int& ix, int& iy) const;
  const Cell& checkedCell(int ix, int iy) const;
  double cellVariance(const Cell& c) const;
  void setVariance(Cell& c, double variance) const;
  bool fusePoint(Cell& c, double z, double point_variance);
  void updateSlotTables();
  void clearWorldColumns(std::int64_t first, std::int64_t last);
  void clearWorldRows(std::int64_t first, std::int64_t last);
  void markDirty(const CellBox& box);
  bool clippedMapBox(const CellBox& world_box, int grow, int& ix0, int& ix1, int& iy0, int& iy1) const;
  void updateSurfaceIn(const CellBox* boxes, int count);
  void updateEdgeFlags(int ix0, int ix1, int iy0, int iy1);
  void updateNormals(int ix0, int ix1, int iy0, int iy1);
  void updateEdgeDistances(int ix0, int ix1, int iy0, int iy1);
  void updateSteppability(int ix0, int ix1, int iy0, int iy1);

  ElevationMapSettings config_;
  int n_ = 0;                      // cells per side
  int normal_cells_ = 0;           // largest |dx| of normal_disc_ (normal_radius in whole cells)
  int edge_cells_ = 0;             // largest |dx| of edge_disc_
  std::int64_t origin_x_ = 0;      // world cell index of map column 0
  std::int64_t origin_y_ = 0;      // world cell index of map row 0
  std::vector<Cell> cells_;        // n² slots, circular in both axes
  std::vector<int> column_slot_;   // map column -> slot column
  std::vector<int> row_slot_;      // map row -> slot row * n
  std::vector<Offset> normal_disc_;  // offsets within normal_radius
  std::vector<Offset> edge_disc_;    // offsets within max_edge_distance
  double motion_variance_ = 0.0;   // m^2 added by addMotion() so far
  std::uint32_t scan_ = 0;         // number of fuse() calls
  FuseStats last_fuse_;
  CellBox dirty_[kMaxDirtyBoxes];
  int dirty_count_ = 0;
};

}  // namespace quietstep::perception
