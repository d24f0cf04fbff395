#include "sim/arm_kinematics.h"

#include <algorithm>

namespace ortamp {
namespace {

// cos(pi/2) is 6e-17 in double; snapping it to 0 makes the q = 0 pose come out exact, which keeps
// the published DH numbers (0.088, 0, 0.926) reproducible bit for bit.
double snap(double v) {
  constexpr double kEps = 1e-12;
  if (std::abs(v) < kEps) return 0.0;
  if (std::abs(v - 1.0) < kEps) return 1.0;
  if (std::abs(v + 1.0) < kEps) return -1.0;
  return v;
}

Eigen::Isometry3d toIsometry(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

}  // namespace

ArmKinematics::ArmKinematics(const ArmConfig& arm, const GripperConfig& gripper)
    : a_(arm.dh_a_m),
      d_(arm.dh_d_m),
      flange_d_(arm.flange_d_m),
      tcp_offset_(gripper.flange_to_tcp_m),
      mount_(arm.mount_in_base_m),
      q_min_(arm.q_min_rad),
      q_max_(arm.q_max_rad) {
  for (int i = 0; i < kNumJoints; ++i) {
    ca_[i] = snap(std::cos(arm.dh_alpha_rad[i]));
    sa_[i] = snap(std::sin(arm.dh_alpha_rad[i]));
  }
}

Eigen::Isometry3d ArmKinematics::linkPose(double base_x_m, const Joints& q, int i) const {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  linkFrameT(base_x_m, q.data(), std::clamp(i, 0, kNumJoints), p, R);
  return toIsometry(p, R);
}

Eigen::Isometry3d ArmKinematics::flangePose(double base_x_m, const Joints& q) const {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  linkFrameT(base_x_m, q.data(), kNumJoints, p, R);
  p += flange_d_ * R.col(2);
  return toIsometry(p, R);
}

Eigen::Isometry3d ArmKinematics::handPose(double base_x_m, const Joints& q) const {
  Eigen::Isometry3d T = tcpPose(base_x_m, q);
  T.translation() -= tcp_offset_ * T.linear().col(2);
  return T;
}

Eigen::Isometry3d ArmKinematics::tcpPose(double base_x_m, const Joints& q) const {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  tcpFrameT(base_x_m, q.data(), p, R);
  return toIsometry(p, R);
}

bool ArmKinematics::withinLimits(const Joints& q) const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q[i] >= q_min_[i] && q[i] <= q_max_[i])) return false;
  }
  return true;
}

}  // namespace ortamp
