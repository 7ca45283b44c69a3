/* cosim c engine: the fixed-step loop of a schedule over FMI 2.0 and FMI 3.0
 * Co-Simulation FMUs.
 *
 * Python loads, instantiates and initialises the FMUs, propagates the outputs at t0 and
 * hands this loop each unit's FMI version, instance handle and raw function pointers
 * (fmi2SetReal... or fmi3SetFloat64...) and the schedule's arrays. The loop runs
 * communication steps k_begin .. k_end - 1 and returns at progress points, so nothing
 * but FMU calls happens between steps.
 *
 * Exchanges. Per unit u and value family f (0 Real/Float64, 1 Integer/Int32,
 * 2 Boolean), exchange x = 3u + f of each direction has
 *   value references vr[vr_off[x] .. vr_off[x + 1])      (FMI 3.0: whole arrays)
 *   a buffer segment [buf_off[x] .. buf_off[x + 1])       (every element of them)
 *   entries [ent_off[x] .. ent_off[x + 1]), each a slot and its position in the segment.
 * FMI 2.0 has one element per value reference (the segment is the entries in order);
 * FMI 3.0 sets and gets whole arrays, as the Python port does. The input buffers persist
 * between steps, so the elements of an input array that no connection feeds keep the
 * values Python read into them before the first step. Values travel as double in the
 * slot array (Integer as the number, Boolean as 0.0/1.0), as in the Python loop.
 * t_k = t0 + k h, multiplied, never accumulated.
 *
 * Returns the number of steps completed; on a call returning more than Warning it stops
 * and fills fail[] = {unit, phase (0 inputs, 1 step, 2 outputs), status, family}. A
 * doStep returning Discard also returns here: Python then asks the unit whether it ended
 * the simulation (Unit.ended) and records the last point.
 */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* FMI 2.0: fmi2Integer and fmi2Boolean are C int */
typedef int (*set2_real_fn)(void *, const uint32_t *, size_t, const double *);
typedef int (*set2_int_fn)(void *, const uint32_t *, size_t, const int *);
typedef int (*get2_real_fn)(void *, const uint32_t *, size_t, double *);
typedef int (*get2_int_fn)(void *, const uint32_t *, size_t, int *);
typedef int (*do_step2_fn)(void *, double, double, int);
/* FMI 3.0: (instance, vrs, nvr, values, nValues); fmi3Boolean is bool */
typedef int (*set3_real_fn)(void *, const uint32_t *, size_t, const double *, size_t);
typedef int (*set3_int_fn)(void *, const uint32_t *, size_t, const int32_t *, size_t);
typedef int (*set3_bool_fn)(void *, const uint32_t *, size_t, const bool *, size_t);
typedef int (*get3_real_fn)(void *, const uint32_t *, size_t, double *, size_t);
typedef int (*get3_int_fn)(void *, const uint32_t *, size_t, int32_t *, size_t);
typedef int (*get3_bool_fn)(void *, const uint32_t *, size_t, bool *, size_t);
typedef int (*do_step3_fn)(void *, double, double, bool, bool *, bool *, bool *, double *);

enum { SET_REAL, SET_INTEGER, SET_BOOLEAN, GET_REAL, GET_INTEGER, GET_BOOLEAN, DO_STEP, N_FNS };
enum { PHASE_INPUTS, PHASE_STEP, PHASE_OUTPUTS };

typedef struct {
    const long long *vr_off;   /* 3 n_units + 1 */
    const uint32_t *vr;
    const long long *buf_off;  /* 3 n_units + 1 */
    const long long *ent_off;  /* 3 n_units + 1 */
    const long long *ent_buf;  /* position of each entry in its segment */
    const long long *ent_slot;
    double *real;              /* Real segments */
    int32_t *int32;            /* Integer segments, and FMI 2.0 Boolean ones */
    bool *boolean;             /* FMI 3.0 Boolean segments */
} cosim_exchange;

typedef struct {
    long long n_units;
    const long long *order;    /* unit indices in schedule order */
    int jacobi;                /* 0: Gauss-Seidel, 1: Jacobi */
    const int *version;        /* 2 or 3 per unit */
    void *const *instances;    /* fmi2Component / fmi3Instance of each unit */
    void *const *fns;          /* N_FNS function pointers per unit */
    cosim_exchange in, out;
    double *values;            /* the slot array */
    long long n_record;
    const long long *record_slots;
    double *data;              /* rows x n_record, row k - data_first = the point t_k */
    long long data_first;      /* the point in row 0 (a buffer of one call's points) */
} cosim_loop;

/* Set or get segment x of unit u with the function of its version and family. */
static int transfer(const cosim_loop *s, const cosim_exchange *e, long long u, int f, int get) {
    long long x = 3 * u + f;
    void *c = s->instances[u];
    void *fn = s->fns[u * N_FNS + (get ? GET_REAL : SET_REAL) + f];
    const uint32_t *vr = e->vr + e->vr_off[x];
    size_t nvr = (size_t)(e->vr_off[x + 1] - e->vr_off[x]);
    long long b = e->buf_off[x];
    size_t nv = (size_t)(e->buf_off[x + 1] - b);
    if (s->version[u] == 3) {
        if (f == 0) return get ? ((get3_real_fn)fn)(c, vr, nvr, e->real + b, nv)
                               : ((set3_real_fn)fn)(c, vr, nvr, e->real + b, nv);
        if (f == 1) return get ? ((get3_int_fn)fn)(c, vr, nvr, e->int32 + b, nv)
                               : ((set3_int_fn)fn)(c, vr, nvr, e->int32 + b, nv);
        return get ? ((get3_bool_fn)fn)(c, vr, nvr, e->boolean + b, nv)
                   : ((set3_bool_fn)fn)(c, vr, nvr, e->boolean + b, nv);
    }
    if (f == 0) return get ? ((get2_real_fn)fn)(c, vr, nvr, e->real + b)
                           : ((set2_real_fn)fn)(c, vr, nvr, e->real + b);
    return get ? ((get2_int_fn)fn)(c, vr, nvr, (int *)(e->int32 + b))
               : ((set2_int_fn)fn)(c, vr, nvr, (const int *)(e->int32 + b));
}

static int push(const cosim_loop *s, long long u, int *family) {
    const cosim_exchange *e = &s->in;
    int v3 = s->version[u] == 3;
    for (int f = 0; f < 3; f++) {
        long long x = 3 * u + f, a = e->ent_off[x], z = e->ent_off[x + 1], b = e->buf_off[x];
        if (a == z) continue;
        for (long long i = a; i < z; i++) {
            double v = s->values[e->ent_slot[i]];
            long long at = b + e->ent_buf[i];
            /* integral by the connection rule */
            if (f == 0) e->real[at] = v;
            else if (f == 1) e->int32[at] = (int32_t)v;
            else if (v3) e->boolean[at] = v != 0.0;
            else e->int32[at] = v != 0.0;
        }
        int status = transfer(s, e, u, f, 0);
        if (status > 1) { *family = f; return status; }
    }
    return 0;
}

static int pull(const cosim_loop *s, long long u, int *family) {
    const cosim_exchange *e = &s->out;
    int v3 = s->version[u] == 3;
    for (int f = 0; f < 3; f++) {
        long long x = 3 * u + f, a = e->ent_off[x], z = e->ent_off[x + 1], b = e->buf_off[x];
        if (a == z) continue;
        int status = transfer(s, e, u, f, 1);
        if (status > 1) { *family = f; return status; }
        for (long long i = a; i < z; i++) {
            long long at = b + e->ent_buf[i];
            double v;
            if (f == 0) v = e->real[at];
            else if (f == 1) v = (double)e->int32[at];
            else if (v3) v = e->boolean[at] ? 1.0 : 0.0;
            else v = e->int32[at] != 0 ? 1.0 : 0.0;
            s->values[e->ent_slot[i]] = v;
        }
    }
    return 0;
}

static int do_step(const cosim_loop *s, long long u, double t, double h) {
    void *fn = s->fns[u * N_FNS + DO_STEP];
    if (s->version[u] == 3) {
        /* the flags are not used: the Python port ignores them too (same results) */
        bool event = false, terminate = false, early = false;
        double last = t;
        return ((do_step3_fn)fn)(s->instances[u], t, h, true, &event, &terminate, &early, &last);
    }
    return ((do_step2_fn)fn)(s->instances[u], t, h, 1);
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
            if ((status = do_step(s, u, t, h)) > 1) return fail(out, u, PHASE_STEP, status, 0);
            if ((status = pull(s, u, &family)) > 1) return fail(out, u, PHASE_OUTPUTS, status, family);
        }
    }
    if (s->jacobi) {
        for (long long i = 0; i < s->n_units; i++) {
            long long u = s->order[i];
            if ((status = do_step(s, u, t, h)) > 1) return fail(out, u, PHASE_STEP, status, 0);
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
        double *row = s->data + (k + 1 - s->data_first) * s->n_record;
        for (long long r = 0; r < s->n_record; r++) row[r] = s->values[s->record_slots[r]];
    }
    return k_end - k_begin;
}
