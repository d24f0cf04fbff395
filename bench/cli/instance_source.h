// Command-line helpers shared by subcommands that act on one instance: it comes from a file (one
// instance, or a set with --index) or is generated from --objects and --seed.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/model/instance.h"
#include "sim/model/scene_config.h"

namespace ortamp::cli {

// "5,10,15" -> {5, 10, 15}; throws UserError naming the option and the bad item, or an item
// given twice.
std::vector<int> parseIntList(const std::string& text, const std::string& option);

// Checks whose messages a user reads ("--count: must be at least 1, got -3"), where CLI11's own
// ranges print the 300 digits of the largest double.
CLI::Validator atLeast(long long min);          // an integer >= min
CLI::Validator positiveNumber();                // a finite number > 0
CLI::Validator numberIn(double lo, double hi);  // a finite number in [lo, hi]
CLI::Validator seedValue();                     // 0 .. 2^64 - 1, digits only (no wrapping of -1)

// An output file the command will write: not a folder, in a folder that exists and is writable,
// and named with `extension` (".png", or "" for any). Throws UserError naming `option`. Checked
// before the work starts, so a long run never ends in "cannot write".
void checkOutputFile(const std::string& path, const std::string& option,
                     const std::string& extension);
// An output folder: it may not exist yet, but it must not be a file.
void checkOutputFolder(const std::string& path, const std::string& option);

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
