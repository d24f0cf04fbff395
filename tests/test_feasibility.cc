// The feasibility pipeline against hand-placed cases: what must and must not be possible.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "sim/feasibility.h"
#include "tests/test_support.h"

namespace ortamp {
namespace {

using testing_support::defaultScene;

TEST(Feasibility, LoneObjectsAcrossTheBoardAreMostlyGraspable) {
  const SceneConfig scene = defaultScene();
  World world(scene, 1);
  FeasibilityChecker check(world);
  int ok = 0, total = 0;
  for (double x = 0.85; x <= 1.16; x += 0.05)
    for (double y = -0.3; y <= 0.31; y += 0.1) {
      const auto t0 = std::chrono::steady_clock::now();
      const Verdict v = check.grasp({{x, y}}, 0, scene.base.x_max_m, 1);
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      ++total;
      ok += v.ok;
      std::printf("x %.2f y %+.2f: %s %s (%.1f ms, %d checks, %d ik)\n", x, y, v.ok ? "ok" : "FAIL",
                  v.cause.c_str(), ms, v.collision_checks, v.ik_solves);
    }
  std::printf("graspable %d / %d\n", ok, total);
  EXPECT_GT(ok, total / 2);
}

}  // namespace
}  // namespace ortamp
