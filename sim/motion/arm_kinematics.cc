#include "sim/motion/arm_kinematics.h"

#include <algorithm>

#include "sim/model/robot_names.h"

namespace ortamp {
namespace {

Eigen::Isometry3d toIsometry(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

}  // namespace

ArmKinematics::Step ArmKinematics::makeStep(const Eigen::Matrix3d& M, const Eigen::Vector3d& t) {
  Step s;
  for (int m = 0; m < 3; ++m) {
    if (t[m] == 0.0) continue;
    s.offset.axis[s.offset.n] = m;
    s.offset.value[s.offset.n] = t[m];
    ++s.offset.n;
  }
  for (int c = 0; c < 3; ++c) {
    Column& col = s.rotation.col[c];
    for (int m = 0; m < 3; ++m) {
      if (M(m, c) == 0.0) continue;
      col.row[col.n] = m;
      col.coef[col.n] = M(m, c);
      ++col.n;
    }
    col.uniform = true;
    for (int m = 1; m < col.n; ++m)
      col.uniform = col.uniform && std::abs(col.coef[m]) == std::abs(col.coef[0]);
    if (col.uniform) {
      col.scale = std::abs(col.coef[0]);
      for (int m = 0; m < col.n; ++m) col.coef[m] = col.coef[m] > 0 ? 1.0 : -1.0;
    }
  }
  return s;
}

ArmKinematics::ArmKinematics(const RobotChain& chain) {
  const int base = chain.base_joint;
  const int link0 = chain.jointToLink(armLinkName(0));
  const int last_arm = chain.arm_joints[kNumJoints - 1];
  const int flange = chain.jointToLink(kFlangeLink);
  const int hand = chain.jointToLink(kHandLink);
  const int end = static_cast<int>(chain.joints.size());

  // link0 = (root .. base_x origin) * Trans(axis * x) * (base .. panda_link0).
  const FixedTransform to_rail = composeOrigins(chain, 0, base + 1);
  const FixedTransform rail_to_link0 = composeOrigins(chain, base + 1, link0 + 1);
  const Eigen::Vector3d offset = to_rail.translation + to_rail.rotation * rail_to_link0.translation;
  const Eigen::Vector3d axis = to_rail.rotation * chain.baseJoint().axis;
  link0_rotation_ = snapRotation(to_rail.rotation * rail_to_link0.rotation);
  for (int k = 0; k < 3; ++k) {
    link0_offset_[k] = offset[k];
    base_axis_[k] = axis[k];
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const ChainJoint& j = chain.armJoint(i);
    joint_steps_[i] = makeStep(j.rotation, j.translation);
    q_min_[i] = j.lower;
    q_max_[i] = j.upper;
  }
  const FixedTransform to_flange = composeOrigins(chain, last_arm + 1, flange + 1);
  const FixedTransform to_tcp = composeOrigins(chain, last_arm + 1, end);
  const FixedTransform hand_to_tcp = composeOrigins(chain, hand + 1, end);
  flange_step_ = makeStep(to_flange.rotation, to_flange.translation);
  tcp_step_ = makeStep(to_tcp.rotation, to_tcp.translation);
  const Eigen::Matrix3d back = hand_to_tcp.rotation.transpose();
  tcp_to_hand_step_ = makeStep(back, -(back * hand_to_tcp.translation));
}

ArmKinematics::ArmKinematics(const ArmConfig& arm, const GripperConfig& gripper)
    : ArmKinematics(robotChainFromDh(arm, gripper, BaseConfig{})) {}

Eigen::Isometry3d ArmKinematics::baseMotion(const BasePose& base) const {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  for (int k = 0; k < 3; ++k) M.translation()[k] = base_axis_[k] * base.x_m;
  return M;
}

Eigen::Isometry3d ArmKinematics::mountInWorld(const BasePose& base) const {
  const Eigen::Isometry3d M = baseMotion(base);
  const Eigen::Vector3d offset(link0_offset_[0], link0_offset_[1], link0_offset_[2]);
  return toIsometry(M.linear() * offset + M.translation(), M.linear() * link0_rotation_);
}

Eigen::Isometry3d ArmKinematics::linkPose(const RobotConfig& c, int i) const {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  linkFrameT(c.base(), c.arm_q_rad.data(), std::clamp(i, 0, kNumJoints), p, R);
  return toIsometry(p, R);
}

Eigen::Isometry3d ArmKinematics::flangePose(const RobotConfig& c) const {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  linkFrameT(c.base(), c.arm_q_rad.data(), kNumJoints, p, R);
  applyStep(flange_step_, p, R);
  return toIsometry(p, R);
}

Eigen::Isometry3d ArmKinematics::handPose(const RobotConfig& c) const {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  tcpFrameT(c.base(), c.arm_q_rad.data(), p, R);
  applyStep(tcp_to_hand_step_, p, R);
  return toIsometry(p, R);
}

Eigen::Isometry3d ArmKinematics::tcpPose(const RobotConfig& c) const {
  Eigen::Vector3d p;
  Eigen::Matrix3d R;
  tcpFrameT(c.base(), c.arm_q_rad.data(), p, R);
  return toIsometry(p, R);
}

bool ArmKinematics::withinLimits(const Joints& q) const {
  for (int i = 0; i < kNumJoints; ++i) {
    if (!(q[i] >= q_min_[i] && q[i] <= q_max_[i])) return false;
  }
  return true;
}

}  // namespace ortamp
