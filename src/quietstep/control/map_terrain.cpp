#include "quietstep/control/map_terrain.h"

#include <cmath>
#include <limits>

namespace quietstep::control {

MapTerrain::MapTerrain(perception::ElevationMapSettings map, perception::FootholdSearchSettings search)
    : map_(map), search_(search) {
  perception::validate(search_);
}

void MapTerrain::addDepthFrame(const perception::PointCloud& cloud, const perception::Pose& trunk_world,
                               const perception::Pose& mount) {
  if (last_position_) map_.addMotion((trunk_world.position - *last_position_).norm());
  last_position_ = trunk_world.position;
  map_.recenter(trunk_world.position);
  perception::Pose camera_world;
  camera_world.rotation = trunk_world.rotation * mount.rotation;
  camera_world.position = trunk_world.apply(mount.position);
  map_.fuse(cloud, camera_world);
  map_.updateSurface();
  ++frames_;
}

void MapTerrain::setTravelDirection(const Vec3& direction_world) {
  const Vec3 d(direction_world.x(), direction_world.y(), 0.0);
  travel_ = d.norm() > 1e-6 ? Vec3(d.normalized()) : Vec3(Vec3::Zero());
}

// Unknown ground keeps the nominal point (the flat-ground guess); known ground moves the foot to the
// best steppable cell nearby, or keeps the nominal x, y at the map's height when none is steppable.
// Stepping short of an edge ahead would repeat at every step (the body slows, the next nominal lands
// there again), so a choice behind the nominal gives way to steppable ground beyond the edge.
Vec3 MapTerrain::landing(Leg /*leg*/, const Vec3& nominal) const {
  constexpr double kBackwardTolerance = 0.01;  // m
  constexpr double kMaxForwardShift = 0.12;    // m: a longer step would overreach the leg
  perception::FootholdChoice choice = perception::searchFoothold(map_, nominal.x(), nominal.y(), search_);
  if (!choice.known) return nominal;
  if (choice.steppable && (choice.position_world - nominal).dot(travel_) < -kBackwardTolerance) {
    const Vec3 beyond = nominal + search_.search_radius * travel_;
    const perception::FootholdChoice ahead = perception::searchFoothold(map_, beyond.x(), beyond.y(), search_);
    const double forward = (ahead.position_world - nominal).dot(travel_);
    if (ahead.steppable && forward > 0.0 && forward <= kMaxForwardShift) choice = ahead;
  }
  const Vec3& p = choice.steppable ? choice.position_world : nominal;
  const std::optional<double> z = map_.height(p.x(), p.y());
  return Vec3(p.x(), p.y(), z ? *z : nominal.z());
}

double MapTerrain::highestGroundBetween(const Vec3& from, const Vec3& to) const {
  const std::optional<double> z = perception::maxHeightAlong(map_, from, to);
  return z ? *z : -std::numeric_limits<double>::infinity();
}

std::vector<std::optional<double>> MapTerrain::profile(const Vec3& origin, const Vec3& heading_world, double length,
                                                       double spacing) const {
  const Vec3 dir = Vec3(heading_world.x(), heading_world.y(), 0.0).normalized();
  std::vector<std::optional<double>> heights;
  for (double s = 0.0; s <= length + 1e-9; s += spacing) {
    const Vec3 p = origin + s * dir;
    heights.push_back(map_.height(p.x(), p.y()));
  }
  return heights;
}

}  // namespace quietstep::control
