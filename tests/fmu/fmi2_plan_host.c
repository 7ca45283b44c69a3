/* A portable FMI 2.0 co-simulation host for the cross-platform tests: the same C built
 * natively (dlopen) and with MinGW-w64 (LoadLibrary, run under wine), so the linux64 and
 * win64 binaries of one FMU are driven by the same program and their outputs compared.
 *
 *   fmi2_plan_host LIBRARY GUID STEPS H [p:VR:BITS] [i:VR:BASE:SLOPE] [o:VR] ...
 *
 * Doubles travel as 16 hex digits of their IEEE-754 bits (no decimal conversion by
 * either C library). p: a parameter set before initialisation; i: an input set before
 * step k to BASE + k * SLOPE (exact arithmetic, no libm); o: an output printed after
 * every step. Step k runs fmi2DoStep(k * H, H). Prints one line per step: the outputs'
 * bits. Exit status: 0 ok, 1 usage, 2 library or symbol, 3 instantiate, 4 an FMI call
 * failed (the FMU's log is on stderr). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#if defined(_WIN32)
#include <windows.h>
typedef HMODULE library;
static library open_library(const char *path) { return LoadLibraryA(path); }
static void *symbol(library lib, const char *name) {
    return (void *)(size_t)GetProcAddress(lib, name);
}
static void close_library(library lib) { FreeLibrary(lib); }
#else
#include <dlfcn.h>
typedef void *library;
static library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *symbol(library lib, const char *name) { return dlsym(lib, name); }
static void close_library(library lib) { dlclose(lib); }
#endif

#define MAX_VARS 64

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)category;
    fprintf(stderr, "%s [%d]: %s\n", name, (int)status, message);
}

static double from_bits(const char *hex) {
    unsigned long long bits = strtoull(hex, NULL, 16);
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

static void print_bits(double x) {
    unsigned long long bits;
    memcpy(&bits, &x, sizeof bits);
    printf(" %08lx%08lx", (unsigned long)(bits >> 32), (unsigned long)(bits & 0xffffffffUL));
}

#define LOAD(f) f##TYPE *f = (f##TYPE *)symbol(lib, #f); if (!f) return 2
#define CHECK(call) if ((call) != fmi2OK) return 4

int main(int argc, char **argv) {
    fmi2ValueReference pvr[MAX_VARS], ivr[MAX_VARS], ovr[MAX_VARS];
    double pval[MAX_VARS], ibase[MAX_VARS], islope[MAX_VARS], u[MAX_VARS], y[MAX_VARS];
    size_t np = 0, ni = 0, no = 0;
    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c;
    library lib;
    long steps, k;
    double h;
    int a;
    size_t j;
    if (argc < 5) return 1;
    steps = strtol(argv[3], NULL, 10);
    h = from_bits(argv[4]);
    for (a = 5; a < argc; a++) {
        char *s = argv[a], *next;
        unsigned long vr = strtoul(s + 2, &next, 10);
        if (np >= MAX_VARS || ni >= MAX_VARS || no >= MAX_VARS) return 1;
        if (s[0] == 'p' && *next == ':') {
            pvr[np] = (fmi2ValueReference)vr; pval[np++] = from_bits(next + 1);
        } else if (s[0] == 'i' && *next == ':' && strlen(next) == 34) {
            char base[17];
            memcpy(base, next + 1, 16); base[16] = 0;
            ivr[ni] = (fmi2ValueReference)vr;
            ibase[ni] = from_bits(base); islope[ni++] = from_bits(next + 18);
        } else if (s[0] == 'o') {
            ovr[no++] = (fmi2ValueReference)vr;
        } else {
            return 1;
        }
    }
    lib = open_library(argv[1]);
    if (!lib) return 2;
    {
        LOAD(fmi2Instantiate); LOAD(fmi2SetupExperiment); LOAD(fmi2EnterInitializationMode);
        LOAD(fmi2ExitInitializationMode); LOAD(fmi2SetReal); LOAD(fmi2GetReal);
        LOAD(fmi2DoStep); LOAD(fmi2Terminate); LOAD(fmi2FreeInstance);
        c = fmi2Instantiate("host", fmi2CoSimulation, argv[2], "", &cb, fmi2False, fmi2False);
        if (!c) return 3;
        CHECK(fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        if (np) CHECK(fmi2SetReal(c, pvr, np, pval));
        CHECK(fmi2EnterInitializationMode(c));
        CHECK(fmi2ExitInitializationMode(c));
        for (k = 0; k < steps; k++) {
            for (j = 0; j < ni; j++) u[j] = ibase[j] + (double)k * islope[j];
            if (ni) CHECK(fmi2SetReal(c, ivr, ni, u));
            CHECK(fmi2DoStep(c, (double)k * h, h, fmi2True));
            if (no) CHECK(fmi2GetReal(c, ovr, no, y));
            for (j = 0; j < no; j++) print_bits(y[j]);
            printf("\n");
        }
        CHECK(fmi2Terminate(c));
        fmi2FreeInstance(c);
    }
    close_library(lib);
    return 0;
}
