#pragma once
// Leg order and joint indexing: FR, FL, RR, RL (Unitree's order); each leg
// hip (abduction), thigh, calf. Use these helpers instead of bare indices.
#include <array>
#include <string_view>

namespace quietstep {

enum class Leg : int { FR = 0, FL = 1, RR = 2, RL = 3 };
enum class JointRole : int { Hip = 0, Thigh = 1, Calf = 2 };

inline constexpr int kNumLegs = 4;
inline constexpr std::array<Leg, kNumLegs> kAllLegs = {Leg::FR, Leg::FL, Leg::RR, Leg::RL};
inline constexpr std::array<JointRole, 3> kAllJointRoles = {JointRole::Hip, JointRole::Thigh,
                                                            JointRole::Calf};

constexpr int legIndex(Leg leg) { return static_cast<int>(leg); }
constexpr Leg legFromIndex(int i) { return static_cast<Leg>(i); }
// Index of a joint in the 12-vector of joint quantities (Unitree motor order).
constexpr int jointIndex(Leg leg, JointRole role) {
  return 3 * legIndex(leg) + static_cast<int>(role);
}
// First of the three components of a leg in a stacked 12-vector of foot quantities.
constexpr int footBlock(Leg leg) { return 3 * legIndex(leg); }

constexpr bool isFront(Leg leg) { return leg == Leg::FR || leg == Leg::FL; }
constexpr bool isLeft(Leg leg) { return leg == Leg::FL || leg == Leg::RL; }
// +1 for front legs, -1 for rear legs; +1 for left legs, -1 for right legs.
constexpr double frontSign(Leg leg) { return isFront(leg) ? 1.0 : -1.0; }
constexpr double leftSign(Leg leg) { return isLeft(leg) ? 1.0 : -1.0; }

constexpr std::string_view legName(Leg leg) {
  constexpr std::array<std::string_view, kNumLegs> names = {"FR", "FL", "RR", "RL"};
  return names[legIndex(leg)];
}
constexpr std::string_view jointRoleName(JointRole role) {
  constexpr std::array<std::string_view, 3> names = {"hip", "thigh", "calf"};
  return names[static_cast<int>(role)];
}

}  // namespace quietstep
