// Tests of the MPC scheduling and latency model with a scripted fake solver: the
// fixed-rate grid (exact trigger ticks, no drift), every-tick scheduling, when a
// solution becomes usable, failures, and reset().
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <vector>

#include "quietstep/mpc/mpc_runner.h"

namespace quietstep::mpc {
namespace {

// Solves instantly; the status of call n (0-based) comes from the script. The solution
// carries the problem time and the call number, so a test can tell which one it got.
class FakeSolver final : public MpcSolver {
 public:
  using Script = std::function<MpcStatus(int call)>;
  explicit FakeSolver(Script script = {}) : script_(std::move(script)) {}

  std::string name() const override { return "fake"; }
  void setProblem(const MpcProblem& problem) override {
    problem_ = problem;
    ++set_problem_calls;
  }
  MpcStatus iterate() override {
    const int call = iterate_calls++;
    const MpcStatus status = script_ ? script_(call) : MpcStatus::kOk;
    // Like a real solver, a failed iterate still overwrites its solution (with the
    // failure): the runner must not pick it up.
    solution_.status = status;
    solution_.time = problem_.time;
    solution_.dt = problem_.dt;
    solution_.forces_world.assign(1, Vec12::Constant(static_cast<double>(call)));
    return status;
  }
  const MpcSolution& solution() const override { return solution_; }

  int set_problem_calls = 0;
  int iterate_calls = 0;

 private:
  Script script_;
  MpcProblem problem_;
  MpcSolution solution_;
};

struct Harness {
  FakeSolver* solver = nullptr;  // owned by runner
  std::unique_ptr<MpcRunner> runner;
};

Harness makeRunner(MpcRunnerConfig config, FakeSolver::Script script = {}) {
  auto solver = std::make_unique<FakeSolver>(std::move(script));
  Harness h;
  h.solver = solver.get();
  h.runner = std::make_unique<MpcRunner>(std::move(solver), config);
  return h;
}

MpcRunnerConfig fixedRate(double period, double latency = 0.0) {
  MpcRunnerConfig c;
  c.schedule = MpcSchedule::kFixedRate;
  c.update_period = period;
  c.latency = latency;
  return c;
}

MpcRunnerConfig everyTick(double latency = 0.0) {
  MpcRunnerConfig c;
  c.schedule = MpcSchedule::kEveryTick;
  c.latency = latency;
  return c;
}

MpcProblem problemAt(double t) {
  MpcProblem p;
  p.time = t;
  return p;
}

// Runs the controller's pattern (submit if due) on ticks k * dt, k = 0..n; returns the ticks that submitted.
std::vector<long> triggerTicks(MpcRunner& runner, double dt, long n) {
  std::vector<long> ticks;
  for (long k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (runner.updateDue(t)) {
      runner.submit(problemAt(t));
      ticks.push_back(k);
    }
  }
  return ticks;
}

struct GridCase {
  long period_us;
  long tick_us;
};
void PrintTo(const GridCase& c, std::ostream* os) { *os << "period " << c.period_us << " us, tick " << c.tick_us << " us"; }

class FixedRateGrid : public ::testing::TestWithParam<GridCase> {};

TEST_P(FixedRateGrid, TriggersAtTheFirstTickAtOrAfterEachMultipleOfThePeriod) {
  const GridCase c = GetParam();
  const double period = 1e-6 * static_cast<double>(c.period_us);
  const double dt = 1e-6 * static_cast<double>(c.tick_us);
  const long n = 10'000'000 / c.tick_us;  // 10 s of ticks
  Harness h = makeRunner(fixedRate(period));
  const std::vector<long> ticks = triggerTicks(*h.runner, dt, n);

  // Exact reference in integer microseconds: the first tick k with k tick >= m period.
  std::vector<long> expected;
  for (long m = 0;; ++m) {
    const long k = (m * c.period_us + c.tick_us - 1) / c.tick_us;
    if (k > n) break;
    expected.push_back(k);
  }
  EXPECT_EQ(ticks, expected);
  EXPECT_EQ(h.runner->updates(), static_cast<int>(ticks.size()));
  EXPECT_EQ(h.solver->iterate_calls, static_cast<int>(ticks.size()));
}

INSTANTIATE_TEST_SUITE_P(Periods, FixedRateGrid,
                         ::testing::Values(GridCase{25000, 2000}, GridCase{26000, 2000}, GridCase{10000, 3000},
                                           GridCase{7000, 2000}, GridCase{2000, 2000}));

TEST(MpcRunnerFixedRate, NoDriftOverTenSeconds) {
  Harness h = makeRunner(fixedRate(0.025));
  const std::vector<long> ticks = triggerTicks(*h.runner, 0.002, 5000);
  const long expected_count = static_cast<long>(std::floor(10.0 / 0.025)) + 1;
  EXPECT_LE(std::labs(static_cast<long>(ticks.size()) - expected_count), 1);
  ASSERT_GE(ticks.size(), 2u);
  EXPECT_EQ(ticks.front(), 0);
  for (size_t i = 1; i < ticks.size(); ++i) {
    const long interval = ticks[i] - ticks[i - 1];
    EXPECT_TRUE(interval == 12 || interval == 13) << "interval " << interval << " ending at tick " << ticks[i];
  }
}

TEST(MpcRunnerFixedRate, DueBeforeTheFirstSubmitAndNotAgainUntilThePeriod) {
  Harness h = makeRunner(fixedRate(0.025));
  EXPECT_TRUE(h.runner->updateDue(0.0));
  EXPECT_TRUE(h.runner->updateDue(123.0));
  EXPECT_TRUE(h.runner->updateDue(0.0)) << "updateDue must not change state";
  h.runner->submit(problemAt(1.0));
  EXPECT_FALSE(h.runner->updateDue(1.0));
  EXPECT_FALSE(h.runner->updateDue(1.024));
  EXPECT_TRUE(h.runner->updateDue(1.025));
}

TEST(MpcRunnerEveryTick, TriggersEveryTick) {
  Harness h = makeRunner(everyTick());
  const std::vector<long> ticks = triggerTicks(*h.runner, 0.002, 1000);
  ASSERT_EQ(ticks.size(), 1001u);
  for (long k = 0; k <= 1000; ++k) EXPECT_EQ(ticks[k], k);
  EXPECT_EQ(h.runner->updates(), 1001);
}

TEST(MpcRunnerLatency, SolutionIsUsableExactlyFromSubmitTimePlusLatency) {
  Harness h = makeRunner(fixedRate(0.025, 0.01));
  EXPECT_EQ(h.runner->usableSolution(0.0), nullptr) << "no solution before the first submit";
  ASSERT_EQ(h.runner->submit(problemAt(0.5)), MpcStatus::kOk);
  EXPECT_EQ(h.runner->usableSolution(0.5), nullptr);
  EXPECT_EQ(h.runner->usableSolution(0.5099), nullptr);
  const MpcSolution* s = h.runner->usableSolution(0.51);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->time, 0.5);
  EXPECT_TRUE(s->valid());
  ASSERT_NE(h.runner->usableSolution(0.8), nullptr);
  EXPECT_EQ(h.runner->usableSolution(0.8)->time, 0.5);
}

TEST(MpcRunnerLatency, ZeroLatencyIsUsableImmediately) {
  Harness h = makeRunner(fixedRate(0.025));
  h.runner->submit(problemAt(0.3));
  const MpcSolution* s = h.runner->usableSolution(0.3);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->time, 0.3);
}

struct LatencyCase {
  MpcSchedule schedule;
  double period;
  double latency;
};
void PrintTo(const LatencyCase& c, std::ostream* os) {
  *os << (c.schedule == MpcSchedule::kFixedRate ? "fixed rate " : "every tick ") << c.period << " s, latency "
      << c.latency << " s";
}

class LatencyModel : public ::testing::TestWithParam<LatencyCase> {};

// At every tick the usable solution must be the newest one whose latency has elapsed,
// including when the latency is longer than the update period (several in flight).
TEST_P(LatencyModel, UsableSolutionIsTheNewestWhoseLatencyHasElapsed) {
  const LatencyCase c = GetParam();
  MpcRunnerConfig config;
  config.schedule = c.schedule;
  config.update_period = c.period;
  config.latency = c.latency;
  Harness h = makeRunner(config);
  const double dt = 0.002;
  std::vector<double> submitted;
  int checked_usable = 0;
  for (long k = 0; k <= 1000; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (h.runner->updateDue(t)) {
      h.runner->submit(problemAt(t));
      submitted.push_back(t);
    }
    std::optional<double> expected;
    for (double s : submitted) {
      if (s + c.latency <= t + 1e-9) expected = s;
    }
    const MpcSolution* got = h.runner->usableSolution(t);
    if (!expected) {
      EXPECT_EQ(got, nullptr) << "t = " << t << ": a solution is usable before its latency elapsed";
    } else {
      ASSERT_NE(got, nullptr) << "t = " << t << ": the solution submitted at " << *expected << " is not usable";
      EXPECT_EQ(got->time, *expected) << "t = " << t;
      ++checked_usable;
    }
  }
  EXPECT_GT(checked_usable, 400);
}

INSTANTIATE_TEST_SUITE_P(
    Configs, LatencyModel,
    ::testing::Values(LatencyCase{MpcSchedule::kFixedRate, 0.025, 0.0}, LatencyCase{MpcSchedule::kFixedRate, 0.025, 0.01},
                      LatencyCase{MpcSchedule::kFixedRate, 0.025, 0.024}, LatencyCase{MpcSchedule::kFixedRate, 0.025, 0.025},
                      LatencyCase{MpcSchedule::kFixedRate, 0.025, 0.03}, LatencyCase{MpcSchedule::kFixedRate, 0.025, 0.06},
                      LatencyCase{MpcSchedule::kEveryTick, 0.025, 0.0}, LatencyCase{MpcSchedule::kEveryTick, 0.025, 0.002},
                      LatencyCase{MpcSchedule::kEveryTick, 0.025, 0.01}));

TEST(MpcRunnerFailures, AreCountedAndKeepTheLastGoodSolution) {
  // Calls 0, 1 succeed; 2 and 3 fail; 4 succeeds.
  const FakeSolver::Script script = [](int call) {
    return call == 2 || call == 3 ? MpcStatus::kQpFailed : MpcStatus::kOk;
  };
  Harness h = makeRunner(everyTick(), script);
  const std::vector<double> times = {0.0, 0.002, 0.004, 0.006, 0.008};
  const std::vector<MpcStatus> statuses = {MpcStatus::kOk, MpcStatus::kOk, MpcStatus::kQpFailed, MpcStatus::kQpFailed,
                                           MpcStatus::kOk};
  const std::vector<double> usable_time = {0.0, 0.002, 0.002, 0.002, 0.008};
  for (size_t i = 0; i < times.size(); ++i) {
    EXPECT_EQ(h.runner->submit(problemAt(times[i])), statuses[i]) << "call " << i;
    const MpcSolution* s = h.runner->usableSolution(times[i]);
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->time, usable_time[i]) << "after call " << i;
    EXPECT_EQ(s->status, MpcStatus::kOk);
  }
  EXPECT_EQ(h.runner->updates(), 5);
  EXPECT_EQ(h.runner->failures(), 2);
}

TEST(MpcRunnerFailures, FailureDoesNotDiscardAPendingSolution) {
  const FakeSolver::Script script = [](int call) { return call == 0 ? MpcStatus::kOk : MpcStatus::kInvalidProblem; };
  Harness h = makeRunner(everyTick(0.01), script);
  h.runner->submit(problemAt(0.0));
  EXPECT_EQ(h.runner->submit(problemAt(0.004)), MpcStatus::kInvalidProblem);
  EXPECT_EQ(h.runner->usableSolution(0.008), nullptr);
  const MpcSolution* s = h.runner->usableSolution(0.01);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->time, 0.0);
  EXPECT_EQ(s->status, MpcStatus::kOk);
  EXPECT_EQ(h.runner->failures(), 1);
}

TEST(MpcRunnerFailures, OnlyFailuresGiveNoSolution) {
  Harness h = makeRunner(everyTick(), [](int) { return MpcStatus::kQpFailed; });
  for (int k = 0; k < 5; ++k) h.runner->submit(problemAt(0.002 * k));
  EXPECT_EQ(h.runner->usableSolution(1.0), nullptr);
  EXPECT_EQ(h.runner->failures(), 5);
  EXPECT_EQ(h.runner->updates(), 5);
}

TEST(MpcRunnerReset, ForgetsReadyAndPendingSolutionsAndTheGrid) {
  Harness h = makeRunner(fixedRate(0.025, 0.01));
  h.runner->submit(problemAt(0.0));
  ASSERT_NE(h.runner->usableSolution(0.01), nullptr);
  h.runner->submit(problemAt(0.026));  // pending until 0.036
  h.runner->reset();
  EXPECT_EQ(h.runner->usableSolution(0.03), nullptr);
  EXPECT_EQ(h.runner->usableSolution(1.0), nullptr) << "a pending solution survived reset()";
  // The schedule restarts: due at once, and the new grid starts at the next submit.
  EXPECT_TRUE(h.runner->updateDue(0.028));
  h.runner->submit(problemAt(0.028));
  EXPECT_FALSE(h.runner->updateDue(0.050));
  EXPECT_TRUE(h.runner->updateDue(0.053));
  EXPECT_EQ(h.runner->usableSolution(0.037), nullptr);
  ASSERT_NE(h.runner->usableSolution(0.038), nullptr);
  EXPECT_EQ(h.runner->usableSolution(0.038)->time, 0.028);
}

TEST(MpcRunner, RejectsBadConstruction) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(MpcRunner(nullptr, fixedRate(0.025)), std::invalid_argument);
  EXPECT_THROW(MpcRunner(std::make_unique<FakeSolver>(), fixedRate(0.0)), std::invalid_argument);
  EXPECT_THROW(MpcRunner(std::make_unique<FakeSolver>(), fixedRate(-0.01)), std::invalid_argument);
  EXPECT_THROW(MpcRunner(std::make_unique<FakeSolver>(), fixedRate(nan)), std::invalid_argument);
  EXPECT_THROW(MpcRunner(std::make_unique<FakeSolver>(), fixedRate(0.025, -0.001)), std::invalid_argument);
  EXPECT_THROW(MpcRunner(std::make_unique<FakeSolver>(), fixedRate(0.025, nan)), std::invalid_argument);
}

TEST(MpcRunner, ExposesTheSolver) {
  Harness h = makeRunner(fixedRate(0.025));
  EXPECT_EQ(h.runner->solverName(), h.solver->name());
  h.runner->submit(problemAt(0.0));
  EXPECT_EQ(h.solver->set_problem_calls, 1);
  EXPECT_EQ(h.solver->iterate_calls, 1);
}

// Real-time mode: a dedicated thread solves the newest problem; the control loop
// never blocks and picks the newest solution up when it is there.
TEST(MpcRunnerRealtime, SolvesOnItsThreadAndHandsOverTimeStampedSolutions) {
  std::atomic<int> calls{0};
  MpcRunnerConfig config;
  config.schedule = MpcSchedule::kAsFastAsPossible;
  config.realtime = true;
  auto solver = std::make_unique<FakeSolver>([&](int call) {
    calls = call + 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return call == 1 ? MpcStatus::kQpFailed : MpcStatus::kOk;
  });
  MpcRunner runner(std::move(solver), config);
  EXPECT_TRUE(runner.updateDue(0.0));
  EXPECT_EQ(runner.submit(problemAt(0.0)), MpcStatus::kNotSolved);  // handed over, not solved here
  EXPECT_EQ(runner.usableSolution(0.0), nullptr);
  // While the thread is busy no new update is due (as fast as possible = when done).
  EXPECT_FALSE(runner.updateDue(0.001));
  const MpcSolution* s = nullptr;
  for (int i = 0; i < 200 && s == nullptr; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    s = runner.usableSolution(0.01);
  }
  ASSERT_NE(s, nullptr);
  EXPECT_DOUBLE_EQ(s->time, 0.0);  // time-stamped with its problem
  // The second solve fails: it is counted and the first solution stays in use.
  for (int i = 0; i < 200 && !runner.updateDue(0.02); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  runner.submit(problemAt(0.02));
  for (int i = 0; i < 200 && runner.failures() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(runner.failures(), 1);
  s = runner.usableSolution(0.03);
  ASSERT_NE(s, nullptr);
  EXPECT_DOUBLE_EQ(s->time, 0.0);
  // A third, good solve replaces it.
  for (int i = 0; i < 200 && !runner.updateDue(0.04); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  runner.submit(problemAt(0.04));
  for (int i = 0; i < 200 && (s = runner.usableSolution(0.05))->time < 0.04; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_DOUBLE_EQ(s->time, 0.04);
  EXPECT_EQ(runner.updates(), 3);
  // reset() forgets it; the destructor joins the thread (no hang).
  runner.reset();
  EXPECT_EQ(runner.usableSolution(0.06), nullptr);
}

}  // namespace
}  // namespace quietstep::mpc
