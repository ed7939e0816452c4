// Elevation map and foothold search costs on a synthetic staircase (13 cm rise, 60 cm tread, first riser
// 0.6 m ahead) seen by a decimated D435 (87° × 58°, Intel's depth noise) 0.30 m above the floor, pitched
// 30° down, as the map sees it in the closed loop:
//   - one fuse() of a frame, one updateSurface() after it, both together (static robot, a new noise
//     realisation every frame; and walking: the robot moves 6 cm per frame, ping-ponging over 0.3 m);
//   - the full recomputeSurface() for comparison with the incremental update;
//   - one searchFoothold() and one maxHeightAlong() query on the converged map.
// 106 × 60 rays give ~6 300 points, 212 × 120 (the depth camera's default) ~25 000. Heap allocations
// per operation are reported as a counter (they must be 0). Run with --benchmark_repetitions=N for medians.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "quietstep/perception/elevation_map.h"
#include "quietstep/perception/foothold_search.h"

#include "../tests/support/malloc_counter.h"

namespace {

using namespace quietstep;
using namespace quietstep::perception;

constexpr double kPi = 3.14159265358979323846;
constexpr int kFrames = 20;  // two walking cycles

// The same analytic staircase as tests/perception/test_elevation_map.cpp.
struct Staircase {
  double first_riser = 0.6, rise = 0.13, tread = 0.6;
  int steps = 4;

  double heightAt(double x) const {
    if (x < first_riser) return 0.0;
    return rise * std::min(steps, static_cast<int>(std::floor((x - first_riser) / tread)) + 1);
  }
  std::optional<double> intersect(const Vec3& o, const Vec3& d) const {
    double best = std::numeric_limits<double>::infinity();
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
    if (!std::isfinite(best)) return std::nullopt;
    return best;
  }
};

Pose camera(double robot_x) {
  const double pitch = 30.0 * kPi / 180.0;
  const Vec3 forward(std::cos(pitch), 0.0, -std::sin(pitch)), right(0.0, -1.0, 0.0);
  Pose pose;
  pose.rotation << right, forward.cross(right), forward;
  pose.position = Vec3(robot_x + 0.25, 0.0, 0.30);
  return pose;
}

PointCloud frame(const Pose& cam, int width, int height, std::mt19937& rng) {
  const double fx = (width / 2.0) / std::tan(87.0 * kPi / 360.0), fy = (height / 2.0) / std::tan(58.0 * kPi / 360.0);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Staircase stairs;
  PointCloud cloud;
  cloud.lateral_sigma_per_m = 1.0 / 447.0;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Vec3 ray = Vec3((u + 0.5 - width / 2.0) / fx, (v + 0.5 - height / 2.0) / fy, 1.0).normalized();
      const std::optional<double> t = stairs.intersect(cam.position, cam.rotation * ray);
      if (!t) continue;
      const Vec3 p = *t * ray;
      const double sigma = p.z() * p.z() * 0.08 / (447.0 * 0.05);
      const double z = p.z() + sigma * unit(rng);
      if (z < 0.18 || z > 3.0) continue;
      cloud.points.push_back(p * (z / p.z()));
      cloud.depth_sigma.push_back(sigma);
    }
  }
  return cloud;
}

// kFrames frames; walking: robot x = 0, 0.06, ..., 0.30, then back to 0.06 (a ping-pong of 6 cm steps).
struct Sequence {
  std::vector<double> robot_x;
  std::vector<PointCloud> clouds;
};

Sequence sequence(int width, int height, bool walking) {
  std::mt19937 rng(1);
  Sequence s;
  for (int k = 0; k < kFrames; ++k) {
    const int step = k % 10 <= 5 ? k % 10 : 10 - k % 10;  // 0 1 2 3 4 5 4 3 2 1 0 ...
    s.robot_x.push_back(walking ? 0.06 * step : 0.0);
    s.clouds.push_back(frame(camera(s.robot_x.back()), width, height, rng));
  }
  return s;
}

ElevationMap primedMap(const Sequence& s) {
  ElevationMap map;
  for (int k = 0; k < kFrames; ++k) {
    map.recenter(Vec3(s.robot_x[k], 0.0, 0.0));
    map.fuse(s.clouds[k], camera(s.robot_x[k]));
  }
  map.updateSurface();
  return map;
}

struct AllocationCount {
  long total = 0;
  void start() {
#if QS_COUNT_MALLOC
    g_allocations = 0;
    g_counting = true;
#endif
  }
  void stop() {
#if QS_COUNT_MALLOC
    g_counting = false;
    total += g_allocations;
#endif
  }
};

enum class Part { kFuse, kSurface, kBoth };

// Args: image width (106 or 212 rays; height in proportion), walking (0 or 1).
void mapUpdate(benchmark::State& state, Part part) {
  const int width = static_cast<int>(state.range(0)), height = width * 60 / 106;
  const bool walking = state.range(1) != 0;
  const Sequence s = sequence(width, height, walking);
  ElevationMap map = primedMap(s);
  AllocationCount allocations;
  long points = 0;
  int k = 0;
  for (auto _ : state) {
    const double previous_x = s.robot_x[(k + kFrames - 1) % kFrames];
    if (part == Part::kSurface) state.PauseTiming();
    allocations.start();
    map.recenter(Vec3(s.robot_x[k], 0.0, 0.0));
    map.addMotion(std::abs(s.robot_x[k] - previous_x));
    map.fuse(s.clouds[k], camera(s.robot_x[k]));
    allocations.stop();
    if (part == Part::kSurface) state.ResumeTiming();
    if (part == Part::kFuse) state.PauseTiming();
    allocations.start();
    map.updateSurface();
    allocations.stop();
    if (part == Part::kFuse) state.ResumeTiming();
    points += static_cast<long>(s.clouds[k].points.size());
    k = (k + 1) % kFrames;
  }
  state.counters["points"] = double(points) / state.iterations();
  state.counters["allocs"] = double(allocations.total) / state.iterations();
}

void BM_Fuse(benchmark::State& state) { mapUpdate(state, Part::kFuse); }
void BM_UpdateSurface(benchmark::State& state) { mapUpdate(state, Part::kSurface); }
void BM_FuseAndSurface(benchmark::State& state) { mapUpdate(state, Part::kBoth); }

void BM_RecomputeSurface(benchmark::State& state) {
  ElevationMap map = primedMap(sequence(106, 60, false));
  for (auto _ : state) map.recomputeSurface();
}

// Nominal footholds around the first riser and on the floor and tread, 8 × 8 points 2.3 cm apart.
std::vector<Vec3> nominals() {
  std::vector<Vec3> points;
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) points.emplace_back(0.52 + 0.023 * i, -0.08 + 0.023 * j, 0.0);
  }
  return points;
}

void BM_SearchFoothold(benchmark::State& state) {
  const ElevationMap map = primedMap(sequence(106, 60, false));
  const std::vector<Vec3> points = nominals();
  const FootholdSearchSettings config;
  AllocationCount allocations;
  int k = 0, adjusted = 0;
  for (auto _ : state) {
    allocations.start();
    const FootholdChoice choice = searchFoothold(map, points[k].x(), points[k].y(), config);
    allocations.stop();
    benchmark::DoNotOptimize(choice);
    adjusted += choice.adjusted ? 1 : 0;
    k = (k + 1) % static_cast<int>(points.size());
  }
  state.counters["adjusted"] = double(adjusted) / state.iterations();
  state.counters["allocs"] = double(allocations.total) / state.iterations();
}

void BM_MaxHeightAlong(benchmark::State& state) {
  const ElevationMap map = primedMap(sequence(106, 60, false));
  const std::vector<Vec3> points = nominals();
  AllocationCount allocations;
  int k = 0;
  for (auto _ : state) {
    const Vec3& to = points[k];
    allocations.start();
    const std::optional<double> h = maxHeightAlong(map, to - Vec3(0.3, 0.02, 0.0), to);  // a 30 cm swing
    allocations.stop();
    benchmark::DoNotOptimize(h);
    k = (k + 1) % static_cast<int>(points.size());
  }
  state.counters["allocs"] = double(allocations.total) / state.iterations();
}

void mapUpdateArgs(benchmark::internal::Benchmark* b) {
  b->ArgsProduct({{106, 212}, {0, 1}})->ArgNames({"width", "walking"})->Unit(benchmark::kMicrosecond);
}
BENCHMARK(BM_Fuse)->Apply(mapUpdateArgs);
BENCHMARK(BM_UpdateSurface)->Apply(mapUpdateArgs);
BENCHMARK(BM_FuseAndSurface)->Apply(mapUpdateArgs);
BENCHMARK(BM_RecomputeSurface)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SearchFoothold)->Unit(benchmark::kNanosecond);
BENCHMARK(BM_MaxHeightAlong)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
