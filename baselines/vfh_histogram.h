// The modified VFH+ polar histogram of Lee et al. (ICRA 2019) around the target: which
// directions of approach are blocked, and by which obstacles.
//
// Sector 0 points from the target to the robot. An obstacle at direction beta and distance d
// blocks the sectors within beta +- lambda, lambda = asin(r / d) (90 deg when r > d), with
// r = r_gripper + r_safety + r_obstacle + r_target, by the magnitude h = c^2 (a - b d^2);
// obstacles beyond d_max are ignored (b = a / d_max^2 makes h fall to 0 there).
#pragma once

#include <vector>

#include "sim/instance.h"

namespace ortamp {

struct VfhParams {
  double eta_deg = 30;        // the approach window: sectors within +-eta of 0 are usable
  double r_gripper_m = 0.06;  // half the open gripper's width
  double r_safety_m = 0.01;
  double r_object_m = 0.035;  // obstacle and target radius
  double a = 1.0;
  double c = 1.0;  // certainty of an obstacle cell
  double d_max_m = 0.35;
  double threshold = 0.0;  // a sector is free when its magnitude is at most this
};

struct VfhHistogram {
  std::vector<double> magnitude;  // 360 one-degree sectors, index 0 = -180 deg
  double at(int deg) const { return magnitude[static_cast<size_t>(((deg % 360) + 540) % 360)]; }
};

// Direction of the robot seen from the target is `robot_xy`; `ignore` lists ids not counted
// (removed obstacles); object 0 is the target.
VfhHistogram vfhHistogram(const std::vector<ObjectXY>& objects, const ObjectXY& robot,
                          const std::vector<bool>& ignore, const VfhParams& p);

// The free sector within +-eta nearest 0 deg, or false when none is free.
bool vfhBestFreeSector(const VfhHistogram& h, const VfhParams& p, int* sector_deg);

// Obstacles whose blocked interval meets the approach window, nearest to 0 deg first.
std::vector<int> vfhBlockers(const std::vector<ObjectXY>& objects, const ObjectXY& robot,
                             const std::vector<bool>& ignore, const VfhParams& p);

}  // namespace ortamp
