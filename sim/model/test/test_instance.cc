// Instances: seeded generation, non-overlap, blocked target, JSON round trip, bad files.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/common/errors.h"
#include "sim/common/json_io.h"
#include "sim/model/instance.h"
#include "sim/task/instance_certificate.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;

TEST(Instance, SameSeedGivesTheIdenticalInstance) {
  const SceneConfig scene = defaultScene();
  for (int n : {5, 10, 15}) {
    const Instance a = generateInstance(scene, n, 42);
    const Instance b = generateInstance(scene, n, 42);
    ASSERT_EQ(a.numObjects(), n);
    ASSERT_EQ(b.numObjects(), n);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(a.objects[i].x_m, b.objects[i].x_m);  // bit for bit
      EXPECT_EQ(a.objects[i].y_m, b.objects[i].y_m);
    }
    const Instance c = generateInstance(scene, n, 43);
    EXPECT_NE(a.objects[0].x_m, c.objects[0].x_m);
  }
}

TEST(Instance, GoldenValuesPinTheGeneratorAcrossMachines) {
  // Written out once from this generator. If this fails, the generator changed (or a platform
  // maps the draws differently) and every stored instance set would differ: bump the instance
  // format instead of editing these numbers.
  // (Rewritten once when object.generation_gap_m came in: the sets were regenerated then.)
  const double golden[5][2] = {{1.0897921105470101, -0.18650543842442446},
                               {0.97478724410127682, -0.16764879131080465},
                               {0.9354780447634391, 0.20316833585208449},
                               {0.88199948978888043, -0.28869030219046748},
                               {1.0603758836473174, 0.099023805870430748}};
  const Instance a = generateInstance(defaultScene(), 5, 1);
  ASSERT_EQ(a.numObjects(), 5);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(a.objects[i].x_m, golden[i][0]) << i;
    EXPECT_EQ(a.objects[i].y_m, golden[i][1]) << i;
  }
  EXPECT_EQ(a.attempts, 2);
  // The seed of the kept sets' first instance, from the set seed.
  EXPECT_EQ(instanceSeed(2023, 5, 0), 15073221048194103768ULL);
}

// The kept sets come from `ortamp instances` (screened and certified): their first instances are
// drawn, screened and certified again here, certificates included (instance i depends on i alone).
TEST(Instance, KeptSetsAreRegeneratedExactlyFromTheirSeed) {
  const SceneConfig scene = defaultScene();
  for (int n : {5, 10, 15}) {
    const std::string path =
        std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/" + instanceSetFileName(n);
    const InstanceSet kept = readInstanceSetFile(scene, path);
    EXPECT_EQ(kept.instances.size(), 50u);
    const int count = n == 15 ? 2 : 3;
    CertifiedSetStats stats;
    const InstanceSet fresh = generateCertifiedSet(scene, n, count, kept.seed, {}, &stats);
    for (int i = 0; i < count; ++i)
      EXPECT_EQ(instanceToJson(fresh.instances[i]), instanceToJson(kept.instances[i]))
          << path << " #" << i;
  }
}

// Screening: no kept target is graspable at the start at any base position of the sweep, and a
// certified instance's actions replay to the target's grasp.
TEST(Instance, KeptTargetsAreBlockedAndCertificatesReplay) {
  const SceneConfig scene = defaultScene();
  const InstanceSet kept = readInstanceSetFile(
      scene, std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/" + instanceSetFileName(5));
  Env env(std::make_shared<const World>(scene, 5));
  CertifyOptions options;
  int replayed = 0;
  for (int i = 0; i < 6; ++i) {
    const Instance& inst = kept.instances[i];
    EXPECT_EQ(screenInstance(env, inst, options), Screening::kAccepted) << i;
    if (!inst.certificate.certified()) continue;
    env.reset(inst, inst.certificate.episode_seed);
    bool grasped = false;
    for (const auto& v : inst.certificate.actions) {
      Action a;
      a.object = static_cast<int>(v[0]);
      a.base = {v[1], v[2]};
      a.place = {v[3], v[4]};
      grasped = env.step(a).terminated;
    }
    EXPECT_TRUE(grasped) << i;
    ++replayed;
  }
  EXPECT_GE(replayed, 5);
}

// A certificate is made with one of the first `episode_seeds` seeds of its instance, and says
// which (the seed goes into the file, so `play --certificate` replays the episode); at N = 15 some
// plans were found only with a later seed, which is why more than one is tried.
TEST(Instance, CertificatesUseTheFirstEpisodeSeedsOfTheirInstance) {
  const SceneConfig scene = defaultScene();
  const InstanceSet kept = readInstanceSetFile(
      scene, std::string(ORTAMP_SOURCE_DIR) + "/bench/instances/" + instanceSetFileName(15));
  const int tries = CertifyOptions().episode_seeds;
  EXPECT_GE(tries, 2);
  int later_seed = 0;
  for (const Instance& inst : kept.instances) {
    if (!inst.certificate.certified()) {
      EXPECT_EQ(inst.certificate.episode_seed, certificateEpisodeSeed(inst, 0));
      continue;
    }
    int k = 0;
    while (k < tries && certificateEpisodeSeed(inst, k) != inst.certificate.episode_seed) ++k;
    EXPECT_LT(k, tries) << "instance seed " << inst.seed;
    if (k > 0) ++later_seed;
  }
  EXPECT_GT(later_seed, 0);
  EXPECT_NE(certificateEpisodeSeed(kept.instances[0], 0),
            certificateEpisodeSeed(kept.instances[0], 1));
  CertifyOptions none;
  none.episode_seeds = 0;
  Env env(std::make_shared<const World>(scene, 15));
  EXPECT_THROW(certifyInstance(env, kept.instances[0], none), UserError);
}

// The relaxed test proves a hand-made instance unsolvable: the target against the side wall
// closer than a finger fits, no obstacle to blame.
TEST(Instance, RelaxedTestProvesAWallLockedTargetUnsolvable) {
  const SceneConfig scene = defaultScene();
  const double r = scene.object.radius_m;
  Instance inst;
  inst.objects = {{scene.workspaceXMin() + 0.2, scene.workspaceYMax() - r - 0.011},
                  {scene.workspaceXMin() + 0.1, -0.2}};
  Env env(std::make_shared<const World>(scene, 2));
  const Observation o = env.reset(inst, 1);
  RelocationSearchOptions opt;
  opt.base_step_m = 0.02;
  RelocationSearch search(scene, opt);
  EXPECT_FALSE(search.graspBase(*o.query, inst.objects, 0).has_value());
  EXPECT_TRUE(search.provablyUnsolvable(*o.query, inst.objects));
  // With the target in the open, not.
  inst.objects[0] = {scene.workspaceXMin() + 0.2, 0.0};
  EXPECT_FALSE(search.provablyUnsolvable(*o.query, inst.objects));
}

TEST(Instance, ObjectsAreInsideTheWorkspaceAndApartByTheClearance) {
  const SceneConfig scene = defaultScene();
  const double r = scene.object.radius_m, gap = scene.object.clearance_m;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const Instance inst = generateInstance(scene, 15, seed);
    for (int i = 0; i < 15; ++i) {
      const ObjectXY& p = inst.objects[i];
      EXPECT_GE(p.x_m - r, scene.workspaceXMin() + gap - 1e-12);
      EXPECT_LE(p.x_m + r, scene.workspaceXMax() - gap + 1e-12);
      EXPECT_GE(p.y_m - r, scene.workspaceYMin() + gap - 1e-12);
      EXPECT_LE(p.y_m + r, scene.workspaceYMax() - gap + 1e-12);
      for (int j = 0; j < i; ++j)
        EXPECT_GE(std::hypot(p.x_m - inst.objects[j].x_m, p.y_m - inst.objects[j].y_m),
                  2 * r + gap);
    }
  }
}

TEST(Instance, TargetIsBlockedByDefaultAndFreeWhenAllowed) {
  const SceneConfig scene = defaultScene();
  for (uint64_t seed = 0; seed < 100; ++seed)
    EXPECT_FALSE(graspableByCorridor(scene, generateInstance(scene, 5, seed).objects, 0));
  GeneratorOptions any;
  any.require_target_blocked = false;
  int graspable = 0;
  for (uint64_t seed = 0; seed < 100; ++seed)
    graspable += graspableByCorridor(scene, generateInstance(scene, 5, seed, any).objects, 0);
  // Seeded, so exact: 79 of 100 sparse uniform instances leave the target free (by the
  // corridor proxy; the kept sets decide by the real checks, see below).
  EXPECT_EQ(graspable, 79);
}

TEST(Instance, CorridorTestAgainstHandPlacedCases) {
  const SceneConfig scene = defaultScene();
  const double front = scene.shelf.front_x_m;
  // Alone in the middle: graspable.
  EXPECT_TRUE(graspableByCorridor(scene, {{front + 0.2, 0.0}}, 0));
  // One obstacle right in front: blocks all yaws (corridors overlap near the target).
  EXPECT_FALSE(graspableByCorridor(scene, {{front + 0.3, 0.0}, {front + 0.2, 0.0}}, 0));
  // An obstacle directly behind does not block: the fingers pass at its sides.
  EXPECT_TRUE(graspableByCorridor(scene, {{front + 0.2, 0.0}, {front + 0.3, 0.0}}, 0));
  // Obstacle well to the side, in front: only the corridors towards it are blocked.
  EXPECT_TRUE(graspableByCorridor(scene, {{front + 0.3, 0.0}, {front + 0.15, 0.15}}, 0));
  // The obstacle in front is graspable itself.
  EXPECT_TRUE(graspableByCorridor(scene, {{front + 0.3, 0.0}, {front + 0.2, 0.0}}, 1));
}

// The strips behind the corridor test, one per approach yaw that stays clear of the side walls.
TEST(Instance, CorridorStripsListTheObjectsInEachApproachStrip) {
  const SceneConfig scene = defaultScene();
  const double front = scene.shelf.front_x_m, y_half = scene.workspaceYMax();
  const auto strips = [&](const std::vector<ObjectXY>& objects, int index) {
    return corridorStrips(scene.corridor, front, y_half, scene.object.radius_m, objects, index);
  };
  ASSERT_EQ(scene.corridor.yaws().size(), 5u);  // -30, -15, 0, 15, 30 degrees
  // The obstacle beside the way in stands only in the -30 degree strip: that strip's line passes
  // (0.15 - 0.3 tan 30 / 2) cos 30 = 0.055 m from it, within half-width + radius (0.095 m); the
  // -15 degree line passes 0.106 m away.
  const std::vector<std::vector<int>> side = strips({{front + 0.3, 0.0}, {front + 0.15, 0.15}}, 0);
  ASSERT_EQ(side.size(), 5u);
  EXPECT_EQ(side[0], std::vector<int>{1});
  for (size_t k = 1; k < side.size(); ++k) EXPECT_TRUE(side[k].empty()) << k;
  // Right in front: in every strip.
  for (const auto& in : strips({{front + 0.3, 0.0}, {front + 0.2, 0.0}}, 0))
    EXPECT_EQ(in, std::vector<int>{1});
  // Near the left wall (y = 0.3 m) the -30 and -15 degree strips run into it (they reach the
  // front at y = 0.47 and 0.38 m, past 0.4 - 0.06): three strips are left, all clear.
  const std::vector<std::vector<int>> walled = strips({{front + 0.3, 0.3}}, 0);
  ASSERT_EQ(walled.size(), 3u);
  for (const auto& in : walled) EXPECT_TRUE(in.empty());
  // The corridor test is "some strip is empty".
  EXPECT_TRUE(graspableByCorridor(scene, {{front + 0.3, 0.0}, {front + 0.15, 0.15}}, 0));
}

TEST(Instance, CertificateRoundTripsThroughJson) {
  const SceneConfig scene = defaultScene();
  Instance inst;
  inst.objects = {{1.0, 0.0}, {0.9, 0.1}};
  inst.certificate.status = "certified";
  inst.certificate.episode_seed = 18446744073709551615ULL;
  inst.certificate.actions = {{1, 0.25, -0.5, 0.125, -1}, {0, 0.75, 0.75, 0, 0}};
  inst.certificate.note = "1 relocations";
  const Instance back = instanceFromJsonText(scene, instanceToJson(inst), "case");
  EXPECT_EQ(back.certificate.status, "certified");
  EXPECT_EQ(back.certificate.episode_seed, inst.certificate.episode_seed);
  EXPECT_EQ(back.certificate.actions, inst.certificate.actions);
  EXPECT_EQ(back.certificate.note, inst.certificate.note);
  // No certificate: none written, none read.
  inst.certificate = {};
  EXPECT_EQ(instanceToJson(inst).find("certificate"), std::string::npos);
}

TEST(Instance, JsonRoundTripIsExact) {
  const SceneConfig scene = defaultScene();
  const Instance a = generateInstance(scene, 10, 99);
  const Instance b = instanceFromJsonText(scene, instanceToJson(a), "mem");
  ASSERT_EQ(b.numObjects(), 10);
  EXPECT_EQ(b.seed, a.seed);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(a.objects[i].x_m, b.objects[i].x_m);
    EXPECT_EQ(a.objects[i].y_m, b.objects[i].y_m);
  }
  const std::string dir = testing_support::tempDir("instance_json");
  const InstanceSet set = generateInstanceSet(scene, 5, 3, 11);
  writeInstanceSetFile(set, dir + "/n05.json");
  EXPECT_EQ(instanceSetToJson(readInstanceSetFile(scene, dir + "/n05.json")),
            instanceSetToJson(set));
}

TEST(Instance, BadInputIsAOneLineUserError) {
  const SceneConfig scene = defaultScene();
  const auto expectError = [&](const std::string& json, const std::string& needle) {
    testing_support::expectUserError([&] { instanceFromJsonText(scene, json, "case"); }, needle);
  };
  expectError("{\"objects\": [", "malformed JSON");
  expectError("{}", "missing array 'objects'");
  expectError("{\"objects\": []}", "at least one object");
  expectError("{\"objects\": [{\"x\": 1.0}]}", "missing key 'y'");
  expectError("{\"objects\": [{\"x\": \"a\", \"y\": 0}]}", "'x' must be a number");
  expectError("{\"objects\": [{\"x\": 0.1, \"y\": 0}]}", "outside the workspace");
  expectError("{\"objects\": [{\"x\": 1.0, \"y\": 0}, {\"x\": 1.01, \"y\": 0}]}",
              "overlaps object 0");
  expectError("{\"num_objects\": 3, \"objects\": [{\"x\": 1.0, \"y\": 0}]}",
              "'num_objects' says 3");
  // Certificates.
  const std::string one = "{\"objects\": [{\"x\": 1.0, \"y\": 0}], \"certificate\": ";
  expectError(one + "3}", "'certificate' must be an object");
  expectError(one + "{}}", "the certificate needs a 'status'");
  expectError(one + "{\"status\": \"maybe\"}}", "certificate status 'maybe'");
  expectError(one + "{\"status\": \"certified\"}}", "a certified instance needs its actions");
  expectError(one + "{\"status\": \"certified\", \"episode_seed\": -1, \"actions\": []}}",
              "'episode_seed' must be an integer");
  expectError(one + "{\"status\": \"certified\", \"actions\": [[0, 0, 0]]}}",
              "[object, base, base, x, y]");
  expectError(one + "{\"status\": \"certified\", \"actions\": [[3, 0, 0, 0, 0]]}}",
              "names object 3");
  expectError(one + "{\"status\": \"certified\", \"actions\": [[0, \"a\", 0, 0, 0]]}}",
              "holds a non-number");
  using testing_support::expectUserError;
  expectUserError([&] { readInstanceFile(scene, "/nonexistent/instance.json"); },
                  "/nonexistent/instance.json: cannot open file");
  expectUserError([&] { generateInstance(scene, 0, 1); }, "must be at least 1, got 0");
  expectUserError([&] { generateInstance(scene, 200, 1); }, "cannot fit");
  // A count that passes the area test (31 at most) but jams within the attempt budget ends.
  GeneratorOptions few;
  few.max_attempts = 1;
  few.max_tries_per_object = 1;
  expectUserError([&] { generateInstance(scene, 20, 5, few); }, "within 1 attempts");
}

}  // namespace
}  // namespace ortamp
