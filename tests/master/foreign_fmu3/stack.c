/* stack: a hand-written FMI 3.0 co-simulation FMU, independent of cosim's wrapper.
 *
 * Each fmi3DoStep(t, h): if `enabled`, acc += h * u; n += inc; then
 * y[i,j] = gains[i] * acc * j (i = 1..3, j = 1..2), positive = (acc > 0).
 * Value references (unique across types in FMI 3.0):
 *   0 time   1 u (Float64 input)   2 gains (Float64[3] parameter, start 1 2 3)
 *   3 y (Float64[3,2] output)      4 n (Int32 output)   5 inc (Int32 input, start 1)
 *   6 enabled (Boolean parameter, start true)           7 positive (Boolean output)
 * Every FMI 3.0 function is exported; what stack does not do returns fmi3Error.
 */
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    double t, u, gains[3], y[6], acc;
    int n, inc;
    bool enabled, positive;
} Stack;

static fmi3Status refuse(fmi3Instance instance, const char *message) {
    Stack *s = (Stack *)instance;
    if (s && s->log) s->log(s->env, fmi3Error, "logStatusError", message);
    return fmi3Error;
}

static void outputs(Stack *s) {
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 2; j++) s->y[2 * i + j] = s->gains[i] * s->acc * (j + 1);
    s->positive = s->acc > 0;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
                                         fmi3Boolean visible, fmi3Boolean logging,
                                         fmi3Boolean eventMode, fmi3Boolean early,
                                         const fmi3ValueReference req[], size_t nreq,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Stack *s;
    (void)name; (void)res; (void)visible; (void)logging; (void)early; (void)req; (void)update;
    if (strcmp(token, "{stack-3}") != 0 || eventMode || nreq) return NULL;
    if (!(s = (Stack *)calloc(1, sizeof(Stack)))) return NULL;
    s->env = env; s->log = log;
    s->gains[0] = 1; s->gains[1] = 2; s->gains[2] = 3;
    s->inc = 1; s->enabled = true;
    return s;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean tolDefined,
                                       fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    ((Stack *)instance)->t = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    outputs((Stack *)instance);
    return fmi3OK;
}
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n, const fmi3String c[]) {
    (void)instance; (void)on; (void)n; (void)c;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 v[], size_t nv) {
    Stack *s = (Stack *)instance;
    size_t i, k = 0;
    for (i = 0; i < nvr; i++) {
        const double *src = vr[i] == 0 ? &s->t : vr[i] == 1 ? &s->u : vr[i] == 2 ? s->gains
                          : vr[i] == 3 ? s->y : NULL;
        size_t m = vr[i] == 2 ? 3 : vr[i] == 3 ? 6 : 1;
        if (!src || k + m > nv) return refuse(instance, "fmi3GetFloat64: bad value reference or size");
        memcpy(v + k, src, m * sizeof(double));
        k += m;
    }
    return k == nv ? fmi3OK : refuse(instance, "fmi3GetFloat64: nValues does not match");
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 v[], size_t nv) {
    Stack *s = (Stack *)instance;
    size_t i, k = 0;
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 1 && k + 1 <= nv) s->u = v[k++];
        else if (vr[i] == 2 && k + 3 <= nv) { memcpy(s->gains, v + k, 3 * sizeof(double)); k += 3; }
        else return refuse(instance, "fmi3SetFloat64: not an input or parameter");
    }
    return k == nv ? fmi3OK : refuse(instance, "fmi3SetFloat64: nValues does not match");
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 v[], size_t nv) {
    Stack *s = (Stack *)instance;
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3GetInt32: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 4) v[i] = s->n;
        else if (vr[i] == 5) v[i] = s->inc;
        else return refuse(instance, "fmi3GetInt32: bad value reference");
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 v[], size_t nv) {
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3SetInt32: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 5) return refuse(instance, "fmi3SetInt32: only inc can be set");
        ((Stack *)instance)->inc = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Boolean v[], size_t nv) {
    Stack *s = (Stack *)instance;
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3GetBoolean: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 6) v[i] = s->enabled;
        else if (vr[i] == 7) v[i] = s->positive;
        else return refuse(instance, "fmi3GetBoolean: bad value reference");
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean v[], size_t nv) {
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3SetBoolean: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 6) return refuse(instance, "fmi3SetBoolean: only enabled can be set");
        ((Stack *)instance)->enabled = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSet,
                      fmi3Boolean *event, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *last) {
    Stack *s = (Stack *)instance;
    (void)noSet;
    if (s->enabled) s->acc += h * s->u;
    s->n += s->inc;
    s->t = t + h;
    outputs(s);
    *event = *terminate = *early = fmi3False;
    *last = s->t;
    return s->acc > 100 ? refuse(instance, "fmi3DoStep: acc exceeds 100") : fmi3OK;
}

/* -- everything stack does not do ---------------------------------------------------- */
#define MODEL "stack"
#include "unprovided3.h"
