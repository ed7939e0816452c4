#include "quietstep/hardware/tick_log.h"

#include <iomanip>
#include <stdexcept>

#include "quietstep/behavior/behavior_fsm.h"

namespace quietstep::hardware {

TickLog::TickLog(const std::string& path) : out_(path) {
  if (!out_) throw std::runtime_error("robot: cannot write " + path);
  out_ << "t,monotonic_s,mode,state_age_s,new_state,vx_est,vy_est,z_est,roll,pitch,yaw,target_vx,target_yaw_rate,"
          "foot_force_fr,foot_force_fl,foot_force_rr,foot_force_rl\n";
  front_.reserve(kChunk);
  back_.reserve(kChunk);
  thread_ = std::thread([this] { writeLoop(); });
}

TickLog::~TickLog() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
  write(front_);
  out_.flush();
}

void TickLog::add(const TickRow& row) {
  front_.push_back(row);
  if (front_.size() < kChunk) return;
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || !back_.empty()) return;  // the writer is busy: keep collecting
  std::swap(front_, back_);
  lock.unlock();
  wake_.notify_one();
}

void TickLog::writeLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || !back_.empty(); });
    std::vector<TickRow> rows;
    rows.swap(back_);
    lock.unlock();
    write(rows);
    rows.clear();
    lock.lock();
    if (back_.capacity() == 0) back_.swap(rows);  // reuse the storage
    if (stop_ && back_.empty()) return;
  }
}

void TickLog::write(const std::vector<TickRow>& rows) {
  for (const TickRow& r : rows)
    out_ << std::setprecision(9) << r.time << ',' << std::fixed << std::setprecision(6) << r.monotonic
         << std::defaultfloat << ',' << behavior::toString(static_cast<behavior::Mode>(r.mode)) << ','
         << std::setprecision(4) << r.state_age << ',' << r.new_state << ',' << r.vx << ',' << r.vy << ',' << r.z << ','
         << r.roll << ',' << r.pitch << ',' << r.yaw << ',' << r.target_vx << ',' << r.target_yaw_rate << ','
         << r.foot_force[0] << ',' << r.foot_force[1] << ',' << r.foot_force[2] << ',' << r.foot_force[3] << '\n';
}

}  // namespace quietstep::hardware
