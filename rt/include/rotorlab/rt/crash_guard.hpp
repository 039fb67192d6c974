#pragma once
// Calls into foreign code (a controller plugin) that may crash or hang, without taking the
// process down with it (issue 10). A guarded call that raises SIGSEGV, SIGBUS, SIGFPE, SIGILL or
// SIGABRT (a C++ exception escaping a noexcept function ends in abort) returns kCrashed instead;
// one that another thread interrupts with InterruptGuardedCall (a hang) returns kInterrupted.
//
// How: the call runs after sigsetjmp; the handler, installed once, siglongjmps back if and only
// if the faulting thread is inside a guarded call. Anywhere else the signal gets its default
// action (a crash is still a crash, with its core dump). Handlers run on an alternate signal
// stack, so a plugin's stack overflow is caught too.
//
// What it cannot give back: the state of the code that crashed. The caller must never call into
// it again (the executive quarantines the controller: no update, no deactivate, no destroy, the
// library never unloaded), and memory it shared may be corrupt. A hang interrupted while the
// plugin held a lock (malloc's, say, which plugins must not call in update) leaves that lock held.
//
// RunGuarded is realtime-safe: sigsetjmp without saving the signal mask makes no system call.
// InstallCrashGuard and PrepareGuardedThread are configuration time; InterruptGuardedCall is
// one pthread_kill.

#include <pthread.h>
#include <setjmp.h>
#include <signal.h>

#include <cstdint>

namespace rotorlab::rt {

enum class GuardOutcome : uint8_t { kReturned, kCrashed, kInterrupted };

/// The signal InterruptGuardedCall sends (a real-time signal nobody else here uses).
int InterruptSignal() noexcept;

/// Not realtime-safe; once per process, before any guarded call. @throws std::runtime_error.
void InstallCrashGuard();
/// Not realtime-safe; once per thread that makes guarded calls: its alternate signal stack
/// (allocated and touched here, never freed while the thread runs). @throws std::runtime_error.
void PrepareGuardedThread();

struct GuardState {
  sigjmp_buf env;
  volatile sig_atomic_t active;
  volatile sig_atomic_t signal;
};
/// This thread's guard (thread_local, initial-exec: safe to touch in a signal handler).
GuardState& ThreadGuardState() noexcept;

/// Realtime-safe. Run f() guarded; *signal is the signal that ended it (0 if it returned).
template <typename F>
GuardOutcome RunGuarded(F&& f, int* signal) noexcept {
  GuardState& g = ThreadGuardState();
  if (sigsetjmp(g.env, 0) != 0) {  // back from the handler: f crashed or was interrupted
    g.active = 0;
    *signal = g.signal;
    return g.signal == InterruptSignal() ? GuardOutcome::kInterrupted : GuardOutcome::kCrashed;
  }
  g.signal = 0;
  g.active = 1;
  f();
  g.active = 0;
  *signal = 0;
  return GuardOutcome::kReturned;
}

/// Interrupt the guarded call `thread` is making, if it is making one (else nothing happens).
void InterruptGuardedCall(pthread_t thread) noexcept;

}  // namespace rotorlab::rt
