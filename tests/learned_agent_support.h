// Helpers of the learned agents' test suites (test_learning, test_dore).
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "agents/learning/learning_agent.h"

namespace ortamp::testing_support {

// The registered agent `name` as a LearningAgent (a test failure if it is not one).
inline std::unique_ptr<LearningAgent> makeLearned(const std::string& name) {
  std::unique_ptr<Agent> a = AgentRegistry::instance().make(name);
  auto* l = dynamic_cast<LearningAgent*>(a.get());
  EXPECT_NE(l, nullptr) << name << " is not a LearningAgent";
  if (!l) return nullptr;
  a.release();
  return std::unique_ptr<LearningAgent>(l);
}

// A whole file's bytes (empty if it cannot be read).
inline std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace ortamp::testing_support
