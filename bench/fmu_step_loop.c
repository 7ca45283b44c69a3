/* Times fmi2DoStep of a co-simulation FMU from C (used by bench_fmu_step.py).
 * usage: fmu_step_loop LIB GUID H STEPS REPEATS [VR_IN VR_OUT [VR_PARAM VALUE]]
 * Prints one line per repeat: "doStep_ns <ns per doStep> round_ns <ns per set+step+get>". */
#define _POSIX_C_SOURCE 199309L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)category;
    fprintf(stderr, "log %d %s\n", (int)status, message);
}

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

#define LOAD(f) f##TYPE *f = (f##TYPE *)dlsym(lib, #f); if (!f) return 2

int main(int argc, char **argv) {
    void *lib;
    double h, t0;
    long steps, k;
    int repeats, r;
    fmi2ValueReference vin = 0, vout = 0, vpar = 0;
    fmi2Real u = 0.01, y, par = 0.0;
    int has_par = argc >= 10;
    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    if (argc < 6) return 1;
    lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) return 1;
    h = atof(argv[3]);
    steps = atol(argv[4]);
    repeats = atoi(argv[5]);
    if (argc >= 8) { vin = (fmi2ValueReference)atol(argv[6]); vout = (fmi2ValueReference)atol(argv[7]); }
    if (has_par) { vpar = (fmi2ValueReference)atol(argv[8]); par = atof(argv[9]); }
    {
        LOAD(fmi2Instantiate); LOAD(fmi2SetupExperiment); LOAD(fmi2EnterInitializationMode);
        LOAD(fmi2ExitInitializationMode); LOAD(fmi2DoStep); LOAD(fmi2SetReal);
        LOAD(fmi2GetReal); LOAD(fmi2Reset); LOAD(fmi2FreeInstance);
        fmi2Component c = fmi2Instantiate("bench", fmi2CoSimulation, argv[2], "", &cb,
                                          fmi2False, fmi2False);
        if (!c) return 3;
        for (r = 0; r < repeats; r++) {
            double step_ns, round_ns;
            fmi2Reset(c);
            fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
            fmi2EnterInitializationMode(c);
            if (has_par) fmi2SetReal(c, &vpar, 1, &par);
            fmi2ExitInitializationMode(c);
            t0 = now();
            for (k = 0; k < steps; k++)
                if (fmi2DoStep(c, k * h, h, fmi2True) != fmi2OK) return 4;
            step_ns = (now() - t0) / steps;
            fmi2Reset(c);
            fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
            fmi2EnterInitializationMode(c);
            if (has_par) fmi2SetReal(c, &vpar, 1, &par);
            fmi2ExitInitializationMode(c);
            t0 = now();
            for (k = 0; k < steps; k++) {
                fmi2SetReal(c, &vin, 1, &u);
                if (fmi2DoStep(c, k * h, h, fmi2True) != fmi2OK) return 4;
                fmi2GetReal(c, &vout, 1, &y);
            }
            round_ns = (now() - t0) / steps;
            printf("doStep_ns %.1f round_ns %.1f\n", step_ns, round_ns);
        }
        fmi2FreeInstance(c);
    }
    return 0;
}
