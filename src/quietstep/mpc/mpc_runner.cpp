#include "quietstep/mpc/mpc_runner.h"

#include <sched.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "quietstep/common/realtime_loop.h"

namespace quietstep::mpc {

MpcRunner::MpcRunner(std::unique_ptr<MpcSolver> solver, MpcRunnerConfig config)
    : solver_(std::move(solver)), config_(config) {
  if (!solver_) throw std::invalid_argument("MpcRunner: no solver");
  if (!(config_.update_period > 0.0)) throw std::invalid_argument("MpcRunner: update_period must be > 0");
  if (!(config_.latency >= 0.0)) throw std::invalid_argument("MpcRunner: latency must be >= 0");
  if (config_.thread_priority < 0 || config_.thread_priority > 99)
    throw std::invalid_argument("MpcRunner: thread_priority must be 0 (normal) or 1..99");
  if (config_.thread_cpu < -1 || config_.thread_cpu >= CPU_SETSIZE)
    throw std::invalid_argument("MpcRunner: thread_cpu must be -1 (no pinning) or a CPU number");
  solver_name_ = solver_->name();
  if (config_.realtime) {
    worker_ = std::thread([this] { workerLoop(); });
    // Wait until the thread has applied its scheduling, so threadError() is final here.
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [this] { return worker_started_; });
  }
}

void MpcRunner::applyThreadScheduling() {
  RealtimeConfig rt;
  rt.priority = config_.thread_priority;
  rt.cpu = config_.thread_cpu;
  try {
    applyRealtime(rt);
  } catch (const std::exception& e) {
    // Never let this end the process: record it and keep solving with normal scheduling
    // (a priority granted before the pinning failed is given back).
    thread_error_ = std::string("MPC thread: ") + e.what() + " (running with normal scheduling, not pinned)";
    try {
      applyRealtime(RealtimeConfig{});
    } catch (const std::exception&) {
      // Going back to normal scheduling is always permitted.
    }
  }
}

MpcRunner::~MpcRunner() {
  if (worker_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    worker_.join();
  }
}

bool MpcRunner::updateDue(double t) const {
  if (config_.realtime) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (busy_ || next_problem_) return false;  // the thread is still on the previous update
    if (config_.schedule != MpcSchedule::kFixedRate) return true;
  }
  if (config_.schedule == MpcSchedule::kEveryTick) return true;
  return t + 1e-9 >= next_due_;
}

void MpcRunner::advanceSchedule(double t, double latency) {
  if (config_.schedule == MpcSchedule::kFixedRate) {
    // Keep the fixed-rate grid (no drift): the next update is one period after the
    // grid point that triggered this one.
    next_due_ = next_due_ < -1e299 ? t + config_.update_period
                                   : std::max(next_due_ + config_.update_period, t + 1e-9);
  } else if (config_.schedule == MpcSchedule::kAsFastAsPossible) {
    next_due_ = t + latency;  // the next update starts when this one is done
  }
}

void MpcRunner::record(const MpcSolution& solution, MpcStatus status) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++updates_;
  if (status != MpcStatus::kOk) ++failures_;
  last_solve_time_ = solution.solve_time_s;
  last_qp_iterations_ = solution.qp_iterations;
  solve_times_.push_back(solution.solve_time_s);
}

MpcStatus MpcRunner::submit(const MpcProblem& problem) {
  if (config_.realtime) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      next_problem_ = problem;
      next_problem_epoch_ = epoch_;
    }
    advanceSchedule(problem.time, 0.0);
    wake_.notify_one();
    return MpcStatus::kNotSolved;
  }
  solver_->setProblem(problem);
  const MpcStatus status = solver_->iterate();
  const MpcSolution& solution = solver_->solution();
  record(solution, status);
  const double latency = config_.latency_model == LatencyModel::kMeasured ? solution.solve_time_s : config_.latency;
  advanceSchedule(problem.time, latency);
  if (status == MpcStatus::kOk) pending_.push_back({problem.time + latency, solution});
  return status;
}

void MpcRunner::workerLoop() {
  applyThreadScheduling();
  std::unique_lock<std::mutex> lock(mutex_);
  worker_started_ = true;
  wake_.notify_all();
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || next_problem_.has_value(); });
    if (stop_) return;
    MpcProblem problem = std::move(*next_problem_);
    const long epoch = next_problem_epoch_;
    next_problem_.reset();
    busy_ = true;
    lock.unlock();
    solver_->setProblem(problem);
    const MpcStatus status = solver_->iterate();
    const MpcSolution solution = solver_->solution();
    record(solution, status);
    lock.lock();
    if (status == MpcStatus::kOk && epoch == epoch_) published_ = solution;
    busy_ = false;
  }
}

const MpcSolution* MpcRunner::usableSolution(double t) {
  if (config_.realtime) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (published_) {
      ready_ = std::move(*published_);
      published_.reset();
      has_ready_ = true;
    }
    return has_ready_ ? &ready_ : nullptr;
  }
  while (!pending_.empty() && t + 1e-12 >= pending_.front().ready_time) {
    ready_ = std::move(pending_.front().solution);
    has_ready_ = true;
    pending_.pop_front();
  }
  return has_ready_ ? &ready_ : nullptr;
}

void MpcRunner::reset() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++epoch_;
  has_ready_ = false;
  pending_.clear();
  next_problem_.reset();
  published_.reset();
  next_due_ = -1e300;
}

int MpcRunner::updates() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return updates_;
}
int MpcRunner::failures() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return failures_;
}
std::vector<double> MpcRunner::solveTimes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return solve_times_;
}
double MpcRunner::lastSolveTime() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_solve_time_;
}
int MpcRunner::lastQpIterations() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_qp_iterations_;
}

}  // namespace quietstep::mpc
