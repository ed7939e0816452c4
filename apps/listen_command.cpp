#include "listen_command.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "quietstep/experiments/simulation_run.h"
#include "quietstep/experiments/sonification.h"

namespace quietstep::apps {

struct ListenCommand {
  CLI::App* app = nullptr;
  double speed = 1.0;
  double duration = 10.0;
  std::string out = "out/listen";
};

std::shared_ptr<ListenCommand> addListenCommand(CLI::App& app) {
  auto c = std::make_shared<ListenCommand>();
  c->app = app.add_subcommand("listen",
                              "The quiet and the default-like profile walking at one speed, one after the other in "
                              "one WAV: a sonification of the simulation's noise proxies, not a recording");
  c->app->add_option("--speed", c->speed, "Forward speed, m/s")->capture_default_str();
  c->app->add_option("--duration", c->duration, "Seconds of walking per profile")->capture_default_str();
  c->app->add_option("--out", c->out, "Output folder (quiet.wav, default-like.wav, quiet-then-default-like.wav)")
      ->capture_default_str();
  return c;
}

namespace {

// One profile's walk, its sonified walking phase read back from the WAV the run wrote.
std::vector<float> walkAndSonify(const ListenCommand& c, const std::string& profile, const std::string& wav,
                                 bool& fell) {
  sim::RunOptions o;
  o.controller.name = "nmpc";
  o.controller.profile = "config/" + profile + ".yaml";
  o.speed = c.speed;
  o.duration = c.duration;
  o.output_dir = "";
  o.audio_path = wav;
  o.audio_walk_only = true;
  const experiments::RunSummary s = experiments::runSimulation(o);
  std::printf(
      "  %-13s impact proxy %.1f dB, motor proxy %.1f dB (re the proxies' units), touchdowns %.2f / %.2f m/s "
      "mean / p95%s\n",
      profile.c_str(), s.impact_noise_proxy_db, s.motor_noise_proxy_db, s.touchdown_speed_mean_mps,
      s.touchdown_speed_p95_mps, s.fell ? ", FELL" : "");
  fell = fell || s.fell;
  return experiments::readWav(wav, nullptr);
}

}  // namespace

bool runListenCommand(const ListenCommand& c, int& exit_code) {
  if (!c.app->parsed()) return false;
  if (!(c.speed > 0.0 && c.speed <= 2.0)) throw std::runtime_error("listen: --speed must be in (0, 2] m/s");
  if (!(c.duration > 0.0 && c.duration <= 120.0)) throw std::runtime_error("listen: --duration must be in (0, 120] s");
  std::filesystem::create_directories(c.out);
  std::printf("quietstep listen: %.2f m/s, %.0f s per profile (a sonification of the simulation, not a recording)\n",
              c.speed, c.duration);
  bool fell = false;
  const std::vector<float> quiet = walkAndSonify(c, "quiet", c.out + "/quiet.wav", fell);
  const std::vector<float> loud = walkAndSonify(c, "default-like", c.out + "/default-like.wav", fell);
  const int rate = experiments::SonificationSettings{}.sample_rate;
  const std::string ab = c.out + "/quiet-then-default-like.wav";
  experiments::writeWav(ab, experiments::concatenate(quiet, 1.0, loud, rate), rate);
  std::printf("  written       %s/quiet.wav, %s/default-like.wav, %s\n", c.out.c_str(), c.out.c_str(), ab.c_str());
  exit_code = fell ? 2 : 0;
  return true;
}

}  // namespace quietstep::apps
