#include "sim/task/env.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "sim/common/errors.h"
#include "sim/common/random.h"

namespace ortamp {
namespace {

uint64_t stepSeed(uint64_t episode_seed, int step, int sub) {
  return splitmixFinalize(episode_seed * 0x9e3779b97f4a7c15ULL +
                          static_cast<uint64_t>(step) * 1000003ULL + static_cast<uint64_t>(sub));
}

void checkUnit(double v, const char* name) {
  if (!std::isfinite(v)) throw UserError(std::string("action ") + name + " is not finite");
  if (v < -1.0 || v > 1.0)
    throw UserError(std::string("action ") + name + " = " + std::to_string(v) +
                    " is outside [-1, 1] (agents must squash their outputs)");
}

float normalize(double v, double lo, double hi) {
  return static_cast<float>(2.0 * (v - lo) / (hi - lo) - 1.0);
}

}  // namespace

const char* failureCode(Failure f) {
  switch (f) {
    case Failure::kBaseForGrasp:
      return "i";
    case Failure::kGrasp:
      return "ii";
    case Failure::kBaseForPlace:
      return "iii";
    case Failure::kPlace:
      return "iv";
    case Failure::kNone:
      break;
  }
  return "";
}

const char* outcomeName(SubActionOutcome o) {
  switch (o) {
    case SubActionOutcome::kOk:
      return "ok";
    case SubActionOutcome::kFailed:
      return "failed";
    case SubActionOutcome::kSkipped:
      break;
  }
  return "skipped";
}

Env::Env(std::shared_ptr<const World> world)
    : world_(std::move(world)),
      checker_(*world_),
      query_(std::make_unique<Query>(checker_, *this)) {}

// Queries plan with the seeds the next step will use, so an action the query accepts for the
// current board is accepted by the step too.
bool Env::Query::canGrasp(const std::vector<ObjectXY>& objects, int id, double base_x_m) {
  ++queries_;
  return checker_.grasp(objects, id, BasePose{base_x_m}, env_.stepSeed(2)).ok;
}

bool Env::Query::canPlace(const std::vector<ObjectXY>& objects, int id, const ObjectXY& spot,
                          double base_x_m) {
  ++queries_;
  return checker_.place(objects, id, spot, BasePose{base_x_m}, env_.stepSeed(4)).ok;
}

bool Env::Query::canRelocate(const std::vector<ObjectXY>& objects, int id, const ObjectXY& spot,
                             double base_x_m) {
  ++queries_;
  if (!checker_.spotIsFree(objects, id, spot, nullptr)) return false;
  const BasePose base{base_x_m};
  return checker_.grasp(objects, id, base, env_.stepSeed(2)).ok &&
         checker_.place(objects, id, spot, base, env_.stepSeed(4)).ok;
}

uint64_t Env::stepSeed(int sub) const { return ortamp::stepSeed(seed_, step_index_, sub); }

bool Env::Query::spotIsFree(const std::vector<ObjectXY>& objects, int id,
                            const ObjectXY& spot) const {
  return checker_.spotIsFree(objects, id, spot, nullptr);
}

Observation Env::reset(const Instance& instance, uint64_t seed) {
  if (instance.numObjects() != world_->numObjects())
    throw UserError("the instance has " + std::to_string(instance.numObjects()) +
                    " objects, the environment " + std::to_string(world_->numObjects()));
  validateInstance(world_->scene(), instance, "instance");
  objects_ = instance.objects;
  base_x_ = world_->scene().base.x_nominal_m;
  seed_ = seed;
  step_index_ = 0;
  relocated_ = 0;
  const int configured = world_->scene().env.max_actions;
  max_actions_ = configured > 0 ? configured : world_->numObjects();
  started_ = true;
  done_ = false;
  query_->resetCount();
  return observe();
}

Observation Env::reset(uint64_t seed) {
  return reset(generateInstance(world_->scene(), world_->numObjects(), seed), seed);
}

double Env::baseCommand(double u) const {
  const EnvConfig& e = world_->scene().env;
  return e.base_command_min_m + 0.5 * (u + 1.0) * (e.base_command_max_m - e.base_command_min_m);
}

ObjectXY Env::placeCommand(double ux, double uy) const {
  // Onto the part of the board where an object fits with its clearance to the walls.
  const SceneConfig& s = world_->scene();
  const double m = s.object.radius_m + s.object.clearance_m;
  const double x0 = s.workspaceXMin() + m, x1 = s.workspaceXMax() - m;
  const double y0 = s.workspaceYMin() + m, y1 = s.workspaceYMax() - m;
  return {x0 + 0.5 * (ux + 1.0) * (x1 - x0), y0 + 0.5 * (uy + 1.0) * (y1 - y0)};
}

ObjectXY Env::robotReference() const {
  const SceneConfig& s = world_->scene();
  return {s.base.x_nominal_m + s.arm.mount_in_base_m[0], s.arm.mount_in_base_m[1]};
}

std::vector<int> Env::numbering() const {
  const ObjectXY robot = robotReference();
  std::vector<int> order(objects_.size() - 1);
  std::iota(order.begin(), order.end(), 1);
  std::vector<double> dist(objects_.size());
  for (size_t i = 0; i < objects_.size(); ++i) dist[i] = distance(objects_[i], robot);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dist[a] < dist[b]; });
  order.insert(order.begin(), 0);
  return order;
}

Observation Env::observe() const {
  const SceneConfig& s = world_->scene();
  Observation o;
  o.ids = numbering();
  o.object_radius_m = s.object.radius_m;
  o.object_clearance_m = s.object.clearance_m;
  o.workspace_x_min_m = s.workspaceXMin();
  o.workspace_x_max_m = s.workspaceXMax();
  o.workspace_y_min_m = s.workspaceYMin();
  o.workspace_y_max_m = s.workspaceYMax();
  o.base_x_m = base_x_;
  o.actions_taken = step_index_;
  o.max_actions = max_actions_;
  o.base_nominal_x_m = s.base.x_nominal_m;
  o.robot_reference = robotReference();
  o.approach_corridor = s.corridor;
  o.grasp_sweep = graspSweepOf(s.gripper);
  o.base_command_min_m = s.env.base_command_min_m;
  o.base_command_max_m = s.env.base_command_max_m;
  o.base_x_min_m = s.base.x_min_m;
  o.base_x_max_m = s.base.x_max_m;
  const ObjectXY lo = placeCommand(-1, -1), hi = placeCommand(1, 1);
  o.place_x_min_m = lo.x_m;
  o.place_y_min_m = lo.y_m;
  o.place_x_max_m = hi.x_m;
  o.place_y_max_m = hi.y_m;
  o.query = query_.get();
  o.state.reserve(2 * o.ids.size());
  for (int id : o.ids) {
    const ObjectXY& p = objects_[id];
    o.positions.push_back(p);
    o.state.push_back(normalize(p.x_m, o.workspace_x_min_m, o.workspace_x_max_m));
    o.state.push_back(normalize(p.y_m, o.workspace_y_min_m, o.workspace_y_max_m));
  }
  return o;
}

void Env::checkAction(const Action& a) const {
  if (!started_) throw UserError("step before reset");
  if (done_) throw UserError("the episode has ended; call reset");
  const int n = world_->numObjects();
  if (a.object < 0 || a.object >= n)
    throw UserError("action object " + std::to_string(a.object) + " is out of range 0.." +
                    std::to_string(n - 1));
  checkUnit(a.base[0], "base_grasp");
  checkUnit(a.base[1], "base_place");
  checkUnit(a.place[0], "place_x");
  checkUnit(a.place[1], "place_y");
}

StepResult Env::step(const Action& a) {
  checkAction(a);

  const auto t0 = std::chrono::steady_clock::now();
  const EnvConfig& e = world_->scene().env;
  StepResult r;
  StepInfo& info = r.info;
  const int id = numbering()[a.object];
  info.object_id = id;
  const double base_grasp = baseCommand(a.base[0]);
  const bool target = a.object == 0;
  const auto absorb = [&](Verdict&& v, int index, Failure failure, const char* sub) {
    info.collision_checks += v.collision_checks;
    info.ik_solves += v.ik_solves;
    info.sub_actions[index] = v.ok ? SubActionOutcome::kOk : SubActionOutcome::kFailed;
    if (!v.ok) {
      info.failure = failure;
      info.cause = v.cause;
    } else if (record_motions_) {
      for (Segment& seg : v.segments) {
        seg.step = step_index_;
        seg.sub_action = sub;
        if (seg.object < 0) seg.object = id;
        info.segments.push_back(std::move(seg));
      }
    }
    return v.ok;
  };

  bool ok = absorb(checker_.baseMove(objects_, -1, BasePose{base_x_}, BasePose{base_grasp}), 0,
                   Failure::kBaseForGrasp, "i") &&
            absorb(checker_.grasp(objects_, id, BasePose{base_grasp}, stepSeed(2)), 1,
                   Failure::kGrasp, "ii");
  ObjectXY spot{};
  double base_place = base_grasp;
  if (ok && !target) {
    base_place = baseCommand(a.base[1]);
    spot = placeCommand(a.place[0], a.place[1]);
    ok = absorb(checker_.baseMove(objects_, id, BasePose{base_grasp}, BasePose{base_place}), 2,
                Failure::kBaseForPlace, "iii") &&
         absorb(checker_.place(objects_, id, spot, BasePose{base_place}, stepSeed(4)), 3,
                Failure::kPlace, "iv");
  }
  // The motions of the sub-actions before a failure were checked, but the step changed nothing.
  if (!ok)
    for (Segment& seg : info.segments) seg.executed = false;

  switch (info.failure) {
    case Failure::kNone:
      r.reward = target ? e.reward_success : e.reward_relocation;
      break;
    case Failure::kBaseForGrasp:
      r.reward = e.reward_fail_i;
      break;
    case Failure::kGrasp:
      r.reward = e.reward_fail_ii;
      break;
    case Failure::kBaseForPlace:
      r.reward = e.reward_fail_iii;
      break;
    case Failure::kPlace:
      r.reward = e.reward_fail_iv;
      break;
  }
  if (ok && target) {
    r.terminated = true;
  } else if (ok) {
    objects_[id] = spot;
    base_x_ = base_place;
    ++relocated_;
  }
  ++step_index_;
  if (!r.terminated && step_index_ >= max_actions_) {
    r.truncated = true;
    r.reward += e.reward_truncation;
  }
  done_ = r.terminated || r.truncated;
  info.relocated = relocated_;
  r.observation = observe();
  info.env_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace ortamp
