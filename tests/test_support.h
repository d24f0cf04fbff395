// Shared helpers for the test suites.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <random>
#include <string>

#include "sim/common/errors.h"
#include "sim/common/random.h"
#include "sim/model/scene_config.h"

namespace ortamp::testing_support {

// Declares that the running test expects n MuJoCo errors or warnings (the guard allows them).
void ExpectMujocoMessages(int n);

inline SceneConfig defaultScene() {
  return loadSceneConfig(std::string(ORTAMP_SOURCE_DIR) + "/scenes/default_scene.json");
}

// f() must throw a UserError whose message is one line and contains `needle`.
template <typename F>
void expectUserError(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error for " << needle;
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
  }
}

// A joint configuration drawn uniformly inside the arm's limits.
inline std::array<double, 7> randomArmQ(std::mt19937_64& rng, const ArmConfig& arm) {
  std::array<double, 7> q;
  for (int i = 0; i < 7; ++i)
    q[i] = arm.q_min_rad[i] + unitInterval(rng) * (arm.q_max_rad[i] - arm.q_min_rad[i]);
  return q;
}

inline int lineCount(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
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
