// Command-line helpers shared by subcommands that act on one instance: it comes from a file (one
// instance, or a set with --index) or is generated from --objects and --seed.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/instance.h"
#include "sim/scene_config.h"

namespace ortamp::cli {

// "5,10,15" -> {5, 10, 15}; throws UserError naming the option and the bad item.
std::vector<int> parseIntList(const std::string& text, const std::string& option);

struct InstanceSource {
  std::string file;
  int index = 0;
  int objects = 0;
  uint64_t seed = 0;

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
