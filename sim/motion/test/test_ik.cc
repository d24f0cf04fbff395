#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "sim/model/scene_config.h"
#include "sim/motion/arm_kinematics.h"
#include "sim/motion/ik.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Joints = std::array<double, 7>;

// The values of scenes/default_scene.json, spelled out so this test does not depend on the loader.
ArmConfig pandaArm(std::array<double, 3> mount = {0.30, 0.0, 0.39}) {
  ArmConfig arm;
  arm.dh_a_m = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  arm.dh_d_m = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  arm.dh_alpha_rad = {0, -kPi / 2, kPi / 2, kPi / 2, -kPi / 2, kPi / 2, kPi / 2};
  arm.flange_d_m = 0.107;
  arm.q_min_rad = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  arm.q_max_rad = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  arm.q_home_rad = {0, -0.785, 0, -2.356, 0, 1.571, 0.785};
  arm.mount_in_base_m = mount;
  return arm;
}

GripperConfig gripper() {
  GripperConfig g;
  g.flange_to_tcp_m = 0.14;
  return g;
}

// Unweighted side-grasp errors recomputed from the FK, independently of the solver.
void graspErrors(const ArmKinematics& kin, const GraspPose& t, double base_x, const Joints& q,
                 double* pos, double* ang) {
  const Eigen::Isometry3d T = kin.tcpPose({base_x, q});
  const Eigen::Vector3d a(std::cos(t.yaw_rad), std::sin(t.yaw_rad), 0.0);
  const Eigen::Vector3d z = T.linear().col(2);
  const Eigen::Vector3d y = T.linear().col(1);
  *pos = (T.translation() - t.tcp_world_m).norm();
  *ang = std::max(std::acos(std::clamp(z.dot(a), -1.0, 1.0)), std::abs(std::asin(y.z())));
}

TEST(ArmKinematics, ZeroConfigurationFlange) {
  const ArmKinematics kin(pandaArm({0, 0, 0}), gripper());
  const Joints q{};
  const Eigen::Isometry3d F = kin.flangePose({0.0, q});
  EXPECT_NEAR(F.translation().x(), 0.088, 1e-12);
  EXPECT_NEAR(F.translation().y(), 0.0, 1e-12);
  EXPECT_NEAR(F.translation().z(), 0.926, 1e-12);
  // At q = 0 the flange z axis points straight down.
  EXPECT_NEAR(F.linear().col(2).z(), -1.0, 1e-12);
  // Link frames at q = 0: link 1 at 0.333, link 3 at 0.649, link 5 at (0, 0, 1.033).
  EXPECT_NEAR(kin.linkPose({0.0, q}, 1).translation().z(), 0.333, 1e-12);
  EXPECT_NEAR(kin.linkPose({0.0, q}, 3).translation().z(), 0.649, 1e-12);
  EXPECT_NEAR((kin.linkPose({0.0, q}, 5).translation() - Eigen::Vector3d(0, 0, 1.033)).norm(), 0.0,
              1e-12);
  // TCP = flange + 0.14 along the (downward) flange z; hand = flange rotated by -pi/4 about z.
  const Eigen::Isometry3d T = kin.tcpPose({0.0, q});
  EXPECT_NEAR((T.translation() - Eigen::Vector3d(0.088, 0, 0.926 - 0.14)).norm(), 0.0, 1e-12);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(-kPi / 4, Eigen::Vector3d::UnitZ()).matrix();
  EXPECT_NEAR((T.linear() - F.linear() * Rz).norm(), 0.0, 1e-12);
  EXPECT_NEAR((kin.handPose({0.0, q}).translation() - F.translation()).norm(), 0.0, 1e-12);
}

TEST(ArmKinematics, MountAndBaseOffset) {
  const ArmKinematics kin0(pandaArm({0, 0, 0}), gripper());
  const ArmKinematics kin(pandaArm(), gripper());
  const Joints q{0.1, -0.3, 0.2, -1.8, 0.4, 1.6, -0.5};
  const Eigen::Vector3d shift(0.25 + 0.30, 0.0, 0.39);
  EXPECT_NEAR((kin.linkPose({0.25, q}, 0).translation() - shift).norm(), 0.0, 1e-15);
  for (int i = 0; i <= 7; ++i) {
    const Eigen::Isometry3d A = kin.linkPose({0.25, q}, i);
    const Eigen::Isometry3d B = kin0.linkPose({0.0, q}, i);
    EXPECT_NEAR((A.translation() - B.translation() - shift).norm(), 0.0, 1e-12);
    EXPECT_NEAR((A.linear() - B.linear()).norm(), 0.0, 1e-12);
  }
  EXPECT_TRUE(kin.withinLimits(q));
  EXPECT_FALSE(kin.withinLimits(Joints{}));  // joint 4 must stay below -0.0698
}

// The base pose becomes a transform in one place: baseMotion, a slide along the rail (world x),
// and the mount (panda_link0) is that motion applied to the mount with the base at zero, exactly.
TEST(ArmKinematics, BaseMotionCarriesTheMount) {
  const ArmKinematics kin(pandaArm(), gripper());
  const Joints q{0.1, -0.3, 0.2, -1.8, 0.4, 1.6, -0.5};
  for (double x : {-0.35, 0.0, 0.125, 0.4}) {
    const Eigen::Isometry3d M = kin.baseMotion(BasePose{x});
    EXPECT_TRUE(M.linear() == Eigen::Matrix3d::Identity());
    EXPECT_TRUE(M.translation() == Eigen::Vector3d(x, 0, 0));
    const Eigen::Isometry3d mount = kin.mountInWorld(BasePose{x});
    const Eigen::Isometry3d at_zero = kin.mountInWorld(BasePose{});
    EXPECT_TRUE(mount.linear() == at_zero.linear());
    EXPECT_TRUE(mount.translation() == at_zero.translation() + Eigen::Vector3d(x, 0, 0));
    EXPECT_TRUE(kin.linkPose({x, q}, 0).matrix() == mount.matrix());
  }
}

TEST(PandaIk, FullPoseFromRandomSeeds) {
  const ArmConfig arm = pandaArm();
  // Random targets include configurations pressed against several joint limits at once, where
  // the bounded LM needs more starts than the default eight (960 / 1000 with 8, 998 with 30).
  IkOptions options;
  options.max_restarts = 30;
  const PandaIk ik(arm, gripper(), options);
  std::mt19937_64 rng(12345);
  const double base_x = 0.1;
  int solved = 0;
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    const Joints q_true = testing_support::randomArmQ(rng, arm);
    const Joints q_seed = testing_support::randomArmQ(rng, arm);
    const Eigen::Isometry3d target = ik.kinematics().tcpPose({base_x, q_true});
    const IkResult r = ik.solvePose(target, BasePose{base_x}, q_seed);
    if (!r.success) continue;
    ++solved;
    const Eigen::Isometry3d got = ik.kinematics().tcpPose({base_x, r.q_rad});
    EXPECT_LE((got.translation() - target.translation()).norm(), 1e-3);
    EXPECT_LE(Eigen::AngleAxisd(target.linear().transpose() * got.linear()).angle(), 0.01);
    EXPECT_TRUE(ik.kinematics().withinLimits(r.q_rad));
  }
  std::printf("full pose: %d / %d solved\n", solved, n);
  EXPECT_GE(solved, 990);
}

// Side grasps where the objects stand: the scene's board and grasp height, the base at its
// nominal pose, every approach yaw, seeded from the home pose as the environment does.
TEST(PandaIk, SideGraspsOnTheShelfBoard) {
  const SceneConfig scene = testing_support::defaultScene();
  IkOptions options;
  options.max_restarts = 8;
  const PandaIk ik(scene.arm, scene.gripper, options);
  // From the front of the rail, where the whole board is in reach (from the nominal base the back
  // of the board is not: the base position matters, see ortamp calibrate).
  const double base_x = scene.base.x_max_m;
  const double z = scene.shelf.board_top_z_m + scene.object.grasp_height_m;
  int total = 0, solved = 0;
  for (double x = scene.workspaceXMin() + 0.05; x <= scene.workspaceXMax() - 0.05 + 1e-9;
       x += 0.05) {
    for (double y = -0.3; y <= 0.3 + 1e-9; y += 0.05) {
      for (int iw = -2; iw <= 2; ++iw) {
        const GraspPose t{Eigen::Vector3d(x, y, z), iw * 15.0 * kPi / 180.0};
        const IkResult r = ik.solve(t, BasePose{base_x}, scene.arm.q_home_rad);
        ++total;
        if (!r.success) continue;
        ++solved;
        double pos, ang;
        graspErrors(ik.kinematics(), t, base_x, r.q_rad, &pos, &ang);
        EXPECT_LE(pos, 1e-3);
        EXPECT_LE(ang, 0.01);
        EXPECT_NEAR(pos, r.position_error_m, 1e-12);
        EXPECT_NEAR(ang, r.angle_error_rad, 1e-6);
        EXPECT_TRUE(ik.kinematics().withinLimits(r.q_rad));
      }
    }
  }
  std::printf("side grasps on the board: %d / %d solved\n", solved, total);
  // Measured: 437 / 455 with eight restarts when the mount stood 0.3 m ahead of the base centre,
  // from the nominal base.
  EXPECT_GE(solved, 430);
}

TEST(PandaIk, Deterministic) {
  const ArmConfig arm = pandaArm();
  const PandaIk ik(arm, gripper());
  // A target the warm start cannot reach from this seed, so the restarts are exercised too.
  const GraspPose t{Eigen::Vector3d(1.05, -0.15, 0.72), 0.2};
  const Joints seed{2.5, 1.5, -2.5, -0.2, 2.5, 0.1, -2.5};
  const IkResult a = ik.solve(t, BasePose{0.2}, seed);
  ASSERT_TRUE(a.success);
  EXPECT_GT(a.restarts_used, 0);
  // The same solver on two threads at once (it is shared, const), then again on this one.
  IkResult c1, c2;
  std::thread t1([&] { c1 = ik.solve(t, BasePose{0.2}, seed); });
  std::thread t2([&] { c2 = ik.solve(t, BasePose{0.2}, seed); });
  t1.join();
  t2.join();
  const IkResult b = ik.solve(t, BasePose{0.2}, seed);
  for (const IkResult& r : std::array<IkResult, 3>{b, c1, c2}) {
    EXPECT_EQ(std::memcmp(a.q_rad.data(), r.q_rad.data(), sizeof(a.q_rad)), 0);
    EXPECT_EQ(std::memcmp(&a.position_error_m, &r.position_error_m, sizeof(double)), 0);
    EXPECT_EQ(a.restarts_used, r.restarts_used);
    EXPECT_EQ(a.success, r.success);
  }

  const Eigen::Isometry3d P = ik.kinematics().tcpPose({0.2, arm.q_home_rad});
  const IkResult d = ik.solvePose(P, BasePose{0.2}, seed);
  const IkResult e = ik.solvePose(P, BasePose{0.2}, seed);
  ASSERT_TRUE(d.success);
  EXPECT_EQ(std::memcmp(d.q_rad.data(), e.q_rad.data(), sizeof(d.q_rad)), 0);
}

TEST(PandaIk, WarmStartNeedsNoRestart) {
  const ArmConfig arm = pandaArm();
  const PandaIk ik(arm, gripper());
  const double base_x = 0.2;
  int checked = 0;
  for (int ix = 0; ix <= 2; ++ix) {
    for (int iy = -3; iy <= 3; ++iy) {
      for (int iw = -2; iw <= 2; ++iw) {
        const GraspPose t{Eigen::Vector3d(0.95 + 0.05 * ix, 0.05 * iy, 0.72),
                          iw * 15.0 * kPi / 180.0};
        const IkResult r0 = ik.solve(t, BasePose{base_x}, arm.q_home_rad);
        if (!r0.success) continue;
        // A seed pressed against a joint stop is a different matter: the projected LM step can
        // stall there, and a 1 cm move may leave the reachable set altogether. Warm starts are
        // promised for seeds inside the limits.
        bool clear = true;
        for (int i = 0; i < 7; ++i) {
          clear = clear && r0.q_rad[i] > arm.q_min_rad[i] + 0.05 &&
                  r0.q_rad[i] < arm.q_max_rad[i] - 0.05;
        }
        if (!clear) continue;
        for (const Eigen::Vector3d& step :
             {Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d(0, -0.01, 0),
              Eigen::Vector3d(0, 0, 0.01)}) {
          const GraspPose t1{t.tcp_world_m + step, t.yaw_rad};
          const IkResult r1 = ik.solve(t1, BasePose{base_x}, r0.q_rad);
          EXPECT_TRUE(r1.success);
          EXPECT_EQ(r1.restarts_used, 0);
          ++checked;
        }
      }
    }
  }
  std::printf("warm starts checked: %d\n", checked);
  EXPECT_GE(checked, 140);  // measured: 150 (50 of the 105 targets, three steps each)
}

}  // namespace
}  // namespace ortamp

namespace ortamp {
namespace {

TEST(PandaIk, ReachBoundHoldsAtEveryConfigurationAndIsTight) {
  const SceneConfig scene = testing_support::defaultScene();
  const PandaIk ik(scene.arm, scene.gripper);
  ASSERT_GT(ik.shoulderToFlangeMaxM(), 0) << "the Panda has the structure the bound relies on";
  const ArmKinematics& kin = ik.kinematics();
  std::mt19937_64 rng(5);
  const ArmKinematics::Joints zero{};
  const Eigen::Vector3d shoulder = kin.linkPose({0.0, zero}, 2).translation();
  double worst = 0;
  for (int trial = 0; trial < 100000; ++trial) {
    const ArmKinematics::Joints q = testing_support::randomArmQ(rng, scene.arm);
    worst = std::max(worst, (kin.flangePose({0.0, q}).translation() - shoulder).norm());
  }
  EXPECT_LE(worst, ik.shoulderToFlangeMaxM());
  EXPECT_GT(worst, ik.shoulderToFlangeMaxM() - 0.01) << "a loose bound would skip nothing";
  // A grasp beyond the bound fails at once, without restarts.
  const GraspPose far{{scene.base.x_min_m + 1.4, 0.0, 0.5}, 0.0};
  const IkResult r = ik.solve(far, BasePose{scene.base.x_min_m}, scene.arm.q_home_rad);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.restarts_used, 0);
  // The reported error is the flange's distance beyond the bound: the grasp was not iterated.
  const Eigen::Vector3d flange =
      far.tcp_world_m -
      (kin.tcpPose({0.0, zero}).translation() - kin.flangePose({0.0, zero}).translation()).norm() *
          Eigen::Vector3d::UnitX();
  const Eigen::Vector3d shoulder_there = shoulder + Eigen::Vector3d(scene.base.x_min_m, 0, 0);
  EXPECT_NEAR(r.position_error_m, (flange - shoulder_there).norm() - ik.shoulderToFlangeMaxM(),
              1e-9);
}

}  // namespace
}  // namespace ortamp
