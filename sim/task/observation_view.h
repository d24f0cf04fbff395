// Helpers for whoever reasons in metres (agents, the certificate search): the objects by instance
// id, and the way back from a metric choice to the action's [-1, 1] values.
#pragma once

#include <algorithm>
#include <vector>

#include "sim/task/env.h"

namespace ortamp {

inline std::vector<ObjectXY> objectsById(const Observation& o) {
  std::vector<ObjectXY> out(o.ids.size());
  for (size_t i = 0; i < o.ids.size(); ++i) out[o.ids[i]] = o.positions[i];
  return out;
}

// The action index (numbering) of an instance id.
inline int numberOf(const Observation& o, int id) {
  return static_cast<int>(std::find(o.ids.begin(), o.ids.end(), id) - o.ids.begin());
}

inline double toUnit(double v, double lo, double hi) {
  return std::clamp(2.0 * (v - lo) / (hi - lo) - 1.0, -1.0, 1.0);
}

inline double baseUnit(const Observation& o, double base_x_m) {
  return toUnit(base_x_m, o.base_command_min_m, o.base_command_max_m);
}

// The base position, metres, an a_c1 value commands (the inverse of baseUnit).
inline double baseOf(const Observation& o, double u) {
  return o.base_command_min_m + 0.5 * (u + 1) * (o.base_command_max_m - o.base_command_min_m);
}

inline Action relocationAction(const Observation& o, int id, const ObjectXY& spot,
                               double base_x_m) {
  Action a;
  a.object = numberOf(o, id);
  a.base = {baseUnit(o, base_x_m), baseUnit(o, base_x_m)};
  a.place = {toUnit(spot.x_m, o.place_x_min_m, o.place_x_max_m),
             toUnit(spot.y_m, o.place_y_min_m, o.place_y_max_m)};
  return a;
}

// The same with separate base positions for the grasp (a_c1[0]) and the placement (a_c1[1]).
inline Action relocationAction(const Observation& o, int id, const ObjectXY& spot,
                               double grasp_base_x_m, double place_base_x_m) {
  Action a = relocationAction(o, id, spot, grasp_base_x_m);
  a.base[1] = baseUnit(o, place_base_x_m);
  return a;
}

inline Action graspTargetAction(const Observation& o, double base_x_m) {
  Action a;
  a.object = 0;
  a.base = {baseUnit(o, base_x_m), baseUnit(o, base_x_m)};
  return a;
}

// The metric spot an action's unit values map to (the inverse of the mapping above).
inline ObjectXY spotOf(const Observation& o, double ux, double uy) {
  return {o.place_x_min_m + 0.5 * (ux + 1) * (o.place_x_max_m - o.place_x_min_m),
          o.place_y_min_m + 0.5 * (uy + 1) * (o.place_y_max_m - o.place_y_min_m)};
}

}  // namespace ortamp
