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
  double x_nominal_m = 0.1;       // where the base stands at reset and for the baseline
  double shelf_gap_min_m = 0.02;  // the chassis front never comes closer to the shelf than this
};

struct ShelfConfig {
  double front_x_m = 0.8;           // the front edge of the board (start of the workspace)
  double workspace_width_m = 0.80;  // along y, centred on y = 0
  double workspace_depth_m = 0.40;  // along x, from front_x_m
  double board_top_z_m = 0.66;
  double board_thickness_m = 0.03;
  double clear_height_m = 0.35;  // free height between the board and the upper board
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

struct SceneConfig {
  std::string name = "default";
  ArmConfig arm;
  GripperConfig gripper;
  BaseConfig base;
  ShelfConfig shelf;
  ObjectConfig object;
  CorridorConfig corridor;
  RenderConfig render;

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
