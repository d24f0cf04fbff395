// GoogleTest main for every suite: like MuJoCo's own tests, any MuJoCo error or warning during a
// test fails that test, unless the test declares it expects one (ExpectMujocoMessages).
#include <gtest/gtest.h>

#include "sim/physics/mujoco_guard.h"
#include "tests/test_support.h"

namespace {

int g_expected = 0;

class MujocoMessageGuard : public testing::EmptyTestEventListener {
  void OnTestStart(const testing::TestInfo&) override {
    g_expected = 0;
    start_ = ortamp::mujocoErrorCount() + ortamp::mujocoWarningCount();
  }
  void OnTestEnd(const testing::TestInfo& info) override {
    const int seen = ortamp::mujocoErrorCount() + ortamp::mujocoWarningCount() - start_;
    if (seen > g_expected)
      ADD_FAILURE() << info.name() << ": MuJoCo reported " << seen
                    << " message(s), last: " << ortamp::lastMujocoMessage();
  }
  int start_ = 0;
};

}  // namespace

namespace ortamp::testing_support {
void ExpectMujocoMessages(int n) { g_expected += n; }
}  // namespace ortamp::testing_support

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ortamp::installMujocoHandlers();
  testing::UnitTest::GetInstance()->listeners().Append(new MujocoMessageGuard);
  return RUN_ALL_TESTS();
}
