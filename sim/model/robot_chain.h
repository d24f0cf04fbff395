// The robot's kinematic chain: the joints from the URDF's root link to the tool centre point, in
// order, each with its fixed origin, axis and limits. Made by parsing a URDF
// (sim/model/robot_urdf.h) or from the modified DH parameters of the scene configuration
// (robotChainFromDh, what the project's URDF is written from); ArmKinematics and the MJCF builder
// read it.
//
// The chain the code accepts (checked by the URDF parser): a prismatic joint `base_x` sliding
// along x (the mobile base's rail), panda_link0 fixed somewhere after it, panda_joint1..7
// revolute about their z axes, each from panda_link<i-1> to panda_link<i>, then fixed joints to
// panda_link8 (the flange), panda_hand and the TCP link panda_hand_tcp. Fixed joints may stand
// anywhere else in between except between two arm joints.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sim/model/scene_config.h"

namespace ortamp {

// Link and joint names of the chain beyond those of the arm (armLinkName, armJointName in
// sim/model/robot_names.h): Franka's flange, hand and TCP, and the links around the base.
inline constexpr const char* kRootLink = "world";
inline constexpr const char* kBaseLink = "base";
inline constexpr const char* kFlangeLink = "panda_link8";
inline constexpr const char* kHandLink = "panda_hand";
inline constexpr const char* kTcpLink = "panda_hand_tcp";

enum class JointType { kFixed, kRevolute, kPrismatic };

struct ChainJoint {
  std::string name;
  JointType type = JointType::kFixed;
  std::string parent_link;
  std::string child_link;
  // The URDF <origin>: the child link's frame at q = 0, in the parent link's frame. Entries of the
  // rotation within 1e-12 of 0, +-1 or +-sqrt(1/2) are exactly those (snapRotationEntry).
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in the child frame; unused when fixed
  double lower = 0, upper = 0;                      // rad or m; 0 when fixed
  double effort = 0, velocity = 0;                  // as the URDF gives them (unused here)
};

struct RobotChain {
  std::string robot_name;
  std::string root_link;
  std::vector<ChainJoint> joints;   // from the root link to the TCP link, in order
  int base_joint = -1;              // index of base_x in joints
  std::array<int, 7> arm_joints{};  // indices of panda_joint1..7 in joints

  const ChainJoint& baseJoint() const { return joints[base_joint]; }
  const ChainJoint& armJoint(int i) const { return joints[arm_joints[i]]; }  // i = 0..6
  // The index of the joint whose child is `link`, or -1.
  int jointToLink(const std::string& link) const;
};

// The fixed transform of a run of joints at q = 0: rotation R and translation t with
// frame(to) = frame(from) * (R, t).
struct FixedTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// The composition of the origins of joints [first, last) of the chain (all must be fixed, except
// that the origin of a moving joint counts at q = 0); the result is snapped like an origin.
FixedTransform composeOrigins(const RobotChain& chain, int first, int last);

// v within 1e-12 of 0, +-1 or +-sqrt(1/2) becomes exactly that (sqrt(1/2) as its nearest double),
// so that rotations by multiples of 45 degrees come out as exact as a chain written by hand:
// cos(pi/2) is 6e-17 in double, and the q = 0 pose then misses Franka's published numbers.
double snapRotationEntry(double v);
Eigen::Matrix3d snapRotation(const Eigen::Matrix3d& r);

// Panda-on-base from the scene configuration: the base rail (base.x_min_m .. x_max_m), the mount
// (arm.mount_in_base_m), the modified DH joints (link i-1 -> i = Rx(alpha) Tx(a) Rz(q) Tz(d), an
// origin xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0)), the flange Tz(flange_d_m),
// the hand Rz(-pi/4) and the TCP Tz(gripper.flange_to_tcp_m).
RobotChain robotChainFromDh(const ArmConfig& arm, const GripperConfig& gripper,
                            const BaseConfig& base);

}  // namespace ortamp
