/*
 * The instance of a native hydrofmu FMU, for both FMI layers (instance.h says what it does and
 * the contract it keeps). The model is behind the small interface of hydrofmu_model.h; the
 * variable table (variables.h) and the model's constants (config.h) are generated from the
 * Python variable table (hydrofmu/backends/native/headers.py).
 */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "instance.h"

typedef enum { KIND_STATUS, KIND_PARAMETER, KIND_INPUT, KIND_OUTPUT, KIND_STATE,
               KIND_SETPOINT, KIND_DERIVATIVE, KIND_TIME, KIND_EVENT_INDICATOR } Kind;

typedef enum { BOUND_NONE, BOUND_INCLUSIVE, BOUND_STRICT } Bound;

typedef struct {
    const char *name;
    const char *unit;
    const char *description;
    Kind kind;
    int index;   /* position in the array of its kind */
    int integer; /* an Integer/Int32 variable (fmu_status, limit_flag) */
    double start;
    Bound lower_bound, upper_bound;
    double lower, upper;
    const char *range_text; /* the valid range (or the choices) in words, for messages */
    const double *choices;  /* a switch's values (NULL: a range) */
    int n_choices;
    /* plausible values of an input at initialisation (an operating point) */
    int has_plausible;
    double plausible_low, plausible_high;
    const char *plausible_hint;
} HfVariable;

typedef struct {
    int bit;
    const char *meaning;
} HfLimitBit;

typedef struct {
    int index; /* of the state */
    double minimum;
    const char *name, *unit, *below;
} HfStateMinimum;

#include "variables.h"

#define AT_LEAST_ONE(n) ((n) > 0 ? (n) : 1)

typedef enum { MODE_INSTANTIATED, MODE_INITIALIZATION, MODE_STEP, MODE_EVENT, MODE_CONTINUOUS,
               MODE_TERMINATED } Mode;

static const char *const MODE_NAMES[] = {"instantiated", "initialization", "step", "event",
                                          "continuous time", "terminated"};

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
    const HfApi *api;
    char *name;
    HfLog *log;
    void *host; /* the layer's record of its host's callbacks */
    int model_exchange;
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

static int project_state(HfInstance *in);
static int would_project(HfInstance *in);
static void derivatives(HfInstance *in, double *dx);
static void event_indicators(HfInstance *in, double *z);

/* ------------------------------------------------------------------------------- logging */

void hf_log(HfInstance *in, HfStatus status, const char *category, const char *text) {
    if (status == HF_OK && !in->logging_on) return;
    if (in->log) in->log(in->host, in->name, status, category, text);
}

static void log_vformat(HfInstance *in, HfStatus status, const char *category,
                        const char *format, va_list args) {
    char text[2048];
    vsnprintf(text, sizeof text, format, args);
    hf_log(in, status, category, text);
}

/* An error: logged, the instance failed until Reset. */
HfStatus hf_fail(HfInstance *in, const char *format, ...) {
    va_list args;
    va_start(args, format);
    log_vformat(in, HF_ERROR, "logStatusError", format, args);
    va_end(args);
    in->v.failed = 1;
    in->status = HF_ERROR;
    return HF_ERROR;
}

int hf_error(HfInstance *in, const char *format, ...) {
    va_list args;
    va_start(args, format);
    log_vformat(in, HF_ERROR, "logStatusError", format, args);
    va_end(args);
    in->v.failed = 1;
    in->status = HF_ERROR;
    return -1;
}

#if HF_LIMIT_FLAG_OUTPUT >= 0
static void warn(HfInstance *in, const char *format, ...) {
    va_list args;
    va_start(args, format);
    log_vformat(in, HF_WARNING, "logStatusWarning", format, args);
    va_end(args);
    if (in->status < HF_WARNING) in->status = HF_WARNING;
}
#endif

/* The state of the standards' state machines the instance is in (one HF_S_ bit). */
static unsigned state_of(const HfInstance *in) {
    static const unsigned bits[] = {HF_S_INSTANTIATED, HF_S_INITIALIZATION, HF_S_STEP,
                                    HF_S_EVENT, HF_S_CONTINUOUS, HF_S_TERMINATED};
    return in->v.failed ? HF_S_ERROR : bits[in->v.mode];
}

static const char *state_name(unsigned state) {
    static const char *const names[] = {"instantiated", "initialization mode", "step mode",
                                        "event mode", "continuous-time mode", "terminated",
                                        "error", "step in progress", "step failed",
                                        "step canceled", "configuration mode"};
    unsigned i;
    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if (state == 1u << i) return names[i];
    return "?";
}

int hf_allowed(HfInstance *in, const char *function, unsigned co_simulation,
               unsigned model_exchange) {
    unsigned allowed = in->model_exchange ? model_exchange : co_simulation;
    unsigned state = state_of(in);
    char where[512];
    size_t used = 0;
    unsigned bit;
    if (allowed & state) {
        if (!in->v.failed) in->status = HF_OK;
        return 1;
    }
    if (!allowed) {
        hf_fail(in, "%s: not a function of %s (this instance is a %s instance)", function,
                in->model_exchange ? "model exchange" : "co-simulation",
                in->model_exchange ? "model-exchange" : "co-simulation");
        return 0;
    }
    where[0] = '\0';
    for (bit = 1; bit <= HF_S_ANY && used < sizeof where; bit <<= 1)
        if (allowed & bit)
            used += (size_t)snprintf(where + used, sizeof where - used, "%s'%s'",
                                     used ? ", " : "", state_name(bit));
    if (in->v.failed)
        hf_fail(in, "%s: the instance is in error state after an earlier error; call %sReset "
                    "or %sFreeInstance (%s is allowed in %s)", function, in->api->prefix,
                in->api->prefix, function, where);
    else
        hf_fail(in, "%s called in state '%s'; it is allowed in %s", function,
                state_name(state), where);
    return 0;
}

static HfStatus call_status(const HfInstance *in) {
    return in->status >= HF_ERROR ? HF_ERROR : (HfStatus)in->status;
}

double hf_time(const HfInstance *in) { return in->v.time; }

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

/* A fresh ModelData from the parameters, each checked against its range (or its choices)
 * first. */
static int build_model(HfInstance *in) {
    int vr;
    release_model(in);
    for (vr = 0; vr < HF_N_VARIABLES; vr++) {
        const HfVariable *var = &hf_variables[vr];
        double value;
        int ok;
        if (var->kind != KIND_PARAMETER) continue;
        value = in->v.p[var->index];
        if (var->n_choices > 0) {
            int choice;
            for (ok = 0, choice = 0; choice < var->n_choices; choice++)
                ok = ok || value == var->choices[choice];
            if (!ok) {
                char text[HF_REPR_SIZE];
                hf_repr(value, text);
                return hf_error(in, "%s: %s = %s must be %s", HF_LABEL, var->name, text,
                                var->range_text);
            }
            continue;
        }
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
    model_read_parameters(in->model, in->v.p);
    if (model_setup(in->model, in) != 0) {
        release_model(in);
        return -1;
    }
    return 0;
}

/* Whether every state is at or above its minimum (where the model's equations hold); an
 * error naming the state and what a value below it means if not. */
static int check_minima(HfInstance *in, const double *x) {
    int i;
    for (i = 0; i < HF_N_STATE_MINIMA; i++) {
        const HfStateMinimum *d = &hf_state_minima[i];
        if (!(x[d->index] >= d->minimum)) {
            char value[HF_REPR_SIZE], minimum[HF_REPR_SIZE];
            hf_repr(x[d->index], value);
            hf_repr(d->minimum, minimum);
            hf_error(in, "state %s = %s %s fell below %s %s at t = %.9g s: %s", d->name, value,
                     d->unit, minimum, d->unit, in->v.time, d->below);
            return 0;
        }
    }
    return 1;
}

/* Whether every published value is finite and every state within its domain; an error
 * naming the first that is not. One sum tests finiteness on the common path (it is finite
 * only if every term is; per-unit values are far from overflowing it), as the Python adapter
 * does; the variables are searched only when it is not. */
static int check_values(HfInstance *in, const double *y, const double *x, const double *s) {
    double sum = 0.0;
    int vr, i;
    for (i = 0; i < HF_N_OUTPUTS; i++) sum += y[i];
    for (i = 0; i < HF_N_STATES; i++) sum += x[i];
    for (i = 0; i < HF_N_SETPOINTS; i++) sum += s[i];
    if (isfinite(sum)) return check_minima(in, x);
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

/* Whether the instance has a model to compute with; an error if not (its initialisation did
 * not complete, or a state could not be restored). Every use of the model goes through it. */
static int has_model(HfInstance *in) {
    if (in->model) return 1;
    hf_error(in, "the instance has no model: its initialisation did not complete or a saved "
                 "state could not be restored; call %sReset", in->api->prefix);
    return 0;
}

/* The outputs from the current state and inputs; 0 (an error logged) if any is not finite. */
static int update_outputs(HfInstance *in) {
    double y[AT_LEAST_ONE(HF_N_OUTPUTS)];
    if (!in->v.outputs_stale) return 1;
    if (!has_model(in)) return 0;
    model_output(in->model, in->v.x, in->v.u, y);
    if (!check_values(in, y, in->v.x, in->v.s)) return 0;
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
static int check_plausible_inputs(HfInstance *in, const char *function) {
    int vr;
    for (vr = 0; vr < HF_N_VARIABLES; vr++) {
        const HfVariable *var = &hf_variables[vr];
        double value;
        if (var->kind != KIND_INPUT || !var->has_plausible) continue;
        value = in->v.u[var->index];
        if (!(var->plausible_low <= value && value <= var->plausible_high)) {
            char text[HF_REPR_SIZE];
            hf_repr(value, text);
            hf_error(in, "%s: input %s = %s %s is not a plausible operating point (expected %g "
                         "to %g): %s", function, var->name, text, var->unit, var->plausible_low,
                     var->plausible_high, var->plausible_hint);
            return 0;
        }
    }
    return 1;
}

/* ------------------------------------------------------------------------- the instance */

static char *copy_text(const char *text) {
    size_t n = strlen(text) + 1;
    char *copy = (char *)malloc(n);
    if (copy) memcpy(copy, text, n);
    return copy;
}

HfInstance *hf_instantiate(const HfApi *api, const char *function, const char *name,
                           const char *token, int model_exchange, int logging_on, HfLog *log,
                           void *host) {
    HfInstance *in;
    char problem[512] = "";
    if (!name || !name[0])
        snprintf(problem, sizeof problem, "%s: the instance name is missing", function);
    else if (!token || strcmp(token, HF_TOKEN) != 0)
        snprintf(problem, sizeof problem, "%s: the %s does not match this FMU's model "
                 "description (" HF_TOKEN ")", function, api->token_name);
    else if (model_exchange && !HF_HAS_ODE)
        snprintf(problem, sizeof problem, "%s: " HF_IDENTIFIER " supports co-simulation only "
                 "(the model has no ODE form: its memory is a history or a lattice, not "
                 "states)", function);
    in = problem[0] ? NULL : (HfInstance *)calloc(1, sizeof *in);
    if (in) in->name = copy_text(name);
    if (!in || !in->name) {
        if (!problem[0]) snprintf(problem, sizeof problem, "%s: out of memory", function);
        if (log) log(host, name ? name : "", HF_ERROR, "logStatusError", problem);
        if (in) free(in);
        free(host);
        return NULL;
    }
    in->api = api;
    in->log = log;
    in->host = host;
    in->model_exchange = model_exchange;
    in->logging_on = logging_on;
    set_start_values(in);
    return in;
}

void hf_free(HfInstance *in) {
    if (!in) return;
    release_model(in);
    free(in->name);
    free(in->host);
    free(in);
}

HfStatus hf_set_debug_logging(HfInstance *in, const char *function, int logging_on, size_t n,
                              const char *const categories[]) {
    static const char *const known[] = {"logStatusWarning", "logStatusError", "logStatusFatal",
                                        "logAll"};
    size_t i, k;
    if (n > 0 && !categories) return hf_fail(in, "%s: the category array is NULL", function);
    for (i = 0; i < n; i++) {
        int found = 0;
        for (k = 0; k < sizeof known / sizeof known[0]; k++)
            if (categories[i] && strcmp(categories[i], known[k]) == 0) found = 1;
        if (!found)
            return hf_fail(in, "%s: unknown log category %s%s%s", function,
                           categories[i] ? "'" : "", categories[i] ? categories[i] : "NULL",
                           categories[i] ? "'" : "");
    }
    in->logging_on = logging_on;
    return HF_OK;
}

HfStatus hf_setup_experiment(HfInstance *in, const char *function, double start_time) {
    if (!isfinite(start_time))
        return hf_fail(in, "%s: start time %g s is not finite", function, start_time);
    in->v.time = start_time;
    return HF_OK;
}

HfStatus hf_enter_initialization_mode(HfInstance *in) {
    in->v.mode = MODE_INITIALIZATION;
    in->v.stale = 1;
    return HF_OK;
}

HfStatus hf_exit_initialization_mode(HfInstance *in, const char *function) {
    if (!check_plausible_inputs(in, function)) return HF_ERROR;
    if ((in->v.stale || !in->v.initialised) && !steady_state(in)) return HF_ERROR;
    in->v.mode = in->model_exchange ? MODE_EVENT : MODE_STEP;
    return call_status(in);
}

HfStatus hf_terminate(HfInstance *in) {
    in->v.mode = MODE_TERMINATED;
    return HF_OK;
}

HfStatus hf_reset(HfInstance *in) {
    release_model(in);
    set_start_values(in);
    in->status = HF_OK;
    return HF_OK;
}

/* -------------------------------------------------------------------------- the variables */

/* The value references, checked: 0 (an error logged) if any is not a variable of that type. */
static int check_vrs(HfInstance *in, const char *function, const unsigned int vr[], size_t n,
                     int integer) {
    size_t i;
    if (n > 0 && !vr) {
        hf_fail(in, "%s: the value reference array is NULL", function);
        return 0;
    }
    for (i = 0; i < n; i++)
        if (vr[i] >= HF_N_VARIABLES || hf_variables[vr[i]].integer != integer) {
            const char *type = integer ? in->api->integer_type : in->api->real_type;
            hf_fail(in, "%s: value reference %u is not %s %s variable of this FMU", function,
                    (unsigned)vr[i], strchr("AEIOU", type[0]) ? "an" : "a", type);
            return 0;
        }
    return 1;
}

/* Make the values of the requested kinds current; 0 (an error logged) if they cannot be. */
static int prepare_get(HfInstance *in, const unsigned int vr[], size_t n) {
    size_t i;
    int computed = 0;
    for (i = 0; i < n; i++) {
        Kind kind = hf_variables[vr[i]].kind;
        if (kind != KIND_STATUS && kind != KIND_PARAMETER && kind != KIND_INPUT
            && kind != KIND_TIME)
            computed = 1;
    }
    if (!computed) return 1;
    if (in->v.failed) { /* the last values, for diagnostics */
        if (!in->v.initialised || !in->model)
            hf_log(in, HF_ERROR, "logStatusError", "the instance failed before it had values");
        return in->v.initialised && in->model;
    }
    if (in->v.mode == MODE_INITIALIZATION && in->v.stale) return steady_state(in);
    if (!in->v.initialised || !has_model(in)) return 0;
    return update_outputs(in);
}

static double value_of(const HfInstance *in, unsigned int vr, const double *dx,
                       const double *z) {
    const HfVariable *var = &hf_variables[vr];
    switch (var->kind) {
    case KIND_DERIVATIVE: return dx[var->index];
    case KIND_EVENT_INDICATOR: return z[var->index];
    case KIND_TIME: return in->v.time;
    case KIND_STATUS: return in->v.failed ? HF_ERROR : in->status;
    case KIND_PARAMETER: return in->v.p[var->index];
    case KIND_INPUT: return in->v.u[var->index];
    case KIND_OUTPUT: return in->v.y[var->index];
    case KIND_STATE: return in->v.x[var->index];
    case KIND_SETPOINT: return in->v.s[var->index];
    }
    return 0.0;
}

static int asks_for(const unsigned int vr[], size_t n, Kind kind) {
    size_t i;
    for (i = 0; i < n; i++)
        if (hf_variables[vr[i]].kind == kind) return 1;
    return 0;
}

HfStatus hf_get_real(HfInstance *in, const char *function, const unsigned int vr[], size_t n,
                     double value[]) {
    double dx[AT_LEAST_ONE(HF_N_STATES)] = {0};
    double z[AT_LEAST_ONE(HF_N_EVENT_INDICATORS)] = {0};
    size_t i;
    if (!check_vrs(in, function, vr, n, 0)) return HF_ERROR;
    if (n > 0 && !value) return hf_fail(in, "%s: the value array is NULL", function);
    if (!prepare_get(in, vr, n)) return HF_ERROR;
    if (asks_for(vr, n, KIND_DERIVATIVE)) derivatives(in, dx);
    if (asks_for(vr, n, KIND_EVENT_INDICATOR)) event_indicators(in, z);
    for (i = 0; i < n; i++) value[i] = value_of(in, vr[i], dx, z);
    return in->v.failed ? HF_OK : call_status(in); /* gets after a failure: diagnostics */
}

HfStatus hf_get_integer(HfInstance *in, const char *function, const unsigned int vr[],
                        size_t n, int value[]) {
    size_t i;
    if (!check_vrs(in, function, vr, n, 1)) return HF_ERROR;
    if (n > 0 && !value) return hf_fail(in, "%s: the value array is NULL", function);
    if (!asks_for(vr, n, KIND_OUTPUT)) { /* fmu_status alone: no computation */
        for (i = 0; i < n; i++) value[i] = (int)value_of(in, vr[i], NULL, NULL);
        return HF_OK;
    }
    {
        int last = in->status;
        if (!prepare_get(in, vr, n)) return HF_ERROR;
        if (!in->v.failed) in->status = last > in->status ? last : in->status;
    }
    for (i = 0; i < n; i++) value[i] = (int)value_of(in, vr[i], NULL, NULL);
    return HF_OK;
}

HfStatus hf_set_real(HfInstance *in, const char *function, const unsigned int vr[], size_t n,
                     const double value[]) {
    size_t i;
    if (!check_vrs(in, function, vr, n, 0)) return HF_ERROR;
    if (n > 0 && !value) return hf_fail(in, "%s: the value array is NULL", function);
    for (i = 0; i < n; i++) {
        const HfVariable *var = &hf_variables[vr[i]];
        if (var->kind != KIND_PARAMETER && var->kind != KIND_INPUT)
            return hf_fail(in, "%s: %s %s cannot be set (it is computed by the FMU)", function,
                           var->kind == KIND_OUTPUT ? "output" : var->kind == KIND_STATE
                               ? "state" : var->kind == KIND_TIME ? "independent variable"
                               : "calculated variable", var->name);
        if (!isfinite(value[i]))
            return hf_fail(in, "%s: %s %s = %g is not finite", function,
                           var->kind == KIND_PARAMETER ? "parameter" : "input", var->name,
                           value[i]);
        if (var->kind == KIND_PARAMETER) {
            if (in->v.mode != MODE_INSTANTIATED && in->v.mode != MODE_INITIALIZATION)
                return hf_fail(in, "%s: parameter %s is fixed: it can be set only before "
                                   "%sExitInitializationMode (mode is '%s')", function,
                               var->name, in->api->prefix, MODE_NAMES[in->v.mode]);
            in->v.p[var->index] = value[i];
        } else {
            if (in->v.mode == MODE_TERMINATED)
                return hf_fail(in, "%s: input %s cannot be set after %sTerminate", function,
                               var->name, in->api->prefix);
            in->v.u[var->index] = value[i];
        }
        in->v.stale = 1;
        in->v.outputs_stale = 1;
    }
    return HF_OK;
}

HfStatus hf_set_integer(HfInstance *in, const char *function, const unsigned int vr[],
                        size_t n) {
    if (!check_vrs(in, function, vr, n, 1)) return HF_ERROR;
    if (n > 0)
        return hf_fail(in, "%s: %s cannot be set (it is computed by the FMU)", function,
                       hf_variables[vr[0]].name);
    return HF_OK;
}

HfStatus hf_no_variables(HfInstance *in, const char *function, size_t n) {
    if (n > 0) return hf_fail(in, "%s: this FMU has no variables of that type", function);
    return HF_OK;
}

/* -------------------------------------------------------------------------- the FMU state */

#define STATE_MAGIC "hydrofmu-state-1"

/* A state's memory of n doubles, or NULL (an error logged); n = 0 gives a NULL that is no
 * error (*ok stays 1). */
static double *new_memory(HfInstance *in, const char *function, size_t n, int *ok) {
    double *memory;
    *ok = 1;
    if (n == 0) return NULL;
    memory = n <= (size_t)-1 / sizeof(double) ? (double *)malloc(n * sizeof(double)) : NULL;
    if (!memory) {
        hf_fail(in, "%s: out of memory for %zu values", function, n);
        *ok = 0;
    }
    return memory;
}

/* Fill `saved` (allocated here if *state is NULL) with the values and the memory: everything
 * is allocated before anything of a state that is reused changes, so a failure leaves it as
 * it was (and a new one freed). */
static HfStatus keep_state(HfInstance *in, const char *function, void **state, const Values *v,
                           double *memory, size_t n) {
    SavedState *saved = (SavedState *)*state;
    if (!saved) {
        saved = (SavedState *)calloc(1, sizeof *saved);
        if (!saved) {
            free(memory);
            return hf_fail(in, "%s: out of memory", function);
        }
    }
    free(saved->memory);
    saved->v = *v;
    saved->memory = memory;
    saved->memory_size = n;
    *state = saved;
    return HF_OK;
}

HfStatus hf_get_state(HfInstance *in, const char *function, void **state) {
    size_t n;
    double *memory;
    int ok;
    if (!state) return hf_fail(in, "%s: the state pointer is NULL", function);
    n = in->model && in->v.initialised ? model_memory_size(in->model) : 0;
    memory = new_memory(in, function, n, &ok);
    if (!ok) return HF_ERROR;
    if (memory) model_memory_save(in->model, memory);
    return keep_state(in, function, state, &in->v, memory, n);
}

/* Restore values and rebuild the model from them (the model's memory from `memory`). An
 * instance whose model cannot be rebuilt (the state holds a parameter out of range, memory
 * the model refuses) is failed and uninitialised: it has no model, and nothing uses one
 * until fmi2Reset or a state that rebuilds. */
static HfStatus restore(HfInstance *in, const Values *v, const double *memory, size_t n) {
    in->v = *v;
    in->status = HF_OK;
    release_model(in);
    if (!in->v.initialised) return HF_OK;
    if (build_model(in) == 0) {
        model_restore_setpoints(in->model, in->v.s);
        if (model_memory_load(in->model, memory, n, in) == 0) {
            in->v.failed = v->failed;
            return HF_OK;
        }
    }
    release_model(in);
    in->v.initialised = 0;
    in->v.failed = 1;
    return HF_ERROR;
}

/* Whether saved values can be those of this FMU's instance: a mode it has and its interface
 * reaches, flags that are flags, finite time, parameters and inputs (and, unless the state
 * was saved failed, finite outputs, states and setpoints); an error naming the first that is
 * not. A state is checked whole before anything of it is used. */
static int check_saved_values(HfInstance *in, const char *function, const Values *v) {
    const char *problem = NULL;
    int i;
    if (!(v->mode >= MODE_INSTANTIATED && v->mode <= MODE_TERMINATED))
        problem = "its mode is none of this FMU's";
    else if ((v->mode == MODE_STEP && in->model_exchange)
             || ((v->mode == MODE_EVENT || v->mode == MODE_CONTINUOUS) && !in->model_exchange))
        problem = in->model_exchange ? "it was saved by a co-simulation instance"
                                     : "it was saved by a model-exchange instance";
    else if ((v->failed | v->initialised | v->stale | v->outputs_stale) & ~1)
        problem = "its flags are not 0 or 1";
    else if (v->reported_flag < 0 || !isfinite(v->time))
        problem = "its limit flag or its time is not one an instance has";
    else if ((v->mode == MODE_STEP || v->mode == MODE_EVENT || v->mode == MODE_CONTINUOUS)
             && !v->initialised && !v->failed)
        problem = "its mode is past initialisation, but it holds no initialised model";
    for (i = 0; !problem && i < HF_N_PARAMETERS; i++)
        if (!isfinite(v->p[i])) problem = "a parameter is not finite";
    for (i = 0; !problem && i < HF_N_INPUTS; i++)
        if (!isfinite(v->u[i])) problem = "an input is not finite";
    if (!problem && !v->failed) {
        double sum = 0.0;
        for (i = 0; i < HF_N_OUTPUTS; i++) sum += v->y[i];
        for (i = 0; i < HF_N_STATES; i++) sum += v->x[i];
        for (i = 0; i < HF_N_SETPOINTS; i++) sum += v->s[i];
        if (!isfinite(sum)) problem = "an output, state or setpoint is not finite";
    }
    if (problem) hf_fail(in, "%s: the FMU state is not one of this FMU's: %s", function, problem);
    return problem == NULL;
}

HfStatus hf_set_state(HfInstance *in, const char *function, const void *state) {
    const SavedState *saved = (const SavedState *)state;
    if (!saved) return hf_fail(in, "%s: the state is NULL", function);
    if (!check_saved_values(in, function, &saved->v)) return HF_ERROR;
    return restore(in, &saved->v, saved->memory, saved->memory_size);
}

void hf_free_state(void **state) {
    if (state && *state) {
        SavedState *saved = (SavedState *)*state;
        free(saved->memory);
        free(saved);
        *state = NULL;
    }
}

/* Serialised: the magic text, the token, the size of Values, the values, the memory size and
 * the memory, all in this machine's byte order. */
static size_t serialized_size(const SavedState *saved) {
    return sizeof STATE_MAGIC + sizeof HF_TOKEN + sizeof(uint64_t) + sizeof(Values)
           + sizeof(uint64_t) + saved->memory_size * sizeof(double);
}

HfStatus hf_serialized_state_size(HfInstance *in, const char *function, const void *state,
                                  size_t *size) {
    if (!state || !size) return hf_fail(in, "%s: NULL argument", function);
    *size = serialized_size((const SavedState *)state);
    return HF_OK;
}

HfStatus hf_serialize_state(HfInstance *in, const char *function, const void *state,
                            unsigned char bytes[], size_t size) {
    const SavedState *saved = (const SavedState *)state;
    uint64_t values_size = sizeof(Values), memory_size;
    unsigned char *at = bytes;
    if (!saved || !bytes) return hf_fail(in, "%s: NULL argument", function);
    if (size < serialized_size(saved))
        return hf_fail(in, "%s: %zu bytes given, %zu needed", function, size,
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
    return HF_OK;
}

HfStatus hf_deserialize_state(HfInstance *in, const char *function, const unsigned char bytes[],
                              size_t size, void **state) {
    const unsigned char *at = bytes;
    size_t header = sizeof STATE_MAGIC + sizeof HF_TOKEN + sizeof(uint64_t);
    uint64_t values_size, memory_size;
    Values values;
    double *memory;
    int ok;
    if (!bytes || !state) return hf_fail(in, "%s: NULL argument", function);
    if (size < sizeof STATE_MAGIC || memcmp(at, STATE_MAGIC, sizeof STATE_MAGIC) != 0)
        return hf_fail(in, "%s: the %zu bytes are not a serialised state of a hydrofmu FMU",
                       function, size);
    if (size < sizeof STATE_MAGIC + sizeof HF_TOKEN
        || memcmp(at + sizeof STATE_MAGIC, HF_TOKEN, sizeof HF_TOKEN) != 0)
        return hf_fail(in, "%s: the state was saved by another FMU (its %s is not " HF_TOKEN
                           ")", function, in->api->token_name);
    if (size < header + sizeof(Values) + sizeof(uint64_t))
        return hf_fail(in, "%s: %zu bytes do not match the state's size", function, size);
    memcpy(&values_size, at + sizeof STATE_MAGIC + sizeof HF_TOKEN, sizeof values_size);
    if (values_size != sizeof(Values))
        return hf_fail(in, "%s: the state was saved by a binary of another layout", function);
    at += header + sizeof(Values);
    memcpy(&memory_size, at, sizeof memory_size);
    at += sizeof memory_size;
    if (memory_size > (size - header - sizeof(Values) - sizeof(uint64_t)) / sizeof(double)
        || size != header + sizeof(Values) + sizeof(uint64_t) + memory_size * sizeof(double))
        return hf_fail(in, "%s: %zu bytes do not match the state's size", function, size);
    memcpy(&values, bytes + header, sizeof values);
    if (!check_saved_values(in, function, &values)) return HF_ERROR;
    if (memory_size && !values.initialised)
        return hf_fail(in, "%s: the state holds memory but no initialised model", function);
    memory = new_memory(in, function, (size_t)memory_size, &ok);
    if (!ok) return HF_ERROR;
    if (memory) memcpy(memory, at, (size_t)memory_size * sizeof(double));
    return keep_state(in, function, state, &values, memory, (size_t)memory_size);
}

/* ------------------------------------------------------------------------- co-simulation */

#define TIME_TOLERANCE 1e-9 /* relative, on the current communication point (t0 + n h) */

HfStatus hf_do_step(HfInstance *in, const char *function, double current_time, double step) {
    double x[AT_LEAST_ONE(HF_N_STATES)];
    if (!(step > 0.0) || !isfinite(step)) {
        char text[HF_REPR_SIZE];
        hf_repr(step, text);
        return hf_fail(in, "%s: communication step size %s s must be > 0", function, text);
    }
    if (!(fabs(current_time - in->v.time) <= TIME_TOLERANCE * fmax(1.0, fabs(in->v.time)))) {
        char now[HF_REPR_SIZE], end[HF_REPR_SIZE];
        hf_repr(current_time, now);
        hf_repr(in->v.time, end);
        return hf_fail(in, "%s: current time %s s does not match the end of the previous "
                           "step, %s s", function, now, end);
    }
    if (!has_model(in)) return HF_ERROR;
    memcpy(x, in->v.x, sizeof x);
    if (model_advance(in->model, x, in->v.u, step, in) != 0) return HF_ERROR;
    in->v.time = current_time + step;
    memcpy(in->v.x, x, sizeof x);
    in->v.outputs_stale = 1;
    if (!update_outputs(in)) return HF_ERROR;
    return call_status(in);
}

/* ------------------------------------------------------------------------ model exchange */

/* The model's ODE form; only models with one (HF_HAS_ODE) can be instantiated for Model
 * Exchange, so the others never reach these. */
static int project_state(HfInstance *in) {
#if HF_HAS_ODE
    return has_model(in) ? model_limit(in->model, in->v.x, in->v.u) : 0;
#else
    (void)in;
    return 0;
#endif
}

static int would_project(HfInstance *in) {
#if HF_HAS_ODE
    double x[AT_LEAST_ONE(HF_N_STATES)];
    memcpy(x, in->v.x, sizeof x);
    return has_model(in) ? model_limit(in->model, x, in->v.u) : 0;
#else
    (void)in;
    return 0;
#endif
}

static void derivatives(HfInstance *in, double *dx) {
#if HF_HAS_ODE
    if (in->model) model_derivatives(in->model, in->v.x, in->v.u, dx);
#else
    (void)in;
    (void)dx;
#endif
}

static void event_indicators(HfInstance *in, double *z) {
#if HF_HAS_ODE
    if (in->model) model_event_indicators(in->model, in->v.x, in->v.u, z);
#else
    (void)in;
    (void)z;
#endif
}

HfStatus hf_enter_event_mode(HfInstance *in) {
    in->v.mode = MODE_EVENT;
    return HF_OK;
}

HfStatus hf_update_discrete_states(HfInstance *in, int *changed) {
    *changed = project_state(in);
    in->v.outputs_stale = 1;
    if (!update_outputs(in)) return HF_ERROR;
    return call_status(in);
}

HfStatus hf_enter_continuous_time_mode(HfInstance *in) {
    in->v.mode = MODE_CONTINUOUS;
    return HF_OK;
}

HfStatus hf_completed_integrator_step(HfInstance *in, int *enter_event_mode) {
    if (!update_outputs(in)) return HF_ERROR; /* checks the state, reports limits */
    /* A state the projection would move (a flow solved as steady state below a small gate,
     * a gate past its limit) asks for an event, where the discrete update projects it. */
    *enter_event_mode = would_project(in);
    return call_status(in);
}

HfStatus hf_set_time(HfInstance *in, const char *function, double time) {
    if (!isfinite(time)) return hf_fail(in, "%s: time %g s is not finite", function, time);
    in->v.time = time;
    return HF_OK;
}

HfStatus hf_set_continuous_states(HfInstance *in, const char *function, const double x[],
                                  size_t n) {
    size_t i;
    if (n != HF_N_STATES || (n > 0 && !x))
        return hf_fail(in, "%s: %zu states given, the model has %d", function, n,
                       HF_N_STATES);
    for (i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return hf_fail(in, "%s: state %zu = %g is not finite", function, i, x[i]);
    for (i = 0; i < n; i++) in->v.x[i] = x[i];
    in->v.outputs_stale = 1;
    return HF_OK;
}

/* Before a vector is read: as many values asked for as the model has, and (where the vector
 * is computed from the model) the steady state current. */
static int ready_for_vectors(HfInstance *in, const char *function, size_t n, size_t expected,
                             const void *values, const char *what, int computed) {
    if (n != expected || (n > 0 && !values)) {
        hf_fail(in, "%s: %zu %s asked for, the model has %zu", function, n, what, expected);
        return 0;
    }
    if (!computed) return 1;
    if (in->v.failed) { /* allowed for diagnostics: the last state, if there is one */
        if (in->v.initialised && in->model) return 1;
        hf_log(in, HF_ERROR, "logStatusError", "the instance failed before it had values");
        return 0;
    }
    if (in->v.mode == MODE_INITIALIZATION && in->v.stale && !steady_state(in)) return 0;
    if (!in->v.initialised) { /* terminated before the initialisation completed */
        hf_fail(in, "%s: the model has no state: its initialisation did not complete",
                function);
        return 0;
    }
    return has_model(in);
}

HfStatus hf_get_state_vector(HfInstance *in, const char *function, double values[], size_t n,
                             HfStateVector what) {
    double dx[AT_LEAST_ONE(HF_N_STATES)] = {0};
    size_t i;
    if (!ready_for_vectors(in, function, n, HF_N_STATES, values, "states",
                           what != HF_NOMINALS))
        return HF_ERROR;
    if (what == HF_STATES) {
        for (i = 0; i < n; i++) values[i] = in->v.x[i];
    } else if (what == HF_NOMINALS) {
        for (i = 0; i < n; i++) values[i] = 1.0;
    } else {
        derivatives(in, dx);
        for (i = 0; i < n; i++) {
            if (!isfinite(dx[i]))
                return hf_fail(in, "%s: the derivative of %s is %g at t = %.9g s", function,
                               hf_state_names[i], dx[i], in->v.time);
            values[i] = dx[i];
        }
    }
    return HF_OK;
}

HfStatus hf_get_event_indicators(HfInstance *in, const char *function, double z[], size_t n) {
    double values[AT_LEAST_ONE(HF_N_EVENT_INDICATORS)] = {0};
    size_t i;
    if (!ready_for_vectors(in, function, n, HF_N_EVENT_INDICATORS, z, "indicators", 1))
        return HF_ERROR;
    event_indicators(in, values);
    for (i = 0; i < n; i++) z[i] = values[i];
    return HF_OK;
}
