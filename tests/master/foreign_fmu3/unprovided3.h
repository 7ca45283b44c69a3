/* The FMI 3.0 functions a hand-written test FMU does not provide: each logs through the
 * FMU's refuse(instance, message) and returns fmi3Error (the instantiate functions of the
 * other interfaces return NULL). Include after defining refuse() and MODEL (the FMU's name),
 * and after the value functions the FMU does provide: define PROVIDES_INT64 if it provides
 * fmi3Get/SetInt64, LACKS_INT32_BOOLEAN if it provides neither fmi3Get/SetInt32 nor
 * fmi3Get/SetBoolean.
 */
#define NO(fn, args) fmi3Status fn args { return refuse(instance, #fn ": not provided by " MODEL); }
#define NOVAL(T, CT)                                                                              \
    NO(fmi3Get##T, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, CT v[], size_t nv)) \
    NO(fmi3Set##T, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const CT v[], size_t nv))
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
NOVAL(Float32, fmi3Float32) NOVAL(Int8, fmi3Int8) NOVAL(UInt8, fmi3UInt8) NOVAL(Int16, fmi3Int16)
NOVAL(UInt16, fmi3UInt16) NOVAL(UInt32, fmi3UInt32)
#ifndef PROVIDES_INT64
NOVAL(Int64, fmi3Int64)
#endif
#ifdef LACKS_INT32_BOOLEAN
NOVAL(Int32, fmi3Int32) NOVAL(Boolean, fmi3Boolean)
#endif
NOVAL(UInt64, fmi3UInt64) NOVAL(String, fmi3String)
NO(fmi3GetBinary, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t sz[], fmi3Binary v[], size_t nv))
NO(fmi3SetBinary, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const size_t sz[], const fmi3Binary v[], size_t nv))
NO(fmi3GetClock, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock v[]))
NO(fmi3SetClock, (fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock v[]))
NO(fmi3EnterEventMode, (fmi3Instance instance))
NO(fmi3Reset, (fmi3Instance instance))
NO(fmi3GetNumberOfVariableDependencies, (fmi3Instance instance, fmi3ValueReference vr, size_t *n))
NO(fmi3GetVariableDependencies, (fmi3Instance instance, fmi3ValueReference d, size_t e[], fmi3ValueReference i[], size_t ei[], fmi3DependencyKind k[], size_t n))
NO(fmi3GetFMUState, (fmi3Instance instance, fmi3FMUState *s))
NO(fmi3SetFMUState, (fmi3Instance instance, fmi3FMUState s))
NO(fmi3FreeFMUState, (fmi3Instance instance, fmi3FMUState *s))
NO(fmi3SerializedFMUStateSize, (fmi3Instance instance, fmi3FMUState s, size_t *n))
NO(fmi3SerializeFMUState, (fmi3Instance instance, fmi3FMUState s, fmi3Byte b[], size_t n))
NO(fmi3DeserializeFMUState, (fmi3Instance instance, const fmi3Byte b[], size_t n, fmi3FMUState *s))
NO(fmi3GetDirectionalDerivative, (fmi3Instance instance, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[], size_t ns, fmi3Float64 o[], size_t no))
NO(fmi3GetAdjointDerivative, (fmi3Instance instance, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[], size_t nk, const fmi3Float64 s[], size_t ns, fmi3Float64 o[], size_t no))
NO(fmi3EnterConfigurationMode, (fmi3Instance instance))
NO(fmi3ExitConfigurationMode, (fmi3Instance instance))
NO(fmi3GetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 i[], fmi3IntervalQualifier q[]))
NO(fmi3GetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[], fmi3UInt64 r[], fmi3IntervalQualifier q[]))
NO(fmi3GetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3Float64 s[]))
NO(fmi3GetShiftFraction, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c[], fmi3UInt64 r[]))
NO(fmi3SetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 i[]))
NO(fmi3SetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[], const fmi3UInt64 r[]))
NO(fmi3SetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Float64 s[]))
NO(fmi3SetShiftFraction, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c[], const fmi3UInt64 r[]))
NO(fmi3EvaluateDiscreteStates, (fmi3Instance instance))
NO(fmi3UpdateDiscreteStates, (fmi3Instance instance, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *c, fmi3Boolean *d, fmi3Boolean *e, fmi3Float64 *f))
NO(fmi3EnterContinuousTimeMode, (fmi3Instance instance))
NO(fmi3CompletedIntegratorStep, (fmi3Instance instance, fmi3Boolean a, fmi3Boolean *b, fmi3Boolean *c))
NO(fmi3SetTime, (fmi3Instance instance, fmi3Float64 t))
NO(fmi3SetContinuousStates, (fmi3Instance instance, const fmi3Float64 x[], size_t n))
NO(fmi3GetContinuousStateDerivatives, (fmi3Instance instance, fmi3Float64 x[], size_t n))
NO(fmi3GetEventIndicators, (fmi3Instance instance, fmi3Float64 x[], size_t n))
NO(fmi3GetContinuousStates, (fmi3Instance instance, fmi3Float64 x[], size_t n))
NO(fmi3GetNominalsOfContinuousStates, (fmi3Instance instance, fmi3Float64 x[], size_t n))
NO(fmi3GetNumberOfEventIndicators, (fmi3Instance instance, size_t *n))
NO(fmi3GetNumberOfContinuousStates, (fmi3Instance instance, size_t *n))
NO(fmi3EnterStepMode, (fmi3Instance instance))
NO(fmi3GetOutputDerivatives, (fmi3Instance instance, const fmi3ValueReference vr[], size_t n, const fmi3Int32 o[], fmi3Float64 v[], size_t nv))
NO(fmi3ActivateModelPartition, (fmi3Instance instance, fmi3ValueReference c, fmi3Float64 t))

fmi3Instance fmi3InstantiateModelExchange(fmi3String a, fmi3String b, fmi3String c, fmi3Boolean d,
                                          fmi3Boolean e, fmi3InstanceEnvironment f,
                                          fmi3LogMessageCallback g) {
    return NULL;
}
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String a, fmi3String b, fmi3String c,
                                               fmi3Boolean d, fmi3Boolean e,
                                               fmi3InstanceEnvironment f, fmi3LogMessageCallback g,
                                               fmi3ClockUpdateCallback h,
                                               fmi3LockPreemptionCallback i,
                                               fmi3UnlockPreemptionCallback j) {
    return NULL;
}
