// Command-line helpers shared by subcommands that act on one instance: it comes from a file (one
// instance, or a set with --index) or is generated from --objects and --seed.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "sim/instance.h"
#include "sim/scene_config.h"

namespace ortamp::cli {

struct InstanceSource {
  std::string file;
  int index = 0;
  int objects = 0;
  uint64_t seed = 0;
  bool seed_given = false;

  void addOptions(CLI::App& app);
  // Throws UserError when neither or both ways are given, or the file is bad.
  Instance load(const SceneConfig& scene) const;
};

// --scene FILE, defaulting to scenes/default_scene.json.
struct SceneOption {
  std::string path;
  void addOption(CLI::App& app);
  SceneConfig load() const;
};

}  // namespace ortamp::cli
