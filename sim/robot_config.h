// The robot's configuration: where the mobile base stands and the seven arm joints. One type for
// the IK, the planner and the feasibility checks, so a base that later also moves in y or yaw
// changes this struct and the few places that read it.
#pragma once

#include <array>

namespace ortamp {

using ArmQ = std::array<double, 7>;

struct RobotConfig {
  double base_x_m = 0;  // the base's slide (joint base_x) along world x
  ArmQ arm_q_rad{};     // panda_joint1..7
};

// The straight line between two configurations in (base, joint) space, at t in [0, 1].
inline RobotConfig interpolate(const RobotConfig& a, const RobotConfig& b, double t) {
  RobotConfig c;
  c.base_x_m = a.base_x_m + t * (b.base_x_m - a.base_x_m);
  for (int i = 0; i < 7; ++i)
    c.arm_q_rad[i] = a.arm_q_rad[i] + t * (b.arm_q_rad[i] - a.arm_q_rad[i]);
  return c;
}

}  // namespace ortamp
