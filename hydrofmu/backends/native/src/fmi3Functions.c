/*
 * hydrofmu's FMI 3.0 layer, written once for every native FMU: Co-Simulation (without event
 * mode, hasEventMode false), and Model Exchange for the models with an ODE form (HF_HAS_ODE).
 * Each function maps onto the instance (instance.h), the same instance and model files as the
 * FMI 2.0 layer (fmi2Functions.c); what is FMI 3.0's own is here: the types and their many
 * getters and setters (Float64 and Int32 are the FMU's; the others have no variables), the
 * log callback, the initialisation arguments, the discrete-state update and the step results.
 * Clocks, configuration mode, scheduled execution and partial derivatives are not provided:
 * each of those calls is an fmi3Error with a message that says so.
 */
#include <stdlib.h>

#include "fmi3Functions.h"

#include "config.h"
#include "instance.h"

static const HfApi API = {"fmi3", "instantiation token", "Float64", "Int32"};

/* fmi3ValueReference and fmi3Int32 are the instance's unsigned int and int. */
typedef char value_reference_is_unsigned_int[sizeof(fmi3ValueReference) == sizeof(unsigned int)
                                             ? 1 : -1];
typedef char int32_is_int[sizeof(fmi3Int32) == sizeof(int) ? 1 : -1];

typedef struct {
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback log_message; /* may be NULL: FMI 3.0 allows a host without one */
} Host;

static void log_message(void *host, const char *name, HfStatus status, const char *category,
                        const char *text) {
    const Host *h = (const Host *)host;
    (void)name; /* FMI 3.0's callback has no instance name: the environment tells */
    if (h->log_message) h->log_message(h->environment, (fmi3Status)status, category, text);
}

/* The FMI 3.0 standard's state machine (sec. 2.3, 3.2 and 4.2: the "allowed function calls"
 * of each state), one row a function: CS_<function> and ME_<function> are the states it may
 * be called in by a co-simulation and by a model-exchange instance (0: not for that
 * interface; this FMU's co-simulation has no event mode). After an error the instance is in
 * HF_S_ERROR, FMI 3.0's Terminated entered on an error: what Terminated allows, and what the
 * super state FMU State Settable allows everywhere (debug logging, reset, the FMU state).
 * Conditions on the variables are the instance's. fmi3FreeInstance is allowed everywhere. */
#define I HF_S_INSTANTIATED
#define N HF_S_INITIALIZATION
#define S HF_S_STEP
#define V HF_S_EVENT
#define C HF_S_CONTINUOUS
#define T HF_S_TERMINATED
#define E HF_S_ERROR
#define K HF_S_CONFIGURATION
#define SETTABLE (I | N | S | V | C | T | E | K) /* FMU State Settable: every state */
/*      function                               co-simulation         model exchange         */
#define CS_fmi3SetDebugLogging                 SETTABLE
#define ME_fmi3SetDebugLogging                                       SETTABLE
#define CS_fmi3Reset                           SETTABLE
#define ME_fmi3Reset                                                 SETTABLE
#define CS_fmi3GetFMUState                     SETTABLE
#define ME_fmi3GetFMUState                                           SETTABLE
#define CS_fmi3SetFMUState                     SETTABLE
#define ME_fmi3SetFMUState                                           SETTABLE
#define CS_fmi3FreeFMUState                    SETTABLE
#define ME_fmi3FreeFMUState                                          SETTABLE
#define CS_fmi3SerializedFMUStateSize          SETTABLE
#define ME_fmi3SerializedFMUStateSize                                SETTABLE
#define CS_fmi3SerializeFMUState               SETTABLE
#define ME_fmi3SerializeFMUState                                     SETTABLE
#define CS_fmi3DeserializeFMUState             SETTABLE
#define ME_fmi3DeserializeFMUState                                   SETTABLE
#define CS_fmi3EnterInitializationMode         I
#define ME_fmi3EnterInitializationMode                               I
#define CS_fmi3ExitInitializationMode          N
#define ME_fmi3ExitInitializationMode                                N
#define CS_fmi3EnterEventMode                  0 /* S with event mode */
#define ME_fmi3EnterEventMode                                        C
#define CS_fmi3Terminate                       S
#define ME_fmi3Terminate                                             (V | C)
#define CS_fmi3GetFloat64                      (N | S | T | E)
#define ME_fmi3GetFloat64                                            (N | V | C | T | E)
#define CS_fmi3SetFloat64                      (I | N | S)
#define ME_fmi3SetFloat64                                            (I | N | V | C)
#define CS_fmi3GetVariable                     CS_fmi3GetFloat64 /* every other type */
#define ME_fmi3GetVariable                                           ME_fmi3GetFloat64
#define CS_fmi3SetFloat32                      CS_fmi3SetFloat64
#define ME_fmi3SetFloat32                                            ME_fmi3SetFloat64
#define CS_fmi3SetVariable                     (I | N | S) /* the types not continuous */
#define ME_fmi3SetVariable                                           (I | N | V)
#define CS_fmi3GetNumberOfVariableDependencies SETTABLE
#define ME_fmi3GetNumberOfVariableDependencies                       SETTABLE
#define CS_fmi3GetVariableDependencies         SETTABLE
#define ME_fmi3GetVariableDependencies                               SETTABLE
#define CS_fmi3GetDirectionalDerivative        (N | S | T | E)
#define ME_fmi3GetDirectionalDerivative                              (N | V | C | T | E)
#define CS_fmi3GetAdjointDerivative            CS_fmi3GetDirectionalDerivative
#define ME_fmi3GetAdjointDerivative                                  ME_fmi3GetDirectionalDerivative
#define CS_fmi3EnterConfigurationMode          (I | S)
#define ME_fmi3EnterConfigurationMode                                (I | V)
#define CS_fmi3ExitConfigurationMode           K
#define ME_fmi3ExitConfigurationMode                                 K
#define CS_fmi3GetClock                        0
#define ME_fmi3GetClock                                              V
#define CS_fmi3SetClock                        0
#define ME_fmi3SetClock                                              V
#define CS_fmi3GetInterval                     N /* Decimal and Fraction */
#define ME_fmi3GetInterval                                           (N | V)
#define CS_fmi3SetInterval                     N
#define ME_fmi3SetInterval                                           (N | V)
#define CS_fmi3GetShift                        N
#define ME_fmi3GetShift                                              (N | V)
#define CS_fmi3SetShift                        N
#define ME_fmi3SetShift                                              (N | V)
#define CS_fmi3EvaluateDiscreteStates          0
#define ME_fmi3EvaluateDiscreteStates                                V
#define CS_fmi3UpdateDiscreteStates            0
#define ME_fmi3UpdateDiscreteStates                                  V
#define CS_fmi3ActivateModelPartition          0 /* scheduled execution */
#define ME_fmi3ActivateModelPartition                                0
#define CS_fmi3EnterStepMode                   V /* from event mode: never, here */
#define ME_fmi3EnterStepMode                                         0
#define CS_fmi3DoStep                          S
#define ME_fmi3DoStep                                                0
#define CS_fmi3GetOutputDerivatives            (S | T | E)
#define ME_fmi3GetOutputDerivatives                                  0
#define CS_fmi3EnterContinuousTimeMode         0
#define ME_fmi3EnterContinuousTimeMode                               V
#define CS_fmi3CompletedIntegratorStep         0
#define ME_fmi3CompletedIntegratorStep                               C
#define CS_fmi3SetTime                         0
#define ME_fmi3SetTime                                               C
#define CS_fmi3SetContinuousStates             0
#define ME_fmi3SetContinuousStates                                   C
#define CS_fmi3GetContinuousStateDerivatives   0
#define ME_fmi3GetContinuousStateDerivatives                         (N | V | C | T | E)
#define CS_fmi3GetEventIndicators              0
#define ME_fmi3GetEventIndicators                                    (N | V | C | T | E)
#define CS_fmi3GetContinuousStates             0
#define ME_fmi3GetContinuousStates                                   (N | V | C | T | E)
#define CS_fmi3GetNominalsOfContinuousStates   0
#define ME_fmi3GetNominalsOfContinuousStates                         (N | V | C | T | E)
#define CS_fmi3GetNumberOfEventIndicators      0
#define ME_fmi3GetNumberOfEventIndicators                            (I | V | K)
#define CS_fmi3GetNumberOfContinuousStates     0
#define ME_fmi3GetNumberOfContinuousStates                           (I | V | K)

/* The instance of the call and its row of the table (`row`: the function's, or the row it
 * shares): an fmi3Error for a NULL instance or a call in a state the row does not allow. */
#define ENTER_ROW(c, function, row)                                                        \
    HfInstance *in = (HfInstance *)(c);                                                    \
    if (!in || !hf_allowed(in, #function, CS_##row, ME_##row)) return fmi3Error
#define ENTER(c, function) ENTER_ROW(c, function, function)

#define CALL(function, ...) (fmi3Status) function(in, __VA_ARGS__)

/* Scalar variables only: as many values as value references. */
#define SCALARS(function, n_vr, n_values)                                                  \
    if ((n_vr) != (n_values))                                                              \
        return (fmi3Status)hf_fail(in, "%s: %zu values for %zu value references; every "   \
                                       "variable of this FMU is a scalar", function,       \
                                   (size_t)(n_values), (size_t)(n_vr))

/* -------------------------------------------------------------------- FMI: the instance */

const char *fmi3GetVersion(void) { return fmi3Version; }

static fmi3Instance instantiate(const char *function, fmi3String name, fmi3String token,
                                int model_exchange, fmi3Boolean logging_on,
                                fmi3InstanceEnvironment environment,
                                fmi3LogMessageCallback log) {
    Host *host = (Host *)malloc(sizeof *host);
    if (!host) {
        if (log) log(environment, fmi3Error, "logStatusError", "out of memory");
        return NULL;
    }
    host->environment = environment;
    host->log_message = log;
    return hf_instantiate(&API, function, name, token, model_exchange, logging_on,
                          log_message, host);
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token,
                                          fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging_on,
                                          fmi3InstanceEnvironment environment,
                                          fmi3LogMessageCallback log) {
    (void)resources;
    (void)visible;
    return instantiate("fmi3InstantiateModelExchange", name, token, 1, logging_on,
                       environment, log);
}

/* The FMU has no event mode (hasEventMode is false) and never returns early, so
 * eventModeUsed, earlyReturnAllowed and the intermediate update are not used. */
fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token,
                                         fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging_on, fmi3Boolean event_mode_used,
                                         fmi3Boolean early_return_allowed,
                                         const fmi3ValueReference intermediate[],
                                         size_t n_intermediate,
                                         fmi3InstanceEnvironment environment,
                                         fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback intermediate_update) {
    (void)resources; (void)visible; (void)event_mode_used; (void)early_return_allowed;
    (void)intermediate; (void)n_intermediate; (void)intermediate_update;
    return instantiate("fmi3InstantiateCoSimulation", name, token, 0, logging_on, environment,
                       log);
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token,
                                               fmi3String resources, fmi3Boolean visible,
                                               fmi3Boolean logging_on,
                                               fmi3InstanceEnvironment environment,
                                               fmi3LogMessageCallback log,
                                               fmi3ClockUpdateCallback clock_update,
                                               fmi3LockPreemptionCallback lock,
                                               fmi3UnlockPreemptionCallback unlock) {
    (void)name; (void)token; (void)resources; (void)visible; (void)logging_on;
    (void)clock_update; (void)lock; (void)unlock;
    if (log)
        log(environment, fmi3Error, "logStatusError",
            "fmi3InstantiateScheduledExecution: " HF_IDENTIFIER " has no scheduled-execution "
            "interface (co-simulation and model exchange only)");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c) { hf_free((HfInstance *)c); }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean logging_on, size_t n,
                               const fmi3String categories[]) {
    ENTER(c, fmi3SetDebugLogging);
    return CALL(hf_set_debug_logging, "fmi3SetDebugLogging", logging_on, n, categories);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolerance_defined,
                                       fmi3Float64 tolerance, fmi3Float64 start_time,
                                       fmi3Boolean stop_time_defined, fmi3Float64 stop_time) {
    ENTER(c, fmi3EnterInitializationMode);
    (void)tolerance_defined;
    (void)tolerance;
    (void)stop_time_defined;
    (void)stop_time;
    if (hf_setup_experiment(in, "fmi3EnterInitializationMode", start_time)) return fmi3Error;
    return (fmi3Status)hf_enter_initialization_mode(in);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    ENTER(c, fmi3ExitInitializationMode);
    return CALL(hf_exit_initialization_mode, "fmi3ExitInitializationMode");
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    ENTER(c, fmi3EnterEventMode);
    return (fmi3Status)hf_enter_event_mode(in);
}

fmi3Status fmi3Terminate(fmi3Instance c) {
    ENTER(c, fmi3Terminate);
    return (fmi3Status)hf_terminate(in);
}

fmi3Status fmi3Reset(fmi3Instance c) {
    ENTER(c, fmi3Reset);
    return (fmi3Status)hf_reset(in);
}

/* ------------------------------------------------------------------ FMI: the variables */

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          fmi3Float64 value[], size_t n_values) {
    ENTER(c, fmi3GetFloat64);
    SCALARS("fmi3GetFloat64", n, n_values);
    return CALL(hf_get_real, "fmi3GetFloat64", vr, n, value);
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 value[], size_t n_values) {
    ENTER(c, fmi3SetFloat64);
    SCALARS("fmi3SetFloat64", n, n_values);
    return CALL(hf_set_real, "fmi3SetFloat64", vr, n, value);
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        fmi3Int32 value[], size_t n_values) {
    ENTER_ROW(c, fmi3GetInt32, fmi3GetVariable);
    SCALARS("fmi3GetInt32", n, n_values);
    return CALL(hf_get_integer, "fmi3GetInt32", vr, n, value);
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        const fmi3Int32 value[], size_t n_values) {
    ENTER_ROW(c, fmi3SetInt32, fmi3SetVariable);
    (void)value;
    SCALARS("fmi3SetInt32", n, n_values);
    return CALL(hf_set_integer, "fmi3SetInt32", vr, n);
}

/* The types this FMU has no variables of. */
#define NO_VARIABLES(function, row, type)                                                 \
    fmi3Status function(fmi3Instance c, const fmi3ValueReference vr[], size_t n,           \
                        type value[], size_t n_values) {                                  \
        ENTER_ROW(c, function, row);                                                      \
        (void)vr;                                                                         \
        (void)value;                                                                      \
        (void)n_values;                                                                   \
        return CALL(hf_no_variables, #function, n);                                       \
    }
NO_VARIABLES(fmi3GetFloat32, fmi3GetVariable, fmi3Float32)
NO_VARIABLES(fmi3SetFloat32, fmi3SetFloat32, const fmi3Float32)
NO_VARIABLES(fmi3GetInt8, fmi3GetVariable, fmi3Int8)
NO_VARIABLES(fmi3SetInt8, fmi3SetVariable, const fmi3Int8)
NO_VARIABLES(fmi3GetUInt8, fmi3GetVariable, fmi3UInt8)
NO_VARIABLES(fmi3SetUInt8, fmi3SetVariable, const fmi3UInt8)
NO_VARIABLES(fmi3GetInt16, fmi3GetVariable, fmi3Int16)
NO_VARIABLES(fmi3SetInt16, fmi3SetVariable, const fmi3Int16)
NO_VARIABLES(fmi3GetUInt16, fmi3GetVariable, fmi3UInt16)
NO_VARIABLES(fmi3SetUInt16, fmi3SetVariable, const fmi3UInt16)
NO_VARIABLES(fmi3GetUInt32, fmi3GetVariable, fmi3UInt32)
NO_VARIABLES(fmi3SetUInt32, fmi3SetVariable, const fmi3UInt32)
NO_VARIABLES(fmi3GetInt64, fmi3GetVariable, fmi3Int64)
NO_VARIABLES(fmi3SetInt64, fmi3SetVariable, const fmi3Int64)
NO_VARIABLES(fmi3GetUInt64, fmi3GetVariable, fmi3UInt64)
NO_VARIABLES(fmi3SetUInt64, fmi3SetVariable, const fmi3UInt64)
NO_VARIABLES(fmi3GetBoolean, fmi3GetVariable, fmi3Boolean)
NO_VARIABLES(fmi3SetBoolean, fmi3SetVariable, const fmi3Boolean)
NO_VARIABLES(fmi3GetString, fmi3GetVariable, fmi3String)
NO_VARIABLES(fmi3SetString, fmi3SetVariable, const fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         size_t sizes[], fmi3Binary value[], size_t n_values) {
    ENTER_ROW(c, fmi3GetBinary, fmi3GetVariable);
    (void)vr; (void)sizes; (void)value; (void)n_values;
    return CALL(hf_no_variables, "fmi3GetBinary", n);
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         const size_t sizes[], const fmi3Binary value[], size_t n_values) {
    ENTER_ROW(c, fmi3SetBinary, fmi3SetVariable);
    (void)vr; (void)sizes; (void)value; (void)n_values;
    return CALL(hf_no_variables, "fmi3SetBinary", n);
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr,
                                               size_t *n) {
    ENTER(c, fmi3GetNumberOfVariableDependencies);
    (void)vr; (void)n;
    return (fmi3Status)hf_fail(in, "fmi3GetNumberOfVariableDependencies: not provided; the "
                                   "dependencies are in the model description's "
                                   "ModelStructure");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance c, fmi3ValueReference dependent,
                                       size_t element_of_dependent[],
                                       fmi3ValueReference independents[],
                                       size_t element_of_independents[],
                                       fmi3DependencyKind kinds[], size_t n) {
    ENTER(c, fmi3GetVariableDependencies);
    (void)dependent; (void)element_of_dependent; (void)independents;
    (void)element_of_independents; (void)kinds; (void)n;
    return (fmi3Status)hf_fail(in, "fmi3GetVariableDependencies: not provided; the "
                                   "dependencies are in the model description's "
                                   "ModelStructure");
}

/* ------------------------------------------------------------------ FMI: the FMU state */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state) {
    ENTER(c, fmi3GetFMUState);
    return CALL(hf_get_state, "fmi3GetFMUState", state);
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
    ENTER(c, fmi3SetFMUState);
    return CALL(hf_set_state, "fmi3SetFMUState", state);
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state) {
    ENTER(c, fmi3FreeFMUState);
    hf_free_state(state);
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t *size) {
    ENTER(c, fmi3SerializedFMUStateSize);
    return CALL(hf_serialized_state_size, "fmi3SerializedFMUStateSize", state, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[],
                                 size_t size) {
    ENTER(c, fmi3SerializeFMUState);
    return CALL(hf_serialize_state, "fmi3SerializeFMUState", state, bytes, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size,
                                   fmi3FMUState *state) {
    ENTER(c, fmi3DeserializeFMUState);
    return CALL(hf_deserialize_state, "fmi3DeserializeFMUState", bytes, size, state);
}

/* -------------------------------------------------------------- FMI: what is not provided */

/* A function of the standard this FMU does not provide: where its row allows the call, an
 * error that says why. */
#define NOT_PROVIDED_ROW(function, row, why, ...)                                         \
    fmi3Status function(fmi3Instance c, __VA_ARGS__) {                                    \
        ENTER_ROW(c, function, row);                                                      \
        return (fmi3Status)hf_fail(in, "%s", #function ": " why);                          \
    }
#define NOT_PROVIDED(function, why, ...) NOT_PROVIDED_ROW(function, function, why, __VA_ARGS__)
#define NO_DERIVATIVES "not provided by this FMU (providesDirectionalDerivatives and " \
                       "providesAdjointDerivatives are false)"
#define NO_CLOCKS "this FMU has no clocks"

/* The arguments of these calls are never read: each is an error whatever they hold. */
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
NOT_PROVIDED(fmi3GetDirectionalDerivative, NO_DERIVATIVES, const fmi3ValueReference u[],
             size_t nu, const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[],
             size_t ns, fmi3Float64 sensitivity[], size_t nsens)
NOT_PROVIDED(fmi3GetAdjointDerivative, NO_DERIVATIVES, const fmi3ValueReference u[],
             size_t nu, const fmi3ValueReference k[], size_t nk, const fmi3Float64 seed[],
             size_t ns, fmi3Float64 sensitivity[], size_t nsens)
NOT_PROVIDED(fmi3GetClock, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3Clock values[])
NOT_PROVIDED(fmi3SetClock, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             const fmi3Clock values[])
NOT_PROVIDED_ROW(fmi3GetIntervalDecimal, fmi3GetInterval, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
NOT_PROVIDED_ROW(fmi3GetIntervalFraction, fmi3GetInterval, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3UInt64 counters[], fmi3UInt64 resolutions[],
             fmi3IntervalQualifier qualifiers[])
NOT_PROVIDED_ROW(fmi3GetShiftDecimal, fmi3GetShift, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3Float64 shifts[])
NOT_PROVIDED_ROW(fmi3GetShiftFraction, fmi3GetShift, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3UInt64 counters[], fmi3UInt64 resolutions[])
NOT_PROVIDED_ROW(fmi3SetIntervalDecimal, fmi3SetInterval, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             const fmi3Float64 intervals[])
NOT_PROVIDED_ROW(fmi3SetIntervalFraction, fmi3SetInterval, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
NOT_PROVIDED_ROW(fmi3SetShiftDecimal, fmi3SetShift, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             const fmi3Float64 shifts[])
NOT_PROVIDED_ROW(fmi3SetShiftFraction, fmi3SetShift, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3ActivateModelPartition, "this FMU has no scheduled-execution interface",
             fmi3ValueReference clock, fmi3Float64 time)
NOT_PROVIDED(fmi3GetOutputDerivatives, "this FMU gives no output derivatives "
             "(maxOutputDerivativeOrder is 0)", const fmi3ValueReference vr[], size_t n,
             const fmi3Int32 orders[], fmi3Float64 values[], size_t n_values)
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) {
    ENTER(c, fmi3EnterConfigurationMode);
    return (fmi3Status)hf_fail(in, "fmi3EnterConfigurationMode: this FMU has no structural "
                           "parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) {
    ENTER(c, fmi3ExitConfigurationMode);
    return (fmi3Status)hf_fail(in, "fmi3ExitConfigurationMode: this FMU has no structural "
                           "parameters");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) {
    ENTER(c, fmi3EvaluateDiscreteStates);
    return (fmi3Status)hf_fail(in, "fmi3EvaluateDiscreteStates: this FMU has no clocked partitions");
}

/* ------------------------------------------------------------------- FMI: co-simulation */

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    ENTER(c, fmi3EnterStepMode);
    return (fmi3Status)hf_fail(in, "fmi3EnterStepMode: this FMU has no event mode in co-simulation "
                           "(hasEventMode is false): fmi3ExitInitializationMode enters step "
                           "mode");
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 current_time, fmi3Float64 step,
                      fmi3Boolean no_set_prior, fmi3Boolean *event_handling_needed,
                      fmi3Boolean *terminate_simulation, fmi3Boolean *early_return,
                      fmi3Float64 *last_successful_time) {
    HfStatus status;
    ENTER(c, fmi3DoStep);
    (void)no_set_prior;
    if (!event_handling_needed || !terminate_simulation || !early_return
        || !last_successful_time)
        return (fmi3Status)hf_fail(in, "fmi3DoStep: NULL argument");
    status = hf_do_step(in, "fmi3DoStep", current_time, step);
    *event_handling_needed = fmi3False;
    *terminate_simulation = fmi3False;
    *early_return = fmi3False;
    *last_successful_time = hf_time(in);
    return (fmi3Status)status;
}

/* ------------------------------------------------------------------ FMI: model exchange */

/* At an event: the state projected onto its admissible set (a gate back on its limit). */
fmi3Status fmi3UpdateDiscreteStates(fmi3Instance c, fmi3Boolean *discrete_states_need_update,
                                    fmi3Boolean *terminate_simulation,
                                    fmi3Boolean *nominals_changed, fmi3Boolean *values_changed,
                                    fmi3Boolean *next_event_time_defined,
                                    fmi3Float64 *next_event_time) {
    int changed = 0;
    HfStatus status;
    ENTER(c, fmi3UpdateDiscreteStates);
    if (!discrete_states_need_update || !terminate_simulation || !nominals_changed
        || !values_changed || !next_event_time_defined || !next_event_time)
        return (fmi3Status)hf_fail(in, "fmi3UpdateDiscreteStates: NULL argument");
    status = hf_update_discrete_states(in, &changed);
    *discrete_states_need_update = fmi3False;
    *terminate_simulation = fmi3False;
    *nominals_changed = fmi3False;
    *values_changed = changed ? fmi3True : fmi3False;
    *next_event_time_defined = fmi3False;
    *next_event_time = 0.0;
    return (fmi3Status)status;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    ENTER(c, fmi3EnterContinuousTimeMode);
    return (fmi3Status)hf_enter_continuous_time_mode(in);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_set_prior,
                                       fmi3Boolean *enter_event_mode,
                                       fmi3Boolean *terminate_simulation) {
    int event = 0;
    HfStatus status;
    ENTER(c, fmi3CompletedIntegratorStep);
    (void)no_set_prior;
    if (!enter_event_mode || !terminate_simulation)
        return (fmi3Status)hf_fail(in, "fmi3CompletedIntegratorStep: NULL argument");
    status = hf_completed_integrator_step(in, &event);
    *enter_event_mode = event ? fmi3True : fmi3False;
    *terminate_simulation = fmi3False;
    return (fmi3Status)status;
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
    ENTER(c, fmi3SetTime);
    return CALL(hf_set_time, "fmi3SetTime", time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    ENTER(c, fmi3SetContinuousStates);
    return CALL(hf_set_continuous_states, "fmi3SetContinuousStates", x, n);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
    ENTER(c, fmi3GetContinuousStateDerivatives);
    return CALL(hf_get_state_vector, "fmi3GetContinuousStateDerivatives", dx, n,
                HF_DERIVATIVES);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) {
    ENTER(c, fmi3GetEventIndicators);
    return CALL(hf_get_event_indicators, "fmi3GetEventIndicators", z, n);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    ENTER(c, fmi3GetContinuousStates);
    return CALL(hf_get_state_vector, "fmi3GetContinuousStates", x, n, HF_STATES);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[],
                                             size_t n) {
    ENTER(c, fmi3GetNominalsOfContinuousStates);
    return CALL(hf_get_state_vector, "fmi3GetNominalsOfContinuousStates", nominals, n,
                HF_NOMINALS);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    ENTER(c, fmi3GetNumberOfEventIndicators);
    if (!n) return (fmi3Status)hf_fail(in, "fmi3GetNumberOfEventIndicators: NULL argument");
    *n = HF_N_EVENT_INDICATORS;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    ENTER(c, fmi3GetNumberOfContinuousStates);
    if (!n) return (fmi3Status)hf_fail(in, "fmi3GetNumberOfContinuousStates: NULL argument");
    *n = HF_HAS_ODE ? HF_N_STATES : 0;
    return fmi3OK;
}
