#pragma once
// The robot run's log.csv: one row per 500 Hz tick, written by a background thread so the
// control loop never waits on the disk (rows are handed over in chunks of one second).
#include <array>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "quietstep/common/legs.h"

namespace quietstep::hardware {

struct TickRow {
  double time, monotonic, state_age;
  int mode;
  bool new_state;
  float vx, vy, z, roll, pitch, yaw, target_vx, target_yaw_rate;
  std::array<float, kNumLegs> foot_force;  // N (raw counts x --foot-force-scale), for its calibration
};

class TickLog {
 public:
  // Throws std::runtime_error naming the path when it cannot be created.
  explicit TickLog(const std::string& path);
  ~TickLog();  // writes the rows still held, then closes
  TickLog(const TickLog&) = delete;
  TickLog& operator=(const TickLog&) = delete;
  // Never blocks: when the writer is busy the rows wait for the next chunk.
  void add(const TickRow& row);

 private:
  static constexpr std::size_t kChunk = 500;  // 1 s of ticks
  void writeLoop();
  void write(const std::vector<TickRow>& rows);

  std::ofstream out_;
  std::vector<TickRow> front_, back_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace quietstep::hardware
