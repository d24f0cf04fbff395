// Inverse kinematics of the Panda on the mobile base, by Ceres (Levenberg-Marquardt with the joint
// limits as box bounds), with a warm start from a seed and deterministic random restarts.
//
// Thread safety: PandaIk is immutable after construction. solve() and solvePose() are const, keep
// every piece of mutable state (the Ceres problem, the random generator) on the caller's stack and
// read no global state, so one PandaIk may be shared by any number of threads. Results depend only
// on the arguments and the options: the same call gives the same q bit for bit on any thread.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/model/robot_config.h"
#include "sim/model/scene_config.h"
#include "sim/motion/arm_kinematics.h"

namespace ortamp {

// A horizontal side grasp: the TCP at tcp_world_m, the approach (hand z) along (cos yaw, sin yaw,
// 0), the finger axis (hand y) horizontal. Both rolls by 180 degrees about the approach satisfy it.
struct GraspPose {
  Eigen::Vector3d tcp_world_m = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

struct IkOptions {
  int max_restarts = 8;     // random restarts after the warm start from the seed
  int max_iterations = 50;  // Levenberg-Marquardt iterations per start
  double position_tolerance_m = 1e-3;
  double angle_tolerance_rad = 0.01;
  uint64_t seed = 1;  // mixed with the target to seed the restart generator
};

struct IkResult {
  bool success = false;
  std::array<double, 7> q_rad{};  // the solution, or the best attempt when !success; in limits
  double position_error_m = 0.0;  // |p_tcp - p_target|
  // Grasp: max(angle(hand z, approach), |asin(hand y . world z)|). Pose: the rotation angle
  // between the TCP orientation and the target. Both unweighted, in radians.
  double angle_error_rad = 0.0;
  int restarts_used = 0;  // 0 when the warm start from the seed succeeded
};

class PandaIk {
 public:
  PandaIk(const ArmConfig& arm, const GripperConfig& gripper, IkOptions options = {});
  // From the kinematic chain parsed from the robot's URDF (robotChain(scene)).
  explicit PandaIk(const RobotChain& chain, IkOptions options = {});

  // Side grasp with the mobile base at `base`, warm-started from q_seed (clamped to the limits),
  // then from up to options.max_restarts random in-limit configurations.
  IkResult solve(const GraspPose& target, const BasePose& base, const ArmQ& q_seed) const;

  // Full 6-DoF TCP pose (position and all three axes), same machinery as solve().
  IkResult solvePose(const Eigen::Isometry3d& tcp_world, const BasePose& base,
                     const ArmQ& q_seed) const;

  const ArmKinematics& kinematics() const { return kin_; }

  // The largest distance from the shoulder (panda_link2's origin, which no joint moves relative
  // to the base) to the flange, over all joint values: a grasp whose flange lies farther has no
  // IK solution, and solve() says so without iterating. 0 when the chain does not have the
  // Panda's structure the bound relies on (then every grasp is solved).
  double shoulderToFlangeMaxM() const { return shoulder_to_flange_max_m_; }

 private:
  void computeReachBound();

  ArmKinematics kin_;
  IkOptions options_;
  Eigen::Vector3d shoulder_at_zero_base_ = Eigen::Vector3d::Zero();  // base at the rail's zero
  double shoulder_to_flange_max_m_ = 0;
  double flange_from_tcp_m_ = 0;  // along the hand z
};

}  // namespace ortamp
