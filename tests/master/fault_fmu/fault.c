/* fault: a hand-written FMI 2.0 co-simulation FMU that misbehaves on purpose.
 *
 * y = t + u after each step. Once a step starts at t >= t_fault, `mode` decides:
 * 0 nothing, 1 a segmentation fault (writes through a null pointer), 2 abort(),
 * 3 an endless loop (a hang). Value references:
 *   Real    0 u (input)   1 y (output)   2 t_fault (parameter, start 1e9)
 *   Integer 0 mode (parameter, start 0)
 */
#include <signal.h>
#include <stdlib.h>
#include "fmi2Functions.h"

typedef struct {
    fmi2Real r[3];
    fmi2Integer mode;
    fmi2Real t;
} Fault;

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type kind, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean log) {
    Fault *s;
    (void)name; (void)guid; (void)res; (void)cb; (void)visible; (void)log;
    if (kind != fmi2CoSimulation || !(s = (Fault *)calloc(1, sizeof(Fault)))) return NULL;
    s->r[2] = 1e9;
    return s;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] > 2) return fmi2Error; v[j] = ((Fault *)c)->r[vr[j]]; }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] > 2 || vr[j] == 1) return fmi2Error; ((Fault *)c)->r[vr[j]] = v[j]; }
    return fmi2OK;
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] != 0) return fmi2Error; v[j] = ((Fault *)c)->mode; }
    return fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    size_t j;
    for (j = 0; j < n; j++) { if (vr[j] != 0) return fmi2Error; ((Fault *)c)->mode = v[j]; }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_rollback) {
    Fault *s = (Fault *)c;
    (void)no_rollback;
    if (t >= s->r[2]) {
        if (s->mode == 1) { volatile int *p = NULL; *p = 1; }
        if (s->mode == 2) abort();
        if (s->mode == 3) { volatile unsigned long k = 0; for (;;) k++; }
    }
    s->t = t + h;
    s->r[1] = s->t + s->r[0];
    return fmi2OK;
}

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
NO_(fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]))
NO_(fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]))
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
