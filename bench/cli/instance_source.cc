#include "bench/cli/instance_source.h"

#include <sstream>

#include "sim/errors.h"
#include "sim/json_io.h"

namespace ortamp::cli {

std::vector<int> parseIntList(const std::string& text, const std::string& option) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    size_t used = 0;
    int v = 0;
    try {
      v = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || v < 1)
      throw UserError(option + ": '" + item + "' is not a positive integer");
    out.push_back(v);
  }
  if (out.empty()) throw UserError(option + ": empty list");
  return out;
}

void InstanceSource::addOptions(CLI::App& app) {
  app.add_option("--instance", file, "instance JSON file (one instance, or a set with --index)");
  app.add_option("--index", index, "which instance of a set file (default 0)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--objects", objects, "generate an instance with this many objects")
      ->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the generated instance");
}

Instance InstanceSource::load(const SceneConfig& scene) const {
  if (!file.empty() && objects > 0)
    throw UserError("give either --instance or --objects, not both");
  if (!file.empty()) {
    const nlohmann::json j = readJsonFile(file);
    if (j.is_object() && j.contains("instances")) {
      const InstanceSet set = readInstanceSetFile(scene, file);
      if (index >= static_cast<int>(set.instances.size()))
        throw UserError(file + ": --index " + std::to_string(index) + " but the set has " +
                        std::to_string(set.instances.size()) + " instances");
      return set.instances[index];
    }
    if (index != 0) throw UserError(file + ": --index applies to instance sets only");
    return readInstanceFile(scene, file);
  }
  if (objects > 0) return generateInstance(scene, objects, seed);
  throw UserError("no instance: give --instance FILE, or --objects N (and --seed S)");
}

void SceneOption::addOption(CLI::App& app) {
  app.add_option("--scene", path, "scene configuration JSON (default: scenes/default_scene.json)");
}

SceneConfig SceneOption::load() const {
  return path.empty() ? loadDefaultSceneConfig() : loadSceneConfig(path);
}

}  // namespace ortamp::cli
