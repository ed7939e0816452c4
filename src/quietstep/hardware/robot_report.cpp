#include "quietstep/hardware/robot_report.h"

#include <cstdio>
#include <sstream>

#include "quietstep/behavior/behavior_fsm.h"
#include "quietstep/common/json.h"
#include "quietstep/common/statistics.h"
#include "quietstep/common/text_format.h"

namespace quietstep::hardware {

namespace rg = robot::go1;
using behavior::Mode;

namespace {

std::string number(double v) { return jsonNumber(v, 15); }
std::string quoted(const std::string& text) { return jsonString(text); }

unsigned long long u(std::uint64_t v) { return static_cast<unsigned long long>(v); }

}  // namespace

std::string reportText(const RobotRunRecord& r) {
  const rg::Go1RobotStats& p = r.link;
  const LoopTimingStats& l = r.loop;
  const std::vector<double>& solves = r.mpc_solve_times_s;
  std::string s = strprintf("quietstep robot: ended (%s) after %.1f s\n", r.end_reason.c_str(), r.wall_time_s);
  s += r.trip ? strprintf("  trip            %s at %.3f s: %s\n", r.trip->cause.c_str(), r.trip->time,
                          r.trip->detail.c_str())
              : std::string("  trip            none\n");
  s += strprintf("  states          %llu accepted, refused: %s; %llu lost, %llu reordered, %llu duplicates\n",
                 u(p.packets.accepted), rg::refusedText(p.packets).c_str(), u(p.lost), u(p.reordered), u(p.duplicates));
  s += strprintf("  state age       p50 %.2f ms, p99 %.2f ms, max %.2f ms; receive interval p50 %.2f ms, p99 %.2f ms\n",
                 1e3 * p.state_age_p50, 1e3 * p.state_age_p99, 1e3 * p.state_age_max, 1e3 * p.receive_interval_p50,
                 1e3 * p.receive_interval_p99);
  s += strprintf("  commands        %llu sent, %llu send failures, %llu refused by the encoder\n", u(p.commands_sent),
                 u(p.udp.send_failed), u(p.command_encode_refused));
  s += strprintf(
      "  loop            %llu cycles, %llu overruns; lateness p50 %.3f ms, p99 %.3f ms, max %.3f ms; "
      "tick max %.3f ms\n",
      u(l.cycles), u(l.overruns), 1e3 * l.lateness_p50_s, 1e3 * l.lateness_p99_s, 1e3 * l.lateness_max_s,
      1e3 * l.tick_time_max_s);
  s += strprintf("  MPC             %zu updates, solve %.2f ms median, %.2f ms p99, %d failed\n", solves.size(),
                 1e3 * percentile(solves, 0.5), 1e3 * percentile(solves, 0.99), r.mpc_failures);
  if (!r.output_dir.empty())
    s += strprintf("  written         %s/log.csv, %s/summary.json\n", r.output_dir.c_str(), r.output_dir.c_str());
  return s;
}

std::string summaryJson(const RobotRunRecord& r) {
  const rg::Go1RobotStats& p = r.link;
  const LoopTimingStats& l = r.loop;
  const std::vector<double>& solves = r.mpc_solve_times_s;
  std::ostringstream s;
  s << "{\n  \"robot\": " << quoted(r.robot) << ",\n  \"controller\": " << quoted(r.controller)
    << ",\n  \"dry_run\": " << (r.dry_run ? "true" : "false") << ",\n  \"crc\": " << quoted(r.crc)
    << ",\n  \"end_reason\": " << quoted(r.end_reason) << ",\n  \"start_monotonic_s\": " << number(r.start_monotonic_s)
    << ",\n  \"first_state_monotonic_s\": " << number(r.first_state_monotonic_s)
    << ",\n  \"comm_timeout_s\": " << number(r.comm_timeout_s) << ",\n  \"modes\": {";
  for (Mode m : {Mode::kPassive, Mode::kStandUp, Mode::kStand, Mode::kWalk, Mode::kDamping})
    s << (m == Mode::kPassive ? "" : ", ") << quoted(std::string(behavior::toString(m)) + "_monotonic_s") << ": "
      << number(r.mode_entered_monotonic_s[static_cast<int>(m)]);
  s << "},\n  \"trips\": [";
  if (r.trip)
    s << "{\"cause\": " << quoted(r.trip->cause) << ", \"detail\": " << quoted(r.trip->detail)
      << ", \"time_s\": " << number(r.trip->time) << ", \"monotonic_s\": " << number(r.trip->monotonic) << "}";
  s << "],\n  \"packets\": {\"accepted\": " << p.packets.accepted << ", \"refused_total\": " << p.packets.refusedTotal()
    << ", \"refused\": {";
  for (int e = 1; e < static_cast<int>(p.packets.refused.size()); ++e)
    s << (e == 1 ? "" : ", ") << quoted(std::string(rg::toString(static_cast<rg::PacketError>(e)))) << ": "
      << p.packets.refused[e];
  s << "}, \"used\": " << p.used << ", \"lost\": " << p.lost << ", \"reordered\": " << p.reordered
    << ", \"duplicates\": " << p.duplicates << ", \"tick_restarts\": " << p.tick_restarts
    << ", \"commands_sent\": " << p.commands_sent << ", \"command_encode_refused\": " << p.command_encode_refused
    << ", \"send_failed\": " << p.udp.send_failed << ", \"foreign_dropped\": " << p.udp.foreign_dropped
    << ", \"oversize_dropped\": " << p.udp.oversize_dropped << ", \"state_age_p50_s\": " << number(p.state_age_p50)
    << ", \"state_age_p99_s\": " << number(p.state_age_p99) << ", \"state_age_max_s\": " << number(p.state_age_max)
    << ", \"receive_interval_p50_s\": " << number(p.receive_interval_p50)
    << ", \"receive_interval_p99_s\": " << number(p.receive_interval_p99)
    << ", \"receive_interval_max_s\": " << number(p.receive_interval_max) << "}";
  s << ",\n  \"loop\": {\"period_s\": " << number(r.period_s) << ", \"cycles\": " << l.cycles
    << ", \"overruns\": " << l.overruns << ", \"skipped_deadlines\": " << l.skipped_deadlines
    << ", \"lateness_p50_s\": " << number(l.lateness_p50_s) << ", \"lateness_p99_s\": " << number(l.lateness_p99_s)
    << ", \"lateness_max_s\": " << number(l.lateness_max_s) << ", \"tick_time_max_s\": " << number(l.tick_time_max_s)
    << "}";
  s << ",\n  \"mpc\": {\"updates\": " << solves.size() << ", \"failures\": " << r.mpc_failures
    << ", \"solve_ms_median\": " << number(1e3 * percentile(solves, 0.5))
    << ", \"solve_ms_p99\": " << number(1e3 * percentile(solves, 0.99)) << "}";
  s << ",\n  \"sensor_rejections\": " << r.sensor_rejections << ",\n  \"wall_time_s\": " << number(r.wall_time_s)
    << "\n}\n";
  return s.str();
}

}  // namespace quietstep::hardware
