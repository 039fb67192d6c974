#pragma once
// A test-only guard that counts heap allocations, frees and mutex locks made by one thread, found
// by its name (pthread_setname_np), while armed. Linking malloc_guard.cpp into a test binary
// interposes malloc/free/calloc/realloc/memalign/posix_memalign/aligned_alloc (operator new and
// delete go through them) and pthread_mutex_lock/trylock for the whole process, so allocations
// made by libraries (iceoryx, plugins, Eigen) count too. Mutex locks are attributed to their caller:
// iceoryx 2.0's publish and take lock a process-shared mutex inside its ports, which design.md §5
// permits (the iceoryx take/publish); those are counted apart from every other lock. Never linked
// into rotorlab itself.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdint>

namespace rotorlab::testing {

struct GuardCounts {
  uint64_t mallocs, frees;
  uint64_t mutex_locks;          ///< locks called from anything but the iceoryx libraries
  uint64_t iceoryx_mutex_locks;  ///< locks called from inside libiceoryx_* (its ports' ThreadSafePolicy)
};

/// False in AddressSanitizer builds: ASan owns malloc there, so the guard does not interpose and
/// counts nothing; tests then skip their allocation assertions (the ASan run checks memory, the
/// normal run checks allocations).
bool MallocGuardActive() noexcept;

/// Start counting on the thread named `thread_name` (at most 15 characters).
void ArmMallocGuard(const char* thread_name) noexcept;
/// Stop counting and return what was counted since ArmMallocGuard.
GuardCounts DisarmMallocGuard() noexcept;

/// The assertion every guarded test makes: no allocation, no free, no lock outside iceoryx. In an
/// AddressSanitizer build (guard inactive) it says that it checked nothing instead of passing
/// silently.
inline void ExpectNoAllocationsOrLocks(const GuardCounts& counts, const char* where) {
  if (!MallocGuardActive()) {
    std::printf("%s: allocation checks not made (AddressSanitizer build)\n", where);
    return;
  }
  EXPECT_EQ(counts.mallocs, 0u) << "heap allocations on " << where;
  EXPECT_EQ(counts.frees, 0u) << "frees on " << where;
  EXPECT_EQ(counts.mutex_locks, 0u) << "mutex locks outside iceoryx on " << where;
}

}  // namespace rotorlab::testing
