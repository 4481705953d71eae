/*
 * Nonlinear turbine with an elastic penstock: travelling waves (the paper's Fig. 4, sec. 2.3,
 * eqs. 9-13); the C mirror of hydrofmu/models/conduits/travelling_wave.py (TravellingWaveTurbine),
 * whose docstring has the equations. With Zo = Tw / Te (eq. 10) and the friction lumped at
 * the turbine:
 *
 *   h_wave(t) = K(t) - Zo q(t)      K(t) from the head and flow 2 Te and Te before (waves.h)
 *   h(t) = h_wave(t) - f_p q(t)^2   q(t) = G sqrt(h(t)), in closed form (hf_turbine_flow)
 *   Pm = At h (q - q_nl) - D G dw
 *
 * Co-simulation only: the memory beyond the states (the gate of the last step and the
 * penstock's history) is saved with the FMU state.
 */
#include <math.h>

#include "base.h"
#include "config.h"
#include "limits.h"
#include "waves.h"

struct ModelData {
    HfParameters p;
    double zo, max_step;
    HfWaveLine line;  /* the penstock's history */
    double last_gate; /* the gate of the last step */
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    (void)instance;
    m->zo = p->Tw / p->Te;
    m->max_step = p->Te / 10.0; /* history resolution: ten samples per travel time */
    return 0;
}

void model_release(ModelData *m) { hf_wave_release(&m->line); }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double gate = u[U_gate];
    double g = hf_max(gate, HF_GATE_CLOSED);
    double q0 = g / sqrt(1.0 + m->p.f_p * g * g);
    hf_wave_line(&m->line, m->p.Te, m->zo);
    /* frictionless line at rest: head 1 along it */
    if (hf_wave_fill_steady(&m->line, 1.0, 1.0, q0, instance) != 0) return -1;
    x[X_q_turbine] = q0;
    x[X_h_wave] = 1.0;
    m->last_gate = gate;
    return 0;
}

/* _solve: the turbine flow and the head before friction at time t. */
static void solve(const ModelData *m, double t, double gate, double *q, double *h_wave) {
    double known = hf_wave_downstream_known(&m->line, t);
    *q = hf_turbine_flow(known, m->zo, m->p.f_p, hf_max(gate, HF_GATE_CLOSED));
    *h_wave = known - m->zo * *q;
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double q = x[X_q_turbine], h_wave = x[X_h_wave];
    double gate = u[U_gate];
    double t = hf_wave_now(&m->line);
    HfCount n, k;
    if (gate != m->last_gate) { /* the gate jumped at t: record the right limit, a sharp front */
        solve(m, t, gate, &q, &h_wave);
        if (hf_wave_record(&m->line, t, 1.0, h_wave, q, instance) != 0) return -1;
    }
    if (hf_sub_steps(instance, h, m->max_step, &n) != 0) return -1;
    for (k = 1; k <= n; k++) {
        double tk = t + h * (double)k / (double)n;
        solve(m, tk, gate, &q, &h_wave);
        if (hf_wave_record(&m->line, tk, 1.0, h_wave, q, instance) != 0) return -1;
    }
    x[X_q_turbine] = q;
    x[X_h_wave] = h_wave;
    m->last_gate = gate;
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    const HfParameters *p = &m->p;
    double q = x[X_q_turbine], h_wave = x[X_h_wave];
    double gate = u[U_gate], speed = u[U_speed];
    double head = h_wave - p->f_p * q * q;
    y[Y_mech_power] = p->At * head * (q - p->q_nl) - p->D * gate * (speed - 1.0);
    y[Y_flow] = q;
    y[Y_head] = head;
    y[Y_limit_flag] = hf_limit_flag(head, gate);
}

/* state_to_list past the states: the last gate, then the history (WaveLine.to_list). */
size_t model_memory_size(const ModelData *m) { return hf_gate_and_line_size(&m->line); }

void model_memory_save(const ModelData *m, double *buffer) {
    hf_gate_and_line_save(m->last_gate, &m->line, buffer);
}

int model_memory_load(ModelData *m, const double *buffer, size_t n, HfInstance *instance) {
    return hf_gate_and_line_load(&m->last_gate, &m->line, m->p.Te, m->zo, buffer, n, instance);
}

#include "model_defaults.h"
