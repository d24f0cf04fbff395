// The scene configuration: every size, limit and colour of the robot, the shelf and the objects.
// Loaded from JSON (scenes/default_scene.json); nothing in code repeats these numbers.
//
// Frames: world x points from the robot into the shelf (depth), y along the shelf, z up.
// Lengths in metres, angles in radians unless a name says otherwise.
#pragma once

#include <array>
#include <string>

namespace ortamp {

// The Panda arm by Franka's modified DH convention (Craig): the transform from link i-1 to link i
// is Rx(alpha[i]) Tx(a[i]) Rz(q[i]) Tz(d[i]).
struct ArmConfig {
  std::array<double, 7> dh_a_m{};
  std::array<double, 7> dh_d_m{};
  std::array<double, 7> dh_alpha_rad{};
  double flange_d_m = 0.107;
  std::array<double, 7> q_min_rad{};
  std::array<double, 7> q_max_rad{};
  std::array<double, 7> q_home_rad{};
  // The arm's base (panda_link0) in the mobile base's frame: a translation only.
  std::array<double, 3> mount_in_base_m{};
  double link_radius_m = 0.06;  // collision capsule radius of the upper links
};

struct GripperConfig {
  double stroke_m = 0.085;        // full opening, both fingers together (Robotiq 2F-85 class)
  double flange_to_tcp_m = 0.14;  // along the flange z axis, to the centre between the pads
  double palm_length_m = 0.09;    // housing from the flange to the finger roots
  std::array<double, 3> palm_half_m{0.035, 0.07, 0.045};  // x (vertical in a side grasp), y, z
  std::array<double, 3> finger_half_m{0.012, 0.008, 0.03};
};

struct BaseConfig {
  std::array<double, 3> size_m{0.99, 0.67, 0.39};  // Husky-sized chassis (length, width, height)
  double wheel_radius_m = 0.165;
  double x_min_m = -0.3;  // rail limits of the base centre (slide joint base_x)
  double x_max_m = 0.28;
  double x_nominal_m = 0.05;      // where the base stands at reset and for the baseline
  double shelf_gap_min_m = 0.02;  // the chassis front never comes closer to the shelf than this
};

struct ShelfConfig {
  double front_x_m = 0.8;           // the front edge of the board (start of the workspace)
  double workspace_width_m = 0.80;  // along y, centred on y = 0
  double workspace_depth_m = 0.40;  // along x, from front_x_m
  double board_top_z_m = 0.45;
  double board_thickness_m = 0.03;
  double clear_height_m = 0.30;  // free height between the board and the upper board
  double wall_thickness_m = 0.02;
};

struct ObjectConfig {
  double radius_m = 0.035;
  double height_m = 0.12;
  double clearance_m = 0.01;     // minimum free gap between two objects, and object to wall
  double grasp_height_m = 0.06;  // above the board, where the pads close
  std::array<float, 4> target_rgba{0.85f, 0.12f, 0.1f, 1.f};
  std::array<float, 4> obstacle_rgba{0.15f, 0.35f, 0.85f, 1.f};
};

// Approach corridors of the gripper used to decide whether an object is graspable geometrically.
struct CorridorConfig {
  double yaw_min_rad = -0.5235987755982988;  // -30 deg
  double yaw_max_rad = 0.5235987755982988;   // +30 deg
  double yaw_step_rad = 0.2617993877991494;  // 15 deg
  double half_width_m = 0.06;                // half the swept width of the open gripper
};

struct RenderConfig {
  int offscreen_width_px = 1920;  // the model's offscreen buffer: the largest image we can render
  int offscreen_height_px = 1440;
};

// How the environment maps actions, checks motions and rewards. Section "env" of the scene file.
struct EnvConfig {
  // a_c1 in [-1, 1] maps linearly onto [base_command_min_m, base_command_max_m]. The range runs
  // past the rail's end at the shelf, so driving into the shelf is a choice an agent can make
  // (and a failure of type (i) or (iii)).
  double base_command_min_m = -0.3;
  double base_command_max_m = 0.35;
  // Pre-grasp: the gripper's finger tips stand this far in front of the shelf front.
  double pregrasp_clearance_m = 0.03;
  double line_step_m = 0.01;         // spacing of the IK + collision checks along approach lines
  double max_joint_step_rad = 0.2;   // a larger jump between two line samples is an IK branch jump
  double waypoint_spacing_m = 0.01;  // max travel of any gripper point between trajectory waypoints
  double collision_tolerance_m = 5e-4;  // penetration below this is a resting contact
  int planner_max_checks = 1000;        // RRT-Connect budget in collision checks (deterministic)
  double planner_time_limit_s = 0.5;    // safety net; hitting it is reported in the cause
  // Rewards (paper, Sec. 3.2.3): positive for the target, negative per rearranging action, larger
  // penalties for earlier failures, a penalty when the action count reaches M_a.
  double reward_success = 10.0;
  double reward_relocation = -1.0;
  double reward_fail_i = -4.0;
  double reward_fail_ii = -3.0;
  double reward_fail_iii = -2.5;
  double reward_fail_iv = -2.0;
  double reward_truncation = -5.0;
  int max_actions = 0;  // M_a; 0 means N, the paper's choice
};

struct SceneConfig {
  std::string name = "default";
  ArmConfig arm;
  GripperConfig gripper;
  BaseConfig base;
  ShelfConfig shelf;
  ObjectConfig object;
  CorridorConfig corridor;
  RenderConfig render;
  EnvConfig env;

  // Workspace bounds on the board (x along depth, y along width).
  double workspaceXMin() const { return shelf.front_x_m; }
  double workspaceXMax() const { return shelf.front_x_m + shelf.workspace_depth_m; }
  double workspaceYMin() const { return -0.5 * shelf.workspace_width_m; }
  double workspaceYMax() const { return 0.5 * shelf.workspace_width_m; }
};

// Reads a scene configuration. Throws std::runtime_error naming the file and the bad key on a
// missing file, malformed JSON or an out-of-range value.
SceneConfig loadSceneConfig(const std::string& path);

// The configuration shipped in scenes/default_scene.json (located via ORTAMP_SCENES_DIR, which the
// build sets, or the environment variable of the same name).
std::string defaultSceneConfigPath();
SceneConfig loadDefaultSceneConfig();

}  // namespace ortamp
