#include "quietstep/experiments/simulation_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <thread>

#include "quietstep/common/atomic_file.h"
#include "quietstep/common/build_info.h"
#include "quietstep/common/statistics.h"
#include "quietstep/experiments/csv_log.h"
#include "quietstep/experiments/gait_metrics.h"
#include "quietstep/experiments/run_metrics.h"
#include "quietstep/experiments/sonification.h"
#include "quietstep/sim/session.h"
#include "quietstep/viz/video_recorder.h"

namespace quietstep::experiments {

namespace {

void addSolverStatistics(const control::LocomotionController& controller, RunSummary& summary) {
  const std::vector<double> times = controller.mpcSolveTimes();
  summary.mpc_solve_ms_median = 1e3 * percentile(times, 0.5);
  summary.mpc_solve_ms_p99 = 1e3 * percentile(times, 0.99);
  const control::ControllerStats stats = controller.stats();
  summary.mpc_failures = stats.mpc_failures;
  summary.sensor_rejections = static_cast<double>(stats.sensor_rejections);
}

// Where the sonification goes: the --audio file, or next to the video for its sound track only.
std::string soundPath(const sim::RunOptions& o) { return o.audio_path.empty() ? o.video_path + ".wav" : o.audio_path; }

std::optional<viz::VideoRecorder> makeVideo(const sim::RunOptions& o, robot::MujocoRobot& robot) {
  if (o.video_path.empty()) return std::nullopt;
  viz::VideoOptions v = o.video;
  v.output_path = o.video_path;
  return std::optional<viz::VideoRecorder>(std::in_place, robot.mujocoModel(), v);
}

void writeSummary(const std::string& dir, const RunSummary& summary) {
  AtomicFile json(dir + "/summary.json", "the run summary");
  json.stream() << summary.toJson();
  json.commit();
}

// The simulator's touchdowns (robot/touchdown_monitor.h), one row each; `walking` marks those the
// summary's touchdown and noise metrics count (from the walk's start).
void writeTouchdowns(const std::string& path, const std::vector<robot::TouchdownEvent>& events, double walk_start) {
  AtomicFile file(path, "the touchdowns");
  std::ofstream& csv = file.stream();
  csv << "t,leg,walking,normal_speed_mps,tangential_speed_mps,effective_mass_kg,peak_normal_force_n,"
         "foot_x,foot_y,foot_z,normal_z\n";
  for (const robot::TouchdownEvent& e : events)
    csv << e.time_s << "," << legName(static_cast<Leg>(e.leg)) << "," << (e.time_s >= walk_start ? 1 : 0) << ","
        << e.normal_speed_mps << "," << e.tangential_speed_mps << "," << e.effective_mass_kg << ","
        << e.peak_normal_force_n << "," << e.foot_position_world.x() << "," << e.foot_position_world.y() << ","
        << e.foot_position_world.z() << "," << e.normal_world.z() << "\n";
  file.commit();
}

// The controller's elevation map (perception on): one row per known cell.
void writeMap(const std::string& path, const control::MapTerrain& terrain) {
  AtomicFile file(path, "the elevation map");
  std::ofstream& csv = file.stream();
  const perception::ElevationMap& map = terrain.map();
  csv << "x,y,height,variance,steppability,edge\n";
  for (int ix = 0; ix < map.cellsPerSide(); ++ix)
    for (int iy = 0; iy < map.cellsPerSide(); ++iy) {
      if (!map.known(ix, iy)) continue;
      const perception::CellView c = map.cell(ix, iy);
      const Vec3 p = map.cellCenter(ix, iy);
      csv << p.x() << "," << p.y() << "," << c.height << "," << c.variance << "," << c.steppability << ","
          << (c.edge ? 1 : 0) << "\n";
    }
  file.commit();
}

}  // namespace

RunSummary runSimulation(const sim::RunOptions& o, const TickObserver& observer) {
  const auto wall_start = std::chrono::steady_clock::now();
  sim::Session session(o);
  const sim::RunTimeline& timeline = session.timeline();
  RunMetrics metrics(session.steadyStart(), session.config().body_height, session.robot().rotorInertia());
  std::optional<CsvLog> log;
  if (!o.output_dir.empty()) log.emplace(o.output_dir + "/log.csv");
  std::optional<viz::VideoRecorder> video = makeVideo(o, session.robot());
  // The sound: for --audio, and for the video's sound track (a sonification, from time 0).
  std::optional<MotorSoundTrack> motor_sound;
  if (!o.audio_path.empty() || video) motor_sound.emplace(session.config().control_dt);

  RunSummary summary;
  summary.controller = o.controller.name;
  summary.commanded_speed_mps = o.walk ? session.scriptedCommand(timeline.walk_start).vx : 0.0;
  summary.scenario = o.scenario_name;
  summary.estimator = o.controller.estimator;
  summary.commit = buildCommit();
  const double dt = session.config().control_dt;
  const long ticks = std::lround(timeline.end / dt);
  bool wrote_pause_map = false;
  for (long k = 0; k < ticks; ++k) {
    const double t = session.robot().time();
    session.tick(session.scriptedCommand(t));
    // Real-time mode: the simulated robot keeps wall-clock time, so the MPC thread
    // races the 500 Hz loop as on hardware.
    if (o.controller.realtime) std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(t + dt));
    if (video) video->addFrame(session.robot().mujocoData());
    const sim::TickSample sample{t,
                                 t - timeline.walk_start,
                                 &session.truth(),
                                 &session.truthAtSample(),
                                 &session.sensors(),
                                 &session.controller().estimatedState(),
                                 &session.controller().info(),
                                 &session.command()};
    metrics.add(sample);
    if (motor_sound) motor_sound->add(session.sensors().tau_est);
    if (log) log->write(sample);
    // The map when the robot first stands at the first step (the stairs in view), for the E5 figure.
    if (log && !wrote_pause_map && session.controller().terrain() != nullptr &&
        sample.info->stair_phase == behavior::StairPhase::kPauseAtStep && sample.info->mode == behavior::Mode::kStand) {
      writeMap(o.output_dir + "/map_first_pause.csv", *session.controller().terrain());
      wrote_pause_map = true;
    }
    if (observer) observer(sample);
    const std::string reason = session.fallReason();
    if (!reason.empty()) {
      summary.fell = true;
      summary.failure_reason = reason;
      summary.failure_time_s = t - timeline.walk_start;
      break;
    }
  }
  if (log) log->finish();
  if (video) video->finish();
  if (motor_sound) {
    const std::vector<float> audio = sonify(session.robot().touchdowns(), *motor_sound,
                                            o.audio_walk_only ? timeline.walk_start : 0.0, session.robot().time());
    writeWav(soundPath(o), audio, SonificationSettings{}.sample_rate);
    // The video's sound track: the same sonification over the same time (both start at time 0).
    if (video) {
      viz::addAudioTrack(video->options(), soundPath(o));
      if (o.audio_path.empty()) std::filesystem::remove(soundPath(o));
    }
  }
  metrics.addTouchdowns(session.robot().touchdowns(), timeline.walk_start);
  metrics.finish(summary);
  if (o.terrain.type == "course") summary.course_completed = courseCompleted(summary, sim::stairGeometry(o.terrain));
  addSolverStatistics(session.controller(), summary);
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!o.output_dir.empty()) {
    writeTouchdowns(o.output_dir + "/touchdowns.csv", session.robot().touchdowns(), timeline.walk_start);
    writeSummary(o.output_dir, summary);
  }
  if (!o.output_dir.empty() && session.controller().terrain() != nullptr)
    writeMap(o.output_dir + "/map.csv", *session.controller().terrain());
  return summary;
}

}  // namespace quietstep::experiments
