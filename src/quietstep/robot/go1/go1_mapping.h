#pragma once
// Maps quietstep's robot interface values onto the Go1 wire packets and back.
//
// The motor order is identical on both sides (quietstep joint index i = SDK motor i,
// docs/references.md [go1-sdk]) and the signs are the SDK's, so the mapping is slot for slot:
// no permutation, no sign flips, the PosStopF / VelStopF sentinels passed through. Slots
// 12..19 of the packets are unused (InitCmdData's values: servo, sentinels, zero gains).
//
// Foot force: the Go1 reports a raw airbag-pressure count per foot, with no published
// scale. quietstep uses force = raw × foot_force_scale (N per count); docs/hardware.md says
// how to calibrate it on a real robot. The emulator uses the same value in the inverse.
#include <cstdint>

#include "quietstep/common/robot_io.h"
#include "quietstep/robot/go1/go1_protocol.h"

namespace quietstep::robot::go1 {

// Default N per raw count. Chosen so walk-these-ways' contact threshold of 200 counts
// (docs/references.md [go1-gait]) is our 20 N touchdown threshold; calibrate before trusting it.
inline constexpr double kDefaultFootForceScale = 0.1;

// Controller side: every joint in servo mode with the command's q, dq, tau, Kp, Kd.
LowCmdPacket toLowCmdPacket(const LowCommand& command);
// Controller side: the state as a sensor sample. `time` is left 0 (the back-end stamps it).
SensorData toSensorData(const LowStatePacket& state, double foot_force_scale);

// Robot side (the emulator). A slot in damping mode (0x00) becomes a passive joint
// (no torque); the sentinels come back as exactly kPosStopF / kVelStopF.
LowCommand toLowCommand(const LowCmdPacket& packet);
// Robot side: a sensor sample as the state packet, with the robot's clock `tick_ms`. Foot
// forces are rounded to counts and saturated to the int16 range; `servo` sets the motors'
// reported mode.
LowStatePacket toLowStatePacket(const SensorData& sensors, double foot_force_scale, std::uint32_t tick_ms, bool servo);

// True when every joint of `command` is pure damping (Kp 0, no feed-forward, Kd > 0), as
// the controller's safe mode sends (LowCommand::damping).
bool isDampingCommand(const LowCommand& command);

}  // namespace quietstep::robot::go1
