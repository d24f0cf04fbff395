#include "sim/model/scene_builder.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Geometry>

#include "sim/model/robot_urdf.h"

namespace ortamp {
namespace {

// Numbers to 9 significant digits: enough for 1 nm, short enough to read.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}
std::string vec(double a, double b, double c) { return num(a) + " " + num(b) + " " + num(c); }
std::string rgba(const std::array<float, 4>& c) {
  return num(c[0]) + " " + num(c[1]) + " " + num(c[2]) + " " + num(c[3]);
}

// ` quat="w x y z"` of a rotation, or nothing for the identity.
std::string quatAttribute(const Eigen::Matrix3d& r) {
  if (r == Eigen::Matrix3d::Identity()) return "";
  const Eigen::Quaterniond q(r);
  return " quat=\"" + num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z()) + "\"";
}

constexpr const char* kRobotCollision = "contype=\"1\" conaffinity=\"3\"";
constexpr const char* kStaticCollision = "contype=\"2\" conaffinity=\"1\"";
// Objects also meet the shelf and each other, so they rest on the board in a simulation.
constexpr const char* kObjectCollision = "contype=\"2\" conaffinity=\"3\"";

void writeShelf(std::ostream& x, const SceneConfig& s) {
  const ShelfConfig& sh = s.shelf;
  const double t = sh.wall_thickness_m;
  const double x0 = sh.front_x_m, depth = sh.workspace_depth_m, half_w = 0.5 * sh.workspace_width_m;
  const double cx = x0 + 0.5 * depth;
  const double top = sh.board_top_z_m;
  const double upper_bottom = top + sh.clear_height_m;
  const double wall_h = upper_bottom + sh.board_thickness_m;  // walls from the floor to the top
  x << "    <body name=\"shelf\">\n";
  // The cabinet below the board: the base cannot drive under it.
  x << "      <geom name=\"shelf_board\" type=\"box\" " << kStaticCollision
    << " material=\"wood\" pos=\"" << vec(cx, 0, 0.5 * top) << "\" size=\""
    << vec(0.5 * depth, half_w + t, 0.5 * top) << "\"/>\n";
  x << "      <geom name=\"shelf_upper_board\" type=\"box\" group=\"2\" " << kStaticCollision
    << " material=\"wood\" pos=\"" << vec(cx, 0, upper_bottom + 0.5 * sh.board_thickness_m)
    << "\" size=\"" << vec(0.5 * depth, half_w + t, 0.5 * sh.board_thickness_m) << "\"/>\n";
  for (int side = -1; side <= 1; side += 2) {
    x << "      <geom name=\"shelf_wall_" << (side < 0 ? "right" : "left") << "\" type=\"box\" "
      << kStaticCollision << " material=\"wood\" pos=\""
      << vec(cx, side * (half_w + 0.5 * t), 0.5 * wall_h) << "\" size=\""
      << vec(0.5 * depth, 0.5 * t, 0.5 * wall_h) << "\"/>\n";
  }
  x << "      <geom name=\"shelf_back_wall\" type=\"box\" " << kStaticCollision
    << " material=\"wood\" pos=\"" << vec(x0 + depth + 0.5 * t, 0, 0.5 * wall_h) << "\" size=\""
    << vec(0.5 * t, half_w + t, 0.5 * wall_h) << "\"/>\n";
  x << "    </body>\n";
}

// One Panda link: the body at its joint's origin in the chain, its hinge, and a collision capsule.
void openLink(std::ostream& x, const RobotChain& chain, int i, const std::string& capsule_fromto,
              double radius, const std::string& indent) {
  const ChainJoint& j = chain.armJoint(i);
  const Eigen::Quaterniond q(j.rotation);
  x << indent << "<body name=\"" << j.child_link << "\" pos=\""
    << vec(j.translation.x(), j.translation.y(), j.translation.z()) << "\" quat=\"" << num(q.w())
    << " " << num(q.x()) << " " << num(q.y()) << " " << num(q.z()) << "\">\n";
  x << indent << "  <joint name=\"" << j.name << "\" type=\"hinge\" axis=\"0 0 1\" "
    << "limited=\"true\" range=\"" << num(j.lower) << " " << num(j.upper) << "\"/>\n";
  x << indent << "  <geom name=\"" << j.child_link << "_capsule\" type=\"capsule\" "
    << kRobotCollision << " material=\"panda_white\" fromto=\"" << capsule_fromto << "\" size=\""
    << num(radius) << "\"/>\n";
}

// One box geom in hand coordinates, spanning z from z0 to z1.
void box(std::ostream& x, const std::string& in, const std::string& name, double cy, double hx,
         double hy, double z0, double z1) {
  x << in << "<geom name=\"" << name << "\" type=\"box\" " << kRobotCollision
    << " material=\"gripper_dark\" pos=\"" << vec(0, cy, 0.5 * (z0 + z1)) << "\" size=\""
    << vec(hx, hy, 0.5 * (z1 - z0)) << "\"/>\n";
}

// The Robotiq 2F-85 as boxes (figures in scenes/README.md): the rear housing, the linkage, and per
// finger a knuckle and the distal phalanx with its pad. The fingers slide along hand y; each
// finger body's origin is the pad's inner face at zero opening, so the opening is the sum of the
// two slides.
void writeGripper(std::ostream& x, const SceneConfig& s, const std::string& in) {
  const GripperConfig& g = s.gripper;
  const double tcp = g.flange_to_tcp_m;
  // Franka's hand sits on the flange turned by -45 deg about z.
  x << in << "<body name=\"panda_hand\" pos=\"0 0 " << num(s.arm.flange_d_m) << "\" quat=\""
    << num(std::cos(-M_PI / 8)) << " 0 0 " << num(std::sin(-M_PI / 8)) << "\">\n";
  x << in << "  <site name=\"tcp\" pos=\"0 0 " << num(tcp) << "\" size=\"0.005\"/>\n";
  box(x, in + "  ", "gripper_housing", 0, g.housing_half_m[0], g.housing_half_m[1], 0,
      tcp - g.linkage_from_tcp_m[1]);
  box(x, in + "  ", "gripper_linkage", 0, g.linkage_half_m[0], g.linkage_half_m[1],
      tcp - g.linkage_from_tcp_m[1], tcp - g.linkage_from_tcp_m[0]);
  const double knuckle_width = g.knuckle_outer_m - 0.5 * g.stroke_m;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    const std::string name = side == 0 ? "left" : "right";
    x << in << "  <body name=\"panda_" << name << "finger\">\n";
    x << in << "    <joint name=\"panda_finger_joint" << side + 1 << "\" type=\"slide\" axis=\"0 "
      << num(sign) << " 0\" limited=\"true\" range=\"0 " << num(0.5 * g.stroke_m) << "\"/>\n";
    box(x, in + "    ", name + "_finger", sign * g.finger_half_m[1], g.finger_half_m[0],
        g.finger_half_m[1], tcp - g.knuckle_from_tcp_m[1], tcp + g.fingertip_past_tcp_m);
    box(x, in + "    ", name + "_knuckle", sign * 0.5 * knuckle_width, g.finger_half_m[0],
        0.5 * knuckle_width, tcp - g.knuckle_from_tcp_m[1], tcp - g.knuckle_from_tcp_m[0]);
    x << in << "  </body>\n";
  }
  x << in << "</body>\n";
}

void writeRobot(std::ostream& x, const SceneConfig& s) {
  // The arm's bodies, the base's rail and the mount come from the robot's URDF.
  const RobotChain chain = robotChain(s);
  const ChainJoint& rail = chain.baseJoint();
  const BaseConfig& b = s.base;
  const double L = b.size_m[0], W = b.size_m[1], H = b.size_m[2], rw = b.wheel_radius_m;
  const double wheel_half_width = 0.05;
  const double chassis_bottom = 0.8 * rw;
  // The rail's frame (the joints from the root link up to and including base_x's origin).
  const FixedTransform to_rail = composeOrigins(chain, 0, chain.base_joint + 1);
  x << "    <body name=\"base\" pos=\""
    << vec(to_rail.translation.x(), to_rail.translation.y(), to_rail.translation.z()) << "\""
    << quatAttribute(to_rail.rotation) << ">\n";
  x << "      <joint name=\"" << rail.name << "\" type=\"slide\" axis=\""
    << vec(rail.axis.x(), rail.axis.y(), rail.axis.z()) << "\" limited=\"true\" range=\""
    << num(rail.lower) << " " << num(rail.upper) << "\"/>\n";
  x << "      <geom name=\"chassis\" type=\"box\" " << kRobotCollision
    << " material=\"husky_yellow\" pos=\"" << vec(0, 0, 0.5 * (chassis_bottom + H)) << "\" size=\""
    << vec(0.5 * L, 0.5 * W - 2 * wheel_half_width, 0.5 * (H - chassis_bottom)) << "\"/>\n";
  // Wheels 1 mm above the floor (the floor is visual only: the base rides on it).
  for (int i = 0; i < 4; ++i) {
    const double wx = (i < 2 ? 1 : -1) * (0.5 * L - rw),
                 wy = (i % 2 ? 1 : -1) * (0.5 * W - wheel_half_width);
    x << "      <geom type=\"cylinder\" " << kRobotCollision << " material=\"rubber\" pos=\""
      << vec(wx, wy, rw + 0.001) << "\" quat=\"" << num(std::cos(M_PI / 4)) << " "
      << num(std::sin(M_PI / 4)) << " 0 0\" size=\"" << num(rw) << " " << num(wheel_half_width)
      << "\"/>\n";
  }
  const FixedTransform mount =
      composeOrigins(chain, chain.base_joint + 1, chain.jointToLink(armLinkName(0)) + 1);
  const double r = s.arm.link_radius_m;
  x << "      <body name=\"" << armLinkName(0) << "\" pos=\""
    << vec(mount.translation.x(), mount.translation.y(), mount.translation.z()) << "\""
    << quatAttribute(mount.rotation) << ">\n";
  x << "        <geom name=\"panda_link0_cylinder\" type=\"cylinder\" " << kRobotCollision
    << " material=\"panda_white\" pos=\"0 0 0.07\" size=\"" << num(r + 0.005) << " 0.07\"/>\n";
  // Capsules that follow the links toward the next joints' origins (Panda's link lengths: joint 3
  // at (0, -d3, 0) in link 2, joint 5 at (a5, d5, 0) in link 4, joint 7 at (a7, 0, 0) in link 6),
  // kept short of the next joint so neighbours do not overlap.
  const Eigen::Vector3d t3 = chain.armJoint(2).translation, t5 = chain.armJoint(4).translation,
                        t7 = chain.armJoint(6).translation;
  std::string in = "        ";
  openLink(x, chain, 0, vec(0, 0, -0.19) + " " + vec(0, 0, 0), r, in);
  in += "  ";
  openLink(x, chain, 1, vec(0, 0, 0) + " " + vec(0.62 * t3.x(), 0.62 * t3.y(), 0.62 * t3.z()), r,
           in);
  in += "  ";
  openLink(x, chain, 2, vec(0, 0, -0.12) + " " + vec(0, 0, 0), r, in);
  in += "  ";
  openLink(x, chain, 3, vec(0, 0, 0) + " " + vec(t5.x(), 0.26 * t5.y(), 0), r, in);
  in += "  ";
  openLink(x, chain, 4, vec(0, 0, -0.68 * t5.y()) + " " + vec(0, 0, -0.05), 0.9 * r, in);
  in += "  ";
  openLink(x, chain, 5, vec(0, 0, 0) + " " + vec(t7.x(), t7.y(), t7.z()), 0.9 * r, in);
  in += "  ";
  openLink(x, chain, 6, vec(0, 0, -0.04) + " " + vec(0, 0, 0.06), 0.8 * r, in);
  writeGripper(x, s, in + "  ");
  for (int i = 6; i >= 0; --i) {
    x << in << "</body>\n";
    in.resize(in.size() - 2);
  }
  x << "      </body>\n";
  x << "    </body>\n";
}

}  // namespace

std::string buildSceneXml(const SceneConfig& s, const Instance& instance) {
  std::ostringstream x;
  x << "<mujoco model=\"ortamp_" << s.name << "_n" << instance.numObjects() << "\">\n";
  x << "  <!-- Generated by ORTAMP-Bench from the scene configuration '" << s.name
    << "'. Object 0 is the target. -->\n";
  x << "  <compiler angle=\"radian\" inertiafromgeom=\"true\"/>\n";
  x << "  <option timestep=\"0.002\"/>\n";
  x << "  <size nuserdata=\"1\" nconmax=\"400\" njmax=\"800\"/>\n";
  x << "  <visual>\n    <global offwidth=\"" << s.render.offscreen_width_px << "\" offheight=\""
    << s.render.offscreen_height_px << "\"/>\n    <quality shadowsize=\"2048\" offsamples=\"0\"/>\n"
    << "    <headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.5 0.5 0.5\"/>\n  </visual>\n";
  x << "  <default>\n    <geom margin=\"0\" density=\"500\"/>\n  </default>\n";
  x << "  <asset>\n"
    << "    <texture name=\"grid\" type=\"2d\" builtin=\"checker\" rgb1=\"0.82 0.82 0.8\" "
       "rgb2=\"0.7 0.7 0.68\" width=\"256\" height=\"256\"/>\n"
    << "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" rgb1=\"0.75 0.82 0.9\" "
       "rgb2=\"0.35 0.4 0.5\" width=\"256\" height=\"256\"/>\n"
    << "    <material name=\"floor\" texture=\"grid\" texrepeat=\"8 8\" reflectance=\"0.05\"/>\n"
    << "    <material name=\"wood\" rgba=\"0.76 0.6 0.42 1\"/>\n"
    << "    <material name=\"husky_yellow\" rgba=\"0.95 0.75 0.1 1\"/>\n"
    << "    <material name=\"rubber\" rgba=\"0.12 0.12 0.12 1\"/>\n"
    << "    <material name=\"panda_white\" rgba=\"0.93 0.93 0.93 1\"/>\n"
    << "    <material name=\"gripper_dark\" rgba=\"0.25 0.25 0.28 1\"/>\n"
    << "  </asset>\n";
  x << "  <worldbody>\n";
  x << "    <light name=\"sun\" pos=\"0 -1 3\" dir=\"0.2 0.3 -1\" directional=\"true\" "
       "castshadow=\"true\" diffuse=\"0.6 0.6 0.6\"/>\n";
  x << "    <geom name=\"floor\" type=\"plane\" size=\"4 4 0.1\" material=\"floor\" contype=\"0\" "
       "conaffinity=\"0\"/>\n";
  writeShelf(x, s);
  writeRobot(x, s);
  const double z = s.shelf.board_top_z_m + 0.5 * s.object.height_m;
  for (int i = 0; i < instance.numObjects(); ++i) {
    const ObjectXY& p = instance.objects[i];
    x << "    <body name=\"" << objectBodyName(i) << "\" pos=\"" << vec(p.x_m, p.y_m, z)
      << "\">\n      <freejoint name=\"" << objectBodyName(i) << "_free\"/>\n      <geom name=\""
      << objectBodyName(i) << "\" type=\"cylinder\" " << kObjectCollision << " rgba=\""
      << rgba(i == 0 ? s.object.target_rgba : s.object.obstacle_rgba) << "\" size=\""
      << num(s.object.radius_m) << " " << num(0.5 * s.object.height_m) << "\"/>\n    </body>\n";
  }
  x << "  </worldbody>\n";
  // Links two apart meet inside the joint housing of the link between them; the real housings
  // keep them apart, our capsules would report it as contact.
  x << "  <contact>\n";
  for (int i = 0; i + 2 <= 7; ++i)
    x << "    <exclude body1=\"" << armLinkName(i) << "\" body2=\"" << armLinkName(i + 2)
      << "\"/>\n";
  x << "  </contact>\n";
  // The state a viewer or simulator opens with: base at its nominal pose, the arm at home, the
  // gripper at its pre-grasp opening, the objects resting on the board. qpos follows the bodies:
  // base_x, panda_joint1..7, the two fingers, then one free joint (x y z, quaternion) per object.
  x << "  <keyframe>\n    <key name=\"home\" qpos=\"" << num(s.base.x_nominal_m);
  for (double q : s.arm.q_home_rad) x << " " << num(q);
  x << " " << num(0.5 * s.gripper.pregrasp_opening_m) << " "
    << num(0.5 * s.gripper.pregrasp_opening_m);
  for (const ObjectXY& p : instance.objects) x << "  " << vec(p.x_m, p.y_m, z) << " 1 0 0 0";
  x << "\"/>\n  </keyframe>\n";
  x << "</mujoco>\n";
  return x.str();
}

}  // namespace ortamp
