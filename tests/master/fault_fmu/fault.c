/* fault: a hand-written FMI 2.0 co-simulation FMU that misbehaves on purpose.
 *
 * y = t + u after each step. Once a step starts at t >= t_fault, `mode` decides:
 * 0 nothing, 1 a segmentation fault (writes through a null pointer), 2 abort(),
 * 3 an endless loop (a hang). Value references:
 *   Real    0 u (input)   1 y (output)   2 t_fault (parameter, start 1e9)
 *   Integer 0 mode (parameter, start 0)
 * The FMI plumbing is the test FMUs' shared skeleton (../foreign_fmu/skeleton.h).
 */
#define N_REAL 3
#define N_INTEGER 1
#define N_BOOLEAN 0
#define N_STRING 0
#define SET_REAL 0x5u
#define SET_INTEGER 0x1u
#define SET_BOOLEAN 0x0u
#define SET_STRING 0x0u
#include "skeleton.h"

static void start(Model *m) { m->r[2] = 1e9; }
static void calculate(Model *m) { (void)m; }
static int refuse_integer(Model *m, fmi2ValueReference vr, fmi2Integer v) { (void)m; (void)vr; (void)v; return 0; }

static fmi2Status step(Model *m, fmi2Real t, fmi2Real h) {
    if (t >= m->r[2]) {
        if (m->i[0] == 1) { volatile int *p = NULL; *p = 1; }
        if (m->i[0] == 2) abort();
        if (m->i[0] == 3) { volatile unsigned long k = 0; for (;;) k++; }
    }
    m->time = t + h;
    m->r[1] = m->time + m->r[0];
    return fmi2OK;
}
