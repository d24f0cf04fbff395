// The MJCF scene: forward kinematics against Franka's modified DH chain, naming, collisions.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/model/instance.h"
#include "sim/model/scene_builder.h"
#include "sim/motion/ik.h"
#include "sim/physics/world.h"
#include "tests/franka_dh.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;

using testing_support::dhStep;
using testing_support::kA;
using testing_support::kAlpha;
using testing_support::kD;
using testing_support::kFlangeD;
using testing_support::rotationAngle;

Eigen::Isometry3d bodyPose(const mjData* d, int body) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() =
      Eigen::Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = d->xmat[9 * body + 3 * i + j];
  t.linear() = r;
  return t;
}

TEST(Scene, ForwardKinematicsMatchesModifiedDhAtRandomConfigurations) {
  const SceneConfig scene = defaultScene();
  World world(scene, 5);
  MjDataPtr d = world.makeData();
  std::mt19937_64 rng(7);
  double worst_pos = 0, worst_rot = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const ArmQ q = testing_support::randomArmQ(rng, scene.arm);
    const double base_x =
        scene.base.x_min_m + (scene.base.x_max_m - scene.base.x_min_m) * unitInterval(rng);
    world.setBase(d.get(), base_x);
    world.setArm(d.get(), q);
    mj_kinematics(world.model(), d.get());

    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(base_x + scene.arm.mount_in_base_m[0],
                                      scene.arm.mount_in_base_m[1], scene.arm.mount_in_base_m[2]);
    const Eigen::Isometry3d link0 = bodyPose(d.get(), world.bodyId("panda_link0"));
    ASSERT_LT((link0.translation() - t.translation()).norm(), 1e-9);
    for (int i = 0; i < 7; ++i) {
      t = t * dhStep(kA[i], kD[i], kAlpha[i], q[i]);
      const Eigen::Isometry3d mj = bodyPose(d.get(), world.bodyId(armLinkName(i + 1)));
      worst_pos = std::max(worst_pos, (mj.translation() - t.translation()).norm());
      worst_rot = std::max(worst_rot, rotationAngle(mj.linear(), t.linear()));
    }
    // The flange, and Franka's hand turned -45 deg about the flange z axis.
    Eigen::Isometry3d hand = t * Eigen::Translation3d(0, 0, kFlangeD) *
                             Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ());
    const Eigen::Isometry3d mj_hand = bodyPose(d.get(), world.bodyId("panda_hand"));
    worst_pos = std::max(worst_pos, (mj_hand.translation() - hand.translation()).norm());
    worst_rot = std::max(worst_rot, rotationAngle(mj_hand.linear(), hand.linear()));
  }
  // They agree to rounding (measured: 1e-9 rad, from the 9-digit quaternions in the MJCF); a
  // slip in the chain shows as centimetres or degrees.
  EXPECT_LT(worst_pos, 1e-9) << "worst position error (m)";
  EXPECT_LT(worst_rot, 1e-8) << "worst orientation error (rad)";
}

TEST(Scene, FlangeAtZeroConfigurationIsWhereFrankaDocumentsIt) {
  const SceneConfig scene = defaultScene();
  World world(scene, 1);
  MjDataPtr d = world.makeData();
  world.setBase(d.get(), 0.0);
  world.setArm(d.get(), ArmQ{});
  mj_kinematics(world.model(), d.get());
  const Eigen::Isometry3d hand = bodyPose(d.get(), world.bodyId("panda_hand"));
  const auto& m = scene.arm.mount_in_base_m;
  // q = 0: flange at x = 0.088, z = 0.333 + 0.316 + 0.384 - 0.107 in panda_link0, pointing down.
  EXPECT_NEAR(hand.translation().x(), m[0] + 0.088, 1e-9);
  EXPECT_NEAR(hand.translation().y(), m[1], 1e-9);
  EXPECT_NEAR(hand.translation().z(), m[2] + 0.926, 1e-9);
  EXPECT_NEAR(hand.linear().col(2).z(), -1.0, 1e-9);
}

TEST(Scene, UsesFrankaNamesAndJointLimits) {
  const SceneConfig scene = defaultScene();
  World world(scene, 3);
  const mjModel* m = world.model();
  EXPECT_GE(mj_name2id(m, mjOBJ_JOINT, "base_x"), 0);
  for (int i = 0; i < 7; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, armJointName(i).c_str());
    ASSERT_GE(j, 0) << armJointName(i);
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], scene.arm.q_min_rad[i]);
    EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], scene.arm.q_max_rad[i]);
  }
  const int q4 = mj_name2id(m, mjOBJ_JOINT, "panda_joint4");
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * q4], -3.0718);
  EXPECT_DOUBLE_EQ(m->jnt_range[2 * q4 + 1], -0.0698);
  for (const char* name : {"panda_finger_joint1", "panda_finger_joint2"}) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name);
    ASSERT_GE(j, 0) << name;
    EXPECT_NEAR(2 * m->jnt_range[2 * j + 1], 0.085, 1e-12) << "85 mm stroke";
  }
  for (const char* name :
       {"panda_hand", "panda_leftfinger", "panda_rightfinger", "object_0", "object_2"})
    EXPECT_GE(mj_name2id(m, mjOBJ_BODY, name), 0) << name;
  EXPECT_LT(mj_name2id(m, mjOBJ_BODY, "object_3"), 0);
}

TEST(Scene, HomePoseIsCollisionFreeAndArmInBoardIsNot) {
  const SceneConfig scene = defaultScene();
  World world(scene, 3);
  MjDataPtr d = world.makeData();
  world.setObjects(d.get(), {{0.95, 0.0}, {0.9, 0.2}, {1.1, -0.2}});
  const CollisionReport home = world.collide(d.get());
  EXPECT_FALSE(home.inCollision()) << home.first_pair;

  // Objects stand on the board (distance 0) and wheels near the floor: not collisions.
  // Straight arm pointing forward and down (q2 = 1.7) puts the hand into the board's front.
  ArmQ down{0, 1.7, 0, -0.0698, 0, 1.0, 0.785};
  world.setBase(d.get(), scene.base.x_max_m);
  world.setArm(d.get(), down);
  const CollisionReport hit = world.collide(d.get());
  EXPECT_TRUE(hit.inCollision());
  EXPECT_NE(hit.first_pair.find("shelf"), std::string::npos) << hit.first_pair;
}

TEST(Scene, ObjectAtTheGripperCollidesAndHeldObjectIsNotAgainstItsOwnHand) {
  const SceneConfig scene = defaultScene();
  World world(scene, 1);
  MjDataPtr d = world.makeData();
  mj_kinematics(world.model(), d.get());
  const mjModel* m = world.model();
  const int tcp = mj_name2id(m, mjOBJ_SITE, "tcp");
  // Put the target exactly where the pads close (a free-standing object in the air would never
  // be there in an instance, but the collision pass does not care where it stands).
  const double* p = d->site_xpos + 3 * tcp;
  const int free = m->jnt_qposadr[m->body_jntadr[world.bodyId("object_0")]];
  for (int i = 0; i < 3; ++i) d->qpos[free + i] = p[i];
  // Open at the pre-grasp opening, the gripper clears the 70 mm cylinder: no contact.
  CollisionReport r = world.collide(d.get());
  EXPECT_FALSE(r.inCollision()) << r.first_pair;
  // Closed on a free-standing object, the pads would pass through it.
  world.setGripperOpening(d.get(), 0.0);
  r = world.collide(d.get());
  EXPECT_TRUE(r.inCollision());
  EXPECT_NE(r.first_pair.find("object_0"), std::string::npos) << r.first_pair;
  // Held, the object rides in the hand and is excluded from the hand's own geoms.
  world.setHeldObject(d.get(), 0);
  r = world.collide(d.get());
  EXPECT_FALSE(r.inCollision()) << r.first_pair;
}

TEST(Scene, AHeldObjectIsCheckedAgainstEveryLinkButNotTheGripperHoldingIt) {
  const SceneConfig scene = defaultScene();
  World world(scene, 3);
  // MuJoCo's parent filter would hide panda_link6 from a geom in the hand; the held object is
  // its own body, and World checks it against every link.
  for (int link = 0; link <= 7; ++link) {
    const std::string g =
        link == 0 ? "panda_link0_cylinder" : "panda_link" + std::to_string(link) + "_capsule";
    EXPECT_TRUE(world.checksPair("object_1", g, 1)) << g;
  }
  EXPECT_TRUE(world.checksPair("object_1", "chassis", 1));
  // The grip: the fingers hold it; on the board the fingers may hit it.
  EXPECT_FALSE(world.checksPair("object_1", "left_finger", 1));
  EXPECT_TRUE(world.checksPair("object_1", "left_finger", -1));
  EXPECT_TRUE(world.checksPair("object_2", "left_finger", 1)) << "another object";
  // Shelf and other objects: resting contacts on the board, collisions in the hand.
  EXPECT_FALSE(world.checksPair("object_1", "shelf_board", -1));
  EXPECT_TRUE(world.checksPair("object_1", "shelf_board", 1));
  EXPECT_TRUE(world.checksPair("object_1", "object_2", 1));
  EXPECT_FALSE(world.checksPair("object_1", "object_2", -1));
}

TEST(Scene, ModelErrorsBecomeUserErrors) {
  EXPECT_THROW(compileMjcf("<mujoco><worldbody><geom type='sphere'/></worldbody>", "bad.xml"),
               UserError);
  EXPECT_THROW(compileMjcf("not xml at all", "bad.xml"), UserError);
}

TEST(Scene, ConfigErrorsNameTheProblem) {
  const std::string dir = testing_support::tempDir("scene_config");
  const auto expectError = [&](const std::string& text, const std::string& needle) {
    const std::string path = dir + "/scene.json";
    writeFileAtomically(path, text);
    testing_support::expectUserError([&] { loadSceneConfig(path); }, needle);
  };
  expectError("{", "malformed JSON");
  expectError("{}", "missing section 'arm'");
  // Take the real config and break one value at a time.
  std::FILE* in =
      std::fopen((std::string(ORTAMP_SOURCE_DIR) + "/scenes/default_scene.json").c_str(), "r");
  std::string good;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, in)) > 0) good.append(buf, n);
  std::fclose(in);
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  expectError(replaced("\"radius_m\": 0.035", "\"radius_m\": -1"), "'radius_m' must be > 0");
  expectError(replaced("\"radius_m\": 0.035", "\"radus_m\": 0.035"), "missing key 'radius_m'");
  expectError(replaced("\"flange_d_m\": 0.107,", "\"flange_d_m\": 0.107, \"extra\": 1,"),
              "unknown key 'extra'");
  expectError(replaced("\"x_max_m\": 0.28", "\"x_max_m\": 0.5"), "closer to the shelf");
  EXPECT_THROW(loadSceneConfig(dir + "/missing.json"), UserError);
}

}  // namespace
}  // namespace ortamp

namespace ortamp {
namespace {

// The fast collision verdict (fixed pair list, MuJoCo narrow phase) against MuJoCo's full
// collision pass, on random configurations and on configurations reaching into the shelf.
TEST(Scene, FastCollisionVerdictAgreesWithMuJoCosFullPass) {
  const SceneConfig scene = testing_support::defaultScene();
  World world(scene, 15);
  MjDataPtr d = world.makeData();
  const PandaIk ik(scene.arm, scene.gripper);
  std::mt19937_64 rng(11);
  const auto u = [&] { return unitInterval(rng); };
  int queries = 0, colliding = 0, disagreements = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    if (trial % 20 == 0) world.setObjects(d.get(), generateInstance(scene, 15, rng()).objects);
    // Grasps from the front half of the rail, where the arm reaches the board.
    const double lo = trial % 2 ? scene.base.x_nominal_m : scene.base.x_min_m;
    const double base_x = lo + u() * (scene.base.x_max_m - lo);
    ArmQ q;
    if (trial % 2 == 0) {
      q = testing_support::randomArmQ(rng, scene.arm);
    } else {
      // A side grasp somewhere on the board: close to objects, walls and boards.
      const GraspPose g{{scene.workspaceXMin() + u() * scene.shelf.workspace_depth_m,
                         scene.workspaceYMin() + u() * scene.shelf.workspace_width_m,
                         scene.shelf.board_top_z_m + scene.object.grasp_height_m},
                        (u() - 0.5) * 1.2};
      const IkResult r = ik.solve(g, BasePose{base_x}, scene.arm.q_home_rad);
      if (!r.success) continue;
      q = r.q_rad;
    }
    world.setBase(d.get(), base_x);
    world.setArm(d.get(), q);
    world.setGripperOpening(d.get(), u() * scene.gripper.stroke_m);
    world.setHeldObject(d.get(), trial % 3 == 0 ? static_cast<int>(rng() % 15) : -1);
    const bool full = world.collide(d.get()).inCollision();
    const bool fast = world.inCollision(d.get(), 5e-4);
    ++queries;
    colliding += full;
    disagreements += full != fast;
  }
  std::printf("collision verdicts: %d queries, %d colliding, %d disagreements\n", queries,
              colliding, disagreements);
  EXPECT_GE(queries, 2000);
  EXPECT_EQ(disagreements, 0) << "of " << queries;
  EXPECT_GT(colliding, 200);
  EXPECT_GT(queries - colliding, 200);
}

}  // namespace
}  // namespace ortamp

namespace ortamp {
namespace {

TEST(Scene, GripperMatchesTheRobotiq2F85Figures) {
  // The published 2F-85 model: fingertips 18.7 mm past the TCP, knuckles the widest part at
  // +-74.5 mm (full opening) from 20 to 41 mm behind the TCP. Measured on MuJoCo's geoms, in the
  // hand frame, with the gripper fully open.
  const SceneConfig scene = defaultScene();
  World world(scene, 1);
  MjDataPtr d = world.makeData();
  world.setGripperOpening(d.get(), scene.gripper.stroke_m);
  mj_kinematics(world.model(), d.get());
  const mjModel* m = world.model();
  const Eigen::Isometry3d hand = bodyPose(d.get(), world.bodyId("panda_hand"));
  double widest = 0, tip = -1, knuckle_near = 1, knuckle_far = 0;
  const double tcp = scene.gripper.flange_to_tcp_m;
  for (int g = 0; g < m->ngeom; ++g) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, g);
    if (!name) continue;
    const std::string n = name;
    if (n.rfind("gripper_", 0) != 0 && n.find("_finger") == std::string::npos &&
        n.find("_knuckle") == std::string::npos)
      continue;
    Eigen::Matrix3d r;
    for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = d->geom_xmat[9 * g + i];
    const Eigen::Vector3d c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner_local((k & 1 ? 1 : -1) * m->geom_size[3 * g],
                                         (k & 2 ? 1 : -1) * m->geom_size[3 * g + 1],
                                         (k & 4 ? 1 : -1) * m->geom_size[3 * g + 2]);
      const Eigen::Vector3d p = hand.inverse() * (c + r * corner_local);
      widest = std::max(widest, std::abs(p.y()));
      tip = std::max(tip, p.z() - tcp);
      if (n.find("_knuckle") != std::string::npos) {
        knuckle_near = std::min(knuckle_near, tcp - p.z());
        knuckle_far = std::max(knuckle_far, tcp - p.z());
      }
    }
  }
  EXPECT_NEAR(widest, 0.0745, 1e-9) << "the knuckles at full opening";
  EXPECT_NEAR(tip, 0.0187, 1e-9) << "fingertips past the TCP";
  EXPECT_NEAR(knuckle_near, 0.020, 1e-9);
  EXPECT_NEAR(knuckle_far, 0.041, 1e-9);
}

}  // namespace
}  // namespace ortamp
