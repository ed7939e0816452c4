#pragma once
// What the depth camera hands to the elevation map: points in the camera's optical frame
// with their depth noise, and where the camera was. Plain values shared by
// depth_camera.h (producer) and elevation_map.h (consumer).
#include <vector>

#include "quietstep/common/types.h"

namespace quietstep::perception {

// A rigid pose: p_parent = rotation * p_child + position.
struct Pose {
  Mat3 rotation = Mat3::Identity();
  Vec3 position = Vec3::Zero();
  Vec3 apply(const Vec3& p) const { return rotation * p + position; }
};

// Optical frame (librealsense's): x right, y down, z forward along the optical axis.
struct PointCloud {
  double time = 0.0;                // s, when the frame was taken (robot clock)
  std::vector<Vec3> points;         // m, optical frame; only valid returns (no zero-depth pixels)
  std::vector<double> depth_sigma;  // m, 1-sigma noise along the optical axis, one per point
  double lateral_sigma_per_m = 0.0; // 1-sigma lateral noise per metre of depth (pixel footprint)
};

}  // namespace quietstep::perception
