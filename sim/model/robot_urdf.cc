#include "sim/model/robot_urdf.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <Eigen/Geometry>

#include "sim/common/errors.h"
#include "sim/model/robot_names.h"

namespace ortamp {
namespace {

// The shortest decimal that reads back to the same double (so the URDF round-trips exactly).
std::string num(double v) {
  if (v == 0.0) return "0";
  char buf[32];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}
std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}

// URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d rollPitchYaw(const Eigen::Matrix3d& r) {
  return {std::atan2(r(2, 1), r(2, 2)), std::atan2(-r(2, 0), std::hypot(r(2, 1), r(2, 2))),
          std::atan2(r(1, 0), r(0, 0))};
}

const char* typeName(JointType t) {
  switch (t) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kPrismatic:
      return "prismatic";
    case JointType::kFixed:
      break;
  }
  return "fixed";
}

// urdfdom reports its errors through console_bridge; collect them (one line each) for our
// message instead of letting them reach stderr. console_bridge's handler is global: one parse at
// a time.
class CollectErrors : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    std::string line = text;
    for (char& c : line)
      if (c == '\n' || c == '\r') c = ' ';
    // urdfdom follows some messages with advice on how to fix the file: keep the first sentence.
    const size_t advice = line.find(".  ");
    if (advice != std::string::npos) line.resize(advice);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (!errors.empty()) errors += "; ";
    errors += line;
  }
  std::string errors;
};

std::mutex& parseMutex() {
  static std::mutex m;
  return m;
}

bool finite(const urdf::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

class Checker {
 public:
  explicit Checker(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const std::string& what) const { throw UserError(source_ + ": " + what); }
  void require(bool ok, const std::string& what) const {
    if (!ok) fail(what);
  }

 private:
  std::string source_;
};

ChainJoint convertJoint(const urdf::Joint& u, const Checker& check) {
  ChainJoint j;
  j.name = u.name;
  j.parent_link = u.parent_link_name;
  j.child_link = u.child_link_name;
  const std::string what = "joint '" + u.name + "'";
  switch (u.type) {
    case urdf::Joint::FIXED:
      j.type = JointType::kFixed;
      break;
    case urdf::Joint::REVOLUTE:
      j.type = JointType::kRevolute;
      break;
    case urdf::Joint::PRISMATIC:
      j.type = JointType::kPrismatic;
      break;
    default:
      check.fail(what + " is neither fixed, revolute nor prismatic (the chain takes only those)");
  }
  const urdf::Pose& o = u.parent_to_joint_origin_transform;
  const urdf::Rotation& r = o.rotation;
  check.require(finite(o.position) && std::isfinite(r.x) && std::isfinite(r.y) &&
                    std::isfinite(r.z) && std::isfinite(r.w),
                what + ": origin is not finite");
  j.translation = Eigen::Vector3d(o.position.x, o.position.y, o.position.z);
  j.rotation = snapRotation(Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix());
  if (j.type == JointType::kFixed) return j;
  const Eigen::Vector3d axis(u.axis.x, u.axis.y, u.axis.z);
  check.require(finite(u.axis) && axis.norm() > 1e-9, what + ": axis is zero or not finite");
  j.axis = axis.normalized();
  check.require(u.limits != nullptr, what + ": no <limit>");
  j.lower = u.limits->lower;
  j.upper = u.limits->upper;
  j.effort = u.limits->effort;
  j.velocity = u.limits->velocity;
  check.require(std::isfinite(j.lower) && std::isfinite(j.upper) && j.lower < j.upper,
                what + ": limits must be finite with lower < upper (got " + num(j.lower) + ", " +
                    num(j.upper) + ")");
  return j;
}

void checkChain(RobotChain& c, const Checker& check) {
  int revolute = 0, prismatic = 0;
  for (const ChainJoint& j : c.joints) {
    revolute += j.type == JointType::kRevolute;
    prismatic += j.type == JointType::kPrismatic;
  }
  check.require(revolute == 7 && prismatic == 1,
                "the chain from '" + c.root_link + "' to '" + kTcpLink + "' has " +
                    std::to_string(revolute) + " revolute and " + std::to_string(prismatic) +
                    " prismatic joints; it needs 7 revolute (panda_joint1..7) and 1 prismatic (" +
                    kBaseJoint + ")");
  int arm = 0;
  for (size_t i = 0; i < c.joints.size(); ++i) {
    const ChainJoint& j = c.joints[i];
    if (j.type == JointType::kPrismatic) {
      check.require(j.name == kBaseJoint,
                    "the prismatic joint is '" + j.name + "', expected '" + kBaseJoint + "'");
      check.require((j.axis - Eigen::Vector3d::UnitX()).norm() < 1e-12,
                    std::string("joint '") + kBaseJoint + "' must slide along x (axis 1 0 0)");
      check.require(arm == 0, std::string("joint '") + kBaseJoint + "' must come before the arm");
      c.base_joint = static_cast<int>(i);
    } else if (j.type == JointType::kRevolute) {
      check.require(j.name == armJointName(arm), "revolute joint " + std::to_string(arm + 1) +
                                                     " of the chain is '" + j.name +
                                                     "', expected '" + armJointName(arm) + "'");
      check.require(j.parent_link == armLinkName(arm) && j.child_link == armLinkName(arm + 1),
                    "joint '" + j.name + "' must go from '" + armLinkName(arm) + "' to '" +
                        armLinkName(arm + 1) + "' (found '" + j.parent_link + "' to '" +
                        j.child_link + "')");
      check.require((j.axis - Eigen::Vector3d::UnitZ()).norm() < 1e-12,
                    "joint '" + j.name + "' must turn about its z axis (axis 0 0 1)");
      c.arm_joints[arm++] = static_cast<int>(i);
    }
  }
  check.require(c.jointToLink(armLinkName(0)) > c.base_joint,
                std::string("'") + armLinkName(0) + "' must follow joint '" + kBaseJoint + "'");
  const int flange = c.jointToLink(kFlangeLink), hand = c.jointToLink(kHandLink);
  check.require(flange > c.arm_joints[6] && hand > flange,
                std::string("the chain must run from '") + armLinkName(7) + "' through '" +
                    kFlangeLink + "' and '" + kHandLink + "' to '" + kTcpLink + "'");
}

}  // namespace

std::string writeRobotUrdf(const SceneConfig& scene) {
  const RobotChain c = robotChainFromDh(scene.arm, scene.gripper, scene.base);
  std::ostringstream x;
  x << "<?xml version=\"1.0\"?>\n";
  x << "<!-- Panda on a Husky-sized base, generated by ORTAMP-Bench from the scene configuration '"
    << scene.name
    << "' (writeRobotUrdf in sim/model/robot_urdf.cc; regenerate with `ortamp urdf --out "
    << "FILE`, do not edit).\n"
    << "     Kinematics only: the collision geometry is in the scene configuration and the MJCF.\n"
    << "     base_x: the base's rail along world x. panda_joint1..7: Franka's modified DH "
       "(Craig),\n"
    << "     link i-1 -> i = Rx(alpha) Tx(a) Rz(q) Tz(d), written as origin xyz = (a, -d sin "
       "alpha,\n"
    << "     d cos alpha), rpy = (alpha, 0, 0) and axis z. panda_link8 is the flange, panda_hand\n"
    << "     sits on it turned by -45 deg, panda_hand_tcp is the centre between the pads.\n"
    << "     Effort and velocity limits are Franka's datasheet figures (unused by the suite). "
       "-->\n";
  x << "<robot name=\"" << c.robot_name << "\">\n";
  x << "  <link name=\"" << c.root_link << "\"/>\n";
  for (const ChainJoint& j : c.joints) x << "  <link name=\"" << j.child_link << "\"/>\n";
  for (const ChainJoint& j : c.joints) {
    x << "  <joint name=\"" << j.name << "\" type=\"" << typeName(j.type) << "\">\n";
    x << "    <parent link=\"" << j.parent_link << "\"/>\n";
    x << "    <child link=\"" << j.child_link << "\"/>\n";
    x << "    <origin xyz=\"" << vec(j.translation) << "\" rpy=\"" << vec(rollPitchYaw(j.rotation))
      << "\"/>\n";
    if (j.type != JointType::kFixed) {
      x << "    <axis xyz=\"" << vec(j.axis) << "\"/>\n";
      x << "    <limit lower=\"" << num(j.lower) << "\" upper=\"" << num(j.upper) << "\" effort=\""
        << num(j.effort) << "\" velocity=\"" << num(j.velocity) << "\"/>\n";
    }
    x << "  </joint>\n";
  }
  x << "</robot>\n";
  return x.str();
}

RobotChain parseRobotUrdf(const std::string& xml, const std::string& source) {
  const Checker check(source);
  urdf::ModelInterfaceSharedPtr model;
  std::string errors;
  {
    const std::lock_guard<std::mutex> lock(parseMutex());
    CollectErrors collect;
    console_bridge::useOutputHandler(&collect);
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      collect.errors += std::string(collect.errors.empty() ? "" : "; ") + e.what();
      model.reset();
    }
    console_bridge::restorePreviousOutputHandler();
    errors = collect.errors;
  }
  if (!model) check.fail("not a valid URDF: " + (errors.empty() ? "urdfdom refused it" : errors));

  urdf::LinkConstSharedPtr link = model->getLink(kTcpLink);
  check.require(link != nullptr, std::string("no link '") + kTcpLink + "' (the TCP)");
  RobotChain c;
  c.robot_name = model->getName();
  std::vector<ChainJoint> reversed;
  while (link->parent_joint) {
    reversed.push_back(convertJoint(*link->parent_joint, check));
    link = model->getLink(link->parent_joint->parent_link_name);
    check.require(link != nullptr, "joint '" + reversed.back().name + "' has no parent link");
  }
  c.root_link = link->name;
  c.joints.assign(reversed.rbegin(), reversed.rend());
  checkChain(c, check);
  return c;
}

RobotChain loadRobotUrdf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UserError(path + ": cannot read the URDF");
  std::ostringstream text;
  text << in.rdbuf();
  return parseRobotUrdf(text.str(), path);
}

RobotChain robotChain(const SceneConfig& scene) {
  return parseRobotUrdf(writeRobotUrdf(scene),
                        "the URDF generated from scene configuration '" + scene.name + "'");
}

}  // namespace ortamp
