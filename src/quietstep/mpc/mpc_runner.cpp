#include "quietstep/mpc/mpc_runner.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace quietstep::mpc {

MpcRunner::MpcRunner(std::unique_ptr<MpcSolver> solver, MpcRunnerConfig config)
    : solver_(std::move(solver)), config_(config) {
  if (!solver_) throw std::invalid_argument("MpcRunner: no solver");
  if (!(config_.update_period > 0.0)) throw std::invalid_argument("MpcRunner: update_period must be > 0");
  if (!(config_.latency >= 0.0)) throw std::invalid_argument("MpcRunner: latency must be >= 0");
}

bool MpcRunner::updateDue(double t) const {
  if (config_.schedule == MpcSchedule::kEveryTick) return true;
  return t + 1e-9 >= next_due_;
}

MpcStatus MpcRunner::submit(const MpcProblem& problem) {
  // Keep the fixed-rate grid (no drift): the next update is one period after the
  // grid point that triggered this one.
  next_due_ = next_due_ < -1e299 ? problem.time + config_.update_period
                                 : std::max(next_due_ + config_.update_period, problem.time + 1e-9);
  solver_->setProblem(problem);
  const MpcStatus status = solver_->iterate();
  ++updates_;
  if (status != MpcStatus::kOk) {
    ++failures_;
    return status;
  }
  pending_.push_back({problem.time + config_.latency, solver_->solution()});
  return status;
}

const MpcSolution* MpcRunner::usableSolution(double t) {
  while (!pending_.empty() && t + 1e-12 >= pending_.front().ready_time) {
    ready_ = std::move(pending_.front().solution);
    has_ready_ = true;
    pending_.pop_front();
  }
  return has_ready_ ? &ready_ : nullptr;
}

void MpcRunner::reset() {
  has_ready_ = false;
  pending_.clear();
  next_due_ = -1e300;
}

}  // namespace quietstep::mpc
