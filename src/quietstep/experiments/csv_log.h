#pragma once
// The run's time series, one row per control tick: time, mode, base pose and
// velocity (ground truth), joint q/qd/tau, foot contacts and forces, commands.
#include <fstream>
#include <string>

#include "quietstep/sim/tick_sample.h"

namespace quietstep::experiments {

class CsvLog {
 public:
  // Throws std::runtime_error naming the path when it cannot be created.
  explicit CsvLog(const std::string& path);
  void write(const sim::TickSample& sample);

 private:
  void writeHeader();
  void writeEstimate(const sim::TickSample& s);
  std::ofstream out_;
};

}  // namespace quietstep::experiments
