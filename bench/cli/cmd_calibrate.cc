// `ortamp calibrate`: how much the base position matters and how wide a gap the gripper needs,
// measured with the environment's own grasp check (sim/task/scene_calibration.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "bench/cli/commands.h"
#include "bench/cli/instance_source.h"
#include "sim/common/json_io.h"
#include "sim/task/scene_calibration.h"

namespace ortamp::cli {

Runner addCalibrateCommand(CLI::App& app) {
  struct Opts {
    SceneOption scene;
    std::string out;
    double grid = 0.02, base_step = 0.02, resolution = 0.001;
    double target_x = 0;
    bool has_target_x = false;
  };
  auto o = std::make_shared<Opts>();
  o->scene.addOption(app);
  app.add_option("--out", o->out, "JSON file to write")->required();
  app.add_option("--grid", o->grid, "spacing of the grasp positions on the board, m (default 0.02)")
      ->check(CLI::Range(0.005, 0.2));
  app.add_option("--base-step", o->base_step,
                 "spacing of the base positions along the rail, m (default 0.02)")
      ->check(CLI::Range(0.005, 0.2));
  app.add_option("--resolution", o->resolution, "step of the gap searches, m (default 0.001)")
      ->check(CLI::Range(0.0005, 0.01));
  app.add_option("--target-x", o->target_x,
                 "x of the target in the gap searches, m (default: 0.15 m behind the board's "
                 "front edge)")
      ->each([o](const std::string&) { o->has_target_x = true; });
  return [o] {
    using nlohmann::json;
    checkOutputFile(o->out, "--out", ".json");
    const SceneConfig scene = o->scene.load();
    const auto t0 = std::chrono::steady_clock::now();
    const double target_x = o->has_target_x ? o->target_x : scene.workspaceXMin() + 0.15;
    // The gaps first: they refuse a target off the board before any measuring.
    const GapReport g = measureGaps(scene, target_x, o->base_step, o->resolution);
    const ReachReport r = measureReach(scene, o->grid, o->base_step);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto share = [&](int n) { return r.poses ? static_cast<double>(n) / r.poses : 0.0; };
    json poses = json::array();
    for (size_t i = 0; i < r.pose_x_m.size(); ++i)
      poses.push_back({{"x", r.pose_x_m[i]}, {"y", r.pose_y_m[i]}, {"bases", r.pose_bases[i]}});
    const json doc = {{"scene", scene.name},
                      {"reach",
                       {{"grid_m", r.grid_m},
                        {"base_step_m", r.base_step_m},
                        {"poses", r.poses},
                        {"nominal_base_x_m", scene.base.x_nominal_m},
                        {"from_nominal", r.from_nominal},
                        {"from_nominal_share", share(r.from_nominal)},
                        {"best_base_x_m", r.best_base_x_m},
                        {"from_best_base", r.from_best_base},
                        {"from_best_base_share", share(r.from_best_base)},
                        {"from_any_base", r.from_any_base},
                        {"from_any_base_share", share(r.from_any_base)},
                        {"base_x_m", r.base_x_m},
                        {"reachable_from", r.reachable_from},
                        {"pose_table", poses}}},
                      {"gaps",
                       {{"target_x_m", g.target_x_m},
                        {"resolution_m", g.resolution_m},
                        {"side_neighbour_m", g.side_gap_m},
                        {"front45_neighbour_m", g.front45_gap_m},
                        {"side_wall_m", g.wall_gap_m}}},
                      {"seconds", seconds}};
    writeFileAtomically(o->out, doc.dump(1) + "\n");
    std::printf(
        "grasp positions (lone object, %.0f mm grid): %d; graspable from the nominal base (x = "
        "%.3f m): %.1f %%, from the best base (x = %.3f m): %.1f %%, from some base: %.1f %%\n",
        1000 * r.grid_m, r.poses, scene.base.x_nominal_m, 100 * share(r.from_nominal),
        r.best_base_x_m, 100 * share(r.from_best_base), 100 * share(r.from_any_base));
    const auto mm = [](double gap_m) {
      char buf[48];
      if (std::isnan(gap_m))
        std::snprintf(buf, sizeof buf, "none up to %.0f mm", 1000 * GapReport::kLargestGapM);
      else
        std::snprintf(buf, sizeof buf, "%.1f mm", 1000 * gap_m);
      return std::string(buf);
    };
    std::printf(
        "gap a neighbour must leave: %s beside, %s at 45 deg in front; to a side wall: %s "
        "(target at x = %.3f m)\n",
        mm(g.side_gap_m).c_str(), mm(g.front45_gap_m).c_str(), mm(g.wall_gap_m).c_str(),
        g.target_x_m);
    std::fflush(stdout);
    std::fprintf(stderr, "wrote %s (%.0f s)\n", o->out.c_str(), seconds);
    return 0;
  };
}

}  // namespace ortamp::cli
