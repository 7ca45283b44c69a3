/* The core of the generic wrapper, shared by the FMI 2.0 and FMI 3.0 entry points
 * (fmi2_functions.c, fmi3_functions.c): the instance, its machine states, the checks,
 * variables, derivatives, the substep rule, FMU states and Model Exchange
 * (cosim_core.c, cosim_fmu_state.c, cosim_model_exchange.c). The entry points only
 * translate arguments and name the call; every rule is here, once. Nothing here is
 * exported: every declaration has hidden visibility. No FMI header is included: status
 * codes are the values FMI 2.0 and 3.0 share (OK 0, Error 3). */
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

#include "cosim_component.h"

#define CFG (&cosim_component_config)

#define COSIM_OK 0
#define COSIM_ERROR 3 /* fmi2Error == fmi3Error */

enum { COSIM_ME = 0, COSIM_CS = 1 }; /* interface types (the values of fmi2Type) */

enum { /* machine states, one bit each (FMI 3.0 calls StepComplete "Step Mode") */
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
enum { F_INITIAL_STATE, F_STEP, F_OUTPUT, F_STATUS, F_DERIVATIVE, F_DIRECTIONAL, F_ADJOINT,
       F_COUNT };

struct Instance;
/* What an entry-point layer gives the core: how to log (the layer calls the host's
 * logger with its version's signature) and where memory comes from. */
typedef struct {
    void (*emit)(const struct Instance *c, int status, const char *category, const char *text);
    void (*logger)(void); /* the host's logger, cast back by the layer's emit */
    void *env;            /* the host's environment pointer */
    void *(*allocate)(size_t n, size_t size); /* zeroed, like calloc */
    void (*release)(void *ptr);
    const char *version;  /* "fmi2" or "fmi3": the prefix of the calls named in messages */
} cosim_host;

typedef struct Instance {
    cosim_host host;
    char *name;
    int type; /* COSIM_ME or COSIM_CS */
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

typedef unsigned int cosim_vr; /* fmi2ValueReference and fmi3ValueReference: 32 bits */

/* The printf flavour the format checks assume: MinGW's own with ANSI stdio (above). */
#if defined(__MINGW_PRINTF_FORMAT)
#define COSIM_PRINTF_FORMAT __MINGW_PRINTF_FORMAT
#else
#define COSIM_PRINTF_FORMAT printf
#endif
#if defined(__GNUC__)
#define COSIM_FORMAT(i, j) __attribute__((format(COSIM_PRINTF_FORMAT, i, j)))
#else
#define COSIM_FORMAT(i, j)
#endif

/* -- cosim_core.c ---------------------------------------------------------------------- */
COSIM_HIDDEN const char *cosim_state_name(int state);
COSIM_HIDDEN int cosim_fail(Instance *c, const char *fmt, ...) COSIM_FORMAT(2, 3);
COSIM_HIDDEN int cosim_model_failure(Instance *c, const char *fmt, ...) COSIM_FORMAT(2, 3);
COSIM_HIDDEN void cosim_trace(Instance *c, const char *fn);
/* 1 if the call may proceed: instance not NULL, state in mask, and for interface
 * COSIM_ME/COSIM_CS the instance's type; logs why not (and traces the call if so). */
COSIM_HIDDEN int cosim_enter(Instance *c, const char *fn, int mask, int interface);
#define ANY_INTERFACE (-1)
COSIM_HIDDEN int cosim_ensure_x(Instance *c);
COSIM_HIDDEN int cosim_ensure_xdot(Instance *c);
COSIM_HIDDEN int cosim_status_code(Instance *c, double t, double *code);
COSIM_HIDDEN const char *cosim_status_message(double code);
COSIM_HIDDEN const char *cosim_nonfinite_state(const double *x);
COSIM_HIDDEN void *cosim_allocate(Instance *c, size_t n, size_t size);
COSIM_HIDDEN void cosim_release(Instance *c, void *ptr);
COSIM_HIDDEN unsigned long long cosim_hash(unsigned long long h, const void *bytes, size_t n);
#define COSIM_HASH_START 1469598103934665603ULL /* FNV-1a offset basis */

/* Lifetime. Returns NULL (after logging why, through host) when the arguments are bad. */
/* `resources`: the FMU's resources folder, a file URI (FMI 2.0 resourceLocation,
 * resources_is_uri 1) or a path (FMI 3.0 resourcePath); read only for a data block. */
COSIM_HIDDEN Instance *cosim_instantiate(const cosim_host *host, const char *fn,
                                         const char *name, const char *token, int type,
                                         int log_calls, const char *resources,
                                         int resources_is_uri);
COSIM_HIDDEN void cosim_free(Instance *c);
COSIM_HIDDEN int cosim_set_debug_logging(Instance *c, const char *fn, int on, size_t n,
                                         const char *const categories[]);
COSIM_HIDDEN int cosim_setup_experiment(Instance *c, const char *fn, double start,
                                        int stop_defined, double stop);
COSIM_HIDDEN int cosim_enter_initialization(Instance *c);
COSIM_HIDDEN int cosim_exit_initialization(Instance *c, const char *fn);
COSIM_HIDDEN int cosim_terminate(Instance *c);
COSIM_HIDDEN int cosim_reset(Instance *c);

/* Values of variables vr[0..nvr) of `type`, element by element (an array variable has
 * count elements): n_values must be the total (else an error). One of real/integer. */
COSIM_HIDDEN int cosim_get(Instance *c, const char *fn, const cosim_vr vr[], size_t nvr,
                           cosim_type type, double *real, int *integer, size_t n_values);
COSIM_HIDDEN int cosim_set(Instance *c, const char *fn, const cosim_vr vr[], size_t nvr,
                           cosim_type type, const double *real, const int *integer,
                           size_t n_values);
/* A type the component has no variables of: OK for none, else an error. */
COSIM_HIDDEN int cosim_no_such_type(Instance *c, const char *fn, const cosim_vr vr[],
                                    size_t nvr);
/* Derivatives of unknowns w.r.t. knowns: directional (forward) takes a seed per known
 * element and gives a sensitivity per unknown element; adjoint (reverse) the opposite. */
COSIM_HIDDEN int cosim_directional(Instance *c, const char *fn, const cosim_vr unknown[],
                                   size_t n_unknown, const cosim_vr known[], size_t n_known,
                                   const double seed[], size_t n_seed, double sens[],
                                   size_t n_sens);
COSIM_HIDDEN int cosim_adjoint(Instance *c, const char *fn, const cosim_vr unknown[],
                               size_t n_unknown, const cosim_vr known[], size_t n_known,
                               const double seed[], size_t n_seed, double sens[],
                               size_t n_sens);
COSIM_HIDDEN int cosim_do_step(Instance *c, const char *fn, double t0, double h);

/* -- cosim_data.c ----------------------------------------------------------------------- */
/* The data block into p[np..np+n_data) (nothing without one); an error after logging. */
COSIM_HIDDEN int cosim_load_data(Instance *c, const char *fn, const char *resources,
                                 int is_uri);

/* -- cosim_fmu_state.c ------------------------------------------------------------------ */
COSIM_HIDDEN int cosim_get_state(Instance *c, const char *fn, void **state);
COSIM_HIDDEN int cosim_set_state(Instance *c, const char *fn, const void *state);
COSIM_HIDDEN int cosim_free_state(Instance *c, const char *fn, void **state);
COSIM_HIDDEN int cosim_state_size(Instance *c, const char *fn, const void *state, size_t *size);
COSIM_HIDDEN int cosim_serialize_state(Instance *c, const char *fn, const void *state,
                                       unsigned char bytes[], size_t size);
COSIM_HIDDEN int cosim_deserialize_state(Instance *c, const char *fn,
                                         const unsigned char bytes[], size_t size,
                                         void **state);

/* -- cosim_model_exchange.c ------------------------------------------------------------- */
COSIM_HIDDEN int cosim_enter_event_mode(Instance *c);
COSIM_HIDDEN int cosim_enter_continuous_time_mode(Instance *c);
COSIM_HIDDEN int cosim_completed_integrator_step(Instance *c, const char *fn);
COSIM_HIDDEN int cosim_set_time(Instance *c, const char *fn, double time);
COSIM_HIDDEN int cosim_set_continuous_states(Instance *c, const char *fn, const double x[],
                                             size_t nx);
COSIM_HIDDEN int cosim_get_continuous_states(Instance *c, const char *fn, double x[], size_t nx);
COSIM_HIDDEN int cosim_get_derivatives(Instance *c, const char *fn, double xdot[], size_t nx);
COSIM_HIDDEN int cosim_get_nominals(Instance *c, const char *fn, double nominals[], size_t nx);
COSIM_HIDDEN int cosim_get_event_indicators(Instance *c, const char *fn, size_t ni);

#endif
