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

#define INSTANCE(c)                                                                        \
    HfInstance *in = (HfInstance *)(c);                                                    \
    if (!in) return fmi3Error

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
    INSTANCE(c);
    return CALL(hf_set_debug_logging, "fmi3SetDebugLogging", logging_on, n, categories);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolerance_defined,
                                       fmi3Float64 tolerance, fmi3Float64 start_time,
                                       fmi3Boolean stop_time_defined, fmi3Float64 stop_time) {
    INSTANCE(c);
    (void)tolerance_defined;
    (void)tolerance;
    (void)stop_time_defined;
    (void)stop_time;
    if (hf_setup_experiment(in, "fmi3EnterInitializationMode", start_time)) return fmi3Error;
    return CALL(hf_enter_initialization_mode, "fmi3EnterInitializationMode");
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) {
    INSTANCE(c);
    return CALL(hf_exit_initialization_mode, "fmi3ExitInitializationMode");
}

fmi3Status fmi3EnterEventMode(fmi3Instance c) {
    INSTANCE(c);
    return CALL(hf_enter_event_mode, "fmi3EnterEventMode");
}

fmi3Status fmi3Terminate(fmi3Instance c) {
    INSTANCE(c);
    return CALL(hf_terminate, "fmi3Terminate");
}

fmi3Status fmi3Reset(fmi3Instance c) {
    INSTANCE(c);
    return (fmi3Status)hf_reset(in);
}

/* ------------------------------------------------------------------ FMI: the variables */

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          fmi3Float64 value[], size_t n_values) {
    INSTANCE(c);
    SCALARS("fmi3GetFloat64", n, n_values);
    return CALL(hf_get_real, "fmi3GetFloat64", vr, n, value);
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                          const fmi3Float64 value[], size_t n_values) {
    INSTANCE(c);
    SCALARS("fmi3SetFloat64", n, n_values);
    return CALL(hf_set_real, "fmi3SetFloat64", vr, n, value);
}

fmi3Status fmi3GetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        fmi3Int32 value[], size_t n_values) {
    INSTANCE(c);
    SCALARS("fmi3GetInt32", n, n_values);
    return CALL(hf_get_integer, "fmi3GetInt32", vr, n, value);
}

fmi3Status fmi3SetInt32(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                        const fmi3Int32 value[], size_t n_values) {
    INSTANCE(c);
    (void)value;
    SCALARS("fmi3SetInt32", n, n_values);
    return CALL(hf_set_integer, "fmi3SetInt32", vr, n);
}

/* The types this FMU has no variables of. */
#define NO_VARIABLES(function, type)                                                      \
    fmi3Status function(fmi3Instance c, const fmi3ValueReference vr[], size_t n,           \
                        type value[], size_t n_values) {                                  \
        INSTANCE(c);                                                                      \
        (void)vr;                                                                         \
        (void)value;                                                                      \
        (void)n_values;                                                                   \
        return CALL(hf_no_variables, #function, n);                                       \
    }
NO_VARIABLES(fmi3GetFloat32, fmi3Float32)
NO_VARIABLES(fmi3SetFloat32, const fmi3Float32)
NO_VARIABLES(fmi3GetInt8, fmi3Int8)
NO_VARIABLES(fmi3SetInt8, const fmi3Int8)
NO_VARIABLES(fmi3GetUInt8, fmi3UInt8)
NO_VARIABLES(fmi3SetUInt8, const fmi3UInt8)
NO_VARIABLES(fmi3GetInt16, fmi3Int16)
NO_VARIABLES(fmi3SetInt16, const fmi3Int16)
NO_VARIABLES(fmi3GetUInt16, fmi3UInt16)
NO_VARIABLES(fmi3SetUInt16, const fmi3UInt16)
NO_VARIABLES(fmi3GetUInt32, fmi3UInt32)
NO_VARIABLES(fmi3SetUInt32, const fmi3UInt32)
NO_VARIABLES(fmi3GetInt64, fmi3Int64)
NO_VARIABLES(fmi3SetInt64, const fmi3Int64)
NO_VARIABLES(fmi3GetUInt64, fmi3UInt64)
NO_VARIABLES(fmi3SetUInt64, const fmi3UInt64)
NO_VARIABLES(fmi3GetBoolean, fmi3Boolean)
NO_VARIABLES(fmi3SetBoolean, const fmi3Boolean)
NO_VARIABLES(fmi3GetString, fmi3String)
NO_VARIABLES(fmi3SetString, const fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         size_t sizes[], fmi3Binary value[], size_t n_values) {
    INSTANCE(c);
    (void)vr; (void)sizes; (void)value; (void)n_values;
    return CALL(hf_no_variables, "fmi3GetBinary", n);
}

fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n,
                         const size_t sizes[], const fmi3Binary value[], size_t n_values) {
    INSTANCE(c);
    (void)vr; (void)sizes; (void)value; (void)n_values;
    return CALL(hf_no_variables, "fmi3SetBinary", n);
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance c, fmi3ValueReference vr,
                                               size_t *n) {
    INSTANCE(c);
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
    INSTANCE(c);
    (void)dependent; (void)element_of_dependent; (void)independents;
    (void)element_of_independents; (void)kinds; (void)n;
    return (fmi3Status)hf_fail(in, "fmi3GetVariableDependencies: not provided; the "
                                   "dependencies are in the model description's "
                                   "ModelStructure");
}

/* ------------------------------------------------------------------ FMI: the FMU state */

fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState *state) {
    INSTANCE(c);
    return CALL(hf_get_state, "fmi3GetFMUState", state);
}

fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state) {
    INSTANCE(c);
    return CALL(hf_set_state, "fmi3SetFMUState", state);
}

fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState *state) {
    INSTANCE(c);
    hf_free_state(state);
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t *size) {
    INSTANCE(c);
    return CALL(hf_serialized_state_size, "fmi3SerializedFMUStateSize", state, size);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state, fmi3Byte bytes[],
                                 size_t size) {
    INSTANCE(c);
    return CALL(hf_serialize_state, "fmi3SerializeFMUState", state, bytes, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte bytes[], size_t size,
                                   fmi3FMUState *state) {
    INSTANCE(c);
    return CALL(hf_deserialize_state, "fmi3DeserializeFMUState", bytes, size, state);
}

/* -------------------------------------------------------------- FMI: what is not provided */

static fmi3Status not_provided(fmi3Instance c, const char *what) {
    INSTANCE(c);
    return (fmi3Status)hf_fail(in, "%s", what);
}

#define NOT_PROVIDED(function, why, ...)                                                  \
    fmi3Status function(fmi3Instance c, __VA_ARGS__) {                                    \
        return not_provided(c, #function ": " why);                                       \
    }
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
NOT_PROVIDED(fmi3GetIntervalDecimal, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
NOT_PROVIDED(fmi3GetIntervalFraction, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3UInt64 counters[], fmi3UInt64 resolutions[],
             fmi3IntervalQualifier qualifiers[])
NOT_PROVIDED(fmi3GetShiftDecimal, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3Float64 shifts[])
NOT_PROVIDED(fmi3GetShiftFraction, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             fmi3UInt64 counters[], fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3SetIntervalDecimal, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             const fmi3Float64 intervals[])
NOT_PROVIDED(fmi3SetIntervalFraction, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
NOT_PROVIDED(fmi3SetShiftDecimal, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
             const fmi3Float64 shifts[])
NOT_PROVIDED(fmi3SetShiftFraction, NO_CLOCKS, const fmi3ValueReference vr[], size_t n,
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
    return not_provided(c, "fmi3EnterConfigurationMode: this FMU has no structural "
                           "parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) {
    return not_provided(c, "fmi3ExitConfigurationMode: this FMU has no structural "
                           "parameters");
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) {
    return not_provided(c, "fmi3EvaluateDiscreteStates: this FMU has no clocked partitions");
}

/* ------------------------------------------------------------------- FMI: co-simulation */

fmi3Status fmi3EnterStepMode(fmi3Instance c) {
    return not_provided(c, "fmi3EnterStepMode: this FMU has no event mode in co-simulation "
                           "(hasEventMode is false): fmi3ExitInitializationMode enters step "
                           "mode");
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 current_time, fmi3Float64 step,
                      fmi3Boolean no_set_prior, fmi3Boolean *event_handling_needed,
                      fmi3Boolean *terminate_simulation, fmi3Boolean *early_return,
                      fmi3Float64 *last_successful_time) {
    HfStatus status;
    INSTANCE(c);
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
    INSTANCE(c);
    if (!discrete_states_need_update || !terminate_simulation || !nominals_changed
        || !values_changed || !next_event_time_defined || !next_event_time)
        return (fmi3Status)hf_fail(in, "fmi3UpdateDiscreteStates: NULL argument");
    status = hf_update_discrete_states(in, "fmi3UpdateDiscreteStates", &changed);
    *discrete_states_need_update = fmi3False;
    *terminate_simulation = fmi3False;
    *nominals_changed = fmi3False;
    *values_changed = changed ? fmi3True : fmi3False;
    *next_event_time_defined = fmi3False;
    *next_event_time = 0.0;
    return (fmi3Status)status;
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) {
    INSTANCE(c);
    return CALL(hf_enter_continuous_time_mode, "fmi3EnterContinuousTimeMode");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance c, fmi3Boolean no_set_prior,
                                       fmi3Boolean *enter_event_mode,
                                       fmi3Boolean *terminate_simulation) {
    int event = 0;
    HfStatus status;
    INSTANCE(c);
    (void)no_set_prior;
    if (!enter_event_mode || !terminate_simulation)
        return (fmi3Status)hf_fail(in, "fmi3CompletedIntegratorStep: NULL argument");
    status = hf_completed_integrator_step(in, "fmi3CompletedIntegratorStep", &event);
    *enter_event_mode = event ? fmi3True : fmi3False;
    *terminate_simulation = fmi3False;
    return (fmi3Status)status;
}

fmi3Status fmi3SetTime(fmi3Instance c, fmi3Float64 time) {
    INSTANCE(c);
    return CALL(hf_set_time, "fmi3SetTime", time);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance c, const fmi3Float64 x[], size_t n) {
    INSTANCE(c);
    return CALL(hf_set_continuous_states, "fmi3SetContinuousStates", x, n);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance c, fmi3Float64 dx[], size_t n) {
    INSTANCE(c);
    return CALL(hf_get_state_vector, "fmi3GetContinuousStateDerivatives", dx, n,
                HF_DERIVATIVES);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance c, fmi3Float64 z[], size_t n) {
    INSTANCE(c);
    return CALL(hf_get_event_indicators, "fmi3GetEventIndicators", z, n);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance c, fmi3Float64 x[], size_t n) {
    INSTANCE(c);
    return CALL(hf_get_state_vector, "fmi3GetContinuousStates", x, n, HF_STATES);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance c, fmi3Float64 nominals[],
                                             size_t n) {
    INSTANCE(c);
    return CALL(hf_get_state_vector, "fmi3GetNominalsOfContinuousStates", nominals, n,
                HF_NOMINALS);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance c, size_t *n) {
    INSTANCE(c);
    if (!n) return (fmi3Status)hf_fail(in, "fmi3GetNumberOfEventIndicators: NULL argument");
    *n = HF_N_EVENT_INDICATORS;
    return fmi3OK;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance c, size_t *n) {
    INSTANCE(c);
    if (!n) return (fmi3Status)hf_fail(in, "fmi3GetNumberOfContinuousStates: NULL argument");
    *n = HF_HAS_ODE ? HF_N_STATES : 0;
    return fmi3OK;
}
