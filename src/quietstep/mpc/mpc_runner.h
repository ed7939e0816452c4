#pragma once
// Decides when the MPC runs and when its solution may be used. The same controller
// code drives both modes:
//
// Lock-step (simulation, deterministic): submit() solves synchronously inside the
// control tick; the solution becomes usable `latency` seconds later — a fixed latency
// model, or the measured compute time (`LatencyModel::kMeasured`, not deterministic).
// Real-time (`realtime = true`): a dedicated thread solves the newest submitted
// problem; its solution, time-stamped with the problem time, is usable as soon as the
// thread hands it over. The 500 Hz loop evaluates it at the current time
// (MpcSolution::forceAt: the zero-order-hold step containing t).
//
// Schedules: fixed rate solves once per MPC step (the first tick at or after each
// multiple of `update_period`, the original MIT scheduling); as fast as possible
// starts the next update as soon as the previous one is done (lock-step: after its
// latency); every tick solves at every control tick.
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "quietstep/mpc/mpc_solver.h"

namespace quietstep::mpc {

enum class MpcSchedule { kFixedRate, kAsFastAsPossible, kEveryTick };
enum class LatencyModel { kFixed, kMeasured };

struct MpcRunnerConfig {
  MpcSchedule schedule = MpcSchedule::kFixedRate;
  double update_period = 0.026;  // s, fixed rate: one update per MPC step
  LatencyModel latency_model = LatencyModel::kFixed;
  double latency = 0.0;          // s, fixed latency model
  bool realtime = false;         // solve on a dedicated thread
  // Real-time mode only: the solver thread's scheduling (common/realtime_loop.h).
  int thread_priority = 0;       // 0: normal scheduling; 1..99: SCHED_FIFO with this priority
  int thread_cpu = -1;           // -1: no pinning; else pin the solver thread to this CPU
};

class MpcRunner {
 public:
  MpcRunner(std::unique_ptr<MpcSolver> solver, MpcRunnerConfig config);
  ~MpcRunner();
  MpcRunner(const MpcRunner&) = delete;
  MpcRunner& operator=(const MpcRunner&) = delete;

  // True when a new problem should be submitted at time t.
  bool updateDue(double t) const;
  // Lock-step: solves now, returns the status. Real-time: hands the problem to the
  // thread (replacing one not yet started) and returns kNotSolved.
  MpcStatus submit(const MpcProblem& problem);
  // The newest solution usable at time t (nullptr if none). A failed solve never
  // replaces the last good solution.
  const MpcSolution* usableSolution(double t);
  // Forget all solutions (e.g. after a mode change).
  void reset();

  const std::string& solverName() const { return solver_name_; }
  // Why the solver thread could not get its priority or CPU ("" if it did, or not real-time).
  // The thread then runs with normal scheduling; set before the constructor returns.
  const std::string& threadError() const { return thread_error_; }
  // Statistics (thread-safe).
  int updates() const;
  int failures() const;
  std::vector<double> solveTimes() const;  // s, every completed update
  double lastSolveTime() const;
  int lastQpIterations() const;

 private:
  struct Pending {
    double ready_time;
    MpcSolution solution;
  };
  void advanceSchedule(double t, double latency);
  void record(const MpcSolution& solution, MpcStatus status);
  void workerLoop();
  void applyThreadScheduling();

  std::unique_ptr<MpcSolver> solver_;
  std::string solver_name_;
  std::string thread_error_;
  MpcRunnerConfig config_;
  double next_due_ = -1e300;
  MpcSolution ready_;
  bool has_ready_ = false;
  // Lock-step: solutions still in flight, oldest first (with a latency longer than the
  // update interval several are in flight at once).
  std::deque<Pending> pending_;

  mutable std::mutex mutex_;  // guards everything below
  int updates_ = 0, failures_ = 0, last_qp_iterations_ = 0;
  double last_solve_time_ = 0.0;
  std::vector<double> solve_times_;
  // Real-time hand-over.
  std::condition_variable wake_;
  std::optional<MpcProblem> next_problem_;
  long next_problem_epoch_ = 0;
  std::optional<MpcSolution> published_;
  bool busy_ = false, stop_ = false, worker_started_ = false;
  long epoch_ = 0;  // reset() invalidates solutions of problems submitted before it
  std::thread worker_;
};

}  // namespace quietstep::mpc
