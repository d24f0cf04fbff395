#include "sim/task/feasibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/model/robot_urdf.h"

namespace ortamp {
namespace {

std::string fmt(const char* f, double a, double b = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

uint64_t mix(uint64_t a, uint64_t b) {
  uint64_t x = a ^ (b + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2));
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  return x ^ (x >> 31);
}

double deg(double rad) { return rad * 180 / M_PI; }

// A grasp pose must be tight: the held object rides at the TCP, so an IK error there would
// press it into the board (0.2 mm and 3 mrad keep the object's rim within 0.3 mm of the board,
// inside the collision tolerance).
IkOptions graspIkOptions() {
  IkOptions o;
  o.position_tolerance_m = 2e-4;
  o.angle_tolerance_rad = 3e-3;
  return o;
}

IkOptions lineIkOptions() {
  IkOptions o = graspIkOptions();
  o.max_restarts = 0;  // along the line the warm start must hold, else it is a branch jump
  return o;
}

double maxJointStep(const ArmQ& a, const ArmQ& b) {
  double jump = 0;
  for (int i = 0; i < 7; ++i) jump = std::max(jump, std::abs(a[i] - b[i]));
  return jump;
}

}  // namespace

// One yaw's approach line: IK configurations every line_step_m from the grasp pose ([0]) back
// to the pre-grasp outside the shelf ([n]), at the grasp height (empty hand) or lifted (held).
struct FeasibilityChecker::Line {
  std::vector<RobotConfig> points;
};

// The kinematics come from the robot's URDF (written from the scene and parsed by urdfdom), the
// same chain the MJCF's arm is built from.
FeasibilityChecker::FeasibilityChecker(const World& world)
    : world_(world),
      kin_(robotChain(world.scene())),
      ik_(robotChain(world.scene()), graspIkOptions()),
      line_ik_(robotChain(world.scene()), lineIkOptions()),
      planner_(world, kin_),
      data_(world.makeData()) {
  yaws_ = world.scene().corridor.yaws();
  std::stable_sort(yaws_.begin(), yaws_.end(),
                   [](double a, double b) { return std::abs(a) < std::abs(b) - 1e-12; });
  seeds_ = GraspSeedTable::forScene(world.scene(), yaws_);
}

bool FeasibilityChecker::spotIsFree(const std::vector<ObjectXY>& objects, int object,
                                    const ObjectXY& spot, std::string* cause) const {
  const SceneConfig& s = world_.scene();
  const double r = s.object.radius_m, gap = s.object.clearance_m;
  if (spot.x_m - r < s.workspaceXMin() || spot.x_m + r > s.workspaceXMax() ||
      spot.y_m - r < s.workspaceYMin() || spot.y_m + r > s.workspaceYMax()) {
    if (cause) *cause = "spot outside the workspace";
    return false;
  }
  for (int j = 0; j < static_cast<int>(objects.size()); ++j) {
    if (j == object) continue;
    if (std::hypot(spot.x_m - objects[j].x_m, spot.y_m - objects[j].y_m) < 2 * r + gap) {
      if (cause) *cause = "spot overlaps object " + std::to_string(j);
      return false;
    }
  }
  return true;
}

void FeasibilityChecker::setHand(int held) {
  const SceneConfig& s = world_.scene();
  world_.setHeldObject(data_.get(), held);
  world_.setGripperOpening(data_.get(),
                           held >= 0 ? 2 * s.object.radius_m : s.gripper.pregrasp_opening_m);
}

bool FeasibilityChecker::checkPolyline(const std::vector<RobotConfig>& points,
                                       std::vector<RobotConfig>* path, std::string* cause,
                                       Verdict* v) {
  *path = {points.front()};
  return planner_.checkPath(data_.get(), points, path, cause, &v->collision_checks);
}

ArmPath FeasibilityChecker::planMotion(const RobotConfig& from, const RobotConfig& to,
                                       uint64_t seed, Verdict* v) {
  ArmPath path = planner_.plan(data_.get(), from, to, seed);
  v->collision_checks += path.collision_checks;
  return path;
}

Verdict FeasibilityChecker::baseMove(const std::vector<ObjectXY>& objects, int held,
                                     const BasePose& from, const BasePose& to) {
  Verdict v;
  const SceneConfig& s = world_.scene();
  if (to.x_m < s.base.x_min_m) {
    v.cause = fmt("base x %.3f m is behind the rail end %.3f m", to.x_m, s.base.x_min_m);
    return v;
  }
  if (to.x_m > s.base.x_max_m) {
    v.cause = fmt("base x %.3f m would bring the chassis within %.3f m of the shelf", to.x_m,
                  s.base.shelf_gap_min_m);
    return v;
  }
  world_.setObjects(data_.get(), objects);
  setHand(held);
  Segment seg;
  seg.phase = "base_move";
  seg.held = held;
  std::string why;
  if (!checkPolyline(
          {RobotConfig::at(from, s.arm.q_home_rad), RobotConfig::at(to, s.arm.q_home_rad)},
          &seg.path, &why, &v)) {
    v.cause = "base move: " + why;
    return v;
  }
  v.segments.push_back(std::move(seg));
  v.ok = true;
  return v;
}

bool FeasibilityChecker::solveLine(const ObjectXY& at, double yaw, const BasePose& base,
                                   double lift_m, const Line* warm, Line* out, std::string* cause,
                                   Verdict* v) {
  const SceneConfig& s = world_.scene();
  const EnvConfig& e = s.env;
  const Eigen::Vector3d u(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d grasp(at.x_m, at.y_m,
                              s.shelf.board_top_z_m + s.object.grasp_height_m + lift_m);
  // Back off along the approach until the finger tips are clear of the shelf front.
  const double tip = s.gripper.fingertip_past_tcp_m;
  const double back =
      (grasp.x() + tip * u.x() - (s.shelf.front_x_m - e.pregrasp_clearance_m)) / u.x();
  const int n = std::max(1, static_cast<int>(std::ceil(back / e.line_step_m)));
  const char* what = lift_m > 0 ? "lifted" : "grasp";
  out->points.clear();
  GraspPose target{grasp, yaw};
  ++v->ik_solves;
  IkResult r;
  if (warm) {
    r = line_ik_.solve(target, base, warm->points[0].arm_q_rad);
  } else {
    const size_t yaw_index = std::find(yaws_.begin(), yaws_.end(), yaw) - yaws_.begin();
    r = ik_.solve(target, base, seeds_->seed(yaw_index, base, at.x_m, at.y_m));
  }
  if (!r.success) {
    *cause = std::string("no IK for the ") + what +
             fmt(" pose at yaw %.0f deg (residual %.1f mm)", deg(yaw), r.position_error_m * 1000);
    return false;
  }
  if (warm && maxJointStep(r.q_rad, warm->points[0].arm_q_rad) > e.max_joint_step_rad) {
    *cause = fmt("IK branch jump between the grasp and the lifted pose at yaw %.0f deg", deg(yaw));
    return false;
  }
  out->points.push_back(RobotConfig::at(base, r.q_rad));
  for (int k = 1; k <= n; ++k) {
    target.tcp_world_m = grasp - (back * k / n) * u;
    ++v->ik_solves;
    const ArmQ& prev = out->points.back().arm_q_rad;
    const IkResult rk = line_ik_.solve(target, base, warm ? warm->points[k].arm_q_rad : prev);
    if (!rk.success) {
      *cause = std::string("no IK on the ") + what +
               fmt(" approach line %.0f mm from the grasp at yaw %.0f deg", 1000 * back * k / n,
                   deg(yaw));
      return false;
    }
    const double jump = maxJointStep(rk.q_rad, prev);
    if (jump > e.max_joint_step_rad) {
      *cause =
          fmt("IK branch jump of %.2f rad on the approach line at yaw %.0f deg", jump, deg(yaw));
      return false;
    }
    out->points.push_back(RobotConfig::at(base, rk.q_rad));
  }
  return true;
}

Verdict FeasibilityChecker::handOver(const std::vector<ObjectXY>& objects, int object,
                                     const ObjectXY& at, const BasePose& base, uint64_t seed,
                                     bool picking) {
  const SceneConfig& s = world_.scene();
  mjData* d = data_.get();
  // The board with the object at `at`: where it stands before a pick, its new spot after a
  // place. The empty hand works at the grasp height, the loaded one `lift_m` higher: picking
  // goes in empty, closes, lifts and leaves loaded; placing goes in loaded, lowers, opens and
  // leaves empty.
  std::vector<ObjectXY> board = objects;
  board[object] = at;
  world_.setObjects(d, board);
  const RobotConfig home = RobotConfig::at(base, s.arm.q_home_rad);

  Verdict v;
  std::string first_cause;
  const auto fail = [&](const std::string& c) {
    if (first_cause.empty()) first_cause = c;
  };
  for (double yaw : yaws_) {
    const std::string at_yaw = fmt(" at yaw %.0f deg: ", deg(yaw));
    Line empty, loaded;
    std::string cause;
    if (!solveLine(at, yaw, base, 0.0, nullptr, &empty, &cause, &v)) {
      fail(cause);
      continue;
    }
    // Empty hand along the line (the checks run from the grasp pose outwards).
    setHand(-1);
    std::vector<RobotConfig> empty_path;
    if (!checkPolyline(empty.points, &empty_path, &cause, &v)) {
      fail("empty-handed approach line" + at_yaw + cause);
      continue;
    }
    if (!solveLine(at, yaw, base, s.object.lift_m, &empty, &loaded, &cause, &v)) {
      fail(cause);
      continue;
    }
    setHand(object);
    std::vector<RobotConfig> lift_path;
    if (!checkPolyline({empty.points[0], loaded.points[0]}, &lift_path, &cause, &v)) {
      fail((picking ? "lift" : "lowering") + at_yaw + cause);
      continue;
    }
    std::vector<RobotConfig> loaded_path;
    if (!checkPolyline(loaded.points, &loaded_path, &cause, &v)) {
      fail("approach line holding the object" + at_yaw + cause);
      continue;
    }
    // The way in, then the way out: planned last, they are the dearest checks.
    const int held_in = picking ? -1 : object, held_out = picking ? object : -1;
    const RobotConfig& pre_in = (picking ? empty : loaded).points.back();
    const RobotConfig& pre_out = (picking ? loaded : empty).points.back();
    setHand(held_in);
    const ArmPath in = planMotion(home, pre_in, mix(seed, 1), &v);
    if (!in.ok) {
      fail("home to pre-grasp" + at_yaw + in.cause);
      continue;
    }
    setHand(held_out);
    const ArmPath out = planMotion(pre_out, home, mix(seed, 2), &v);
    if (!out.ok) {
      fail("pre-grasp to home" + at_yaw + out.cause);
      continue;
    }
    const auto add = [&](const char* phase, int held, std::vector<RobotConfig> path, bool reverse,
                         const char* event) {
      Segment seg;
      seg.phase = phase;
      seg.object = object;
      seg.held = held;
      seg.event = event;
      if (reverse) std::reverse(path.begin(), path.end());
      seg.path = std::move(path);
      v.segments.push_back(std::move(seg));
    };
    std::vector<RobotConfig>& line_in = picking ? empty_path : loaded_path;
    std::vector<RobotConfig>& line_out = picking ? loaded_path : empty_path;
    add("to_pregrasp", held_in, in.path, false, "");
    add("approach", held_in, std::move(line_in), true, picking ? "grasp" : "");
    if (picking) {
      add("lift", object, std::move(lift_path), false, "");
    } else {
      add("lower", object, std::move(lift_path), true, "release");
    }
    add("retreat", held_out, std::move(line_out), false, "");
    add("to_home", held_out, out.path, false, "");
    v.ok = true;
    v.cause.clear();
    return v;
  }
  v.cause = first_cause.empty() ? "no approach yaw configured" : first_cause;
  return v;
}

Verdict FeasibilityChecker::grasp(const std::vector<ObjectXY>& objects, int object,
                                  const BasePose& base, uint64_t seed) {
  return handOver(objects, object, objects.at(object), base, seed, true);
}

Verdict FeasibilityChecker::place(const std::vector<ObjectXY>& objects, int object,
                                  const ObjectXY& spot, const BasePose& base, uint64_t seed) {
  Verdict v;
  if (!spotIsFree(objects, object, spot, &v.cause)) return v;
  return handOver(objects, object, spot, base, seed, false);
}

}  // namespace ortamp
