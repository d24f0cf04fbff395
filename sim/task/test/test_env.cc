// The environment: a scripted episode, each failure type, determinism, numbering, bad actions,
// and the recorded motions replayed against MuJoCo.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "sim/common/errors.h"
#include "sim/task/env.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;

Instance oneBlocker() {
  return readInstanceFile(defaultScene(),
                          std::string(ORTAMP_SOURCE_DIR) + "/tests/data/one_blocker_instance.json");
}

Action relocate(int k, double bg, double bp, double px, double py) {
  Action a;
  a.object = k;
  a.base = {bg, bp};
  a.place = {px, py};
  return a;
}
Action graspTarget(double bg) { return relocate(0, bg, 0, 0, 0); }

class EnvTest : public ::testing::Test {
 protected:
  EnvTest()
      : scene_(defaultScene()), world_(std::make_shared<const World>(scene_, 2)), env_(world_) {}
  SceneConfig scene_;
  std::shared_ptr<const World> world_;
  Env env_;
};

TEST_F(EnvTest, RelocatingTheBlockerThenGraspingTheTargetSucceeds) {
  env_.reset(oneBlocker(), 0);
  // The blocker stands right in front of the target: grasping the target first must fail (ii).
  StepResult first = env_.step(graspTarget(0.7));
  EXPECT_EQ(first.info.failure, Failure::kGrasp) << first.info.cause;
  EXPECT_FALSE(first.terminated);

  env_.reset(oneBlocker(), 0);
  const StepResult r1 = env_.step(relocate(1, 0.7, 0.7, 0.5, 0.8));
  ASSERT_EQ(r1.info.failure, Failure::kNone) << r1.info.cause;
  EXPECT_EQ(r1.reward, scene_.env.reward_relocation);
  EXPECT_FALSE(r1.terminated);
  EXPECT_EQ(r1.info.relocated, 1);
  for (SubActionOutcome o : r1.info.sub_actions) EXPECT_EQ(o, SubActionOutcome::kOk);
  const ObjectXY spot = env_.placeCommand(0.5, 0.8);
  EXPECT_EQ(env_.objects()[1].x_m, spot.x_m);
  EXPECT_EQ(env_.objects()[1].y_m, spot.y_m);
  EXPECT_EQ(env_.objects()[0].x_m, 1.0);  // the target did not move

  const StepResult r2 = env_.step(graspTarget(0.7));
  ASSERT_EQ(r2.info.failure, Failure::kNone) << r2.info.cause;
  EXPECT_TRUE(r2.terminated);
  EXPECT_FALSE(r2.truncated);
  EXPECT_EQ(r2.reward, scene_.env.reward_success);
  EXPECT_EQ(r2.info.sub_actions[2], SubActionOutcome::kSkipped);
  EXPECT_THROW(env_.step(graspTarget(0.7)), UserError) << "stepping a finished episode";
}

// Runs one step from the fresh instance and checks it failed with `want` leaving all as it was.
void expectFailure(Env& env, const Action& a, Failure want, const std::string& cause_part) {
  const Observation before = env.reset(oneBlocker(), 0);
  const StepResult r = env.step(a);
  EXPECT_EQ(r.info.failure, want) << failureCode(r.info.failure) << ": " << r.info.cause;
  EXPECT_NE(r.info.cause.find(cause_part), std::string::npos) << r.info.cause;
  EXPECT_EQ(r.observation.positions[0].x_m, before.positions[0].x_m);
  EXPECT_EQ(r.observation.positions[1].x_m, before.positions[1].x_m);
  EXPECT_EQ(r.observation.positions[1].y_m, before.positions[1].y_m);
  EXPECT_EQ(r.observation.base_x_m, before.base_x_m);
  EXPECT_EQ(r.info.relocated, 0);
}

TEST_F(EnvTest, EachFailureTypeHasAScriptedCaseAndChangesNothing) {
  // (i) driving into the shelf: the command range ends past the rail.
  expectFailure(env_, relocate(1, 1.0, 0.0, 0.5, 0.8), Failure::kBaseForGrasp, "chassis");
  // (ii) the target is blocked by the obstacle in front of it.
  expectFailure(env_, graspTarget(0.7), Failure::kGrasp,
                "approach line at yaw 0 deg: collision object_1|");
  // (iii) grasp fine, then the base is told to drive into the shelf for relocating.
  expectFailure(env_, relocate(1, 0.7, 1.0, 0.5, 0.8), Failure::kBaseForPlace, "chassis");
  // (iv) the relocation spot is on top of the target (at (1.0, 0.05)): invert the place mapping
  // with the ranges the observation reports.
  const Observation o = env_.reset(oneBlocker(), 0);
  const double ux = 2 * (1.0 - o.place_x_min_m) / (o.place_x_max_m - o.place_x_min_m) - 1;
  const double uy = 2 * (0.05 - o.place_y_min_m) / (o.place_y_max_m - o.place_y_min_m) - 1;
  const ObjectXY spot = env_.placeCommand(ux, uy);
  EXPECT_NEAR(spot.x_m, 1.0, 1e-12);
  EXPECT_NEAR(spot.y_m, 0.05, 1e-12);
  expectFailure(env_, relocate(1, 0.7, 0.7, ux, uy), Failure::kPlace, "overlaps object 0");
}

TEST_F(EnvTest, MotionsOfAStepThatFailsLaterAreMarkedNotExecuted) {
  env_.setRecordMotions(true);
  env_.reset(oneBlocker(), 0);
  // (i) and (ii) pass, (iii) drives into the shelf: the checked motions of (i) and (ii) come
  // back, marked as not executed, since the step changed nothing.
  const StepResult r = env_.step(relocate(1, 0.7, 1.0, 0.5, 0.8));
  ASSERT_EQ(r.info.failure, Failure::kBaseForPlace) << r.info.cause;
  ASSERT_EQ(r.info.segments.size(), 6u);
  for (const Segment& seg : r.info.segments) EXPECT_FALSE(seg.executed) << seg.phase;
  const StepResult ok = env_.step(relocate(1, 0.7, 0.7, 0.5, 0.8));
  ASSERT_EQ(ok.info.failure, Failure::kNone) << ok.info.cause;
  for (const Segment& seg : ok.info.segments) EXPECT_TRUE(seg.executed) << seg.phase;
}

TEST_F(EnvTest, QueriesGiveTheVerdictsOfTheNextStep) {
  // The query plans with the seeds the step will use: what it accepts, the step accepts.
  const Observation o = env_.reset(oneBlocker(), 5);
  const ObjectXY spot = env_.placeCommand(0.5, 0.8);
  const double base = env_.baseCommand(0.7);
  const bool query = o.query->canRelocate(env_.objects(), 1, spot, base);
  const StepResult r = env_.step(relocate(1, 0.7, 0.7, 0.5, 0.8));
  EXPECT_EQ(query, r.info.failure == Failure::kNone) << r.info.cause;
  EXPECT_TRUE(query);
}

TEST_F(EnvTest, FailurePenaltiesAreOrderedAndTruncationAtMaxActions) {
  const EnvConfig& e = scene_.env;
  EXPECT_LT(e.reward_fail_i, e.reward_fail_ii);
  EXPECT_LT(e.reward_fail_ii, e.reward_fail_iii);
  EXPECT_LT(e.reward_fail_iii, e.reward_fail_iv);
  EXPECT_LT(e.reward_fail_iv, 0);
  env_.reset(oneBlocker(), 0);
  EXPECT_EQ(env_.maxActions(), 2) << "M_a = N by default";
  const StepResult a = env_.step(relocate(1, 1.0, 0.0, 0.5, 0.8));
  EXPECT_EQ(a.reward, e.reward_fail_i);
  EXPECT_FALSE(a.truncated);
  const StepResult b = env_.step(relocate(1, 1.0, 0.0, 0.5, 0.8));
  EXPECT_TRUE(b.truncated);
  EXPECT_FALSE(b.terminated);
  EXPECT_EQ(b.reward, e.reward_fail_i + e.reward_truncation);
  EXPECT_TRUE(env_.done());
}

TEST_F(EnvTest, BadActionsAreUserErrorsAndLeaveTheStateUnchanged) {
  EXPECT_THROW(env_.step(graspTarget(0.7)), UserError) << "before reset";
  env_.reset(oneBlocker(), 0);
  const auto bad = [&](const Action& a, const std::string& needle) {
    testing_support::expectUserError([&] { env_.step(a); }, needle);
    EXPECT_EQ(env_.observe().actions_taken, 0);
    EXPECT_EQ(env_.objects()[1].x_m, 0.9);
  };
  bad(relocate(2, 0, 0, 0, 0), "out of range");
  bad(relocate(-1, 0, 0, 0, 0), "out of range");
  bad(relocate(1, std::nan(""), 0, 0, 0), "not finite");
  bad(relocate(1, 0, INFINITY, 0, 0), "not finite");
  bad(relocate(1, 0, 0, 1.0001, 0), "outside [-1, 1]");
  bad(relocate(1, 0, 0, 0, -1.5), "outside [-1, 1]");
  // Instances that do not fit the world.
  Instance three = oneBlocker();
  three.objects.push_back({1.1, -0.2});
  EXPECT_THROW(env_.reset(three, 0), UserError);
}

TEST_F(EnvTest, ObservationIsNormalisedAndNumberedNearestFirst) {
  auto world = std::make_shared<const World>(scene_, 4);
  Env env(world);
  Instance inst;
  inst.objects = {{1.1, 0.0}, {1.15, 0.3}, {0.85, -0.1}, {1.0, 0.2}};
  const Observation o = env.reset(inst, 0);
  ASSERT_EQ(o.state.size(), 8u);
  EXPECT_EQ(o.ids, (std::vector<int>{0, 2, 3, 1}));
  for (float v : o.state) {
    EXPECT_GE(v, -1.f);
    EXPECT_LE(v, 1.f);
  }
  // Target x = 1.1 in [0.8, 1.2] -> 0.5; y = 0 -> 0.
  EXPECT_NEAR(o.state[0], 0.5, 1e-6);
  EXPECT_NEAR(o.state[1], 0.0, 1e-6);
  EXPECT_NEAR(o.state[2], 2 * (0.85 - 0.8) / 0.4 - 1, 1e-6);
}

// Everything observable about a step, for bitwise comparison.
std::string fingerprint(const StepResult& r) {
  std::string s = std::to_string(r.reward) + failureCode(r.info.failure) + r.info.cause;
  for (const ObjectXY& p : r.observation.positions) {
    s.append(reinterpret_cast<const char*>(&p.x_m), sizeof(double));
    s.append(reinterpret_cast<const char*>(&p.y_m), sizeof(double));
  }
  for (const Segment& seg : r.info.segments)
    for (const RobotConfig& c : seg.path) {
      s.append(reinterpret_cast<const char*>(&c.base_x_m), sizeof(double));
      s.append(reinterpret_cast<const char*>(c.arm_q_rad.data()), 7 * sizeof(double));
    }
  return s;
}

std::vector<std::string> runEpisode(const std::shared_ptr<const World>& world, const Instance& inst,
                                    uint64_t seed, const std::vector<Action>& actions) {
  Env env(world);
  env.setRecordMotions(true);
  env.reset(inst, seed);
  std::vector<std::string> out;
  for (const Action& a : actions) {
    if (env.done()) break;
    out.push_back(fingerprint(env.step(a)));
  }
  return out;
}

TEST(EnvDeterminism, SameInstanceActionsAndSeedGiveIdenticalStepsOnAnyThread) {
  const SceneConfig scene = defaultScene();
  const InstanceSet set =
      readInstanceSetFile(scene, std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/n05.json");
  auto world = std::make_shared<const World>(scene, 5);
  std::vector<Action> actions;
  for (int k = 0; k < 5; ++k)
    actions.push_back(relocate(1 + k % 4, -0.2 + 0.1 * k, 0.1 * k, 0.9 - 0.3 * k, -0.8 + 0.4 * k));
  const auto serial = runEpisode(world, set.instances[3], 7, actions);
  std::vector<std::string> threaded[2];
  std::thread t0([&] { threaded[0] = runEpisode(world, set.instances[3], 7, actions); });
  std::thread t1([&] { threaded[1] = runEpisode(world, set.instances[3], 7, actions); });
  t0.join();
  t1.join();
  EXPECT_EQ(serial, threaded[0]);
  EXPECT_EQ(serial, threaded[1]);

  // Steps that pass all checks, so the comparison covers planned motions too.
  auto small = std::make_shared<const World>(scene, 2);
  const std::vector<Action> script = {relocate(1, 0.7, 0.7, 0.5, 0.8), graspTarget(0.7)};
  const auto once = runEpisode(small, oneBlocker(), 3, script);
  std::vector<std::string> twice[2];
  std::thread u0([&] { twice[0] = runEpisode(small, oneBlocker(), 3, script); });
  std::thread u1([&] { twice[1] = runEpisode(small, oneBlocker(), 3, script); });
  u0.join();
  u1.join();
  ASSERT_EQ(once.size(), 2u);
  EXPECT_GT(once[0].size(), 64u * 100) << "the fingerprint holds the recorded waypoints";
  EXPECT_EQ(once, twice[0]);
  EXPECT_EQ(once, twice[1]);
}

TEST_F(EnvTest, RecordedMotionsAreDenseAndCollisionFreeWhenReplayedInMuJoCo) {
  env_.setRecordMotions(true);
  env_.reset(oneBlocker(), 0);
  std::vector<ObjectXY> objects = env_.objects();
  const StepResult r1 = env_.step(relocate(1, 0.7, 0.7, 0.5, 0.8));
  const StepResult r2 = env_.step(graspTarget(0.7));
  ASSERT_TRUE(r2.terminated) << r2.info.cause;
  const ObjectXY spot = env_.placeCommand(0.5, 0.8);

  // Replay with MuJoCo's own kinematics, independent of the planner's: poses from mj_kinematics,
  // gripper travel from the hand and finger-pad geoms.
  MjDataPtr d = world_->makeData();
  const mjModel* m = world_->model();
  const int pads[2] = {m->body_geomadr[world_->bodyId("panda_leftfinger")],
                       m->body_geomadr[world_->bodyId("panda_rightfinger")]};
  int waypoints = 0;
  double worst_step = 0;
  for (const StepResult* r : {&r1, &r2}) {
    ASSERT_FALSE(r->info.segments.empty());
    for (const Segment& seg : r->info.segments) {
      // Where the object stands: placed once (iv) lets it go.
      if (seg.sub_action == "iv" && seg.held < 0) objects[seg.object] = spot;
      world_->setObjects(d.get(), objects);
      world_->setHeldObject(d.get(), seg.held);
      world_->setGripperOpening(
          d.get(), seg.held >= 0 ? 2 * scene_.object.radius_m : scene_.gripper.pregrasp_opening_m);
      std::vector<Eigen::Vector3d> prev;
      for (const RobotConfig& w : seg.path) {
        world_->setRobot(d.get(), w);
        const CollisionReport c = world_->collide(d.get());
        ASSERT_FALSE(c.inCollision()) << seg.sub_action << " " << seg.phase << ": " << c.first_pair;
        std::vector<Eigen::Vector3d> now;
        for (int g : pads)
          now.emplace_back(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
        if (!prev.empty())
          for (size_t i = 0; i < now.size(); ++i)
            worst_step = std::max(worst_step, (now[i] - prev[i]).norm());
        prev = now;
        ++waypoints;
      }
    }
  }
  EXPECT_GT(waypoints, 100);
  EXPECT_LE(worst_step, scene_.env.waypoint_spacing_m + 1e-9) << "finger pads moved too far";
}

}  // namespace
}  // namespace ortamp
