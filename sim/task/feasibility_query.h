// The read-only feasibility query an environment hands to non-learned agents with each
// observation. It answers with the environment's own ground-truth checks, for any object
// configuration (so search-based agents can ask about hypothetical states), and never changes
// the episode. Time spent here is the agent's planning time.
//
// Thread rules: valid until the next Env::step or Env::reset; use from the agent's thread only.
#pragma once

#include <vector>

#include "sim/model/instance.h"
#include "sim/model/scene_config.h"

namespace ortamp {

class FeasibilityQuery {
 public:
  virtual ~FeasibilityQuery() = default;
  // objects: positions by instance id. base_x_m: where the base stands for the check.
  virtual bool canGrasp(const std::vector<ObjectXY>& objects, int id, double base_x_m) = 0;
  // Place `id`, already in the hand, at `spot` (the board otherwise as in `objects`).
  virtual bool canPlace(const std::vector<ObjectXY>& objects, int id, const ObjectXY& spot,
                        double base_x_m) = 0;
  // Grasp `id` where it stands, then place it at `spot`, with the base at base_x_m for both.
  virtual bool canRelocate(const std::vector<ObjectXY>& objects, int id, const ObjectXY& spot,
                           double base_x_m) = 0;
  // Cheap geometric test: inside the workspace and clear of all other objects.
  virtual bool spotIsFree(const std::vector<ObjectXY>& objects, int id,
                          const ObjectXY& spot) const = 0;
  // How many canGrasp, canPlace and canRelocate calls this episode (spotIsFree is free).
  virtual int queries() const = 0;
  // The scene the checks run in (geometry, rail, action ranges).
  virtual const SceneConfig& scene() const = 0;
};

}  // namespace ortamp
