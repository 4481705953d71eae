/*
 * The native stepping engine of hydrofmu's co-simulation master (hydrofmu/master/engine.py).
 *
 * It runs the loop of CoSimulation._step_all (hydrofmu/master/cosim.py) in C, calling the FMUs'
 * FMI 2.0 functions through the function pointers of the binaries fmpy has loaded, in the same
 * order and with the same arguments as the fmpy engine, so the results are the same to the bit:
 * at each communication point t = t0 + n h
 *
 *   1. the scheduled events due (time <= t + tolerance), each one fmi2SetReal of one input;
 *   2. the input signals, one fmi2SetReal each, their values computed beforehand in Python;
 *   3. the exchange: for each target component, one fmi2SetReal of all its connected inputs;
 *   4. fmi2DoStep of every component from t over h;
 *   5. fmi2GetReal (and fmi2GetInteger, for a limit_flag) of every component's outputs;
 *   6. the row of t + h recorded into the caller's buffer, its time column last, so a row whose
 *      time is written is whole.
 *
 * A call that returns more than fmi2Warning stops the loop: the failure says which step, which
 * component, which call and which event or signal, and Python writes the same message as the
 * fmpy engine. hf_engine_run runs the steps [first, last) and returns, so that Python can keep
 * the progress and a Ctrl-C between two calls.
 *
 * hf_engine_step is CoSimulation.step in C, for a plant stepped by another master (the grid
 * coupling, any Python master): one communication step from a given t over a given h of each
 * of several independent systems, one after the other, each with its inputs set first (one
 * fmi2SetReal each, in order), then steps 3 to 5 above; nothing is recorded (the outputs are
 * in each component's buffer, which Python reads).
 *
 * HF_ENGINE_SOURCE, the hash of this file and shortest.c (compiled into the same library), is
 * compiled in (by setup.py at install, or by hydrofmu/master/library.py on first use): a library
 * built from another version of them is never loaded.
 */
#include <stddef.h>

#include "fmi2Functions.h"

#ifndef HF_ENGINE_SOURCE
#error "HF_ENGINE_SOURCE (the hash of the sources, as hydrofmu/master/library.py computes it) must be defined"
#endif

typedef struct {
    fmi2Component component;
    fmi2DoStepTYPE *do_step;
    fmi2GetRealTYPE *get_real;
    fmi2GetIntegerTYPE *get_integer;
    fmi2SetRealTYPE *set_real;
    const fmi2ValueReference *real_outputs;
    size_t n_real;
    const fmi2ValueReference *integer_outputs;
    size_t n_integer;
    int *integer_values;   /* scratch for fmi2GetInteger */
    double *outputs;       /* n_real + n_integer: the Real outputs, then the Integer ones */
} HfComponent;

typedef struct {
    size_t target;
    const fmi2ValueReference *inputs;
    size_t n;
    const size_t *source;      /* per input: the component it comes from */
    const size_t *index;       /* per input: the output's index in that component's outputs */
    double *values;            /* scratch */
} HfTransfer;

typedef struct {
    double time;
    size_t component;
    fmi2ValueReference input;
    double value;
} HfEvent;

typedef struct {
    HfComponent *components;
    size_t n_components;
    HfTransfer *transfers;
    size_t n_transfers;
    const HfEvent *events;     /* sorted by time */
    size_t n_events;
    size_t next_event;         /* kept between calls */
    size_t n_signals;
    const size_t *signal_component;
    const fmi2ValueReference *signal_input;
    const double *signal_values;   /* n_steps x n_signals, row n at t0 + n h */
    double start_time;
    double step;
    double tolerance;
    double *data;              /* (n_steps + 1) x n_columns; column 0 the time */
    size_t n_columns;
} HfSystem;

/* The inputs that another master sets before a step (CoSimulation.step's mapping). */
typedef struct {
    size_t n;
    const size_t *component;
    const fmi2ValueReference *input;
    const double *values;
} HfInputs;

enum { HF_CALL_EVENT = 1, HF_CALL_SIGNAL, HF_CALL_TRANSFER, HF_CALL_DO_STEP, HF_CALL_GET_REAL,
       HF_CALL_GET_INTEGER, HF_CALL_INPUT };

typedef struct {
    long step;                 /* the step n that failed (hf_engine_step: the system's index) */
    size_t component;
    int call;                  /* HF_CALL_... */
    size_t item;               /* the event's, the signal's or the input's index */
    int status;
} HfFailure;

static int failed(HfFailure *failure, long n, size_t component, int call, size_t item,
                  fmi2Status status) {
    failure->step = n;
    failure->component = component;
    failure->call = call;
    failure->item = item;
    failure->status = (int)status;
    return 1;
}

static fmi2Status read_outputs(HfComponent *c, int *call) {
    fmi2Status status;
    size_t i;
    *call = HF_CALL_GET_REAL;
    status = c->get_real(c->component, c->real_outputs, c->n_real, c->outputs);
    if (status > fmi2Warning || c->n_integer == 0) return status;
    *call = HF_CALL_GET_INTEGER;
    status = c->get_integer(c->component, c->integer_outputs, c->n_integer, c->integer_values);
    if (status > fmi2Warning) return status;
    for (i = 0; i < c->n_integer; i++) c->outputs[c->n_real + i] = c->integer_values[i];
    return status;
}

/* The hash of the sources this library was compiled from. */
const char *hf_engine_source(void) { return HF_ENGINE_SOURCE; }

/* Steps 3 to 5 of the communication step n from t over h: the exchange, fmi2DoStep of every
 * component, its outputs read. */
static int exchange_and_step(HfSystem *s, long n, double t, double h, HfFailure *failure) {
    size_t i, k;
    fmi2Status status;
    for (k = 0; k < s->n_transfers; k++) {
        HfTransfer *transfer = &s->transfers[k];
        HfComponent *target = &s->components[transfer->target];
        for (i = 0; i < transfer->n; i++)
            transfer->values[i] = s->components[transfer->source[i]].outputs[transfer->index[i]];
        status = target->set_real(target->component, transfer->inputs, transfer->n,
                                  transfer->values);
        if (status > fmi2Warning)
            return failed(failure, n, transfer->target, HF_CALL_TRANSFER, k, status);
    }
    for (i = 0; i < s->n_components; i++) {
        HfComponent *c = &s->components[i];
        status = c->do_step(c->component, t, h, fmi2True);
        if (status > fmi2Warning) return failed(failure, n, i, HF_CALL_DO_STEP, 0, status);
    }
    for (i = 0; i < s->n_components; i++) {
        int call;
        status = read_outputs(&s->components[i], &call);
        if (status > fmi2Warning) return failed(failure, n, i, call, 0, status);
    }
    return 0;
}

/* Steps first .. last - 1; 0 when done, 1 at a failure (described in *failure). */
int hf_engine_run(HfSystem *s, long first, long last, HfFailure *failure) {
    long n;
    size_t i, k;
    fmi2Status status;
    for (n = first; n < last; n++) {
        double t = s->start_time + n * s->step;
        double *row;
        size_t column;
        while (s->next_event < s->n_events && s->events[s->next_event].time <= t + s->tolerance) {
            const HfEvent *event = &s->events[s->next_event];
            HfComponent *c = &s->components[event->component];
            status = c->set_real(c->component, &event->input, 1, &event->value);
            if (status > fmi2Warning)
                return failed(failure, n, event->component, HF_CALL_EVENT, s->next_event, status);
            s->next_event++;
        }
        for (k = 0; k < s->n_signals; k++) {
            HfComponent *c = &s->components[s->signal_component[k]];
            status = c->set_real(c->component, &s->signal_input[k], 1,
                                 &s->signal_values[(size_t)n * s->n_signals + k]);
            if (status > fmi2Warning)
                return failed(failure, n, s->signal_component[k], HF_CALL_SIGNAL, k, status);
        }
        if (exchange_and_step(s, n, t, s->step, failure)) return 1;
        row = s->data + (size_t)(n + 1) * s->n_columns;
        column = 1;
        for (i = 0; i < s->n_components; i++) {
            HfComponent *c = &s->components[i];
            for (k = 0; k < c->n_real + c->n_integer; k++) row[column++] = c->outputs[k];
        }
        row[0] = s->start_time + (n + 1) * s->step;
    }
    return 0;
}

/* One communication step from t over h of each of the n_systems systems, in order, each with
 * its inputs set first; 0 when all are done, 1 at the first failure (failure->step is the
 * index of the system that failed; the systems after it are not stepped). */
int hf_engine_step(HfSystem *const *systems, const HfInputs *inputs, size_t n_systems,
                   double t, double h, HfFailure *failure) {
    size_t k, i;
    for (k = 0; k < n_systems; k++) {
        HfSystem *s = systems[k];
        const HfInputs *in = &inputs[k];
        for (i = 0; i < in->n; i++) {
            HfComponent *c = &s->components[in->component[i]];
            fmi2Status status = c->set_real(c->component, &in->input[i], 1, &in->values[i]);
            if (status > fmi2Warning)
                return failed(failure, (long)k, in->component[i], HF_CALL_INPUT, i, status);
        }
        if (exchange_and_step(s, (long)k, t, h, failure)) return 1;
    }
    return 0;
}
