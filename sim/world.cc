#include "sim/world.h"

#include <cmath>
#include <cstring>

#include "sim/errors.h"
#include "sim/mujoco_guard.h"
#include "sim/scene_builder.h"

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
  base_qpos_ = model_->jnt_qposadr[mj_name2id(model_, mjOBJ_JOINT, kBaseJoint)];
  for (int i = 0; i < 7; ++i) {
    const int j = mj_name2id(model_, mjOBJ_JOINT, armJointName(i).c_str());
    arm_qpos_[i] = model_->jnt_qposadr[j];
  }
  for (int i = 0; i < 2; ++i) {
    const std::string name = "panda_finger_joint" + std::to_string(i + 1);
    finger_qpos_[i] = model_->jnt_qposadr[mj_name2id(model_, mjOBJ_JOINT, name.c_str())];
  }
  held_geom_ = geomId(kHeldGeom);
  for (int i = 0; i < num_objects; ++i) {
    const int b = bodyId(objectBodyName(i));
    object_mocap_.push_back(model_->body_mocapid[b]);
    object_geom_.push_back(model_->body_geomadr[b]);
  }

  // Candidate pairs: what mj_collision's filters let through (contype/conaffinity, same weld
  // body, parent weld body unless one is the world, explicit excludes), robot geoms only, since
  // static geoms never collide with each other here.
  const mjModel* m = model_;
  const auto excluded = [m](int b1, int b2) {
    const int sig1 = ((b1 + 1) << 16) + b2 + 1, sig2 = ((b2 + 1) << 16) + b1 + 1;
    for (int i = 0; i < m->nexclude; ++i)
      if (m->exclude_signature[i] == sig1 || m->exclude_signature[i] == sig2) return true;
    return false;
  };
  for (int g1 = 0; g1 < m->ngeom; ++g1)
    for (int g2 = g1 + 1; g2 < m->ngeom; ++g2) {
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
      if (m->geom_type[g1] <= m->geom_type[g2])
        pairs_.emplace_back(g1, g2);
      else
        pairs_.emplace_back(g2, g1);
    }
}

World::~World() { mj_deleteModel(model_); }

std::string World::pairName(int g1, int g2) const {
  // Unnamed geoms (link capsules) are named by their body.
  const auto label = [&](int g) {
    if (const char* n = mj_id2name(model_, mjOBJ_GEOM, g)) return std::string(n);
    const char* body = mj_id2name(model_, mjOBJ_BODY, model_->geom_bodyid[g]);
    return std::string(body ? body : "geom") + "#" + std::to_string(g);
  };
  return label(g1) + "|" + label(g2);
}

namespace {

// True when a geom with centre p and bounding radius r lies wholly outside box geom b (in any
// orientation): then no contact between them can penetrate, so the narrow phase may be skipped.
// The big shelf boards and the chassis pass every bounding-sphere test near them; this test is
// what keeps the narrow phase to the pairs that are really close.
bool outsideBox(const mjModel* m, const mjData* d, int b, const double* p, double r) {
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
  return out2 > r * r;
}

}  // namespace

bool World::inCollision(mjData* d, double tolerance_m, std::string* first_pair) const {
  updatePoses(d);
  thread_local mjContact contacts[mjMAXCONPAIR];
  const mjModel* m = model_;
  int hit = -1;
  // One guard for the whole pass; nothing inside has a destructor, so MuJoCo's error jump is safe.
  guardedMujocoCall([&] {
    for (size_t k = 0; k < pairs_.size() && hit < 0; ++k) {
      const int g1 = pairs_[k].first, g2 = pairs_[k].second;
      const double* p1 = d->geom_xpos + 3 * g1;
      const double* p2 = d->geom_xpos + 3 * g2;
      const double dx = p1[0] - p2[0], dy = p1[1] - p2[1], dz = p1[2] - p2[2];
      const double r1 = m->geom_rbound[g1], r2 = m->geom_rbound[g2];
      if (dx * dx + dy * dy + dz * dz > (r1 + r2) * (r1 + r2)) continue;
      if (m->geom_type[g2] == mjGEOM_BOX && outsideBox(m, d, g2, p1, r1)) continue;
      if (m->geom_type[g1] == mjGEOM_BOX && outsideBox(m, d, g1, p2, r2)) continue;
      mjfCollision narrow = mjCOLLISIONFUNC[m->geom_type[g1]][m->geom_type[g2]];
      if (!narrow) continue;
      const int n = narrow(m, d, contacts, g1, g2, 0.0);
      for (int i = 0; i < n; ++i)
        if (contacts[i].dist < -tolerance_m) hit = static_cast<int>(k);
    }
  });
  if (hit >= 0 && first_pair) *first_pair = pairName(pairs_[hit].first, pairs_[hit].second);
  return hit >= 0;
}

MjDataPtr World::makeData() const {
  MjDataPtr d(mj_makeData(model_));
  if (!d) throw UserError("MuJoCo could not allocate mjData");
  setBase(d.get(), scene_.base.x_nominal_m);
  setArm(d.get(), scene_.arm.q_home_rad);
  setGripperOpening(d.get(), scene_.gripper.stroke_m);
  setHeldObject(d.get(), -1);
  return d;
}

void World::setBase(mjData* d, double base_x_m) const { d->qpos[base_qpos_] = base_x_m; }

void World::setArm(mjData* d, const ArmQ& q) const {
  for (int i = 0; i < 7; ++i) d->qpos[arm_qpos_[i]] = q[i];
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
    double* p = d->mocap_pos + 3 * object_mocap_[i];
    p[0] = objects[i].x_m;
    p[1] = objects[i].y_m;
    p[2] = z;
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
  // Whichever of the pair (object on the board, its copy in the hand) is inactive goes far below
  // the floor, where nothing can touch it.
  const int held = heldObject(d);
  const int hidden = held >= 0 ? object_geom_[held] : held_geom_;
  double* p = d->geom_xpos + 3 * hidden;
  p[0] = 0;
  p[1] = 0;
  p[2] = -50.0 - hidden;  // distinct spots, so two hidden geoms never meet
}

CollisionReport World::collide(mjData* d, double tolerance_m) const {
  updatePoses(d);
  d->warning[mjWARN_CONTACTFULL].number = 0;
  guardedMujocoCall([&] { mj_collision(model_, d); });
  if (d->warning[mjWARN_CONTACTFULL].number > 0)
    throw UserError("MuJoCo's contact buffer overflowed; raise nconmax in the scene");
  CollisionReport r;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if (c.dist >= -tolerance_m) continue;
    if (r.penetrating_contacts++ == 0) r.first_pair = pairName(c.geom1, c.geom2);
  }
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
