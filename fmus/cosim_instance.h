/* Internal to the generic FMI 2.0 wrapper: the instance and the helpers shared by its
 * three files (fmi2_wrapper.c: lifetime, variables, co-simulation; fmi2_fmu_state.c:
 * FMU state snapshots; fmi2_model_exchange.c: Model Exchange). Nothing here is
 * exported: every declaration has hidden visibility. */
#ifndef COSIM_INSTANCE_H
#define COSIM_INSTANCE_H

/* MinGW: C99 printf (%zu, "inf") from the MinGW runtime instead of msvcrt's, so log
 * messages read as on other systems. It must precede every system header, hence this
 * header is the first include of each wrapper file. */
#if defined(__MINGW32__) && !defined(__USE_MINGW_ANSI_STDIO)
#define __USE_MINGW_ANSI_STDIO 1
#endif

#include <stddef.h>
#include <stdio.h> /* MinGW: defines __MINGW_PRINTF_FORMAT */

#include "fmi2Functions.h"
#include "cosim_component.h"

#define CFG (&cosim_component_config)

enum { /* machine states, one bit each */
    S_INSTANTIATED = 1 << 0,
    S_INIT = 1 << 1,
    S_STEP_COMPLETE = 1 << 2, /* co-simulation */
    S_EVENT = 1 << 3,         /* model exchange */
    S_CONTINUOUS = 1 << 4,    /* model exchange */
    S_TERMINATED = 1 << 5,
    S_ERROR = 1 << 6
};
#define S_ANY 0x7f
#define S_RUNNING (S_STEP_COMPLETE | S_EVENT | S_CONTINUOUS)

/* Function slots of cosim_config, in order (F_COUNT: how many). */
enum { F_INITIAL_STATE, F_STEP, F_OUTPUT, F_STATUS, F_DERIVATIVE, F_DIRECTIONAL, F_COUNT };

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocate;
    fmi2CallbackFreeMemory release;
    fmi2ComponentEnvironment env;
    char *name;
    fmi2Type type;
    int log_calls;
    int state;
    double t;
    int x_stale;              /* x must be recomputed as initial_state(p) */
    int y_valid, xdot_valid;  /* caches of output and derivative */
    double *x, *u, *p, *y, *xdot, *x_start, *x_next, *seed, *sens;
    const double **arg;
    double **res;
    cosim_int *iw;
    double *w;
    int mem[F_COUNT];
} Instance;

COSIM_HIDDEN const char *cosim_state_name(int state);
/* The printf flavour the format checks assume: MinGW's own with ANSI stdio (above). */
#if defined(__MINGW_PRINTF_FORMAT)
#define COSIM_PRINTF_FORMAT __MINGW_PRINTF_FORMAT
#else
#define COSIM_PRINTF_FORMAT printf
#endif
COSIM_HIDDEN fmi2Status cosim_fail(Instance *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(COSIM_PRINTF_FORMAT, 2, 3)))
#endif
    ;
COSIM_HIDDEN fmi2Status cosim_model_failure(Instance *c, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(COSIM_PRINTF_FORMAT, 2, 3)))
#endif
    ;
COSIM_HIDDEN void cosim_trace(Instance *c, const char *fn);
/* 1 if the call is allowed: state in mask and, for interface 0/1, the instance type. */
COSIM_HIDDEN int cosim_allowed(Instance *c, const char *fn, int mask, int interface);
COSIM_HIDDEN int cosim_ensure_x(Instance *c);
COSIM_HIDDEN int cosim_ensure_xdot(Instance *c);
COSIM_HIDDEN int cosim_status_code(Instance *c, double t, double *code);
COSIM_HIDDEN const char *cosim_status_message(double code);
COSIM_HIDDEN const char *cosim_nonfinite_state(const double *x);
COSIM_HIDDEN void *cosim_allocate(Instance *c, size_t n, size_t size);
COSIM_HIDDEN void cosim_release(Instance *c, void *ptr);
COSIM_HIDDEN unsigned long long cosim_hash(unsigned long long h, const void *bytes, size_t n);
#define COSIM_HASH_START 1469598103934665603ULL /* FNV-1a offset basis */

#define ANY_INTERFACE (-1)
/* Start of every fmi2 function taking an instance: NULL check (nothing can be logged
 * without an instance), state and interface check, call trace. */
#define ENTER_IF(fn, mask, interface)                                                     \
    Instance *c = (Instance *)component;                                                  \
    if (!c) return fmi2Error;                                                             \
    if (!cosim_allowed(c, fn, mask, interface)) return fmi2Error;                         \
    cosim_trace(c, fn)
#define ENTER(fn, mask) ENTER_IF(fn, mask, ANY_INTERFACE)

#endif
