/* pulse: time events inside doStep (FMI 2.0 CS test FMU).
 *   Real    0 period (parameter)  1 width (parameter)
 *           2 p (output: 1 while (time mod period) < width, else 0)
 *           3 area = integral of p from the start (output)
 *   Integer 0 events (output: switching times passed)
 * A doStep splits its interval at every switching time k period, k period + width inside
 * it and integrates p exactly piece by piece.
 */
#include <math.h>
#define N_REAL 4
#define N_INTEGER 1
#define N_BOOLEAN 0
#define N_STRING 0
#define SET_REAL 0xBu
#define SET_INTEGER 0x0u
#define SET_BOOLEAN 0x0u
#define SET_STRING 0x0u
#include "skeleton.h"

static void start(Model *m) { m->r[0] = 0.35; m->r[1] = 0.12; }

/* The pulse level at time a and the next switching time after a. */
static double level(const Model *m, double a, double *next) {
    double period = m->r[0], width = m->r[1];
    double k = floor(a / period);
    if ((k + 1.0) * period <= a) k += 1.0;  /* a / period rounded down across a switch */
    if (a < k * period + width) { *next = k * period + width; return 1.0; }
    *next = (k + 1.0) * period;
    return 0.0;
}

static void calculate(Model *m) { double next; m->r[2] = level(m, m->time, &next); }
static int refuse_integer(Model *m, fmi2ValueReference vr, fmi2Integer v) { (void)m; (void)vr; (void)v; return 0; }

static fmi2Status step(Model *m, fmi2Real t, fmi2Real h) {
    double a = t, end = t + h, next;
    for (;;) {
        double p = level(m, a, &next);
        if (next >= end) { m->r[3] += p * (end - a); break; }
        m->r[3] += p * (next - a);
        a = next;
        m->i[0] += 1;
    }
    m->time = end;
    calculate(m);
    return fmi2OK;
}
