#pragma once
// Terrain-aware foothold adjustment (Kim et al. ICRA 2020, scored instead of first-found; see
// docs/references.md [footholds]) and the terrain profile under a swing.
//
// searchFoothold() looks at the map cells whose centres lie within search_radius of the nominal foothold
// (and inside the optional kinematic disc) and picks the lowest cost
//   cost = distance_weight * |xy - nominal| + slope_weight * slope + edge_weight * max(0, edge_clearance - d_edge)
//          + height_weight * (height - lowest steppable height in the region)
// among the steppable ones (ElevationMap::steppability > 0, which already excludes edges, the band of
// min_edge_distance around them, steep and rough cells). The nominal point itself competes with distance 0
// when its own cell is steppable, so on good ground the foot is not moved. Costs are in metres of
// displacement: with the defaults a 0.1 rad slope is worth moving 5 mm, and each centimetre inside the
// 8 cm clearance band around an edge is worth moving 1.5 cm away from it. The height term (0 by default, so
// that a stair is stepped onto) is for flat walking among loose objects: the top of a box is flat and
// steppable, but it slides or tips under a foot, so with height_weight 3 a landing 5 cm above the floor
// around it is worth moving 15 cm to reach the floor. The floor is the lowest steppable cell of the
// region: one low outlier cell moves it, and on a slope the term pulls landings downhill.
//
// Allocation-free and O(cells in the search disc): about 80 cells at 2 cm and 10 cm radius.
#include <optional>
#include <utility>

#include "quietstep/common/settings.h"
#include "quietstep/common/types.h"
#include "quietstep/perception/elevation_map.h"

namespace quietstep::perception {

struct FootholdSearchSettings {  // validated by validate() and by every searchFoothold() call
  double search_radius = 0.10;   // m, around the nominal foothold, > 0
  double distance_weight = 1.0;  // per m of displacement from the nominal, >= 0
  double slope_weight = 0.05;    // m per rad of slope, >= 0
  double edge_weight = 1.5;      // per m inside the clearance band, >= 0
  double edge_clearance = 0.08;  // m, edges closer than this cost; <= the map's max_edge_distance
  double height_weight = 0.0;    // per m above the lowest steppable cell of the region, >= 0
};

// Throws std::invalid_argument naming the first bad field.
void validate(const FootholdSearchSettings& config);
void describe(SettingsVisitor& v, FootholdSearchSettings& s);

struct FootholdChoice {
  Vec3 position_world = Vec3::Zero();  // x, y of the chosen cell centre (or nominal when not adjusted);
                                       // z = terrain height there (0 when !known)
  Vec3 normal_world = Vec3::UnitZ();   // +z when unknown
  bool known = false;      // the map had data around the nominal point (a known cell in the search disc)
  bool adjusted = false;   // moved away from the nominal
  bool steppable = false;  // false: nothing steppable in the region; the nominal point was kept (with the
                           // height of its cell, or of the nearest known cell when its own is unknown)
  double score = 0.0;      // cost of the choice (lower is better); +infinity when !steppable
};

// The lowest-cost steppable location near the nominal foothold within the search radius (a disc, optionally
// clipped to a kinematic region given as a centre, z ignored, and radius): never a cell closer to an edge
// than min_edge_distance. If nothing in the region is steppable, the nominal point with the map height
// (known = true, adjusted = false, steppable = false). Throws std::invalid_argument on a bad config, a
// non-finite nominal or region, or edge_clearance > map.config().max_edge_distance.
FootholdChoice searchFoothold(const ElevationMap& map, double nominal_x, double nominal_y,
                              const FootholdSearchSettings& config, std::optional<std::pair<Vec3, double>> region = {});

// The highest known terrain in the cells the straight x-y segment between two points passes through (for
// the swing apex to clear; the foot radius and clearance are the caller's). std::nullopt if none of those
// cells is known. Throws std::invalid_argument on non-finite points.
std::optional<double> maxHeightAlong(const ElevationMap& map, const Vec3& from_world, const Vec3& to_world);

}  // namespace quietstep::perception
