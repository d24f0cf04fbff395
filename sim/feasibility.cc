#include "sim/feasibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

Waypoint waypoint(double base_x, const ArmQ& q) {
  Waypoint w;
  w[0] = base_x;
  for (int i = 0; i < 7; ++i) w[i + 1] = q[i];
  return w;
}

IkOptions lineIkOptions() {
  IkOptions o;
  o.max_restarts = 0;  // along the line the warm start must hold, else it is a branch jump
  return o;
}

}  // namespace

struct FeasibilityChecker::Approach {
  double yaw = 0;
  std::vector<ArmQ> line;  // [0] at the grasp pose, back to [n] at the pre-grasp
};

FeasibilityChecker::FeasibilityChecker(const World& world)
    : world_(world),
      kin_(world.scene().arm, world.scene().gripper),
      ik_(world.scene().arm, world.scene().gripper),
      line_ik_(world.scene().arm, world.scene().gripper, lineIkOptions()),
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

Verdict FeasibilityChecker::baseMove(const std::vector<ObjectXY>& objects, int held,
                                     double from_x_m, double to_x_m) {
  Verdict v;
  const SceneConfig& s = world_.scene();
  if (to_x_m < s.base.x_min_m) {
    v.cause = fmt("base x %.3f m is behind the rail end %.3f m", to_x_m, s.base.x_min_m);
    return v;
  }
  if (to_x_m > s.base.x_max_m) {
    v.cause = fmt("base x %.3f m would bring the chassis within %.3f m of the shelf", to_x_m,
                  s.base.shelf_gap_min_m);
    return v;
  }
  mjData* d = data_.get();
  world_.setObjects(d, objects);
  world_.setHeldObject(d, held);
  world_.setGripperOpening(d, s.gripper.stroke_m);
  Segment seg;
  seg.phase = "base_move";
  seg.held = held;
  const double spacing = s.env.waypoint_spacing_m;
  const int pieces =
      std::max(1, static_cast<int>(std::ceil(std::abs(to_x_m - from_x_m) / spacing)));
  for (int k = 0; k <= pieces; ++k) {
    const double x = from_x_m + (to_x_m - from_x_m) * k / pieces;
    std::string why;
    ++v.collision_checks;
    if (!planner_.isFree(d, x, s.arm.q_home_rad, &why)) {
      v.cause = "base move: " + why + fmt(" at x %.3f m", x);
      return v;
    }
    seg.waypoints.push_back(waypoint(x, s.arm.q_home_rad));
  }
  v.segments.push_back(std::move(seg));
  v.ok = true;
  return v;
}

bool FeasibilityChecker::solveApproach(const ObjectXY& at, double yaw, double base_x_m,
                                       Approach* out, std::string* cause, Verdict* v) {
  const SceneConfig& s = world_.scene();
  const EnvConfig& e = s.env;
  const Eigen::Vector3d u(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d grasp(at.x_m, at.y_m, s.shelf.board_top_z_m + s.object.grasp_height_m);
  // Back off along the approach until the finger tips are clear of the shelf front.
  const double tip = s.gripper.finger_half_m[2];
  const double back =
      (grasp.x() + tip * u.x() - (s.shelf.front_x_m - e.pregrasp_clearance_m)) / u.x();
  const int n = std::max(1, static_cast<int>(std::ceil(back / e.line_step_m)));
  const size_t yaw_index = std::find(yaws_.begin(), yaws_.end(), yaw) - yaws_.begin();
  mjData* d = data_.get();
  out->yaw = yaw;
  out->line.clear();
  GraspPose target{grasp, yaw};
  ++v->ik_solves;
  IkResult r = ik_.solve(target, base_x_m, seeds_->seed(yaw_index, base_x_m, at.x_m, at.y_m));
  if (!r.success) {
    *cause = fmt("no IK for the grasp at yaw %.0f deg (residual %.1f mm)", yaw * 180 / M_PI,
                 r.position_error_m * 1000);
    return false;
  }
  std::string why;
  ++v->collision_checks;
  if (!planner_.isFree(d, base_x_m, r.q_rad, &why)) {
    *cause = fmt("grasp pose at yaw %.0f deg in ", yaw * 180 / M_PI) + why;
    return false;
  }
  out->line.push_back(r.q_rad);
  for (int k = 1; k <= n; ++k) {
    target.tcp_world_m = grasp - (back * k / n) * u;
    ++v->ik_solves;
    const IkResult rk = line_ik_.solve(target, base_x_m, out->line.back());
    if (!rk.success) {
      *cause = fmt("no IK on the approach line %.0f mm from the grasp at yaw %.0f deg",
                   1000 * back * k / n, yaw * 180 / M_PI);
      return false;
    }
    double jump = 0;
    for (int i = 0; i < 7; ++i) jump = std::max(jump, std::abs(rk.q_rad[i] - out->line.back()[i]));
    if (jump > e.max_joint_step_rad) {
      *cause = fmt("IK branch jump of %.2f rad on the approach line at yaw %.0f deg", jump,
                   yaw * 180 / M_PI);
      return false;
    }
    // Between two line samples the joints move a little; keep the waypoints dense.
    std::vector<ArmQ> piece;
    if (!planner_.checkLine(d, base_x_m, out->line.back(), rk.q_rad, &piece, &why,
                            &v->collision_checks)) {
      *cause = fmt("approach line at yaw %.0f deg, %.0f mm out: ", yaw * 180 / M_PI,
                   1000 * back * k / n) +
               why;
      return false;
    }
    out->line.insert(out->line.end(), piece.begin(), piece.end());
  }
  return true;
}

Verdict FeasibilityChecker::handOver(const std::vector<ObjectXY>& objects, int object,
                                     const ObjectXY& at, double base_x_m, uint64_t seed,
                                     bool picking) {
  const SceneConfig& s = world_.scene();
  mjData* d = data_.get();
  // While reaching in: picking -> nothing held, the object on the board; placing -> held.
  // The board on the way out: unchanged when picking, the object at its new spot when placing.
  std::vector<ObjectXY> after = objects;
  after[object] = at;
  const int held_in = picking ? -1 : object, held_out = picking ? object : -1;
  const std::vector<ObjectXY>& board_in = objects;
  const std::vector<ObjectXY>& board_out = after;
  const std::string sub = picking ? "ii" : "iv";

  Verdict v;
  std::string first_cause;
  for (double yaw : yaws_) {
    world_.setObjects(d, board_in);
    world_.setHeldObject(d, held_in);
    world_.setGripperOpening(d, s.gripper.stroke_m);
    Approach a;
    std::string cause;
    if (!solveApproach(at, yaw, base_x_m, &a, &cause, &v)) {
      if (first_cause.empty()) first_cause = cause;
      continue;
    }
    const ArmQ& pre = a.line.back();
    // Out: the same joint line backwards, now with the object in the hand (picking) or left on
    // the board at its new spot (placing).
    world_.setObjects(d, board_out);
    world_.setHeldObject(d, held_out);
    bool out_ok = true;
    for (const ArmQ& q : a.line) {
      ++v.collision_checks;
      if (!planner_.isFree(d, base_x_m, q, &cause)) {
        if (first_cause.empty())
          first_cause = fmt("retreat at yaw %.0f deg in ", yaw * 180 / M_PI) + cause;
        out_ok = false;
        break;
      }
    }
    if (!out_ok) continue;
    // The way in is planned last of the cheap checks; it runs with the board as it was.
    world_.setObjects(d, board_in);
    world_.setHeldObject(d, held_in);
    const ArmPath in = planner_.plan(d, base_x_m, s.arm.q_home_rad, pre, mix(seed, 1));
    v.collision_checks += in.collision_checks;
    if (!in.ok) {
      if (first_cause.empty())
        first_cause = fmt("home to pre-grasp at yaw %.0f deg: ", yaw * 180 / M_PI) + in.cause;
      continue;
    }
    world_.setObjects(d, board_out);
    world_.setHeldObject(d, held_out);
    const ArmPath home = planner_.plan(d, base_x_m, pre, s.arm.q_home_rad, mix(seed, 2));
    v.collision_checks += home.collision_checks;
    if (!home.ok) {
      if (first_cause.empty())
        first_cause = fmt("pre-grasp to home at yaw %.0f deg: ", yaw * 180 / M_PI) + home.cause;
      continue;
    }
    const auto add = [&](const char* phase, int held, const std::vector<ArmQ>& qs, bool reverse) {
      Segment seg;
      seg.sub_action = sub;
      seg.phase = phase;
      seg.object = object;
      seg.held = held;
      for (size_t k = 0; k < qs.size(); ++k)
        seg.waypoints.push_back(waypoint(base_x_m, qs[reverse ? qs.size() - 1 - k : k]));
      v.segments.push_back(std::move(seg));
    };
    add("to_pregrasp", held_in, in.q, false);
    add("approach", held_in, a.line, true);
    add("retreat", held_out, a.line, false);
    add("to_home", held_out, home.q, false);
    v.ok = true;
    v.cause.clear();
    return v;
  }
  v.cause = first_cause.empty() ? "no approach yaw configured" : first_cause;
  return v;
}

Verdict FeasibilityChecker::grasp(const std::vector<ObjectXY>& objects, int object, double base_x_m,
                                  uint64_t seed) {
  return handOver(objects, object, objects.at(object), base_x_m, seed, true);
}

Verdict FeasibilityChecker::place(const std::vector<ObjectXY>& objects, int object,
                                  const ObjectXY& spot, double base_x_m, uint64_t seed) {
  Verdict v;
  if (!spotIsFree(objects, object, spot, &v.cause)) return v;
  return handOver(objects, object, spot, base_x_m, seed, false);
}

}  // namespace ortamp
