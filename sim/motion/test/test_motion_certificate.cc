// The bounds that certify a motion between two checked configurations (World::certificateBounds)
// against the motion itself: every point of a geom's bounding sphere, followed along the line at
// fine steps, must satisfy |p(t) - p(0)| + |p(t) - p(1)| <= S for its group (see ArmPlanner),
// in the world frame for the world groups and in a lower link's frame for the robot's own pairs.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

#include "sim/model/scene_builder.h"
#include "sim/physics/world.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;
using testing_support::randomArmQ;

struct Frame {
  Eigen::Vector3d pos;
  Eigen::Matrix3d rot;  // columns: the geom's axes in the world
};

Frame geomFrame(const mjData* d, int g) {
  Frame f;
  f.pos = Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * g);
  f.rot = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->geom_xmat + 9 * g);
  return f;
}

// Levels computed here from the model's body tree, independently of World.
int levelOf(const mjModel* m, int g) {
  int level = 0;
  for (int i = 0; i < 7; ++i) {
    const int jb = m->jnt_bodyid[mj_name2id(m, mjOBJ_JOINT, armJointName(i).c_str())];
    for (int b = m->geom_bodyid[g]; b > 0; b = m->body_parentid[b])
      if (b == jb) {
        ++level;
        break;
      }
  }
  return level;
}

bool isRobotGeom(const mjModel* m, int g) {
  const int base = mj_name2id(m, mjOBJ_BODY, "base");
  for (int b = m->geom_bodyid[g]; b > 0; b = m->body_parentid[b])
    if (b == base) return true;
  return false;
}

struct Sampled {
  double worst_ratio = 0;  // max over points of (phi + psi) / S
  double slack_min = 1e9;  // min of S - (phi + psi)
};

// Follows the points of geom g (its bounding sphere: centre and 26 directions) along a..b, seen
// from geom `ref` (-1: the world), and compares with the bound S.
void follow(const World& w, mjData* d, const RobotConfig& a, const RobotConfig& b, int g, int ref,
            double bound, Sampled* out) {
  const mjModel* m = w.model();
  std::vector<Eigen::Vector3d> local = {Eigen::Vector3d::Zero()};
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z) local.push_back(Eigen::Vector3d(x, y, z).normalized() * m->geom_rbound[g]);
  const int steps = 64;
  std::vector<std::vector<Eigen::Vector3d>> seen(steps + 1);
  for (int s = 0; s <= steps; ++s) {
    w.setRobot(d, interpolate(a, b, double(s) / steps));
    w.updatePoses(d);
    const Frame f = geomFrame(d, g);
    Frame r{Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity()};
    if (ref >= 0) r = geomFrame(d, ref);
    for (const Eigen::Vector3d& v : local)
      seen[s].push_back(r.rot.transpose() * (f.pos + f.rot * v - r.pos));
  }
  for (size_t p = 0; p < local.size(); ++p)
    for (int s = 0; s <= steps; ++s) {
      const double sum = (seen[s][p] - seen[0][p]).norm() + (seen[s][p] - seen[steps][p]).norm();
      out->worst_ratio = std::max(out->worst_ratio, sum / bound);
      out->slack_min = std::min(out->slack_min, bound - sum);
    }
}

// Random lines of several lengths, empty-handed and holding an object: no sampled point
// exceeds its group's bound.
TEST(MotionCertificate, BoundsHoldAlongTheLineForEveryGroup) {
  const SceneConfig scene = defaultScene();
  World w(scene, 3);
  const mjModel* m = w.model();
  MjDataPtr d = w.makeData();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<int> robot;
  for (int g = 0; g < m->ngeom; ++g)
    if (isRobotGeom(m, g)) robot.push_back(g);
  const int held_geom = m->body_geomadr[w.bodyId(objectBodyName(1))];
  Sampled world_groups, own_pairs;
  int lines = 0;
  for (double length : {0.01, 0.05, 0.2, 0.8}) {
    for (int trial = 0; trial < 6; ++trial) {
      const int held = trial % 2 ? 1 : -1;
      w.setHeldObject(d.get(), held);
      RobotConfig a{scene.base.x_min_m + 0.3 * (trial % 3), randomArmQ(rng, scene.arm)};
      RobotConfig b = a;
      b.base_x_m += 0.3 * length * normal(rng);
      for (double& q : b.arm_q_rad) q += length * normal(rng);
      w.setRobot(d.get(), a);
      const World::MotionProbe pa = w.probeMotion(d.get(), 0.1, 0.03, 0.0);
      w.setRobot(d.get(), b);
      const World::MotionProbe pb = w.probeMotion(d.get(), 0.1, 0.03, 0.0);
      const auto bounds = w.certificateBounds(a, pa, b, pb);
      std::vector<int> geoms = robot;
      if (held >= 0) geoms.push_back(held_geom);
      for (int g : geoms) {
        const int k = g == held_geom ? 7 : levelOf(m, g);
        if (k == 0) continue;
        follow(w, d.get(), a, b, g, -1, bounds[World::groupIndex(k, -1)], &world_groups);
        for (int h : robot) {
          const int lo = levelOf(m, h);
          if (lo >= k) continue;
          follow(w, d.get(), a, b, g, h, bounds[World::groupIndex(k, lo)], &own_pairs);
        }
      }
      ++lines;
    }
  }
  std::printf("%d lines: worst (phi + psi) / S = %.3f against the world, %.3f between links\n",
              lines, world_groups.worst_ratio, own_pairs.worst_ratio);
  EXPECT_GE(world_groups.slack_min, -1e-9);
  EXPECT_GE(own_pairs.slack_min, -1e-9);
  // And not vacuous: some point comes within a factor of 3 of its bound.
  EXPECT_GT(world_groups.worst_ratio, 0.33);
}

// On a short Cartesian step of the hand (what an approach line is made of), the chord bound is
// what certifies: much tighter than the joint-wise one of World::motionBound.
TEST(MotionCertificate, ChordBoundIsTightOnShortSteps) {
  const SceneConfig scene = defaultScene();
  World w(scene, 1);
  MjDataPtr d = w.makeData();
  const RobotConfig a{scene.base.x_nominal_m, scene.arm.q_home_rad};
  RobotConfig b = a;
  // Joints 2 and 4 against each other: the hand moves little while both joints turn.
  b.arm_q_rad[1] += 0.05;
  b.arm_q_rad[3] += 0.05;
  b.arm_q_rad[5] -= 0.05;
  w.setRobot(d.get(), a);
  const World::MotionProbe pa = w.probeMotion(d.get(), 0.1, 0.03, 0.0);
  w.setRobot(d.get(), b);
  const World::MotionProbe pb = w.probeMotion(d.get(), 0.1, 0.03, 0.0);
  const double hand = w.certificateBounds(a, pa, b, pb)[World::groupIndex(7, -1)];
  EXPECT_LT(hand, 0.5 * w.motionBound(a, b));
  EXPECT_GT(hand, 0.0);
}

}  // namespace
}  // namespace ortamp
