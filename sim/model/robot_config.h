// The robot's configuration: where the mobile base stands and the seven arm joints. One type for
// the IK, the planner and the feasibility checks, so a base that later also moves in y or yaw
// changes this header and ArmKinematics::baseMotion, the one function that turns a base pose into
// a transform.
#pragma once

#include <array>

namespace ortamp {

using ArmQ = std::array<double, 7>;

// Where the mobile base stands. Today it only slides along its rail (joint base_x, world x for the
// project's robot); a base that also moves in y or turns in yaw adds y_m / yaw_rad here.
struct BasePose {
  double x_m = 0;  // the base's slide along the rail, from the rail's zero
};

struct RobotConfig {
  double base_x_m = 0;  // the base's slide (joint base_x) along world x
  ArmQ arm_q_rad{};     // panda_joint1..7

  // The base part, and a configuration from a base pose and arm joints: the two places that map
  // the base pose to and from the fields above.
  BasePose base() const { return BasePose{base_x_m}; }
  static RobotConfig at(const BasePose& base, const ArmQ& arm_q_rad) {
    return RobotConfig{base.x_m, arm_q_rad};
  }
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
