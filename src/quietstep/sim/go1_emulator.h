#pragma once
// `quietstep emulate-go1`: the MuJoCo Go1 behind the robot side of the low-level UDP
// protocol, so that `quietstep robot --robot-ip 127.0.0.1` drives the simulated robot over
// real packets end to end.
//
// Every 2 ms (real time): take the newest valid LowCmd that has arrived, write it to the
// simulated robot, step 2 ms, encode the LowState (tick = simulation time in ms) and send
// it. Until the first command the motors are passive and the robot lies on the floor (the
// scene's `lying` keyframe), as a Go1 switched to low-level mode does.
//
// Faults, seeded, on both directions of the link: drop, delay + jitter (a timed queue),
// reorder (one datagram held back so the next overtakes it) and corrupt (one byte
// flipped). `stop_after` stops sending states (the simulation goes on) to test the
// controller's watchdog. Ground truth (fell, distance walked, forward speed) and packet
// counts go to summary.json (and optionally log.csv) in the output folder.
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "quietstep/common/realtime_loop.h"
#include "quietstep/robot/go1/go1_mapping.h"
#include "quietstep/robot/go1/go1_protocol.h"
#include "quietstep/robot/go1/udp_transport.h"

namespace quietstep::sim {

// Faults injected on one direction of the link.
struct LinkFaults {
  double drop = 0.0;     // probability a datagram is lost
  double delay = 0.0;    // s added to every datagram
  double jitter = 0.0;   // s, a further delay drawn uniformly in [0, jitter]
  double reorder = 0.0;  // probability a datagram is held back 1.5 cycles (the next one overtakes it)
  double corrupt = 0.0;  // probability one random byte is changed

  // Throws std::invalid_argument naming the field (probabilities in [0, 1], delays in [0, 1] s).
  void validate() const;
  bool delays() const { return delay > 0.0 || jitter > 0.0 || reorder > 0.0; }
};

struct LinkCounts {
  std::uint64_t offered = 0, dropped = 0, corrupted = 0, reordered = 0, delivered = 0;
};

// A seeded lossy link: a datagram offered at time t is dropped, or released at its due time
// (t + delay + U(0, jitter), plus 1.5 cycles if held back), possibly with one byte changed.
// Not thread-safe.
class FaultyLink {
 public:
  struct Datagram {
    std::vector<std::uint8_t> bytes;
    double due = 0.0;        // s, on the caller's clock
    bool corrupted = false;
  };
  FaultyLink(LinkFaults faults, unsigned seed, double cycle_period);
  void offer(const std::uint8_t* data, std::size_t size, double now);
  // Every datagram due at `now`, earliest first (offer order among equal due times).
  std::vector<Datagram> release(double now);
  std::optional<double> nextDue() const;
  const LinkCounts& counts() const { return counts_; }

 private:
  struct Queued {
    Datagram datagram;
    std::uint64_t sequence;
    bool operator>(const Queued& o) const {
      return datagram.due != o.datagram.due ? datagram.due > o.datagram.due : sequence > o.sequence;
    }
  };
  LinkFaults faults_;
  double cycle_period_;
  std::mt19937_64 rng_;
  std::priority_queue<Queued, std::vector<Queued>, std::greater<Queued>> queue_;
  std::uint64_t sequence_ = 0;
  LinkCounts counts_;
};

struct Go1EmulatorConfig {
  std::string scene = "flat";              // name in models/go1/scenes, or an MJCF path
  std::string address = "127.0.0.1";       // both ends of the link
  std::uint16_t port = 8007;               // the emulated leg MCU (0: any free port)
  std::uint16_t controller_port = 8090;    // where states are sent
  double duration = 0.0;                   // s of emulation, 0: until stop()
  double stop_after = -1.0;                // s after the first valid command: stop sending states (< 0: never)
  LinkFaults faults;                       // applied to both directions
  unsigned seed = 1;                       // faults and sensor noise
  robot::go1::CrcForm crc = robot::go1::CrcForm::kPlain;  // of the states; commands may use either form
  double foot_force_scale = robot::go1::kDefaultFootForceScale;  // N per raw count (the inverse of the back-end's)
  bool ideal_sensors = false;              // exact sensors, no command delay (default: Go1-like)
  double command_delay = 0.003;            // s from a command's arrival to the motors
  RealtimeConfig realtime;                 // 2 ms period; priority and CPU
  std::string output_dir;                  // summary.json (+ log.csv); "" = nothing written
  bool write_log = false;

  // Throws std::invalid_argument naming the option.
  void validate() const;
};

// What the emulator saw, for tests and summary.json. Times named *_monotonic_s are
// CLOCK_MONOTONIC seconds (comparable across processes on one machine), -1 when never.
struct Go1EmulatorSummary {
  double emulated_s = 0.0;                       // simulation time at the end (it pauses on skipped deadlines)
  double start_monotonic_s = 0.0;                // simulation time 0
  double first_command_monotonic_s = -1.0;
  double stop_sending_monotonic_s = -1.0;        // stop_after reached
  double last_state_sent_monotonic_s = -1.0;     // the last state that left intact (delays included)
  double first_damping_command_monotonic_s = -1.0;  // first all-damping command after standing up
  // Ground truth. "Standing": the trunk above 0.22 m. "Walking": from the first time the
  // trunk's forward speed (0.5 s low-pass) exceeds 0.2 m/s, until states stop, a damping
  // command arrives, the robot falls or the run ends.
  double stood_up_s = -1.0;                      // simulation time, -1 if never
  bool fell = false;                             // trunk below 0.15 m or tilt beyond 1 rad while commanded
  std::string fall_reason;
  double fall_time_s = -1.0;
  double walk_start_s = -1.0, walk_end_s = -1.0;
  double walk_time_s = 0.0;
  double distance_m = 0.0;                       // horizontal trunk travel over the walk
  double mean_forward_speed_mps = 0.0;           // distance / walk time
  double steady_forward_speed_mps = 0.0;         // mean body-frame vx from 2 s into the walk
  double steady_time_s = 0.0;
  // Packets.
  std::uint64_t states_offered = 0;              // states handed to the link
  std::uint64_t states_not_encodable = 0;        // states outside what the wire carries (not sent)
  LinkCounts state_link, command_link;           // injected faults per direction
  std::uint64_t commands_received = 0;           // datagrams from the controller
  robot::go1::PacketStats commands;              // decoded: accepted / refused by reason
  std::uint64_t non_damping_commands = 0;        // accepted commands that are not pure damping (0 in a dry run)
  robot::go1::UdpStats udp;
  LoopTimingStats loop;
  double wall_time_s = 0.0;

  std::string toJson() const;
};

class Go1Emulator {
 public:
  // Loads the scene and binds the socket; throws std::runtime_error / std::invalid_argument
  // with one clear line.
  explicit Go1Emulator(Go1EmulatorConfig config);
  ~Go1Emulator();
  Go1Emulator(const Go1Emulator&) = delete;
  Go1Emulator& operator=(const Go1Emulator&) = delete;

  // Runs in real time until `duration` or stop(); writes the output files and returns the summary.
  Go1EmulatorSummary run();
  // Ends run() after the current cycle; async-signal-safe.
  void stop() { stop_requested_.store(true); }
  std::uint16_t localPort() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_requested_{false};
};

// The start line and the end-of-run report of `quietstep emulate-go1`.
std::string emulatorBanner(const Go1EmulatorConfig& config, std::uint16_t port);
std::string emulatorReportText(const Go1EmulatorSummary& summary, const Go1EmulatorConfig& config);

}  // namespace quietstep::sim
