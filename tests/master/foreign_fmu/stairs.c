/* stairs: an integer staircase that ends the simulation itself (FMI 2.0 CS test FMU).
 *   Real    0 period (parameter)  1 t_end (parameter)  2 x = time (output)
 *   Integer 0 level = floor(time / period) (output)
 * A doStep that would pass t_end stops there: time = t_end, fmi2Terminated = true
 * (fmi2GetBooleanStatus), fmi2LastSuccessfulTime = t_end, and it returns fmi2Discard.
 */
#include <math.h>
#define N_REAL 3
#define N_INTEGER 1
#define N_BOOLEAN 0
#define N_STRING 0
#define SET_REAL 0x3u
#define SET_INTEGER 0x0u
#define SET_BOOLEAN 0x0u
#define SET_STRING 0x0u
#include "skeleton.h"

static void start(Model *m) { m->r[0] = 0.25; m->r[1] = 0.85; }
static void calculate(Model *m) { m->r[2] = m->time; m->i[0] = (fmi2Integer)floor(m->time / m->r[0]); }
static int refuse_integer(Model *m, fmi2ValueReference vr, fmi2Integer v) { (void)m; (void)vr; (void)v; return 0; }

static fmi2Status step(Model *m, fmi2Real t, fmi2Real h) {
    if (t + h > m->r[1]) {
        m->time = m->r[1];
        m->terminated = 1;
        calculate(m);
        LOG(m, fmi2OK, "reached t_end = %g s inside the step from t = %g s", m->r[1], t);
        return fmi2Discard;
    }
    m->time = t + h;
    calculate(m);
    return fmi2OK;
}
