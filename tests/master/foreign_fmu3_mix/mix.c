/* mix: a hand-written FMI 3.0 co-simulation FMU with an input array (cosim's tests).
 *
 * Each fmi3DoStep(t, h): acc += h * (w[1] + 10 w[2] + 100 w[3]); s = acc; z = w[2];
 * if acc exceeds `limit` the step returns fmi3Error. fmi3GetFloat64 of s refuses an
 * infinite acc (a value the master must not pass on). Value references:
 *   0 time   1 w (Float64[3] input, start 1 2 3)   2 limit (Float64 parameter, start 1e6)
 *   3 s (Float64 output)   4 z (Float64 output)
 * Every FMI 3.0 function is exported; what mix does not do returns fmi3Error.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    double t, w[3], limit, acc;
} Mix;

static fmi3Status refuse(fmi3Instance instance, const char *message) {
    Mix *s = (Mix *)instance;
    if (s && s->log) s->log(s->env, fmi3Error, "logStatusError", message);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
                                         fmi3Boolean visible, fmi3Boolean logging,
                                         fmi3Boolean eventMode, fmi3Boolean early,
                                         const fmi3ValueReference req[], size_t nreq,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Mix *s;
    (void)name; (void)res; (void)visible; (void)logging; (void)early; (void)req; (void)update;
    if (strcmp(token, "{mix-3}") != 0 || eventMode || nreq) return NULL;
    if (!(s = (Mix *)calloc(1, sizeof(Mix)))) return NULL;
    s->env = env; s->log = log;
    s->w[0] = 1; s->w[1] = 2; s->w[2] = 3; s->limit = 1e6;
    return s;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean tolDefined,
                                       fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    ((Mix *)instance)->t = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n, const fmi3String c[]) {
    (void)instance; (void)on; (void)n; (void)c;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 v[], size_t nv) {
    Mix *s = (Mix *)instance;
    size_t i, k = 0;
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 1 && k + 3 <= nv) { memcpy(v + k, s->w, 3 * sizeof(double)); k += 3; continue; }
        if (k + 1 > nv) return refuse(instance, "fmi3GetFloat64: nValues does not match");
        if (vr[i] == 0) v[k++] = s->t;
        else if (vr[i] == 2) v[k++] = s->limit;
        else if (vr[i] == 3) {
            if (isinf(s->acc)) return refuse(instance, "fmi3GetFloat64: s is inf");
            v[k++] = s->acc;
        }
        else if (vr[i] == 4) v[k++] = s->w[1];
        else return refuse(instance, "fmi3GetFloat64: bad value reference");
    }
    return k == nv ? fmi3OK : refuse(instance, "fmi3GetFloat64: nValues does not match");
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 v[], size_t nv) {
    Mix *s = (Mix *)instance;
    size_t i, k = 0;
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 1 && k + 3 <= nv) { memcpy(s->w, v + k, 3 * sizeof(double)); k += 3; }
        else if (vr[i] == 2 && k + 1 <= nv) s->limit = v[k++];
        else return refuse(instance, "fmi3SetFloat64: not an input or parameter");
    }
    return k == nv ? fmi3OK : refuse(instance, "fmi3SetFloat64: nValues does not match");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSet,
                      fmi3Boolean *event, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *last) {
    Mix *s = (Mix *)instance;
    (void)noSet;
    s->acc += h * (s->w[0] + 10.0 * s->w[1] + 100.0 * s->w[2]);
    s->t = t + h;
    *event = *terminate = *early = fmi3False;
    *last = s->t;
    return s->acc > s->limit ? refuse(instance, "fmi3DoStep: acc exceeds limit") : fmi3OK;
}

/* -- everything mix does not do ---------------------------------------------------- */
#define NO(fn, args) fmi3Status fn args { return refuse(instance, #fn ": not provided by mix"); }
#define NOVAL(T, CT)                                                                              \
    NO(fmi3Get##T, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, CT v[], size_t nv)) \
    NO(fmi3Set##T, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const CT v[], size_t nv))
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
NOVAL(Float32, fmi3Float32) NOVAL(Int8, fmi3Int8) NOVAL(UInt8, fmi3UInt8) NOVAL(Int16, fmi3Int16)
NOVAL(UInt16, fmi3UInt16) NOVAL(UInt32, fmi3UInt32) NOVAL(Int32, fmi3Int32) NOVAL(Boolean, fmi3Boolean) NOVAL(Int64, fmi3Int64)
NOVAL(UInt64, fmi3UInt64) NOVAL(String, fmi3String)
NO(fmi3GetBinary, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t sz[], fmi3Binary v[], size_t nv))
NO(fmi3SetBinary, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t sz[], const fmi3Binary v[], size_t nv))
NO(fmi3GetClock, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock v[]))
NO(fmi3SetClock, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock v[]))
NO(fmi3EnterEventMode, (fmi3Instance instance))
NO(fmi3Reset, (fmi3Instance instance))
NO(fmi3GetNumberOfVariableDependencies, (fmi3Instance instance, fmi3ValueReference vr, size_t *n))
NO(fmi3GetVariableDependencies, (fmi3Instance instance, fmi3ValueReference d, size_t e[], fmi3ValueReference i[], size_t ei[], fmi3DependencyKind k[], size_t n))
NO(fmi3GetFMUState, (fmi3Instance instance, fmi3FMUState *s))
NO(fmi3SetFMUState, (fmi3Instance instance, fmi3FMUState s))
NO(fmi3FreeFMUState, (fmi3Instance instance, fmi3FMUState *s))
NO(fmi3SerializedFMUStateSize, (fmi3Instance instance, fmi3FMUState s, size_t *n))
NO(fmi3SerializeFMUState, (fmi3Instance instance, fmi3FMUState s, fmi3Byte b[], size_t n))
NO(fmi3DeserializeFMUState, (fmi3Instance instance, const fmi3Byte b[], size_t n, fmi3FMUState *s))
NO(fmi3GetDirectionalDerivative, (fmi3Instance instance, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[], size_t ns, fmi3Float64 o[], size_t no))
NO(fmi3GetAdjointDerivative, (fmi3Instance instance, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[], size_t ns, fmi3Float64 o[], size_t no))
NO(fmi3EnterConfigurationMode, (fmi3Instance instance))
NO(fmi3ExitConfigurationMode, (fmi3Instance instance))
NO(fmi3GetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 i[], fmi3IntervalQualifier q[]))
NO(fmi3GetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[], fmi3UInt64 r[], fmi3IntervalQualifier q[]))
NO(fmi3GetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 s[]))
NO(fmi3GetShiftFraction, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[], fmi3UInt64 r[]))
NO(fmi3SetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 i[]))
NO(fmi3SetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[], const fmi3UInt64 r[]))
NO(fmi3SetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 s[]))
NO(fmi3SetShiftFraction, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[], const fmi3UInt64 r[]))
NO(fmi3EvaluateDiscreteStates, (fmi3Instance instance))
NO(fmi3UpdateDiscreteStates, (fmi3Instance instance, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *c, fmi3Boolean *d, fmi3Boolean *e, fmi3Float64 *f))
NO(fmi3EnterContinuousTimeMode, (fmi3Instance instance))
NO(fmi3CompletedIntegratorStep, (fmi3Instance instance, fmi3Boolean a, fmi3Boolean *b, fmi3Boolean *c))
NO(fmi3SetTime, (fmi3Instance instance, fmi3Float64 t))
NO(fmi3SetContinuousStates, (fmi3Instance instance, const fmi3Float64 x[], size_t n))
NO(fmi3GetContinuousStateDerivatives, (fmi3Instance instance, fmi3Float64 x[], size_t n))
NO(fmi3GetEventIndicators, (fmi3Instance instance, fmi3Float64 x[], size_t n))
NO(fmi3GetContinuousStates, (fmi3Instance instance, fmi3Float64 x[], size_t n))
NO(fmi3GetNominalsOfContinuousStates, (fmi3Instance instance, fmi3Float64 x[], size_t n))
NO(fmi3GetNumberOfEventIndicators, (fmi3Instance instance, size_t *n))
NO(fmi3GetNumberOfContinuousStates, (fmi3Instance instance, size_t *n))
NO(fmi3EnterStepMode, (fmi3Instance instance))
NO(fmi3GetOutputDerivatives, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Int32 o[], fmi3Float64 v[], size_t nv))
NO(fmi3ActivateModelPartition, (fmi3Instance instance, fmi3ValueReference c, fmi3Float64 t))

fmi3Instance fmi3InstantiateModelExchange(fmi3String a, fmi3String b, fmi3String c, fmi3Boolean d,
                                          fmi3Boolean e, fmi3InstanceEnvironment f,
                                          fmi3LogMessageCallback g) {
    return NULL;
}
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String a, fmi3String b, fmi3String c,
                                               fmi3Boolean d, fmi3Boolean e,
                                               fmi3InstanceEnvironment f, fmi3LogMessageCallback g,
                                               fmi3ClockUpdateCallback h,
                                               fmi3LockPreemptionCallback i,
                                               fmi3UnlockPreemptionCallback j) {
    return NULL;
}
