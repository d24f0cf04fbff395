// MuJoCo reports errors through a global C callback whose default writes MUJOCO_LOG.TXT, waits
// for Enter and exits. We install handlers once at start-up that turn an error inside a guarded
// call into a UserError carrying MuJoCo's message, and count warnings.
//
// Thread rules: the guard's jump buffer is thread_local, so guarded calls may run on many threads
// at once, each with its own mjData.
#pragma once

#include <csetjmp>
#include <string>

namespace ortamp {

// Installs the handlers (idempotent, thread-safe).
void installMujocoHandlers();

// Errors and warnings MuJoCo has reported in this process, and the last message.
int mujocoErrorCount();
int mujocoWarningCount();
std::string lastMujocoMessage();

namespace detail {
struct GuardFrame {
  std::jmp_buf env;
  GuardFrame* previous = nullptr;
};
GuardFrame*& currentGuard();
[[noreturn]] void throwMujocoError();
}  // namespace detail

// Runs `call` (a lambda making plain MuJoCo C calls, nothing with destructors) so that a MuJoCo
// error becomes a UserError. An error outside any guard aborts with the message on stderr, as
// MuJoCo's own handler would, but without waiting for a key.
template <typename F>
void guardedMujocoCall(F&& call) {
  installMujocoHandlers();
  detail::GuardFrame frame;
  frame.previous = detail::currentGuard();
  detail::currentGuard() = &frame;
  if (setjmp(frame.env) == 0) {
    call();
    detail::currentGuard() = frame.previous;
  } else {
    detail::currentGuard() = frame.previous;
    detail::throwMujocoError();
  }
}

}  // namespace ortamp
