// Guarded calls that crash, abort or hang come back as outcomes, and the thread keeps working:
// the next guarded call crashes and returns again (the signal is not left blocked).
#include "rotorlab/rt/crash_guard.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>

namespace rotorlab::rt {
namespace {

void Segfault() {
  volatile int* p = nullptr;
  *p = 42;  // NOLINT: the point of the test
}

// Recurses until the stack runs out (the limit only looks like an exit to the compiler); the
// handler must still have a stack to run on.
int Overflow(volatile int* limit, int depth) {
  volatile char pad[4096];
  pad[0] = static_cast<char>(depth);
  if (depth > *limit) return pad[0];
  return Overflow(limit, depth + 1) + pad[0];
}

TEST(CrashGuard, CrashesAbortsAndHangsComeBackAsOutcomes) {
  InstallCrashGuard();
  std::atomic<bool> in_hang{false};
  std::thread worker([&] {
    PrepareGuardedThread();
    int sig = -1;
    int value = 0;
    EXPECT_EQ(RunGuarded([&] { value = 7; }, &sig), GuardOutcome::kReturned);
    EXPECT_EQ(value, 7);
    EXPECT_EQ(sig, 0);
    for (int round = 0; round < 3; ++round) {  // again and again: nothing stays blocked
      EXPECT_EQ(RunGuarded([] { Segfault(); }, &sig), GuardOutcome::kCrashed);
      EXPECT_EQ(sig, SIGSEGV);
      EXPECT_EQ(RunGuarded([] { std::abort(); }, &sig), GuardOutcome::kCrashed);
      EXPECT_EQ(sig, SIGABRT);
    }
    volatile int limit = 1 << 30;
    EXPECT_EQ(RunGuarded([&] { (void)Overflow(&limit, 0); }, &sig), GuardOutcome::kCrashed);
    EXPECT_EQ(sig, SIGSEGV);
    EXPECT_EQ(RunGuarded([&] {
                in_hang = true;
                while (true) {
                }
              },
                         &sig),
              GuardOutcome::kInterrupted);
    EXPECT_EQ(sig, InterruptSignal());
    EXPECT_EQ(RunGuarded([&] { value = 8; }, &sig), GuardOutcome::kReturned);
    EXPECT_EQ(value, 8);
  });
  while (!in_hang) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  InterruptGuardedCall(worker.native_handle());
  worker.join();
  // An interrupt outside a guarded call is ignored.
  InterruptGuardedCall(pthread_self());
}

TEST(CrashGuardDeathTest, ACrashOutsideAGuardedCallIsStillACrash) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        InstallCrashGuard();
        Segfault();
      },
      ::testing::KilledBySignal(SIGSEGV), "");
}

}  // namespace
}  // namespace rotorlab::rt
