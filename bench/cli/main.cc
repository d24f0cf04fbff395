// `ortamp`: one executable, git-style subcommands. Errors are one line on stderr and a non-zero
// exit: 2 for bad usage or input, 1 for anything unexpected.
#include <cstdio>
#include <map>
#include <string>

#include "agents/agent.h"
#include "bench/cli/commands.h"
#include "sim/common/errors.h"
#include "sim/physics/mujoco_guard.h"

int main(int argc, char** argv) {
  ortamp::installMujocoHandlers();
  CLI::App app{"ORTAMP-Bench: obstacle rearrangement task and motion planning on a MuJoCo shelf"};
  app.require_subcommand(1);
  app.fallthrough(false);
  std::map<CLI::App*, ortamp::cli::Runner> runners;
  const auto add = [&](ortamp::cli::Runner (*adder)(CLI::App&), const char* name,
                       const char* help) {
    CLI::App* sub = app.add_subcommand(name, help);
    runners[sub] = adder(*sub);
  };
  add(ortamp::cli::addInstancesCommand, "instances", "generate seeded instance sets (JSON)");
  add(ortamp::cli::addExportCommand, "export", "write the self-contained MJCF of an instance");
  add(ortamp::cli::addRenderCommand, "render", "render an instance headlessly to PNG (OSMesa)");
  add(ortamp::cli::addPlayCommand, "play", "replay a scripted episode, one JSON line per step");
  add(ortamp::cli::addAgentsCommand, "agents", "list the registered agents");
  add(ortamp::cli::addTrainCommand, "train",
      "train a learned agent on fresh instances: checkpoints, log, curves, model");
  add(ortamp::cli::addBenchCommand, "bench", "run agents on the fixed instances; Table 1 and 2");
  add(ortamp::cli::addRenderEpisodeCommand, "render-episode",
      "render an agent's episode, one PNG per sub-action and a contact sheet");
  add(ortamp::cli::addUrdfCommand, "urdf", "write the robot's URDF from the scene configuration");
  add(ortamp::cli::addCalibrateCommand, "calibrate",
      "measure reach from the nominal and the best base, and the gaps the gripper needs");
  // CLI11 only says "a subcommand is required" for a mistyped one; name it instead.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const auto& entry : runners) known = known || entry.first->get_name() == argv[1];
    if (!known) {
      std::fprintf(stderr, "error: unknown subcommand '%s' (see ortamp --help)\n", argv[1]);
      return 2;
    }
  }
  try {
    ortamp::AgentRegistry::instance().check();
  } catch (const ortamp::RegistryError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "error: %s (see ortamp --help)\n", msg.c_str());
    return 2;
  }
  try {
    for (const auto& [sub, run] : runners)
      if (sub->parsed()) return run();
    return 2;
  } catch (const ortamp::UserError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const ortamp::RegistryError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: unexpected failure: %s\n", e.what());
    return 1;
  }
}
