#pragma once
// A simulated Intel RealSense D435 depth camera: one mj_ray per pixel against the simulator's
// true state (MuJoCo 2.2.2 has no mj_multiRay), then the D435 stereo model of
// docs/references.md [d435], returning the valid points in the optical frame (x right, y down,
// z forward). The robot never sees itself: its geoms are in their own geom group
// (`robot_geom_group`, 1 in models/go1/go1.xml), which the rays skip.
//
// Stereo model, applied in the disparity domain where the D435 measures:
//   d = fx_native B / Z (native 848-px pixels); d += s N(0, 1); d rounded to 1/32 px; Z = fx_native B / d.
// To first order σ_z = Z² s / (fx_native B) (Intel's RMS formula): 3.6 mm at 1 m, 14 mm at 2 m.
// Pixels are invalid (0) on a miss, outside [min_range, max_range] (of the measured Z), at random
// (`dropout`), and behind depth edges (`edge_dropout`: the far side of a disparity jump, where
// one imager of the stereo pair is occluded). Noise per pixel comes from a counter-based hash of
// (seed, frame, pixel), so a frame is the same for any number of threads.
//
// Resolution and rate (defaults 212 x 120 at 10 Hz), against the compute budget. The simulation is
// lock-step, so the camera's cost is simulation wall time; on hardware the D435 does this work.
// Measured with bench/bench_depth_camera (Release, the 2-core machine under a load of ~5, one thread,
// CPU time): a frame costs 2.6 ms on the flat floor, of which 1.2 ms are rays (0.05 us per ray: 17
// of its 18 geoms are the robot's, skipped by group) and the rest the D435 model, and 9.9 ms on a
// 30-box staircase (0.3 us per ray: mj_ray tests every geom). At 10 Hz that is 26-99 ms of CPU per
// simulated second, against ~80 ms for the rest of the closed loop (12x real time,
// docs/experiments.md); rows are split over `threads`, which divides the wall time when cores are
// free. Why this is enough:
// - The map cell is 2-4 cm. 212 x 120 is the native 848 x 480 decimated by 4 (what librealsense's
//   decimation filter gives on the robot), 0.5 deg per pixel at the centre. From the standing
//   height (camera 0.36 m up) ground samples are at most 1.3 cm apart across the heading within
//   1.5 m, and 1.0 / 2.9 / 5.5 cm apart along it at 0.5 / 1 / 1.5 m ahead: every 3 cm cell within
//   ~1 m gets a point in every frame, farther ones as the robot moves.
// - At 10 Hz and the top speed of 1.2 m/s the robot moves 12 cm per frame, so a cell on its path
//   is seen >= 10 times between 1.5 m and 0.3 m ahead of the camera; the map fuses them.
// - 424 x 240 (4x the rays) or 30 Hz (3x) would cost several times the rest of the simulation,
//   to re-measure cells the map already observes every frame.
// A frame has ~23 000 valid points on these scenes (most of the image sees ground within range).
//
// Mount (defaults): the optical centre at (0.2, 0, 0.02) in the trunk frame (the MJCF's
// `camera_mount` site, on the trunk's front face between the hip motors), pitched 30 deg down.
// The vertical field then spans 1-59 deg below the trunk's horizon: from the standing height the
// ground is in view from 0.22 m ahead of the camera out to the 3 m range limit (3.2 m), which holds
// the 0.3-1.5 m the map needs. The riser and tread of a 13 cm first step are in view from ~3 m
// until the riser is 0.21 m ahead of the camera, i.e. of the front feet, which stand under it
// (the map keeps what it saw). Less pitch wastes rows beyond the range; more loses the far ground.
#include <vector>

#include "quietstep/common/types.h"
#include "quietstep/perception/point_cloud.h"

struct mjModel_;
struct mjData_;

namespace quietstep::perception {

struct DepthCameraConfig {
  // Output image. fx = (width / 2) / tan(hfov / 2), fy likewise; the principal point is the centre.
  int width = 212;          // px
  int height = 120;         // px
  double hfov = 1.5184364;  // rad, 87° (D435 depth)
  double vfov = 1.0122910;  // rad, 58°
  double rate = 10.0;       // Hz; the caller schedules capture() at this rate
  double min_range = 0.18;  // m, of Z: D435 min-Z ≈ fx_native B / 126 at 848 × 480
  double max_range = 3.0;   // m, of Z: the D435's practical range
  // D435 stereo model (docs/references.md [d435]).
  double subpixel = 0.08;            // px, s: RMS disparity noise (Intel's recommended value)
  double baseline = 0.050;           // m, B
  double native_fx = 447.0;          // px, focal length of the native 848-px image (the matcher's pixels)
  double disparity_step = 1.0 / 32;  // px, disparity quantisation; 0 = none
  double dropout = 0.01;             // fraction of pixels lost at random (docs/references.md [d435]: 1-3 %)
  double edge_dropout = 0.5;         // probability that a pixel on the far side of a depth edge is lost (a choice:
                                     // real edges lose a band of about one pixel; no measured figure is public)
  double edge_disparity_jump = 2.0;  // px (native): a 4-neighbour this much nearer makes a depth edge
  bool noise = true;                 // false: exact depth (no noise, quantisation or dropouts)
  unsigned seed = 1;                 // any value; frame k of a camera is a function of (seed, k)
  int threads = 2;                   // rows are shared among this many threads
  // Mount: the optical frame in the trunk frame. The rotation is roll, pitch, yaw (Z-Y-X, pitch > 0
  // nose down) of the camera's forward-left-up axes; the optical axes are then x = -left,
  // y = -up, z = forward.
  Vec3 mount_position = Vec3(0.2, 0.0, 0.02);  // m
  Vec3 mount_rpy = Vec3(0.0, 0.5235988, 0.0);  // rad (30° down)
  int robot_geom_group = 1;                    // MuJoCo geom group of every robot geom (and nothing else)

  // Throws std::invalid_argument naming the first field that is out of range or not finite.
  void validate() const;
};

class DepthCamera {
 public:
  // Validates the config and the model: body "trunk" must exist, every geom of the trunk's tree
  // must be in robot_geom_group and no other geom may be (std::runtime_error naming the geom).
  // The model must outlive the camera.
  DepthCamera(const mjModel_* model, const DepthCameraConfig& config);

  // One frame from the kinematics in `data` (d->xpos/xmat/geom_xpos: run mj_forward or mj_step
  // first). Returns the valid points in the optical frame, each with the model's σ_z (also when
  // noise is off, so a consumer's fusion weights do not change). Throws std::runtime_error if
  // the trunk pose is not finite. `data` must not be stepped while this runs.
  PointCloud capture(const mjData_* data, double time);

  // Z per pixel of the last frame, row major (row 0 at the top), 0 = invalid.
  const std::vector<float>& depthImage() const { return depth_image_; }
  // The optical frame in the world, from the trunk pose in `data` × mount().
  Pose cameraPoseWorld(const mjData_* data) const;
  // The optical frame in the trunk frame.
  const Pose& mount() const { return mount_; }
  const DepthCameraConfig& config() const { return config_; }

  // Direction through the centre of pixel (col, row) in the optical frame, scaled to z = 1:
  // a pixel with depth Z sees the point Z * pixelRay(col, row).
  Vec3 pixelRay(int col, int row) const;
  // 1-sigma depth noise of the model at depth z, quantisation included.
  double depthSigma(double z) const;
  // Focal lengths of the output image, px.
  double fx() const { return fx_; }
  double fy() const { return fy_; }

 private:
  void checkRobotGeomGroup() const;
  void castRows(const mjData_* data, const Pose& camera_world);
  void applySensorModel();
  double measuredDepth(int col, int row, unsigned long long frame_key) const;
  bool behindDepthEdge(int col, int row) const;
  PointCloud collectPoints(double time) const;

  const mjModel_* model_;
  DepthCameraConfig config_;
  int trunk_body_ = -1;
  Pose mount_;
  double fx_ = 0.0, fy_ = 0.0;
  double sigma_per_z2_ = 0.0;  // depthSigma(z) / z²
  unsigned char geomgroup_[6] = {1, 1, 1, 1, 1, 1};
  std::vector<Vec3> unit_rays_optical_;  // per pixel, unit length
  std::vector<double> true_depth_;       // per pixel, exact Z of the last frame, 0 = miss
  std::vector<double> true_disparity_;   // per pixel, native px, fx_native B / Z, 0 = miss
  std::vector<double> measured_depth_;   // per pixel, after the sensor model, 0 = invalid
  std::vector<float> depth_image_;
  unsigned long long frame_ = 0;
};

}  // namespace quietstep::perception
