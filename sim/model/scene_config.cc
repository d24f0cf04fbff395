#include "sim/model/scene_config.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

#include "sim/common/errors.h"
#include "sim/common/json_io.h"

#ifndef ORTAMP_SCENES_DIR
#define ORTAMP_SCENES_DIR "scenes"
#endif

namespace ortamp {
namespace {

using nlohmann::json;

// Reads one section, rejecting unknown keys so a typo in a config is an error, not a default.
class Section {
 public:
  Section(const json& root, const std::string& name, const std::string& file)
      : context_(file + ": section '" + name + "'") {
    if (!root.contains(name) || !root.at(name).is_object())
      throw UserError(file + ": missing section '" + name + "'");
    j_ = root.at(name);
  }
  ~Section() = default;

  double positive(const std::string& key) {
    const double v = number(key);
    if (!(v > 0)) throw UserError(context_ + ": '" + key + "' must be > 0");
    return v;
  }
  double number(const std::string& key) {
    seen_.insert(key);
    const double v = requireNumber(j_, key, context_);
    if (!std::isfinite(v)) throw UserError(context_ + ": '" + key + "' must be finite");
    return v;
  }
  int integer(const std::string& key) {
    seen_.insert(key);
    return requireInt(j_, key, context_);
  }
  template <size_t N, typename T = double>
  std::array<T, N> array(const std::string& key) {
    seen_.insert(key);
    if (!j_.contains(key)) throw UserError(context_ + ": missing key '" + key + "'");
    const json& a = j_.at(key);
    if (!a.is_array() || a.size() != N)
      throw UserError(context_ + ": '" + key + "' must be an array of " + std::to_string(N) +
                      " numbers");
    std::array<T, N> out{};
    for (size_t i = 0; i < N; ++i) {
      if (!a[i].is_number() || !std::isfinite(a[i].get<double>()))
        throw UserError(context_ + ": '" + key + "' must hold finite numbers");
      out[i] = a[i].get<T>();
    }
    return out;
  }
  void finish() const {
    for (const auto& item : j_.items())
      if (!seen_.count(item.key()))
        throw UserError(context_ + ": unknown key '" + item.key() + "'");
  }
  const std::string& context() const { return context_; }

 private:
  std::string context_;
  json j_;
  std::set<std::string> seen_;
};

constexpr double kDegToRad = M_PI / 180.0;

// The documented range of every key: a value outside is refused with the key's name, so a scene
// that parses but makes no sense (a tolerance of 1e308 m: nothing ever collides; a workspace of
// 1e308 m: an allocation of max_size()) never reaches the world. Lengths are positive and below a
// few metres, tolerances at most millimetres, joint limits within +-2 pi (ordered, home inside:
// checked above), colours in [0, 1], counts at least 1. A test mutates every key of the default
// scene to out-of-range, wrong-type and missing values and expects each one refused.
class RangeCheck {
 public:
  RangeCheck(const json& root, const std::string& path) : root_(root), path_(path) {}
  // Every element of key (a number or an array of numbers) within [lo, hi], in `unit`.
  // What is missing or of the wrong type was refused by the sections already; skipped here.
  void operator()(const char* section, const char* key, double lo, double hi, const char* unit,
                  bool lo_open = false) const {
    if (!root_.contains(section) || !root_.at(section).is_object() ||
        !root_.at(section).contains(key))
      return;
    const json& v = root_.at(section).at(key);
    if (v.is_number()) return one(section, key, "", v.get<double>(), lo, hi, unit, lo_open);
    if (!v.is_array()) return;
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i].is_number())
        one(section, key, "[" + std::to_string(i) + "]", v[i].get<double>(), lo, hi, unit, lo_open);
  }

 private:
  void one(const char* section, const char* key, const std::string& at, double v, double lo,
           double hi, const char* unit, bool lo_open) const {
    if ((lo_open ? v > lo : v >= lo) && v <= hi) return;
    char buf[160];
    std::snprintf(buf, sizeof buf, " = %g is outside %s%g, %g] %s", v, lo_open ? "(" : "[", lo, hi,
                  unit);
    throw UserError(path_ + ": section '" + section + "': '" + key + "'" + at + buf);
  }
  const json& root_;
  std::string path_;
};

void checkRanges(const json& root, const std::string& path) {
  if (root.contains("name") && !root.at("name").is_string())
    throw UserError(path + ": 'name' must be a string");
  const RangeCheck range(root, path);
  const double two_pi = 2 * M_PI;
  range("arm", "dh_a_m", -1, 1, "m");
  range("arm", "dh_d_m", -1, 1, "m");
  range("arm", "dh_alpha_rad", -M_PI, M_PI, "rad");
  range("arm", "flange_d_m", 0, 0.5, "m");
  range("arm", "q_min_rad", -two_pi, two_pi, "rad");
  range("arm", "q_max_rad", -two_pi, two_pi, "rad");
  range("arm", "q_home_rad", -two_pi, two_pi, "rad");
  range("arm", "mount_in_base_m", -2, 2, "m");
  range("arm", "link_radius_m", 0, 0.3, "m", true);
  range("gripper", "stroke_m", 0, 0.3, "m", true);
  range("gripper", "pregrasp_opening_m", 0, 0.3, "m", true);
  range("gripper", "flange_to_tcp_m", 0, 0.5, "m", true);
  range("gripper", "housing_half_m", 0, 0.3, "m", true);
  range("gripper", "linkage_from_tcp_m", 0, 0.5, "m");
  range("gripper", "linkage_half_m", 0, 0.3, "m", true);
  range("gripper", "knuckle_from_tcp_m", 0, 0.5, "m");
  range("gripper", "knuckle_outer_m", 0, 0.3, "m", true);
  range("gripper", "finger_half_m", 0, 0.1, "m", true);
  range("gripper", "fingertip_past_tcp_m", 0, 0.1, "m", true);
  range("base", "size_m", 0, 3, "m", true);
  range("base", "wheel_radius_m", 0, 0.5, "m", true);
  range("base", "x_min_m", -5, 5, "m");
  range("base", "x_max_m", -5, 5, "m");
  range("base", "x_nominal_m", -5, 5, "m");
  range("base", "shelf_gap_min_m", 0, 1, "m");
  range("shelf", "front_x_m", 0, 5, "m", true);
  range("shelf", "workspace_width_m", 0, 3, "m", true);
  range("shelf", "workspace_depth_m", 0, 3, "m", true);
  range("shelf", "board_top_z_m", 0, 2, "m", true);
  range("shelf", "board_thickness_m", 0, 0.2, "m", true);
  range("shelf", "clear_height_m", 0, 2, "m", true);
  range("shelf", "wall_thickness_m", 0, 0.2, "m", true);
  range("object", "radius_m", 0.005, 0.2, "m");
  range("object", "height_m", 0.01, 1, "m");
  range("object", "clearance_m", 0, 0.2, "m");
  range("object", "generation_gap_m", 0, 0.2, "m");
  range("object", "grasp_height_m", 0, 1, "m", true);
  range("object", "lift_m", 0, 0.05, "m", true);
  range("object", "target_rgba", 0, 1, "(colour)");
  range("object", "obstacle_rgba", 0, 1, "(colour)");
  range("corridor", "yaw_min_deg", -90, 90, "deg");
  range("corridor", "yaw_max_deg", -90, 90, "deg");
  range("corridor", "yaw_step_deg", 1, 90, "deg");
  range("corridor", "half_width_m", 0, 0.3, "m", true);
  range("corridor", "tip_reach_m", 0, 0.2, "m", true);
  range("render", "offscreen_width_px", 16, 8192, "px");
  range("render", "offscreen_height_px", 16, 8192, "px");
  range("env", "base_command_min_m", -5, 5, "m");
  range("env", "base_command_max_m", -5, 5, "m");
  range("env", "pregrasp_clearance_m", 0, 0.5, "m", true);
  range("env", "line_step_m", 0.0005, 0.05, "m");
  range("env", "max_joint_step_rad", 0, M_PI, "rad", true);
  range("env", "waypoint_spacing_m", 0.0005, 0.01, "m");
  range("env", "collision_tolerance_m", 0, 0.005, "m", true);
  range("env", "planner_max_checks", 1, 1e7, "checks");
  range("env", "clearance_margin_m", 0, 0.1, "m", true);
  range("env", "clearance_cap_m", 0, 0.5, "m", true);
  for (const char* r : {"reward_success", "reward_relocation", "reward_fail_i", "reward_fail_ii",
                        "reward_fail_iii", "reward_fail_iv", "reward_truncation"})
    range("env", r, -1e6, 1e6, "");
  range("env", "max_actions", 0, 1000, "actions (0: N)");
}

}  // namespace

std::vector<double> CorridorConfig::yaws() const {
  const int steps =
      static_cast<int>(std::floor((yaw_max_rad - yaw_min_rad) / yaw_step_rad + 1e-9)) + 1;
  std::vector<double> out;
  for (int s = 0; s < steps; ++s) out.push_back(yaw_min_rad + s * yaw_step_rad);
  return out;
}

SceneConfig loadSceneConfig(const std::string& path) {
  const json root = readJsonFile(path);
  if (!root.is_object()) throw UserError(path + ": the scene configuration must be a JSON object");
  SceneConfig c;
  if (root.contains("name") && root.at("name").is_string()) c.name = root.at("name");

  Section arm(root, "arm", path);
  c.arm.dh_a_m = arm.array<7>("dh_a_m");
  c.arm.dh_d_m = arm.array<7>("dh_d_m");
  c.arm.dh_alpha_rad = arm.array<7>("dh_alpha_rad");
  c.arm.flange_d_m = arm.number("flange_d_m");
  c.arm.q_min_rad = arm.array<7>("q_min_rad");
  c.arm.q_max_rad = arm.array<7>("q_max_rad");
  c.arm.q_home_rad = arm.array<7>("q_home_rad");
  c.arm.mount_in_base_m = arm.array<3>("mount_in_base_m");
  c.arm.link_radius_m = arm.positive("link_radius_m");
  for (int i = 0; i < 7; ++i) {
    if (!(c.arm.q_min_rad[i] < c.arm.q_max_rad[i]))
      throw UserError(arm.context() + ": q_min_rad[" + std::to_string(i) + "] must be < q_max_rad");
    if (c.arm.q_home_rad[i] < c.arm.q_min_rad[i] || c.arm.q_home_rad[i] > c.arm.q_max_rad[i])
      throw UserError(arm.context() + ": q_home_rad[" + std::to_string(i) +
                      "] is outside the joint limits [q_min_rad, q_max_rad]");
  }
  arm.finish();

  Section grip(root, "gripper", path);
  GripperConfig& g = c.gripper;
  g.stroke_m = grip.positive("stroke_m");
  g.pregrasp_opening_m = grip.positive("pregrasp_opening_m");
  g.flange_to_tcp_m = grip.positive("flange_to_tcp_m");
  g.housing_half_m = grip.array<2>("housing_half_m");
  g.linkage_from_tcp_m = grip.array<2>("linkage_from_tcp_m");
  g.linkage_half_m = grip.array<2>("linkage_half_m");
  g.knuckle_from_tcp_m = grip.array<2>("knuckle_from_tcp_m");
  g.knuckle_outer_m = grip.positive("knuckle_outer_m");
  g.finger_half_m = grip.array<2>("finger_half_m");
  g.fingertip_past_tcp_m = grip.positive("fingertip_past_tcp_m");
  grip.finish();
  // Half sizes > 0 and the other single-key ranges: checkRanges below, by key.
  if (g.pregrasp_opening_m > g.stroke_m)
    throw UserError(grip.context() + ": pregrasp_opening_m must be <= stroke_m");
  if (!(g.knuckle_from_tcp_m[0] < g.knuckle_from_tcp_m[1] &&
        g.knuckle_from_tcp_m[1] <= g.linkage_from_tcp_m[0] &&
        g.linkage_from_tcp_m[0] < g.linkage_from_tcp_m[1] &&
        g.linkage_from_tcp_m[1] < g.flange_to_tcp_m))
    throw UserError(grip.context() +
                    ": knuckle_from_tcp_m, linkage_from_tcp_m and flange_to_tcp_m must increase "
                    "(knuckles, linkage, housing from the TCP back to the flange)");
  if (g.knuckle_outer_m < 0.5 * g.stroke_m + 2 * g.finger_half_m[1])
    throw UserError(grip.context() +
                    ": knuckle_outer_m must be >= stroke_m / 2 + 2 finger_half_m[1] (the knuckles "
                    "lie outside the open fingers)");

  Section base(root, "base", path);
  c.base.size_m = base.array<3>("size_m");
  c.base.wheel_radius_m = base.positive("wheel_radius_m");
  c.base.x_min_m = base.number("x_min_m");
  c.base.x_max_m = base.number("x_max_m");
  c.base.x_nominal_m = base.number("x_nominal_m");
  c.base.shelf_gap_min_m = base.number("shelf_gap_min_m");
  if (!(c.base.x_min_m < c.base.x_max_m)) throw UserError(base.context() + ": x_min_m >= x_max_m");
  if (c.base.x_nominal_m < c.base.x_min_m || c.base.x_nominal_m > c.base.x_max_m)
    throw UserError(base.context() + ": x_nominal_m is outside [x_min_m, x_max_m]");
  base.finish();

  Section shelf(root, "shelf", path);
  c.shelf.front_x_m = shelf.number("front_x_m");
  c.shelf.workspace_width_m = shelf.positive("workspace_width_m");
  c.shelf.workspace_depth_m = shelf.positive("workspace_depth_m");
  c.shelf.board_top_z_m = shelf.positive("board_top_z_m");
  c.shelf.board_thickness_m = shelf.positive("board_thickness_m");
  c.shelf.clear_height_m = shelf.positive("clear_height_m");
  c.shelf.wall_thickness_m = shelf.positive("wall_thickness_m");
  shelf.finish();
  if (c.base.x_max_m + 0.5 * c.base.size_m[0] + c.base.shelf_gap_min_m > c.shelf.front_x_m + 1e-9)
    throw UserError(path +
                    ": base x_max_m + size_m[0] / 2 + shelf_gap_min_m reaches past shelf "
                    "front_x_m: the chassis comes closer to the shelf than allowed");

  Section obj(root, "object", path);
  c.object.radius_m = obj.positive("radius_m");
  c.object.height_m = obj.positive("height_m");
  c.object.clearance_m = obj.number("clearance_m");
  c.object.generation_gap_m = obj.number("generation_gap_m");
  c.object.grasp_height_m = obj.positive("grasp_height_m");
  c.object.lift_m = obj.positive("lift_m");
  c.object.target_rgba = obj.array<4, float>("target_rgba");
  c.object.obstacle_rgba = obj.array<4, float>("obstacle_rgba");
  obj.finish();
  if (c.object.clearance_m < 0) throw UserError(obj.context() + ": clearance_m must be >= 0");
  if (c.object.generation_gap_m < c.object.clearance_m)
    throw UserError(obj.context() + ": generation_gap_m must be >= clearance_m");
  if (c.object.lift_m > 0.05) throw UserError(obj.context() + ": lift_m must be <= 0.05 m");
  if (2 * c.object.radius_m > c.gripper.pregrasp_opening_m)
    throw UserError(path +
                    ": object radius_m is too large for gripper pregrasp_opening_m: objects are "
                    "wider than the gripper's pre-grasp opening");
  if (c.object.height_m + c.object.lift_m >= c.shelf.clear_height_m)
    throw UserError(path +
                    ": object height_m + lift_m is not below shelf clear_height_m: objects are "
                    "taller than the free height of the shelf");

  Section cor(root, "corridor", path);
  c.corridor.yaw_min_rad = cor.number("yaw_min_deg") * kDegToRad;
  c.corridor.yaw_max_rad = cor.number("yaw_max_deg") * kDegToRad;
  c.corridor.yaw_step_rad = cor.positive("yaw_step_deg") * kDegToRad;
  c.corridor.half_width_m = cor.positive("half_width_m");
  c.corridor.tip_reach_m = cor.positive("tip_reach_m");
  cor.finish();
  if (c.corridor.yaw_min_rad > c.corridor.yaw_max_rad)
    throw UserError(cor.context() + ": yaw_min_deg > yaw_max_deg");

  Section ren(root, "render", path);
  c.render.offscreen_width_px = ren.integer("offscreen_width_px");
  c.render.offscreen_height_px = ren.integer("offscreen_height_px");
  ren.finish();
  if (c.render.offscreen_width_px < 16 || c.render.offscreen_height_px < 16)
    throw UserError(ren.context() +
                    ": offscreen_width_px and offscreen_height_px must be at least 16");

  Section env(root, "env", path);
  EnvConfig& e = c.env;
  e.base_command_min_m = env.number("base_command_min_m");
  e.base_command_max_m = env.number("base_command_max_m");
  e.pregrasp_clearance_m = env.positive("pregrasp_clearance_m");
  e.line_step_m = env.positive("line_step_m");
  e.max_joint_step_rad = env.positive("max_joint_step_rad");
  e.waypoint_spacing_m = env.positive("waypoint_spacing_m");
  e.collision_tolerance_m = env.positive("collision_tolerance_m");
  e.clearance_margin_m = env.positive("clearance_margin_m");
  e.clearance_cap_m = env.positive("clearance_cap_m");
  e.planner_max_checks = env.integer("planner_max_checks");
  e.reward_success = env.number("reward_success");
  e.reward_relocation = env.number("reward_relocation");
  e.reward_fail_i = env.number("reward_fail_i");
  e.reward_fail_ii = env.number("reward_fail_ii");
  e.reward_fail_iii = env.number("reward_fail_iii");
  e.reward_fail_iv = env.number("reward_fail_iv");
  e.reward_truncation = env.number("reward_truncation");
  e.max_actions = env.integer("max_actions");
  env.finish();
  if (!(e.base_command_min_m < e.base_command_max_m))
    throw UserError(env.context() + ": base_command_min_m >= base_command_max_m");
  if (e.line_step_m > 0.05) throw UserError(env.context() + ": line_step_m must be <= 0.05 m");
  if (e.waypoint_spacing_m > 0.01)
    throw UserError(env.context() + ": waypoint_spacing_m must be <= 0.01 m");
  if (e.clearance_margin_m > 0.1)
    throw UserError(env.context() + ": clearance_margin_m must be <= 0.1 m");
  if (e.clearance_cap_m < e.clearance_margin_m)
    throw UserError(env.context() + ": clearance_cap_m must be >= clearance_margin_m");
  if (e.planner_max_checks < 1)
    throw UserError(env.context() + ": planner_max_checks must be >= 1");
  if (e.max_actions < 0) throw UserError(env.context() + ": max_actions must be >= 0");
  // Earlier failures cost more: |(i)| > |(ii)| > |(iii)| > |(iv)|, all negative.
  if (!(e.reward_fail_i < e.reward_fail_ii && e.reward_fail_ii < e.reward_fail_iii &&
        e.reward_fail_iii < e.reward_fail_iv && e.reward_fail_iv < 0))
    throw UserError(
        env.context() +
        ": failure rewards reward_fail_i, reward_fail_ii, reward_fail_iii, reward_fail_iv must be "
        "negative and ordered "
        "|i| > |ii| > |iii| > |iv|");

  for (const auto& item : root.items()) {
    static const std::set<std::string> known = {"name",   "arm",      "gripper", "base", "shelf",
                                                "object", "corridor", "render",  "env"};
    if (!known.count(item.key())) throw UserError(path + ": unknown section '" + item.key() + "'");
  }
  checkRanges(root, path);
  if (c.object.grasp_height_m > c.object.height_m)
    throw UserError(path +
                    ": section 'object': 'grasp_height_m' is above the object's top "
                    "('height_m')");
  return c;
}

std::string defaultSceneConfigPath() {
  if (const char* dir = std::getenv("ORTAMP_SCENES_DIR"))
    return std::string(dir) + "/default_scene.json";
  return std::string(ORTAMP_SCENES_DIR) + "/default_scene.json";
}

SceneConfig loadDefaultSceneConfig() { return loadSceneConfig(defaultSceneConfigPath()); }

}  // namespace ortamp
