// The robot as a URDF: the committed file is the generator's output, urdfdom reads it back into
// the chain the DH parameters describe, its forward kinematics equals Franka's modified DH chain,
// and malformed URDFs are refused with one line.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include <Eigen/Geometry>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include "sim/model/robot_urdf.h"
#include "sim/model/scene_builder.h"
#include "sim/motion/arm_kinematics.h"
#include "tests/franka_dh.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;
using testing_support::expectUserError;

const std::string kCommitted = std::string(ORTAMP_SOURCE_DIR) + "/scenes/panda_husky.urdf";

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

using testing_support::dhStep;
using testing_support::kA;
using testing_support::kAlpha;
using testing_support::kD;
using testing_support::kFlangeD;
using testing_support::rotationAngle;

TEST(Urdf, CommittedFileIsTheGeneratorsOutput) {
  const std::string committed = readFile(kCommitted);
  ASSERT_FALSE(committed.empty()) << kCommitted;
  EXPECT_EQ(committed, writeRobotUrdf(defaultScene()))
      << "scenes/panda_husky.urdf is stale: build/ortamp urdf --out scenes/panda_husky.urdf";
}

TEST(Urdf, CliWritesTheCommittedFile) {
  const std::string dir = testing_support::tempDir("urdf_cli");
  const auto r =
      testing_support::runCommand(std::string(ORTAMP_CLI) + " urdf --out " + dir + "/robot.urdf");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(readFile(dir + "/robot.urdf"), readFile(kCommitted));
  const auto bad = testing_support::runCommand(std::string(ORTAMP_CLI) + " urdf --scene " + dir +
                                               "/missing.json --out " + dir + "/x.urdf");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_EQ(testing_support::lineCount(bad.output), 1) << bad.output;
}

TEST(Urdf, ParsedChainIsTheDhChainExactly) {
  const SceneConfig s = defaultScene();
  const RobotChain want = robotChainFromDh(s.arm, s.gripper, s.base);
  const RobotChain got = loadRobotUrdf(kCommitted);
  EXPECT_EQ(got.robot_name, "panda_husky");
  EXPECT_EQ(got.root_link, "world");
  ASSERT_EQ(got.joints.size(), want.joints.size());
  EXPECT_EQ(got.base_joint, want.base_joint);
  EXPECT_EQ(got.arm_joints, want.arm_joints);
  for (size_t i = 0; i < want.joints.size(); ++i) {
    const ChainJoint &a = got.joints[i], &b = want.joints[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.type, b.type) << a.name;
    EXPECT_EQ(a.parent_link, b.parent_link) << a.name;
    EXPECT_EQ(a.child_link, b.child_link) << a.name;
    // Bit for bit: the writer's digits read back to the same doubles, and the rotations that
    // urdfdom rebuilds from rpy snap back to the exact entries.
    EXPECT_TRUE(a.rotation == b.rotation) << a.name << "\n" << a.rotation << "\n" << b.rotation;
    EXPECT_TRUE(a.translation == b.translation) << a.name << ": " << a.translation.transpose();
    if (a.type == JointType::kFixed) continue;
    EXPECT_TRUE(a.axis == b.axis) << a.name;
    EXPECT_EQ(a.lower, b.lower) << a.name;
    EXPECT_EQ(a.upper, b.upper) << a.name;
  }
  EXPECT_EQ(got.baseJoint().name, "base_x");
  EXPECT_EQ(got.baseJoint().lower, s.base.x_min_m);
  EXPECT_EQ(got.baseJoint().upper, s.base.x_max_m);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(got.armJoint(i).name, armJointName(i));
    EXPECT_EQ(got.armJoint(i).lower, s.arm.q_min_rad[i]);
    EXPECT_EQ(got.armJoint(i).upper, s.arm.q_max_rad[i]);
  }
}

TEST(Urdf, ForwardKinematicsEqualsModifiedDhAtRandomConfigurations) {
  const SceneConfig s = defaultScene();
  const ArmKinematics kin(loadRobotUrdf(kCommitted));
  std::mt19937_64 rng(17);
  double worst_pos = 0, worst_rot = 0;
  const auto compare = [&](const Eigen::Isometry3d& got, const Eigen::Isometry3d& want) {
    worst_pos = std::max(worst_pos, (got.translation() - want.translation()).norm());
    worst_rot = std::max(worst_rot, rotationAngle(got.linear(), want.linear()));
  };
  for (int trial = 0; trial < 500; ++trial) {
    const ArmKinematics::Joints q = testing_support::randomArmQ(rng, s.arm);
    const double base_x = s.base.x_min_m + (s.base.x_max_m - s.base.x_min_m) * unitInterval(rng);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(base_x + 0.10, 0.0, 0.39);  // the mount, written out
    compare(kin.linkPose({base_x, q}, 0), t);
    for (int i = 0; i < 7; ++i) {
      t = t * dhStep(kA[i], kD[i], kAlpha[i], q[i]);
      compare(kin.linkPose({base_x, q}, i + 1), t);
    }
    const Eigen::Isometry3d flange = t * Eigen::Translation3d(0, 0, kFlangeD);
    const Eigen::Isometry3d hand = flange * Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ());
    const Eigen::Isometry3d tcp = hand * Eigen::Translation3d(0, 0, 0.14);
    compare(kin.flangePose({base_x, q}), flange);
    compare(kin.handPose({base_x, q}), hand);
    compare(kin.tcpPose({base_x, q}), tcp);
  }
  // A slip in the chain shows as centimetres or degrees; rounding is 1e-16.
  EXPECT_LT(worst_pos, 1e-9) << "worst position error (m)";
  EXPECT_LT(worst_rot, 1e-9) << "worst orientation error (rad)";
}

// The closed-form DH chain the kinematics used before the URDF (alpha's cos and sin snapped),
// kept here to show that the generic chain gives the same values bit for bit, derivatives too:
// the IK, and with it every stored result, does not move.
template <typename T>
void closedFormTcp(const SceneConfig& s, double base_x, const T* q, Eigen::Matrix<T, 3, 1>& p,
                   Eigen::Matrix<T, 3, 3>& R) {
  const auto snap = [](double v) {
    if (std::abs(v) < 1e-12) return 0.0;
    if (std::abs(v - 1.0) < 1e-12) return 1.0;
    if (std::abs(v + 1.0) < 1e-12) return -1.0;
    return v;
  };
  const auto& m = s.arm.mount_in_base_m;
  p = Eigen::Matrix<T, 3, 1>(T(base_x + m[0]), T(m[1]), T(m[2]));
  R.setIdentity();
  for (int j = 0; j < 7; ++j) {
    using std::cos;
    using std::sin;
    const double ca = snap(std::cos(s.arm.dh_alpha_rad[j])),
                 sa = snap(std::sin(s.arm.dh_alpha_rad[j]));
    const T cq = cos(q[j]);
    const T sq = sin(q[j]);
    const Eigen::Matrix<T, 3, 1> c0 = R.col(0);
    const Eigen::Matrix<T, 3, 1> u = T(ca) * R.col(1) + T(sa) * R.col(2);
    const Eigen::Matrix<T, 3, 1> z = T(ca) * R.col(2) - T(sa) * R.col(1);
    p += T(s.arm.dh_a_m[j]) * c0 + T(s.arm.dh_d_m[j]) * z;
    R.col(0) = cq * c0 + sq * u;
    R.col(1) = cq * u - sq * c0;
    R.col(2) = z;
  }
  p += T(s.arm.flange_d_m + s.gripper.flange_to_tcp_m) * R.col(2);
  const T h(0.70710678118654752440);
  const Eigen::Matrix<T, 3, 1> x7 = R.col(0);
  const Eigen::Matrix<T, 3, 1> y7 = R.col(1);
  R.col(0) = h * (x7 - y7);
  R.col(1) = h * (x7 + y7);
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || a == b; }

TEST(Urdf, GenericChainEqualsTheClosedFormDhChainBitForBit) {
  const SceneConfig s = defaultScene();
  const ArmKinematics kin(robotChain(s));
  using Jet = ceres::Jet<double, 7>;
  std::mt19937_64 rng(5);
  int mismatches = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const ArmKinematics::Joints q = testing_support::randomArmQ(rng, s.arm);
    const double base_x = s.base.x_min_m + (s.base.x_max_m - s.base.x_min_m) * unitInterval(rng);
    Eigen::Vector3d p, p0;
    Eigen::Matrix3d R, R0;
    kin.tcpFrameT(BasePose{base_x}, q.data(), p, R);
    closedFormTcp(s, base_x, q.data(), p0, R0);
    std::array<Jet, 7> qj;
    for (int i = 0; i < 7; ++i) qj[i] = Jet(q[i], i);
    Eigen::Matrix<Jet, 3, 1> pj, pj0;
    Eigen::Matrix<Jet, 3, 3> Rj, Rj0;
    kin.tcpFrameT(BasePose{base_x}, qj.data(), pj, Rj);
    closedFormTcp(s, base_x, qj.data(), pj0, Rj0);
    for (int k = 0; k < 3; ++k) {
      mismatches += !sameBits(p[k], p0[k]) + !sameBits(pj[k].a, pj0[k].a);
      for (int d = 0; d < 7; ++d) mismatches += !sameBits(pj[k].v[d], pj0[k].v[d]);
      for (int c = 0; c < 3; ++c) {
        mismatches += !sameBits(R(k, c), R0(k, c)) + !sameBits(Rj(k, c).a, Rj0(k, c).a);
        for (int d = 0; d < 7; ++d) mismatches += !sameBits(Rj(k, c).v[d], Rj0(k, c).v[d]);
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
  // The constructor from the configuration builds the same chain.
  const ArmKinematics from_config(s.arm, s.gripper);
  const ArmKinematics::Joints q = s.arm.q_home_rad;
  EXPECT_TRUE(from_config.tcpPose({0.1, q}).matrix() == kin.tcpPose({0.1, q}).matrix());
  EXPECT_EQ(from_config.qMin(), s.arm.q_min_rad);
  EXPECT_EQ(from_config.qMax(), s.arm.q_max_rad);
}

// Origins that are not 90-degree twists, and fixed joints before and after the rail: the generic
// chain against the plain product of the URDF's transforms.
TEST(Urdf, GeneralOriginsAgreeWithTheProductOfTheJointTransforms) {
  const SceneConfig s = defaultScene();
  std::string xml = writeRobotUrdf(s);
  const auto replace = [&](const std::string& from, const std::string& to) {
    const size_t at = xml.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    xml.replace(at, from.size(), to);
  };
  // A fixed joint from the root to a "rail" link, and the rail tilted: base_x slides along the
  // rail's x. The mount turned, every arm joint's origin turned by odd angles.
  replace("<link name=\"world\"/>", "<link name=\"world\"/>\n  <link name=\"rail\"/>");
  replace("<parent link=\"world\"/>", "<parent link=\"rail\"/>");
  replace("</robot>",
          "  <joint name=\"rail_mount\" type=\"fixed\">\n    <parent link=\"world\"/>\n"
          "    <child link=\"rail\"/>\n    <origin xyz=\"0.1 -0.2 0.05\" rpy=\"0.02 -0.03 0.4\"/>\n"
          "  </joint>\n</robot>");
  replace("<origin xyz=\"0.1 0 0.39\" rpy=\"0 0 0\"/>",
          "<origin xyz=\"0.3 0.01 0.39\" rpy=\"0.1 0.2 -0.3\"/>");
  for (int i = 1; i <= 7; ++i) {
    const std::string tag = "<joint name=\"panda_joint" + std::to_string(i) + "\"";
    const size_t j = xml.find(tag);
    ASSERT_NE(j, std::string::npos);
    const size_t o = xml.find("rpy=\"", j) + 5;
    const size_t e = xml.find('"', o);
    xml.replace(o, e - o, std::to_string(0.3 * i - 1.0) + " " + std::to_string(0.1 * i) + " 0.7");
  }
  const RobotChain chain = parseRobotUrdf(xml, "test.urdf");
  const ArmKinematics kin(chain);
  std::mt19937_64 rng(3);
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const ArmKinematics::Joints q = testing_support::randomArmQ(rng, s.arm);
    const double x = unitInterval(rng) - 0.5;
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    int arm = 0;
    for (const ChainJoint& j : chain.joints) {
      Eigen::Isometry3d o = Eigen::Isometry3d::Identity();
      o.linear() = j.rotation;
      o.translation() = j.translation;
      t = t * o;
      if (j.type == JointType::kPrismatic) t = t * Eigen::Translation3d(j.axis * x);
      if (j.type == JointType::kRevolute) t = t * Eigen::AngleAxisd(q[arm], j.axis);
      Eigen::Isometry3d got;
      if (j.child_link == armLinkName(0))
        got = kin.linkPose({x, q}, 0);
      else if (j.type == JointType::kRevolute)
        got = kin.linkPose({x, q}, ++arm);
      else if (j.child_link == kFlangeLink)
        got = kin.flangePose({x, q});
      else if (j.child_link == kHandLink)
        got = kin.handPose({x, q});
      else if (j.child_link == kTcpLink)
        got = kin.tcpPose({x, q});
      else
        continue;
      worst = std::max(worst, (got.matrix() - t.matrix()).cwiseAbs().maxCoeff());
    }
    ASSERT_EQ(arm, 7);
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(chain.armJoint(3).rotation(0, 1) * chain.armJoint(3).rotation(0, 1), 1e-4)
      << "the test must exercise general rotations";
}

TEST(Urdf, MalformedUrdfsAreRefusedWithOneLine) {
  const std::string good = writeRobotUrdf(defaultScene());
  const auto broken = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
  };
  // Everything from a joint's opening tag to its closing tag.
  const auto without = [&](const std::string& joint) {
    std::string s = good;
    const size_t at = s.find("<joint name=\"" + joint + "\"");
    const size_t end = s.find("</joint>", at) + std::string("</joint>\n").size();
    return s.erase(at, end - at);
  };
  const auto refused = [](const std::string& xml, const std::string& needle) {
    expectUserError([&] { parseRobotUrdf(xml, "robot.urdf"); }, needle);
    try {
      parseRobotUrdf(xml, "robot.urdf");
    } catch (const UserError& e) {
      std::printf("refused: %s\n", e.what());
    }
  };
  refused("not xml at all <", "robot.urdf: not a valid URDF");
  refused(good.substr(0, good.size() / 2), "robot.urdf: not a valid URDF");
  refused(broken("<link name=\"panda_hand_tcp\"/>", ""), "not a valid URDF");
  refused(without("panda_hand_tcp_joint"), "Two root links found");
  {
    // The TCP link renamed everywhere: a valid tree, but not one the code can use.
    std::string s = good;
    for (size_t at; (at = s.find("\"panda_hand_tcp\"")) != std::string::npos;)
      s.replace(at, std::strlen("\"panda_hand_tcp\""), "\"tool\"");
    refused(s, "robot.urdf: no link 'panda_hand_tcp' (the TCP)");
  }
  // A missing joint leaves its child link a second root: the chain is broken.
  refused(without("panda_joint3"), "not a valid URDF");
  refused(broken("<parent link=\"panda_link3\"/>", "<parent link=\"panda_link33\"/>"),
          "panda_link33");
  refused(broken("<joint name=\"panda_joint4\" type=\"revolute\">",
                 "<joint name=\"panda_joint4\" type=\"fixed\">"),
          "has 6 revolute and 1 prismatic joints; it needs 7 revolute");
  refused(broken("<joint name=\"panda_joint8\" type=\"fixed\">",
                 "<joint name=\"panda_joint8\" type=\"revolute\">\n    <axis xyz=\"0 0 1\"/>\n"
                 "    <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"),
          "has 8 revolute");
  refused(broken("<joint name=\"panda_joint2\" type=\"revolute\">",
                 "<joint name=\"panda_joint2\" type=\"continuous\">"),
          "joint 'panda_joint2' is neither fixed, revolute nor prismatic");
  refused(broken("<joint name=\"panda_joint5\"", "<joint name=\"joint5\""),
          "revolute joint 5 of the chain is 'joint5', expected 'panda_joint5'");
  {
    std::string s = good;
    const size_t j = s.find("<joint name=\"panda_joint6\"");
    const size_t a = s.find("<axis xyz=\"0 0 1\"/>", j);
    s.replace(a, std::strlen("<axis xyz=\"0 0 1\"/>"), "<axis xyz=\"0 1 0\"/>");
    refused(s, "joint 'panda_joint6' must turn about its z axis");
  }
  refused(broken("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 1 0\"/>"),
          "joint 'base_x' must slide along x");
  refused(broken("<limit lower=\"-2.8973\" upper=\"2.8973\"",
                 "<limit lower=\"2.8973\" upper=\"-2.8973\""),
          "joint 'panda_joint1': limits must be finite with lower < upper");
  refused(broken("effort=\"87\" ", ""), "no effort");
  refused(broken("<origin xyz=\"0 0 0.333\"", "<origin xyz=\"0 0 zero\""), "not a valid URDF");
  expectUserError([] { loadRobotUrdf("/nonexistent/robot.urdf"); },
                  "/nonexistent/robot.urdf: cannot read the URDF");
}

}  // namespace
}  // namespace ortamp
