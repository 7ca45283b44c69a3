/* Model Exchange part of the generic FMI 2.0 wrapper (continuous components only:
 * fmi2Instantiate refuses fmi2ModelExchange for a component without a derivative).
 * Every function here refuses a Co-Simulation instance. No event indicators, no
 * time events: fmi2NewDiscreteStates has nothing to do. */
#include "cosim_instance.h" /* first: it sets up the C library (MinGW) */

#include <math.h>
#include <string.h>


#define ENTER_ME(fn, mask) ENTER_IF(fn, mask, fmi2ModelExchange)

fmi2Status fmi2EnterEventMode(fmi2Component component) {
    ENTER_ME("fmi2EnterEventMode", S_EVENT | S_CONTINUOUS);
    c->state = S_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo *info) {
    ENTER_ME("fmi2NewDiscreteStates", S_EVENT);
    if (!info) return cosim_fail(c, "fmi2NewDiscreteStates: NULL argument");
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component) {
    ENTER_ME("fmi2EnterContinuousTimeMode", S_EVENT);
    c->state = S_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component component,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation) {
    const char *bad;
    double code;
    ENTER_ME("fmi2CompletedIntegratorStep", S_CONTINUOUS);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!enterEventMode || !terminateSimulation)
        return cosim_fail(c, "fmi2CompletedIntegratorStep: NULL argument");
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    memcpy(c->x_start, c->x, sizeof(double) * (size_t)CFG->nx);
    if ((bad = cosim_nonfinite_state(c->x)))
        return cosim_model_failure(c, "integrator step to t=%.17g: state %s is not finite", c->t, bad);
    if (cosim_status_code(c, c->t, &code) || code != 0)
        return cosim_model_failure(c, "integrator step to t=%.17g: %s", c->t, cosim_status_message(code));
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time) {
    ENTER_ME("fmi2SetTime", S_EVENT | S_CONTINUOUS);
    if (!isfinite(time)) return cosim_fail(c, "fmi2SetTime: time %g is not finite", time);
    c->t = time;
    c->y_valid = c->xdot_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx) {
    size_t i;
    ENTER_ME("fmi2SetContinuousStates", S_EVENT | S_CONTINUOUS);
    if (nx != (size_t)CFG->nx || (nx && !x))
        return cosim_fail(c, "fmi2SetContinuousStates: expected %d states, got %zu", CFG->nx, nx);
    for (i = 0; i < nx; i++)
        if (!isfinite(x[i]))
            return cosim_fail(c, "fmi2SetContinuousStates: state %zu is %g at t=%.17g", i, x[i], c->t);
    memcpy(c->x, x, sizeof(double) * nx);
    c->y_valid = c->xdot_valid = 0;
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real derivatives[], size_t nx) {
    size_t i;
    ENTER_ME("fmi2GetDerivatives", S_ANY);
    if (nx != (size_t)CFG->nx || (nx && !derivatives))
        return cosim_fail(c, "fmi2GetDerivatives: expected %d derivatives, got %zu", CFG->nx, nx);
    if (cosim_ensure_xdot(c)) return fmi2Error;
    for (i = 0; i < nx; i++) {
        derivatives[i] = c->xdot[i];
        if (!isfinite(c->xdot[i]))
            return cosim_fail(c, "fmi2GetDerivatives: derivative %zu is %g at t=%.17g", i,
                        c->xdot[i], c->t);
    }
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real indicators[], size_t ni) {
    ENTER_ME("fmi2GetEventIndicators", S_ANY);
    (void)indicators;
    if (ni != 0) return cosim_fail(c, "fmi2GetEventIndicators: there are no event indicators");
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx) {
    ENTER_ME("fmi2GetContinuousStates", S_ANY);
    if (nx != (size_t)CFG->nx || (nx && !x))
        return cosim_fail(c, "fmi2GetContinuousStates: expected %d states, got %zu", CFG->nx, nx);
    if (cosim_ensure_x(c)) return fmi2Error;
    memcpy(x, c->x, sizeof(double) * nx);
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component, fmi2Real nominals[],
                                             size_t nx) {
    size_t i;
    ENTER_ME("fmi2GetNominalsOfContinuousStates", S_ANY);
    if (nx != (size_t)CFG->nx || (nx && !nominals))
        return cosim_fail(c, "fmi2GetNominalsOfContinuousStates: expected %d states, got %zu",
                    CFG->nx, nx);
    for (i = 0; i < nx; i++) nominals[i] = 1.0;
    return fmi2OK;
}
