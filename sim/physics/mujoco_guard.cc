#include "sim/physics/mujoco_guard.h"

#include <mujoco/mujoco.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "sim/common/errors.h"

namespace ortamp {
namespace {

std::atomic<int> g_errors{0};
std::atomic<int> g_warnings{0};
std::mutex g_message_mutex;
std::string g_last_message;
thread_local char t_error[512];

void recordMessage(const char* msg) {
  std::lock_guard<std::mutex> lock(g_message_mutex);
  g_last_message = msg;
}

void onError(const char* msg) {
  ++g_errors;
  recordMessage(msg);
  std::snprintf(t_error, sizeof t_error, "%s", msg);
  if (detail::GuardFrame* frame = detail::currentGuard()) std::longjmp(frame->env, 1);
  std::fprintf(stderr, "error: MuJoCo: %s\n", msg);
  std::_Exit(3);
}

void onWarning(const char* msg) {
  ++g_warnings;
  recordMessage(msg);
}

}  // namespace

namespace detail {
GuardFrame*& currentGuard() {
  thread_local GuardFrame* frame = nullptr;
  return frame;
}
void throwMujocoError() { throw UserError(std::string("MuJoCo: ") + t_error); }
}  // namespace detail

void installMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = onError;
    mju_user_warning = onWarning;
  });
}

int mujocoErrorCount() { return g_errors.load(); }
int mujocoWarningCount() { return g_warnings.load(); }
std::string lastMujocoMessage() {
  std::lock_guard<std::mutex> lock(g_message_mutex);
  return g_last_message;
}

}  // namespace ortamp
