#include "quietstep/perception/foothold_search.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace quietstep::perception {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kMaxSearchRadius = 1.0;  // m; a foothold search beyond a leg's reach is a bug

[[noreturn]] void throwInvalid(const std::string& what, double value, const std::string& rule) {
  std::ostringstream msg;
  msg.precision(17);
  msg << what << " = " << value << " is invalid (" << rule << ")";
  throw std::invalid_argument(msg.str());
}

// Names are plain C strings so that a passing check allocates nothing (the queries run every tick).
void requireNonNegative(const char* what, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) throwInvalid(what, value, "must be finite and >= 0");
}

void requireFinite(const char* what, double value) {
  if (!std::isfinite(value)) throwInvalid(what, value, "must be finite");
}

// Range of map indices (along one axis) whose cells can hold points in [lo, hi]; one cell of slack so that
// rounding never drops a cell (the callers test the exact distance to each centre).
void indexRange(double lo, double hi, double first_cell_edge, double resolution, int n, int& i0, int& i1) {
  const double f0 = std::floor((lo - first_cell_edge) / resolution) - 1.0;
  const double f1 = std::floor((hi - first_cell_edge) / resolution) + 1.0;
  i0 = static_cast<int>(std::clamp(f0, 0.0, static_cast<double>(n)));
  i1 = static_cast<int>(std::clamp(f1, -1.0, static_cast<double>(n - 1)));
}

}  // namespace

void validate(const FootholdSearchSettings& c) {
  if (!(std::isfinite(c.search_radius) && c.search_radius > 0.0 && c.search_radius <= kMaxSearchRadius)) {
    throwInvalid("FootholdSearchSettings.search_radius", c.search_radius, "must be in (0, 1] m");
  }
  requireNonNegative("FootholdSearchSettings.distance_weight", c.distance_weight);
  requireNonNegative("FootholdSearchSettings.slope_weight", c.slope_weight);
  requireNonNegative("FootholdSearchSettings.edge_weight", c.edge_weight);
  requireNonNegative("FootholdSearchSettings.edge_clearance", c.edge_clearance);
  requireNonNegative("FootholdSearchSettings.height_weight", c.height_weight);
}

FootholdChoice searchFoothold(const ElevationMap& map, double nominal_x, double nominal_y,
                              const FootholdSearchSettings& config, std::optional<std::pair<Vec3, double>> region) {
  validate(config);
  if (config.edge_clearance > map.config().max_edge_distance) {
    throwInvalid(
        "FootholdSearchSettings.edge_clearance", config.edge_clearance,
        "must be <= ElevationMapSettings.max_edge_distance = " + std::to_string(map.config().max_edge_distance) +
            ", beyond which the map does not measure edge distances");
  }
  requireFinite("searchFoothold: nominal_x", nominal_x);
  requireFinite("searchFoothold: nominal_y", nominal_y);
  if (region) {
    requireFinite("searchFoothold: region centre x", region->first.x());
    requireFinite("searchFoothold: region centre y", region->first.y());
    requireNonNegative("searchFoothold: region radius", region->second);
  }
  auto inRegion = [&](double x, double y) {
    if (!region) return true;
    const double dx = x - region->first.x(), dy = y - region->first.y();
    return dx * dx + dy * dy <= region->second * region->second;
  };
  const double res = map.config().resolution;
  const int n = map.cellsPerSide();
  const Vec3 first_centre = map.cellCenter(0, 0);
  const double r = config.search_radius;
  int ix0 = 0, ix1 = 0, iy0 = 0, iy1 = 0;
  indexRange(nominal_x - r, nominal_x + r, first_centre.x() - 0.5 * res, res, n, ix0, ix1);
  indexRange(nominal_y - r, nominal_y + r, first_centre.y() - 0.5 * res, res, n, iy0, iy1);
  // Calls visit(centre, cell, distance) for every known cell whose centre is in the search disc.
  auto forEachKnownCell = [&](auto&& visit) {
    for (int iy = iy0; iy <= iy1; ++iy) {
      for (int ix = ix0; ix <= ix1; ++ix) {
        const Vec3 centre = map.cellCenter(ix, iy);
        const double dx = centre.x() - nominal_x, dy = centre.y() - nominal_y;
        if (dx * dx + dy * dy > r * r) continue;
        const CellView v = map.cell(ix, iy);
        if (v.known) visit(centre, v, std::sqrt(dx * dx + dy * dy));
      }
    }
  };
  auto steppableInRegion = [&](const Vec3& centre, const CellView& v) {
    return v.steppability > 0.0 && inRegion(centre.x(), centre.y());
  };

  // The floor of the height term: the lowest steppable cell of the region (a first pass, only when used).
  double lowest_steppable = kInfinity;
  if (config.height_weight > 0.0) {
    forEachKnownCell([&](const Vec3& centre, const CellView& v, double) {
      if (steppableInRegion(centre, v)) lowest_steppable = std::min(lowest_steppable, v.height);
    });
  }
  auto cost = [&](const CellView& v, double distance) {
    const double above = lowest_steppable < kInfinity ? std::max(0.0, v.height - lowest_steppable) : 0.0;
    return config.distance_weight * distance + config.slope_weight * v.slope +
           config.edge_weight * std::max(0.0, config.edge_clearance - v.edge_distance) + config.height_weight * above;
  };

  // The nominal point competes first, with distance 0; a cell must be strictly better to move the foot.
  CellView nominal;
  if (const std::optional<CellIndex> index = map.cellAt(nominal_x, nominal_y)) nominal = map.cell(index->ix, index->iy);
  bool known = nominal.known;
  double best_cost = kInfinity;
  bool best_is_nominal = false;
  if (nominal.steppability > 0.0 && inRegion(nominal_x, nominal_y)) {
    best_cost = cost(nominal, 0.0);
    best_is_nominal = true;
  }
  Vec3 best_position = Vec3::Zero(), best_normal = Vec3::UnitZ();
  double nearest_known_distance = kInfinity, nearest_known_height = 0.0;
  forEachKnownCell([&](const Vec3& centre, const CellView& v, double distance) {
    known = true;
    if (distance < nearest_known_distance) nearest_known_distance = distance, nearest_known_height = v.height;
    if (!steppableInRegion(centre, v)) return;
    const double c = cost(v, distance);
    if (c < best_cost) {
      best_cost = c;
      best_is_nominal = false;
      best_position = centre;  // its z is the cell height
      best_normal = v.normal;
    }
  });

  FootholdChoice choice;
  choice.known = known;
  choice.position_world = Vec3(nominal_x, nominal_y, 0.0);
  if (best_cost < kInfinity) {
    choice.steppable = true;
    choice.score = best_cost;
    if (best_is_nominal) {
      choice.position_world.z() = nominal.height;
      choice.normal_world = nominal.normal;
    } else {
      choice.adjusted = true;
      choice.position_world = best_position;
      choice.normal_world = best_normal;
    }
    return choice;
  }
  choice.score = kInfinity;
  if (known) {
    choice.position_world.z() = nominal.known ? nominal.height : nearest_known_height;
    if (nominal.has_normal) choice.normal_world = nominal.normal;
  }
  return choice;
}

std::optional<double> maxHeightAlong(const ElevationMap& map, const Vec3& from_world, const Vec3& to_world) {
  requireFinite("maxHeightAlong: from_world.x", from_world.x());
  requireFinite("maxHeightAlong: from_world.y", from_world.y());
  requireFinite("maxHeightAlong: to_world.x", to_world.x());
  requireFinite("maxHeightAlong: to_world.y", to_world.y());
  // Clip the segment a + t (b - a), t in [0, 1], to the map square (Liang–Barsky): cells outside are
  // unknown anyway, and the traversal below then visits at most 2n + 1 cells.
  const double res = map.config().resolution;
  const int n = map.cellsPerSide();
  const Vec3 first_centre = map.cellCenter(0, 0);
  const double lo[2] = {first_centre.x() - 0.5 * res, first_centre.y() - 0.5 * res};
  const double a[2] = {from_world.x(), from_world.y()};
  const double d[2] = {to_world.x() - from_world.x(), to_world.y() - from_world.y()};
  double t0 = 0.0, t1 = 1.0;
  for (int axis = 0; axis < 2; ++axis) {
    const double hi = lo[axis] + n * res;
    if (d[axis] == 0.0) {
      if (a[axis] < lo[axis] || a[axis] > hi) return std::nullopt;
      continue;
    }
    double enter = (lo[axis] - a[axis]) / d[axis], leave = (hi - a[axis]) / d[axis];
    if (enter > leave) std::swap(enter, leave);
    t0 = std::max(t0, enter);
    t1 = std::min(t1, leave);
    if (t0 > t1) return std::nullopt;
  }
  // Amanatides–Woo traversal in cell units: step into whichever neighbour the segment reaches first.
  const double x = (a[0] + t0 * d[0]) / res, y = (a[1] + t0 * d[1]) / res;
  const double dx = (t1 - t0) * d[0] / res, dy = (t1 - t0) * d[1] / res;
  std::int64_t cx = static_cast<std::int64_t>(std::floor(x)), cy = static_cast<std::int64_t>(std::floor(y));
  const std::int64_t end_x = static_cast<std::int64_t>(std::floor(x + dx));
  const std::int64_t end_y = static_cast<std::int64_t>(std::floor(y + dy));
  const int step_x = dx > 0.0 ? 1 : -1, step_y = dy > 0.0 ? 1 : -1;
  double next_x = dx == 0.0 ? kInfinity : (step_x > 0 ? double(cx) + 1.0 - x : x - double(cx)) / std::abs(dx);
  double next_y = dy == 0.0 ? kInfinity : (step_y > 0 ? double(cy) + 1.0 - y : y - double(cy)) / std::abs(dy);
  const double delta_x = dx == 0.0 ? kInfinity : 1.0 / std::abs(dx);
  const double delta_y = dy == 0.0 ? kInfinity : 1.0 / std::abs(dy);
  const std::int64_t steps = std::abs(end_x - cx) + std::abs(end_y - cy);

  std::optional<double> highest;
  auto visit = [&](std::int64_t i, std::int64_t j) {
    if (const std::optional<double> h = map.height((double(i) + 0.5) * res, (double(j) + 0.5) * res)) {
      if (!highest || *h > *highest) highest = *h;
    }
  };
  visit(cx, cy);
  for (std::int64_t k = 0; k < steps; ++k) {
    // The end-cell guards keep rounding from stepping past the last column or row.
    const bool along_x = cy == end_y || (cx != end_x && next_x < next_y);
    if (along_x) {
      cx += step_x;
      next_x += delta_x;
    } else {
      cy += step_y;
      next_y += delta_y;
    }
    visit(cx, cy);
  }
  return highest;
}

void describe(SettingsVisitor& v, FootholdSearchSettings& s) {
  v.field("search_radius", s.search_radius, {0.01, 0.3}, "m around the nominal foothold");
  v.field("distance_weight", s.distance_weight, {0.0, 100.0}, "cost per m moved from the nominal");
  v.field("slope_weight", s.slope_weight, {0.0, 100.0}, "cost (m) per rad of slope");
  v.field("edge_weight", s.edge_weight, {0.0, 100.0}, "cost per m inside the edge clearance");
  v.field("edge_clearance", s.edge_clearance, {0.0, 0.5}, "m, edges closer than this cost (<= map.max_edge_distance)");
  v.field("height_weight", s.height_weight, {0.0, 100.0},
          "cost per m above the lowest steppable cell nearby (flat walking among loose objects; 0 on stairs)");
}

}  // namespace quietstep::perception
