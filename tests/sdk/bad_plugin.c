/* Deliberately bad controller plugins for the preflight's tests (tests/sdk/sdk_test.sh), written
 * against the installed C header alone. One source, one defect per build (-DDEFECT=...):
 *   GOOD      none: holds the safe output (must pass: the control for every other case)
 *   ALLOC     malloc and free in every update                 -> allocation
 *   LOCK      a mutex locked and unlocked in every update      -> lock
 *   SLEEP     sleeps twice the period in every update          -> time
 *   NAN       returns NaN after a second                       -> non_finite
 *   SEGV      writes through a null pointer after a second     -> crash
 *   HANG      spins forever after a second                     -> hang
 *   POSITIVE  u = +k (y - r): positive feedback                -> unstable (and envelope)
 *   ABI       declares ABI version 1                           -> abi
 * For any rig; the outputs it commands are u = 0 (the TRMS's and CE-150's safe output). */
#define _POSIX_C_SOURCE 200809L /* nanosleep */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <rotorlab/plugin_api.h>

#define GOOD 0
#define ALLOC 1
#define LOCK 2
#define SLEEP 3
#define NAN_OUT 4
#define SEGV 5
#define HANG 6
#define POSITIVE 7
#define ABI 8

#ifndef DEFECT
#define DEFECT GOOD
#endif

struct rl_instance {
  rl_rig_info rig;
  unsigned n_y, n_u;
};

static pthread_mutex_t g_mutex = PTHREAD_MUTEX_INITIALIZER;
static volatile int* volatile g_null = NULL;

static rl_instance* create(const rl_rig_info* rig, char* err, size_t len) {
  (void)err;
  (void)len;
  rl_instance* s = calloc(1, sizeof *s);
  if (s != NULL) {
    s->rig = *rig;
    s->n_y = rig->n_y;
    s->n_u = rig->n_u;
  }
  return s;
}
static rl_status configure(rl_instance* s, const rl_param* p, size_t n, char* err, size_t len) {
  (void)s;
  (void)p;
  (void)err;
  (void)len;
  return n == 0 ? RL_OK : RL_ERR_INVALID_PARAM;
}
static rl_status activate(rl_instance* s, const rl_seed* seed) {
  (void)s;
  (void)seed;
  return RL_OK;
}
static rl_status update(rl_instance* s, const rl_update_in* in, rl_update_out* out) {
  for (unsigned i = 0; i < s->n_u; ++i) out->u[i] = 0.0;
  const int late = in->t_s >= 1.0;
  (void)late;
#if DEFECT == ALLOC
  void* p = malloc(64);
  memset(p, 1, 64);
  free(p);
#elif DEFECT == LOCK
  pthread_mutex_lock(&g_mutex);
  pthread_mutex_unlock(&g_mutex);
#elif DEFECT == SLEEP
  const double pause = 2.0 * in->period_s;
  struct timespec ts = {(time_t)pause, (long)((pause - (double)(time_t)pause) * 1e9)};
  nanosleep(&ts, NULL);
#elif DEFECT == NAN_OUT
  if (late) out->u[0] = NAN;
#elif DEFECT == SEGV
  if (late) *g_null = 1;
#elif DEFECT == HANG
  while (late) {
  }
#elif DEFECT == POSITIVE
  /* Output i pushes the input of the same index along its own error: away from the reference. */
  for (unsigned i = 0; i < s->n_u && i < s->n_y; ++i) {
    const double u = 2.0 * (in->y[i] - in->r[i]);
    out->u[i] = u < s->rig.u_min[i] ? s->rig.u_min[i] : u > s->rig.u_max[i] ? s->rig.u_max[i] : u;
  }
  /* The TRMS pairs its outputs across (el drives main): push both ways. */
  if (s->n_y == 2 && s->n_u == 2 && strcmp(s->rig.plant, "trms") == 0) {
    const double main = 2.0 * (in->y[1] - in->r[1]), tail = 2.0 * (in->y[0] - in->r[0]);
    out->u[0] = main < s->rig.u_min[0] ? s->rig.u_min[0] : main > s->rig.u_max[0] ? s->rig.u_max[0] : main;
    out->u[1] = tail < s->rig.u_min[1] ? s->rig.u_min[1] : tail > s->rig.u_max[1] ? s->rig.u_max[1] : tail;
  }
#endif
  (void)g_mutex;
  (void)g_null;
  return RL_OK;
}
static rl_status deactivate(rl_instance* s) {
  (void)s;
  return RL_OK;
}
static void destroy(rl_instance* s) { free(s); }

__attribute__((visibility("default"))) const rl_plugin* rotorlab_plugin_entry(void) {
  static const rl_plugin table = {
#if DEFECT == ABI
      1u,
#else
      RL_PLUGIN_ABI_VERSION,
#endif
      sizeof(rl_plugin), "bad", "0.0.1", 0, 0, 0, NULL, 0, create, configure, activate, update, deactivate, destroy, NULL, NULL, NULL, NULL,
  };
  return &table;
}
