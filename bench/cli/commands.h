// Subcommands of the `ortamp` executable. Each registers its options on a CLI11 subcommand and
// returns the function that runs it (exit code; UserError propagates to main's one-line report).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace ortamp::cli {

using Runner = std::function<int()>;

Runner addInstancesCommand(CLI::App& app);
Runner addExportCommand(CLI::App& app);
Runner addRenderCommand(CLI::App& app);
Runner addPlayCommand(CLI::App& app);
Runner addAgentsCommand(CLI::App& app);
Runner addBenchCommand(CLI::App& app);
Runner addRenderEpisodeCommand(CLI::App& app);
Runner addUrdfCommand(CLI::App& app);
Runner addCalibrateCommand(CLI::App& app);
Runner addTrainCommand(CLI::App& app);

}  // namespace ortamp::cli
