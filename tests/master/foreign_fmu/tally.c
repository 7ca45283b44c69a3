/* tally: a hand-written FMI 2.0 co-simulation FMU, independent of cosim's wrapper.
 *
 * Each doStep(t, h): unless `hold`, y += h * k * u (y -= ... when `negate`); n += inc;
 * flag = (y > 0.5). When |y| exceeds `limit` the step logs why and returns fmi2Error.
 * Value references overlap across types on purpose (in FMI 2.0 they are per type):
 *   Real    0 u (input)   1 y (output)     2 limit (parameter)
 *   Integer 0 n (output)  1 k (parameter)  2 inc (input)
 *   Boolean 0 flag (output) 1 negate (parameter, start false) 2 hold (input)
 * Outputs (vr 1 Real, vr 0 Integer and Boolean) cannot be set.
 */
#include <math.h>
#include <stdlib.h>
#include "fmi2Functions.h"

typedef struct {
    fmi2CallbackFunctions cb;
    char name[64];
    fmi2Real r[3];
    fmi2Integer i[3];
    fmi2Boolean b[3];
} Tally;

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type kind, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean log) {
    Tally *s;
    int j;
    (void)guid; (void)res; (void)visible; (void)log;
    if (kind != fmi2CoSimulation || !(s = (Tally *)calloc(1, sizeof(Tally)))) return NULL;
    s->cb = *cb;
    for (j = 0; j < 63 && name[j]; j++) s->name[j] = name[j];
    s->r[2] = 100.0;
    s->i[1] = 2;
    s->i[2] = 1;
    return s;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] > 2) return fmi2Error; v[j] = ((Tally *)c)->r[vr[j]]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] > 2) return fmi2Error; v[j] = ((Tally *)c)->i[vr[j]]; }
    return fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] > 2) return fmi2Error; v[j] = ((Tally *)c)->b[vr[j]]; }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] > 2 || vr[j] == 1) return fmi2Error; ((Tally *)c)->r[vr[j]] = v[j]; }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] > 2 || vr[j] == 0) return fmi2Error; ((Tally *)c)->i[vr[j]] = v[j]; }
    return fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] > 2 || vr[j] == 0) return fmi2Error; ((Tally *)c)->b[vr[j]] = v[j]; }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_rollback) {
    Tally *s = (Tally *)c;
    (void)no_rollback;
    if (!s->b[2]) s->r[1] = s->b[1] ? s->r[1] - h * s->i[1] * s->r[0] : s->r[1] + h * s->i[1] * s->r[0];
    s->i[0] += s->i[2];
    s->b[0] = s->r[1] > 0.5;
    if (fabs(s->r[1]) > s->r[2]) {
        s->cb.logger(s->cb.componentEnvironment, s->name, fmi2Error, "logStatusError",
                     "y = %g exceeds limit %g after the step from t = %g s", s->r[1], s->r[2], t);
        return fmi2Error;
    }
    return fmi2OK;
}

/* Everything else: trivially fine, or not supported. */
#define OK_(decl) decl { return fmi2OK; }
#define NO_(decl) decl { return fmi2Error; }
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
OK_(fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String k[]))
OK_(fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_on, fmi2Real tol, fmi2Real t0, fmi2Boolean stop_on, fmi2Real stop))
OK_(fmi2Status fmi2EnterInitializationMode(fmi2Component c))
OK_(fmi2Status fmi2ExitInitializationMode(fmi2Component c))
OK_(fmi2Status fmi2Terminate(fmi2Component c))
NO_(fmi2Status fmi2Reset(fmi2Component c))
NO_(fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]))
NO_(fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]))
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
NO_(fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v))
NO_(fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v))
NO_(fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v))
NO_(fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v))
