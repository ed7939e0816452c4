// The real-time loop: absolute deadlines, overrun accounting without bursts, stop() from
// another thread, config validation and readable errors for refused privileges. No timing
// assertions: only counts, ordering and "never before the deadline".
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "quietstep/common/realtime_loop.h"

namespace quietstep {
namespace {

struct Call {
  std::uint64_t cycle;
  double time;  // monotonic s at the call
};

// Runs the loop until `calls` ticks happened; `work(cycle)` runs inside each tick.
std::vector<Call> runCalls(RealtimeLoop& loop, int calls, const std::function<void(std::uint64_t)>& work = {}) {
  std::vector<Call> log;
  log.reserve(calls);
  loop.run([&](std::uint64_t cycle) {
    log.push_back({cycle, monotonicSeconds()});
    if (work) work(cycle);
    return static_cast<int>(log.size()) < calls;
  });
  return log;
}

// The k-th deadline, with slack for the double rounding of nanosecond clocks (not a timing tolerance).
constexpr double kClockRounding = 1e-7;

TEST(RealtimeLoop, CallsTickAtAbsoluteDeadlinesUntilItReturnsFalse) {
  RealtimeLoop loop({0.001, 0, -1});
  const std::vector<Call> log = runCalls(loop, 30);
  ASSERT_EQ(log.size(), 30u);
  const LoopTimingStats s = loop.stats();
  EXPECT_EQ(s.cycles, 30u);
  EXPECT_EQ(log.front().cycle, 0u);
  for (std::size_t i = 0; i < log.size(); ++i) {
    // Never before its absolute deadline start + cycle * period.
    EXPECT_GE(log[i].time, loop.startTime() + log[i].cycle * 0.001 - kClockRounding) << "call " << i;
    if (i > 0) {
      EXPECT_GT(log[i].cycle, log[i - 1].cycle);
    }
  }
  // Every deadline up to the last one either got a tick or was counted as skipped.
  EXPECT_EQ(s.cycles + s.skipped_deadlines, log.back().cycle + 1);
  EXPECT_LE(s.lateness_p50_s, s.lateness_p99_s);
  EXPECT_LE(s.lateness_p99_s, s.lateness_max_s);
  EXPECT_GE(s.lateness_p50_s, 0.0);
}

TEST(RealtimeLoop, StopFromAnotherThreadEndsTheRun) {
  RealtimeLoop loop({0.002, 0, -1});
  std::uint64_t calls = 0;
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    loop.stop();
  });
  loop.run([&](std::uint64_t) {
    ++calls;
    return true;  // only stop() can end this run
  });
  stopper.join();
  EXPECT_GT(calls, 0u);
  EXPECT_EQ(loop.stats().cycles, calls);
  // The flag is consumed: the loop runs again.
  EXPECT_EQ(runCalls(loop, 3).size(), 3u);
}

TEST(RealtimeLoop, StopBeforeRunMakesItReturnWithoutTicking) {
  RealtimeLoop loop({0.002, 0, -1});
  loop.stop();
  int calls = 0;
  loop.run([&](std::uint64_t) { return ++calls < 100; });
  EXPECT_EQ(calls, 0);
}

// A tick of 7 ms in a 2 ms loop misses the next three deadlines: they are counted and
// skipped, and the loop resumes on the grid instead of calling tick back to back.
TEST(RealtimeLoop, SlowTickIsCountedAsOverrunAndSkipsMissedDeadlines) {
  const double period = 0.002;
  RealtimeLoop loop({period, 0, -1});
  const std::vector<Call> log = runCalls(loop, 6, [](std::uint64_t cycle) {
    if (cycle == 0) std::this_thread::sleep_for(std::chrono::milliseconds(7));
  });
  ASSERT_EQ(log.size(), 6u);
  const LoopTimingStats s = loop.stats();
  EXPECT_GE(s.overruns, 1u);
  EXPECT_GE(s.skipped_deadlines, 3u);
  EXPECT_GE(s.tick_time_max_s, 0.007);
  // The call after the slow one is for a deadline after the slow tick ended, not for the missed ones.
  EXPECT_GE(log[1].cycle, 4u);
  EXPECT_GE(log[1].time, log[0].time + 0.007);
  for (std::size_t i = 1; i < log.size(); ++i) {
    EXPECT_GT(log[i].cycle, log[i - 1].cycle);
    EXPECT_GE(log[i].time, loop.startTime() + log[i].cycle * period - kClockRounding);
  }
  EXPECT_EQ(s.cycles + s.skipped_deadlines, log.back().cycle + 1);
}

TEST(RealtimeLoop, BadConfigsThrowNamingTheField) {
  auto expectInvalid = [](RealtimeConfig c, const std::string& field) {
    try {
      RealtimeLoop loop(c);
      FAIL() << "expected std::invalid_argument for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expectInvalid({0.0, 0, -1}, "period");
  expectInvalid({-0.002, 0, -1}, "period");
  expectInvalid({std::numeric_limits<double>::quiet_NaN(), 0, -1}, "period");
  expectInvalid({0.002, -1, -1}, "priority");
  expectInvalid({0.002, 100, -1}, "priority");
  expectInvalid({0.002, 0, -2}, "cpu");
  expectInvalid({0.002, 0, CPU_SETSIZE}, "cpu");
  EXPECT_THROW(applyRealtime({0.002, 100, -1}), std::invalid_argument);
}

// Runs `body` on a fresh thread (priority, pinning and capabilities are per thread, so the
// test's own thread is never changed) and returns what it threw, or "" if nothing.
std::string onOwnThread(const std::function<void()>& body) {
  std::string error;
  std::thread t([&] {
    try {
      body();
    } catch (const std::exception& e) {
      error = std::string("threw: ") + e.what();
    }
  });
  t.join();
  return error;
}

// Drops CAP_SYS_NICE from the calling thread only (capset acts on one thread). False if the
// system refuses.
bool dropSysNiceOnThisThread() {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &header, data) != 0) return false;
  data[CAP_SYS_NICE / 32].effective &= ~(1u << (CAP_SYS_NICE % 32));
  data[CAP_SYS_NICE / 32].permitted &= ~(1u << (CAP_SYS_NICE % 32));
  return syscall(SYS_capset, &header, data) == 0;
}

TEST(RealtimeLoop, UnpermittedFifoRequestThrowsAReadableReason) {
  bool privileged = false;
  const std::string error = onOwnThread([&] {
    // As root the thread drops CAP_SYS_NICE first, so the refusal is exercised here too;
    // it stays privileged only with an rtprio limit of 80 or more.
    dropSysNiceOnThisThread();
    RealtimeLoop loop({0.002, 80, -1});
    int calls = 0;
    loop.run([&](std::uint64_t) { return ++calls < 2; });
    privileged = true;
  });
  if (privileged) GTEST_SKIP() << "SCHED_FIFO 80 is permitted here (CAP_SYS_NICE or an rtprio limit)";
  EXPECT_NE(error.find("not permitted"), std::string::npos) << error;
  EXPECT_NE(error.find("priority 80"), std::string::npos) << error;
  EXPECT_NE(error.find("CAP_SYS_NICE"), std::string::npos) << error;
}

TEST(RealtimeLoop, PinsTheCallingThreadToTheCpu) {
  cpu_set_t allowed;
  ASSERT_EQ(sched_getaffinity(0, sizeof(allowed), &allowed), 0);
  int cpu = 0;
  while (cpu < CPU_SETSIZE && !CPU_ISSET(cpu, &allowed)) ++cpu;
  ASSERT_LT(cpu, CPU_SETSIZE);
  std::vector<int> ran_on;
  const std::string error = onOwnThread([&] {
    RealtimeLoop loop({0.001, 0, cpu});
    loop.run([&](std::uint64_t) {
      ran_on.push_back(sched_getcpu());
      return ran_on.size() < 5;
    });
  });
  ASSERT_EQ(error, "");
  ASSERT_EQ(ran_on.size(), 5u);
  for (int c : ran_on) EXPECT_EQ(c, cpu);
}

TEST(RealtimeLoop, PinningToAMissingCpuThrowsNamingIt) {
  const std::string error = onOwnThread([] { applyRealtime({0.002, 0, CPU_SETSIZE - 1}); });
  EXPECT_NE(error.find("CPU " + std::to_string(CPU_SETSIZE - 1)), std::string::npos) << error;
}

TEST(RealtimeLoop, MonotonicClockAdvances) {
  const double a = monotonicSeconds();
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_GT(monotonicSeconds(), a);
}

}  // namespace
}  // namespace quietstep
