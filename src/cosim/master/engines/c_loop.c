/* cosim c engine: the fixed-step loop of a schedule over FMI 2.0 Co-Simulation FMUs.
 *
 * Python loads, instantiates and initialises the FMUs (fmpy), propagates the outputs at
 * t0 and hands this loop the raw fmi2 function pointers, the component handles and the
 * schedule's arrays. The loop runs communication steps k_begin .. k_end - 1 and returns
 * at progress points, so nothing but FMU calls happens between steps.
 *
 * Per unit u and value family f (0 Real, 1 Integer, 2 Boolean), the inputs are
 * in_vr/in_slot[in_off[3u + f] .. in_off[3u + f + 1]) and likewise the outputs; values
 * travel as double in the slot array (Integer as the number, Boolean as 0.0/1.0), as in
 * the Python loop. t_k = t0 + k h, multiplied, never accumulated.
 *
 * Returns the number of steps completed; on a call returning more than fmi2Warning it
 * stops and fills fail[] = {unit, phase (0 inputs, 1 step, 2 outputs), status, family}.
 * A doStep returning fmi2Discard also returns here: Python then asks the FMU whether it
 * ended the simulation (fmi2GetBooleanStatus fmi2Terminated) and records the last point.
 */
#include <stddef.h>

typedef int (*set_real_fn)(void *, const unsigned int *, size_t, const double *);
typedef int (*set_int_fn)(void *, const unsigned int *, size_t, const int *);
typedef int (*get_real_fn)(void *, const unsigned int *, size_t, double *);
typedef int (*get_int_fn)(void *, const unsigned int *, size_t, int *);
typedef int (*do_step_fn)(void *, double, double, int);

enum { SET_REAL, SET_INTEGER, SET_BOOLEAN, GET_REAL, GET_INTEGER, GET_BOOLEAN, DO_STEP, N_FNS };
enum { PHASE_INPUTS, PHASE_STEP, PHASE_OUTPUTS };

typedef struct {
    long long n_units;
    const long long *order;    /* unit indices in schedule order */
    int jacobi;                /* 0: Gauss-Seidel, 1: Jacobi */
    void *const *components;   /* fmi2Component of each unit */
    void *const *fns;          /* N_FNS function pointers per unit */
    const long long *in_off;   /* 3 n_units + 1 */
    const unsigned int *in_vr;
    const long long *in_slot;
    const long long *out_off;
    const unsigned int *out_vr;
    const long long *out_slot;
    double *values;            /* the slot array */
    long long n_record;
    const long long *record_slots;
    double *data;              /* (n + 1) x n_record, row k = the point t_k */
    double *real_buf;          /* scratch, at least the largest family */
    int *int_buf;
} cosim_loop;

static int push(const cosim_loop *s, long long u, int *family) {
    void *c = s->components[u];
    void *const *fn = s->fns + u * N_FNS;
    for (int f = 0; f < 3; f++) {
        long long a = s->in_off[3 * u + f], b = s->in_off[3 * u + f + 1];
        size_t n = (size_t)(b - a);
        int status;
        if (n == 0) continue;
        if (f == 0) {
            for (size_t i = 0; i < n; i++) s->real_buf[i] = s->values[s->in_slot[a + i]];
            status = ((set_real_fn)fn[SET_REAL])(c, s->in_vr + a, n, s->real_buf);
        } else {
            for (size_t i = 0; i < n; i++) {
                double v = s->values[s->in_slot[a + i]];
                s->int_buf[i] = f == 1 ? (int)v : (v != 0.0);  /* integral by the connection rule */
            }
            status = ((set_int_fn)fn[f == 1 ? SET_INTEGER : SET_BOOLEAN])(c, s->in_vr + a, n, s->int_buf);
        }
        if (status > 1) { *family = f; return status; }
    }
    return 0;
}

static int pull(const cosim_loop *s, long long u, int *family) {
    void *c = s->components[u];
    void *const *fn = s->fns + u * N_FNS;
    for (int f = 0; f < 3; f++) {
        long long a = s->out_off[3 * u + f], b = s->out_off[3 * u + f + 1];
        size_t n = (size_t)(b - a);
        int status;
        if (n == 0) continue;
        if (f == 0) {
            status = ((get_real_fn)fn[GET_REAL])(c, s->out_vr + a, n, s->real_buf);
            if (status > 1) { *family = f; return status; }
            for (size_t i = 0; i < n; i++) s->values[s->out_slot[a + i]] = s->real_buf[i];
        } else {
            status = ((get_int_fn)fn[f == 1 ? GET_INTEGER : GET_BOOLEAN])(c, s->out_vr + a, n, s->int_buf);
            if (status > 1) { *family = f; return status; }
            for (size_t i = 0; i < n; i++)
                s->values[s->out_slot[a + i]] = f == 1 ? (double)s->int_buf[i] : (s->int_buf[i] != 0 ? 1.0 : 0.0);
        }
    }
    return 0;
}

static int fail(int *out, long long u, int phase, int status, int family) {
    out[0] = (int)u; out[1] = phase; out[2] = status; out[3] = family;
    return status;
}

static int one_step(const cosim_loop *s, double t, double h, int *out) {
    int family = 0, status;
    for (long long i = 0; i < s->n_units; i++) {
        long long u = s->order[i];
        if ((status = push(s, u, &family)) > 1) return fail(out, u, PHASE_INPUTS, status, family);
        if (!s->jacobi) {
            status = ((do_step_fn)s->fns[u * N_FNS + DO_STEP])(s->components[u], t, h, 1);
            if (status > 1) return fail(out, u, PHASE_STEP, status, 0);
            if ((status = pull(s, u, &family)) > 1) return fail(out, u, PHASE_OUTPUTS, status, family);
        }
    }
    if (s->jacobi) {
        for (long long i = 0; i < s->n_units; i++) {
            long long u = s->order[i];
            status = ((do_step_fn)s->fns[u * N_FNS + DO_STEP])(s->components[u], t, h, 1);
            if (status > 1) return fail(out, u, PHASE_STEP, status, 0);
        }
        for (long long i = 0; i < s->n_units; i++) {
            long long u = s->order[i];
            if ((status = pull(s, u, &family)) > 1) return fail(out, u, PHASE_OUTPUTS, status, family);
        }
    }
    return 0;
}

#if defined(_WIN32)
__declspec(dllexport)
#else
__attribute__((visibility("default")))
#endif
long long cosim_loop_run(const cosim_loop *s, double t0, double h, long long k_begin,
                         long long k_end, int *fail_out) {
    for (long long k = k_begin; k < k_end; k++) {
        double t = t0 + (double)k * h;
        if (one_step(s, t, h, fail_out) > 1) return k - k_begin;
        double *row = s->data + (k + 1) * s->n_record;
        for (long long r = 0; r < s->n_record; r++) row[r] = s->values[s->record_slots[r]];
    }
    return k_end - k_begin;
}
