/* Model Exchange part of the generic wrapper's core (continuous components only:
 * instantiation refuses Model Exchange for a component without a derivative). The entry
 * points refuse a Co-Simulation instance before calling these. No event indicators, no
 * time events: updating discrete states has nothing to do. */
#include "cosim_instance.h" /* first: it sets up the C library (MinGW) */

#include <math.h>
#include <string.h>


int cosim_enter_event_mode(Instance *c) {
    c->state = S_EVENT;
    return COSIM_OK;
}

int cosim_enter_continuous_time_mode(Instance *c) {
    c->state = S_CONTINUOUS;
    return COSIM_OK;
}

int cosim_completed_integrator_step(Instance *c, const char *fn) {
    const char *bad;
    double code;
    (void)fn;
    memcpy(c->x_start, c->x, sizeof(double) * (size_t)CFG->nx);
    if ((bad = cosim_nonfinite_state(c->x)))
        return cosim_model_failure(c, "integrator step to t=%.17g: state %s is not finite",
                                   c->t, bad);
    if (cosim_status_code(c, c->t, &code) || code != 0)
        return cosim_model_failure(c, "integrator step to t=%.17g: %s", c->t,
                                   cosim_status_message(code));
    return COSIM_OK;
}

int cosim_set_time(Instance *c, const char *fn, double time) {
    if (!isfinite(time)) return cosim_fail(c, "%s: time %g is not finite", fn, time);
    c->t = time;
    c->y_valid = c->xdot_valid = 0;
    return COSIM_OK;
}

static int check_nx(Instance *c, const char *fn, const void *values, size_t nx,
                    const char *what) {
    if (nx == (size_t)CFG->nx && (!nx || values)) return 0;
    return cosim_fail(c, "%s: expected %d %s, got %zu", fn, CFG->nx, what, nx), 1;
}

int cosim_set_continuous_states(Instance *c, const char *fn, const double x[], size_t nx) {
    size_t i;
    if (check_nx(c, fn, x, nx, "states")) return COSIM_ERROR;
    for (i = 0; i < nx; i++)
        if (!isfinite(x[i]))
            return cosim_fail(c, "%s: state %zu is %g at t=%.17g", fn, i, x[i], c->t);
    memcpy(c->x, x, sizeof(double) * nx);
    c->y_valid = c->xdot_valid = 0;
    return COSIM_OK;
}

int cosim_get_derivatives(Instance *c, const char *fn, double xdot[], size_t nx) {
    size_t i;
    if (check_nx(c, fn, xdot, nx, "derivatives")) return COSIM_ERROR;
    if (cosim_ensure_xdot(c)) return COSIM_ERROR;
    for (i = 0; i < nx; i++) {
        xdot[i] = c->xdot[i];
        if (!isfinite(c->xdot[i]))
            return cosim_fail(c, "%s: derivative %zu is %g at t=%.17g", fn, i, c->xdot[i], c->t);
    }
    return COSIM_OK;
}

int cosim_get_event_indicators(Instance *c, const char *fn, size_t ni) {
    if (ni != 0) return cosim_fail(c, "%s: there are no event indicators", fn);
    return COSIM_OK;
}

int cosim_get_continuous_states(Instance *c, const char *fn, double x[], size_t nx) {
    if (check_nx(c, fn, x, nx, "states")) return COSIM_ERROR;
    if (cosim_ensure_x(c)) return COSIM_ERROR;
    memcpy(x, c->x, sizeof(double) * nx);
    return COSIM_OK;
}

int cosim_get_nominals(Instance *c, const char *fn, double nominals[], size_t nx) {
    size_t i;
    if (check_nx(c, fn, nominals, nx, "states")) return COSIM_ERROR;
    for (i = 0; i < nx; i++) nominals[i] = 1.0;
    return COSIM_OK;
}
