// The feasibility pipeline against hand-placed cases: what must and must not be possible.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>

#include "sim/task/feasibility.h"
#include "sim/task/scene_calibration.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;

TEST(Feasibility, LoneObjectsAcrossTheBoardAreGraspableAndTheBasePositionMatters) {
  const SceneConfig scene = defaultScene();
  World world(scene, 1);
  FeasibilityChecker check(world);
  int from_rail = 0, from_nominal = 0, total = 0;
  std::string failures;
  for (double x = 0.85; x <= 1.16; x += 0.05)
    for (double y = -0.3; y <= 0.31; y += 0.1) {
      ++total;
      from_nominal += check.grasp({{x, y}}, 0, BasePose{scene.base.x_nominal_m}, 1).ok;
      // Somewhere on the front half of the rail.
      Verdict v;
      for (double base = scene.base.x_max_m; base >= scene.base.x_nominal_m; base -= 0.04) {
        v = check.grasp({{x, y}}, 0, BasePose{base}, 1);
        if (v.ok) break;
      }
      from_rail += v.ok;
      if (!v.ok)
        failures += "(" + std::to_string(x) + ", " + std::to_string(y) + "): " + v.cause + "\n";
      if (v.ok) {
        ASSERT_EQ(v.segments.size(), 5u);
        EXPECT_EQ(v.segments[0].phase, "to_pregrasp");
        EXPECT_EQ(v.segments[1].event, "grasp") << "the fingers close after the approach";
        EXPECT_EQ(v.segments[2].phase, "lift");
        EXPECT_EQ(v.segments[2].held, 0);
        EXPECT_EQ(v.segments[4].held, 0) << "the way home carries the object";
      }
    }
  EXPECT_EQ(from_rail, total) << failures;  // all 49 from some base position
  // From the nominal base the back rows are out of reach (measured: 33 of 49).
  EXPECT_LT(from_nominal, total * 4 / 5);
  EXPECT_GT(from_nominal, total / 2);
}

TEST(Feasibility, FarBackOrBlockedObjectsAreNot) {
  const SceneConfig scene = defaultScene();
  World world(scene, 2);
  FeasibilityChecker check(world);
  // From the rail's far end the back of the board is out of reach.
  Verdict v = check.grasp({{1.15, 0.0}, {0.85, 0.3}}, 0, BasePose{scene.base.x_min_m}, 1);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.cause.find("no IK for the grasp"), std::string::npos) << v.cause;
  // An obstacle right in front blocks every approach yaw.
  v = check.grasp({{1.0, 0.0}, {0.9, 0.0}}, 0, BasePose{scene.base.x_nominal_m}, 1);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.cause.find("object_1"), std::string::npos) << v.cause;
  // ... and is graspable itself.
  v = check.grasp({{1.0, 0.0}, {0.9, 0.0}}, 1, BasePose{scene.base.x_nominal_m}, 1);
  EXPECT_TRUE(v.ok) << v.cause;
}

TEST(Feasibility, BaseMovesStayOnTheRailAndClearOfTheShelf) {
  const SceneConfig scene = defaultScene();
  World world(scene, 15);
  FeasibilityChecker check(world);
  // The arm at home clears the shelf and every object over the whole rail, empty-handed or
  // holding an object: base moves fail only by leaving the rail. At the far end of the rail the
  // home pose has the hand inside the shelf, above the objects, so try many boards.
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const Instance inst = generateInstance(scene, 15, seed);
    for (int held : {-1, 3}) {
      const Verdict v = check.baseMove(inst.objects, held, BasePose{scene.base.x_min_m},
                                       BasePose{scene.base.x_max_m});
      ASSERT_TRUE(v.ok) << "seed " << seed << ": " << v.cause;
      ASSERT_EQ(v.segments.size(), 1u);
      if (seed > 0) continue;  // the waypoints do not depend on the board
      const std::vector<RobotConfig>& w = v.segments[0].path;
      EXPECT_DOUBLE_EQ(w.front().base_x_m, scene.base.x_min_m);
      EXPECT_DOUBLE_EQ(w.back().base_x_m, scene.base.x_max_m);
      for (size_t k = 0; k < w.size(); ++k) {
        if (k > 0) {
          EXPECT_LE(w[k].base_x_m - w[k - 1].base_x_m, scene.env.waypoint_spacing_m + 1e-12);
        }
        for (int i = 0; i < 7; ++i) EXPECT_EQ(w[k].arm_q_rad[i], scene.arm.q_home_rad[i]);
      }
      // Free space certifies the move with far fewer checks than waypoints.
      EXPECT_LT(v.collision_checks, static_cast<int>(w.size()) / 2);
    }
  }
  const Instance inst = generateInstance(scene, 15, 5);
  Verdict v = check.baseMove(inst.objects, -1, BasePose{0.0}, BasePose{scene.base.x_max_m + 0.01});
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.cause.find("chassis"), std::string::npos) << v.cause;
  v = check.baseMove(inst.objects, -1, BasePose{0.0}, BasePose{scene.base.x_min_m - 0.01});
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.cause.find("rail"), std::string::npos) << v.cause;
}

TEST(Feasibility, PlacementNeedsAFreeSpotInsideTheWorkspace) {
  const SceneConfig scene = defaultScene();
  World world(scene, 2);
  FeasibilityChecker check(world);
  const std::vector<ObjectXY> objects = {{1.0, 0.0}, {0.9, 0.2}};
  std::string cause;
  EXPECT_FALSE(check.spotIsFree(objects, 1, {1.0, 0.05}, &cause));
  EXPECT_NE(cause.find("overlaps object 0"), std::string::npos) << cause;
  EXPECT_FALSE(check.spotIsFree(objects, 1, {1.19, 0.0}, &cause));
  EXPECT_NE(cause.find("outside"), std::string::npos) << cause;
  EXPECT_TRUE(check.spotIsFree(objects, 1, {0.9, -0.2}, &cause));
  // Its own old spot does not count against it.
  EXPECT_TRUE(check.spotIsFree(objects, 1, {0.9, 0.21}, &cause));
  const Verdict v = check.place(objects, 1, {0.9, -0.2}, BasePose{scene.base.x_nominal_m}, 1);
  EXPECT_TRUE(v.ok) << v.cause;
}

TEST(GraspSeedTable, SeedsWarmStartGraspsAndAreTheSameEveryTime) {
  const SceneConfig scene = defaultScene();
  const std::vector<double> yaws = {0.0, 15 * M_PI / 180};
  const GraspSeedTable a(scene, yaws), b(scene, yaws);
  IkOptions warm_only;
  warm_only.max_restarts = 0;
  const PandaIk warm(scene.arm, scene.gripper, warm_only);
  IkOptions wide;
  wide.max_restarts = 32;
  const PandaIk restarts(scene.arm, scene.gripper, wide);
  int reachable = 0, from_table = 0, from_home = 0;
  for (size_t k = 0; k < yaws.size(); ++k) {
    // The grid spans every base position on the rail, much of it out of the arm's reach.
    EXPECT_GT(a.solvedCells(k), a.cellsPerYaw() / 3) << "yaw " << yaws[k];
    for (double base_x : {scene.base.x_min_m, scene.base.x_nominal_m, scene.base.x_max_m})
      for (double x = scene.workspaceXMin() + 0.04; x < scene.workspaceXMax(); x += 0.07)
        for (double y = scene.workspaceYMin() + 0.04; y < scene.workspaceYMax(); y += 0.07) {
          const ArmQ& qa = a.seed(k, BasePose{base_x}, x, y);
          const ArmQ& qb = b.seed(k, BasePose{base_x}, x, y);
          ASSERT_EQ(0, std::memcmp(qa.data(), qb.data(), sizeof qa)) << "tables differ";
          GraspPose g;
          g.tcp_world_m = {x, y, scene.shelf.board_top_z_m + scene.object.grasp_height_m};
          g.yaw_rad = yaws[k];
          if (!restarts.solve(g, BasePose{base_x}, scene.arm.q_home_rad).success) continue;
          ++reachable;
          from_table += warm.solve(g, BasePose{base_x}, qa).success;
          from_home += warm.solve(g, BasePose{base_x}, scene.arm.q_home_rad).success;
        }
  }
  // Measured: of 302 grasps that IK with restarts reaches, a warm start alone solves 294 from
  // the table's seed and 250 from the home pose.
  ASSERT_GT(reachable, 100);
  EXPECT_GE(from_table, reachable * 9 / 10) << from_table << " / " << reachable;
  EXPECT_GT(from_table, from_home) << from_home << " / " << reachable;
  // Lookups outside the grid clamp to its edge instead of reading past it.
  EXPECT_EQ(&a.seed(0, BasePose{0.0}, 100.0, -100.0), &a.seed(0, BasePose{0.0}, 50.0, -50.0));
  EXPECT_EQ(&a.seed(0, BasePose{0.0}, std::nan(""), 0.0), &a.seed(0, BasePose{0.0}, -100.0, 0.0));
  EXPECT_THROW(a.seed(yaws.size(), BasePose{0.0}, 1.0, 0.0), std::out_of_range);

  // One table per distinct scene, shared.
  const auto s1 = GraspSeedTable::forScene(scene, yaws), s2 = GraspSeedTable::forScene(scene, yaws);
  EXPECT_EQ(s1.get(), s2.get());
  SceneConfig other = scene;
  other.arm.q_home_rad[0] += 0.01;
  EXPECT_NE(GraspSeedTable::forScene(other, yaws).get(), s1.get());
}

}  // namespace
}  // namespace ortamp

namespace ortamp {
namespace {

TEST(ArmPlanner, CertifiedLinesPenetrateNothingBeyondTheToleranceWhenSampledDensely) {
  // The soundness argument of ArmPlanner, checked directly: lines between random nearby
  // configurations close to the shelf and the objects, empty-handed or holding an object; every
  // line the planner accepts is sampled at 400 points and no point penetrates deeper than the
  // collision tolerance.
  const SceneConfig scene = testing_support::defaultScene();
  World world(scene, 10);
  const ArmKinematics kin(scene.arm, scene.gripper);
  ArmPlanner planner(world, kin);
  const PandaIk ik(scene.arm, scene.gripper);
  MjDataPtr d = world.makeData();
  std::mt19937_64 rng(21);
  const auto u = [&] { return unitInterval(rng); };
  const double tol = scene.env.collision_tolerance_m;
  int accepted = 0, refused = 0;
  double deepest = 0;
  for (int trial = 0; trial < 3000 && accepted < 150; ++trial) {
    if (trial % 40 == 0) world.setObjects(d.get(), generateInstance(scene, 10, rng()).objects);
    const int held = trial % 2 ? static_cast<int>(rng() % 10) : -1;
    world.setHeldObject(d.get(), held);
    world.setGripperOpening(
        d.get(), held >= 0 ? 2 * scene.object.radius_m : scene.gripper.pregrasp_opening_m);
    const double base =
        scene.base.x_nominal_m + u() * (scene.base.x_max_m - scene.base.x_nominal_m);
    const GraspPose g{{scene.workspaceXMin() + u() * scene.shelf.workspace_depth_m,
                       scene.workspaceYMin() + u() * scene.shelf.workspace_width_m,
                       scene.shelf.board_top_z_m + scene.object.grasp_height_m + 0.03 * u()},
                      (u() - 0.5) * 1.0};
    const IkResult r = ik.solve(g, BasePose{base}, scene.arm.q_home_rad);
    if (!r.success) continue;
    RobotConfig a{base, r.q_rad}, b = a;
    for (int i = 0; i < 7; ++i) b.arm_q_rad[i] += (u() - 0.5) * 0.12;
    b.base_x_m += (u() - 0.5) * 0.05;
    int checks = 0;
    std::string cause;
    if (!planner.checkLine(d.get(), a, b, nullptr, &cause, &checks)) {
      ++refused;
      continue;
    }
    ++accepted;
    for (int k = 0; k <= 400; ++k) {
      world.setRobot(d.get(), interpolate(a, b, k / 400.0));
      deepest = std::max(deepest, -world.clearance(d.get(), 0.0, 1.0));
    }
  }
  std::printf("certified lines: %d accepted, %d refused, deepest sampled penetration %.3f mm\n",
              accepted, refused, 1000 * deepest);
  EXPECT_GE(accepted, 50);
  EXPECT_GE(refused, 20);
  EXPECT_LE(deepest, tol);
}

TEST(SceneCalibration, TheBasePositionMattersAndTheMeasuredGapsAreTheThresholds) {
  const SceneConfig scene = testing_support::defaultScene();
  const ReachReport reach = measureReach(scene, 0.1, 0.1);
  EXPECT_GT(reach.poses, 20);
  EXPECT_LT(reach.from_nominal, reach.from_best_base) << "the base position matters";
  EXPECT_GE(reach.from_any_base, reach.from_best_base);
  EXPECT_GE(reach.from_any_base * 10, reach.poses * 7);
  // The gap search's answer is a threshold: graspable at it, not a resolution step below.
  const double res = 0.002;
  const GapReport gaps = measureGaps(scene, scene.workspaceXMin() + 0.15, 0.04, res);
  // Each answer is a threshold: graspable from some base at it, not 2 resolution steps below.
  World one(scene, 1), two(scene, 2);
  FeasibilityChecker check_one(one), check_two(two);
  const double x = gaps.target_x_m, r = scene.object.radius_m;
  const auto fromSomeBase = [&](FeasibilityChecker& check, const std::vector<ObjectXY>& board) {
    if (check.grasp(board, 0, BasePose{scene.base.x_nominal_m}, 1).ok) return true;
    for (double b = scene.base.x_min_m; b <= scene.base.x_max_m + 1e-9; b += 0.04)
      if (check.grasp(board, 0, BasePose{b}, 1).ok) return true;
    return false;
  };
  const auto side = [&](double gap) {
    return fromSomeBase(check_two, {{x, 0.0}, {x, -(2 * r + gap)}});
  };
  const auto front45 = [&](double gap) {
    const double d = (2 * r + gap) / std::sqrt(2.0);
    return fromSomeBase(check_two, {{x, 0.0}, {x - d, -d}});
  };
  const auto wall = [&](double gap) {
    return fromSomeBase(check_one, {{x, scene.workspaceYMax() - r - gap}});
  };
  EXPECT_TRUE(side(gaps.side_gap_m));
  EXPECT_FALSE(side(gaps.side_gap_m - 2 * res));
  EXPECT_TRUE(front45(gaps.front45_gap_m));
  EXPECT_FALSE(front45(gaps.front45_gap_m - 2 * res));
  EXPECT_TRUE(wall(gaps.wall_gap_m));
  EXPECT_FALSE(wall(gaps.wall_gap_m - 2 * res));
  EXPECT_GT(gaps.side_gap_m, 0.01);
  EXPECT_GT(gaps.front45_gap_m, gaps.side_gap_m) << "a neighbour ahead meets the knuckles";
  EXPECT_GT(gaps.wall_gap_m, 0.01);
  // A target off the board is bad input.
  testing_support::expectUserError(
      [&] { measureGaps(scene, scene.workspaceXMax() + 0.1, 0.04, res); }, "not on the board");
}

}  // namespace
}  // namespace ortamp
