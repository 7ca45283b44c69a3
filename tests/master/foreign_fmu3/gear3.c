/* gear3: the FMI 3.0 twin of foreign_fmu/gear.c, hand-written, independent of cosim's wrapper.
 *
 * Value references (unique across types in FMI 3.0):
 *   0 time (Float64)   1 gear (Enumeration Gear input: reverse -1, neutral 0, drive 1)
 *   2 throttle (Int32 input, 0..100; fmi3SetInt32 refuses other values with a message)
 *   3 gear_out = gear (Enumeration output)   4 code (Int32 parameter, not used)
 *   5 v (Float64 output, m/s)   6 gain (Float64 parameter, 0..10)   7 locked (Boolean parameter)
 * Each fmi3DoStep(t, h): unless locked, v += h * gain * gear * throttle / 100 (gear.c's
 * arithmetic). Every FMI 3.0 function is exported; what gear3 does not do returns fmi3Error.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi3Functions.h"

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    double t, v, gain;
    long long gear, gear_out;
    int throttle, code;
    bool locked;
} Gear;

static fmi3Status refuse(fmi3Instance instance, const char *message) {
    Gear *g = (Gear *)instance;
    if (g && g->log) g->log(g->env, fmi3Error, "logStatusError", message);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String res,
                                         fmi3Boolean visible, fmi3Boolean logging,
                                         fmi3Boolean eventMode, fmi3Boolean early,
                                         const fmi3ValueReference req[], size_t nreq,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback update) {
    Gear *g;
    (void)name; (void)res; (void)visible; (void)logging; (void)early; (void)req; (void)update;
    if (strcmp(token, "{gear-3}") != 0 || eventMode || nreq) return NULL;
    if (!(g = (Gear *)calloc(1, sizeof(Gear)))) return NULL;
    g->env = env; g->log = log;
    g->gain = 1.0;
    return g;
}

void fmi3FreeInstance(fmi3Instance instance) { free(instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean tolDefined,
                                       fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    ((Gear *)instance)->t = start;
    return fmi3OK;
}
fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    Gear *g = (Gear *)instance;
    g->gear_out = g->gear;
    return fmi3OK;
}
fmi3Status fmi3Terminate(fmi3Instance instance) { (void)instance; return fmi3OK; }
fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean on, size_t n, const fmi3String c[]) {
    (void)instance; (void)on; (void)n; (void)c;
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 v[], size_t nv) {
    Gear *g = (Gear *)instance;
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3GetFloat64: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 0) v[i] = g->t;
        else if (vr[i] == 5) v[i] = g->v;
        else if (vr[i] == 6) v[i] = g->gain;
        else return refuse(instance, "fmi3GetFloat64: bad value reference");
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 v[], size_t nv) {
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3SetFloat64: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 6) return refuse(instance, "fmi3SetFloat64: only gain can be set");
        ((Gear *)instance)->gain = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 v[], size_t nv) {
    Gear *g = (Gear *)instance;
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3GetInt32: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 2) v[i] = g->throttle;
        else if (vr[i] == 4) v[i] = g->code;
        else return refuse(instance, "fmi3GetInt32: bad value reference");
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 v[], size_t nv) {
    Gear *g = (Gear *)instance;
    char text[80];
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3SetInt32: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 2) {
            if (v[i] < 0 || v[i] > 100) {
                snprintf(text, sizeof text, "throttle = %d is outside 0..100", (int)v[i]);
                return refuse(instance, text);
            }
            g->throttle = v[i];
        } else if (vr[i] == 4) g->code = v[i];
        else return refuse(instance, "fmi3SetInt32: bad value reference");
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int64 v[], size_t nv) {
    Gear *g = (Gear *)instance;
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3GetInt64: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] == 1) v[i] = g->gear;
        else if (vr[i] == 3) v[i] = g->gear_out;
        else return refuse(instance, "fmi3GetInt64: bad value reference");
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int64 v[], size_t nv) {
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3SetInt64: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 1) return refuse(instance, "fmi3SetInt64: only gear can be set");
        ((Gear *)instance)->gear = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Boolean v[], size_t nv) {
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3GetBoolean: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 7) return refuse(instance, "fmi3GetBoolean: bad value reference");
        v[i] = ((Gear *)instance)->locked;
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean v[], size_t nv) {
    size_t i;
    if (nv != nvr) return refuse(instance, "fmi3SetBoolean: nValues does not match");
    for (i = 0; i < nvr; i++) {
        if (vr[i] != 7) return refuse(instance, "fmi3SetBoolean: only locked can be set");
        ((Gear *)instance)->locked = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSet,
                      fmi3Boolean *event, fmi3Boolean *terminate, fmi3Boolean *early,
                      fmi3Float64 *last) {
    Gear *g = (Gear *)instance;
    (void)noSet;
    g->t = t + h;
    if (!g->locked) g->v += h * g->gain * (double)g->gear * g->throttle / 100.0;
    g->gear_out = g->gear;
    *event = *terminate = *early = fmi3False;
    *last = g->t;
    return fmi3OK;
}

/* -- everything gear3 does not do ---------------------------------------------------- */
#define MODEL "gear3"
#define PROVIDES_INT64
#include "unprovided3.h"
