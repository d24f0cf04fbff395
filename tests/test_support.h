// Shared helpers for the test suites.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "sim/scene_config.h"

namespace ortamp::testing_support {

// Declares that the running test expects n MuJoCo errors or warnings (the guard allows them).
void ExpectMujocoMessages(int n);

inline SceneConfig defaultScene() {
  return loadSceneConfig(std::string(ORTAMP_SOURCE_DIR) + "/scenes/default_scene.json");
}

// Runs a shell command, returns its exit status and captures stdout+stderr.
struct CommandResult {
  int status = -1;
  std::string output;
};
inline CommandResult runCommand(const std::string& cmd) {
  CommandResult r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return r;
}

// A fresh temporary folder for one test.
inline std::string tempDir(const std::string& name) {
  const std::string dir =
      std::string("/tmp/ortamp_test_") + name + "_" + std::to_string(::getpid());
  runCommand("rm -rf '" + dir + "' && mkdir -p '" + dir + "'");
  return dir;
}

}  // namespace ortamp::testing_support
