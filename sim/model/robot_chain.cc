#include "sim/model/robot_chain.h"

#include <cmath>

#include "sim/model/robot_names.h"

namespace ortamp {
namespace {

// Franka's datasheet limits of torque (N m) and speed (rad/s), and the Husky's top speed (m/s):
// URDF requires effort and velocity on every moving joint. Nothing in the suite reads them.
constexpr std::array<double, 7> kPandaEffort = {87, 87, 87, 87, 12, 12, 12};
constexpr std::array<double, 7> kPandaVelocity = {2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61};
constexpr double kBaseVelocity = 1.0;

ChainJoint fixedJoint(const std::string& name, const std::string& parent,
                      const std::string& child) {
  ChainJoint j;
  j.name = name;
  j.type = JointType::kFixed;
  j.parent_link = parent;
  j.child_link = child;
  return j;
}

Eigen::Matrix3d rotZ(double c, double s) {
  Eigen::Matrix3d r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

}  // namespace

double snapRotationEntry(double v) {
  constexpr double kEps = 1e-12;
  constexpr double kHalfSqrt2 = 0.70710678118654752440;
  for (const double c : {0.0, 1.0, -1.0, kHalfSqrt2, -kHalfSqrt2})
    if (std::abs(v - c) < kEps) return c;
  return v;
}

Eigen::Matrix3d snapRotation(const Eigen::Matrix3d& r) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) out(i, k) = snapRotationEntry(r(i, k));
  return out;
}

int RobotChain::jointToLink(const std::string& link) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].child_link == link) return static_cast<int>(i);
  return -1;
}

FixedTransform composeOrigins(const RobotChain& chain, int first, int last) {
  FixedTransform t;
  for (int j = first; j < last; ++j) {
    const ChainJoint& c = chain.joints[j];
    t.translation = t.translation + t.rotation * c.translation;
    t.rotation = snapRotation(t.rotation * c.rotation);
  }
  return t;
}

RobotChain robotChainFromDh(const ArmConfig& arm, const GripperConfig& gripper,
                            const BaseConfig& base) {
  RobotChain c;
  c.robot_name = "panda_husky";
  c.root_link = kRootLink;

  ChainJoint rail;
  rail.name = kBaseJoint;
  rail.type = JointType::kPrismatic;
  rail.parent_link = kRootLink;
  rail.child_link = kBaseLink;
  rail.axis = Eigen::Vector3d::UnitX();
  rail.lower = base.x_min_m;
  rail.upper = base.x_max_m;
  rail.velocity = kBaseVelocity;
  c.base_joint = 0;
  c.joints.push_back(rail);

  ChainJoint mount = fixedJoint("panda_mount", kBaseLink, armLinkName(0));
  mount.translation =
      Eigen::Vector3d(arm.mount_in_base_m[0], arm.mount_in_base_m[1], arm.mount_in_base_m[2]);
  c.joints.push_back(mount);

  for (int i = 0; i < 7; ++i) {
    const double ca = snapRotationEntry(std::cos(arm.dh_alpha_rad[i]));
    const double sa = snapRotationEntry(std::sin(arm.dh_alpha_rad[i]));
    const double d = arm.dh_d_m[i];
    ChainJoint j;
    j.name = armJointName(i);
    j.type = JointType::kRevolute;
    j.parent_link = armLinkName(i);
    j.child_link = armLinkName(i + 1);
    // Rx(alpha) Tx(a) Rz(q) Tz(d) = [Rx(alpha), (a, -d sin alpha, d cos alpha)] Rz(q): Tz(d)
    // commutes with Rz(q) and Rx(alpha) turns it into the origin's y and z.
    j.rotation << 1, 0, 0, 0, ca, -sa, 0, sa, ca;
    j.translation = Eigen::Vector3d(arm.dh_a_m[i], -d * sa, d * ca);
    j.axis = Eigen::Vector3d::UnitZ();
    j.lower = arm.q_min_rad[i];
    j.upper = arm.q_max_rad[i];
    j.effort = kPandaEffort[i];
    j.velocity = kPandaVelocity[i];
    c.arm_joints[i] = static_cast<int>(c.joints.size());
    c.joints.push_back(j);
  }

  ChainJoint flange = fixedJoint("panda_joint8", armLinkName(7), kFlangeLink);
  flange.translation = Eigen::Vector3d(0, 0, arm.flange_d_m);
  c.joints.push_back(flange);
  // Franka's hand sits on the flange turned by -45 deg about z.
  ChainJoint hand = fixedJoint("panda_hand_joint", kFlangeLink, kHandLink);
  hand.rotation =
      rotZ(snapRotationEntry(std::cos(-M_PI / 4)), snapRotationEntry(std::sin(-M_PI / 4)));
  c.joints.push_back(hand);
  ChainJoint tcp = fixedJoint("panda_hand_tcp_joint", kHandLink, kTcpLink);
  tcp.translation = Eigen::Vector3d(0, 0, gripper.flange_to_tcp_m);
  c.joints.push_back(tcp);
  return c;
}

}  // namespace ortamp
