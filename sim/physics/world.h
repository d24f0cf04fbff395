// The compiled MuJoCo scene for N objects: one const mjModel shared by all threads, and per-thread
// mjData made by makeData(). The robot pose, the object positions and which object is held live
// in mjData (qpos, userdata[0]), never in the model. The model is the one `ortamp export` writes.
//
// A held object is the object's own body: updatePoses() puts its geom at the grasp pose in the
// hand (centre at the TCP, axis along the hand x), and the collision pass skips its contacts with
// the gripper that holds it but checks it against everything else, panda_link6 included (which
// MuJoCo's parent filter would hide from a geom in the hand).
//
// Thread rules: a World is immutable after construction; every method is const and may be called
// from many threads at once as long as each thread passes its own mjData.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim/model/instance.h"
#include "sim/model/robot_config.h"
#include "sim/model/scene_config.h"

namespace ortamp {

struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

struct CollisionReport {
  int penetrating_contacts = 0;  // contacts deeper than the tolerance between pairs that matter
  std::string first_pair;        // "geomA|geomB" of the first penetrating contact, for causes
  bool inCollision() const { return penetrating_contacts > 0; }
};

class World {
 public:
  // Compiles the MJCF for N objects (placed in a row until setObjects). Throws UserError.
  World(const SceneConfig& scene, int num_objects);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  const mjModel* model() const { return model_; }
  const SceneConfig& scene() const { return scene_; }
  int numObjects() const { return num_objects_; }

  MjDataPtr makeData() const;

  void setBase(mjData* d, double base_x_m) const;
  void setArm(mjData* d, const ArmQ& q_rad) const;
  void setRobot(mjData* d, const RobotConfig& c) const;
  void setGripperOpening(mjData* d, double opening_m) const;  // both fingers, 0..stroke
  void setObjects(mjData* d, const std::vector<ObjectXY>& objects) const;
  // The object carried by the gripper (an index into the objects), or -1 for none.
  void setHeldObject(mjData* d, int object) const;
  int heldObject(const mjData* d) const;

  // Kinematics of the current state, with the held object riding in the hand: after this,
  // geom poses in d are what a collision pass or a render should see.
  void updatePoses(mjData* d) const;

  // One collision pass: poses, then MuJoCo's collision detection (mj_collision), then contacts
  // counted only if deeper than `tolerance_m` (resting contacts sit at distance ~0), without the
  // held object's contacts with the gripper. Throws UserError if MuJoCo's contact buffer
  // overflowed, since the verdict would then be unreliable. Without a tolerance, the scene's
  // env.collision_tolerance_m.
  CollisionReport collide(mjData* d, double tolerance_m) const;
  CollisionReport collide(mjData* d) const { return collide(d, scene_.env.collision_tolerance_m); }

  // The same verdict as collide() (a test checks it on thousands of configurations), faster:
  // kinematics, then MuJoCo's narrow-phase functions on a fixed list of the geom pairs that
  // collide() would consider, with bounding-sphere and sphere-outside-box tests first, and a stop
  // at the first penetrating contact.
  bool inCollision(mjData* d, double tolerance_m, std::string* first_pair = nullptr) const;

  // The clearance of the current state: the smallest signed distance between any pair that
  // inCollision() checks, capped at margin_m (pairs farther apart than the margin report the
  // margin). It stops early, below -tolerance_m, at the first penetrating pair: a value below
  // -tolerance_m is a collision. `closest_pair` (if given) names the pair that set the value,
  // when it is below the margin.
  double clearance(mjData* d, double margin_m, double tolerance_m,
                   std::string* closest_pair = nullptr) const;

  // An upper bound on how far any point of the robot, or of a held object, moves relative to any
  // other body (shelf, objects, another robot link) along the straight line from a to b in
  // (base, joint) space: |dx| + sum_i |dq_i| R_i, where R_i bounds the distance of every point
  // distal to joint i from its axis (from the model's body offsets and geom bounding spheres).
  double motionBound(const RobotConfig& a, const RobotConfig& b) const;
  const std::array<double, 7>& jointReachM() const { return joint_reach_m_; }

  // Certifying a motion pair group by pair group (see ArmPlanner). A robot geom's level is the
  // number of arm joints between it and the base (0: chassis, link0; 7: link7, the hand, the
  // fingers and a held object). Group (k, m) holds the pairs of a level-k geom with a level-m
  // one, m < k, or with the world (m = -1: shelf, objects on the board); only joints m+1..k (and
  // the base when m = -1) move the two relative to each other. Pairs within one level never
  // move relative to each other during a motion and belong to no group.
  static constexpr int kMotionGroups = 36;
  static constexpr int groupIndex(int k, int m) { return k * (k + 1) / 2 + m + 1; }
  struct MotionProbe {
    double clearance_m = 0;  // the smallest over all pairs, as clearance() returns it
    std::array<double, kMotionGroups> group_clearance_m{};  // the same per group
    // [k][i], i < k: the largest distance from joint i's axis of a level-k point (geom bounding
    // spheres, a held object's included).
    std::array<std::array<double, 7>, 8> axis_reach_m{};
    // World pose of every robot geom (World's robot geom order), then of the held object:
    // position, then the row-major rotation.
    std::vector<std::array<double, 12>> geom_pose;
    int held = -1;
  };
  // Poses, then clearance(d, cap_m, exact_within_m, tolerance_m) per group, and the axis reach.
  MotionProbe probeMotion(mjData* d, double cap_m, double exact_within_m, double tolerance_m,
                          std::string* closest_pair = nullptr) const;
  // For every group, what the clearances at the ends of the straight line a..b must add up to
  // (with twice the collision tolerance) so that no pair of the group penetrates anywhere on it:
  // the smaller of two bounds.
  //  * Joint-wise: a bound on how far the group's members move relative to each other, |dx|
  //    (world groups only) + the sum over the joints i between the two levels of |dq_i| rho_i,
  //    where rho_i bounds the distance of the level-k points from axis i anywhere on the line:
  //    that distance changes only through the joints j between i and k, by at most
  //    sum |dq_j| R_j, so rho_i = min(R_i, min(reach_a, reach_b) + sum_{i<j<k} |dq_j| R_j).
  //  * Chord (world groups): a point's path stays within E of the chord between its ends, so
  //    its clearance at t is at least c_a - t D - E and c_b - (1 - t) D - E, with D the longest
  //    chord of a level-k point (from the geom poses at the ends) and E = A / 8 for A a bound on
  //    the point's acceleration along the line: A = sum_i |dq_i| (2 R_i sum_{j<i} |dq_j| +
  //    sum_{j>=i} |dq_j| R_j) (from p' = sum_i dq_i w_i x (p - o_i)). Hence D + A / 4. Far
  //    tighter for the hand on a short Cartesian step, where the joints' motions cancel.
  std::array<double, kMotionGroups> certificateBounds(const RobotConfig& a, const MotionProbe& pa,
                                                      const RobotConfig& b,
                                                      const MotionProbe& pb) const;

  // The pairs a collision pass checks with nothing held.
  size_t candidatePairs() const;
  // Whether a collision pass checks the pair of named geoms while `held` is held (-1: none).
  bool checksPair(const std::string& geom1, const std::string& geom2, int held) const;

  int geomId(const std::string& name) const;  // throws if missing
  int bodyId(const std::string& name) const;

 private:
  // A pair to check: geoms g1, g2, lower geom type first.
  struct Pair {
    int g1, g2;
    int group;       // motion group (groupIndex), kMotionGroups for a pair within one level
    int object;      // the object in the pair, or -1
    int held_group;  // the group while `object` is held
  };
  // The pass behind clearance() and probeMotion(): with `groups`, the smallest distance per
  // group (plus one slot for the pairs within a level), else one for all.
  double scanPairs(mjData* d, double cap_m, double exact_within_m, double tolerance_m,
                   double* groups, std::string* closest_pair) const;
  // Calls visit(pair) for every pair that matters in d's state, until it returns false: the
  // robot against itself, the shelf and the objects; each object against the gripper unless it
  // is the held one; the held object against the shelf and the other objects.
  // near(k) says whether object k can be close enough to matter (its pairs are skipped if not).
  template <typename Visit, typename Near>
  void forEachActivePair(const mjData* d, Visit&& visit, Near&& near) const;

  SceneConfig scene_;
  int num_objects_;
  mjModel* model_ = nullptr;
  int base_qpos_ = -1;
  std::array<int, 7> arm_qpos_{};
  std::array<int, 2> finger_qpos_{};
  int hand_body_ = -1;
  std::vector<int> object_qpos_;                 // free-joint qpos address per object
  std::vector<int> object_geom_;                 // geom id per object
  std::vector<Pair> pairs_;                      // always checked
  std::vector<std::vector<Pair>> object_pairs_;  // [object]: against the arm and the base
  std::vector<int> robot_geoms_;
  std::vector<std::vector<Pair>> gripper_pairs_;  // [object]: unless that object is held
  std::vector<std::vector<Pair>> held_pairs_;     // [object]: only while it is held
  std::array<double, 7> joint_reach_m_{};
  std::array<int, 7> arm_joint_{};               // joint ids
  std::vector<int> geom_level_;                  // per geom: its level (robot geoms), else -1
  std::array<std::vector<int>, 8> level_geoms_;  // robot geoms per level
  std::string pairName(int g1, int g2) const;
};

// Compiles MJCF text into a model; throws UserError with MuJoCo's message.
mjModel* compileMjcf(const std::string& xml, const std::string& name_for_errors);

}  // namespace ortamp
