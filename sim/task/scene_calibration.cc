#include "sim/task/scene_calibration.h"

#include <cmath>
#include <functional>

#include "sim/common/errors.h"
#include "sim/physics/world.h"
#include "sim/task/feasibility.h"

namespace ortamp {
namespace {

std::vector<double> rail(const SceneConfig& s, double step_m) {
  std::vector<double> xs;
  const int n = static_cast<int>(std::floor((s.base.x_max_m - s.base.x_min_m) / step_m + 1e-9));
  for (int k = 0; k <= n; ++k) xs.push_back(s.base.x_min_m + k * step_m);
  return xs;
}

// Graspable from some base position (nominal first, then the rail in order).
bool graspableFromSomeBase(FeasibilityChecker& check, const std::vector<ObjectXY>& objects,
                           const std::vector<double>& bases, double nominal) {
  if (check.grasp(objects, 0, BasePose{nominal}, 1).ok) return true;
  for (double b : bases)
    if (check.grasp(objects, 0, BasePose{b}, 1).ok) return true;
  return false;
}

// The smallest gap in [0, hi] (to the resolution) for which ok(gap) holds, assuming ok is
// monotone; NaN if even hi fails.
double smallestGap(const std::function<bool(double)>& ok, double hi, double resolution) {
  if (!ok(hi)) return std::nan("");
  double lo = 0;
  if (ok(lo)) return lo;
  while (hi - lo > resolution) {
    const double mid = 0.5 * (lo + hi);
    (ok(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

ReachReport measureReach(const SceneConfig& s, double grid_m, double base_step_m) {
  if (!(grid_m > 0) || !(base_step_m > 0))
    throw UserError("calibration grid and base step must be > 0");
  World world(s, 1);
  FeasibilityChecker check(world);
  ReachReport r;
  r.grid_m = grid_m;
  r.base_step_m = base_step_m;
  r.base_x_m = rail(s, base_step_m);
  r.reachable_from.assign(r.base_x_m.size(), 0);
  const double m = s.object.radius_m + s.object.clearance_m;
  for (double x = s.workspaceXMin() + m; x <= s.workspaceXMax() - m + 1e-9; x += grid_m)
    for (double y = s.workspaceYMin() + m; y <= s.workspaceYMax() - m + 1e-9; y += grid_m) {
      ++r.poses;
      r.pose_x_m.push_back(x);
      r.pose_y_m.push_back(y);
      r.pose_bases.emplace_back();
      const std::vector<ObjectXY> objects = {{x, y}};
      r.from_nominal += check.grasp(objects, 0, BasePose{s.base.x_nominal_m}, 1).ok;
      bool any = false;
      for (size_t k = 0; k < r.base_x_m.size(); ++k)
        if (check.grasp(objects, 0, BasePose{r.base_x_m[k]}, 1).ok) {
          ++r.reachable_from[k];
          r.pose_bases.back().push_back(static_cast<int>(k));
          any = true;
        }
      r.from_any_base += any;
    }
  for (size_t k = 0; k < r.base_x_m.size(); ++k)
    if (r.reachable_from[k] > r.from_best_base) {
      r.from_best_base = r.reachable_from[k];
      r.best_base_x_m = r.base_x_m[k];
    }
  return r;
}

GapReport measureGaps(const SceneConfig& s, double target_x_m, double base_step_m,
                      double resolution_m) {
  const double r = s.object.radius_m;
  if (!(target_x_m >= s.workspaceXMin() + r && target_x_m <= s.workspaceXMax() - r))
    throw UserError("the gap searches' target x " + std::to_string(target_x_m) +
                    " m is not on the board (" + std::to_string(s.workspaceXMin() + r) + " to " +
                    std::to_string(s.workspaceXMax() - r) + " m)");
  World one(s, 1), two(s, 2);
  FeasibilityChecker check_one(one), check_two(two);
  const std::vector<double> bases = rail(s, base_step_m);
  const double nominal = s.base.x_nominal_m;
  GapReport g;
  g.target_x_m = target_x_m;
  g.resolution_m = resolution_m;
  const double hi = GapReport::kLargestGapM;
  g.side_gap_m = smallestGap(
      [&](double gap) {
        return graspableFromSomeBase(check_two, {{target_x_m, 0.0}, {target_x_m, -(2 * r + gap)}},
                                     bases, nominal);
      },
      hi, resolution_m);
  g.front45_gap_m = smallestGap(
      [&](double gap) {
        const double d = (2 * r + gap) / std::sqrt(2.0);
        return graspableFromSomeBase(check_two, {{target_x_m, 0.0}, {target_x_m - d, -d}}, bases,
                                     nominal);
      },
      hi, resolution_m);
  g.wall_gap_m = smallestGap(
      [&](double gap) {
        return graspableFromSomeBase(check_one, {{target_x_m, s.workspaceYMax() - r - gap}}, bases,
                                     nominal);
      },
      hi, resolution_m);
  return g;
}

}  // namespace ortamp
