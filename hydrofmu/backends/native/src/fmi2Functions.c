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

#define INSTANCE(c)                                                                        \
    HfInstance *in = (HfInstance *)(c);                                                    \
    if (!in) return fmi2Error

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
    INSTANCE(c);
    return CALL(hf_set_debug_logging, "fmi2SetDebugLogging", logging_on, n, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined,
                               fmi2Real tolerance, fmi2Real start_time,
                               fmi2Boolean stop_time_defined, fmi2Real stop_time) {
    INSTANCE(c);
    (void)tolerance_defined;
    (void)tolerance;
    (void)stop_time_defined;
    (void)stop_time;
    return CALL(hf_setup_experiment, "fmi2SetupExperiment", start_time);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    INSTANCE(c);
    return CALL(hf_enter_initialization_mode, "fmi2EnterInitializationMode");
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    INSTANCE(c);
    return CALL(hf_exit_initialization_mode, "fmi2ExitInitializationMode");
}

fmi2Status fmi2Terminate(fmi2Component c) {
    INSTANCE(c);
    return CALL(hf_terminate, "fmi2Terminate");
}

fmi2Status fmi2Reset(fmi2Component c) {
    INSTANCE(c);
    return (fmi2Status)hf_reset(in);
}

/* ------------------------------------------------------------------ FMI: the variables */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       fmi2Real value[]) {
    INSTANCE(c);
    return CALL(hf_get_real, "fmi2GetReal", vr, n, value);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer value[]) {
    INSTANCE(c);
    return CALL(hf_get_integer, "fmi2GetInteger", vr, n, value);
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
    INSTANCE(c);
    return CALL(hf_set_real, "fmi2SetReal", vr, n, value);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer value[]) {
    INSTANCE(c);
    (void)value;
    return CALL(hf_set_integer, "fmi2SetInteger", vr, n);
}

/* This FMU has no Boolean and no String variables. */
#define NO_VARIABLES(function, type)                                                      \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t n, type value[]) { \
        INSTANCE(c);                                                                      \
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
    INSTANCE(c);
    return CALL(hf_get_state, "fmi2GetFMUstate", state);
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    INSTANCE(c);
    return CALL(hf_set_state, "fmi2SetFMUstate", state);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    INSTANCE(c);
    hf_free_state(state);
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    INSTANCE(c);
    return CALL(hf_serialized_state_size, "fmi2SerializedFMUstateSize", state, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                 size_t size) {
    INSTANCE(c);
    return CALL(hf_serialize_state, "fmi2SerializeFMUstate", state, (unsigned char *)bytes,
                size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    INSTANCE(c);
    return CALL(hf_deserialize_state, "fmi2DeSerializeFMUstate", (const unsigned char *)bytes,
                size, state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[],
                                        size_t n_unknown, const fmi2ValueReference known[],
                                        size_t n_known, const fmi2Real dv_known[],
                                        fmi2Real dv_unknown[]) {
    INSTANCE(c);
    (void)unknown; (void)n_unknown; (void)known; (void)n_known; (void)dv_known;
    (void)dv_unknown;
    return (fmi2Status)hf_fail(in, "fmi2GetDirectionalDerivative: not provided by this FMU "
                                   "(providesDirectionalDerivative is false)");
}

/* ------------------------------------------------------------------- FMI: co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    INSTANCE(c);
    (void)vr; (void)n; (void)order; (void)value;
    return (fmi2Status)hf_fail(in, "fmi2SetRealInputDerivatives: this FMU does not interpolate "
                                   "inputs (canInterpolateInputs is false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t n, const fmi2Integer order[], fmi2Real value[]) {
    INSTANCE(c);
    (void)vr; (void)n; (void)order; (void)value;
    return (fmi2Status)hf_fail(in, "fmi2GetRealOutputDerivatives: this FMU gives no output "
                                   "derivatives (maxOutputDerivativeOrder is 0)");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real current_time, fmi2Real step,
                      fmi2Boolean no_set_prior) {
    INSTANCE(c);
    (void)no_set_prior;
    return CALL(hf_do_step, "fmi2DoStep", current_time, step);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    INSTANCE(c);
    return (fmi2Status)hf_fail(in, "fmi2CancelStep: fmi2DoStep never runs asynchronously in "
                                   "this FMU");
}

static fmi2Status no_status(fmi2Component c, const char *function) {
    INSTANCE(c);
    hf_log(in, HF_WARNING, "logStatusWarning", function);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status *value) {
    (void)kind;
    (void)value;
    return no_status(c, "fmi2GetStatus: fmi2DoStep never returns fmi2Pending in this FMU");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real *value) {
    INSTANCE(c);
    if (kind == fmi2LastSuccessfulTime && value) {
        *value = hf_time(in);
        return fmi2OK;
    }
    return no_status(c, "fmi2GetRealStatus: only fmi2LastSuccessfulTime is available");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind,
                                fmi2Integer *value) {
    (void)kind;
    (void)value;
    return no_status(c, "fmi2GetIntegerStatus: no integer status is available");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind,
                                fmi2Boolean *value) {
    INSTANCE(c);
    if (kind == fmi2Terminated && value) {
        *value = fmi2False;
        return fmi2OK;
    }
    return no_status(c, "fmi2GetBooleanStatus: only fmi2Terminated is available");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind, fmi2String *value) {
    (void)kind;
    (void)value;
    return no_status(c, "fmi2GetStringStatus: no string status is available");
}

/* ------------------------------------------------------------------ FMI: model exchange */

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    INSTANCE(c);
    return CALL(hf_enter_event_mode, "fmi2EnterEventMode");
}

/* At an event: the state projected onto its admissible set (a gate back on its limit). */
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    int changed = 0;
    HfStatus status;
    INSTANCE(c);
    if (!info) return (fmi2Status)hf_fail(in, "fmi2NewDiscreteStates: the event info is NULL");
    status = hf_update_discrete_states(in, "fmi2NewDiscreteStates", &changed);
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = changed ? fmi2True : fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return (fmi2Status)status;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    INSTANCE(c);
    return CALL(hf_enter_continuous_time_mode, "fmi2EnterContinuousTimeMode");
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set_prior,
                                       fmi2Boolean *enter_event_mode,
                                       fmi2Boolean *terminate_simulation) {
    int event = 0;
    HfStatus status;
    INSTANCE(c);
    (void)no_set_prior;
    if (!enter_event_mode || !terminate_simulation)
        return (fmi2Status)hf_fail(in, "fmi2CompletedIntegratorStep: NULL argument");
    status = hf_completed_integrator_step(in, "fmi2CompletedIntegratorStep", &event);
    *enter_event_mode = event ? fmi2True : fmi2False;
    *terminate_simulation = fmi2False;
    return (fmi2Status)status;
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    INSTANCE(c);
    return CALL(hf_set_time, "fmi2SetTime", time);
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    INSTANCE(c);
    return CALL(hf_set_continuous_states, "fmi2SetContinuousStates", x, n);
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    INSTANCE(c);
    return CALL(hf_get_state_vector, "fmi2GetContinuousStates", x, n, HF_STATES);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real nominals[], size_t n) {
    INSTANCE(c);
    return CALL(hf_get_state_vector, "fmi2GetNominalsOfContinuousStates", nominals, n,
                HF_NOMINALS);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    INSTANCE(c);
    return CALL(hf_get_state_vector, "fmi2GetDerivatives", dx, n, HF_DERIVATIVES);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    INSTANCE(c);
    return CALL(hf_get_event_indicators, "fmi2GetEventIndicators", z, n);
}
