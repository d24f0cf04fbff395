#include "sim/motion/grasp_seed_table.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>
#include <string>

#include "sim/motion/ik.h"

namespace ortamp {
namespace {

// Everything the table depends on, exactly (hexfloat), as the cache key.
std::string tableKey(const SceneConfig& s, const std::vector<double>& yaws) {
  std::ostringstream k;
  k << std::hexfloat;
  const auto put = [&k](const auto& values) {
    for (double v : values) k << v << ' ';
    k << '|';
  };
  put(s.arm.dh_a_m);
  put(s.arm.dh_d_m);
  put(s.arm.dh_alpha_rad);
  put(s.arm.q_min_rad);
  put(s.arm.q_max_rad);
  put(s.arm.q_home_rad);
  put(s.arm.mount_in_base_m);
  put(yaws);
  put(std::vector<double>{s.arm.flange_d_m, s.gripper.flange_to_tcp_m, s.shelf.front_x_m,
                          s.shelf.workspace_depth_m, s.shelf.workspace_width_m,
                          s.shelf.board_top_z_m, s.object.grasp_height_m, s.base.x_min_m,
                          s.base.x_max_m});
  return k.str();
}

// p carried back by the base's motion M, to where it was with the base at the rail's zero (the
// table's frame). The rotation is applied only when the base turns, so while it does not, a
// non-finite coordinate stays in its own component and each one is exactly p - translation.
Eigen::Vector3d carryBack(const Eigen::Isometry3d& M, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - M.translation();
  if (M.linear().isIdentity(0.0)) return d;
  return M.linear().transpose() * d;
}

}  // namespace

GraspSeedTable::GraspSeedTable(const SceneConfig& s, const std::vector<double>& yaws_rad)
    : kin_(s.arm, s.gripper),
      mount_x_m_(s.arm.mount_in_base_m[0]),
      mount_y_m_(s.arm.mount_in_base_m[1]) {
  // Grasps happen on the board, with the base anywhere on its rail.
  const double dx_lo = s.workspaceXMin() - s.base.x_max_m - mount_x_m_;
  const double dx_hi = s.workspaceXMax() - s.base.x_min_m - mount_x_m_;
  const double dy_lo = s.workspaceYMin() - mount_y_m_, dy_hi = s.workspaceYMax() - mount_y_m_;
  nx_ = static_cast<int>(std::ceil((dx_hi - dx_lo) / kCellM)) + 1;
  ny_ = static_cast<int>(std::ceil((dy_hi - dy_lo) / kCellM)) + 1;
  dx0_m_ = dx_lo;
  dy0_m_ = dy_lo;
  const double z = s.shelf.board_top_z_m + s.object.grasp_height_m;
  // The table is built with the base at the rail's zero, so a cell's world x is mount + dx.
  const auto target = [&](int ix, int iy, double yaw) {
    GraspPose g;
    g.tcp_world_m = {mount_x_m_ + dx0_m_ + ix * kCellM, mount_y_m_ + dy0_m_ + iy * kCellM, z};
    g.yaw_rad = yaw;
    return g;
  };

  IkOptions wide;
  wide.max_restarts = 64;
  const PandaIk root_ik(s.arm, s.gripper, wide);
  IkOptions walk;
  walk.max_restarts = 0;
  walk.max_iterations = 20;  // a reachable neighbour converges in a few; give up fast otherwise
  const PandaIk walk_ik(s.arm, s.gripper, walk);

  const int n = nx_ * ny_;
  for (double yaw : yaws_rad) {
    std::vector<ArmQ> q(n, s.arm.q_home_rad);
    std::vector<char> solved(n, 0), tried(n, 0);
    // Root: the reference grasp, then its nearest cell.
    GraspPose ref;
    ref.tcp_world_m = {s.shelf.front_x_m + 0.3 * s.shelf.workspace_depth_m, 0.0, z};
    ref.yaw_rad = yaw;
    const BasePose ref_base{s.base.x_max_m - 0.05};
    const IkResult r0 = root_ik.solve(ref, ref_base, s.arm.q_home_rad);
    const Eigen::Vector3d ref_at_zero = carryBack(kin_.baseMotion(ref_base), ref.tcp_world_m);
    const int root = cellIndex(ref_at_zero.x() - mount_x_m_, ref_at_zero.y() - mount_y_m_);
    const IkResult rr = root_ik.solve(target(root / ny_, root % ny_, yaw), BasePose{},
                                      r0.success ? r0.q_rad : s.arm.q_home_rad);
    std::deque<int> queue;
    tried[root] = 1;
    if (rr.success) {
      q[root] = rr.q_rad;
      solved[root] = 1;
      queue.push_back(root);
    }
    while (!queue.empty()) {
      const int c = queue.front();
      queue.pop_front();
      const int ix = c / ny_, iy = c % ny_;
      const int next[4][2] = {{ix + 1, iy}, {ix - 1, iy}, {ix, iy + 1}, {ix, iy - 1}};
      for (const auto& nb : next) {
        if (nb[0] < 0 || nb[0] >= nx_ || nb[1] < 0 || nb[1] >= ny_) continue;
        const int m = nb[0] * ny_ + nb[1];
        if (tried[m]) continue;
        tried[m] = 1;
        const IkResult r = walk_ik.solve(target(nb[0], nb[1], yaw), BasePose{}, q[c]);
        if (!r.success) continue;
        q[m] = r.q_rad;
        solved[m] = 1;
        queue.push_back(m);
      }
    }
    // Unsolved cells borrow the nearest solved cell's configuration.
    int count = 0;
    for (int c = 0; c < n; ++c) count += solved[c];
    if (count > 0) {
      for (int c = 0; c < n; ++c) {
        if (solved[c]) continue;
        int best = -1;
        long best_d2 = std::numeric_limits<long>::max();
        for (int m = 0; m < n; ++m) {
          if (!solved[m]) continue;
          const long ddx = m / ny_ - c / ny_, ddy = m % ny_ - c % ny_;
          if (ddx * ddx + ddy * ddy < best_d2) {
            best_d2 = ddx * ddx + ddy * ddy;
            best = m;
          }
        }
        q[c] = q[best];
      }
    }
    seeds_.push_back(std::move(q));
    solved_.push_back(count);
  }
}

std::shared_ptr<const GraspSeedTable> GraspSeedTable::forScene(const SceneConfig& scene,
                                                               const std::vector<double>& yaws) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const GraspSeedTable>> tables;
  const std::string key = tableKey(scene, yaws);
  const std::lock_guard<std::mutex> lock(mutex);
  auto& slot = tables[key];
  if (!slot) slot = std::make_shared<const GraspSeedTable>(scene, yaws);
  return slot;
}

int GraspSeedTable::cellIndex(double dx_m, double dy_m) const {
  // Clamped as doubles first, so a far-off (or non-finite) position maps to an edge cell.
  const auto index = [](double offset_m, int n) {
    const double cell = offset_m / kCellM;
    if (!(cell > 0)) return 0;
    return static_cast<int>(std::lround(std::min(cell, static_cast<double>(n - 1))));
  };
  return index(dx_m - dx0_m_, nx_) * ny_ + index(dy_m - dy0_m_, ny_);
}

const ArmQ& GraspSeedTable::seed(size_t yaw_index, const BasePose& base, double x_m,
                                 double y_m) const {
  // The grasp carried back to the base at zero, where the table was built.
  const Eigen::Vector3d at_zero = carryBack(kin_.baseMotion(base), Eigen::Vector3d(x_m, y_m, 0.0));
  return seeds_.at(yaw_index)[cellIndex(at_zero.x() - mount_x_m_, at_zero.y() - mount_y_m_)];
}

}  // namespace ortamp
