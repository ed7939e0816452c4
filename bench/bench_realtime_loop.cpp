// Jitter of the real-time loop (common/realtime_loop.h) on this machine: 500 Hz with a
// small synthetic workload per tick, then the lateness percentiles and overruns.
// Not a Google Benchmark: one long run is the measurement.
//
//   bench_realtime_loop [--seconds N] [--priority P] [--cpu C] [--lock-memory] [--work-us W]
//
// --priority 1..99 asks for SCHED_FIFO (root, CAP_SYS_NICE or an rtprio limit); Ctrl-C
// stops early and still prints the statistics.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "quietstep/common/realtime_loop.h"

namespace {

std::atomic<quietstep::RealtimeLoop*> g_loop{nullptr};  // for the signal handler

void onSignal(int) {
  if (quietstep::RealtimeLoop* loop = g_loop.load()) loop->stop();
}

struct Options {
  double seconds = 60.0;
  double work_us = 100.0;  // synthetic workload per tick
  quietstep::RealtimeConfig realtime;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "bench_realtime_loop: %s\nusage: bench_realtime_loop [--seconds N] [--priority P] [--cpu C] "
               "[--lock-memory] [--work-us W]\n", why);
  std::exit(2);
}

double number(int& i, int argc, char** argv) {
  if (i + 1 >= argc) usage((std::string(argv[i]) + " needs a value").c_str());
  char* end = nullptr;
  const double v = std::strtod(argv[++i], &end);
  if (end == argv[i] || *end != '\0' || !std::isfinite(v)) usage((std::string("not a number: ") + argv[i]).c_str());
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--seconds") o.seconds = number(i, argc, argv);
    else if (arg == "--priority") o.realtime.priority = static_cast<int>(number(i, argc, argv));
    else if (arg == "--cpu") o.realtime.cpu = static_cast<int>(number(i, argc, argv));
    else if (arg == "--work-us") o.work_us = number(i, argc, argv);
    else if (arg == "--lock-memory") o.realtime.lock_memory = true;
    else usage(("unknown option " + arg).c_str());
  }
  if (!(o.seconds > 0.0 && o.seconds <= 86400.0)) usage("--seconds must be in (0, 86400]");
  if (!(o.work_us >= 0.0 && o.work_us < 1000.0)) usage("--work-us must be in [0, 1000)");
  return o;
}

// Busy arithmetic for about `us` microseconds (a stand-in for estimation + WBC).
double syntheticWork(double us) {
  double x = 0.0;
  const double end = quietstep::monotonicSeconds() + 1e-6 * us;
  for (int k = 0; quietstep::monotonicSeconds() < end; ++k)
    for (int j = 0; j < 64; ++j) x += std::sqrt(1.0 + (k + j) % 17);
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    quietstep::RealtimeLoop loop(o.realtime);
    g_loop = &loop;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    const auto cycles = static_cast<std::uint64_t>(std::llround(o.seconds / o.realtime.period));
    volatile double sink = 0.0;
    loop.run([&](std::uint64_t cycle) {
      sink = sink + syntheticWork(o.work_us);
      return cycle + 1 < cycles;
    });
    g_loop = nullptr;
    const quietstep::LoopTimingStats s = loop.stats();
    std::printf("realtime loop: %.0f Hz for %.1f s, priority %d (%s), cpu %d, memory %s, workload %.0f us/tick\n",
                1.0 / o.realtime.period, (s.cycles + s.skipped_deadlines) * o.realtime.period, o.realtime.priority,
                o.realtime.priority > 0 ? "SCHED_FIFO" : "normal", o.realtime.cpu,
                o.realtime.lock_memory ? "locked" : "not locked", o.work_us);
    std::printf("cycles %llu  overruns %llu  skipped deadlines %llu\n", static_cast<unsigned long long>(s.cycles),
                static_cast<unsigned long long>(s.overruns), static_cast<unsigned long long>(s.skipped_deadlines));
    std::printf("lateness p50 %.1f us  p99 %.1f us  max %.1f us  (1 us bins)\n", 1e6 * s.lateness_p50_s,
                1e6 * s.lateness_p99_s, 1e6 * s.lateness_max_s);
    std::printf("tick time max %.1f us\n", 1e6 * s.tick_time_max_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_realtime_loop: %s\n", e.what());
    return 1;
  }
  return 0;
}
