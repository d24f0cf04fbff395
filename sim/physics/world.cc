#include "sim/physics/world.h"

#include <cmath>
#include <cstring>

#include "sim/common/errors.h"
#include "sim/model/scene_builder.h"
#include "sim/physics/mujoco_guard.h"

namespace ortamp {

mjModel* compileMjcf(const std::string& xml, const std::string& name_for_errors) {
  installMujocoHandlers();
  // mjVFS holds 2000 file slots (about 2 MB): keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
    throw UserError(name_for_errors + ": cannot stage the MJCF in MuJoCo's virtual file system");
  const int idx = mj_findFileVFS(vfs.get(), file);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = nullptr;
  guardedMujocoCall([&] { m = mj_loadXML(file, vfs.get(), error, sizeof error); });
  mj_deleteVFS(vfs.get());
  if (!m) throw UserError(name_for_errors + ": MuJoCo could not compile the scene: " + error);
  return m;
}

World::World(const SceneConfig& scene, int num_objects) : scene_(scene), num_objects_(num_objects) {
  if (num_objects < 1) throw UserError("a world needs at least one object");
  // Initial positions in a row at the front: setObjects moves them per mjData.
  Instance row;
  for (int i = 0; i < num_objects; ++i)
    row.objects.push_back({scene.workspaceXMin() + scene.object.radius_m,
                           scene.workspaceYMin() + scene.object.radius_m});
  model_ = compileMjcf(buildSceneXml(scene, row), "scene '" + scene.name + "'");
  const mjModel* m = model_;
  base_qpos_ = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, kBaseJoint)];
  for (int i = 0; i < 7; ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, armJointName(i).c_str());
    arm_qpos_[i] = m->jnt_qposadr[j];
  }
  for (int i = 0; i < 2; ++i) {
    const std::string name = "panda_finger_joint" + std::to_string(i + 1);
    finger_qpos_[i] = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, name.c_str())];
  }
  hand_body_ = bodyId("panda_hand");
  std::vector<int> object_of_geom(m->ngeom, -1);
  for (int i = 0; i < num_objects; ++i) {
    const int b = bodyId(objectBodyName(i));
    object_qpos_.push_back(m->jnt_qposadr[m->body_jntadr[b]]);
    object_geom_.push_back(m->body_geomadr[b]);
    object_of_geom[m->body_geomadr[b]] = i;
  }
  // Robot bodies: the subtree of `base`; gripper bodies: the subtree of `panda_hand`.
  const int base_body = bodyId("base");
  const auto inSubtree = [m](int b, int root) {
    for (; b > 0; b = m->body_parentid[b])
      if (b == root) return true;
    return false;
  };
  const auto isRobot = [&](int g) { return inSubtree(m->geom_bodyid[g], base_body); };
  const auto isGripper = [&](int g) { return inSubtree(m->geom_bodyid[g], hand_body_); };

  // Candidate pairs: what mj_collision's filters let through (contype/conaffinity, same weld
  // body, parent weld body unless one is the world, explicit excludes) with a robot geom in them;
  // and for each object the pairs it has only while held (shelf, other objects), which skip the
  // filters: a held object is part of the arm.
  const auto excluded = [m](int b1, int b2) {
    const int sig1 = ((b1 + 1) << 16) + b2 + 1, sig2 = ((b2 + 1) << 16) + b1 + 1;
    for (int i = 0; i < m->nexclude; ++i)
      if (m->exclude_signature[i] == sig1 || m->exclude_signature[i] == sig2) return true;
    return false;
  };
  gripper_pairs_.resize(num_objects);
  object_pairs_.resize(num_objects);
  held_pairs_.resize(num_objects);
  for (int i = 0; i < 7; ++i) arm_joint_[i] = mj_name2id(m, mjOBJ_JOINT, armJointName(i).c_str());
  // A geom's level: the arm joints on the way from the base to its body.
  geom_level_.assign(m->ngeom, -1);
  for (int g = 0; g < m->ngeom; ++g) {
    if (!isRobot(g)) continue;
    robot_geoms_.push_back(g);
    int level = 0;
    for (int j : arm_joint_)
      if (inSubtree(m->geom_bodyid[g], m->jnt_bodyid[j])) ++level;
    geom_level_[g] = level;
    level_geoms_[level].push_back(g);
  }
  const auto groupOf = [](int level1, int level2) {
    const int k = std::max(level1, level2), lo = std::min(level1, level2);
    return k == lo ? kMotionGroups : groupIndex(k, lo);
  };
  const auto addPair = [&](std::vector<Pair>& list, int g1, int g2) {
    if (m->geom_type[g1] > m->geom_type[g2]) std::swap(g1, g2);
    const int o1 = object_of_geom[g1], o2 = object_of_geom[g2];
    Pair p{g1, g2, groupOf(geom_level_[g1], geom_level_[g2]), -1, kMotionGroups};
    if (o1 >= 0 || o2 >= 0) {
      // An object's pairs: with the shelf or another object they matter only while it is held
      // (at level 7 against the world); with a robot geom at level L the group is (L, world),
      // or (7, L) while held.
      p.object = o1 >= 0 ? o1 : o2;
      const int other = o1 >= 0 ? g2 : g1;
      const int level = geom_level_[other];
      p.group = level >= 0 ? groupOf(level, -1) : groupOf(7, -1);
      p.held_group = groupOf(7, level);
    }
    list.push_back(p);
  };
  for (int g1 = 0; g1 < m->ngeom; ++g1)
    for (int g2 = g1 + 1; g2 < m->ngeom; ++g2) {
      const int o1 = object_of_geom[g1], o2 = object_of_geom[g2];
      const int object = o1 >= 0 ? o1 : o2;
      const int other = o1 >= 0 ? g2 : g1;
      if (object >= 0 && !isRobot(other)) {
        // Object against the shelf or another object: resting contacts, unless held.
        if (m->geom_contype[other] == 0 && m->geom_conaffinity[other] == 0) continue;
        if (o1 >= 0) addPair(held_pairs_[o1], g1, g2);
        if (o2 >= 0) addPair(held_pairs_[o2], g1, g2);
        continue;
      }
      if (!isRobot(g1) && !isRobot(g2)) continue;
      if (object >= 0) {
        // Object against a robot geom: through the filters, except that a held object meets
        // every link, and never the gripper holding it.
        addPair(isGripper(other) ? gripper_pairs_[object] : object_pairs_[object], g1, g2);
        continue;
      }
      if (!((m->geom_contype[g1] & m->geom_conaffinity[g2]) ||
            (m->geom_contype[g2] & m->geom_conaffinity[g1])))
        continue;
      const int b1 = m->geom_bodyid[g1], b2 = m->geom_bodyid[g2];
      const int w1 = m->body_weldid[b1], w2 = m->body_weldid[b2];
      if (w1 == w2) continue;
      if (w1 && w2 &&
          (w1 == m->body_weldid[m->body_parentid[w2]] ||
           w2 == m->body_weldid[m->body_parentid[w1]]))
        continue;
      if (excluded(b1, b2)) continue;
      addPair(pairs_, g1, g2);
    }

  // Reach of each arm joint: every point distal to joint i lies within R_i of the joint's origin
  // (on its axis), by the triangle inequality over the body offsets, plus the finger slides, plus
  // each geom's bounding sphere; a held object counts as a sphere around the TCP.
  std::vector<double> body_offset(m->nbody, 0.0);
  const double held_reach = scene.gripper.flange_to_tcp_m +
                            std::hypot(scene.object.radius_m, 0.5 * scene.object.height_m);
  for (int i = 0; i < 7; ++i) {
    const int root = m->jnt_bodyid[arm_joint_[i]];
    double reach = 0;
    for (int b = 0; b < m->nbody; ++b) {
      if (!inSubtree(b, root)) continue;
      // Bodies come after their parents, so the parent's offset is known.
      double off = 0;
      if (b != root) {
        off = body_offset[m->body_parentid[b]] + mju_norm3(m->body_pos + 3 * b);
        for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j)
          if (m->jnt_type[j] == mjJNT_SLIDE)
            off += std::max(std::abs(m->jnt_range[2 * j]), std::abs(m->jnt_range[2 * j + 1]));
      }
      body_offset[b] = off;
      for (int g = m->body_geomadr[b]; g >= 0 && g < m->body_geomadr[b] + m->body_geomnum[b]; ++g)
        reach = std::max(reach, off + mju_norm3(m->geom_pos + 3 * g) + m->geom_rbound[g]);
      if (b == hand_body_) reach = std::max(reach, off + held_reach);
    }
    joint_reach_m_[i] = reach;
  }
}

World::~World() { mj_deleteModel(model_); }

std::string World::pairName(int g1, int g2) const {
  // Unnamed geoms are named by their body.
  const auto label = [&](int g) {
    if (const char* n = mj_id2name(model_, mjOBJ_GEOM, g)) return std::string(n);
    const char* body = mj_id2name(model_, mjOBJ_BODY, model_->geom_bodyid[g]);
    return std::string(body ? body : "geom") + "#" + std::to_string(g);
  };
  return label(g1) + "|" + label(g2);
}

namespace {

// The distance from point p to box geom b (0 inside). A geom with centre p and bounding radius r
// is at least this minus r away from the box: the big shelf boards and the chassis pass every
// bounding-sphere test near them; this bound is what keeps the narrow phase to the pairs that are
// really close.
double boxDistance(const mjModel* m, const mjData* d, int b, const double* p) {
  const double* c = d->geom_xpos + 3 * b;
  const double* R = d->geom_xmat + 9 * b;  // row-major: columns are the box axes in the world
  const double* half = m->geom_size + 3 * b;
  const double v[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  double out2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double local = R[i] * v[0] + R[3 + i] * v[1] + R[6 + i] * v[2];
    const double excess = std::abs(local) - half[i];
    if (excess > 0) out2 += excess * excess;
  }
  return std::sqrt(out2);
}

}  // namespace

template <typename Visit, typename Near>
void World::forEachActivePair(const mjData* d, Visit&& visit, Near&& near) const {
  const int held = heldObject(d);
  for (const Pair& p : pairs_)
    if (!visit(p)) return;
  for (int k = 0; k < num_objects_; ++k) {
    // The held object rides in the hand: always against the arm, never against its gripper.
    if (k != held && !near(k)) continue;
    for (const Pair& p : object_pairs_[k])
      if (!visit(p)) return;
    if (k == held) continue;
    for (const Pair& p : gripper_pairs_[k])
      if (!visit(p)) return;
  }
  if (held >= 0)
    for (const Pair& p : held_pairs_[held])
      if (!visit(p)) return;
}

bool World::checksPair(const std::string& geom1, const std::string& geom2, int held) const {
  const int a = geomId(geom1), b = geomId(geom2);
  MjDataPtr d = makeData();
  setHeldObject(d.get(), held);
  bool found = false;
  forEachActivePair(
      d.get(),
      [&](const Pair& p) {
        found = (p.g1 == a && p.g2 == b) || (p.g1 == b && p.g2 == a);
        return !found;
      },
      [](int) { return true; });
  return found;
}

size_t World::candidatePairs() const {
  size_t n = pairs_.size();
  for (const auto& list : gripper_pairs_) n += list.size();
  for (const auto& list : object_pairs_) n += list.size();
  return n;
}

double World::clearance(mjData* d, double margin_m, double tolerance_m,
                        std::string* closest_pair) const {
  return scanPairs(d, margin_m, margin_m, tolerance_m, nullptr, closest_pair);
}

double World::scanPairs(mjData* d, double cap_m, double exact_within_m, double tolerance_m,
                        double* groups, std::string* closest_pair) const {
  updatePoses(d);
  thread_local mjContact contacts[mjMAXCONPAIR];
  const mjModel* m = model_;
  double closest = cap_m;  // over all pairs
  double single = cap_m;   // the one slot when there are no groups
  if (groups) std::fill(groups, groups + kMotionGroups + 1, cap_m);
  const Pair* closest_p = nullptr;
  // The box around every robot geom's bounding sphere (the held object's included): an object
  // farther from it than its own bounding radius plus the cap meets no robot geom within the
  // cap, so its pairs are skipped as a whole (most of the board, most of the time).
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  const auto grow = [&](int g) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], d->geom_xpos[3 * g + i] - m->geom_rbound[g]);
      hi[i] = std::max(hi[i], d->geom_xpos[3 * g + i] + m->geom_rbound[g]);
    }
  };
  for (int g : robot_geoms_) grow(g);
  const int held = heldObject(d);
  if (held >= 0) grow(object_geom_[held]);
  const auto near = [&](int k) {
    const int g = object_geom_[k];
    double out2 = 0;
    for (int i = 0; i < 3; ++i) {
      const double v = d->geom_xpos[3 * g + i];
      const double e = v < lo[i] ? lo[i] - v : v > hi[i] ? v - hi[i] : 0.0;
      out2 += e * e;
    }
    const double r = m->geom_rbound[g] + (groups ? cap_m : closest);
    return out2 <= r * r;
  };
  // One guard for the whole pass; nothing inside has a destructor, so MuJoCo's error jump is safe.
  guardedMujocoCall([&] {
    forEachActivePair(
        d,
        [&](const Pair& p) {
          double& slot =
              groups ? groups[p.object >= 0 && p.object == held ? p.held_group : p.group] : single;
          const int g1 = p.g1, g2 = p.g2;
          const double* p1 = d->geom_xpos + 3 * g1;
          const double* p2 = d->geom_xpos + 3 * g2;
          const double dx = p1[0] - p2[0], dy = p1[1] - p2[1], dz = p1[2] - p2[2];
          const double r1 = m->geom_rbound[g1], r2 = m->geom_rbound[g2];
          const double reach = r1 + r2 + slot;
          const double dist2 = dx * dx + dy * dy + dz * dz;
          if (dist2 > reach * reach) return true;
          // A lower bound on the pair's distance from its bounding volumes: the spheres, and a
          // sphere against a box.
          double bound = std::sqrt(dist2) - r1 - r2;
          if (m->geom_type[g2] == mjGEOM_BOX)
            bound = std::max(bound, boxDistance(m, d, g2, p1) - r1);
          if (m->geom_type[g1] == mjGEOM_BOX)
            bound = std::max(bound, boxDistance(m, d, g1, p2) - r2);
          if (bound >= slot) return true;
          double found = slot;
          if (bound >= exact_within_m) {
            // Far enough that the bound serves a certificate as well as the exact distance.
            found = bound;
          } else if (mjfCollision narrow = mjCOLLISIONFUNC[m->geom_type[g1]][m->geom_type[g2]]) {
            const int n = narrow(m, d, contacts, g1, g2, slot);
            for (int i = 0; i < n; ++i) found = std::min(found, contacts[i].dist);
          }
          if (found < slot) slot = found;
          if (found < closest) {
            closest = found;
            closest_p = &p;
          }
          return closest >= -tolerance_m;
        },
        near);
  });
  if (closest_p && closest_pair) *closest_pair = pairName(closest_p->g1, closest_p->g2);
  return closest;
}

World::MotionProbe World::probeMotion(mjData* d, double cap_m, double exact_within_m,
                                      double tolerance_m, std::string* closest_pair) const {
  MotionProbe probe;
  probe.held = heldObject(d);
  double groups[kMotionGroups + 1];
  probe.clearance_m = scanPairs(d, cap_m, exact_within_m, tolerance_m, groups, closest_pair);
  std::copy(groups, groups + kMotionGroups, probe.group_clearance_m.begin());
  const mjModel* m = model_;
  const int held = heldObject(d);
  for (int i = 0; i < 7; ++i) {
    const double* o = d->xanchor + 3 * arm_joint_[i];
    const double* w = d->xaxis + 3 * arm_joint_[i];  // unit length
    const auto fromAxis = [&](int g) {
      const double* p = d->geom_xpos + 3 * g;
      const double v[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
      const double c[3] = {v[1] * w[2] - v[2] * w[1], v[2] * w[0] - v[0] * w[2],
                           v[0] * w[1] - v[1] * w[0]};
      return std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) + m->geom_rbound[g];
    };
    for (int k = i + 1; k <= 7; ++k) {
      double r = 0;
      for (int g : level_geoms_[k]) r = std::max(r, fromAxis(g));
      if (k == 7 && held >= 0) r = std::max(r, fromAxis(object_geom_[held]));
      probe.axis_reach_m[k][i] = r;
    }
  }
  const auto pose = [&](int g) {
    std::array<double, 12> x;
    std::copy(d->geom_xpos + 3 * g, d->geom_xpos + 3 * g + 3, x.begin());
    std::copy(d->geom_xmat + 9 * g, d->geom_xmat + 9 * g + 9, x.begin() + 3);
    return x;
  };
  probe.geom_pose.reserve(robot_geoms_.size() + 1);
  for (int g : robot_geoms_) probe.geom_pose.push_back(pose(g));
  if (held >= 0) probe.geom_pose.push_back(pose(object_geom_[held]));
  return probe;
}

std::array<double, World::kMotionGroups> World::certificateBounds(const RobotConfig& a,
                                                                  const MotionProbe& pa,
                                                                  const RobotConfig& b,
                                                                  const MotionProbe& pb) const {
  std::array<double, 7> dq;
  for (int i = 0; i < 7; ++i) dq[i] = std::abs(b.arm_q_rad[i] - a.arm_q_rad[i]);
  const double dx = std::abs(b.base_x_m - a.base_x_m);
  std::array<double, kMotionGroups> bounds{};
  for (int k = 0; k <= 7; ++k) {
    // travel[i]: what joint i contributes to a level-k point's travel; from the wrist inwards,
    // so the growth term (joints between i and k) is known.
    std::array<double, 7> travel{};
    double growth = 0;
    for (int i = k - 1; i >= 0; --i) {
      const double rho = std::min(joint_reach_m_[i],
                                  std::min(pa.axis_reach_m[k][i], pb.axis_reach_m[k][i]) + growth);
      travel[i] = dq[i] * rho;
      growth += dq[i] * joint_reach_m_[i];
    }
    // Group (k, m) for a level m >= 0: joints m..k-1 (0-based); for the world, all of them and
    // the base.
    double sum = 0;
    for (int m = k - 1; m >= 0; --m) {
      sum += travel[m];
      bounds[groupIndex(k, m)] = sum;
    }
    bounds[groupIndex(k, -1)] = sum + dx;
  }

  // The chord bound for the world groups: the longest chord per level, then A per level.
  std::array<double, 8> chord{};
  if (pa.geom_pose.size() != pb.geom_pose.size() || pa.held != pb.held) return bounds;
  for (size_t j = 0; j < pa.geom_pose.size(); ++j) {
    const bool is_held = j >= robot_geoms_.size();
    const int g = is_held ? object_geom_[pa.held] : robot_geoms_[j];
    const int level = is_held ? 7 : geom_level_[g];
    const auto& x0 = pa.geom_pose[j];
    const auto& x1 = pb.geom_pose[j];
    const double dc =
        std::sqrt((x1[0] - x0[0]) * (x1[0] - x0[0]) + (x1[1] - x0[1]) * (x1[1] - x0[1]) +
                  (x1[2] - x0[2]) * (x1[2] - x0[2]));
    // |R1 - R0| (spectral norm) = 2 sin(theta / 2) = sqrt(3 - trace(R0^T R1)).
    double trace = 0;
    for (int e = 0; e < 9; ++e) trace += x0[3 + e] * x1[3 + e];
    const double spin = std::sqrt(std::max(0.0, 3.0 - trace));
    chord[level] = std::max(chord[level], dc + spin * model_->geom_rbound[g]);
  }
  for (int k = 1; k <= 7; ++k) {
    double accel = 0, lower = 0;  // lower: sum_{j<i} |dq_j|
    for (int i = 0; i < k; ++i) {
      double upper = 0;  // sum_{i<=j<k} |dq_j| R_j
      for (int j = i; j < k; ++j) upper += dq[j] * joint_reach_m_[j];
      accel += dq[i] * (2 * joint_reach_m_[i] * lower + upper);
      lower += dq[i];
    }
    const int gi = groupIndex(k, -1);
    bounds[gi] = std::min(bounds[gi], chord[k] + accel / 4);
  }
  return bounds;
}

bool World::inCollision(mjData* d, double tolerance_m, std::string* first_pair) const {
  // With a zero margin only penetrating contacts come back; the first deeper than the tolerance
  // ends the pass.
  return clearance(d, 0.0, tolerance_m, first_pair) < -tolerance_m;
}

double World::motionBound(const RobotConfig& a, const RobotConfig& b) const {
  double bound = std::abs(b.base_x_m - a.base_x_m);
  for (int i = 0; i < 7; ++i)
    bound += std::abs(b.arm_q_rad[i] - a.arm_q_rad[i]) * joint_reach_m_[i];
  return bound;
}

MjDataPtr World::makeData() const {
  MjDataPtr d(mj_makeData(model_));
  if (!d) throw UserError("MuJoCo could not allocate mjData");
  setBase(d.get(), scene_.base.x_nominal_m);
  setArm(d.get(), scene_.arm.q_home_rad);
  setGripperOpening(d.get(), scene_.gripper.pregrasp_opening_m);
  setHeldObject(d.get(), -1);
  return d;
}

void World::setBase(mjData* d, double base_x_m) const { d->qpos[base_qpos_] = base_x_m; }

void World::setArm(mjData* d, const ArmQ& q) const {
  for (int i = 0; i < 7; ++i) d->qpos[arm_qpos_[i]] = q[i];
}

void World::setRobot(mjData* d, const RobotConfig& c) const {
  setBase(d, c.base_x_m);
  setArm(d, c.arm_q_rad);
}

void World::setGripperOpening(mjData* d, double opening_m) const {
  for (int i = 0; i < 2; ++i) d->qpos[finger_qpos_[i]] = 0.5 * opening_m;
}

void World::setObjects(mjData* d, const std::vector<ObjectXY>& objects) const {
  if (static_cast<int>(objects.size()) != num_objects_)
    throw UserError("the world has " + std::to_string(num_objects_) + " objects, got " +
                    std::to_string(objects.size()));
  const double z = scene_.shelf.board_top_z_m + 0.5 * scene_.object.height_m;
  for (int i = 0; i < num_objects_; ++i) {
    double* q = d->qpos + object_qpos_[i];
    q[0] = objects[i].x_m;
    q[1] = objects[i].y_m;
    q[2] = z;
    q[3] = 1;
    q[4] = q[5] = q[6] = 0;
  }
}

void World::setHeldObject(mjData* d, int object) const {
  if (object < -1 || object >= num_objects_)
    throw UserError("held object " + std::to_string(object) + " does not exist");
  d->userdata[0] = object;
}

int World::heldObject(const mjData* d) const { return static_cast<int>(d->userdata[0]); }

void World::updatePoses(mjData* d) const {
  mj_kinematics(model_, d);
  const int held = heldObject(d);
  if (held < 0) return;
  // The held object rides in the hand: centre at the TCP, its axis (geom z) along the hand x,
  // i.e. the hand's rotation times Ry(+90 deg), whose columns are (-z_h, y_h, x_h).
  const double* hp = d->xpos + 3 * hand_body_;
  const double* hr = d->xmat + 9 * hand_body_;  // row-major: column k is hand axis k in the world
  const double tcp = scene_.gripper.flange_to_tcp_m;
  const int g = object_geom_[held];
  double* p = d->geom_xpos + 3 * g;
  double* r = d->geom_xmat + 9 * g;
  for (int row = 0; row < 3; ++row) {
    p[row] = hp[row] + tcp * hr[3 * row + 2];
    r[3 * row + 0] = -hr[3 * row + 2];
    r[3 * row + 1] = hr[3 * row + 1];
    r[3 * row + 2] = hr[3 * row + 0];
  }
}

CollisionReport World::collide(mjData* d, double tolerance_m) const {
  updatePoses(d);
  d->warning[mjWARN_CONTACTFULL].number = 0;
  guardedMujocoCall([&] { mj_collision(model_, d); });
  if (d->warning[mjWARN_CONTACTFULL].number > 0)
    throw UserError("MuJoCo's contact buffer overflowed; raise nconmax in the scene");
  const mjModel* m = model_;
  const int held = heldObject(d);
  const int held_geom = held >= 0 ? object_geom_[held] : -1;
  const auto inHand = [&](int g) {
    for (int b = m->geom_bodyid[g]; b > 0; b = m->body_parentid[b])
      if (b == hand_body_) return true;
    return false;
  };
  CollisionReport r;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (c.dist >= -tolerance_m) continue;
    if (held_geom >= 0 && (c.geom1 == held_geom || c.geom2 == held_geom) &&
        inHand(c.geom1 == held_geom ? c.geom2 : c.geom1))
      continue;  // the grip itself
    if (r.penetrating_contacts++ == 0) r.first_pair = pairName(c.geom1, c.geom2);
  }
  // MuJoCo's parent filter hides the hand's link from a geom in the hand; a held object is not
  // in the hand's body, so mj_collision already sees it against panda_link6.
  return r;
}

int World::geomId(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_GEOM, name.c_str());
  if (id < 0) throw UserError("the scene has no geom '" + name + "'");
  return id;
}

int World::bodyId(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_BODY, name.c_str());
  if (id < 0) throw UserError("the scene has no body '" + name + "'");
  return id;
}

}  // namespace ortamp
