/* The FMI 3.0 functions the C test FMU does not implement (fmpy looks every one up): each
 * returns fmi3Error. A translation unit of its own, without fmi3Functions.h: on the x86-64
 * and AArch64 C calling conventions a function that takes no parameter may be called with
 * any (the caller cleans up), so one definition serves every signature. */
#define STUB(name) int name(void) { return 3; /* fmi3Error */ }
STUB(fmi3ActivateModelPartition) STUB(fmi3CompletedIntegratorStep)
STUB(fmi3DeserializeFMUState) STUB(fmi3EnterConfigurationMode)
STUB(fmi3EnterContinuousTimeMode) STUB(fmi3EnterEventMode) STUB(fmi3EnterStepMode)
STUB(fmi3EvaluateDiscreteStates) STUB(fmi3ExitConfigurationMode) STUB(fmi3FreeFMUState)
STUB(fmi3GetAdjointDerivative) STUB(fmi3GetClock) STUB(fmi3GetContinuousStateDerivatives)
STUB(fmi3GetContinuousStates) STUB(fmi3GetDirectionalDerivative) STUB(fmi3GetEventIndicators)
STUB(fmi3GetFMUState) STUB(fmi3GetIntervalDecimal) STUB(fmi3GetIntervalFraction)
STUB(fmi3GetNominalsOfContinuousStates) STUB(fmi3GetNumberOfContinuousStates)
STUB(fmi3GetNumberOfEventIndicators) STUB(fmi3GetNumberOfVariableDependencies)
STUB(fmi3GetOutputDerivatives) STUB(fmi3GetShiftDecimal) STUB(fmi3GetShiftFraction)
STUB(fmi3GetVariableDependencies) STUB(fmi3InstantiateModelExchange)
STUB(fmi3InstantiateScheduledExecution) STUB(fmi3Reset) STUB(fmi3SerializeFMUState)
STUB(fmi3SerializedFMUStateSize) STUB(fmi3SetBinary) STUB(fmi3SetClock)
STUB(fmi3SetContinuousStates) STUB(fmi3SetFMUState) STUB(fmi3SetIntervalDecimal)
STUB(fmi3SetIntervalFraction) STUB(fmi3SetShiftDecimal) STUB(fmi3SetShiftFraction)
STUB(fmi3SetTime) STUB(fmi3UpdateDiscreteStates)
