#include "rotorlab/rt/crash_guard.hpp"

#include <sys/mman.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace rotorlab::rt {
namespace {

thread_local GuardState t_guard __attribute__((tls_model("initial-exec"))) = {};
constexpr int kCrashSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};

void Handler(int signo, siginfo_t* /*info*/, void* /*context*/) {
  GuardState& g = t_guard;
  if (g.active != 0) {
    g.active = 0;
    g.signal = signo;
    siglongjmp(g.env, 1);
  }
  if (signo == InterruptSignal()) return;  // not inside a guarded call: nothing to interrupt
  // Not a guarded call's: the default action, as if the guard were not installed.
  struct sigaction dfl{};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(signo, &dfl, nullptr);
  raise(signo);
}

}  // namespace

int InterruptSignal() noexcept { return SIGRTMIN + 5; }

GuardState& ThreadGuardState() noexcept { return t_guard; }

void InstallCrashGuard() {
  struct sigaction sa{};
  sa.sa_sigaction = Handler;
  // SA_NODEFER: the signal is not blocked when siglongjmp leaves the handler (sigsetjmp saved no
  // mask to restore), so the next crash is caught too. SA_ONSTACK: a stack overflow still has a
  // stack to run the handler on.
  sa.sa_flags = SA_SIGINFO | SA_NODEFER | SA_ONSTACK;
  sigemptyset(&sa.sa_mask);
  for (const int s : kCrashSignals) {
    if (sigaction(s, &sa, nullptr) != 0) throw std::runtime_error(std::string("sigaction: ") + std::strerror(errno));
  }
  if (sigaction(InterruptSignal(), &sa, nullptr) != 0) throw std::runtime_error(std::string("sigaction: ") + std::strerror(errno));
}

void PrepareGuardedThread() {
  constexpr size_t kSize = 64 * 1024;
  void* stack = mmap(nullptr, kSize, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (stack == MAP_FAILED) throw std::runtime_error(std::string("alternate signal stack: ") + std::strerror(errno));
  std::memset(stack, 0, kSize);  // faulted in now, not in a crash
  stack_t ss{};
  ss.ss_sp = stack;
  ss.ss_size = kSize;
  if (sigaltstack(&ss, nullptr) != 0) throw std::runtime_error(std::string("sigaltstack: ") + std::strerror(errno));
}

void InterruptGuardedCall(pthread_t thread) noexcept { (void)pthread_kill(thread, InterruptSignal()); }

}  // namespace rotorlab::rt
