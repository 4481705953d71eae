/*
 * hydrofmu's FMI 2.0 layer, written once for every native FMU: Co-Simulation, and Model
 * Exchange for the models with an ODE form (HF_HAS_ODE). The model itself is behind the small
 * interface of hydrofmu_model.h; the variable table (variables.h) and the model's constants
 * (config.h) are generated from the Python variable table (hydrofmu/native/config.py).
 *
 * The contract, the same as the pythonfmu flavour's (hydrofmu/fmi/adapter.py):
 * - a call that cannot be honoured returns fmi2Error with a logged message naming the variable
 *   and the value; the instance then refuses further work until fmi2Reset. Nothing returns
 *   fmi2Fatal;
 * - in initialisation mode the outputs follow the inputs through the model's steady state;
 *   fmi2ExitInitializationMode checks the inputs are a plausible operating point;
 * - outputs are computed from the current state and the current inputs (direct feedthrough as
 *   the model description declares it);
 * - fmi2DoStep advances the model over the communication step with the inputs held;
 * - a newly passed physical limit (a bit of limit_flag) is logged as a warning;
 * - the FMU state (get, set, serialise) is everything that shapes the future.
 * All state lives in the instance: many instances and threads are safe.
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#include "config.h"
#include "hydrofmu_model.h"

typedef enum { KIND_STATUS, KIND_PARAMETER, KIND_INPUT, KIND_OUTPUT, KIND_STATE,
               KIND_SETPOINT, KIND_DERIVATIVE } Kind;

typedef enum { BOUND_NONE, BOUND_INCLUSIVE, BOUND_STRICT } Bound;

typedef struct {
    const char *name;
    const char *unit;
    const char *description;
    Kind kind;
    int index;   /* position in the array of its kind */
    int integer; /* an Integer variable (fmu_status, limit_flag) */
    double start;
    Bound lower_bound, upper_bound;
    double lower, upper;
    const char *range_text; /* the valid range in words, for messages */
    /* plausible values of an input at initialisation (an operating point) */
    int has_plausible;
    double plausible_low, plausible_high;
    const char *plausible_hint;
} HfVariable;

typedef struct {
    int bit;
    const char *meaning;
} HfLimitBit;

#include "variables.h"

#define AT_LEAST_ONE(n) ((n) > 0 ? (n) : 1)

static int project_state(HfInstance *in);
static int would_project(HfInstance *in);
static void derivatives(HfInstance *in, double *dx);
static void event_indicators(HfInstance *in, double *z);

typedef enum { MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_STEP, MODE_EVENT, MODE_CONTINUOUS,
               MODE_TERMINATED } Mode;

static const char *const MODE_NAMES[] = {"instantiated", "initialization", "step", "event",
                                          "continuous time", "terminated"};

enum { STATUS_OK = 0, STATUS_WARNING = 1, STATUS_DISCARD = 2, STATUS_ERROR = 3 };

/* Everything that shapes the future; copied as a whole for an FMU state. */
typedef struct {
    Mode mode;
    int failed;
    int initialised; /* the model is set up and the state holds a solution */
    int stale;       /* initialisation mode: the steady state needs computing */
    int outputs_stale;
    int reported_flag; /* limit_flag bits already logged */
    double time;
    double p[AT_LEAST_ONE(HF_N_PARAMETERS)];
    double u[AT_LEAST_ONE(HF_N_INPUTS)];
    double y[AT_LEAST_ONE(HF_N_OUTPUTS)];
    double x[AT_LEAST_ONE(HF_N_STATES)];
    double s[AT_LEAST_ONE(HF_N_SETPOINTS)];
} Values;

struct HfInstance {
    char *name;
    fmi2CallbackFunctions host;
    fmi2Type type;
    int logging_on;
    int status; /* of the last call, the Integer fmu_status */
    Values v;
    ModelData *model;
};

typedef struct {
    Values v;
    size_t memory_size;
    double *memory; /* the model's memory beyond the states */
} SavedState;

/* ------------------------------------------------------------------------------- logging */

static void log_text(HfInstance *in, fmi2Status status, const char *category,
                     const char *text) {
    if (status == fmi2OK && !in->logging_on) return;
    if (in->host.logger)
        in->host.logger(in->host.componentEnvironment, in->name, status, category, "%s", text);
}

static void log_vformat(HfInstance *in, fmi2Status status, const char *category,
                        const char *format, va_list args) {
    char text[2048];
    vsnprintf(text, sizeof text, format, args);
    log_text(in, status, category, text);
}

/* An error: logged, the instance failed until fmi2Reset. */
static fmi2Status fail(HfInstance *in, const char *format, ...) {
    va_list args;
    va_start(args, format);
    log_vformat(in, fmi2Error, "logStatusError", format, args);
    va_end(args);
    in->v.failed = 1;
    in->status = STATUS_ERROR;
    return fmi2Error;
}

int hf_error(HfInstance *in, const char *format, ...) {
    va_list args;
    va_start(args, format);
    log_vformat(in, fmi2Error, "logStatusError", format, args);
    va_end(args);
    in->v.failed = 1;
    in->status = STATUS_ERROR;
    return -1;
}

#if HF_LIMIT_FLAG_OUTPUT >= 0
static void warn(HfInstance *in, const char *format, ...) {
    va_list args;
    va_start(args, format);
    log_vformat(in, fmi2Warning, "logStatusWarning", format, args);
    va_end(args);
    if (in->status < STATUS_WARNING) in->status = STATUS_WARNING;
}
#endif

/* Start a call: refuse it if the instance has failed. */
static int begin(HfInstance *in, const char *function) {
    if (in->v.failed) {
        fail(in, "%s: the instance is in error state after an earlier error; call fmi2Reset "
                 "or fmi2FreeInstance", function);
        return 0;
    }
    in->status = STATUS_OK;
    return 1;
}

static fmi2Status call_status(const HfInstance *in) {
    return in->status >= STATUS_ERROR ? fmi2Error : (fmi2Status)in->status;
}

#define INSTANCE(c)                                                                        \
    HfInstance *in = (HfInstance *)(c);                                                    \
    if (!in) return fmi2Error

/* ---------------------------------------------------------------------------- the model */

static void set_start_values(HfInstance *in) {
    int vr;
    memset(&in->v, 0, sizeof in->v);
    for (vr = 0; vr < HF_N_VARIABLES; vr++) {
        const HfVariable *var = &hf_variables[vr];
        if (var->kind == KIND_PARAMETER) in->v.p[var->index] = var->start;
        if (var->kind == KIND_INPUT) in->v.u[var->index] = var->start;
    }
    in->v.mode = MODE_INSTANTIATED;
    in->v.stale = 1;
    in->v.outputs_stale = 1;
}

static void release_model(HfInstance *in) {
    if (in->model) {
        model_release(in->model);
        free(in->model);
        in->model = NULL;
    }
}

/* A fresh ModelData from the parameters, each checked against its range first. */
static int build_model(HfInstance *in) {
    int vr;
    release_model(in);
    for (vr = 0; vr < HF_N_VARIABLES; vr++) {
        const HfVariable *var = &hf_variables[vr];
        double value;
        int ok;
        if (var->kind != KIND_PARAMETER) continue;
        value = in->v.p[var->index];
        ok = !((var->lower_bound == BOUND_STRICT && !(value > var->lower))
               || (var->lower_bound == BOUND_INCLUSIVE && !(value >= var->lower))
               || (var->upper_bound == BOUND_STRICT && !(value < var->upper))
               || (var->upper_bound == BOUND_INCLUSIVE && !(value <= var->upper)));
        if (!ok) {
            char text[HF_REPR_SIZE];
            hf_repr(value, text);
            return hf_error(in, "%s parameter %s = %s %s is out of range: expected %s (%s)",
                            HF_LABEL, var->name, text, var->unit, var->range_text,
                            var->description);
        }
    }
    in->model = (ModelData *)calloc(1, model_data_size());
    if (!in->model) return hf_error(in, "out of memory for the model's data");
    if (model_setup(in->model, in->v.p, in) != 0) {
        release_model(in);
        return -1;
    }
    return 0;
}

/* Whether every published value is finite; an error naming the first that is not. One sum
 * tests them all on the common path (it is finite only if every term is; per-unit values are
 * far from overflowing it), as the Python adapter does; the variables are searched only when
 * it is not. */
static int check_finite(HfInstance *in, const double *y, const double *x, const double *s) {
    double sum = 0.0;
    int vr, i;
    for (i = 0; i < HF_N_OUTPUTS; i++) sum += y[i];
    for (i = 0; i < HF_N_STATES; i++) sum += x[i];
    for (i = 0; i < HF_N_SETPOINTS; i++) sum += s[i];
    if (isfinite(sum)) return 1;
    for (vr = 0; vr < HF_N_VARIABLES; vr++) {
        const HfVariable *var = &hf_variables[vr];
        const double *values = var->kind == KIND_OUTPUT ? y : var->kind == KIND_STATE ? x
                               : var->kind == KIND_SETPOINT ? s : NULL;
        if (values && !isfinite(values[var->index])) {
            char inputs[1024];
            size_t used = 0;
            inputs[0] = '\0';
            for (i = 0; i < HF_N_VARIABLES && used < sizeof inputs; i++)
                if (hf_variables[i].kind == KIND_INPUT) {
                    char text[HF_REPR_SIZE];
                    hf_repr(in->v.u[hf_variables[i].index], text);
                    used += (size_t)snprintf(inputs + used, sizeof inputs - used, "%s%s = %s",
                                             used ? ", " : "", hf_variables[i].name, text);
                }
            hf_error(in, "%s %s became %g at t = %.9g s; the inputs were %s",
                     var->kind == KIND_OUTPUT ? "output" : var->kind == KIND_STATE ? "state"
                                                                                   : "setpoint",
                     var->name, values[var->index], in->v.time, inputs);
            return 0;
        }
    }
    return 1;
}

/* Log, as a warning, each physical limit the model has newly passed. */
static void report_limits(HfInstance *in) {
#if HF_LIMIT_FLAG_OUTPUT >= 0
    int flag = (int)in->v.y[HF_LIMIT_FLAG_OUTPUT];
    int fresh = flag & ~in->v.reported_flag;
    size_t i;
    if (flag == in->v.reported_flag) return;
    in->v.reported_flag = flag;
    for (i = 0; i < sizeof hf_limit_bits / sizeof hf_limit_bits[0]; i++)
        if (fresh & hf_limit_bits[i].bit)
            warn(in, "t = %.9g s: %s; limit_flag = %d", in->v.time, hf_limit_bits[i].meaning,
                 flag);
#else
    (void)in;
#endif
}

/* The outputs from the current state and inputs; 0 (an error logged) if any is not finite. */
static int update_outputs(HfInstance *in) {
    double y[AT_LEAST_ONE(HF_N_OUTPUTS)];
    if (!in->v.outputs_stale) return 1;
    model_output(in->model, in->v.x, in->v.u, y);
    if (!check_finite(in, y, in->v.x, in->v.s)) return 0;
    memcpy(in->v.y, y, sizeof y);
    in->v.outputs_stale = 0;
    report_limits(in);
    return 1;
}

/* Initialisation mode: the steady state for the current parameters and inputs. */
static int steady_state(HfInstance *in) {
    double x[AT_LEAST_ONE(HF_N_STATES)] = {0};
    in->v.stale = 0;
    in->v.initialised = 0;
    if (build_model(in) != 0) return 0;
    if (model_initialize(in->model, in->v.u, x, in) != 0) return 0;
    memcpy(in->v.x, x, sizeof x);
    model_setpoints(in->model, in->v.s);
    in->v.initialised = 1;
    in->v.outputs_stale = 1;
    return update_outputs(in);
}

/* An implausible operating point at initialisation is an error, never a silent start. */
static int check_plausible_inputs(HfInstance *in) {
    int vr;
    for (vr = 0; vr < HF_N_VARIABLES; vr++) {
        const HfVariable *var = &hf_variables[vr];
        double value;
        if (var->kind != KIND_INPUT || !var->has_plausible) continue;
        value = in->v.u[var->index];
        if (!(var->plausible_low <= value && value <= var->plausible_high)) {
            char text[HF_REPR_SIZE];
            hf_repr(value, text);
            hf_error(in, "fmi2ExitInitializationMode: input %s = %s %s is not a plausible "
                         "operating point (expected %g to %g): %s", var->name, text, var->unit,
                     var->plausible_low, var->plausible_high, var->plausible_hint);
            return 0;
        }
    }
    return 1;
}

/* Whether the instance is in `mode`; an error naming the call and the mode it is in if not. */
static int in_mode(HfInstance *in, const char *function, Mode mode) {
    if (in->v.mode == mode) return 1;
    fail(in, "%s called in mode '%s'", function, MODE_NAMES[in->v.mode]);
    return 0;
}

/* -------------------------------------------------------------------- FMI: the instance */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

static char *copy_text(const char *text) {
    size_t n = strlen(text) + 1;
    char *copy = (char *)malloc(n);
    if (copy) memcpy(copy, text, n);
    return copy;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String token,
                              fmi2String resources, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean logging_on) {
    HfInstance *in;
    const char *problem = NULL;
    (void)resources;
    (void)visible;
    if (!functions || !functions->logger) return NULL; /* FMI 2.0 requires a logger */
    if (!name || !name[0])
        problem = "fmi2Instantiate: the instance name is missing";
    else if (!token || strcmp(token, HF_TOKEN) != 0)
        problem = "fmi2Instantiate: the GUID does not match this FMU's model description "
                  "(" HF_TOKEN ")";
    else if (type == fmi2ModelExchange && !HF_HAS_ODE)
        problem = "fmi2Instantiate: " HF_IDENTIFIER " supports co-simulation only (the model "
                  "has no ODE form: its memory is a history or a lattice, not states)";
    else if (type != fmi2ModelExchange && type != fmi2CoSimulation)
        problem = "fmi2Instantiate: unknown FMU type";
    if (problem) {
        functions->logger(functions->componentEnvironment, name ? name : "", fmi2Error,
                          "logStatusError", "%s", problem);
        return NULL;
    }
    in = (HfInstance *)calloc(1, sizeof *in);
    if (in) in->name = copy_text(name);
    if (!in || !in->name) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "%s", "fmi2Instantiate: out of memory");
        free(in);
        return NULL;
    }
    in->host = *functions;
    in->type = type;
    in->logging_on = logging_on;
    set_start_values(in);
    return in;
}

void fmi2FreeInstance(fmi2Component c) {
    HfInstance *in = (HfInstance *)c;
    if (!in) return;
    release_model(in);
    free(in->name);
    free(in);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean logging_on, size_t n,
                               const fmi2String categories[]) {
    static const char *const known[] = {"logStatusWarning", "logStatusError", "logStatusFatal",
                                        "logAll"};
    size_t i, k;
    INSTANCE(c);
    if (!begin(in, "fmi2SetDebugLogging")) return fmi2Error;
    for (i = 0; i < n; i++) {
        int found = 0;
        for (k = 0; k < sizeof known / sizeof known[0]; k++)
            if (categories[i] && strcmp(categories[i], known[k]) == 0) found = 1;
        if (!found)
            return fail(in, "fmi2SetDebugLogging: unknown log category %s%s%s",
                        categories[i] ? "'" : "", categories[i] ? categories[i] : "NULL",
                        categories[i] ? "'" : "");
    }
    in->logging_on = logging_on;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined,
                               fmi2Real tolerance, fmi2Real start_time,
                               fmi2Boolean stop_time_defined, fmi2Real stop_time) {
    INSTANCE(c);
    (void)tolerance_defined;
    (void)tolerance;
    (void)stop_time_defined;
    (void)stop_time;
    if (!begin(in, "fmi2SetupExperiment") || !in_mode(in, "fmi2SetupExperiment",
                                                       MODE_INSTANTIATED))
        return fmi2Error;
    if (!isfinite(start_time))
        return fail(in, "fmi2SetupExperiment: start time %g s is not finite", start_time);
    in->v.time = start_time;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    INSTANCE(c);
    if (!begin(in, "fmi2EnterInitializationMode")
        || !in_mode(in, "fmi2EnterInitializationMode", MODE_INSTANTIATED))
        return fmi2Error;
    in->v.mode = MODE_INITIALIZATION;
    in->v.stale = 1;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    INSTANCE(c);
    if (!begin(in, "fmi2ExitInitializationMode")
        || !in_mode(in, "fmi2ExitInitializationMode", MODE_INITIALIZATION))
        return fmi2Error;
    if (!check_plausible_inputs(in)) return fmi2Error;
    if ((in->v.stale || !in->v.initialised) && !steady_state(in)) return fmi2Error;
    in->v.mode = in->type == fmi2CoSimulation ? MODE_STEP : MODE_EVENT;
    return call_status(in);
}

fmi2Status fmi2Terminate(fmi2Component c) {
    INSTANCE(c);
    if (!begin(in, "fmi2Terminate")) return fmi2Error;
    in->v.mode = MODE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    INSTANCE(c);
    release_model(in);
    set_start_values(in);
    in->status = STATUS_OK;
    return fmi2OK;
}

/* ------------------------------------------------------------------ FMI: the variables */

/* The value references, checked: 0 (an error logged) if any is not a variable of that type. */
static int check_vrs(HfInstance *in, const char *function, const fmi2ValueReference vr[],
                     size_t n, int integer) {
    size_t i;
    if (n > 0 && !vr) {
        fail(in, "%s: the value reference array is NULL", function);
        return 0;
    }
    for (i = 0; i < n; i++)
        if (vr[i] >= HF_N_VARIABLES || hf_variables[vr[i]].integer != integer) {
            fail(in, "%s: value reference %u is not %s variable of this FMU", function,
                 (unsigned)vr[i], integer ? "an Integer" : "a Real");
            return 0;
        }
    return 1;
}

/* Make the values of the requested kinds current; 0 (an error logged) if they cannot be. */
static int prepare_get(HfInstance *in, const char *function, const fmi2ValueReference vr[],
                       size_t n) {
    size_t i;
    int computed = 0;
    for (i = 0; i < n; i++) {
        Kind kind = hf_variables[vr[i]].kind;
        if (kind != KIND_STATUS && kind != KIND_PARAMETER && kind != KIND_INPUT) computed = 1;
    }
    if (!computed) return 1;
    if (in->v.mode == MODE_INSTANTIATED) {
        fail(in, "%s: value reference %u (%s) has no value before "
                 "fmi2EnterInitializationMode: outputs, states and calculated parameters are "
                 "computed from the parameters and inputs", function, (unsigned)vr[0],
             hf_variables[vr[0]].name);
        return 0;
    }
    if (in->v.failed) { /* the last values, for diagnostics */
        if (!in->v.initialised)
            log_text(in, fmi2Error, "logStatusError", "the instance failed before it had values");
        return in->v.initialised;
    }
    if (in->v.mode == MODE_INITIALIZATION && in->v.stale) return steady_state(in);
    if (!in->v.initialised) return 0;
    return update_outputs(in);
}

static double value_of(const HfInstance *in, fmi2ValueReference vr, const double *dx) {
    const HfVariable *var = &hf_variables[vr];
    switch (var->kind) {
    case KIND_DERIVATIVE: return dx[var->index];
    case KIND_STATUS: return in->v.failed ? STATUS_ERROR : in->status;
    case KIND_PARAMETER: return in->v.p[var->index];
    case KIND_INPUT: return in->v.u[var->index];
    case KIND_OUTPUT: return in->v.y[var->index];
    case KIND_STATE: return in->v.x[var->index];
    case KIND_SETPOINT: return in->v.s[var->index];
    }
    return 0.0;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       fmi2Real value[]) {
    double dx[AT_LEAST_ONE(HF_N_STATES)] = {0};
    size_t i;
    INSTANCE(c);
    if (!in->v.failed) in->status = STATUS_OK;
    if (!check_vrs(in, "fmi2GetReal", vr, n, 0)) return fmi2Error;
    if (n > 0 && !value) return fail(in, "fmi2GetReal: the value array is NULL");
    if (!prepare_get(in, "fmi2GetReal", vr, n)) return fmi2Error;
    for (i = 0; i < n; i++)
        if (hf_variables[vr[i]].kind == KIND_DERIVATIVE) {
            derivatives(in, dx);
            break;
        }
    for (i = 0; i < n; i++) value[i] = value_of(in, vr[i], dx);
    return in->v.failed ? fmi2OK : call_status(in); /* gets after a failure: diagnostics */
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer value[]) {
    size_t i;
    int status_only = 1;
    INSTANCE(c);
    if (!check_vrs(in, "fmi2GetInteger", vr, n, 1)) return fmi2Error;
    if (n > 0 && !value) return fail(in, "fmi2GetInteger: the value array is NULL");
    for (i = 0; i < n; i++)
        if (hf_variables[vr[i]].kind != KIND_STATUS) status_only = 0;
    if (!status_only) {
        int last = in->status;
        if (!prepare_get(in, "fmi2GetInteger", vr, n)) return fmi2Error;
        if (!in->v.failed) in->status = last > in->status ? last : in->status;
    }
    for (i = 0; i < n; i++) value[i] = (fmi2Integer)value_of(in, vr[i], NULL);
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
    size_t i;
    INSTANCE(c);
    if (!begin(in, "fmi2SetReal")) return fmi2Error;
    if (!check_vrs(in, "fmi2SetReal", vr, n, 0)) return fmi2Error;
    if (n > 0 && !value) return fail(in, "fmi2SetReal: the value array is NULL");
    for (i = 0; i < n; i++) {
        const HfVariable *var = &hf_variables[vr[i]];
        if (!isfinite(value[i]))
            return fail(in, "fmi2SetReal: %s %s = %g is not finite",
                        var->kind == KIND_PARAMETER ? "parameter" : "input", var->name,
                        value[i]);
        if (var->kind == KIND_PARAMETER) {
            if (in->v.mode != MODE_INSTANTIATED && in->v.mode != MODE_INITIALIZATION)
                return fail(in, "fmi2SetReal: parameter %s is fixed: it can be set only before "
                                "fmi2ExitInitializationMode (mode is '%s')", var->name,
                            MODE_NAMES[in->v.mode]);
            in->v.p[var->index] = value[i];
        } else if (var->kind == KIND_INPUT) {
            if (in->v.mode == MODE_TERMINATED)
                return fail(in, "fmi2SetReal: input %s cannot be set after fmi2Terminate",
                            var->name);
            in->v.u[var->index] = value[i];
        } else {
            return fail(in, "fmi2SetReal: %s %s cannot be set (it is computed by the FMU)",
                        var->kind == KIND_OUTPUT ? "output" : var->kind == KIND_STATE
                            ? "state" : "calculated variable", var->name);
        }
        in->v.stale = 1;
        in->v.outputs_stale = 1;
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer value[]) {
    INSTANCE(c);
    (void)value;
    if (!begin(in, "fmi2SetInteger")) return fmi2Error;
    if (!check_vrs(in, "fmi2SetInteger", vr, n, 1)) return fmi2Error;
    if (n > 0)
        return fail(in, "fmi2SetInteger: %s cannot be set (it is computed by the FMU)",
                    hf_variables[vr[0]].name);
    return fmi2OK;
}

static fmi2Status no_variables(fmi2Component c, const char *function, size_t n) {
    INSTANCE(c);
    if (!begin(in, function)) return fmi2Error;
    if (n > 0) return fail(in, "%s: this FMU has no variables of that type", function);
    return fmi2OK;
}

/* This FMU has no Boolean and no String variables. */
#define NO_VARIABLES(function, type)                                                      \
    fmi2Status function(fmi2Component c, const fmi2ValueReference vr[], size_t n, type value[]) { \
        (void)vr;                                                                         \
        (void)value;                                                                      \
        return no_variables(c, #function, n);                                             \
    }
NO_VARIABLES(fmi2GetBoolean, fmi2Boolean)
NO_VARIABLES(fmi2SetBoolean, const fmi2Boolean)
NO_VARIABLES(fmi2GetString, fmi2String)
NO_VARIABLES(fmi2SetString, const fmi2String)

/* ------------------------------------------------------------------ FMI: the FMU state */

#define STATE_MAGIC "hydrofmu-state-1"

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    SavedState *saved;
    INSTANCE(c);
    if (!state) return fail(in, "fmi2GetFMUstate: the state pointer is NULL");
    saved = (SavedState *)*state;
    if (!saved) {
        saved = (SavedState *)calloc(1, sizeof *saved);
        if (!saved) return fail(in, "fmi2GetFMUstate: out of memory");
    }
    saved->v = in->v;
    free(saved->memory);
    saved->memory = NULL;
    saved->memory_size = in->model && in->v.initialised ? model_memory_size(in->model) : 0;
    if (saved->memory_size) {
        saved->memory = (double *)malloc(saved->memory_size * sizeof(double));
        if (!saved->memory) {
            if (!*state) free(saved);
            return fail(in, "fmi2GetFMUstate: out of memory for %zu values",
                        saved->memory_size);
        }
        model_memory_save(in->model, saved->memory);
    }
    *state = saved;
    return fmi2OK;
}

/* Restore values and rebuild the model from them (the model's memory from `memory`). */
static fmi2Status restore(HfInstance *in, const Values *v, const double *memory, size_t n) {
    in->v = *v;
    in->status = STATUS_OK;
    release_model(in);
    if (!in->v.initialised) return fmi2OK;
    if (build_model(in) != 0) return fmi2Error;
    model_restore_setpoints(in->model, in->v.s);
    if (model_memory_load(in->model, memory, n, in) != 0) return fmi2Error;
    in->v.failed = v->failed;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    const SavedState *saved = (const SavedState *)state;
    INSTANCE(c);
    if (!saved) return fail(in, "fmi2SetFMUstate: the state is NULL");
    return restore(in, &saved->v, saved->memory, saved->memory_size);
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    INSTANCE(c);
    if (state && *state) {
        SavedState *saved = (SavedState *)*state;
        free(saved->memory);
        free(saved);
        *state = NULL;
    }
    return fmi2OK;
}

/* Serialised: the magic text, the token, the size of Values, the values, the memory size and
 * the memory, all in this machine's byte order. */
static size_t serialized_size(const SavedState *saved) {
    return sizeof STATE_MAGIC + sizeof HF_TOKEN + sizeof(uint64_t) + sizeof(Values)
           + sizeof(uint64_t) + saved->memory_size * sizeof(double);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    INSTANCE(c);
    if (!state || !size) return fail(in, "fmi2SerializedFMUstateSize: NULL argument");
    *size = serialized_size((const SavedState *)state);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                 size_t size) {
    const SavedState *saved = (const SavedState *)state;
    uint64_t values_size = sizeof(Values), memory_size;
    char *at = (char *)bytes;
    INSTANCE(c);
    if (!saved || !bytes) return fail(in, "fmi2SerializeFMUstate: NULL argument");
    if (size < serialized_size(saved))
        return fail(in, "fmi2SerializeFMUstate: %zu bytes given, %zu needed", size,
                    serialized_size(saved));
    memory_size = saved->memory_size;
    memcpy(at, STATE_MAGIC, sizeof STATE_MAGIC);
    at += sizeof STATE_MAGIC;
    memcpy(at, HF_TOKEN, sizeof HF_TOKEN);
    at += sizeof HF_TOKEN;
    memcpy(at, &values_size, sizeof values_size);
    at += sizeof values_size;
    memcpy(at, &saved->v, sizeof saved->v);
    at += sizeof saved->v;
    memcpy(at, &memory_size, sizeof memory_size);
    at += sizeof memory_size;
    if (saved->memory_size) memcpy(at, saved->memory, saved->memory_size * sizeof(double));
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    const char *at = (const char *)bytes;
    size_t header = sizeof STATE_MAGIC + sizeof HF_TOKEN + sizeof(uint64_t);
    uint64_t values_size, memory_size;
    SavedState *saved;
    INSTANCE(c);
    if (!bytes || !state) return fail(in, "fmi2DeSerializeFMUstate: NULL argument");
    if (size < sizeof STATE_MAGIC || memcmp(at, STATE_MAGIC, sizeof STATE_MAGIC) != 0)
        return fail(in, "fmi2DeSerializeFMUstate: the %zu bytes are not a serialised state of "
                        "a hydrofmu FMU", size);
    if (size < sizeof STATE_MAGIC + sizeof HF_TOKEN
        || memcmp(at + sizeof STATE_MAGIC, HF_TOKEN, sizeof HF_TOKEN) != 0)
        return fail(in, "fmi2DeSerializeFMUstate: the state was saved by another FMU (its "
                        "GUID is not " HF_TOKEN ")");
    if (size < header + sizeof(Values) + sizeof(uint64_t))
        return fail(in, "fmi2DeSerializeFMUstate: %zu bytes do not match the state's size",
                    size);
    memcpy(&values_size, at + sizeof STATE_MAGIC + sizeof HF_TOKEN, sizeof values_size);
    if (values_size != sizeof(Values))
        return fail(in, "fmi2DeSerializeFMUstate: the state was saved by a binary of another "
                        "layout");
    at += header + sizeof(Values);
    memcpy(&memory_size, at, sizeof memory_size);
    at += sizeof memory_size;
    if (memory_size > (size - header - sizeof(Values) - sizeof(uint64_t)) / sizeof(double)
        || size != header + sizeof(Values) + sizeof(uint64_t) + memory_size * sizeof(double))
        return fail(in, "fmi2DeSerializeFMUstate: %zu bytes do not match the state's size",
                    size);
    saved = (SavedState *)*state;
    if (!saved) {
        saved = (SavedState *)calloc(1, sizeof *saved);
        if (!saved) return fail(in, "fmi2DeSerializeFMUstate: out of memory");
    }
    free(saved->memory);
    saved->memory = NULL;
    memcpy(&saved->v, bytes + header, sizeof saved->v);
    saved->memory_size = (size_t)memory_size;
    if (memory_size) {
        saved->memory = (double *)malloc((size_t)memory_size * sizeof(double));
        if (!saved->memory) {
            if (!*state) free(saved);
            return fail(in, "fmi2DeSerializeFMUstate: out of memory");
        }
        memcpy(saved->memory, at, (size_t)memory_size * sizeof(double));
    }
    *state = saved;
    return fmi2OK;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[],
                                        size_t n_unknown, const fmi2ValueReference known[],
                                        size_t n_known, const fmi2Real dv_known[],
                                        fmi2Real dv_unknown[]) {
    INSTANCE(c);
    (void)unknown; (void)n_unknown; (void)known; (void)n_known; (void)dv_known;
    (void)dv_unknown;
    return fail(in, "fmi2GetDirectionalDerivative: not provided by this FMU "
                    "(providesDirectionalDerivative is false)");
}

/* ------------------------------------------------------------------- FMI: co-simulation */

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    INSTANCE(c);
    (void)vr; (void)n; (void)order; (void)value;
    return fail(in, "fmi2SetRealInputDerivatives: this FMU does not interpolate inputs "
                    "(canInterpolateInputs is false)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t n, const fmi2Integer order[], fmi2Real value[]) {
    INSTANCE(c);
    (void)vr; (void)n; (void)order; (void)value;
    return fail(in, "fmi2GetRealOutputDerivatives: this FMU gives no output derivatives "
                    "(maxOutputDerivativeOrder is 0)");
}

#define TIME_TOLERANCE 1e-9 /* relative, on the current communication point (t0 + n h) */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real current_time, fmi2Real step,
                      fmi2Boolean no_set_prior) {
    double x[AT_LEAST_ONE(HF_N_STATES)];
    INSTANCE(c);
    (void)no_set_prior;
    if (!begin(in, "fmi2DoStep")) return fmi2Error;
    if (in->type != fmi2CoSimulation)
        return fail(in, "fmi2DoStep: this instance is a model-exchange instance");
    if (in->v.mode != MODE_STEP)
        return fail(in, "fmi2DoStep called in mode '%s'; call fmi2ExitInitializationMode "
                        "first", MODE_NAMES[in->v.mode]);
    if (!(step > 0.0) || !isfinite(step)) {
        char text[HF_REPR_SIZE];
        hf_repr(step, text);
        return fail(in, "fmi2DoStep: communication step size %s s must be > 0", text);
    }
    if (!(fabs(current_time - in->v.time) <= TIME_TOLERANCE * fmax(1.0, fabs(in->v.time)))) {
        char now[HF_REPR_SIZE], end[HF_REPR_SIZE];
        hf_repr(current_time, now);
        hf_repr(in->v.time, end);
        return fail(in, "fmi2DoStep: current time %s s does not match the end of the previous "
                        "step, %s s", now, end);
    }
    memcpy(x, in->v.x, sizeof x);
    if (model_advance(in->model, x, in->v.u, step, in) != 0) return fmi2Error;
    in->v.time = current_time + step;
    memcpy(in->v.x, x, sizeof x);
    in->v.outputs_stale = 1;
    if (!update_outputs(in)) return fmi2Error;
    return call_status(in);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    INSTANCE(c);
    return fail(in, "fmi2CancelStep: fmi2DoStep never runs asynchronously in this FMU");
}

static fmi2Status no_status(fmi2Component c, const char *function) {
    INSTANCE(c);
    log_text(in, fmi2Warning, "logStatusWarning", function);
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
        *value = in->v.time;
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

/* The model's ODE form; only models with one (HF_HAS_ODE) can be instantiated for Model
 * Exchange, so the others never reach these. */
static int project_state(HfInstance *in) {
#if HF_HAS_ODE
    return model_limit(in->model, in->v.x, in->v.u);
#else
    (void)in;
    return 0;
#endif
}

static int would_project(HfInstance *in) {
#if HF_HAS_ODE
    double x[AT_LEAST_ONE(HF_N_STATES)];
    memcpy(x, in->v.x, sizeof x);
    return model_limit(in->model, x, in->v.u);
#else
    (void)in;
    return 0;
#endif
}

static void derivatives(HfInstance *in, double *dx) {
#if HF_HAS_ODE
    model_derivatives(in->model, in->v.x, in->v.u, dx);
#else
    (void)in;
    (void)dx;
#endif
}

static void event_indicators(HfInstance *in, double *z) {
#if HF_HAS_ODE
    model_event_indicators(in->model, in->v.x, in->v.u, z);
#else
    (void)in;
    (void)z;
#endif
}

static int model_exchange(HfInstance *in, const char *function) {
    if (!begin(in, function)) return 0;
    if (in->type != fmi2ModelExchange) {
        fail(in, "%s: this instance is a co-simulation instance", function);
        return 0;
    }
    return 1;
}

static int in_modes(HfInstance *in, const char *function, int event, int continuous) {
    Mode mode = in->v.mode;
    if ((event && mode == MODE_EVENT) || (continuous && mode == MODE_CONTINUOUS)) return 1;
    fail(in, "%s called in mode '%s'", function, MODE_NAMES[mode]);
    return 0;
}

fmi2Status fmi2EnterEventMode(fmi2Component c) {
    INSTANCE(c);
    if (!model_exchange(in, "fmi2EnterEventMode")) return fmi2Error;
    if (!in_modes(in, "fmi2EnterEventMode", 1, 1)) return fmi2Error;
    in->v.mode = MODE_EVENT;
    return fmi2OK;
}

/* At an event: the state projected onto its admissible set (a gate back on its limit). */
fmi2Status fmi2NewDiscreteStates(fmi2Component c, fmi2EventInfo *info) {
    INSTANCE(c);
    if (!model_exchange(in, "fmi2NewDiscreteStates")) return fmi2Error;
    if (!in_modes(in, "fmi2NewDiscreteStates", 1, 0)) return fmi2Error;
    if (!info) return fail(in, "fmi2NewDiscreteStates: the event info is NULL");
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = project_state(in) ? fmi2True : fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    in->v.outputs_stale = 1;
    if (!update_outputs(in)) return fmi2Error;
    return call_status(in);
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component c) {
    INSTANCE(c);
    if (!model_exchange(in, "fmi2EnterContinuousTimeMode")) return fmi2Error;
    if (!in_modes(in, "fmi2EnterContinuousTimeMode", 1, 0)) return fmi2Error;
    in->v.mode = MODE_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component c, fmi2Boolean no_set_prior,
                                       fmi2Boolean *enter_event_mode,
                                       fmi2Boolean *terminate_simulation) {
    INSTANCE(c);
    (void)no_set_prior;
    if (!model_exchange(in, "fmi2CompletedIntegratorStep")) return fmi2Error;
    if (!in_modes(in, "fmi2CompletedIntegratorStep", 0, 1)) return fmi2Error;
    if (!enter_event_mode || !terminate_simulation)
        return fail(in, "fmi2CompletedIntegratorStep: NULL argument");
    *terminate_simulation = fmi2False;
    if (!update_outputs(in)) return fmi2Error; /* checks the state, reports limits */
    /* A state the projection would move (a flow solved as steady state below a small gate,
     * a gate past its limit) asks for an event, where fmi2NewDiscreteStates projects it. */
    *enter_event_mode = would_project(in) ? fmi2True : fmi2False;
    return call_status(in);
}

fmi2Status fmi2SetTime(fmi2Component c, fmi2Real time) {
    INSTANCE(c);
    if (!model_exchange(in, "fmi2SetTime")) return fmi2Error;
    if (!in_modes(in, "fmi2SetTime", 1, 1)) return fmi2Error;
    if (!isfinite(time)) return fail(in, "fmi2SetTime: time %g s is not finite", time);
    in->v.time = time;
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component c, const fmi2Real x[], size_t n) {
    size_t i;
    INSTANCE(c);
    if (!model_exchange(in, "fmi2SetContinuousStates")) return fmi2Error;
    if (!in_modes(in, "fmi2SetContinuousStates", 1, 1)) return fmi2Error;
    if (n != HF_N_STATES || (n > 0 && !x))
        return fail(in, "fmi2SetContinuousStates: %zu states given, the model has %d", n,
                    HF_N_STATES);
    for (i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return fail(in, "fmi2SetContinuousStates: state %zu = %g is not finite", i, x[i]);
    for (i = 0; i < n; i++) in->v.x[i] = x[i];
    in->v.outputs_stale = 1;
    return fmi2OK;
}

static fmi2Status get_state_vector(fmi2Component c, const char *function, fmi2Real values[],
                                   size_t n, int what) {
    double dx[AT_LEAST_ONE(HF_N_STATES)] = {0};
    size_t i;
    INSTANCE(c);
    if (!model_exchange(in, function)) return fmi2Error;
    if (in->v.mode == MODE_INSTANTIATED)
        return fail(in, "%s called before fmi2EnterInitializationMode", function);
    if (n != HF_N_STATES || (n > 0 && !values))
        return fail(in, "%s: %zu states asked for, the model has %d", function, n,
                    HF_N_STATES);
    if (in->v.mode == MODE_INITIALIZATION && in->v.stale && !steady_state(in))
        return fmi2Error;
    if (what == 0) {
        for (i = 0; i < n; i++) values[i] = in->v.x[i];
    } else if (what == 1) {
        for (i = 0; i < n; i++) values[i] = 1.0;
    } else {
        derivatives(in, dx);
        for (i = 0; i < n; i++) {
            if (!isfinite(dx[i]))
                return fail(in, "%s: the derivative of %s is %g at t = %.9g s", function,
                            hf_state_names[i], dx[i], in->v.time);
            values[i] = dx[i];
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetContinuousStates(fmi2Component c, fmi2Real x[], size_t n) {
    return get_state_vector(c, "fmi2GetContinuousStates", x, n, 0);
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component c, fmi2Real nominals[], size_t n) {
    return get_state_vector(c, "fmi2GetNominalsOfContinuousStates", nominals, n, 1);
}

fmi2Status fmi2GetDerivatives(fmi2Component c, fmi2Real dx[], size_t n) {
    return get_state_vector(c, "fmi2GetDerivatives", dx, n, 2);
}

fmi2Status fmi2GetEventIndicators(fmi2Component c, fmi2Real z[], size_t n) {
    double values[AT_LEAST_ONE(HF_N_EVENT_INDICATORS)];
    size_t i;
    INSTANCE(c);
    if (!model_exchange(in, "fmi2GetEventIndicators")) return fmi2Error;
    if (in->v.mode == MODE_INSTANTIATED)
        return fail(in, "fmi2GetEventIndicators called before fmi2EnterInitializationMode");
    if (n != HF_N_EVENT_INDICATORS || (n > 0 && !z))
        return fail(in, "fmi2GetEventIndicators: %zu indicators asked for, the model has %d",
                    n, HF_N_EVENT_INDICATORS);
    if (in->v.mode == MODE_INITIALIZATION && in->v.stale && !steady_state(in))
        return fmi2Error;
    event_indicators(in, values);
    for (i = 0; i < n; i++) z[i] = values[i];
    return fmi2OK;
}
