// The spot nearest to a wanted one where an object stands clear of all others: the geometry of the
// place check (sim/task/feasibility.cc: centres at least 2 r + clearance apart) solved for the
// nearest point, for agents that want their chosen spot moved onto free board rather than failed.
//
// Pure geometry on metric positions; no MuJoCo, no state. Safe from any thread.
#pragma once

#include <optional>
#include <vector>

#include "sim/model/instance.h"

namespace ortamp {

// An axis-aligned box of allowed spots (centres), metres, world frame.
struct SpotBox {
  double x_min_m = 0, x_max_m = 0, y_min_m = 0, y_max_m = 0;
};

// The point of `box` nearest to `wanted` (Euclidean) whose distance to every centre in `others` is
// at least `min_distance_m` and which lies inside none of the `keep_out` boxes (open: their edges
// are allowed); `wanted` itself when it already is; nullopt when no point of the box is (a full
// board). Exact: the nearest free point is `wanted`, a projection onto one circle of radius
// min_distance_m or one edge (of `box` or a keep-out box), or a vertex where two of those meet,
// and every such candidate is tried, farther ones skipped once a nearer clear one bounds the
// answer (O((n + k)^3) for n others and k keep-out boxes at worst; bench_micro's
// BM_NearestClearSpot times it with and without keep-out boxes).
// Throws UserError when min_distance_m is negative or not finite, or a box is empty.
std::optional<ObjectXY> nearestClearSpot(const std::vector<ObjectXY>& others,
                                         const ObjectXY& wanted, double min_distance_m,
                                         const SpotBox& box,
                                         const std::vector<SpotBox>& keep_out = {});

}  // namespace ortamp
