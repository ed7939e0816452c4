#pragma once
// The terrain the controller steps on when perception is on: an elevation map fed with depth
// frames, seen by the footstep planner through FootholdTerrain (footholds on steppable cells,
// swing clearance) and by the stair behaviour through the height profile ahead.
#include <optional>
#include <vector>

#include "quietstep/perception/elevation_map.h"
#include "quietstep/perception/foothold_search.h"
#include "quietstep/perception/point_cloud.h"
#include "quietstep/planning/footstep_planner.h"

namespace quietstep::control {

class MapTerrain final : public planning::FootholdTerrain {
 public:
  MapTerrain(perception::ElevationMapSettings map, perception::FootholdSearchSettings search);

  // Fuses one depth frame taken with the trunk at `trunk_world` (the estimate) and the camera at
  // `mount` on the trunk; the map follows the robot and grows its variances with the distance travelled.
  void addDepthFrame(const perception::PointCloud& cloud, const perception::Pose& trunk_world,
                     const perception::Pose& mount);

  // The direction the body travels (world, horizontal): a foothold pushed back from an edge ahead is
  // replaced by steppable ground beyond the edge, so the robot steps onto a stair instead of stalling at it.
  void setTravelDirection(const Vec3& direction_world);

  Vec3 landing(Leg leg, const Vec3& nominal) const override;
  double highestGroundBetween(const Vec3& from, const Vec3& to) const override;
  std::optional<double> heightAt(double x, double y) const override { return map_.height(x, y); }

  // Ground heights at `spacing` steps from `origin` (x, y) along the unit direction (x, y) of
  // `heading_world`, up to `length`; unknown cells are std::nullopt.
  std::vector<std::optional<double>> profile(const Vec3& origin, const Vec3& heading_world, double length,
                                             double spacing) const;

  const perception::ElevationMap& map() const { return map_; }
  int frames() const { return frames_; }

 private:
  perception::ElevationMap map_;
  perception::FootholdSearchSettings search_;
  std::optional<Vec3> last_position_;
  Vec3 travel_ = Vec3::Zero();  // unit, or zero when standing
  int frames_ = 0;
};

}  // namespace quietstep::control
