// The scene configuration: every size, limit and colour of the robot, the shelf and the objects.
// Loaded from JSON (scenes/default_scene.json), which must give every key: the values written here
// only document the shipped file (the arrays of the arm are left empty), and a test keeps them
// equal.
//
// Frames: world x points from the robot into the shelf (depth), y along the shelf, z up.
// Lengths in metres, angles in radians unless a name says otherwise.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace ortamp {

// The Panda arm by Franka's modified DH convention (Craig): the transform from link i-1 to link i
// is Rx(alpha[i]) Tx(a[i]) Rz(q[i]) Tz(d[i]).
struct ArmConfig {
  std::array<double, 7> dh_a_m{};
  std::array<double, 7> dh_d_m{};
  std::array<double, 7> dh_alpha_rad{};
  double flange_d_m = 0;
  std::array<double, 7> q_min_rad{};
  std::array<double, 7> q_max_rad{};
  std::array<double, 7> q_home_rad{};
  // The arm's base (panda_link0) in the mobile base's frame: a translation only.
  std::array<double, 3> mount_in_base_m{};
  double link_radius_m = 0;  // collision capsule radius of the upper links
};

// A Robotiq 2F-85 on the flange, modelled by boxes from its published model (see scenes/README.md
// for the figures). The hand frame: z along the approach (from the flange), y the finger travel,
// x across the fingers (vertical in a side grasp). Distances "from the TCP" are measured back
// along -z from the TCP, the centre between the pads.
struct GripperConfig {
  double stroke_m = 0;            // full opening between the pads
  double pregrasp_opening_m = 0;  // opening while approaching an object (76-80 mm for 70 mm)
  double flange_to_tcp_m = 0;     // along the flange z axis, to the centre between the pads
  // Rear housing: from the flange to the linkage, half sizes across (x) and along the travel (y).
  std::array<double, 2> housing_half_m{};
  // The linkage between housing and knuckles: [nearest, farthest] distance behind the TCP, and
  // half sizes (x, y); y is its width at full opening.
  std::array<double, 2> linkage_from_tcp_m{};
  std::array<double, 2> linkage_half_m{};
  // The knuckles, the widest part: [nearest, farthest] distance behind the TCP, and their outer
  // face at full opening (they move in with the fingers as the gripper closes).
  std::array<double, 2> knuckle_from_tcp_m{};
  double knuckle_outer_m = 0;
  // The fingers (distal phalanx and pad): half sizes (x, y); they run from the knuckles' far end
  // to fingertip_past_tcp_m beyond the TCP.
  std::array<double, 2> finger_half_m{};
  double fingertip_past_tcp_m = 0;
};

struct BaseConfig {
  std::array<double, 3> size_m{};  // Husky-sized chassis (length, width, height)
  double wheel_radius_m = 0;
  double x_min_m = 0;  // rail limits of the base centre (slide joint base_x)
  double x_max_m = 0;
  double x_nominal_m = 0;      // where the base stands at reset and for the baseline
  double shelf_gap_min_m = 0;  // the chassis front never comes closer to the shelf than this
};

struct ShelfConfig {
  double front_x_m = 0;          // the front edge of the board (start of the workspace)
  double workspace_width_m = 0;  // along y, centred on y = 0
  double workspace_depth_m = 0;  // along x, from front_x_m
  double board_top_z_m = 0;
  double board_thickness_m = 0;
  double clear_height_m = 0;  // free height between the board and the upper board
  double wall_thickness_m = 0;
};

struct ObjectConfig {
  double radius_m = 0;
  double height_m = 0;
  double clearance_m = 0;  // minimum free gap of a placement: to other objects and walls
  // Instances are drawn with at least this gap between objects and to the side walls: room
  // for a finger (the Robotiq 2F-85's knuckles need about 21 mm beside a neighbour and 21 mm to
  // a wall, see scenes/README.md); placements need only clearance_m.
  double generation_gap_m = 0;
  double grasp_height_m = 0;  // above the board, where the pads close
  double lift_m = 0;          // raised this much after the grasp (lowered before the release)
  std::array<float, 4> target_rgba{};
  std::array<float, 4> obstacle_rgba{};
};

// Approach corridors of the gripper used to decide whether an object is graspable geometrically.
struct CorridorConfig {
  double yaw_min_rad = 0;   // the file gives yaw_min_deg
  double yaw_max_rad = 0;   // yaw_max_deg
  double yaw_step_rad = 0;  // yaw_step_deg
  double half_width_m = 0;  // half the swept width of the open gripper
  // How far past the object's centre the strip reaches (the finger tips of the gripper this proxy
  // was tuned for; the instance generator's rule, kept so the stored sets stay reproducible).
  double tip_reach_m = 0;

  // The approach yaws, yaw_min_rad up to yaw_max_rad in yaw_step_rad steps: the ones the corridor
  // test and the grasp checks both try.
  std::vector<double> yaws() const;
};

struct RenderConfig {
  int offscreen_width_px = 0;  // the model's offscreen buffer: the largest image we can render
  int offscreen_height_px = 0;
};

// How the environment maps actions, checks motions and rewards. Section "env" of the scene file.
struct EnvConfig {
  // a_c1 in [-1, 1] maps linearly onto [base_command_min_m, base_command_max_m]. The range runs
  // past the rail's end at the shelf, so driving into the shelf is a choice an agent can make
  // (and a failure of type (i) or (iii)).
  double base_command_min_m = 0;
  double base_command_max_m = 0;
  // Pre-grasp: the gripper's finger tips stand this far in front of the shelf front.
  double pregrasp_clearance_m = 0;
  // Spacing of the IK solutions along an approach line; the motion between two of them is
  // certified like any other (ArmPlanner), so this sets how straight the line is, not safety.
  double line_step_m = 0;
  double max_joint_step_rad = 0;     // a larger jump between two line samples is an IK branch jump
  double waypoint_spacing_m = 0;     // max travel of any gripper point between trajectory waypoints
  double collision_tolerance_m = 0;  // penetration below this is a resting contact
  // How far the collision pass looks for the exact clearance that certifies a motion between
  // two checked configurations (see ArmPlanner): larger skips more checks near obstacles, and
  // costs more narrow-phase calls per check.
  double clearance_margin_m = 0;
  // Beyond the margin, up to this cap, a pair's clearance is the lower bound its bounding
  // volumes give (no narrow phase): long motions in free space certify with few checks.
  double clearance_cap_m = 0;
  int planner_max_checks = 0;  // RRT-Connect budget in collision checks (no wall-clock limit)
  // Rewards (paper, Sec. 3.2.3): positive for the target, negative per rearranging action, larger
  // penalties for earlier failures, a penalty when the action count reaches M_a.
  double reward_success = 0;
  double reward_relocation = 0;
  double reward_fail_i = 0;
  double reward_fail_ii = 0;
  double reward_fail_iii = 0;
  double reward_fail_iv = 0;
  double reward_truncation = 0;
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
