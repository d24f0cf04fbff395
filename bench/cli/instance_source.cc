#include "bench/cli/instance_source.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <set>
#include <sstream>

#include "sim/common/errors.h"
#include "sim/common/json_io.h"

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
    for (int seen : out)
      if (seen == v) throw UserError(option + ": " + item + " is given twice");
    out.push_back(v);
  }
  if (out.empty()) throw UserError(option + ": empty list");
  return out;
}

namespace {

bool parseLongLong(const std::string& text, long long* v) {
  size_t used = 0;
  try {
    *v = std::stoll(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size();
}

bool parseFinite(const std::string& text, double* v) {
  size_t used = 0;
  try {
    *v = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == text.size() && std::isfinite(*v);
}

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

CLI::Validator atLeast(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        long long v = 0;
        if (!parseLongLong(text, &v)) return "'" + text + "' is not an integer";
        if (v < min) return "must be at least " + std::to_string(min) + ", got " + text;
        return {};
      },
      "INT>=" + std::to_string(min), "atLeast");
}

CLI::Validator positiveNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        double v = 0;
        if (!parseFinite(text, &v)) return "'" + text + "' is not a finite number";
        if (v <= 0) return "must be greater than 0, got " + text;
        return {};
      },
      "NUMBER>0", "positiveNumber");
}

CLI::Validator numberIn(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        double v = 0;
        if (!parseFinite(text, &v)) return "'" + text + "' is not a finite number";
        if (v < lo || v > hi)
          return "must be in [" + shortNumber(lo) + ", " + shortNumber(hi) + "], got " + text;
        return {};
      },
      "NUMBER in [" + shortNumber(lo) + ", " + shortNumber(hi) + "]", "numberIn");
}

CLI::Validator seedValue() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == text.npos;
        errno = 0;
        if (digits) std::strtoull(text.c_str(), nullptr, 10);
        if (!digits || errno == ERANGE)
          return "must be an integer from 0 to 18446744073709551615, got " + text;
        return {};
      },
      "SEED", "seedValue");
}

void checkOutputFile(const std::string& path, const std::string& option,
                     const std::string& extension) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw UserError(option + " " + path + ": is a folder; give a file name" +
                    (extension.empty() ? std::string() : " ending in " + extension));
  if (!extension.empty() &&
      (path.size() < extension.size() ||
       path.compare(path.size() - extension.size(), extension.size(), extension) != 0))
    throw UserError(option + " " + path + ": the file is " +
                    (extension == ".png" ? std::string("PNG data") : extension.substr(1)) +
                    "; give a name ending in " + extension);
  const size_t slash = path.find_last_of('/');
  const std::string folder =
      slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (::stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    throw UserError(option + " " + path + ": folder " + folder + " does not exist");
  if (::access(folder.c_str(), W_OK) != 0)
    throw UserError(option + " " + path + ": folder " + folder + " is not writable");
}

void checkOutputFolder(const std::string& path, const std::string& option) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode))
    throw UserError(option + " " + path + ": is a file, not a folder");
}

void InstanceSource::addOptions(CLI::App& app) {
  app.add_option("--instance", file, "instance JSON file (one instance, or a set with --index)");
  app.add_option("--index", index, "which instance of a set file (default 0)")->check(atLeast(0));
  app.add_option("--objects", objects, "generate an instance with this many objects")
      ->check(atLeast(1));
  app.add_option("--seed", seed, "seed of the generated instance (default 0)")->check(seedValue());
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
