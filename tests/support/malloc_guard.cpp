#include "malloc_guard.hpp"

#include <dlfcn.h>
#include <link.h>
#include <pthread.h>
#include <sys/prctl.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

extern "C" {
void* __libc_malloc(size_t);
void __libc_free(void*);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
}

namespace {

std::atomic<bool> g_armed{false};
char g_name[16] = {};
std::atomic<uint64_t> g_mallocs{0}, g_frees{0}, g_locks{0}, g_iceoryx_locks{0};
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

using MutexFn = int (*)(pthread_mutex_t*);
MutexFn RealLock() noexcept {
  static MutexFn fn = reinterpret_cast<MutexFn>(dlsym(RTLD_NEXT, "pthread_mutex_lock"));
  return fn;
}
MutexFn RealTryLock() noexcept {
  static MutexFn fn = reinterpret_cast<MutexFn>(dlsym(RTLD_NEXT, "pthread_mutex_trylock"));
  return fn;
}
// Resolve before main, while nothing is armed.
[[maybe_unused]] const bool g_resolved = RealLock() != nullptr && RealTryLock() != nullptr;

}  // namespace

namespace rotorlab::testing {

void ArmMallocGuard(const char* thread_name) noexcept {
  std::strncpy(g_name, thread_name, sizeof g_name - 1);
  g_iceoryx_count = 0;
  dl_iterate_phdr(CollectIceoryx, nullptr);
  g_mallocs = g_frees = g_locks = g_iceoryx_locks = 0;
  g_armed.store(true);
}

GuardCounts DisarmMallocGuard() noexcept {
  g_armed.store(false);
  return {g_mallocs.load(), g_frees.load(), g_locks.load(), g_iceoryx_locks.load()};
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
  if (OnTarget()) (FromIceoryx(__builtin_return_address(0)) ? g_iceoryx_locks : g_locks).fetch_add(1, std::memory_order_relaxed);
  return RealLock()(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
  if (OnTarget()) (FromIceoryx(__builtin_return_address(0)) ? g_iceoryx_locks : g_locks).fetch_add(1, std::memory_order_relaxed);
  return RealTryLock()(m);
}

}  // extern "C"
#endif  // __SANITIZE_ADDRESS__
