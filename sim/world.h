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

#include "sim/instance.h"
#include "sim/robot_config.h"
#include "sim/scene_config.h"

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
  };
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
  std::string pairName(int g1, int g2) const;
};

// Compiles MJCF text into a model; throws UserError with MuJoCo's message.
mjModel* compileMjcf(const std::string& xml, const std::string& name_for_errors);

}  // namespace ortamp
