// The Gym-like OR-TAMP environment (Gymnasium's meanings of terminated and truncated).
//
//   Observation reset(instance, seed);
//   StepResult step(action);
//
// One step runs the sub-actions (i) move the base for grasping, (ii) grasp the object, (iii) move
// the base for relocating, (iv) place it, in order, and stops at the first failure. For a_d = 0
// (the target) only (i) and (ii) run, and success ends the episode. A failed step changes
// nothing: the objects and the base stay where they were. A step that relocates an object leaves
// the base where (iv) placed it.
//
// Numbering (paper, Sec. 3.2.1): the N-1 objects other than the target are numbered 1..N-1 by
// their distance to the robot (the arm's base at the nominal base pose, in the board plane),
// nearest first, and renumbered after every change; ties go to the lower instance id.
//
// Thread rules: an Env owns its mjData and feasibility checker; use one per thread. The World may
// be shared between Envs.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/model/instance.h"
#include "sim/motion/motion.h"
#include "sim/physics/world.h"
#include "sim/task/feasibility.h"
#include "sim/task/feasibility_query.h"
#include "sim/task/grasp_sweep.h"

namespace ortamp {

// {a_d, a_c1[2], a_c2[2]}: which object (0 = the target, k = obstacle k in the current
// numbering), base position for grasping and for relocating, the relocation spot (x, y). The
// continuous values live in [-1, 1]; values outside are rejected (agents squash their outputs).
struct Action {
  int object = 0;
  std::array<double, 2> base{0, 0};   // a_c1: [grasp, relocate]
  std::array<double, 2> place{0, 0};  // a_c2: [x, y]
};

struct Observation {
  std::vector<float> state;  // 2N values in [-1, 1]: target (x, y), then obstacles by numbering
  // The structured view, in the same order as `state` (target first, then numbering):
  std::vector<int> ids;             // instance id of each entry
  std::vector<ObjectXY> positions;  // metres, world frame
  double object_radius_m = 0;
  double object_clearance_m = 0;  // centres of two objects stand >= 2 r + this apart (place check)
  double workspace_x_min_m = 0, workspace_x_max_m = 0, workspace_y_min_m = 0, workspace_y_max_m = 0;
  double base_x_m = 0;
  int actions_taken = 0;
  int max_actions = 0;
  double base_nominal_x_m = 0;
  ObjectXY robot_reference;  // the point objects are numbered from (arm base at nominal pose)
  // The gripper's approach corridors (the scene's), for graspableByCorridor on `positions` with
  // workspace_x_min_m (the shelf front), workspace_y_max_m and object_radius_m.
  CorridorConfig approach_corridor;
  // The open gripper's footprint along an approach line (the scene's gripper), for
  // graspableBySweep with the same arguments: sim/task/grasp_sweep.h.
  GraspSweep grasp_sweep;
  // The action mapping, so agents can aim: [-1, 1] -> metres.
  double base_command_min_m = 0, base_command_max_m = 0;
  // The base's rail limits (the far one keeps the chassis its gap from the shelf): a base
  // command outside them fails sub-action (i) or (iii).
  double base_x_min_m = 0, base_x_max_m = 0;
  double place_x_min_m = 0, place_x_max_m = 0, place_y_min_m = 0, place_y_max_m = 0;
  // Ground-truth checks for non-learned agents (owned by the Env; valid until the next step).
  FeasibilityQuery* query = nullptr;
};

enum class Failure { kNone, kBaseForGrasp, kGrasp, kBaseForPlace, kPlace };
const char* failureCode(Failure f);  // null-equivalent "" for kNone, else "i", "ii", "iii", "iv"

enum class SubActionOutcome { kSkipped, kOk, kFailed };
const char* outcomeName(SubActionOutcome o);

struct StepInfo {
  Failure failure = Failure::kNone;
  std::string cause;                              // why it failed (empty on success)
  std::array<SubActionOutcome, 4> sub_actions{};  // (i)..(iv)
  int object_id = -1;                             // instance id the action chose
  int relocated = 0;                              // relocations so far in the episode
  double env_seconds = 0;                         // wall time the environment spent on the step
  int collision_checks = 0;
  int ik_solves = 0;
  std::vector<Segment> segments;  // accepted motions (when recording)
};

struct StepResult {
  Observation observation;
  double reward = 0;
  bool terminated = false;  // the target was grasped
  bool truncated = false;   // the action count reached M_a
  StepInfo info;
};

class Env {
 public:
  explicit Env(std::shared_ptr<const World> world);
  Env(const Env&) = delete;  // the query refers to this environment's checker
  Env& operator=(const Env&) = delete;

  // Starts an episode. The seed drives the planners (RRT-Connect) of every step; the same
  // instance, actions and seed give identical results. Throws UserError if the instance does
  // not match the world's N or the scene.
  Observation reset(const Instance& instance, uint64_t seed);
  // Generates the instance from the seed (GeneratorOptions defaults), then as above.
  Observation reset(uint64_t seed);

  // Throws UserError (the state unchanged) for: no episode, a finished episode, a_d out of
  // range, NaN or infinite values, continuous values outside [-1, 1].
  StepResult step(const Action& action);
  // The checks step() starts with, alone: throws the UserError step() would, changes nothing
  // (a vector of environments checks every action before it steps any).
  void checkAction(const Action& action) const;

  // Keep every accepted motion in StepInfo::segments (off by default: it allocates).
  void setRecordMotions(bool on) { record_motions_ = on; }

  // The metric meaning of an action's continuous values (agents invert it with
  // sim/task/observation_view.h, from the ranges in the observation).
  double baseCommand(double u) const;
  ObjectXY placeCommand(double ux, double uy) const;

  const World& world() const { return *world_; }
  const std::vector<ObjectXY>& objects() const { return objects_; }  // by instance id
  double baseX() const { return base_x_; }
  int numObjects() const { return world_->numObjects(); }
  int maxActions() const { return max_actions_; }
  bool done() const { return done_; }
  Observation observe() const;
  // Instance ids in numbering order (target first): nearest to robotReference() first.
  std::vector<int> numbering() const;
  // The arm's mount with the base at its nominal pose: where "near the robot" is measured from.
  ObjectXY robotReference() const;

 private:
  class Query : public FeasibilityQuery {
   public:
    // Shares the environment's checker: queries run between steps, never during one.
    Query(FeasibilityChecker& checker, const Env& env) : checker_(checker), env_(env) {}
    bool canGrasp(const std::vector<ObjectXY>& objects, int id, double base_x_m) override;
    bool canPlace(const std::vector<ObjectXY>& objects, int id, const ObjectXY& spot,
                  double base_x_m) override;
    bool canRelocate(const std::vector<ObjectXY>& objects, int id, const ObjectXY& spot,
                     double base_x_m) override;
    bool spotIsFree(const std::vector<ObjectXY>& objects, int id,
                    const ObjectXY& spot) const override;
    int queries() const override { return queries_; }
    const SceneConfig& scene() const override { return checker_.world().scene(); }
    void resetCount() { queries_ = 0; }

   private:
    FeasibilityChecker& checker_;
    const Env& env_;
    int queries_ = 0;
  };

  // The planner seed of sub-action `sub` (2: grasp, 4: place) of the coming step.
  uint64_t stepSeed(int sub) const;

  std::shared_ptr<const World> world_;
  FeasibilityChecker checker_;
  std::unique_ptr<Query> query_;
  std::vector<ObjectXY> objects_;
  double base_x_ = 0;
  uint64_t seed_ = 0;
  int step_index_ = 0;
  int relocated_ = 0;
  int max_actions_ = 0;
  bool started_ = false;
  bool done_ = false;
  bool record_motions_ = false;
};

}  // namespace ortamp
