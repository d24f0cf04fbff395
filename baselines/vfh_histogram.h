// The modified VFH+ polar histogram of Lee et al. (ICRA 2019) around the target: which
// directions of approach are blocked, and by which obstacles.
//
// Sector 0 points from the target to the robot. An obstacle at direction beta and distance d
// blocks the sectors within beta +- lambda, lambda = asin(r / d) (90 deg when r > d), with
// r = r_gripper + r_safety + r_obstacle + r_target, by the magnitude h = c^2 (a - b d^2);
// obstacles beyond d_max are ignored (b = a / d_max^2 makes h fall to 0 there).
#pragma once

#include <vector>

#include "sim/model/instance.h"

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

namespace ortamp {

// ---- The authors' modified VFH+ (Lee et al., ICRA 2019), as their code computes it ----
// (repository Osseri/Group3-Socialrobot, socialrobot_reasoner/rearrange_node/script/
// VFHplus_mobile.py `influence`, used by envClass.py; reimplemented here from its description).
//
// `n_sectors` sectors spread evenly over [-eta, eta] (both ends included) around the approach
// direction (sector angle 0 = where the gripper comes from, seen from the target). An obstacle i
// at distance d and angle beta covers the sectors within beta +- lambda, lambda = asin(r_i / d)
// (90 deg when r_i > d), r_i = r_robot + r_safety + r_obstacle + r_target + margin (0.117 m for
// two 35 mm cans), with magnitude round(c^2 (a - b d^2)), a = 1 + b ((d_max' - 1) / 2)^2 and
// d_max' = d_max + r_robot + r_safety; beyond d_max' it adds nothing. The target is accessible
// when a sector of magnitude 0 exists (the one nearest the centre is the direction). Otherwise
// the sectors of least magnitude give a direction, and the obstacle whose angle is nearest that
// direction is the one in the way.
struct VfhPlusParams {
  double eta_deg = 30;
  int n_sectors = 60;
  double r_robot_m = 0.035;  // the gripper, as a disc
  double r_safety_m = 0.002;
  double margin_m = 0.01;  // added to every enlarged radius
  double d_max_m = 2.0;    // envClass.py: every object on the table counts
  double b = 0.5;
  double c = 1.0;
};

struct VfhPlusResult {
  bool accessible = false;   // a sector of magnitude 0 exists
  double direction_deg = 0;  // the free sector nearest the centre, or the least blocked one
  int in_the_way = -1;       // index into `obstacles` of the one nearest that direction (-1: none)
  std::vector<int> magnitude;  // per sector
};

// `approach_deg`: the world direction, seen from the target, that sector 0 points to.
VfhPlusResult vfhPlus(const ObjectXY& target, double target_radius_m,
                      const std::vector<ObjectXY>& obstacles,
                      const std::vector<double>& obstacle_radius_m, double approach_deg,
                      const VfhPlusParams& p);

// The positions of `objects` (by id) with the ids in `without` and `self` left out, plus `extra`.
std::vector<ObjectXY> othersThan(const std::vector<ObjectXY>& objects, int self,
                                 const std::vector<int>& without,
                                 const std::vector<ObjectXY>& extra = {});

// The greedy chain: is `start` accessible among the objects not in `removed`? If not, the object
// in its way becomes the one to test, and so on; returns the first accessible object of the chain
// (the one to move next, or `start` itself), or -1 when the chain closes a loop.
int vfhChainHead(const std::vector<ObjectXY>& objects, double radius_m, int start,
                 const std::vector<int>& removed, double approach_deg, const VfhPlusParams& p);

// The removal order: the chain heads one after the other, each counted as removed, until the
// target (id 0) is accessible; at most `limit` objects. Empty when the target is accessible.
std::vector<int> vfhRemovalOrder(const std::vector<ObjectXY>& objects, double radius_m,
                                 double approach_deg, int limit, const VfhPlusParams& p);

}  // namespace ortamp
