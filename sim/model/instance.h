// Problem instances: where the N cylinders stand on the shelf board. Object 0 is the target.
//
// The generator owns its random engine (no global RNG) and maps raw 64-bit draws to doubles by
// itself, so a seed gives the identical instance with any compiler, standard library or machine.
#pragma once

#include <cmath>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/model/scene_config.h"

namespace ortamp {

struct ObjectXY {
  double x_m = 0;
  double y_m = 0;
  friend bool operator==(const ObjectXY& a, const ObjectXY& b) {
    return a.x_m == b.x_m && a.y_m == b.y_m;
  }
  friend bool operator!=(const ObjectXY& a, const ObjectXY& b) { return !(a == b); }
  // Distance between two points on the board (m).
  friend double distance(const ObjectXY& a, const ObjectXY& b) {
    return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m);
  }
};

// What the certificate search found for an instance (sim/task/instance_certificate.h): a plan
// replayed through the Env that grasps the target ("certified": the actions and the episode
// seed that replay it, `ortamp play --certificate`), or "uncertified" with what the search tried.
struct Certificate {
  std::string status;  // "certified", "uncertified"; empty: none computed
  uint64_t episode_seed = 0;
  // Each action's values: object number, a_c1 (grasp base, place base), a_c2 (x, y).
  std::vector<std::array<double, 5>> actions;
  std::string note;
  bool certified() const { return status == "certified"; }
};

struct Instance {
  std::vector<ObjectXY> objects;  // world frame, on the board; [0] is the target
  uint64_t seed = 0;              // the seed it was generated from (0 when hand-made)
  // Geometric draws: the rejection-sampling attempts the generator needed; screened sets
  // (sim/task/instance_certificate.h): the candidates drawn for this index.
  int attempts = 0;
  Certificate certificate;
  int numObjects() const { return static_cast<int>(objects.size()); }
};

struct InstanceSet {
  int num_objects = 0;
  uint64_t seed = 0;
  std::vector<Instance> instances;
};

struct GeneratorOptions {
  bool require_target_blocked = true;  // every approach corridor of the target holds an obstacle
  int max_attempts = 20000;            // rejection-sampling attempts before giving up
  int max_tries_per_object = 200;      // placement tries for one object within one attempt
};

// Is object `index` reachable by the gripper along at least one approach corridor (a geometric
// test: a swept strip of the open gripper from the shelf front to the object, one per approach
// yaw)? Obstacles that stand in a strip block it; so does a side wall the strip runs into.
bool graspableByCorridor(const SceneConfig& scene, const std::vector<ObjectXY>& objects, int index);
// The same test from the geometry alone (what an agent sees in its Observation): the corridors,
// the shelf front's x, the half-width of the board (its side walls stand at +-y_half_m) and the
// objects' radius, metres.
bool graspableByCorridor(const CorridorConfig& corridor, double front_x_m, double y_half_m,
                         double radius_m, const std::vector<ObjectXY>& objects, int index);
// The strips themselves: for each approach yaw whose strip stays clear of the side walls, the
// indices of the objects that stand in it (an empty list: a clear corridor). Same arguments.
std::vector<std::vector<int>> corridorStrips(const CorridorConfig& corridor, double front_x_m,
                                             double y_half_m, double radius_m,
                                             const std::vector<ObjectXY>& objects, int index);

// Draws N objects uniformly without overlap (gap >= clearance, also to the walls). Throws
// UserError if N < 1 or the objects cannot be placed within max_attempts.
Instance generateInstance(const SceneConfig& scene, int num_objects, uint64_t seed,
                          const GeneratorOptions& options = {});

// The seed of instance `index` of the set for N objects generated from `set_seed`.
uint64_t instanceSeed(uint64_t set_seed, int num_objects, int index);

InstanceSet generateInstanceSet(const SceneConfig& scene, int num_objects, int count,
                                uint64_t set_seed, const GeneratorOptions& options = {});

// Checks an instance against the scene: at least one object, every object on the board inside
// the workspace, no two overlapping. Throws UserError naming the first problem.
void validateInstance(const SceneConfig& scene, const Instance& instance, const std::string& where);

// JSON files. Readers validate against the scene and throw UserError naming file and problem.
std::string instanceToJson(const Instance& instance);
Instance instanceFromJsonText(const SceneConfig& scene, const std::string& text,
                              const std::string& where);
Instance readInstanceFile(const SceneConfig& scene, const std::string& path);
void writeInstanceFile(const Instance& instance, const std::string& path);
std::string instanceSetToJson(const InstanceSet& set);
InstanceSet readInstanceSetFile(const SceneConfig& scene, const std::string& path);
void writeInstanceSetFile(const InstanceSet& set, const std::string& path);

// The file name of the set for N objects inside an instance folder ("n05.json").
std::string instanceSetFileName(int num_objects);

}  // namespace ortamp
