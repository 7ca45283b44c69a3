/* skeleton.h: the FMI 2.0 Co-Simulation plumbing shared by the hand-written test FMUs
 * (stairs.c, label.c, gear.c, decay.c, pulse.c); independent of cosim's wrapper.
 *
 * Each FMU keeps its variables in arrays indexed by value reference (per type, as
 * FMI 2.0 allows) and defines, before including this file:
 *   N_REAL, N_INTEGER, N_BOOLEAN, N_STRING  sizes of the arrays
 *   SET_REAL, SET_INTEGER, SET_BOOLEAN, SET_STRING  bit masks of the settable vrs
 *   static void start(Model *m)              start values
 *   static fmi2Status step(Model *m, fmi2Real t, fmi2Real h)   one doStep
 *   static int refuse_integer(Model *m, fmi2ValueReference vr, fmi2Integer v)
 *                                            nonzero: fmi2SetInteger logs and fails
 *   static void calculate(Model *m)         outputs from the start values (at
 *                                            fmi2ExitInitializationMode)
 * A step may end the simulation: set m->terminated and m->time, return fmi2Discard.
 */
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

typedef struct Model {
    fmi2CallbackFunctions cb;
    char name[64];
    fmi2Real time;                 /* the time the FMU has reached (s) */
    int terminated;                /* the FMU asked to end the simulation */
    fmi2Real r[N_REAL + 1];
    fmi2Integer i[N_INTEGER + 1];
    fmi2Boolean b[N_BOOLEAN + 1];
    char s[N_STRING + 1][128];
} Model;

static void start(Model *m);
static fmi2Status step(Model *m, fmi2Real t, fmi2Real h);
static int refuse_integer(Model *m, fmi2ValueReference vr, fmi2Integer v);
static void calculate(Model *m);

#define LOG(m, status, ...) (m)->cb.logger((m)->cb.componentEnvironment, (m)->name, status, "log", __VA_ARGS__)
#define SETTABLE(mask, vr) (((mask) >> (vr)) & 1u)

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type kind, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean log) {
    Model *m;
    (void)guid; (void)res; (void)visible; (void)log;
    if (kind != fmi2CoSimulation || !(m = (Model *)calloc(1, sizeof(Model)))) return NULL;
    m->cb = *cb;
    strncpy(m->name, name, sizeof m->name - 1);
    start(m);
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_on, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean stop_on, fmi2Real stop) {
    (void)tol_on; (void)tol; (void)stop_on; (void)stop;
    ((Model *)c)->time = t0;
    return fmi2OK;
}

#define GETTER(T, F, N)                                                                   \
    fmi2Status fmi2Get##F(fmi2Component c, const fmi2ValueReference vr[], size_t n, T v[]) { \
        size_t j;                                                                         \
        for (j = 0; j < n; j++) { if (vr[j] >= N) return fmi2Error; v[j] = ((Model *)c)->F##_(vr[j]); } \
        return fmi2OK;                                                                    \
    }
#define Real_(k) r[k]
#define Integer_(k) i[k]
#define Boolean_(k) b[k]
#define String_(k) s[k]
GETTER(fmi2Real, Real, N_REAL)
GETTER(fmi2Integer, Integer, N_INTEGER)
GETTER(fmi2Boolean, Boolean, N_BOOLEAN)
GETTER(fmi2String, String, N_STRING)

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    size_t j;
    for (j = 0; j < n; j++) {
        if (vr[j] >= N_REAL || !SETTABLE(SET_REAL, vr[j])) return fmi2Error;
        ((Model *)c)->r[vr[j]] = v[j];
    }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    size_t j;
    for (j = 0; j < n; j++) {
        if (vr[j] >= N_INTEGER || !SETTABLE(SET_INTEGER, vr[j])) return fmi2Error;
        if (refuse_integer((Model *)c, vr[j], v[j])) return fmi2Error;
        ((Model *)c)->i[vr[j]] = v[j];
    }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    size_t j;
    for (j = 0; j < n; j++) {
        if (vr[j] >= N_BOOLEAN || !SETTABLE(SET_BOOLEAN, vr[j])) return fmi2Error;
        ((Model *)c)->b[vr[j]] = v[j];
    }
    return fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    size_t j;
    for (j = 0; j < n; j++) {
        if (vr[j] >= N_STRING || !SETTABLE(SET_STRING, vr[j]) || !v[j]) return fmi2Error;
        strncpy(((Model *)c)->s[vr[j]], v[j], 127);
        ((Model *)c)->s[vr[j]][127] = 0;
    }
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    calculate((Model *)c);
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_rollback) {
    Model *m = (Model *)c;
    (void)no_rollback;
    if (m->terminated) {
        LOG(m, fmi2Error, "doStep after the simulation ended at t = %g s", m->time);
        return fmi2Error;
    }
    return step(m, t, h);
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    if (k != fmi2Terminated) return fmi2Discard;
    *v = ((Model *)c)->terminated ? fmi2True : fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    if (k != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Model *)c)->time;
    return fmi2OK;
}

/* Everything else: trivially fine, or not supported. */
#define OK_(decl) decl { return fmi2OK; }
#define NO_(decl) decl { return fmi2Error; }
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
OK_(fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String k[]))
OK_(fmi2Status fmi2EnterInitializationMode(fmi2Component c))
OK_(fmi2Status fmi2Terminate(fmi2Component c))
NO_(fmi2Status fmi2Reset(fmi2Component c))
NO_(fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s))
NO_(fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s))
NO_(fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s))
NO_(fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n))
NO_(fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n))
NO_(fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s))
NO_(fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference a[], size_t na, const fmi2ValueReference b[], size_t nb, const fmi2Real dv[], fmi2Real df[]))
NO_(fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]))
NO_(fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]))
NO_(fmi2Status fmi2CancelStep(fmi2Component c))
NO_(fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v))
NO_(fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v))
NO_(fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v))
