#pragma once
// A periodic loop for the hardware back-end: it calls a tick function at absolute
// deadlines start + k * period (clock_nanosleep on CLOCK_MONOTONIC with TIMER_ABSTIME,
// so sleep and tick times never accumulate as drift), optionally under SCHED_FIFO and
// pinned to one CPU. A tick that runs past the next deadline is an overrun: the loop
// then skips the deadlines already missed (it never calls tick in a burst to catch up)
// and counts them. Lateness (wake-up time minus the deadline) goes into a fixed-size
// histogram, so the percentiles cost no allocation per tick. The loop's thread runs with
// minimal timer slack (normal threads default to 50 us of wake-up batching).
//
//   RealtimeLoop loop({0.002, 80, 1});
//   loop.run([&](std::uint64_t cycle) { ...; return keep_going; });
//   LoopTimingStats stats = loop.stats();
#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

namespace quietstep {

struct RealtimeConfig {
  double period = 0.002;     // s, > 0
  int priority = 0;          // 0: normal scheduling; 1..99: SCHED_FIFO with this priority
  int cpu = -1;              // -1: no pinning; else pin the calling thread to this CPU
  bool lock_memory = false;  // mlockall (current and future pages): no page faults in the loop

  // Throws std::invalid_argument naming the bad field.
  void validate() const;
};

struct LoopTimingStats {  // lateness = wake-up time minus the absolute deadline
  std::uint64_t cycles = 0;             // tick calls
  std::uint64_t overruns = 0;           // ticks that ran past the next deadline
  std::uint64_t skipped_deadlines = 0;  // deadlines dropped after overruns (no tick for them)
  double lateness_p50_s = 0, lateness_p99_s = 0, lateness_max_s = 0;
  double tick_time_max_s = 0;  // longest tick
};

// Applies priority, pinning and memory locking to the calling thread; throws
// std::invalid_argument on an out-of-range field and std::runtime_error with a readable
// reason when the system refuses, e.g. "SCHED_FIFO priority 80 not permitted (Operation
// not permitted): run as root, grant CAP_SYS_NICE, or set an rtprio limit in
// /etc/security/limits.conf; or use priority 0".
void applyRealtime(const RealtimeConfig& config);

class RealtimeLoop {
 public:
  explicit RealtimeLoop(RealtimeConfig config);  // validates (throws std::invalid_argument)

  // Applies the config to the calling thread, then calls tick(cycle) at the deadlines
  // start + cycle * period until tick returns false or stop() is called. `cycle` is the
  // deadline's index: it jumps past skipped deadlines.
  void run(const std::function<bool(std::uint64_t cycle)>& tick);
  // Makes the current (or the next) run() return after its tick; thread-safe and
  // async-signal-safe (it only sets an atomic flag).
  void stop() { stop_requested_.store(true, std::memory_order_relaxed); }

  // Timing of the last run(). Call from inside tick or after run() returns (not thread-safe).
  LoopTimingStats stats() const;
  double startTime() const { return start_s_; }  // monotonic time of deadline 0 of the last run
  const RealtimeConfig& config() const { return config_; }

 private:
  void record(double lateness_s);

  RealtimeConfig config_;
  std::atomic<bool> stop_requested_{false};
  double start_s_ = 0.0;
  LoopTimingStats stats_;
  std::vector<std::uint64_t> lateness_histogram_;  // fixed bins, allocated once
};

double monotonicSeconds();  // CLOCK_MONOTONIC in s

}  // namespace quietstep
