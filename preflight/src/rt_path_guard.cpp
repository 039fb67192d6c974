#include "rt_path_guard.hpp"

#include <dlfcn.h>
#include <pthread.h>
#include <semaphore.h>

#include <cstddef>
#include <cstdint>

// The allocator forwards to glibc's own entry points; the locks are found with dlsym(RTLD_NEXT)
// once, before main: glibc's internal calls bypass these definitions, so resolving cannot recurse.
#include "rotorlab/common/libc_allocator.hpp"

namespace {

// Per thread: armed, and what it counted. initial-exec TLS: no allocation on first touch.
struct Counters {
  bool armed;
  uint64_t allocations, frees, locks;
};
thread_local Counters t_counters __attribute__((tls_model("initial-exec"))) = {false, 0, 0, 0};

inline void Allocation() noexcept {
  if (t_counters.armed) ++t_counters.allocations;
}
inline void Free() noexcept {
  if (t_counters.armed) ++t_counters.frees;
}
inline void Lock() noexcept {
  if (t_counters.armed) ++t_counters.locks;
}

// The real lock calls, resolved once before main (nothing is armed then).
using MutexFn = int (*)(pthread_mutex_t*);
using RwFn = int (*)(pthread_rwlock_t*);
using SemFn = int (*)(sem_t*);
using SemTimedFn = int (*)(sem_t*, const timespec*);
using CondFn = int (*)(pthread_cond_t*, pthread_mutex_t*);
using CondTimedFn = int (*)(pthread_cond_t*, pthread_mutex_t*, const timespec*);
using RwTimedFn = int (*)(pthread_rwlock_t*, const timespec*);
struct Next {
  MutexFn mutex_lock, mutex_trylock;
  RwFn rw_rd, rw_wr, rw_tryrd, rw_trywr;
  SemFn sem_wait, sem_trywait, sem_post;
  SemTimedFn sem_timedwait;
  CondFn cond_wait;
  CondTimedFn cond_timedwait;
  RwTimedFn rw_timedrd, rw_timedwr;
};
template <typename Fn>
Fn Resolve(const char* name) noexcept {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}
const Next& Real() noexcept {
  static const Next next{Resolve<MutexFn>("pthread_mutex_lock"),  Resolve<MutexFn>("pthread_mutex_trylock"),
                         Resolve<RwFn>("pthread_rwlock_rdlock"),   Resolve<RwFn>("pthread_rwlock_wrlock"),
                         Resolve<RwFn>("pthread_rwlock_tryrdlock"), Resolve<RwFn>("pthread_rwlock_trywrlock"),
                         Resolve<SemFn>("sem_wait"),           Resolve<SemFn>("sem_trywait"),
                         Resolve<SemFn>("sem_post"),           Resolve<SemTimedFn>("sem_timedwait"),
                         Resolve<CondFn>("pthread_cond_wait"), Resolve<CondTimedFn>("pthread_cond_timedwait"),
                         Resolve<RwTimedFn>("pthread_rwlock_timedrdlock"), Resolve<RwTimedFn>("pthread_rwlock_timedwrlock")};
  return next;
}
[[maybe_unused]] const bool g_resolved = Real().mutex_lock != nullptr;

}  // namespace

extern "C" {
void* malloc(size_t n) {
  Allocation();
  return __libc_malloc(n);
}
void free(void* p) {
  if (p != nullptr) Free();
  __libc_free(p);
}
void* calloc(size_t n, size_t size) {
  Allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t n) {
  Allocation();
  return __libc_realloc(p, n);
}
void* memalign(size_t alignment, size_t n) {
  Allocation();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(size_t alignment, size_t n) {
  Allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, size_t alignment, size_t n) {
  Allocation();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
int pthread_mutex_lock(pthread_mutex_t* m) {
  Lock();
  return Real().mutex_lock(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
  Lock();
  return Real().mutex_trylock(m);
}
int pthread_rwlock_rdlock(pthread_rwlock_t* l) {
  Lock();
  return Real().rw_rd(l);
}
int pthread_rwlock_wrlock(pthread_rwlock_t* l) {
  Lock();
  return Real().rw_wr(l);
}
int pthread_rwlock_tryrdlock(pthread_rwlock_t* l) {
  Lock();
  return Real().rw_tryrd(l);
}
int pthread_rwlock_trywrlock(pthread_rwlock_t* l) {
  Lock();
  return Real().rw_trywr(l);
}
int pthread_rwlock_timedrdlock(pthread_rwlock_t* l, const timespec* t) {
  Lock();
  return Real().rw_timedrd(l, t);
}
int pthread_rwlock_timedwrlock(pthread_rwlock_t* l, const timespec* t) {
  Lock();
  return Real().rw_timedwr(l, t);
}
int sem_wait(sem_t* s) {
  Lock();
  return Real().sem_wait(s);
}
int sem_trywait(sem_t* s) {
  Lock();
  return Real().sem_trywait(s);
}
int sem_timedwait(sem_t* s, const timespec* t) {
  Lock();
  return Real().sem_timedwait(s, t);
}
int sem_post(sem_t* s) {
  Lock();
  return Real().sem_post(s);
}
int pthread_cond_wait(pthread_cond_t* c, pthread_mutex_t* m) {
  Lock();
  return Real().cond_wait(c, m);
}
int pthread_cond_timedwait(pthread_cond_t* c, pthread_mutex_t* m, const timespec* t) {
  Lock();
  return Real().cond_timedwait(c, m, t);
}
}

namespace rotorlab::preflight {

void ArmRtPathGuard() noexcept { t_counters = {true, 0, 0, 0}; }

GuardCounts DisarmRtPathGuard() noexcept {
  t_counters.armed = false;
  return {t_counters.allocations, t_counters.frees, t_counters.locks};
}

GuardHooks RtPathGuardHooks() noexcept { return {true, &ArmRtPathGuard, &DisarmRtPathGuard}; }

}  // namespace rotorlab::preflight
