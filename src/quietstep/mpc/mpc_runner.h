#pragma once
// Decides when the MPC runs and when its solution may be used.
//
// Lock-step (simulation): solves synchronously inside the control tick, and the
// solution becomes usable `latency` seconds later (a fixed latency model), so runs
// are deterministic. Fixed-rate scheduling solves once per MPC step (the first tick
// at or after each multiple of `update_period`, the original MIT scheduling);
// every-tick scheduling solves at every control tick.
#include <deque>
#include <memory>

#include "quietstep/mpc/mpc_solver.h"

namespace quietstep::mpc {

enum class MpcSchedule { kFixedRate, kEveryTick };

struct MpcRunnerConfig {
  MpcSchedule schedule = MpcSchedule::kFixedRate;
  double update_period = 0.026;  // s, fixed rate: one update per MPC step
  double latency = 0.0;            // s, until a solution may be used
};

class MpcRunner {
 public:
  MpcRunner(std::unique_ptr<MpcSolver> solver, MpcRunnerConfig config);

  // True when a new problem should be submitted at time t.
  bool updateDue(double t) const;
  // Lock-step: solves `problem` now; the result is usable from problem.time + latency.
  MpcStatus submit(const MpcProblem& problem);
  // The newest solution usable at time t (nullptr if none); promotes a pending
  // solution whose latency has elapsed.
  const MpcSolution* usableSolution(double t);
  // Forget all solutions (e.g. after a mode change).
  void reset();

  const MpcSolver& solver() const { return *solver_; }
  int updates() const { return updates_; }
  int failures() const { return failures_; }

 private:
  std::unique_ptr<MpcSolver> solver_;
  MpcRunnerConfig config_;
  double next_due_ = -1e300;
  struct Pending {
    double ready_time;
    MpcSolution solution;
  };
  MpcSolution ready_;
  // Solutions still in flight, oldest first. With a latency longer than the update
  // interval several are in flight at once; a newer one must not discard an older one.
  std::deque<Pending> pending_;
  bool has_ready_ = false;
  int updates_ = 0, failures_ = 0;
};

}  // namespace quietstep::mpc
