// LD_PRELOAD shim for LinuxCNC's rtapi_app in bench/peers.sh, and nothing else.
//
// rtapi_app (LinuxCNC 2.9.0~pre1, src/rtapi/uspace_rtapi_app.cc, harden_rt) goes real-time only if
// setrlimit(RLIMIT_RTPRIO, unlimited) succeeds; raising a hard limit needs CAP_SYS_RESOURCE,
// which this machine's root does not have (its hard RLIMIT_RTPRIO is 0), so it falls back to
// "POSIX non-realtime" although SCHED_FIFO itself works (root has CAP_SYS_NICE, which the kernel
// checks instead of the limit). This shim reports that refusal as success, on stderr, once per
// limit; every other call, and everything else rtapi_app does, is LinuxCNC's own.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <sys/resource.h>

typedef int (*setrlimit_fn)(__rlimit_resource_t, const struct rlimit*);

static int Forward(const char* symbol, __rlimit_resource_t resource, const struct rlimit* limit) {
  setrlimit_fn real = (setrlimit_fn)dlsym(RTLD_NEXT, symbol);
  const int result = real(resource, limit);
  if (result != 0 && errno == EPERM && (resource == RLIMIT_RTPRIO || resource == RLIMIT_MEMLOCK)) {
    static int told[2];
    const int which = resource == RLIMIT_RTPRIO ? 0 : 1;
    if (!told[which]) {
      fprintf(stderr, "rlimit_shim: setrlimit(%s) refused (EPERM, no CAP_SYS_RESOURCE): reported as granted\n",
              resource == RLIMIT_RTPRIO ? "RLIMIT_RTPRIO" : "RLIMIT_MEMLOCK");
      told[which] = 1;
    }
    return 0;
  }
  return result;
}

int setrlimit(__rlimit_resource_t resource, const struct rlimit* limit) { return Forward("setrlimit", resource, limit); }
int setrlimit64(__rlimit_resource_t resource, const struct rlimit64* limit) {
  return Forward("setrlimit64", resource, (const struct rlimit*)limit);
}
