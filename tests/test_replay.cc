// An independent check of the motions the environment accepts: every recorded segment is replayed
// in the exported model (the MJCF `ortamp export` writes) with MuJoCo's own collision pass
// (mj_kinematics + mj_collision, not World), at sub-steps between its waypoints, with the held
// object's free body carried at the tcp site. The planner's soundness argument (ArmPlanner) says
// nothing penetrates deeper than the collision tolerance between checked configurations; this
// measures it from outside.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "agents/agent.h"
#include "sim/common/random.h"
#include "sim/model/instance.h"
#include "sim/model/scene_builder.h"
#include "sim/physics/world.h"
#include "sim/task/env.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;

// The exported model, driven only through MuJoCo's API and names.
class Replayer {
 public:
  Replayer(const SceneConfig& scene, const Instance& instance) : scene_(scene) {
    m_ = compileMjcf(buildSceneXml(scene, instance), "export");
    d_ = mj_makeData(m_);
    const auto qadr = [&](const std::string& joint) {
      const int j = mj_name2id(m_, mjOBJ_JOINT, joint.c_str());
      EXPECT_GE(j, 0) << joint;
      return m_->jnt_qposadr[j];
    };
    base_ = qadr("base_x");
    for (int i = 0; i < 7; ++i) arm_[i] = qadr("panda_joint" + std::to_string(i + 1));
    fingers_[0] = qadr("panda_finger_joint1");
    fingers_[1] = qadr("panda_finger_joint2");
    for (int i = 0; i < instance.numObjects(); ++i) {
      objects_.push_back(qadr("object_" + std::to_string(i) + "_free"));
      object_geoms_.push_back(mj_name2id(m_, mjOBJ_GEOM, ("object_" + std::to_string(i)).c_str()));
    }
    tcp_ = mj_name2id(m_, mjOBJ_SITE, "tcp");
    const int hand = mj_name2id(m_, mjOBJ_BODY, "panda_hand");
    for (int g = 0; g < m_->ngeom; ++g)
      for (int b = m_->geom_bodyid[g]; b > 0; b = m_->body_parentid[b])
        if (b == hand) gripper_geoms_.insert(g);
  }
  ~Replayer() {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }

  // The deepest penetration (metres, >= 0) of the state, and the pair.
  double depth(const std::vector<ObjectXY>& board, int held, const RobotConfig& c,
               std::string* pair) {
    d_->qpos[base_] = c.base_x_m;
    for (int i = 0; i < 7; ++i) d_->qpos[arm_[i]] = c.arm_q_rad[i];
    const double opening =
        held >= 0 ? 2 * scene_.object.radius_m : scene_.gripper.pregrasp_opening_m;
    d_->qpos[fingers_[0]] = d_->qpos[fingers_[1]] = 0.5 * opening;
    const double z = scene_.shelf.board_top_z_m + 0.5 * scene_.object.height_m;
    for (size_t i = 0; i < board.size(); ++i) {
      double* q = d_->qpos + objects_[i];
      q[0] = board[i].x_m;
      q[1] = board[i].y_m;
      q[2] = z;
      q[3] = 1;
      q[4] = q[5] = q[6] = 0;
    }
    mj_kinematics(m_, d_);
    if (held >= 0) {
      // Centre at the tcp site, the cylinder's axis along the hand x: R = [-z_h, y_h, x_h].
      const double* p = d_->site_xpos + 3 * tcp_;
      const double* r = d_->site_xmat + 9 * tcp_;
      double mat[9];
      for (int row = 0; row < 3; ++row) {
        mat[3 * row + 0] = -r[3 * row + 2];
        mat[3 * row + 1] = r[3 * row + 1];
        mat[3 * row + 2] = r[3 * row + 0];
      }
      double* q = d_->qpos + objects_[held];
      for (int i = 0; i < 3; ++i) q[i] = p[i];
      mju_mat2Quat(q + 3, mat);
      mj_kinematics(m_, d_);
    }
    mj_collision(m_, d_);
    EXPECT_EQ(d_->warning[mjWARN_CONTACTFULL].number, 0);
    double deepest = 0;
    for (int i = 0; i < d_->ncon; ++i) {
      const mjContact& con = d_->contact[i];
      if (held >= 0) {
        const int hg = object_geoms_[held];
        const int other = con.geom1 == hg ? con.geom2 : con.geom2 == hg ? con.geom1 : -1;
        if (other >= 0 && gripper_geoms_.count(other)) continue;  // the grip
      }
      if (-con.dist > deepest) {
        deepest = -con.dist;
        const char* a = mj_id2name(m_, mjOBJ_GEOM, con.geom1);
        const char* b = mj_id2name(m_, mjOBJ_GEOM, con.geom2);
        *pair = std::string(a ? a : "?") + "|" + (b ? b : "?");
      }
    }
    return deepest;
  }

 private:
  const SceneConfig& scene_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  int base_ = -1, tcp_ = -1;
  int arm_[7] = {};
  int fingers_[2] = {};
  std::vector<int> objects_, object_geoms_;
  std::set<int> gripper_geoms_;
};

struct Tally {
  int segments = 0, configurations = 0;
  double deepest = 0;
  std::string where;
};

// Replays one step's segments: the board before the step, except after a release.
void replayStep(Replayer& rep, const StepResult& r, const std::vector<ObjectXY>& before,
                const std::vector<ObjectXY>& after, int substeps, Tally* t) {
  for (const Segment& seg : r.info.segments) {
    const bool released = seg.sub_action == "iv" && seg.held < 0 &&
                          (seg.phase == "retreat" || seg.phase == "to_home");
    const std::vector<ObjectXY>& board = released ? after : before;
    ++t->segments;
    for (size_t k = 0; k < seg.path.size(); ++k) {
      const int parts = k + 1 < seg.path.size() ? substeps : 1;
      for (int j = 0; j < parts; ++j) {
        const RobotConfig c =
            parts == 1 ? seg.path[k] : interpolate(seg.path[k], seg.path[k + 1], double(j) / parts);
        std::string pair;
        const double depth = rep.depth(board, seg.held, c, &pair);
        ++t->configurations;
        if (depth > t->deepest) {
          t->deepest = depth;
          t->where = "step " + std::to_string(seg.step) + " " + seg.sub_action + " " + seg.phase +
                     " waypoint " + std::to_string(k) + ": " + pair;
        }
      }
    }
  }
}

TEST(IndependentReplay, AcceptedMotionsPenetrateNothingDeeperThanOneMillimetre) {
  const SceneConfig scene = defaultScene();
  Tally tally;
  int episodes = 0;
  // Fresh instances (never the kept sets), random actions and the vfh_plus baseline.
  for (int n : {5, 10, 15}) {
    auto world = std::make_shared<const World>(scene, n);
    for (const char* agent_name : {"random", "vfh_plus"}) {
      const int count = std::string(agent_name) == "random" ? 24 : 6;
      for (int e = 0; e < count; ++e) {
        const uint64_t seed = 7000 + 100 * n + e;
        const Instance inst = generateInstance(scene, n, seed);
        Replayer rep(scene, inst);
        Env env(world);
        env.setRecordMotions(true);
        std::unique_ptr<Agent> agent = AgentRegistry::instance().make(agent_name);
        Observation obs = env.reset(inst, seed);
        agent->reset(seed);
        while (!env.done()) {
          const std::vector<ObjectXY> before = env.objects();
          const StepResult r = env.step(agent->act(obs));
          replayStep(rep, r, before, env.objects(), 4, &tally);
          obs = r.observation;
        }
        ++episodes;
      }
    }
  }
  std::printf(
      "independent replay: %d episodes, %d accepted segments, %d configurations, deepest "
      "penetration %.3f mm (%s)\n",
      episodes, tally.segments, tally.configurations, 1000 * tally.deepest, tally.where.c_str());
  EXPECT_GE(tally.segments, 2000);
  EXPECT_LE(tally.deepest, 1e-3) << tally.where;
}

}  // namespace
}  // namespace ortamp
