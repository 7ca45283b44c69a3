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

/* -- everything mix does not do: the stubs every hand-written FMI 3.0 test FMU shares -- */
#define MODEL "mix"
#define LACKS_INT32_BOOLEAN
#include "../foreign_fmu3/unprovided3.h"
