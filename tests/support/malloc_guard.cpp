#include "malloc_guard.hpp"

#include <dirent.h>
#include <dlfcn.h>
#include <fcntl.h>
#include <link.h>
#include <pthread.h>
#include <semaphore.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "rotorlab/common/libc_allocator.hpp"

namespace {

std::atomic<bool> g_armed{false};
char g_name[16] = {};
std::atomic<uint64_t> g_mallocs{0}, g_frees{0}, g_locks{0}, g_iceoryx_locks{0};
std::atomic<uint64_t> g_rwlocks{0}, g_sems{0}, g_iceoryx_sems{0}, g_cond_waits{0};
// The target thread's id and its fault counts at arm time.
long g_tid = -1;
uint64_t g_minflt0 = 0, g_majflt0 = 0;
// Text ranges of the loaded iceoryx libraries, found at arm time (not in the hooks).
struct Range {
  uintptr_t begin, end;
};
Range g_iceoryx[16] = {};
int g_iceoryx_count = 0;

int CollectIceoryx(dl_phdr_info* info, size_t, void*) {
  if (info->dlpi_name == nullptr || std::strstr(info->dlpi_name, "libiceoryx") == nullptr) return 0;
  for (int i = 0; i < info->dlpi_phnum && g_iceoryx_count < 16; ++i) {
    const auto& ph = info->dlpi_phdr[i];
    if (ph.p_type == PT_LOAD && (ph.p_flags & PF_X) != 0) {
      g_iceoryx[g_iceoryx_count++] = {info->dlpi_addr + ph.p_vaddr, info->dlpi_addr + ph.p_vaddr + ph.p_memsz};
    }
  }
  return 0;
}

[[maybe_unused]] bool FromIceoryx(const void* caller) noexcept {
  const auto pc = reinterpret_cast<uintptr_t>(caller);
  for (int i = 0; i < g_iceoryx_count; ++i) {
    if (pc >= g_iceoryx[i].begin && pc < g_iceoryx[i].end) return true;
  }
  return false;
}
thread_local bool t_is_target = false;  // cached once the name matched (names are set once)
thread_local bool t_in_hook = false;

[[maybe_unused]] bool OnTarget() noexcept {
  if (!g_armed.load(std::memory_order_relaxed) || t_in_hook) return false;
  if (t_is_target) return true;
  char name[16] = {};
  t_in_hook = true;
  prctl(PR_GET_NAME, name, 0, 0, 0);  // a syscall, no allocation
  t_in_hook = false;
  t_is_target = std::strncmp(name, g_name, sizeof name) == 0;
  return t_is_target;
}

// Count a call made on the target thread; in `*iceoryx` instead when its caller is inside the
// iceoryx libraries (their publish and take may lock and notify; docs/architecture.md §5 permits those).
void Count(std::atomic<uint64_t>& counter, std::atomic<uint64_t>* iceoryx = nullptr, const void* caller = nullptr) noexcept {
  if (!OnTarget()) return;
  (iceoryx != nullptr && FromIceoryx(caller) ? *iceoryx : counter).fetch_add(1, std::memory_order_relaxed);
}

using MutexFn = int (*)(pthread_mutex_t*);
MutexFn RealLock() noexcept {
  static MutexFn fn = reinterpret_cast<MutexFn>(dlsym(RTLD_NEXT, "pthread_mutex_lock"));
  return fn;
}
MutexFn RealTryLock() noexcept {
  static MutexFn fn = reinterpret_cast<MutexFn>(dlsym(RTLD_NEXT, "pthread_mutex_trylock"));
  return fn;
}
template <typename Fn>
Fn Next(const char* name) noexcept {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}
using RwFn = int (*)(pthread_rwlock_t*);
using RwTimedFn = int (*)(pthread_rwlock_t*, const timespec*);
using SemFn = int (*)(sem_t*);
using SemTimedFn = int (*)(sem_t*, const timespec*);
using CondWaitFn = int (*)(pthread_cond_t*, pthread_mutex_t*);
using CondTimedFn = int (*)(pthread_cond_t*, pthread_mutex_t*, const timespec*);
RwFn RealRdLock() noexcept { static RwFn fn = Next<RwFn>("pthread_rwlock_rdlock"); return fn; }
RwFn RealWrLock() noexcept { static RwFn fn = Next<RwFn>("pthread_rwlock_wrlock"); return fn; }
RwFn RealTryRdLock() noexcept { static RwFn fn = Next<RwFn>("pthread_rwlock_tryrdlock"); return fn; }
RwFn RealTryWrLock() noexcept { static RwFn fn = Next<RwFn>("pthread_rwlock_trywrlock"); return fn; }
RwTimedFn RealTimedRdLock() noexcept { static RwTimedFn fn = Next<RwTimedFn>("pthread_rwlock_timedrdlock"); return fn; }
RwTimedFn RealTimedWrLock() noexcept { static RwTimedFn fn = Next<RwTimedFn>("pthread_rwlock_timedwrlock"); return fn; }
SemFn RealSemWait() noexcept { static SemFn fn = Next<SemFn>("sem_wait"); return fn; }
SemFn RealSemTryWait() noexcept { static SemFn fn = Next<SemFn>("sem_trywait"); return fn; }
SemFn RealSemPost() noexcept { static SemFn fn = Next<SemFn>("sem_post"); return fn; }
SemTimedFn RealSemTimedWait() noexcept { static SemTimedFn fn = Next<SemTimedFn>("sem_timedwait"); return fn; }
CondWaitFn RealCondWait() noexcept { static CondWaitFn fn = Next<CondWaitFn>("pthread_cond_wait"); return fn; }
CondTimedFn RealCondTimedWait() noexcept { static CondTimedFn fn = Next<CondTimedFn>("pthread_cond_timedwait"); return fn; }

// Resolve before main, while nothing is armed.
[[maybe_unused]] const bool g_resolved = RealLock() != nullptr && RealTryLock() != nullptr && RealRdLock() != nullptr && RealWrLock() != nullptr &&
                                         RealTryRdLock() != nullptr && RealTryWrLock() != nullptr && RealTimedRdLock() != nullptr &&
                                         RealTimedWrLock() != nullptr && RealSemWait() != nullptr && RealSemTryWait() != nullptr &&
                                         RealSemPost() != nullptr && RealSemTimedWait() != nullptr && RealCondWait() != nullptr &&
                                         RealCondTimedWait() != nullptr;

// Fields 10 (minflt) and 12 (majflt) of /proc/self/task/TID/stat (proc(5)), read with plain
// syscalls into a stack buffer.
bool ReadFaults(long tid, uint64_t* minflt, uint64_t* majflt) noexcept {
  char path[64];
  std::snprintf(path, sizeof path, "/proc/self/task/%ld/stat", tid);
  const int fd = open(path, O_RDONLY);
  if (fd < 0) return false;
  char buf[1024];
  const ssize_t n = read(fd, buf, sizeof buf - 1);
  close(fd);
  if (n <= 0) return false;
  buf[n] = '\0';
  const char* p = std::strrchr(buf, ')');
  if (p == nullptr) return false;
  // After ") " comes field 3; advance to field 10.
  int field = 2;
  uint64_t values[13] = {};
  for (const char* q = p + 1; *q != '\0' && field < 13; ++q) {
    if (*q == ' ') {
      ++field;
      if (field >= 10 && field <= 12) values[field] = std::strtoull(q + 1, nullptr, 10);
    }
  }
  *minflt = values[10];
  *majflt = values[12];
  return field >= 12;
}

// The id of the thread named `name`, from /proc/self/task/*/comm; -1 if none.
long FindThread(const char* name) noexcept {
  DIR* dir = opendir("/proc/self/task");
  if (dir == nullptr) return -1;
  long found = -1;
  while (dirent* e = readdir(dir)) {
    if (e->d_name[0] == '.') continue;
    char path[300], comm[32] = {};
    std::snprintf(path, sizeof path, "/proc/self/task/%s/comm", e->d_name);
    const int fd = open(path, O_RDONLY);
    if (fd < 0) continue;
    const ssize_t n = read(fd, comm, sizeof comm - 1);
    close(fd);
    if (n > 0 && comm[n - 1] == '\n') comm[n - 1] = '\0';
    if (std::strncmp(comm, name, 15) == 0) found = std::strtol(e->d_name, nullptr, 10);
  }
  closedir(dir);
  return found;
}

}  // namespace

namespace rotorlab::testing {

void ArmMallocGuard(const char* thread_name) noexcept {
  std::strncpy(g_name, thread_name, sizeof g_name - 1);
  g_iceoryx_count = 0;
  dl_iterate_phdr(CollectIceoryx, nullptr);
  g_mallocs = g_frees = g_locks = g_iceoryx_locks = 0;
  g_rwlocks = g_sems = g_iceoryx_sems = g_cond_waits = 0;
  g_tid = FindThread(thread_name);
  if (g_tid > 0 && !ReadFaults(g_tid, &g_minflt0, &g_majflt0)) g_tid = -1;
  g_armed.store(true);
}

GuardCounts DisarmMallocGuard() noexcept {
  g_armed.store(false);
  GuardCounts c{g_mallocs.load(), g_frees.load(), g_locks.load(), g_iceoryx_locks.load(), g_rwlocks.load(), g_sems.load(),
                g_iceoryx_sems.load(), g_cond_waits.load(), false, 0, 0};
  uint64_t minflt = 0, majflt = 0;
  if (g_tid > 0 && ReadFaults(g_tid, &minflt, &majflt)) {
    c.faults_known = true;
    c.minor_faults = minflt - g_minflt0;
    c.major_faults = majflt - g_majflt0;
  }
  return c;
}

}  // namespace rotorlab::testing

#if defined(__SANITIZE_ADDRESS__)
namespace rotorlab::testing {
bool MallocGuardActive() noexcept { return false; }
}  // namespace rotorlab::testing
#else
namespace rotorlab::testing {
bool MallocGuardActive() noexcept { return true; }
}  // namespace rotorlab::testing

extern "C" {

void* malloc(size_t n) {
  if (OnTarget()) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void free(void* p) {
  if (p != nullptr && OnTarget()) g_frees.fetch_add(1, std::memory_order_relaxed);
  __libc_free(p);
}
void* calloc(size_t n, size_t size) {
  if (OnTarget()) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  if (OnTarget()) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* memalign(size_t alignment, size_t n) {
  if (OnTarget()) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(size_t alignment, size_t n) {
  if (OnTarget()) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, size_t alignment, size_t n) {
  if (OnTarget()) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, n);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
int pthread_mutex_lock(pthread_mutex_t* m) {
  Count(g_locks, &g_iceoryx_locks, __builtin_return_address(0));
  return RealLock()(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
  Count(g_locks, &g_iceoryx_locks, __builtin_return_address(0));
  return RealTryLock()(m);
}
int pthread_rwlock_rdlock(pthread_rwlock_t* l) { return Count(g_rwlocks), RealRdLock()(l); }
int pthread_rwlock_wrlock(pthread_rwlock_t* l) { return Count(g_rwlocks), RealWrLock()(l); }
int pthread_rwlock_tryrdlock(pthread_rwlock_t* l) { return Count(g_rwlocks), RealTryRdLock()(l); }
int pthread_rwlock_trywrlock(pthread_rwlock_t* l) { return Count(g_rwlocks), RealTryWrLock()(l); }
int pthread_rwlock_timedrdlock(pthread_rwlock_t* l, const timespec* t) { return Count(g_rwlocks), RealTimedRdLock()(l, t); }
int pthread_rwlock_timedwrlock(pthread_rwlock_t* l, const timespec* t) { return Count(g_rwlocks), RealTimedWrLock()(l, t); }
int sem_wait(sem_t* s) { return Count(g_sems, &g_iceoryx_sems, __builtin_return_address(0)), RealSemWait()(s); }
int sem_trywait(sem_t* s) { return Count(g_sems, &g_iceoryx_sems, __builtin_return_address(0)), RealSemTryWait()(s); }
int sem_timedwait(sem_t* s, const timespec* t) { return Count(g_sems, &g_iceoryx_sems, __builtin_return_address(0)), RealSemTimedWait()(s, t); }
int sem_post(sem_t* s) { return Count(g_sems, &g_iceoryx_sems, __builtin_return_address(0)), RealSemPost()(s); }
int pthread_cond_wait(pthread_cond_t* c, pthread_mutex_t* m) { return Count(g_cond_waits), RealCondWait()(c, m); }
int pthread_cond_timedwait(pthread_cond_t* c, pthread_mutex_t* m, const timespec* t) { return Count(g_cond_waits), RealCondTimedWait()(c, m, t); }

}  // extern "C"
#endif  // __SANITIZE_ADDRESS__
