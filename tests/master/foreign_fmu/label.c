/* label: String parameter, input and output (FMI 2.0 CS test FMU).
 *   String  0 prefix (parameter)  1 text (input)  2 message (output)
 *   Integer 0 steps (output: doSteps so far)  1 length = strlen(message) (output)
 * Each doStep: steps += 1; message = prefix + text + "#" + steps (no feedthrough).
 */
#include <stdio.h>
#define N_REAL 0
#define N_INTEGER 2
#define N_BOOLEAN 0
#define N_STRING 3
#define SET_REAL 0x0u
#define SET_INTEGER 0x0u
#define SET_BOOLEAN 0x0u
#define SET_STRING 0x3u
#include "skeleton.h"

static void start(Model *m) { strcpy(m->s[0], "n="); strcpy(m->s[1], "-"); }
static void calculate(Model *m) {
    snprintf(m->s[2], sizeof m->s[2], "%.40s%.60s#%d", m->s[0], m->s[1], (int)m->i[0]);
    m->i[1] = (fmi2Integer)strlen(m->s[2]);
}
static int refuse_integer(Model *m, fmi2ValueReference vr, fmi2Integer v) { (void)m; (void)vr; (void)v; return 0; }

static fmi2Status step(Model *m, fmi2Real t, fmi2Real h) {
    m->time = t + h;
    m->i[0] += 1;
    calculate(m);
    return fmi2OK;
}
