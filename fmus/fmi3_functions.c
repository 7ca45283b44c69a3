/* The FMI 3.0 entry points: a thin layer over the core (cosim_instance.h), like
 * fmi2_functions.c. Every function of fmi3Functions.h is exported. Co-Simulation (and
 * Model Exchange for continuous components) are provided; Scheduled Execution, clocks,
 * configuration mode, event mode in Co-Simulation, intermediate updates and types other
 * than Float64 and Int32 are not: those functions return fmi3Error with a message
 * (or, for an empty list of value references, fmi3OK). */
#include "cosim_instance.h" /* first: it sets up the C library (MinGW) */

#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"

/* The core's status codes are fmi3Status values. */
#define ST(x) ((fmi3Status)(x))
#define ENTER_IF(fn, mask, interface)                                                     \
    Instance *c = (Instance *)instance;                                                   \
    if (!cosim_enter(c, fn, mask, interface)) return fmi3Error
#define ENTER(fn, mask) ENTER_IF(fn, mask, ANY_INTERFACE)
#define ENTER_CS(fn, mask) ENTER_IF(fn, mask, COSIM_CS)
#define ENTER_ME(fn, mask) ENTER_IF(fn, mask, COSIM_ME)
#define SETTABLE (S_INSTANTIATED | S_INIT | S_RUNNING)
#define DERIVABLE (S_INIT | S_RUNNING | S_TERMINATED | S_ERROR)

/* fmi3 messages are plain text (not formats); a NULL logMessage gets none. */
static void emit3(const Instance *c, int status, const char *category, const char *text) {
    if (c->host.logger)
        ((fmi3LogMessageCallback)c->host.logger)(c->host.env, ST(status), category, text);
}

static void *zeroed(size_t n, size_t size) { return calloc(n, size); }

static Instance *instantiate(const char *fn, fmi3String name, fmi3String token, int type,
                             fmi3String resourcePath, fmi3Boolean loggingOn,
                             fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage) {
    cosim_host host;
    host.emit = emit3;
    host.logger = (void (*)(void))logMessage;
    host.env = env;
    host.allocate = zeroed;
    host.release = free;
    host.version = "fmi3";
    /* resourcePath: read only by a component with a data block */
    return cosim_instantiate(&host, fn, name, token, type, loggingOn, resourcePath, 0);
}

/* -- lifetime ------------------------------------------------------------------------- */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                               size_t nCategories, const fmi3String categories[]) {
    ENTER("fmi3SetDebugLogging", S_ANY);
    return ST(cosim_set_debug_logging(c, "fmi3SetDebugLogging", loggingOn, nCategories,
                                      categories));
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    (void)visible;
    return instantiate("fmi3InstantiateModelExchange", instanceName, instantiationToken,
                       COSIM_ME, resourcePath, loggingOn, instanceEnvironment, logMessage);
}

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate) {
    const char *fn = "fmi3InstantiateCoSimulation";
    Instance *c = instantiate(fn, instanceName, instantiationToken, COSIM_CS, resourcePath,
                              loggingOn, instanceEnvironment, logMessage);
    (void)visible;
    (void)earlyReturnAllowed; /* steps never return early */
    (void)requiredIntermediateVariables;
    (void)intermediateUpdate;
    if (c && (eventModeUsed || nRequiredIntermediateVariables > 0)) {
        cosim_fail(c, "%s: %s", fn,
                   eventModeUsed ? "eventModeUsed: the FMU has no event mode (hasEventMode "
                                   "is false)"
                                 : "requiredIntermediateVariables: the FMU provides no "
                                   "intermediate update");
        cosim_free(c);
        return NULL;
    }
    return c;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption) {
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn; (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: this FMU provides Co-Simulation "
                   "(and Model Exchange for continuous components), not Scheduled Execution");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { cosim_free((Instance *)instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    const char *fn = "fmi3EnterInitializationMode";
    ENTER(fn, S_INSTANTIATED);
    (void)toleranceDefined;
    (void)tolerance;
    if (cosim_setup_experiment(c, fn, startTime, stopTimeDefined, stopTime)) return fmi3Error;
    return ST(cosim_enter_initialization(c));
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    ENTER("fmi3ExitInitializationMode", S_INIT);
    return ST(cosim_exit_initialization(c, "fmi3ExitInitializationMode"));
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    ENTER_ME("fmi3EnterEventMode", S_EVENT | S_CONTINUOUS);
    return ST(cosim_enter_event_mode(c));
}

/* Also accepted from the error state, as fmi2Terminate is. */
fmi3Status fmi3Terminate(fmi3Instance instance) {
    ENTER("fmi3Terminate", S_RUNNING | S_ERROR);
    return ST(cosim_terminate(c));
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    ENTER("fmi3Reset", S_ANY);
    return ST(cosim_reset(c));
}

/* -- getters and setters: Float64 and Int32 variables; no others ---------------------- */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t nValues) {
    ENTER("fmi3GetFloat64", S_ANY);
    return ST(cosim_get(c, "fmi3GetFloat64", vr, nvr, COSIM_REAL, values, NULL, nValues));
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    ENTER("fmi3SetFloat64", SETTABLE);
    return ST(cosim_set(c, "fmi3SetFloat64", vr, nvr, COSIM_REAL, values, NULL, nValues));
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 values[], size_t nValues) {
    ENTER("fmi3GetInt32", S_ANY);
    return ST(cosim_get(c, "fmi3GetInt32", vr, nvr, COSIM_INTEGER, NULL, values, nValues));
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 values[], size_t nValues) {
    ENTER("fmi3SetInt32", SETTABLE);
    return ST(cosim_set(c, "fmi3SetInt32", vr, nvr, COSIM_INTEGER, NULL, values, nValues));
}

/* One getter and one setter of a type without variables. */
#define NO_SUCH_TYPE(T, CT)                                                               \
    fmi3Status fmi3Get##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                          CT values[], size_t nValues) {                                  \
        ENTER("fmi3Get" #T, S_ANY);                                                       \
        (void)values; (void)nValues;                                                      \
        return ST(cosim_no_such_type(c, "fmi3Get" #T, vr, nvr));                          \
    }                                                                                     \
    fmi3Status fmi3Set##T(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, \
                          const CT values[], size_t nValues) {                            \
        ENTER("fmi3Set" #T, S_ANY);                                                       \
        (void)values; (void)nValues;                                                      \
        return ST(cosim_no_such_type(c, "fmi3Set" #T, vr, nvr));                          \
    }

NO_SUCH_TYPE(Float32, fmi3Float32)
NO_SUCH_TYPE(Int8, fmi3Int8)
NO_SUCH_TYPE(UInt8, fmi3UInt8)
NO_SUCH_TYPE(Int16, fmi3Int16)
NO_SUCH_TYPE(UInt16, fmi3UInt16)
NO_SUCH_TYPE(UInt32, fmi3UInt32)
NO_SUCH_TYPE(Int64, fmi3Int64)
NO_SUCH_TYPE(UInt64, fmi3UInt64)
NO_SUCH_TYPE(Boolean, fmi3Boolean)
NO_SUCH_TYPE(String, fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    ENTER("fmi3GetBinary", S_ANY);
    (void)valueSizes; (void)values; (void)nValues;
    return ST(cosim_no_such_type(c, "fmi3GetBinary", vr, nvr));
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    ENTER("fmi3SetBinary", S_ANY);
    (void)valueSizes; (void)values; (void)nValues;
    return ST(cosim_no_such_type(c, "fmi3SetBinary", vr, nvr));
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock values[]) {
    ENTER("fmi3GetClock", S_ANY);
    (void)values;
    return ST(cosim_no_such_type(c, "fmi3GetClock", vr, nvr));
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock values[]) {
    ENTER("fmi3SetClock", S_ANY);
    (void)values;
    return ST(cosim_no_such_type(c, "fmi3SetClock", vr, nvr));
}

/* -- dependencies: in modelDescription.xml only (providesPerElementDependencies is false,
 * so FMI 3.0 does not allow these calls) ------------------------------------------------ */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    ENTER("fmi3GetNumberOfVariableDependencies", S_ANY);
    (void)valueReference; (void)nDependencies;
    return ST(cosim_fail(c, "fmi3GetNumberOfVariableDependencies: providesPerElementDependencies "
                            "is false (see ModelStructure in modelDescription.xml)"));
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    ENTER("fmi3GetVariableDependencies", S_ANY);
    (void)dependent; (void)elementIndicesOfDependent; (void)independents;
    (void)elementIndicesOfIndependents; (void)dependencyKinds; (void)nDependencies;
    return ST(cosim_fail(c, "fmi3GetVariableDependencies: providesPerElementDependencies is "
                            "false (see ModelStructure in modelDescription.xml)"));
}

/* -- FMU state ------------------------------------------------------------------------ */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *state) {
    ENTER("fmi3GetFMUState", S_ANY);
    return ST(cosim_get_state(c, "fmi3GetFMUState", state));
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState state) {
    ENTER("fmi3SetFMUState", S_ANY);
    return ST(cosim_set_state(c, "fmi3SetFMUState", state));
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *state) {
    ENTER("fmi3FreeFMUState", S_ANY);
    return ST(cosim_free_state(c, "fmi3FreeFMUState", state));
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState state,
                                      size_t *size) {
    ENTER("fmi3SerializedFMUStateSize", S_ANY);
    return ST(cosim_state_size(c, "fmi3SerializedFMUStateSize", state, size));
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState state,
                                 fmi3Byte serializedState[], size_t size) {
    ENTER("fmi3SerializeFMUState", S_ANY);
    return ST(cosim_serialize_state(c, "fmi3SerializeFMUState", state, serializedState, size));
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *state) {
    ENTER("fmi3DeserializeFMUState", S_ANY);
    return ST(cosim_deserialize_state(c, "fmi3DeserializeFMUState", serializedState, size,
                                      state));
}

/* -- derivatives ---------------------------------------------------------------------- */

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                        size_t nUnknowns, const fmi3ValueReference knowns[],
                                        size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                        fmi3Float64 sensitivity[], size_t nSensitivity) {
    ENTER("fmi3GetDirectionalDerivative", DERIVABLE);
    return ST(cosim_directional(c, "fmi3GetDirectionalDerivative", unknowns, nUnknowns, knowns,
                                nKnowns, seed, nSeed, sensitivity, nSensitivity));
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[],
                                    size_t nUnknowns, const fmi3ValueReference knowns[],
                                    size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
                                    fmi3Float64 sensitivity[], size_t nSensitivity) {
    ENTER("fmi3GetAdjointDerivative", DERIVABLE);
    return ST(cosim_adjoint(c, "fmi3GetAdjointDerivative", unknowns, nUnknowns, knowns,
                            nKnowns, seed, nSeed, sensitivity, nSensitivity));
}

/* -- not provided: configuration mode, clocks, Scheduled Execution -------------------- */

#define NOT_PROVIDED(fn, why) \
    return ST(cosim_fail(c, "%s: %s", fn, why))
#define NO_CLOCKS "the FMU has no clocks"

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance) {
    ENTER("fmi3EnterConfigurationMode", S_ANY);
    NOT_PROVIDED("fmi3EnterConfigurationMode", "the FMU has no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance) {
    ENTER("fmi3ExitConfigurationMode", S_ANY);
    NOT_PROVIDED("fmi3ExitConfigurationMode", "the FMU has no structural parameters");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                  size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    ENTER("fmi3GetIntervalDecimal", S_ANY);
    (void)vr; (void)nvr; (void)intervals; (void)qualifiers;
    NOT_PROVIDED("fmi3GetIntervalDecimal", NO_CLOCKS);
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    ENTER("fmi3GetIntervalFraction", S_ANY);
    (void)vr; (void)nvr; (void)counters; (void)resolutions; (void)qualifiers;
    NOT_PROVIDED("fmi3GetIntervalFraction", NO_CLOCKS);
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                               size_t nvr, fmi3Float64 shifts[]) {
    ENTER("fmi3GetShiftDecimal", S_ANY);
    (void)vr; (void)nvr; (void)shifts;
    NOT_PROVIDED("fmi3GetShiftDecimal", NO_CLOCKS);
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    ENTER("fmi3GetShiftFraction", S_ANY);
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3GetShiftFraction", NO_CLOCKS);
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                  size_t nvr, const fmi3Float64 intervals[]) {
    ENTER("fmi3SetIntervalDecimal", S_ANY);
    (void)vr; (void)nvr; (void)intervals;
    NOT_PROVIDED("fmi3SetIntervalDecimal", NO_CLOCKS);
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    ENTER("fmi3SetIntervalFraction", S_ANY);
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3SetIntervalFraction", NO_CLOCKS);
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                               size_t nvr, const fmi3Float64 shifts[]) {
    ENTER("fmi3SetShiftDecimal", S_ANY);
    (void)vr; (void)nvr; (void)shifts;
    NOT_PROVIDED("fmi3SetShiftDecimal", NO_CLOCKS);
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                size_t nvr, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    ENTER("fmi3SetShiftFraction", S_ANY);
    (void)vr; (void)nvr; (void)counters; (void)resolutions;
    NOT_PROVIDED("fmi3SetShiftFraction", NO_CLOCKS);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    ENTER("fmi3ActivateModelPartition", S_ANY);
    (void)clockReference; (void)activationTime;
    NOT_PROVIDED("fmi3ActivateModelPartition", "a Scheduled Execution function; this instance "
                                               "is not one");
}

/* -- discrete states and model exchange ----------------------------------------------- */

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance) {
    ENTER_ME("fmi3EvaluateDiscreteStates", S_EVENT | S_CONTINUOUS);
    return fmi3OK; /* no discrete states */
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    ENTER_ME("fmi3UpdateDiscreteStates", S_EVENT);
    if (!discreteStatesNeedUpdate || !terminateSimulation || !nominalsOfContinuousStatesChanged ||
        !valuesOfContinuousStatesChanged || !nextEventTimeDefined || !nextEventTime)
        return ST(cosim_fail(c, "fmi3UpdateDiscreteStates: NULL argument"));
    *discreteStatesNeedUpdate = *terminateSimulation = fmi3False;
    *nominalsOfContinuousStatesChanged = *valuesOfContinuousStatesChanged = fmi3False;
    *nextEventTimeDefined = fmi3False;
    *nextEventTime = 0.0;
    return fmi3OK;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance) {
    ENTER_ME("fmi3EnterContinuousTimeMode", S_EVENT);
    return ST(cosim_enter_continuous_time_mode(c));
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    ENTER_ME("fmi3CompletedIntegratorStep", S_CONTINUOUS);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!enterEventMode || !terminateSimulation)
        return ST(cosim_fail(c, "fmi3CompletedIntegratorStep: NULL argument"));
    *enterEventMode = *terminateSimulation = fmi3False;
    return ST(cosim_completed_integrator_step(c, "fmi3CompletedIntegratorStep"));
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    ENTER_ME("fmi3SetTime", S_EVENT | S_CONTINUOUS);
    return ST(cosim_set_time(c, "fmi3SetTime", time));
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 x[], size_t nx) {
    ENTER_ME("fmi3SetContinuousStates", S_EVENT | S_CONTINUOUS);
    return ST(cosim_set_continuous_states(c, "fmi3SetContinuousStates", x, nx));
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nx) {
    ENTER_ME("fmi3GetContinuousStateDerivatives", S_ANY);
    return ST(cosim_get_derivatives(c, "fmi3GetContinuousStateDerivatives", derivatives, nx));
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 indicators[], size_t ni) {
    ENTER_ME("fmi3GetEventIndicators", S_ANY);
    (void)indicators;
    return ST(cosim_get_event_indicators(c, "fmi3GetEventIndicators", ni));
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 x[], size_t nx) {
    ENTER_ME("fmi3GetContinuousStates", S_ANY);
    return ST(cosim_get_continuous_states(c, "fmi3GetContinuousStates", x, nx));
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nx) {
    ENTER_ME("fmi3GetNominalsOfContinuousStates", S_ANY);
    return ST(cosim_get_nominals(c, "fmi3GetNominalsOfContinuousStates", nominals, nx));
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *n) {
    ENTER_ME("fmi3GetNumberOfEventIndicators", S_ANY);
    if (!n) return ST(cosim_fail(c, "fmi3GetNumberOfEventIndicators: NULL argument"));
    *n = 0;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *n) {
    ENTER_ME("fmi3GetNumberOfContinuousStates", S_ANY);
    if (!n) return ST(cosim_fail(c, "fmi3GetNumberOfContinuousStates: NULL argument"));
    *n = (size_t)CFG->nx;
    return fmi3OK;
}

/* -- co-simulation ------------------------------------------------------------------- */

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    ENTER_CS("fmi3EnterStepMode", S_ANY);
    NOT_PROVIDED("fmi3EnterStepMode", "the FMU has no event mode (hasEventMode is false): "
                                      "it is in step mode after fmi3ExitInitializationMode");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[],
                                    size_t nvr, const fmi3Int32 orders[], fmi3Float64 values[],
                                    size_t nValues) {
    ENTER_CS("fmi3GetOutputDerivatives", S_ANY);
    (void)vr; (void)nvr; (void)orders; (void)values; (void)nValues;
    NOT_PROVIDED("fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    int status;
    ENTER_CS("fmi3DoStep", S_STEP_COMPLETE);
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!eventHandlingNeeded || !terminateSimulation || !earlyReturn || !lastSuccessfulTime)
        return ST(cosim_fail(c, "fmi3DoStep: NULL argument"));
    status = cosim_do_step(c, "fmi3DoStep", currentCommunicationPoint, communicationStepSize);
    *eventHandlingNeeded = *terminateSimulation = *earlyReturn = fmi3False;
    *lastSuccessfulTime = c->t; /* after a failure: the start of the step */
    return ST(status);
}
