// The TSC's rate [Hz], for LinuxCNC's thread and function times (rtapi_get_clocks: rdtsc in
// uspace), measured against CLOCK_MONOTONIC over 0.5 s. bench/peers.sh.
#include <stdio.h>
#include <time.h>
#include <x86intrin.h>

static double Now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(void) {
  const double t0 = Now();
  const unsigned long long c0 = __rdtsc();
  while (Now() - t0 < 0.5) {
  }
  const double t1 = Now();
  const unsigned long long c1 = __rdtsc();
  printf("%.0f\n", (double)(c1 - c0) / (t1 - t0));
  return 0;
}
