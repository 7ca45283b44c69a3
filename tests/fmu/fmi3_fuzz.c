/* Fuzz-like host for a cosim FMI 3.0 FMU binary (used by test_fuzz3.py), the FMI 3.0
 * mirror of fmi2_fuzz.c: a bounded, seeded random sequence of calls to every fmi3
 * function with valid and invalid arguments (NULL pointers, unknown value references,
 * wrong array sizes, NaN/inf/huge values, calls out of sequence, truncated / corrupted /
 * foreign FMU states, instantiation variants). It asserts, after every call:
 *   - the status is fmi3OK or fmi3Error (the wrapper returns nothing else);
 *   - fmi3Error with an instance comes with an error message logged during the call, and
 *     fmi3OK with none;
 *   - what must be refused is refused (wrong token, event mode, Scheduled Execution,
 *     corrupted or truncated bytes, a state of the other interface type) and what must
 *     work works.
 * FMI 3.0 has no memory callbacks: leaks are the sanitizer's (LeakSanitizer) job, as are
 * crashes and memory errors.
 *
 * usage: fmi3_fuzz LIB TOKEN SEED CALLS COUNTS NX SECONDS
 *   COUNTS: the element count of each value reference, comma-separated ("1,1,22,...")
 * prints "calls N ok K error E messages M failures F" and "fn NAME ok K error E" lines.
 */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi3Functions.h"

#define N_INST 3
#define N_STATES 4
#define MAXN 8
#define MAXV 512 /* value buffers: more than any FMU here has elements */

static unsigned long long rng_state;
static unsigned long long rnd(void) {
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return rng_state * 2685821657736338717ULL;
}
static int pick(int n) { return (int)(rnd() % (unsigned long long)n); }
static int chance(int percent) { return pick(100) < percent; }
static double uniform(double a, double b) {
    return a + (b - a) * (double)(rnd() >> 11) / 9007199254740992.0;
}

static long n_messages, n_errors_logged;
static int failures;
static const char *current_call = "";

static void fail_check(const char *fmt, ...) {
    va_list ap;
    failures++;
    fprintf(stderr, "FAIL in %s: ", current_call);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    (void)env;
    n_messages++;
    if (status == fmi3Error || status == fmi3Discard) n_errors_logged++;
    if (!category || !message) fail_check("logger called with a NULL string");
}

#define FMI3_FUNCTIONS(X)                                                                    \
    X(fmi3InstantiateModelExchange) X(fmi3InstantiateCoSimulation)                           \
    X(fmi3InstantiateScheduledExecution) X(fmi3FreeInstance) X(fmi3SetDebugLogging)          \
    X(fmi3EnterInitializationMode) X(fmi3ExitInitializationMode) X(fmi3EnterEventMode)      \
    X(fmi3Terminate) X(fmi3Reset) X(fmi3GetFloat32) X(fmi3GetFloat64) X(fmi3GetInt8)        \
    X(fmi3GetUInt8) X(fmi3GetInt16) X(fmi3GetUInt16) X(fmi3GetInt32) X(fmi3GetUInt32)       \
    X(fmi3GetInt64) X(fmi3GetUInt64) X(fmi3GetBoolean) X(fmi3GetString) X(fmi3GetBinary)    \
    X(fmi3GetClock) X(fmi3SetFloat32) X(fmi3SetFloat64) X(fmi3SetInt8) X(fmi3SetUInt8)      \
    X(fmi3SetInt16) X(fmi3SetUInt16) X(fmi3SetInt32) X(fmi3SetUInt32) X(fmi3SetInt64)       \
    X(fmi3SetUInt64) X(fmi3SetBoolean) X(fmi3SetString) X(fmi3SetBinary) X(fmi3SetClock)    \
    X(fmi3GetNumberOfVariableDependencies) X(fmi3GetVariableDependencies)                    \
    X(fmi3GetFMUState) X(fmi3SetFMUState) X(fmi3FreeFMUState) X(fmi3SerializedFMUStateSize) \
    X(fmi3SerializeFMUState) X(fmi3DeserializeFMUState) X(fmi3GetDirectionalDerivative)     \
    X(fmi3GetAdjointDerivative) X(fmi3EnterConfigurationMode) X(fmi3ExitConfigurationMode)  \
    X(fmi3GetIntervalDecimal) X(fmi3GetIntervalFraction) X(fmi3GetShiftDecimal)             \
    X(fmi3GetShiftFraction) X(fmi3SetIntervalDecimal) X(fmi3SetIntervalFraction)            \
    X(fmi3SetShiftDecimal) X(fmi3SetShiftFraction) X(fmi3EvaluateDiscreteStates)            \
    X(fmi3UpdateDiscreteStates) X(fmi3EnterContinuousTimeMode)                               \
    X(fmi3CompletedIntegratorStep) X(fmi3SetTime) X(fmi3SetContinuousStates)                \
    X(fmi3GetContinuousStateDerivatives) X(fmi3GetEventIndicators)                           \
    X(fmi3GetContinuousStates) X(fmi3GetNominalsOfContinuousStates)                          \
    X(fmi3GetNumberOfEventIndicators) X(fmi3GetNumberOfContinuousStates)                     \
    X(fmi3EnterStepMode) X(fmi3GetOutputDerivatives) X(fmi3DoStep)                           \
    X(fmi3ActivateModelPartition) X(fmi3GetVersion)

#define DECLARE(f) static f##TYPE *p_##f;
FMI3_FUNCTIONS(DECLARE)
#define NAME(f) #f,
static const char *names[] = {FMI3_FUNCTIONS(NAME)};
#define N_FUNCTIONS ((int)(sizeof names / sizeof names[0]))
static long ok_count[N_FUNCTIONS], error_count[N_FUNCTIONS];

static int index_of(const char *fn) {
    int k;
    for (k = 0; k < N_FUNCTIONS; k++)
        if (strcmp(names[k], fn) == 0) return k;
    return 0;
}

static const char *token;
static unsigned n_variables;
static int counts[4096];
static int nx;
static fmi3Instance inst[N_INST];
static int inst_me[N_INST];
static fmi3FMUState states[N_STATES];
static int state_me[N_STATES];
static fmi3Byte *blob;
static size_t blob_size;
static int blob_me;
static unsigned char foreign[256];
static fmi3Status last;

static fmi3Status check(const char *fn, fmi3Status st, int with_instance, long errors_before,
                        int expect) {
    int k = index_of(fn);
    current_call = fn;
    if (st != fmi3OK && st != fmi3Error) fail_check("status %d", (int)st);
    if (st == fmi3OK) ok_count[k]++;
    else error_count[k]++;
    if (with_instance && st == fmi3Error && n_errors_logged == errors_before)
        fail_check("fmi3Error without a logged error message");
    if (st == fmi3OK && n_errors_logged != errors_before)
        fail_check("fmi3OK but an error message was logged");
    if (expect >= 0 && (int)st != expect) fail_check("status %d, expected %d", (int)st, expect);
    return st;
}

#define CALL(expect, f, comp, ...)                                                         \
    do {                                                                                  \
        fmi3Instance comp_ = (comp);                                                      \
        long before_ = n_errors_logged;                                                   \
        last = check(#f, p_##f(comp_, __VA_ARGS__), comp_ != NULL, before_, (expect));    \
    } while (0)
#define CALL0(expect, f, comp)                                                             \
    do {                                                                                  \
        fmi3Instance comp_ = (comp);                                                      \
        long before_ = n_errors_logged;                                                   \
        last = check(#f, p_##f(comp_), comp_ != NULL, before_, (expect));                 \
    } while (0)

static double rand_real(void) {
    switch (pick(14)) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return 1e300;
    case 4: return -1e300;
    case 5: return 0.0;
    case 6: return 5e-324;
    case 7: return uniform(-100.0, 100.0);
    default: return uniform(-1.0, 1.0);
    }
}

static fmi3ValueReference rand_vr(void) {
    int r = pick(20);
    if (r == 0) return n_variables;
    if (r == 1) return 0xffffffffu;
    if (r == 2) return (fmi3ValueReference)rnd();
    return (fmi3ValueReference)pick((int)n_variables);
}

/* The element count of vr[0..n) (mostly), or a random size. */
static size_t values_of(const fmi3ValueReference *vr, size_t n) {
    size_t i, total = 0;
    if (chance(20)) return (size_t)pick(40);
    for (i = 0; i < n; i++) total += vr[i] < n_variables ? (size_t)counts[vr[i]] : 1;
    return total < MAXV ? total : MAXV;
}

static size_t rand_n(void) {
    static const size_t ns[] = {0, 1, 1, 2, 3, 4, 6, MAXN};
    return ns[pick(8)];
}

static int live_slot(void) {
    int k, start = pick(N_INST);
    for (k = 0; k < N_INST; k++)
        if (inst[(start + k) % N_INST]) return (start + k) % N_INST;
    return -1;
}

static fmi3Instance rand_inst(int *slot) {
    int k = chance(90) ? live_slot() : -1;
    if (k < 0) k = pick(N_INST);
    *slot = k;
    if (chance(3)) return NULL;
    return inst[k];
}

static void instantiate(void) {
    int slot = pick(N_INST), variant = pick(12), me = chance(50), must_fail = 1;
    const char *t = token, *name = "fuzz";
    fmi3Boolean event_mode = fmi3False;
    fmi3ValueReference required[1] = {0};
    size_t n_required = 0;
    fmi3LogMessageCallback log = logger;
    long before = n_errors_logged;
    fmi3Instance c;
    const char *fn = me ? "fmi3InstantiateModelExchange" : "fmi3InstantiateCoSimulation";
    if (inst[slot]) return;
    switch (variant) {
    case 0: t = "{not-the-token}"; break;
    case 1: t = NULL; break;
    case 2: name = NULL; break;
    case 3: name = " "; break;
    case 4: event_mode = fmi3True; me = 0; fn = "fmi3InstantiateCoSimulation"; break;
    case 5: n_required = 1; me = 0; fn = "fmi3InstantiateCoSimulation"; break;
    case 6: { /* Scheduled Execution: never provided */
        current_call = "fmi3InstantiateScheduledExecution";
        c = p_fmi3InstantiateScheduledExecution(name, t, NULL, fmi3False, fmi3False, NULL,
                                                logger, NULL, NULL, NULL);
        if (c) fail_check("Scheduled Execution instantiated");
        else error_count[index_of(current_call)]++;
        if (n_errors_logged == before) fail_check("refused without a message");
        return;
    }
    case 7: log = NULL; must_fail = 0; break; /* allowed: no messages */
    default: must_fail = 0;
    }
    current_call = fn;
    c = me ? p_fmi3InstantiateModelExchange(name, t, chance(50) ? NULL : "file:///x", fmi3False,
                                            (fmi3Boolean)chance(20), NULL, log)
           : p_fmi3InstantiateCoSimulation(name, t, NULL, fmi3False, (fmi3Boolean)chance(20),
                                           event_mode, (fmi3Boolean)pick(2), required, n_required,
                                           NULL, log, NULL);
    if (c) ok_count[index_of(fn)]++;
    else error_count[index_of(fn)]++;
    if (c && must_fail) fail_check("variant %d was accepted", variant);
    if (!c && !must_fail && !me && log) fail_check("valid instantiation refused");
    if (!c && log && n_errors_logged == before) fail_check("refused without a message");
    if (c && !log) { /* no logger: errors could not be checked; use it no further */
        p_fmi3FreeInstance(c);
        return;
    }
    if (c) {
        inst[slot] = c;
        inst_me[slot] = me;
    }
}

static void free_state_slot(fmi3Instance c, int k) {
    long before = n_errors_logged;
    last = check("fmi3FreeFMUState", p_fmi3FreeFMUState(c, &states[k]), 1, before, fmi3OK);
    if (states[k]) fail_check("state not cleared");
}

static void one_call(void) {
    fmi3ValueReference vr[MAXN], vr2[MAXN];
    static fmi3Float64 real[MAXV], real2[MAXV];
    static fmi3Int32 int32[MAXV];
    static fmi3Boolean boolean[MAXV];
    static fmi3UInt64 u64[MAXV];
    static fmi3String strings[MAXV];
    static fmi3Binary binaries[MAXV];
    static size_t sizes[MAXV];
    static fmi3IntervalQualifier qualifiers[MAXV];
    static fmi3DependencyKind kinds[MAXV];
    fmi3Boolean b[6];
    fmi3Float64 f;
    size_t n = rand_n(), n2 = rand_n(), i, size, nv, nv2;
    int slot, k = pick(N_STATES), op = pick(60);
    fmi3Instance c = rand_inst(&slot);
    for (i = 0; i < MAXN; i++) {
        vr[i] = rand_vr();
        vr2[i] = rand_vr();
    }
    for (i = 0; i < MAXV; i++) {
        real[i] = rand_real();
        real2[i] = rand_real();
        int32[i] = chance(80) ? pick(5) - 2 : (fmi3Int32)rnd();
        boolean[i] = (fmi3Boolean)pick(2);
        strings[i] = "x";
    }
    nv = values_of(vr, n);
    nv2 = values_of(vr2, n2);
    switch (op) {
    case 0: case 1: instantiate(); break;
    case 2:
        if (!chance(25)) break;
        if (c) {
            p_fmi3FreeInstance(c);
            inst[slot] = NULL;
        } else {
            p_fmi3FreeInstance(NULL);
        }
        break;
    case 3: {
        const char *cats[3] = {"logCalls", "logStatusError", "logNoSuchThing"};
        CALL(-1, fmi3SetDebugLogging, c, (fmi3Boolean)pick(2), (size_t)pick(4),
             chance(10) ? NULL : cats);
        break;
    }
    case 4: case 5:
        CALL(-1, fmi3EnterInitializationMode, c, (fmi3Boolean)pick(2), 1e-6,
             chance(90) ? 0.0 : rand_real(), (fmi3Boolean)pick(2), chance(50) ? 10.0 : rand_real());
        break;
    case 6: case 7: CALL0(-1, fmi3ExitInitializationMode, c); break;
    case 8: CALL0(-1, fmi3Terminate, c); break;
    case 9: CALL0(-1, fmi3Reset, c); break;
    case 10: case 11:
        CALL(-1, fmi3GetFloat64, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : real, nv);
        break;
    case 12: CALL(-1, fmi3GetInt32, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : int32, nv); break;
    case 13: case 14:
        CALL(-1, fmi3SetFloat64, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : real, nv);
        break;
    case 15: CALL(-1, fmi3SetInt32, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : int32, nv); break;
    case 16: /* the types without variables */
        switch (pick(12)) {
        case 0: CALL(-1, fmi3GetFloat32, c, vr, n, (fmi3Float32 *)real, nv); break;
        case 1: CALL(-1, fmi3GetInt8, c, vr, n, (fmi3Int8 *)int32, nv); break;
        case 2: CALL(-1, fmi3GetUInt8, c, vr, n, (fmi3UInt8 *)int32, nv); break;
        case 3: CALL(-1, fmi3GetInt16, c, vr, n, (fmi3Int16 *)int32, nv); break;
        case 4: CALL(-1, fmi3GetUInt16, c, vr, n, (fmi3UInt16 *)int32, nv); break;
        case 5: CALL(-1, fmi3GetUInt32, c, vr, n, (fmi3UInt32 *)int32, nv); break;
        case 6: CALL(-1, fmi3GetInt64, c, vr, n, (fmi3Int64 *)u64, nv); break;
        case 7: CALL(-1, fmi3GetUInt64, c, vr, n, u64, nv); break;
        case 8: CALL(-1, fmi3GetBoolean, c, vr, n, boolean, nv); break;
        case 9: CALL(-1, fmi3GetString, c, vr, n, strings, nv); break;
        case 10: CALL(-1, fmi3GetBinary, c, vr, n, sizes, binaries, nv); break;
        default: CALL(-1, fmi3GetClock, c, vr, n, boolean); break;
        }
        break;
    case 17:
        switch (pick(12)) {
        case 0: CALL(-1, fmi3SetFloat32, c, vr, n, (fmi3Float32 *)real, nv); break;
        case 1: CALL(-1, fmi3SetInt8, c, vr, n, (fmi3Int8 *)int32, nv); break;
        case 2: CALL(-1, fmi3SetUInt8, c, vr, n, (fmi3UInt8 *)int32, nv); break;
        case 3: CALL(-1, fmi3SetInt16, c, vr, n, (fmi3Int16 *)int32, nv); break;
        case 4: CALL(-1, fmi3SetUInt16, c, vr, n, (fmi3UInt16 *)int32, nv); break;
        case 5: CALL(-1, fmi3SetUInt32, c, vr, n, (fmi3UInt32 *)int32, nv); break;
        case 6: CALL(-1, fmi3SetInt64, c, vr, n, (fmi3Int64 *)u64, nv); break;
        case 7: CALL(-1, fmi3SetUInt64, c, vr, n, u64, nv); break;
        case 8: CALL(-1, fmi3SetBoolean, c, vr, n, boolean, nv); break;
        case 9: CALL(-1, fmi3SetString, c, vr, n, strings, nv); break;
        case 10: CALL(-1, fmi3SetBinary, c, vr, n, sizes, binaries, nv); break;
        default: CALL(-1, fmi3SetClock, c, vr, n, boolean); break;
        }
        break;
    case 18:
        if (pick(2)) CALL(-1, fmi3GetNumberOfVariableDependencies, c, vr[0], &size);
        else CALL(-1, fmi3GetVariableDependencies, c, vr[0], sizes, vr2, sizes, kinds, n);
        break;
    case 19: case 20:
        CALL(-1, fmi3GetFMUState, c, chance(3) ? NULL : &states[k]);
        if (c && last == fmi3OK) state_me[k] = inst_me[slot];
        break;
    case 21: case 22: {
        int expect = -1;
        fmi3FMUState s = states[k];
        if (chance(10)) s = (fmi3FMUState)foreign;
        else if (c && s) expect = state_me[k] == inst_me[slot] ? fmi3OK : fmi3Error;
        CALL(expect, fmi3SetFMUState, c, s);
        break;
    }
    case 23: {
        fmi3FMUState fs = (fmi3FMUState)foreign;
        if (chance(30)) CALL(c ? fmi3Error : -1, fmi3FreeFMUState, c, &fs);
        else if (c) free_state_slot(c, k);
        else CALL(-1, fmi3FreeFMUState, c, chance(50) ? NULL : &states[k]);
        break;
    }
    case 24:
        CALL(-1, fmi3SerializedFMUStateSize, c, chance(10) ? (fmi3FMUState)foreign : states[k],
             chance(5) ? NULL : &size);
        break;
    case 25: case 26: {
        size_t want = 0;
        fmi3Byte *buf;
        if (!c || !states[k] || p_fmi3SerializedFMUStateSize(c, states[k], &want) != fmi3OK)
            break;
        buf = (fmi3Byte *)malloc(want + 8);
        size = chance(15) ? want - 1 - (size_t)pick((int)want) : want + (size_t)pick(8);
        CALL(size >= want ? fmi3OK : fmi3Error, fmi3SerializeFMUState, c, states[k], buf, size);
        if (last == fmi3OK) {
            free(blob);
            blob = buf;
            blob_size = want;
            blob_me = state_me[k];
        } else {
            free(buf);
        }
        break;
    }
    case 27: case 28: {
        fmi3Byte *copy;
        int how = pick(6), expect = fmi3Error, null_bytes = chance(3);
        fmi3FMUState *target = chance(5) ? NULL : &states[k];
        if (!blob) break;
        copy = (fmi3Byte *)malloc(blob_size);
        memcpy(copy, blob, blob_size);
        size = blob_size;
        if (how == 0) size = (size_t)pick((int)blob_size);
        else if (how == 1) copy[pick((int)blob_size)] ^= (fmi3Byte)(1 + pick(255));
        else if (how == 2) memcpy(copy, foreign, blob_size < 256 ? blob_size : 256);
        else if (c && target && !null_bytes && inst_me[slot] == blob_me) expect = fmi3OK;
        if (!c) expect = -1;
        CALL(expect, fmi3DeserializeFMUState, c, null_bytes ? NULL : copy, size, target);
        if (c && last == fmi3OK) state_me[k] = blob_me;
        free(copy);
        break;
    }
    case 29: case 30:
        CALL(-1, fmi3GetDirectionalDerivative, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : vr2,
             n2, chance(5) ? NULL : real2, nv2, chance(5) ? NULL : real, nv);
        break;
    case 31: case 32:
        CALL(-1, fmi3GetAdjointDerivative, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : vr2,
             n2, chance(5) ? NULL : real2, nv, chance(5) ? NULL : real, nv2);
        break;
    case 33:
        switch (pick(10)) {
        case 0: CALL0(-1, fmi3EnterConfigurationMode, c); break;
        case 1: CALL0(-1, fmi3ExitConfigurationMode, c); break;
        case 2: CALL(-1, fmi3GetIntervalDecimal, c, vr, n, real, qualifiers); break;
        case 3: CALL(-1, fmi3GetIntervalFraction, c, vr, n, u64, u64, qualifiers); break;
        case 4: CALL(-1, fmi3GetShiftDecimal, c, vr, n, real); break;
        case 5: CALL(-1, fmi3GetShiftFraction, c, vr, n, u64, u64); break;
        case 6: CALL(-1, fmi3SetIntervalDecimal, c, vr, n, real); break;
        case 7: CALL(-1, fmi3SetIntervalFraction, c, vr, n, u64, u64); break;
        case 8: CALL(-1, fmi3SetShiftDecimal, c, vr, n, real); break;
        default: CALL(-1, fmi3SetShiftFraction, c, vr, n, u64, u64); break;
        }
        break;
    case 34: case 35: case 36: case 37: {
        static const double hs[] = {1e-3, 1e-3, 1e-3, 1e-4, 5e-3, 0.02, 0.0, -1e-3, 1e-300,
                                    1e300, NAN, INFINITY};
        static double t_next[N_INST];
        double h = hs[pick(12)], t = c ? t_next[slot] : 0.0;
        fmi3Boolean *p = chance(5) ? NULL : &b[0];
        if (chance(5)) t += uniform(-1.0, 1.0);
        CALL(-1, fmi3DoStep, c, t, h, (fmi3Boolean)pick(2), p, &b[1], &b[2], &f);
        if (c && p) t_next[slot] = f; /* lastSuccessfulTime: the FMU time */
        break;
    }
    case 38: CALL0(-1, fmi3EnterStepMode, c); break;
    case 39: CALL(-1, fmi3GetOutputDerivatives, c, vr, n, int32, real, nv); break;
    case 40: CALL(-1, fmi3ActivateModelPartition, c, vr[0], 0.0); break;
    case 41: CALL0(-1, fmi3EnterEventMode, c); break;
    case 42: CALL0(-1, fmi3EvaluateDiscreteStates, c); break;
    case 43:
        CALL(-1, fmi3UpdateDiscreteStates, c, chance(10) ? NULL : &b[0], &b[1], &b[2], &b[3],
             &b[4], &f);
        break;
    case 44: CALL0(-1, fmi3EnterContinuousTimeMode, c); break;
    case 45:
        CALL(-1, fmi3CompletedIntegratorStep, c, (fmi3Boolean)pick(2), chance(10) ? NULL : &b[0],
             chance(10) ? NULL : &b[1]);
        break;
    case 46: CALL(-1, fmi3SetTime, c, chance(80) ? uniform(0.0, 1.0) : rand_real()); break;
    case 47: {
        size_t m = chance(80) ? (size_t)nx : n;
        for (i = 0; i < MAXN; i++) real2[i] = chance(95) ? uniform(-1.0, 1.0) : rand_real();
        CALL(-1, fmi3SetContinuousStates, c, chance(5) ? NULL : real2, m);
        break;
    }
    case 48: {
        size_t m = chance(80) ? (size_t)nx : n;
        switch (pick(6)) {
        case 0: CALL(-1, fmi3GetContinuousStateDerivatives, c, chance(5) ? NULL : real, m); break;
        case 1: CALL(-1, fmi3GetEventIndicators, c, chance(5) ? NULL : real, m); break;
        case 2: CALL(-1, fmi3GetContinuousStates, c, chance(5) ? NULL : real, m); break;
        case 3: CALL(-1, fmi3GetNominalsOfContinuousStates, c, chance(5) ? NULL : real, m); break;
        case 4: CALL(-1, fmi3GetNumberOfEventIndicators, c, chance(5) ? NULL : &size); break;
        default: CALL(-1, fmi3GetNumberOfContinuousStates, c, chance(5) ? NULL : &size); break;
        }
        break;
    }
    default: /* the normal sequence, so that the machine gets going */
        if (!c) break;
        p_fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
        p_fmi3ExitInitializationMode(c);
        if (inst_me[slot]) {
            p_fmi3UpdateDiscreteStates(c, &b[0], &b[1], &b[2], &b[3], &b[4], &f);
            p_fmi3EnterContinuousTimeMode(c);
        }
        break;
    }
}

static double seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#define LOAD(f)                                                                           \
    p_##f = (f##TYPE *)dlsym(lib, #f);                                                    \
    if (!p_##f) { fprintf(stderr, "missing %s\n", #f); return 2; }

int main(int argc, char **argv) {
    void *lib;
    long calls, k, total_ok = 0, total_error = 0;
    double limit, start;
    const char *s;
    int j;
    if (argc != 8) {
        fprintf(stderr, "usage: %s LIB TOKEN SEED CALLS COUNTS NX SECONDS\n", argv[0]);
        return 1;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    FMI3_FUNCTIONS(LOAD)
    token = argv[2];
    rng_state = strtoull(argv[3], NULL, 10) * 0x9E3779B97F4A7C15ULL + 1;
    calls = atol(argv[4]);
    for (s = argv[5]; *s && n_variables < 4096; n_variables++) {
        counts[n_variables] = atoi(s);
        while (*s && *s != ',') s++;
        if (*s == ',') s++;
    }
    nx = atoi(argv[6]);
    limit = atof(argv[7]);
    if (strcmp(p_fmi3GetVersion(), "3.0") != 0) fail_check("fmi3GetVersion is not 3.0");
    for (j = 0; j < 256; j++) foreign[j] = (unsigned char)rnd();
    start = seconds();
    for (k = 0; k < calls; k++) {
        one_call();
        if (k % 64 == 0 && seconds() - start > limit) { k++; break; }
    }
    j = live_slot();
    if (j < 0) {
        inst[0] = p_fmi3InstantiateCoSimulation("cleanup", token, NULL, fmi3False, fmi3False,
                                                fmi3False, fmi3False, NULL, 0, NULL, logger, NULL);
        j = 0;
        if (!inst[0]) fail_check("cannot instantiate for the cleanup");
    }
    for (int q = 0; q < N_STATES; q++)
        if (states[q] && inst[j]) free_state_slot(inst[j], q);
    for (j = 0; j < N_INST; j++)
        if (inst[j]) p_fmi3FreeInstance(inst[j]);
    free(blob);
    dlclose(lib);
    for (j = 0; j < N_FUNCTIONS; j++) {
        total_ok += ok_count[j];
        total_error += error_count[j];
    }
    printf("calls %ld ok %ld error %ld messages %ld failures %d\n", k, total_ok, total_error,
           n_messages, failures);
    for (j = 0; j < N_FUNCTIONS; j++)
        printf("fn %s ok %ld error %ld\n", names[j], ok_count[j], error_count[j]);
    return failures ? 3 : 0;
}
