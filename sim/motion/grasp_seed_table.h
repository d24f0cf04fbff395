// Warm starts for the side-grasp IK: one grid per approach yaw over the grasp position relative
// to the arm mount, each cell holding a solved joint configuration.
//
// Why: a grasp solved from a seed a few centimetres away converges in two or three
// Levenberg-Marquardt iterations and lands in the joint branch of its neighbours (the branch of
// the home pose), so home <-> pre-grasp motions stay short. With one seed per yaw, most grasps
// fell through to random restarts, and the IK took about half of a step's time
// (docs/experiments.md).
//
// The grid is filled by continuation: the cell nearest a reference grasp (the middle of the front
// half of the board, the base near the shelf) is solved with restarts from the home pose, then
// each neighbour is warm-started from a solved cell, breadth first, without restarts, so the table
// stays in one branch. A cell continuation cannot reach takes the seed of the nearest solved cell.
// The table depends only on the scene, so a seed never depends on what was solved before.
//
// Thread rules: immutable after construction. forScene() builds a table once per distinct scene
// (under a lock) and shares it between all threads and environments.
#pragma once

#include <memory>
#include <vector>

#include "sim/model/robot_config.h"
#include "sim/model/scene_config.h"
#include "sim/motion/arm_kinematics.h"
#include "sim/physics/world.h"

namespace ortamp {

class GraspSeedTable {
 public:
  // Grid spacing: any grasp is within 3.6 cm of a cell centre, close enough for a warm start.
  static constexpr double kCellM = 0.05;

  GraspSeedTable(const SceneConfig& scene, const std::vector<double>& yaws_rad);

  static std::shared_ptr<const GraspSeedTable> forScene(const SceneConfig& scene,
                                                        const std::vector<double>& yaws_rad);

  // The seed for yaw yaws_rad[yaw_index], the TCP at world (x_m, y_m), the base at `base`.
  const ArmQ& seed(size_t yaw_index, const BasePose& base, double x_m, double y_m) const;

  int cellsPerYaw() const { return nx_ * ny_; }
  int solvedCells(size_t yaw_index) const { return solved_.at(yaw_index); }

 private:
  int cellIndex(double dx_m, double dy_m) const;  // clamped to the grid

  ArmKinematics kin_;  // for the base's motion (the table is built with the base at zero)
  double mount_x_m_, mount_y_m_;
  double dx0_m_, dy0_m_;  // centre of cell (0, 0), relative to the mount
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<ArmQ>> seeds_;  // [yaw][ix * ny_ + iy]
  std::vector<int> solved_;               // cells solved by continuation, per yaw
};

}  // namespace ortamp
