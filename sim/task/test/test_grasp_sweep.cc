// The gripper's swept footprint (sim/task/grasp_sweep.h): its size from the scene's gripper, and
// which objects it meets, against hand-computed cases beside the corridor rule's verdicts and the
// environment's own grasp check.
#include "sim/task/grasp_sweep.h"

#include <gtest/gtest.h>

#include <vector>

#include "sim/model/instance.h"
#include "sim/physics/world.h"
#include "sim/task/env.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;

TEST(GraspSweep, TheFootprintIsTheScenesGripperAtThePreGraspOpening) {
  const GraspSweep s = graspSweepOf(defaultScene().gripper);
  // Linkage 72 mm either side; knuckles 74.5 mm at the full 85 mm stroke, 2.5 mm further in at
  // the 80 mm pre-grasp opening: 72 mm too.
  EXPECT_NEAR(s.wide_half_m, 0.072, 1e-12);
  EXPECT_NEAR(s.wide_front_m, 0.02, 1e-12);  // the knuckles' near end behind the TCP
  // Pads at 40 mm either side, fingers 15 mm thick.
  EXPECT_NEAR(s.finger_half_m, 0.055, 1e-12);
  EXPECT_NEAR(s.finger_tip_m, 0.0187, 1e-12);
}

class SweptStrips : public ::testing::Test {
 protected:
  const SceneConfig scene_ = defaultScene();
  const GraspSweep sweep_ = graspSweepOf(scene_.gripper);
  const double front_ = scene_.shelf.front_x_m;

  std::vector<std::vector<int>> strips(const std::vector<ObjectXY>& objects, int index) const {
    return sweptStrips(scene_.corridor, sweep_, front_, scene_.workspaceYMax(),
                       scene_.object.radius_m, objects, index);
  }
  bool sweepOpen(const std::vector<ObjectXY>& objects, int index) const {
    return graspableBySweep(scene_.corridor, sweep_, front_, scene_.workspaceYMax(),
                            scene_.object.radius_m, objects, index);
  }
};

TEST_F(SweptStrips, NeighboursTheCorridorRuleLetsPassMeetTheKnucklesOnTheWayIn) {
  ASSERT_EQ(scene_.corridor.yaws().size(), 5u);  // -30, -15, 0, 15, 30 degrees
  // Two obstacles 0.15 m in front of the target, 0.10 m either side of its line: outside the
  // corridor rule's 0.06 + 0.035 m, so its yaw-0 strip is clear; inside the knuckles' 0.072 +
  // 0.035 m, so the sweep meets both at yaw 0. At +-15 degrees the obstacle on that side is
  // |0.15 sin 15 - 0.10 cos 15| = 0.058 m off the line and at +-30 degrees 0.012 m: every yaw.
  const std::vector<ObjectXY> pair{
      {front_ + 0.3, 0.0}, {front_ + 0.15, 0.10}, {front_ + 0.15, -0.10}};
  EXPECT_TRUE(graspableByCorridor(scene_, pair, 0));
  const std::vector<std::vector<int>> s = strips(pair, 0);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[2], (std::vector<int>{1, 2}));  // yaw 0
  for (const std::vector<int>& in : s) EXPECT_FALSE(in.empty());
  EXPECT_FALSE(sweepOpen(pair, 0));
  // 0.11 m off the line the yaw-0 way is clear again.
  EXPECT_TRUE(
      strips({{front_ + 0.3, 0.0}, {front_ + 0.15, 0.11}, {front_ + 0.15, -0.11}}, 0)[2].empty());
  // Alone, the target is reachable at every yaw; the obstacles themselves are reachable.
  for (const std::vector<int>& in : strips({{front_ + 0.3, 0.0}}, 0)) EXPECT_TRUE(in.empty());
  EXPECT_TRUE(sweepOpen(pair, 1));
}

TEST_F(SweptStrips, ANeighbourBesideTheObjectMeetsOnlyTheKnucklesCorner) {
  // Level with the target, 0.10 m aside: the knuckles' corner (0.02 m behind the TCP, 0.072 m
  // out) is hypot(0.02, 0.028) = 0.0344 m from its centre, inside its 0.035 m radius.
  EXPECT_EQ(strips({{front_ + 0.3, 0.0}, {front_ + 0.3, 0.10}}, 0)[2], std::vector<int>{1});
  // 0.11 m aside it clears the corner (0.043 m) and the fingers (0.055 m): not in the way.
  EXPECT_TRUE(strips({{front_ + 0.3, 0.0}, {front_ + 0.3, 0.11}}, 0)[2].empty());
  // Behind the target it is past the finger tips' 0.0187 m: not in the way either.
  EXPECT_TRUE(strips({{front_ + 0.2, 0.0}, {front_ + 0.3, 0.0}}, 0)[2].empty());
}

TEST_F(SweptStrips, AYawWhoseKnucklesMeetASideWallIsLeftOut) {
  // 0.065 m from the wall (y = 0.335 m, as near as a placement goes): at yaw 0 the knuckles
  // stand 0.072 m out, past the wall, though the corridor rule keeps that strip (it reaches the
  // front at 0.335 < 0.4 - 0.06 m). At 15 and 30 degrees the line leans away from the wall
  // (0.3298 + 0.072 cos 15 = 0.3994 m at the grasp) and the way runs further from it towards the
  // front; at -15 and -30 degrees it leans into the wall.
  const std::vector<ObjectXY> walled{{front_ + 0.3, 0.335}};
  EXPECT_EQ(corridorStrips(scene_.corridor, front_, scene_.workspaceYMax(), scene_.object.radius_m,
                           walled, 0)
                .size(),
            3u);
  EXPECT_EQ(strips(walled, 0).size(), 2u);
  EXPECT_TRUE(sweepOpen(walled, 0));
}

// The forecast against the environment's own grasp check (IK, the approach line's collisions,
// the arm's motion), at any base position on the rail: the pair 0.10 m off the target's line
// that the corridor rule lets pass stops every grasp of the target; 0.11 m off, the way is clear
// for the footprint and for the environment alike: both flip within that centimetre.
TEST_F(SweptStrips, ItsVerdictsAreTheEnvironmentsOnTheHandPlacedBoards) {
  Env env(std::make_shared<const World>(scene_, 3));
  const Observation o = env.reset(1);
  ASSERT_NE(o.query, nullptr);
  const auto envGraspable = [&](const std::vector<ObjectXY>& board) {
    for (double base_x_m = scene_.base.x_min_m; base_x_m <= scene_.base.x_max_m; base_x_m += 0.05)
      if (o.query->canGrasp(board, 0, base_x_m)) return true;
    return false;
  };
  const std::vector<ObjectXY> tight{
      {front_ + 0.3, 0.0}, {front_ + 0.15, 0.10}, {front_ + 0.15, -0.10}};
  const std::vector<ObjectXY> wide{
      {front_ + 0.3, 0.0}, {front_ + 0.15, 0.11}, {front_ + 0.15, -0.11}};
  EXPECT_TRUE(graspableByCorridor(scene_, tight, 0));
  EXPECT_FALSE(sweepOpen(tight, 0));
  EXPECT_FALSE(envGraspable(tight));
  EXPECT_TRUE(sweepOpen(wide, 0));
  EXPECT_TRUE(envGraspable(wide));
}

TEST_F(SweptStrips, AnIndexOutOfRangeIsAUserError) {
  testing_support::expectUserError(
      [&] {
        strips({{front_ + 0.3, 0.0}}, 1);
      },
      "sweptStrips: object 1 of 1");
  testing_support::expectUserError(
      [&] {
        strips({{front_ + 0.3, 0.0}}, -1);
      },
      "sweptStrips: object -1 of 1");
}

}  // namespace
}  // namespace ortamp
