/*
 * The instance of a native hydrofmu FMU, apart from any FMI version: its values, its modes, its
 * error contract, its FMU state and its steady-state initialisation, written once (instance.c)
 * for both FMI layers. fmi2Functions.c and fmi3Functions.c are thin: each maps its version's
 * functions, types and callbacks onto the calls below, which take the name of the FMI function
 * they serve (for the messages) and return an HfStatus, numerically the same as fmi2Status and
 * fmi3Status.
 *
 * The contract (the same as the pythonfmu flavour's, hydrofmu/backends/pythonfmu/adapter.py):
 * - a call that cannot be honoured returns HF_ERROR with a logged message naming the variable
 *   and the value; the instance then refuses further work until Reset. Nothing is fatal;
 * - in initialisation mode the outputs follow the inputs through the model's steady state;
 *   ExitInitializationMode checks the inputs are a plausible operating point;
 * - outputs are computed from the current state and the current inputs (direct feedthrough as
 *   the model description declares it);
 * - DoStep advances the model over the communication step with the inputs held;
 * - a newly passed physical limit (a bit of limit_flag) is logged as a warning;
 * - the FMU state (get, set, serialise) is everything that shapes the future.
 * All state lives in the instance: many instances and threads are safe.
 */
#ifndef HYDROFMU_INSTANCE_H
#define HYDROFMU_INSTANCE_H

#include <stddef.h>

#include "hydrofmu_model.h"

typedef enum { HF_OK = 0, HF_WARNING = 1, HF_DISCARD = 2, HF_ERROR = 3 } HfStatus;

/* What differs in the messages between the FMI versions. */
typedef struct {
    const char *prefix;       /* "fmi2": the prefix of every function's name */
    const char *token_name;   /* "GUID" or "instantiation token" */
    const char *real_type;    /* "Real" or "Float64" */
    const char *integer_type; /* "Integer" or "Int32" */
} HfApi;

/* How the layer logs a message through its host's callback; `host` is what the layer passed
 * to hf_instantiate. */
typedef void HfLog(void *host, const char *instance_name, HfStatus status,
                   const char *category, const char *text);

/* A new instance, or NULL with the reason logged through `log` (a missing name, a token of
 * another FMU, model exchange asked of a model without an ODE form). `host` is the layer's
 * record of its host's callbacks (malloc'ed; the instance owns and frees it, also on failure). */
HfInstance *hf_instantiate(const HfApi *api, const char *function, const char *name,
                           const char *token, int model_exchange, int logging_on, HfLog *log,
                           void *host);
void hf_free(HfInstance *in);

/* An error of the layer itself (a call this FMU does not provide, a bad argument): logged, the
 * instance failed until Reset. Returns HF_ERROR. */
HfStatus hf_fail(HfInstance *in, const char *format, ...)
#if defined(__MINGW32__)
    __attribute__((format(gnu_printf, 2, 3)))
#elif defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* The states of the standards' state machines, one bit each, for the tables in which each FMI
 * layer says where each of its functions may be called. HF_S_ERROR is the state after an
 * error until Reset (FMI 2.0's error state; FMI 3.0 enters Terminated on an error, and its
 * table gives HF_S_ERROR what Terminated allows). The last four are states this FMU never
 * enters (it steps synchronously, never discards a step, has no structural parameters): a
 * function allowed only there is never allowed. */
#define HF_S_INSTANTIATED (1u << 0)
#define HF_S_INITIALIZATION (1u << 1)
#define HF_S_STEP (1u << 2) /* FMI 2.0 stepComplete, FMI 3.0 Step Mode */
#define HF_S_EVENT (1u << 3)
#define HF_S_CONTINUOUS (1u << 4)
#define HF_S_TERMINATED (1u << 5)
#define HF_S_ERROR (1u << 6)
#define HF_S_STEP_IN_PROGRESS (1u << 7)
#define HF_S_STEP_FAILED (1u << 8)
#define HF_S_STEP_CANCELED (1u << 9)
#define HF_S_CONFIGURATION (1u << 10)
#define HF_S_ANY ((1u << 11) - 1)

/* Whether `function` may be called in the instance's state: `co_simulation` and
 * `model_exchange` are the states its row of the standard's table allows for each interface
 * (0: not a function of that interface). If not, an error naming the state and where the
 * function is allowed (the instance then fails until Reset). Resets the call's status. */
int hf_allowed(HfInstance *in, const char *function, unsigned co_simulation,
               unsigned model_exchange);

/* A message logged with `status` (as given), nothing else changed. */
void hf_log(HfInstance *in, HfStatus status, const char *category, const char *text);
double hf_time(const HfInstance *in);

HfStatus hf_set_debug_logging(HfInstance *in, const char *function, int logging_on, size_t n,
                              const char *const categories[]);
HfStatus hf_setup_experiment(HfInstance *in, const char *function, double start_time);
HfStatus hf_enter_initialization_mode(HfInstance *in);
HfStatus hf_exit_initialization_mode(HfInstance *in, const char *function);
HfStatus hf_terminate(HfInstance *in);
HfStatus hf_reset(HfInstance *in);

/* The variables, by value reference (the Real/Float64 and the Integer/Int32 ones). */
HfStatus hf_get_real(HfInstance *in, const char *function, const unsigned int vr[], size_t n,
                     double value[]);
HfStatus hf_get_integer(HfInstance *in, const char *function, const unsigned int vr[],
                        size_t n, int value[]);
HfStatus hf_set_real(HfInstance *in, const char *function, const unsigned int vr[], size_t n,
                     const double value[]);
HfStatus hf_set_integer(HfInstance *in, const char *function, const unsigned int vr[],
                        size_t n);
/* A type this FMU has no variables of: only n = 0 is honoured. */
HfStatus hf_no_variables(HfInstance *in, const char *function, size_t n);

/* The FMU state: saved into *state (allocated on the first call), restored, freed. */
HfStatus hf_get_state(HfInstance *in, const char *function, void **state);
HfStatus hf_set_state(HfInstance *in, const char *function, const void *state);
void hf_free_state(void **state);
HfStatus hf_serialized_state_size(HfInstance *in, const char *function, const void *state,
                                  size_t *size);
HfStatus hf_serialize_state(HfInstance *in, const char *function, const void *state,
                            unsigned char bytes[], size_t size);
HfStatus hf_deserialize_state(HfInstance *in, const char *function, const unsigned char bytes[],
                              size_t size, void **state);

/* Co-simulation: advance over [current_time, current_time + step] with the inputs held. */
HfStatus hf_do_step(HfInstance *in, const char *function, double current_time, double step);

/* Model exchange. */
HfStatus hf_enter_event_mode(HfInstance *in);
/* At an event: the state projected onto its admissible set; *changed says whether it moved. */
HfStatus hf_update_discrete_states(HfInstance *in, int *changed);
HfStatus hf_enter_continuous_time_mode(HfInstance *in);
HfStatus hf_completed_integrator_step(HfInstance *in, int *enter_event_mode);
HfStatus hf_set_time(HfInstance *in, const char *function, double time);
HfStatus hf_set_continuous_states(HfInstance *in, const char *function, const double x[],
                                  size_t n);
typedef enum { HF_STATES, HF_NOMINALS, HF_DERIVATIVES } HfStateVector;
HfStatus hf_get_state_vector(HfInstance *in, const char *function, double values[], size_t n,
                             HfStateVector what);
HfStatus hf_get_event_indicators(HfInstance *in, const char *function, double z[], size_t n);

#endif
