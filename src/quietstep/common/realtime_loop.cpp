#include "quietstep/common/realtime_loop.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <string>
#include <system_error>

namespace quietstep {

namespace {

// Lateness histogram: 1 us bins up to 20 ms (ten 500 Hz periods); later wake-ups land in
// the last bin and are reported through the exact maximum.
constexpr double kBinWidth = 1e-6;  // s
constexpr int kNumBins = 20000;

std::int64_t nowNs() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

timespec toTimespec(std::int64_t ns) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(ns / 1000000000);
  ts.tv_nsec = static_cast<long>(ns % 1000000000);
  return ts;
}

// Sleeps until the absolute monotonic time `deadline_ns`; returns early (false) only when
// a signal interrupted the sleep and `stop` was set.
bool sleepUntil(std::int64_t deadline_ns, const std::atomic<bool>& stop) {
  const timespec ts = toTimespec(deadline_ns);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR)
    if (stop.load(std::memory_order_relaxed)) return false;
  return true;
}

std::string errorText(int error) { return std::error_code(error, std::generic_category()).message(); }

void applyPriority(int priority) {
  sched_param param{};
  param.sched_priority = priority;
  const int policy = priority > 0 ? SCHED_FIFO : SCHED_OTHER;
  if (priority == 0) {
    int current = SCHED_OTHER;
    sched_param current_param{};
    if (pthread_getschedparam(pthread_self(), &current, &current_param) == 0 && current == SCHED_OTHER) return;
  }
  const int error = pthread_setschedparam(pthread_self(), policy, &param);
  if (error == 0) return;
  if (error == EPERM)
    throw std::runtime_error("SCHED_FIFO priority " + std::to_string(priority) + " not permitted (" +
                             errorText(error) +
                             "): run as root, grant CAP_SYS_NICE, or set an rtprio limit in "
                             "/etc/security/limits.conf; or use priority 0");
  throw std::runtime_error("setting scheduling priority " + std::to_string(priority) + " failed (" + errorText(error) +
                           ")");
}

void applyPinning(int cpu) {
  const long cpus = sysconf(_SC_NPROCESSORS_CONF);
  if (cpus > 0 && cpu >= cpus)
    throw std::runtime_error("CPU " + std::to_string(cpu) + " does not exist: this machine has " +
                             std::to_string(cpus) + " CPUs (0.." + std::to_string(cpus - 1) + ")");
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  const int error = pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
  if (error == 0) return;
  throw std::runtime_error("pinning to CPU " + std::to_string(cpu) + " failed (" + errorText(error) +
                           "): the CPU may be outside this process's allowed set (taskset -p, cgroup cpuset); "
                           "or use cpu -1");
}

void applyMemoryLock() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return;
  const int error = errno;
  throw std::runtime_error("locking memory (mlockall) not permitted (" + errorText(error) +
                           "): raise the memlock limit (ulimit -l, /etc/security/limits.conf) or grant "
                           "CAP_IPC_LOCK; or set lock_memory false");
}

}  // namespace

void RealtimeConfig::validate() const {
  if (!(std::isfinite(period) && period > 0.0 && period <= 10.0))
    throw std::invalid_argument("realtime: period must be in (0, 10] s");
  if (priority < 0 || priority > 99) throw std::invalid_argument("realtime: priority must be 0 (normal) or 1..99");
  if (cpu < -1 || cpu >= CPU_SETSIZE)
    throw std::invalid_argument("realtime: cpu must be -1 (no pinning) or 0.." + std::to_string(CPU_SETSIZE - 1));
}

void applyRealtime(const RealtimeConfig& config) {
  config.validate();
  applyPriority(config.priority);
  if (config.cpu >= 0) applyPinning(config.cpu);
  if (config.lock_memory) applyMemoryLock();
}

double monotonicSeconds() { return 1e-9 * static_cast<double>(nowNs()); }

RealtimeLoop::RealtimeLoop(RealtimeConfig config) : config_(config), lateness_histogram_(kNumBins, 0) {
  config_.validate();
}

void RealtimeLoop::record(double lateness_s) {
  const double bin = std::floor(std::max(lateness_s, 0.0) / kBinWidth);
  ++lateness_histogram_[static_cast<std::size_t>(std::min(bin, static_cast<double>(kNumBins - 1)))];
  stats_.lateness_max_s = std::max(stats_.lateness_max_s, lateness_s);
}

void RealtimeLoop::run(const std::function<bool(std::uint64_t cycle)>& tick) {
  applyRealtime(config_);
  // Normal-priority threads get 50 us of timer slack by default (wake-ups are batched); the
  // loop wants its deadlines, not batching. SCHED_FIFO threads have none anyway.
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  stats_ = LoopTimingStats{};
  std::fill(lateness_histogram_.begin(), lateness_histogram_.end(), 0);
  const std::int64_t period_ns = std::max<std::int64_t>(1, std::llround(config_.period * 1e9));
  const std::int64_t start_ns = nowNs() + period_ns;
  start_s_ = 1e-9 * static_cast<double>(start_ns);
  std::uint64_t cycle = 0;
  while (!stop_requested_.load(std::memory_order_relaxed)) {
    const std::int64_t deadline_ns = start_ns + static_cast<std::int64_t>(cycle) * period_ns;
    if (!sleepUntil(deadline_ns, stop_requested_)) break;
    const std::int64_t wake_ns = nowNs();
    record(1e-9 * static_cast<double>(wake_ns - deadline_ns));
    const bool keep_going = tick(cycle);
    const std::int64_t end_ns = nowNs();
    ++stats_.cycles;
    stats_.tick_time_max_s = std::max(stats_.tick_time_max_s, 1e-9 * static_cast<double>(end_ns - wake_ns));
    if (!keep_going) break;
    std::uint64_t next = cycle + 1;
    if (end_ns > start_ns + static_cast<std::int64_t>(next) * period_ns) {
      // Overrun: resume at the first deadline still ahead, dropping the ones already missed.
      ++stats_.overruns;
      const std::uint64_t first_ahead = static_cast<std::uint64_t>((end_ns - start_ns) / period_ns) + 1;
      stats_.skipped_deadlines += first_ahead - next;
      next = first_ahead;
    }
    cycle = next;
  }
  stop_requested_.store(false, std::memory_order_relaxed);
}

LoopTimingStats RealtimeLoop::stats() const {
  LoopTimingStats s = stats_;
  std::uint64_t total = 0;
  for (std::uint64_t n : lateness_histogram_) total += n;
  if (total == 0) return s;
  // The upper edge of the bin holding the quantile (conservative by at most one bin),
  // never beyond the exact maximum.
  auto quantile = [&](double q) {
    const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
    std::uint64_t seen = 0;
    for (int b = 0; b < kNumBins; ++b) {
      seen += lateness_histogram_[b];
      if (seen < std::max<std::uint64_t>(target, 1)) continue;
      return b == kNumBins - 1 ? s.lateness_max_s : std::min((b + 1) * kBinWidth, s.lateness_max_s);
    }
    return s.lateness_max_s;
  };
  s.lateness_p50_s = quantile(0.50);
  s.lateness_p99_s = quantile(0.99);
  return s;
}

}  // namespace quietstep
