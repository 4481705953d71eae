/*
 * hydrofmu's FMI 2.0 layer, written once for every native FMU: Co-Simulation, and Model
 * Exchange for the models with an ODE form (HF_HAS_ODE). Each function maps onto the instance
 * (instance.h), which keeps the contract; what is FMI 2.0's own is here: the types, the logger
 * callback, fmi2SetupExperiment, the event info, the status inquiries.
 */
#include <stdlib.h>

#include "fmi2Functions.h"

#include "instance.h"

static const HfApi API = {"fmi2", "GUID", "Real", "Integer"};

/* fmi2ValueReference and fmi2Integer are the instance's unsigned int and int. */
typedef char value_reference_is_unsigned_int[sizeof(fmi2ValueReference) == sizeof(unsigned int)
                                             ? 1 : -1];
typedef char integer_is_int[sizeof(fmi2Integer) == sizeof(int) ? 1 : -1];

static void log_message(void *host, const char *name, HfStatus status, const char *category,
                        const char *text) {
    const fmi2CallbackFunctions *callbacks = (const fmi2CallbackFunctions *)host;
    callbacks->logger(callbacks->componentEnvironment, name, (fmi2Status)status, category, "%s",
                      text);
}

/* The FMI 2.0.5 standard's tables of the functions allowed in each state, row by row: for
 * co-simulation (sec. 4.2.4) CS_<function> and for model exchange (sec. 3.2.3) ME_<function>
 * are the states a function may be called in (0: not a function of that interface). Where the
 * tables allow a call under a condition on the variables (their numbers 1 to 6), the instance
 * checks the condition; "for debugging only" (7, 8) is allowed. fmi2FreeInstance is allowed
 * everywhere; fmi2GetTypesPlatform and fmi2GetVersion take no instance. */
#define I HF_S_INSTANTIATED
#define N HF_S_INITIALIZATION
#define S HF_S_STEP
#define P HF_S_STEP_IN_PROGRESS
#define F HF_S_STEP_FAILED
#define X HF_S_STEP_CANCELED
#define V HF_S_EVENT
#define C HF_S_CONTINUOUS
#define T HF_S_TERMINATED
#define E HF_S_ERROR
/*      function                          co-simulation               model exchange        */
#define CS_fmi2SetDebugLogging            (I | N | S | P | F | X | T | E)
#define ME_fmi2SetDebugLogging                                        (I | N | V | C | T | E)
#define CS_fmi2SetupExperiment            I
#define ME_fmi2SetupExperiment                                        I
#define CS_fmi2EnterInitializationMode    I
#define ME_fmi2EnterInitializationMode                                I
#define CS_fmi2ExitInitializationMode     N
#define ME_fmi2ExitInitializationMode                                 N
#define CS_fmi2Terminate                  (S | F)
#define ME_fmi2Terminate                                              (V | C)
#define CS_fmi2Reset                      (I | N | S | F | X | T | E)
#define ME_fmi2Reset                                                  (I | N | V | C | T | E)
#define CS_fmi2GetReal                    (N | S | F | X | T | E)
#define ME_fmi2GetReal                                                (N | V | C | T | E)
#define CS_fmi2GetInteger                 CS_fmi2GetReal
#define ME_fmi2GetInteger                                             ME_fmi2GetReal
#define CS_fmi2GetBoolean                 CS_fmi2GetReal
#define ME_fmi2GetBoolean                                             ME_fmi2GetReal
#define CS_fmi2GetString                  CS_fmi2GetReal
#define ME_fmi2GetString                                              ME_fmi2GetReal
#define CS_fmi2SetReal                    (I | N | S)
#define ME_fmi2SetReal                                                (I | N | V | C)
#define CS_fmi2SetInteger                 (I | N | S)
#define ME_fmi2SetInteger                                             (I | N | V)
#define CS_fmi2SetBoolean                 CS_fmi2SetInteger
#define ME_fmi2SetBoolean                                             ME_fmi2SetInteger
#define CS_fmi2SetString                  CS_fmi2SetInteger
#define ME_fmi2SetString                                              ME_fmi2SetInteger
#define CS_fmi2GetFMUstate                (I | N | S | F | X | T | E)
#define ME_fmi2GetFMUstate                                            (I | N | V | C | T | E)
#define CS_fmi2SetFMUstate                CS_fmi2GetFMUstate
#define ME_fmi2SetFMUstate                                            ME_fmi2GetFMUstate
#define CS_fmi2FreeFMUstate               CS_fmi2GetFMUstate
#define ME_fmi2FreeFMUstate                                           ME_fmi2GetFMUstate
#define CS_fmi2SerializedFMUstateSize     CS_fmi2GetFMUstate
#define ME_fmi2SerializedFMUstateSize                                 ME_fmi2GetFMUstate
#define CS_fmi2SerializeFMUstate          CS_fmi2GetFMUstate
#define ME_fmi2SerializeFMUstate                                      ME_fmi2GetFMUstate
#define CS_fmi2DeSerializeFMUstate        CS_fmi2GetFMUstate
#define ME_fmi2DeSerializeFMUstate                                    ME_fmi2GetFMUstate
#define CS_fmi2GetDirectionalDerivative   (N | S | F | X | T | E)
#define ME_fmi2GetDirectionalDerivative                               (N | V | C | T | E)
#define CS_fmi2SetRealInputDerivatives    (I | N | S)
#define ME_fmi2SetRealInputDerivatives                                0
#define CS_fmi2GetRealOutputDerivatives   (S | F | X | T | E)
#define ME_fmi2GetRealOutputDerivatives                               0
#define CS_fmi2DoStep                     S
#define ME_fmi2DoStep                                                 0
#define CS_fmi2CancelStep                 P
#define ME_fmi2CancelStep                                             0
#define CS_fmi2GetStatus                  (S | P | F | T)
#define ME_fmi2GetStatus                                              0
#define CS_fmi2GetRealStatus              CS_fmi2GetStatus
#define ME_fmi2GetRealStatus                                          0
#define CS_fmi2GetIntegerStatus           CS_fmi2GetStatus
#define ME_fmi2GetIntegerStatus                                       0
#define CS_fmi2GetBooleanStatus           CS_fmi2GetStatus
#define ME_fmi2GetBooleanStatus                                       0
#define CS_fmi2GetStringStatus            CS_fmi2GetStatus
#define ME_fmi2GetStringStatus                                        0
#define CS_fmi2EnterEventMode             0
#define ME_fmi2EnterEventMode                                         (V | C)
#define CS_fmi2NewDiscreteStates          0
#define ME_fmi2NewDiscreteStates                                      V
#define CS_fmi2EnterContinuousTimeMode    0
#define ME_fmi2EnterContinuousTimeMode                                V
#define CS_fmi2CompletedIntegratorStep    0
#define ME_fmi2CompletedIntegratorStep                                C
#define CS_fmi2SetTime                    0
#define ME_fmi2SetTime                                                C /* V: pure discrete */
#define CS_fmi2SetContinuousStates        0
#define ME_fmi2SetContinuousStates                                    C
#define CS_fmi2GetEventIndicators         0
#define ME_fmi2GetEventIndicators                                     (N | V | C | T | E)
#define CS_fmi2GetContinuousStates        0
#define ME_fmi2GetContinuousStates                                    (N | V | C | T | E)
#define CS_fmi2GetDerivatives             0
#define ME_fmi2GetDerivatives                                         (N | V | C | T | E)
#define CS_fmi2GetNominalsOfContinuousStates 0
#define ME_fmi2GetNominalsOfContinuousStates                          (I | N | V | C | T | E)

/* The instance of the call, and its row of the table: an fmi2Error for a NULL instance or a
 * call in a state the row does not allow. */
#define ENTER(c, function)                                                                 \
    HfInstance *in = (HfInstance *)(c);                                                    \
    if (!in || !hf_allowed(in, #function, CS_##function, ME_##function)) return fmi2Error

#define CALL(function, ...) (fmi2Status) function(in, __VA_ARGS__)

/* -------------------------------------------------------------------- FMI: the instance */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String token,
                              fmi2String resources, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean logging_on) {
    fmi2CallbackFunctions *host;
    (void)resources;
    (void)visible;
    if (!functions || !functions->logger) return NULL; /* FMI 2.0 requires a logger */
    if (type != fmi2ModelExchange && type != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, name ? name : "", fmi2Error,
                          "logStatusError", "%s", "fmi2Instantiate: unknown FMU type");
        return NULL;
    }
    host = (fmi2CallbackFunctions *)malloc(sizeof *host);
    if (!host) {
        functions->logger(functions->componentEnvironment, name ? name : "", fmi2Error,
                          "logStatusError", "%s", "fmi2Instantiate: out of memory");
        return NULL;
    }
    *host = *functions;
    return hf_instantiate(&API, "fmi2Instantiate", name, token, type == fmi2ModelExchange,
                          logging_on, log_message, host);
}

void fmi2FreeInstance(fmi2Component c) { hf_free((HfInstance *)c); }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean logging_on, size_t n,
                               const fmi2String categories[]) {
    ENTER(c, fmi2SetDebugLogging);
    return CALL(hf_set_debug_logging, "fmi2SetDebugLogging", logging_on, n, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined,
                               fmi2Real tolerance, fmi2Real start_time,
                               fmi2Boolean stop_time_defined, fmi2Real stop_time) {
    ENTER(c, fmi2SetupExperiment);
    (void)tolerance_defined;
    (void)tolerance;
    (void)stop_time_defined;
    (void)stop_time;
    return CALL(hf_setup_experiment, "fmi2SetupExperiment", start_time);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    ENTER(c, fmi2EnterInitializationMode);
    return (fmi2Status)hf_enter_initialization_mode(in);
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    ENTER(c, fmi2ExitInitializationMode);
    return CALL(hf_exit_initialization_mode, "fmi2ExitInitializationMode");
}

fmi2Status fmi2Terminate(fmi2Component c) {
    ENTER(c, fmi2Terminate);
    return (fmi2Status)hf_terminate(in);
}

fmi2Status fmi2Reset(fmi2Component c) {
    ENTER(c, fmi2Reset);
    return (fmi2Status)hf_reset(in);
}

/* ------------------------------------------------------------------ FMI: the variables */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       fmi2Real value[]) {
    ENTER(c, fmi2GetReal);
    return CALL(hf_get_real, "fmi2GetReal", vr, n, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer value[]) {
    ENTER(c, fmi2GetInteger);
    return CALL(hf_get_integer, "fmi2GetInteger", vr, n, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
    ENTER(c, fmi2SetReal);
    return CALL(hf_set_real, "fmi2SetReal", vr, n, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer value[]) {
    ENTER(c, fmi2SetInteger);
    (void)value;
    return CALL(hf_set_integer, "fmi2SetInteger", vr, n);
}

/* This FMU has no Boolean and no String variables. */
#define NO_VARIABLES(function, type)                                                      \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t n, type value[]) { \
        ENTER(c, function);                                                               \
        (void)vr;                                                                         \
        (void)value;                                                                      \
        return CALL(hf_no_variables, #function, n);                                       \
    }
NO_VARIABLES(fmi2GetBoolean, fmi2Boolean)
NO_VARIABLES(fmi2SetBoolean, const fmi2Boolean)
NO_VARIABLES(fmi2GetString, fmi2String)
NO_VARIABLES(fmi2SetString, const fmi2String)

/* ------------------------------------------------------------------ FMI: the FMU state */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    ENTER(c, fmi2GetFMUstate);
    return CALL(hf_get_state, "fmi2GetFMUstate", state);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    ENTER(c, fmi2SetFMUstate);
    return CALL(hf_set_state, "fmi2SetFMUstate", state);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    ENTER(c, fmi2FreeFMUstate);
    hf_free_state(state);
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    ENTER(c, fmi2SerializedFMUstateSize);
    return CALL(hf_serialized_state_size, "fmi2SerializedFMUstateSize", state, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                 size_t size) {
    ENTER(c, fmi2SerializeFMUstate);
    return CALL(hf_serialize_state, "fmi2SerializeFMUstate", state, (unsigned char *)bytes,
                size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    ENTER(c, fmi2DeSerializeFMUstate);
    return CALL(hf_deserialize_state, "fmi2DeSerializeFMUstate", (const unsigned char *)bytes,
                size, state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[],
                                        size_t n_unknown, const fmi2ValueReference known[],
                                        size_t n_known, const fmi2Real dv_known[],
                                        fmi2Real dv_unknown[]) {
    ENTER(c, fmi2GetDirectionalDerivative);
    (void)unknown; (void)n_unknown; (void)known; (void)n_known; (void)dv_known;
    (void)dv_unknown;
    return (fmi2Status)hf_fail(in, "fmi2GetDirectionalDerivative: not provided by this FMU "
                                   "(providesDirectionalDerivative is false)");
}

/* ------------------------------------------------------------------- FMI: co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    ENTER(c, fmi2SetRealInputDerivatives);
    (void)vr; (void)n; (void)order; (void)value;
    return (fmi2Status)hf_fail(in, "fmi2SetRealInputDerivatives: this FMU does not interpolate "
                                   "inputs (canInterpolateInputs is false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t n, const fmi2Integer order[], fmi2Real value[]) {
    ENTER(c, fmi2GetRealOutputDerivatives);
    (void)vr; (void)n; (void)order; (void)value;
    return (fmi2Status)hf_fail(in, "fmi2GetRealOutputDerivatives: this FMU gives no output "
                                   "derivatives (maxOutputDerivativeOrder is 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real current_time, fmi2Real step,
                      fmi2Boolean no_set_prior) {
    ENTER(c, fmi2DoStep);
    (void)no_set_prior;
    return CALL(hf_do_step, "fmi2DoStep", current_time, step);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    ENTER(c, fmi2CancelStep);
    return (fmi2Status)hf_fail(in, "fmi2CancelStep: fmi2DoStep never runs asynchronously in "
                                   "this FMU");
}

static fmi2Status no_status(HfInstance *in, const char *message) {
    hf_log(in, HF_WARNING, "logStatusWarning", message);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value) {
    ENTER(c, fmi2GetStatus);
    (void)kind;
    (void)value;
    return no_status(in, "fmi2GetStatus: fmi2DoStep never returns fmi2Pending in this FMU");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value) {
    ENTER(c, fmi2GetRealStatus);
    if (kind == fmi2LastSuccessfulTime && value) {
        *value = hf_time(in);
        return fmi2OK;
    }
    return no_status(in, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is available");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind,
                                fmi2Integer *value) {
    ENTER(c, fmi2GetIntegerStatus);
    (void)kind;
    (void)value;
    return no_status(in, "fmi2GetIntegerStatus: no integer status is available");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind,
                                fmi2Boolean *value) {
    ENTER(c, fmi2GetBooleanStatus);
    if (kind == fmi2Terminated && value) {
        *value = fmi2False;
        return fmi2OK;
    }
    return no_status(in, "fmi2GetBooleanStatus: only fmi2Terminated is available");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value) {
    ENTER(c, fmi2GetStringStatus);
    (void)kind;
    (void)value;
    return no_status(in, "fmi2GetStringStatus: no string status is available");
}

/* ------------------------------------------------------------------ FMI: model exchange */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    ENTER(c, fmi2EnterEventMode);
    return (fmi2Status)hf_enter_event_mode(in);
}

/* At an event: the state projected onto its admissible set (a gate back on its limit). */
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    int changed = 0;
    HfStatus status;
    ENTER(c, fmi2NewDiscreteStates);
    if (!info) return (fmi2Status)hf_fail(in, "fmi2NewDiscreteStates: the event info is NULL");
    status = hf_update_discrete_states(in, &changed);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return (fmi2Status)status;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    ENTER(c, fmi2EnterContinuousTimeMode);
    return (fmi2Status)hf_enter_continuous_time_mode(in);
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set_prior,
                                       fmi2Boolean *enter_event_mode,
                                       fmi2Boolean *terminate_simulation) {
    int event = 0;
    HfStatus status;
    ENTER(c, fmi2CompletedIntegratorStep);
    (void)no_set_prior;
    if (!enter_event_mode || !terminate_simulation)
        return (fmi2Status)hf_fail(in, "fmi2CompletedIntegratorStep: NULL argument");
    status = hf_completed_integrator_step(in, &event);
    *enter_event_mode = event ? fmi2True : fmi2False;
    *terminate_simulation = fmi2False;
    return (fmi2Status)status;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    ENTER(c, fmi2SetTime);
    return CALL(hf_set_time, "fmi2SetTime", time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    ENTER(c, fmi2SetContinuousStates);
    return CALL(hf_set_continuous_states, "fmi2SetContinuousStates", x, n);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    ENTER(c, fmi2GetContinuousStates);
    return CALL(hf_get_state_vector, "fmi2GetContinuousStates", x, n, HF_STATES);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real nominals[], size_t n) {
    ENTER(c, fmi2GetNominalsOfContinuousStates);
    return CALL(hf_get_state_vector, "fmi2GetNominalsOfContinuousStates", nominals, n,
                HF_NOMINALS);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    ENTER(c, fmi2GetDerivatives);
    return CALL(hf_get_state_vector, "fmi2GetDerivatives", dx, n, HF_DERIVATIVES);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    ENTER(c, fmi2GetEventIndicators);
    return CALL(hf_get_event_indicators, "fmi2GetEventIndicators", z, n);
}
