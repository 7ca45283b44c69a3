/* Fuzz-like host for a cosim FMU binary (used by test_fuzz.py): a bounded, seeded random
 * sequence of fmi2 calls with valid and invalid arguments (NULL pointers, unknown value
 * references, NaN/inf/huge values, calls out of sequence, truncated / corrupted / foreign
 * FMU states). It asserts, after every call:
 *   - the status is fmi2OK or fmi2Error (the wrapper returns nothing else);
 *   - fmi2Error with an instance comes with an error message logged during the call, and
 *     fmi2OK with none; every message is a valid format (a lone '%' would not be);
 *   - what must be refused is refused (wrong guid/type/callbacks, corrupted or truncated
 *     bytes, a state of the other interface type) and what must work works.
 * At the end all states and instances are freed and every block allocated through the
 * callbacks must have been freed. Crashes and memory errors are the sanitizer's job.
 *
 * usage: fmi2_fuzz LIB GUID SEED CALLS N_VARIABLES NX SECONDS
 * prints "calls N ok K error E leaked L" and one "fn NAME ok K error E" line per function.
 */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"

#define N_INST 3
#define N_STATES 4
#define MAXN 16

/* -- random numbers (xorshift64*) ---------------------------------------------------- */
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

/* -- host callbacks ------------------------------------------------------------------ */
static long live_blocks;
static void *counting_calloc(size_t n, size_t size) {
    void *p = calloc(n, size);
    if (p) live_blocks++;
    return p;
}
static void counting_free(void *p) {
    if (!p) return;
    live_blocks--;
    free(p);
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

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    const char *s;
    (void)env;
    n_messages++;
    if (status == fmi2Error || status == fmi2Discard) n_errors_logged++;
    if (!name || !category || !message) {
        fail_check("logger called with a NULL string");
        return;
    }
    for (s = message; *s; s++) { /* the message is a format string: '%' comes as "%%" */
        if (*s != '%') continue;
        if (s[1] != '%') fail_check("unescaped %% in message: %s", message);
        else s++;
    }
}

static const fmi2CallbackFunctions callbacks = {logger, counting_calloc, counting_free, NULL,
                                                NULL};

/* -- the FMU's functions ------------------------------------------------------------- */
#define FMI2_FUNCTIONS(X)                                                                  \
    X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetDebugLogging) X(fmi2SetupExperiment)    \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate)          \
    X(fmi2Reset) X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString)       \
    X(fmi2SetReal) X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString)                    \
    X(fmi2GetFMUstate) X(fmi2SetFMUstate) X(fmi2FreeFMUstate)                              \
    X(fmi2SerializedFMUstateSize) X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate)      \
    X(fmi2GetDirectionalDerivative) X(fmi2DoStep) X(fmi2CancelStep)                        \
    X(fmi2SetRealInputDerivatives) X(fmi2GetRealOutputDerivatives) X(fmi2GetStatus)        \
    X(fmi2GetRealStatus) X(fmi2GetIntegerStatus) X(fmi2GetBooleanStatus)                   \
    X(fmi2GetStringStatus) X(fmi2EnterEventMode) X(fmi2NewDiscreteStates)                  \
    X(fmi2EnterContinuousTimeMode) X(fmi2CompletedIntegratorStep) X(fmi2SetTime)           \
    X(fmi2SetContinuousStates) X(fmi2GetDerivatives) X(fmi2GetEventIndicators)             \
    X(fmi2GetContinuousStates) X(fmi2GetNominalsOfContinuousStates)

#define DECLARE(f) static f##TYPE *p_##f;
FMI2_FUNCTIONS(DECLARE)
#define NAME(f) #f,
static const char *names[] = {FMI2_FUNCTIONS(NAME)};
#define N_FUNCTIONS ((int)(sizeof names / sizeof names[0]))
static long ok_count[N_FUNCTIONS], error_count[N_FUNCTIONS];

static int index_of(const char *fn) {
    int k;
    for (k = 0; k < N_FUNCTIONS; k++)
        if (strcmp(names[k], fn) == 0) return k;
    return 0;
}

/* -- fuzz state ------------------------------------------------------------------------ */
static const char *guid;
static unsigned n_variables;
static int nx;
static fmi2Component inst[N_INST];
static fmi2Type inst_type[N_INST];
static fmi2FMUstate states[N_STATES];
static fmi2Type state_type[N_STATES];
static fmi2Byte *blob;          /* a serialised state ... */
static size_t blob_size;
static fmi2Type blob_type;      /* ... of an instance of this type */
static unsigned char foreign[256]; /* random bytes posing as an FMU state */

/* Checks the status of one call; expect: -1 any, else the required status. */
static fmi2Status check(const char *fn, fmi2Status st, int with_instance, long errors_before,
                        int expect) {
    int k = index_of(fn);
    current_call = fn;
    if (st != fmi2OK && st != fmi2Error) fail_check("status %d", (int)st);
    if (st == fmi2OK) ok_count[k]++;
    else error_count[k]++;
    if (with_instance && st == fmi2Error && n_errors_logged == errors_before)
        fail_check("fmi2Error without a logged error message");
    if (st == fmi2OK && n_errors_logged != errors_before)
        fail_check("fmi2OK but an error message was logged");
    if (expect >= 0 && (int)st != expect) fail_check("status %d, expected %d", (int)st, expect);
    return st;
}

#define CALL(expect, f, comp, ...)                                                         \
    do {                                                                                  \
        fmi2Component comp_ = (comp);                                                     \
        long before_ = n_errors_logged;                                                   \
        last = check(#f, p_##f(comp_, __VA_ARGS__), comp_ != NULL, before_, (expect));    \
    } while (0)
#define CALL0(expect, f, comp)                                                             \
    do {                                                                                  \
        fmi2Component comp_ = (comp);                                                     \
        long before_ = n_errors_logged;                                                   \
        last = check(#f, p_##f(comp_), comp_ != NULL, before_, (expect));                 \
    } while (0)

static fmi2Status last;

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

static fmi2ValueReference rand_vr(void) {
    int r = pick(20);
    if (r == 0) return n_variables;
    if (r == 1) return 0xffffffffu;
    if (r == 2) return (fmi2ValueReference)rnd();
    return (fmi2ValueReference)pick((int)n_variables);
}

static size_t rand_n(void) {
    static const size_t ns[] = {0, 1, 1, 2, 3, 4, 8, MAXN};
    return ns[pick(8)];
}

static int live_slot(void);

/* Mostly a live instance; sometimes an empty slot or NULL. */
static fmi2Component rand_inst(int *slot) {
    int k = chance(90) ? live_slot() : -1;
    if (k < 0) k = pick(N_INST);
    *slot = k;
    if (chance(3)) return NULL;
    return inst[k];
}

/* Some live instance (or NULL). */
static int live_slot(void) {
    int k, start = pick(N_INST);
    for (k = 0; k < N_INST; k++)
        if (inst[(start + k) % N_INST]) return (start + k) % N_INST;
    return -1;
}

static void instantiate(void) {
    int slot = pick(N_INST), variant = pick(12);
    const char *g = guid, *name = "fuzz";
    fmi2Type type = chance(50) ? fmi2CoSimulation : fmi2ModelExchange;
    fmi2CallbackFunctions cb = callbacks;
    const fmi2CallbackFunctions *pcb = &cb;
    int must_fail = 1, can_log = 1;
    long before = n_errors_logged;
    fmi2Component c;
    if (inst[slot]) return;
    switch (variant) {
    case 0: g = "{not-the-guid}"; break;
    case 1: g = NULL; break;
    case 2: type = (fmi2Type)7; break;
    case 3: cb.logger = NULL; can_log = 0; break;
    case 4: pcb = NULL; can_log = 0; break;
    case 5: name = NULL; break;
    case 6: name = " "; break;
    case 7: cb.freeMemory = NULL; break;
    default: must_fail = 0;
    }
    current_call = "fmi2Instantiate";
    c = p_fmi2Instantiate(name, type, g, chance(50) ? NULL : "file:///nonexistent", pcb,
                          fmi2False, chance(20));
    if (c) ok_count[0]++;
    else error_count[0]++;
    if (c && must_fail) fail_check("variant %d was accepted", variant);
    if (!c && !must_fail && type == fmi2CoSimulation) fail_check("valid instantiation refused");
    if (!c && can_log && n_errors_logged == before) fail_check("refused without a message");
    if (c) {
        inst[slot] = c;
        inst_type[slot] = type;
    }
}

static void free_state_slot(fmi2Component c, int k) {
    long before = n_errors_logged;
    last = check("fmi2FreeFMUstate", p_fmi2FreeFMUstate(c, &states[k]), 1, before, fmi2OK);
    if (states[k]) fail_check("state not cleared");
}

static void one_call(double *h_last) {
    fmi2ValueReference vr[MAXN], vr2[MAXN];
    fmi2Real real[MAXN], real2[MAXN];
    fmi2Integer integer[MAXN];
    fmi2Boolean boolean[MAXN], b1, b2;
    fmi2String strings[MAXN];
    fmi2EventInfo info;
    fmi2Status status;
    size_t n = rand_n(), n2 = rand_n(), i, size;
    int slot, k = pick(N_STATES), op = pick(56);
    fmi2Component c = rand_inst(&slot);
    for (i = 0; i < MAXN; i++) {
        vr[i] = rand_vr();
        vr2[i] = rand_vr();
        real[i] = rand_real();
        real2[i] = rand_real();
        integer[i] = chance(80) ? pick(5) - 2 : (fmi2Integer)rnd();
        boolean[i] = (fmi2Boolean)pick(2);
        strings[i] = "x";
    }
    switch (op) {
    case 0: case 1: instantiate(); break;
    case 2:
        if (!chance(25)) break;
        if (c) { /* its FMU states stay: they are freed through another instance */
            p_fmi2FreeInstance(c);
            inst[slot] = NULL;
        } else {
            p_fmi2FreeInstance(NULL);
        }
        break;
    case 3: {
        const char *cats[3] = {"logCalls", "logStatusError", "logNoSuchThing"};
        size_t nc = (size_t)pick(4);
        CALL(-1, fmi2SetDebugLogging, c, (fmi2Boolean)pick(2), nc, chance(10) ? NULL : cats);
        break;
    }
    case 4: case 5:
        CALL(-1, fmi2SetupExperiment, c, pick(2), 1e-6, chance(90) ? 0.0 : rand_real(),
             pick(2), chance(50) ? 10.0 : rand_real());
        break;
    case 6: case 7: CALL0(-1, fmi2EnterInitializationMode, c); break;
    case 8: case 9: CALL0(-1, fmi2ExitInitializationMode, c); break;
    case 10: CALL0(-1, fmi2Terminate, c); break;
    case 11: CALL0(-1, fmi2Reset, c); break;
    case 12: CALL(-1, fmi2GetReal, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : real); break;
    case 13:
        CALL(-1, fmi2GetInteger, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : integer);
        break;
    case 14: CALL(-1, fmi2GetBoolean, c, vr, n, boolean); break;
    case 15: CALL(-1, fmi2GetString, c, vr, n, strings); break;
    case 16: case 17:
        CALL(-1, fmi2SetReal, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : real);
        break;
    case 18:
        CALL(-1, fmi2SetInteger, c, chance(5) ? NULL : vr, n, chance(5) ? NULL : integer);
        break;
    case 19: CALL(-1, fmi2SetBoolean, c, vr, n, boolean); break;
    case 20: CALL(-1, fmi2SetString, c, vr, n, strings); break;
    case 21: case 22: { /* get a state into a slot (new or overwritten) */
        CALL(-1, fmi2GetFMUstate, c, chance(3) ? NULL : &states[k]);
        if (c && last == fmi2OK) state_type[k] = inst_type[slot];
        break;
    }
    case 23: case 24: { /* set: same type must work, the other type must be refused */
        int expect = -1;
        fmi2FMUstate s = states[k];
        if (chance(10)) s = (fmi2FMUstate)foreign;
        else if (c && s) expect = state_type[k] == inst_type[slot] ? fmi2OK : fmi2Error;
        CALL(expect, fmi2SetFMUstate, c, s);
        break;
    }
    case 25: {
        fmi2FMUstate f = (fmi2FMUstate)foreign;
        if (chance(30)) CALL(c ? fmi2Error : -1, fmi2FreeFMUstate, c, &f); /* not freed */
        else if (c) free_state_slot(c, k);
        else CALL(-1, fmi2FreeFMUstate, c, chance(50) ? NULL : &states[k]);
        break;
    }
    case 26:
        CALL(-1, fmi2SerializedFMUstateSize, c, chance(10) ? (fmi2FMUstate)foreign : states[k],
             chance(5) ? NULL : &size);
        break;
    case 27: case 28: { /* serialise a state into the blob */
        size_t want = 0;
        fmi2Byte *buf;
        if (!c || !states[k] || p_fmi2SerializedFMUstateSize(c, states[k], &want) != fmi2OK)
            break;
        buf = (fmi2Byte *)malloc(want + 8);
        size = chance(15) ? want - 1 - (size_t)pick((int)want) : want + (size_t)pick(8);
        CALL(size >= want ? fmi2OK : fmi2Error, fmi2SerializeFMUstate, c, states[k], buf, size);
        if (last == fmi2OK) {
            free(blob);
            blob = buf;
            blob_size = want;
            blob_type = state_type[k];
        } else {
            free(buf);
        }
        break;
    }
    case 29: case 30: { /* deserialise: intact, truncated, corrupted, foreign bytes */
        fmi2Byte *copy;
        int how = pick(6), expect = fmi2Error;
        fmi2FMUstate *target = chance(5) ? NULL : &states[k];
        int null_bytes = chance(3);
        if (!blob) break;
        copy = (fmi2Byte *)malloc(blob_size);
        memcpy(copy, blob, blob_size);
        size = blob_size;
        if (how == 0) size = (size_t)pick((int)blob_size);                  /* truncated */
        else if (how == 1) copy[pick((int)blob_size)] ^= (fmi2Byte)(1 + pick(255)); /* flip */
        else if (how == 2) memcpy(copy, foreign, blob_size < 256 ? blob_size : 256);
        else if (c && target && !null_bytes && inst_type[slot] == blob_type) expect = fmi2OK;
        if (!c) expect = -1;
        CALL(expect, fmi2DeSerializeFMUstate, c, null_bytes ? NULL : copy, size, target);
        if (c && last == fmi2OK) state_type[k] = blob_type;
        free(copy);
        break;
    }
    case 31: case 32:
        CALL(-1, fmi2GetDirectionalDerivative, c, chance(5) ? NULL : vr, n,
             chance(5) ? NULL : vr2, n2, chance(5) ? NULL : real2, chance(5) ? NULL : real);
        break;
    case 33: case 34: case 35: case 36: { /* step at the FMU time, mostly with a valid h */
        static const double hs[] = {1e-3, 1e-3, 1e-3, 1e-4, 5e-3, 0.02, 0.0, -1e-3, 1e-300,
                                    1e300, NAN, INFINITY};
        fmi2Real t = 0.0;
        double h = hs[pick(12)];
        if (c && inst_type[slot] == fmi2CoSimulation)
            p_fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &t);
        if (chance(5)) t += uniform(-1.0, 1.0);
        CALL(-1, fmi2DoStep, c, t, h, pick(2));
        *h_last = h;
        break;
    }
    case 37: CALL0(-1, fmi2CancelStep, c); break;
    case 38: {
        fmi2StatusKind kind = (fmi2StatusKind)(chance(90) ? pick(4) : 99);
        switch (pick(5)) {
        case 0: CALL(-1, fmi2GetStatus, c, kind, chance(10) ? NULL : &status); break;
        case 1: CALL(-1, fmi2GetRealStatus, c, kind, chance(10) ? NULL : real); break;
        case 2: CALL(-1, fmi2GetIntegerStatus, c, kind, chance(10) ? NULL : integer); break;
        case 3: CALL(-1, fmi2GetBooleanStatus, c, kind, chance(10) ? NULL : &b1); break;
        default: CALL(-1, fmi2GetStringStatus, c, kind, chance(10) ? NULL : strings); break;
        }
        break;
    }
    case 39:
        if (pick(2)) CALL(-1, fmi2SetRealInputDerivatives, c, vr, n, integer, real);
        else CALL(-1, fmi2GetRealOutputDerivatives, c, vr, n, integer, real);
        break;
    case 40: CALL0(-1, fmi2EnterEventMode, c); break;
    case 41: CALL(-1, fmi2NewDiscreteStates, c, chance(10) ? NULL : &info); break;
    case 42: CALL0(-1, fmi2EnterContinuousTimeMode, c); break;
    case 43:
        CALL(-1, fmi2CompletedIntegratorStep, c, pick(2), chance(10) ? NULL : &b1,
             chance(10) ? NULL : &b2);
        break;
    case 44: CALL(-1, fmi2SetTime, c, chance(80) ? uniform(0.0, 1.0) : rand_real()); break;
    case 45: {
        size_t m = chance(80) ? (size_t)nx : n;
        for (i = 0; i < MAXN; i++) real2[i] = chance(95) ? uniform(-1.0, 1.0) : rand_real();
        CALL(-1, fmi2SetContinuousStates, c, chance(5) ? NULL : real2, m);
        break;
    }
    case 46: {
        size_t m = chance(80) ? (size_t)nx : n;
        switch (pick(4)) {
        case 0: CALL(-1, fmi2GetDerivatives, c, chance(5) ? NULL : real, m); break;
        case 1: CALL(-1, fmi2GetEventIndicators, c, chance(5) ? NULL : real, m); break;
        case 2: CALL(-1, fmi2GetContinuousStates, c, chance(5) ? NULL : real, m); break;
        default: CALL(-1, fmi2GetNominalsOfContinuousStates, c, chance(5) ? NULL : real, m);
        }
        break;
    }
    default: /* the normal sequence, so that the machine gets going */
        if (!c) break;
        p_fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        p_fmi2EnterInitializationMode(c);
        p_fmi2ExitInitializationMode(c);
        if (inst_type[slot] == fmi2ModelExchange) {
            p_fmi2NewDiscreteStates(c, &info);
            p_fmi2EnterContinuousTimeMode(c);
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
    double limit, start, h_last = 0.0;
    int j;
    if (argc != 8) {
        fprintf(stderr, "usage: %s LIB GUID SEED CALLS N_VARIABLES NX SECONDS\n", argv[0]);
        return 1;
    }
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    FMI2_FUNCTIONS(LOAD)
    guid = argv[2];
    rng_state = strtoull(argv[3], NULL, 10) * 0x9E3779B97F4A7C15ULL + 1;
    calls = atol(argv[4]);
    n_variables = (unsigned)atoi(argv[5]);
    nx = atoi(argv[6]);
    limit = atof(argv[7]);
    for (j = 0; j < 256; j++) foreign[j] = (unsigned char)rnd();
    start = seconds();
    for (k = 0; k < calls; k++) {
        one_call(&h_last);
        if (k % 64 == 0 && seconds() - start > limit) { k++; break; }
    }
    /* clean up: free the states through a live instance, then every instance */
    j = live_slot();
    if (j < 0) {
        inst[0] = p_fmi2Instantiate("cleanup", fmi2CoSimulation, guid, NULL, &callbacks,
                                    fmi2False, fmi2False);
        j = 0;
        if (!inst[0]) fail_check("cannot instantiate for the cleanup");
    }
    for (int s = 0; s < N_STATES; s++)
        if (states[s] && inst[j]) free_state_slot(inst[j], s);
    for (j = 0; j < N_INST; j++)
        if (inst[j]) p_fmi2FreeInstance(inst[j]);
    free(blob);
    dlclose(lib);
    for (j = 0; j < N_FUNCTIONS; j++) {
        total_ok += ok_count[j];
        total_error += error_count[j];
    }
    printf("calls %ld ok %ld error %ld leaked %ld messages %ld failures %d\n", k, total_ok,
           total_error, live_blocks, n_messages, failures);
    for (j = 0; j < N_FUNCTIONS; j++)
        printf("fn %s ok %ld error %ld\n", names[j], ok_count[j], error_count[j]);
    if (live_blocks != 0) fprintf(stderr, "FAIL: %ld blocks not freed\n", live_blocks);
    return failures || live_blocks ? 3 : 0;
}
