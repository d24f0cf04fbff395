#include "sim/task/grasp_sweep.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "sim/common/errors.h"

namespace ortamp {

GraspSweep graspSweepOf(const GripperConfig& g) {
  GraspSweep s;
  // The knuckles ride on the fingers: at the pre-grasp opening each stands half the difference
  // to the full stroke further in.
  const double knuckle_half = g.knuckle_outer_m - 0.5 * (g.stroke_m - g.pregrasp_opening_m);
  s.wide_half_m = std::max(g.linkage_half_m[1], knuckle_half);
  s.wide_front_m = g.knuckle_from_tcp_m[0];
  // Each finger's inner face stands at half the opening, its box 2 finger_half_m[1] thick.
  s.finger_half_m = 0.5 * g.pregrasp_opening_m + 2 * g.finger_half_m[1];
  s.finger_tip_m = g.fingertip_past_tcp_m;
  return s;
}

std::vector<std::vector<int>> sweptStrips(const CorridorConfig& corridor, const GraspSweep& sweep,
                                          double front_x_m, double y_half_m, double radius_m,
                                          const std::vector<ObjectXY>& objects, int index) {
  if (index < 0 || index >= static_cast<int>(objects.size()))
    throw UserError("sweptStrips: object " + std::to_string(index) + " of " +
                    std::to_string(objects.size()));
  const ObjectXY& c = objects[static_cast<size_t>(index)];
  std::vector<std::vector<int>> strips;
  for (double yaw : corridor.yaws()) {
    const double dx = std::cos(yaw), dy = std::sin(yaw);
    // The line runs from the grasp back (towards the robot) to the shelf front; `back` is its
    // length, so the footprint spans along in [-back, finger_tip] (the pre-grasp stands in front
    // of the shelf, where no object is).
    const double back = (c.x_m - front_x_m) / dx;
    // The wide part's outer edges stay inside the walls at both ends of its travel (its y is
    // linear along the line): at the grasp, wide_front_m behind the TCP, and at the shelf front.
    bool inside = true;
    for (double along : {-sweep.wide_front_m, -back}) {
      const double y = c.y_m + along * dy;
      inside = inside && std::abs(y) + sweep.wide_half_m * dx <= y_half_m;
    }
    if (!inside) continue;
    std::vector<int>& in = strips.emplace_back();
    for (int j = 0; j < static_cast<int>(objects.size()); ++j) {
      if (j == index) continue;
      const ObjectXY& o = objects[static_cast<size_t>(j)];
      const double ox = o.x_m - c.x_m, oy = o.y_m - c.y_m;
      const double along = ox * dx + oy * dy;
      const double across = std::abs(-ox * dy + oy * dx);
      // The circle meets a rectangle of the footprint when its centre is within radius_m of it.
      const auto meets = [&](double from, double to, double half) {
        const double da = std::max({from - along, 0.0, along - to});
        const double dc = std::max(across - half, 0.0);
        return da * da + dc * dc < radius_m * radius_m;
      };
      if (meets(-back, -sweep.wide_front_m, sweep.wide_half_m) ||
          meets(-sweep.wide_front_m, sweep.finger_tip_m, sweep.finger_half_m))
        in.push_back(j);
    }
  }
  return strips;
}

bool graspableBySweep(const CorridorConfig& corridor, const GraspSweep& sweep, double front_x_m,
                      double y_half_m, double radius_m, const std::vector<ObjectXY>& objects,
                      int index) {
  for (const std::vector<int>& in :
       sweptStrips(corridor, sweep, front_x_m, y_half_m, radius_m, objects, index))
    if (in.empty()) return true;
  return false;
}

}  // namespace ortamp
