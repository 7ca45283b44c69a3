/* The FMI 2.0 entry points (Model Exchange and Co-Simulation, all 44 functions): a thin
 * layer over the core (cosim_instance.h). Each function names itself, says in which
 * machine states and for which interface type FMI 2.0 allows it, and translates its
 * arguments; every rule and check is the core's. */
#include "cosim_instance.h" /* first: it sets up the C library (MinGW) */

#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

/* The core's status codes are fmi2Status values. */
#define ST(x) ((fmi2Status)(x))
#define ENTER_IF(fn, mask, interface)                                                     \
    Instance *c = (Instance *)component;                                                  \
    if (!cosim_enter(c, fn, mask, interface)) return fmi2Error
#define ENTER(fn, mask) ENTER_IF(fn, mask, ANY_INTERFACE)
#define ENTER_CS(fn, mask) ENTER_IF(fn, mask, COSIM_CS)
#define ENTER_ME(fn, mask) ENTER_IF(fn, mask, COSIM_ME)

/* fmi2 messages are formats for the host's logger: a '%' is doubled. */
static void emit2(const Instance *c, int status, const char *category, const char *text) {
    char escaped[2048];
    size_t i, k = 0;
    for (i = 0; text[i] && k + 2 < sizeof escaped; i++) {
        if (text[i] == '%') escaped[k++] = '%';
        escaped[k++] = text[i];
    }
    escaped[k] = '\0';
    ((fmi2CallbackLogger)c->host.logger)(c->host.env, c->name, ST(status), category, escaped);
}

/* -- lifetime ------------------------------------------------------------------------- */

/* Refuses (returns NULL) without a logger: no error could be reported. */
fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String guid,
                              fmi2String resourceLocation,
                              const fmi2CallbackFunctions *callbacks, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    cosim_host host;
    (void)visible;
    if (!callbacks || !callbacks->logger) return NULL;
    host.emit = emit2;
    host.logger = (void (*)(void))callbacks->logger;
    host.env = callbacks->componentEnvironment;
    host.allocate = callbacks->allocateMemory;
    host.release = callbacks->freeMemory;
    host.version = "fmi2";
    /* fmi2ModelExchange, fmi2CoSimulation are COSIM_ME, COSIM_CS; others are refused */
    /* resourceLocation: read only by a component with a data block */
    return cosim_instantiate(&host, "fmi2Instantiate", instanceName, guid, (int)fmuType,
                             loggingOn, resourceLocation, 1);
}

void fmi2FreeInstance(fmi2Component component) { cosim_free((Instance *)component); }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component component, fmi2Boolean loggingOn,
                               size_t nCategories, const fmi2String categories[]) {
    ENTER("fmi2SetDebugLogging", S_ANY);
    return ST(cosim_set_debug_logging(c, "fmi2SetDebugLogging", loggingOn, nCategories,
                                      categories));
}

fmi2Status fmi2SetupExperiment(fmi2Component component, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    ENTER("fmi2SetupExperiment", S_INSTANTIATED);
    (void)toleranceDefined;
    (void)tolerance;
    return ST(cosim_setup_experiment(c, "fmi2SetupExperiment", startTime, stopTimeDefined,
                                     stopTime));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component component) {
    ENTER("fmi2EnterInitializationMode", S_INSTANTIATED);
    return ST(cosim_enter_initialization(c));
}

fmi2Status fmi2ExitInitializationMode(fmi2Component component) {
    ENTER("fmi2ExitInitializationMode", S_INIT);
    return ST(cosim_exit_initialization(c, "fmi2ExitInitializationMode"));
}

/* Also accepted from the error state (FMI 2.0 does not list it there), so that a host
 * that terminates after a failed step gets fmi2OK rather than a second error. */
fmi2Status fmi2Terminate(fmi2Component component) {
    ENTER("fmi2Terminate", S_RUNNING | S_ERROR);
    return ST(cosim_terminate(c));
}

fmi2Status fmi2Reset(fmi2Component component) {
    ENTER("fmi2Reset", S_ANY);
    return ST(cosim_reset(c));
}

/* -- getters and setters ------------------------------------------------------------- */

#define SETTABLE (S_INSTANTIATED | S_INIT | S_RUNNING)

fmi2Status fmi2GetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    ENTER("fmi2GetReal", S_ANY);
    return ST(cosim_get(c, "fmi2GetReal", vr, nvr, COSIM_REAL, value, NULL, nvr));
}

fmi2Status fmi2GetInteger(fmi2Component component, const fmi2ValueReference vr[],
                          size_t nvr, fmi2Integer value[]) {
    ENTER("fmi2GetInteger", S_ANY);
    return ST(cosim_get(c, "fmi2GetInteger", vr, nvr, COSIM_INTEGER, NULL, value, nvr));
}

fmi2Status fmi2SetReal(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    ENTER("fmi2SetReal", SETTABLE);
    return ST(cosim_set(c, "fmi2SetReal", vr, nvr, COSIM_REAL, value, NULL, nvr));
}

fmi2Status fmi2SetInteger(fmi2Component component, const fmi2ValueReference vr[],
                          size_t nvr, const fmi2Integer value[]) {
    ENTER("fmi2SetInteger", SETTABLE);
    return ST(cosim_set(c, "fmi2SetInteger", vr, nvr, COSIM_INTEGER, NULL, value, nvr));
}

/* No Boolean or String variables: any value reference is an error. */
fmi2Status fmi2GetBoolean(fmi2Component component, const fmi2ValueReference vr[],
                          size_t nvr, fmi2Boolean value[]) {
    ENTER("fmi2GetBoolean", S_ANY);
    (void)value;
    return ST(cosim_no_such_type(c, "fmi2GetBoolean", vr, nvr));
}

fmi2Status fmi2GetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    ENTER("fmi2GetString", S_ANY);
    (void)value;
    return ST(cosim_no_such_type(c, "fmi2GetString", vr, nvr));
}

fmi2Status fmi2SetBoolean(fmi2Component component, const fmi2ValueReference vr[],
                          size_t nvr, const fmi2Boolean value[]) {
    ENTER("fmi2SetBoolean", S_ANY);
    (void)value;
    return ST(cosim_no_such_type(c, "fmi2SetBoolean", vr, nvr));
}

fmi2Status fmi2SetString(fmi2Component component, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    ENTER("fmi2SetString", S_ANY);
    (void)value;
    return ST(cosim_no_such_type(c, "fmi2SetString", vr, nvr));
}

/* -- directional derivatives --------------------------------------------------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component component,
                                        const fmi2ValueReference unknown[], size_t nUnknown,
                                        const fmi2ValueReference known[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[]) {
    ENTER("fmi2GetDirectionalDerivative", S_INIT | S_RUNNING | S_TERMINATED | S_ERROR);
    return ST(cosim_directional(c, "fmi2GetDirectionalDerivative", unknown, nUnknown, known,
                                nKnown, dvKnown, nKnown, dvUnknown, nUnknown));
}

/* -- FMU state ------------------------------------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component component, fmi2FMUstate *state) {
    ENTER("fmi2GetFMUstate", S_ANY);
    return ST(cosim_get_state(c, "fmi2GetFMUstate", state));
}

fmi2Status fmi2SetFMUstate(fmi2Component component, fmi2FMUstate state) {
    ENTER("fmi2SetFMUstate", S_ANY);
    return ST(cosim_set_state(c, "fmi2SetFMUstate", state));
}

fmi2Status fmi2FreeFMUstate(fmi2Component component, fmi2FMUstate *state) {
    ENTER("fmi2FreeFMUstate", S_ANY);
    return ST(cosim_free_state(c, "fmi2FreeFMUstate", state));
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component component, fmi2FMUstate state,
                                      size_t *size) {
    ENTER("fmi2SerializedFMUstateSize", S_ANY);
    return ST(cosim_state_size(c, "fmi2SerializedFMUstateSize", state, size));
}

fmi2Status fmi2SerializeFMUstate(fmi2Component component, fmi2FMUstate state,
                                 fmi2Byte bytes[], size_t size) {
    ENTER("fmi2SerializeFMUstate", S_ANY);
    return ST(cosim_serialize_state(c, "fmi2SerializeFMUstate", state,
                                    (unsigned char *)bytes, size));
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component component, const fmi2Byte bytes[],
                                   size_t size, fmi2FMUstate *state) {
    ENTER("fmi2DeSerializeFMUstate", S_ANY);
    return ST(cosim_deserialize_state(c, "fmi2DeSerializeFMUstate",
                                      (const unsigned char *)bytes, size, state));
}

/* -- co-simulation ------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component component, fmi2Real t0, fmi2Real h,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    ENTER_CS("fmi2DoStep", S_STEP_COMPLETE);
    (void)noSetFMUStatePriorToCurrentPoint;
    return ST(cosim_do_step(c, "fmi2DoStep", t0, h));
}

fmi2Status fmi2CancelStep(fmi2Component component) {
    ENTER_CS("fmi2CancelStep", S_ANY);
    return ST(cosim_fail(c, "fmi2CancelStep: steps are synchronous, nothing to cancel"));
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component component, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    ENTER_CS("fmi2SetRealInputDerivatives", S_ANY);
    (void)vr; (void)nvr; (void)order; (void)value;
    return ST(cosim_fail(c, "fmi2SetRealInputDerivatives: canInterpolateInputs is false"));
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component component,
                                        const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    ENTER_CS("fmi2GetRealOutputDerivatives", S_ANY);
    (void)vr; (void)nvr; (void)order; (void)value;
    return ST(cosim_fail(c, "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0"));
}

fmi2Status fmi2GetStatus(fmi2Component component, const fmi2StatusKind s, fmi2Status *value) {
    ENTER_CS("fmi2GetStatus", S_ANY);
    (void)s; (void)value;
    return ST(cosim_fail(c, "fmi2GetStatus: no asynchronous step is pending"));
}

fmi2Status fmi2GetRealStatus(fmi2Component component, const fmi2StatusKind s, fmi2Real *value) {
    ENTER_CS("fmi2GetRealStatus", S_ANY);
    if (s != fmi2LastSuccessfulTime || !value)
        return ST(cosim_fail(c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is provided"));
    *value = c->t;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component component, const fmi2StatusKind s,
                                fmi2Integer *value) {
    ENTER_CS("fmi2GetIntegerStatus", S_ANY);
    (void)s; (void)value;
    return ST(cosim_fail(c, "fmi2GetIntegerStatus: no integer status is provided"));
}

fmi2Status fmi2GetBooleanStatus(fmi2Component component, const fmi2StatusKind s,
                                fmi2Boolean *value) {
    ENTER_CS("fmi2GetBooleanStatus", S_ANY);
    if (s != fmi2Terminated || !value)
        return ST(cosim_fail(c, "fmi2GetBooleanStatus: only fmi2Terminated is provided"));
    *value = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component component, const fmi2StatusKind s,
                               fmi2String *value) {
    ENTER_CS("fmi2GetStringStatus", S_ANY);
    (void)s; (void)value;
    return ST(cosim_fail(c, "fmi2GetStringStatus: no string status is provided"));
}

/* -- model exchange ------------------------------------------------------------------ */

fmi2Status fmi2EnterEventMode(fmi2Component component) {
    ENTER_ME("fmi2EnterEventMode", S_EVENT | S_CONTINUOUS);
    return ST(cosim_enter_event_mode(c));
}

fmi2Status fmi2NewDiscreteStates(fmi2Component component, fmi2EventInfo *info) {
    ENTER_ME("fmi2NewDiscreteStates", S_EVENT);
    if (!info) return ST(cosim_fail(c, "fmi2NewDiscreteStates: NULL argument"));
    memset(info, 0, sizeof *info); /* nothing needed, nothing changed, no time event */
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component component) {
    ENTER_ME("fmi2EnterContinuousTimeMode", S_EVENT);
    return ST(cosim_enter_continuous_time_mode(c));
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component component,
                                       fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation) {
    ENTER_ME("fmi2CompletedIntegratorStep", S_CONTINUOUS);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!enterEventMode || !terminateSimulation)
        return ST(cosim_fail(c, "fmi2CompletedIntegratorStep: NULL argument"));
    *enterEventMode = fmi2False;
    *terminateSimulation = fmi2False;
    return ST(cosim_completed_integrator_step(c, "fmi2CompletedIntegratorStep"));
}

fmi2Status fmi2SetTime(fmi2Component component, fmi2Real time) {
    ENTER_ME("fmi2SetTime", S_EVENT | S_CONTINUOUS);
    return ST(cosim_set_time(c, "fmi2SetTime", time));
}

fmi2Status fmi2SetContinuousStates(fmi2Component component, const fmi2Real x[], size_t nx) {
    ENTER_ME("fmi2SetContinuousStates", S_EVENT | S_CONTINUOUS);
    return ST(cosim_set_continuous_states(c, "fmi2SetContinuousStates", x, nx));
}

fmi2Status fmi2GetDerivatives(fmi2Component component, fmi2Real derivatives[], size_t nx) {
    ENTER_ME("fmi2GetDerivatives", S_ANY);
    return ST(cosim_get_derivatives(c, "fmi2GetDerivatives", derivatives, nx));
}

fmi2Status fmi2GetEventIndicators(fmi2Component component, fmi2Real indicators[], size_t ni) {
    ENTER_ME("fmi2GetEventIndicators", S_ANY);
    (void)indicators;
    return ST(cosim_get_event_indicators(c, "fmi2GetEventIndicators", ni));
}

fmi2Status fmi2GetContinuousStates(fmi2Component component, fmi2Real x[], size_t nx) {
    ENTER_ME("fmi2GetContinuousStates", S_ANY);
    return ST(cosim_get_continuous_states(c, "fmi2GetContinuousStates", x, nx));
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component component, fmi2Real nominals[],
                                             size_t nx) {
    ENTER_ME("fmi2GetNominalsOfContinuousStates", S_ANY);
    return ST(cosim_get_nominals(c, "fmi2GetNominalsOfContinuousStates", nominals, nx));
}
