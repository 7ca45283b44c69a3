/* decay: a state with initial="exact" and its derivative (FMI 2.0 CS test FMU).
 *   Real 0 x (local state, initial exact, start 1)  1 der(x) = -k x (local)
 *        2 k (parameter, 1/s)  3 y = 2 x (output)
 * Each doStep: x = x exp(-k h) (the exact solution over the step).
 */
#include <math.h>
#define N_REAL 4
#define N_INTEGER 0
#define N_BOOLEAN 0
#define N_STRING 0
#define SET_REAL 0x5u
#define SET_INTEGER 0x0u
#define SET_BOOLEAN 0x0u
#define SET_STRING 0x0u
#include "skeleton.h"

static void start(Model *m) { m->r[0] = 1.0; m->r[2] = 0.5; }
static void calculate(Model *m) { m->r[1] = -m->r[2] * m->r[0]; m->r[3] = 2.0 * m->r[0]; }
static int refuse_integer(Model *m, fmi2ValueReference vr, fmi2Integer v) { (void)m; (void)vr; (void)v; return 0; }

static fmi2Status step(Model *m, fmi2Real t, fmi2Real h) {
    m->time = t + h;
    m->r[0] *= exp(-m->r[2] * h);
    calculate(m);
    return fmi2OK;
}
