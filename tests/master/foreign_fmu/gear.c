/* gear: an Enumeration with items, bounded Integer and Real values (FMI 2.0 CS test FMU).
 *   Integer 0 gear (input, Enumeration Gear: reverse -1, neutral 0, drive 1)
 *           1 throttle (input, 0..100; fmi2SetInteger refuses other values with a message)
 *           2 gear_out = gear (output, Enumeration Gear)
 *           3 code (parameter, any 32-bit integer; not used)
 *   Real    0 v (output, m/s)  1 gain (parameter, 0..10)
 *   Boolean 0 locked (parameter: v stays)
 * Each doStep(t, h): unless locked, v += h * gain * gear * throttle / 100.
 */
#define N_REAL 2
#define N_INTEGER 4
#define N_BOOLEAN 1
#define N_STRING 0
#define SET_REAL 0x2u
#define SET_INTEGER 0xBu
#define SET_BOOLEAN 0x1u
#define SET_STRING 0x0u
#include "skeleton.h"

static void start(Model *m) { m->r[1] = 1.0; }
static void calculate(Model *m) { m->i[2] = m->i[0]; }
static int refuse_integer(Model *m, fmi2ValueReference vr, fmi2Integer v) {
    if (vr == 1 && (v < 0 || v > 100)) {
        LOG(m, fmi2Error, "throttle = %d is outside 0..100", (int)v);
        return 1;
    }
    return 0;
}

static fmi2Status step(Model *m, fmi2Real t, fmi2Real h) {
    m->time = t + h;
    if (!m->b[0]) m->r[0] += h * m->r[1] * m->i[0] * m->i[1] / 100.0;
    calculate(m);
    return fmi2OK;
}
