// One frame of the simulated D435 (perception/depth_camera.h) with the default config
// (212 x 120 rays, the stereo noise model): the Go1 standing on the flat floor, and in
// front of a 30-box staircase (13 cm rise, 30 cm tread), on 1 and 2 threads. mj_ray loops
// over every geom, so the staircase shows how the cost grows with the scene; the noise-off run
// shows what the D435 model adds to the rays. Counters:
// us_per_ray (wall time of the frame / rays) and the number of valid points.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "quietstep/common/paths.h"
#include "quietstep/perception/depth_camera.h"

namespace {

namespace fs = std::filesystem;

enum Scene { kFlat = 0, kStairs = 1 };
constexpr int kStairBoxes = 30;

// The Go1 on a floor, plus the staircase; written to a scratch file (MuJoCo 2.2.2 loads files
// only, and resolves <include> relative to the including file).
std::string writeScene(Scene scene) {
  const fs::path dir = fs::temp_directory_path();
  const fs::path path =
      dir / ("qs_bench_depth_camera_" + std::to_string(scene) + "_" + std::to_string(::getpid()) + ".xml");
  std::ofstream out(path);
  out << "<mujoco model=\"bench camera\">\n  <include file=\""
      << fs::relative(quietstep::projectPath("models/go1/go1.xml"), dir).string() << "\"/>\n  <worldbody>\n"
      << "    <geom name=\"floor\" type=\"plane\" size=\"0 0 0.05\"/>\n";
  if (scene == kStairs) {
    for (int k = 1; k <= kStairBoxes; ++k) {  // step k: a box from the floor to 0.13 k, 0.3 m deep, from 0.8 m ahead
      const double top = 0.13 * k, x = 0.8 + 0.3 * (k - 1) + 0.15;
      out << "    <geom type=\"box\" size=\"0.15 0.6 " << top / 2 << "\" pos=\"" << x << " 0 " << top / 2 << "\"/>\n";
    }
  }
  out << "  </worldbody>\n</mujoco>\n";
  if (!out) throw std::runtime_error("bench_depth_camera: cannot write " + path.string());
  return path.string();
}

void BM_DepthFrame(benchmark::State& state) {
  const std::string path = writeScene(static_cast<Scene>(state.range(0)));
  char error[1000] = "";
  mjModel* model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  fs::remove(path);
  if (model == nullptr) {
    state.SkipWithError(error);
    return;
  }
  mjData* data = mj_makeData(model);
  mj_resetDataKeyframe(model, data, mj_name2id(model, mjOBJ_KEY, "stand"));
  mj_forward(model, data);

  quietstep::perception::DepthCameraConfig config;
  config.threads = static_cast<int>(state.range(1));
  config.noise = state.range(2) != 0;
  quietstep::perception::DepthCamera camera(model, config);
  size_t points = 0;
  for (auto _ : state) {
    const quietstep::perception::PointCloud cloud = camera.capture(data, data->time);
    points = cloud.points.size();
    benchmark::DoNotOptimize(cloud.points.data());
  }
  const double rays = static_cast<double>(config.width) * config.height;
  state.counters["us_per_ray"] =
      benchmark::Counter(rays * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["points"] = static_cast<double>(points);
  state.counters["geoms"] = model->ngeom;
  mj_deleteData(data);
  mj_deleteModel(model);
}
BENCHMARK(BM_DepthFrame)
    ->ArgNames({"stairs", "threads", "noise"})
    ->Args({kFlat, 1, 1})
    ->Args({kFlat, 2, 1})
    ->Args({kStairs, 1, 1})
    ->Args({kStairs, 2, 1})
    ->Args({kFlat, 1, 0})  // rays only: the rest of the frame is the D435 model
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
