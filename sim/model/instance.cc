#include "sim/model/instance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <nlohmann/json.hpp>

#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/common/random.h"

namespace ortamp {
namespace {

using nlohmann::json;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * unitInterval(rng);
}

double pointSegmentDistance(double px, double py, double ax, double ay, double bx, double by) {
  const double vx = bx - ax, vy = by - ay;
  const double len2 = vx * vx + vy * vy;
  double t = len2 > 0 ? ((px - ax) * vx + (py - ay) * vy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = px - (ax + t * vx), dy = py - (ay + t * vy);
  return std::hypot(dx, dy);
}

}  // namespace

bool graspableByCorridor(const SceneConfig& scene, const std::vector<ObjectXY>& objects,
                         int index) {
  return graspableByCorridor(scene.corridor, scene.shelf.front_x_m, scene.workspaceYMax(),
                             scene.object.radius_m, objects, index);
}

bool graspableByCorridor(const CorridorConfig& corridor, double front_x_m, double y_half_m,
                         double radius_m, const std::vector<ObjectXY>& objects, int index) {
  for (const std::vector<int>& in :
       corridorStrips(corridor, front_x_m, y_half_m, radius_m, objects, index))
    if (in.empty()) return true;
  return false;
}

std::vector<std::vector<int>> corridorStrips(const CorridorConfig& corridor, double front_x_m,
                                             double y_half_m, double radius_m,
                                             const std::vector<ObjectXY>& objects, int index) {
  const ObjectXY& c = objects.at(static_cast<size_t>(index));
  const double r = radius_m;
  const double w = corridor.half_width_m;
  const double finger_reach = corridor.tip_reach_m;
  std::vector<std::vector<int>> strips;
  for (double yaw : corridor.yaws()) {
    const double dx = std::cos(yaw), dy = std::sin(yaw);
    // The strip runs from the object back (towards the robot) to the shelf front.
    const double back = (c.x_m - front_x_m) / dx;
    const double ex = c.x_m - back * dx, ey = c.y_m - back * dy;
    if (std::abs(ey) > y_half_m - w) continue;  // the strip runs into a side wall
    std::vector<int>& in = strips.emplace_back();
    for (int j = 0; j < static_cast<int>(objects.size()); ++j) {
      if (j == index) continue;
      const ObjectXY& o = objects[static_cast<size_t>(j)];
      const double ox = o.x_m - c.x_m, oy = o.y_m - c.y_m;
      const double along = ox * dx + oy * dy;  // > 0: behind the object, seen from the robot
      // Behind the object only the finger tips reach, by their half length past the centre.
      const bool blocks = along <= 0
                              ? pointSegmentDistance(o.x_m, o.y_m, c.x_m, c.y_m, ex, ey) < w + r
                              : along < finger_reach + r && std::abs(-ox * dy + oy * dx) < w + r;
      if (blocks) in.push_back(j);
    }
  }
  return strips;
}

uint64_t instanceSeed(uint64_t set_seed, int num_objects, int index) {
  return splitmix64(splitmix64(set_seed) + 1000003ULL * static_cast<uint64_t>(num_objects) +
                    static_cast<uint64_t>(index));
}

Instance generateInstance(const SceneConfig& scene, int num_objects, uint64_t seed,
                          const GeneratorOptions& options) {
  if (num_objects < 1)
    throw UserError("number of objects must be at least 1, got " + std::to_string(num_objects));
  // The generation gap between objects and to the side walls; the clearance to the front edge
  // and the back wall.
  const double r = scene.object.radius_m, gap = scene.object.generation_gap_m;
  const double edge = scene.object.clearance_m;
  const double x0 = scene.workspaceXMin() + r + edge, x1 = scene.workspaceXMax() - r - edge;
  const double y0 = scene.workspaceYMin() + r + gap, y1 = scene.workspaceYMax() - r - gap;
  // Random sequential placement jams well below the densest packing; refuse early rather than
  // spin through every attempt (about 0.55 of the area is the practical limit of RSA).
  const double disc = M_PI * (r + 0.5 * gap) * (r + 0.5 * gap);
  const double area = (scene.shelf.workspace_depth_m) * (scene.shelf.workspace_width_m);
  if (x1 <= x0 || y1 <= y0 || num_objects * disc > 0.5 * area)
    throw UserError(std::to_string(num_objects) + " objects of radius " + std::to_string(r) +
                    " m cannot fit in the " + std::to_string(scene.shelf.workspace_width_m) +
                    " x " + std::to_string(scene.shelf.workspace_depth_m) + " m workspace");
  const double min_dist2 = (2 * r + gap) * (2 * r + gap);

  std::mt19937_64 rng(seed);
  Instance inst;
  inst.seed = seed;
  inst.objects.reserve(num_objects);
  for (int attempt = 1; attempt <= options.max_attempts; ++attempt) {
    inst.objects.clear();
    bool placed_all = true;
    for (int i = 0; i < num_objects && placed_all; ++i) {
      placed_all = false;
      for (int t = 0; t < options.max_tries_per_object; ++t) {
        const ObjectXY p{uniform(rng, x0, x1), uniform(rng, y0, y1)};
        bool free = true;
        for (const ObjectXY& q : inst.objects) {
          const double dx = p.x_m - q.x_m, dy = p.y_m - q.y_m;
          if (dx * dx + dy * dy < min_dist2) {
            free = false;
            break;
          }
        }
        if (free) {
          inst.objects.push_back(p);
          placed_all = true;
          break;
        }
      }
    }
    if (!placed_all) continue;
    if (options.require_target_blocked && graspableByCorridor(scene, inst.objects, 0)) continue;
    inst.attempts = attempt;
    return inst;
  }
  throw UserError("could not generate an instance with " + std::to_string(num_objects) +
                  " objects (seed " + std::to_string(seed) + ") within " +
                  std::to_string(options.max_attempts) + " attempts");
}

InstanceSet generateInstanceSet(const SceneConfig& scene, int num_objects, int count,
                                uint64_t set_seed, const GeneratorOptions& options) {
  if (count < 1) throw UserError("instance count must be at least 1, got " + std::to_string(count));
  InstanceSet set;
  set.num_objects = num_objects;
  set.seed = set_seed;
  for (int i = 0; i < count; ++i)
    set.instances.push_back(
        generateInstance(scene, num_objects, instanceSeed(set_seed, num_objects, i), options));
  return set;
}

void validateInstance(const SceneConfig& scene, const Instance& inst, const std::string& where) {
  if (inst.objects.empty()) throw UserError(where + ": an instance needs at least one object");
  const double r = scene.object.radius_m;
  const double tol = 1e-9;
  for (size_t i = 0; i < inst.objects.size(); ++i) {
    const ObjectXY& p = inst.objects[i];
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m))
      throw UserError(where + ": object " + std::to_string(i) + " has a non-finite position");
    if (p.x_m - r < scene.workspaceXMin() - tol || p.x_m + r > scene.workspaceXMax() + tol ||
        p.y_m - r < scene.workspaceYMin() - tol || p.y_m + r > scene.workspaceYMax() + tol)
      throw UserError(where + ": object " + std::to_string(i) + " at (" + std::to_string(p.x_m) +
                      ", " + std::to_string(p.y_m) + ") is outside the workspace");
    for (size_t j = 0; j < i; ++j) {
      const double d = std::hypot(p.x_m - inst.objects[j].x_m, p.y_m - inst.objects[j].y_m);
      if (d < 2 * r - tol)
        throw UserError(where + ": object " + std::to_string(i) + " overlaps object " +
                        std::to_string(j));
    }
  }
}

namespace {

json instanceJson(const Instance& inst) {
  json objects = json::array();
  for (const ObjectXY& p : inst.objects) objects.push_back({{"x", p.x_m}, {"y", p.y_m}});
  json j = {{"format", "ortamp-instance/1"},
            {"num_objects", inst.numObjects()},
            {"seed", inst.seed},
            {"attempts", inst.attempts},
            {"objects", objects}};
  const Certificate& c = inst.certificate;
  if (!c.status.empty()) {
    json actions = json::array();
    for (const auto& a : c.actions) actions.push_back(a);
    j["certificate"] = {{"status", c.status},
                        {"episode_seed", c.episode_seed},
                        {"actions", actions},
                        {"note", c.note}};
  }
  return j;
}

Certificate certificateFromJson(const json& j, int num_objects, const std::string& where) {
  if (!j.is_object()) throw UserError(where + ": 'certificate' must be an object");
  Certificate c;
  if (!j.contains("status") || !j.at("status").is_string())
    throw UserError(where + ": the certificate needs a 'status'");
  c.status = j.at("status").get<std::string>();
  if (c.status != "certified" && c.status != "uncertified")
    throw UserError(where + ": certificate status '" + c.status +
                    "' is not 'certified' or 'uncertified'");
  if (j.contains("episode_seed")) {
    if (!j.at("episode_seed").is_number_unsigned())
      throw UserError(where + ": certificate 'episode_seed' must be an integer from 0 to 2^64 - 1");
    c.episode_seed = j.at("episode_seed").get<uint64_t>();
  }
  if (j.contains("note") && j.at("note").is_string()) c.note = j.at("note").get<std::string>();
  if (j.contains("actions")) {
    if (!j.at("actions").is_array())
      throw UserError(where + ": certificate 'actions' must be a list");
    for (const json& a : j.at("actions")) {
      if (!a.is_array() || a.size() != 5)
        throw UserError(where + ": a certificate action must be [object, base, base, x, y]");
      std::array<double, 5> v{};
      for (size_t k = 0; k < 5; ++k) {
        if (!a[k].is_number()) throw UserError(where + ": a certificate action holds a non-number");
        v[k] = a[k].get<double>();
      }
      if (v[0] < 0 || v[0] >= num_objects || v[0] != std::floor(v[0]))
        throw UserError(where + ": a certificate action names object " + a[0].dump());
      c.actions.push_back(v);
    }
  }
  if (c.certified() && c.actions.empty())
    throw UserError(where + ": a certified instance needs its actions");
  return c;
}

// A file's "format", when it gives one, must be the one this reader knows.
void requireFormat(const json& j, const char* format, const std::string& where) {
  if (!j.contains("format")) return;
  if (!j.at("format").is_string() || j.at("format").get<std::string>() != format)
    throw UserError(where + ": unknown format " + j.at("format").dump() + " (this ortamp reads '" +
                    format + "')");
}

uint64_t seedOf(const json& j, const std::string& where) {
  // nlohmann keeps a non-negative integer as unsigned; a negative one is never a seed.
  if (!j.at("seed").is_number_unsigned())
    throw UserError(where + ": 'seed' must be an integer from 0 to 2^64 - 1");
  return j.at("seed").get<uint64_t>();
}

Instance instanceFromJson(const SceneConfig& scene, const json& j, const std::string& where) {
  if (!j.is_object()) throw UserError(where + ": an instance must be a JSON object");
  requireFormat(j, "ortamp-instance/1", where);
  if (!j.contains("objects") || !j.at("objects").is_array())
    throw UserError(where + ": missing array 'objects'");
  Instance inst;
  if (j.contains("seed")) inst.seed = seedOf(j, where);
  if (j.contains("attempts") && j.at("attempts").is_number_integer())
    inst.attempts = j.at("attempts").get<int>();
  int k = 0;
  for (const json& o : j.at("objects")) {
    const std::string ctx = where + ": object " + std::to_string(k++);
    inst.objects.push_back({requireNumber(o, "x", ctx), requireNumber(o, "y", ctx)});
  }
  if (j.contains("num_objects") && requireInt(j, "num_objects", where) != inst.numObjects())
    throw UserError(where + ": 'num_objects' says " +
                    std::to_string(j.at("num_objects").get<int>()) + " but there are " +
                    std::to_string(inst.numObjects()) + " objects");
  validateInstance(scene, inst, where);
  if (j.contains("certificate"))
    inst.certificate = certificateFromJson(j.at("certificate"), inst.numObjects(), where);
  return inst;
}

}  // namespace

std::string instanceToJson(const Instance& inst) { return instanceJson(inst).dump(2) + "\n"; }

Instance instanceFromJsonText(const SceneConfig& scene, const std::string& text,
                              const std::string& where) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception&) {
    throw UserError(where + ": malformed JSON");
  }
  return instanceFromJson(scene, j, where);
}

Instance readInstanceFile(const SceneConfig& scene, const std::string& path) {
  const json j = readJsonFile(path);
  if (j.is_object() && j.contains("instances"))
    throw UserError(path + ": this is an instance set; pick one instance (e.g. --index)");
  return instanceFromJson(scene, j, path);
}

void writeInstanceFile(const Instance& inst, const std::string& path) {
  writeFileAtomically(path, instanceToJson(inst));
}

std::string instanceSetToJson(const InstanceSet& set) {
  json list = json::array();
  for (const Instance& inst : set.instances) list.push_back(instanceJson(inst));
  json j = {{"format", "ortamp-instance-set/1"},
            {"num_objects", set.num_objects},
            {"seed", set.seed},
            {"count", set.instances.size()},
            {"instances", list}};
  return j.dump(1) + "\n";
}

InstanceSet readInstanceSetFile(const SceneConfig& scene, const std::string& path) {
  const json j = readJsonFile(path);
  if (!j.is_object() || !j.contains("instances") || !j.at("instances").is_array())
    throw UserError(path + ": not an instance set (missing array 'instances')");
  requireFormat(j, "ortamp-instance-set/1", path);
  InstanceSet set;
  set.num_objects = requireInt(j, "num_objects", path);
  if (set.num_objects < 1) throw UserError(path + ": 'num_objects' must be at least 1");
  // A set named like the bench's files (nNN.json) must hold that N.
  const std::string base = path.substr(path.find_last_of('/') + 1);
  if (base.size() >= 7 && base.size() <= 12 && base[0] == 'n' &&
      base.compare(base.size() - 5, 5, ".json") == 0 &&
      base.find_first_not_of("0123456789", 1) == base.size() - 5 &&
      std::stoi(base.substr(1, base.size() - 6)) != set.num_objects)
    throw UserError(path + ": the file is named for N = " +
                    std::to_string(std::stoi(base.substr(1, base.size() - 6))) +
                    " but holds N = " + std::to_string(set.num_objects));
  if (j.contains("seed")) set.seed = seedOf(j, path);
  int k = 0;
  for (const json& ij : j.at("instances")) {
    Instance inst = instanceFromJson(scene, ij, path + ": instance " + std::to_string(k++));
    if (inst.numObjects() != set.num_objects)
      throw UserError(path + ": instance " + std::to_string(k - 1) + " has " +
                      std::to_string(inst.numObjects()) + " objects, the set says " +
                      std::to_string(set.num_objects));
    set.instances.push_back(std::move(inst));
  }
  if (set.instances.empty()) throw UserError(path + ": the instance set is empty");
  if (j.contains("count") &&
      (!j.at("count").is_number_integer() ||
       j.at("count").get<int64_t>() != static_cast<int64_t>(set.instances.size())))
    throw UserError(path + ": 'count' says " + j.at("count").dump() + " but the set holds " +
                    std::to_string(set.instances.size()) + " instances");
  return set;
}

void writeInstanceSetFile(const InstanceSet& set, const std::string& path) {
  writeFileAtomically(path, instanceSetToJson(set));
}

std::string instanceSetFileName(int num_objects) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "n%02d.json", num_objects);
  return buf;
}

}  // namespace ortamp
