#pragma once
// The run's time series, one row per control tick: time, mode, base pose and
// velocity (ground truth), joint q/qd/tau, foot contacts and forces, commands.
#include <string>

#include "quietstep/common/atomic_file.h"
#include "quietstep/sim/tick_sample.h"

namespace quietstep::experiments {

// Written to <path>.tmp and renamed when finished (common/atomic_file.h): a log that could not be
// written whole (a full disk) is an error naming it, and no half-written log.csv is left.
class CsvLog {
 public:
  // Throws std::runtime_error naming the path when it cannot be created.
  explicit CsvLog(const std::string& path);
  // Throws std::runtime_error naming the file once a write has failed.
  void write(const sim::TickSample& sample);
  // Puts the log in place; throws std::runtime_error naming the file if it could not be written.
  void finish() { file_.commit(); }

 private:
  void writeHeader();
  void writeEstimate(const sim::TickSample& s);
  AtomicFile file_;
  std::ofstream& out_;
};

}  // namespace quietstep::experiments
