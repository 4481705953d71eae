/*
 * Surge tank with an elastic penstock (the paper's Fig. 6, sec. 2.5); the C mirror of
 * hydrofmu/models/conduits/surge_tank_elastic.py (SurgeTankElasticTurbine), whose docstring has the
 * equations. Fig. 5's tunnel and tank, inelastic, and a penstock carrying travelling waves
 * (Fig. 4, waves.h) whose upstream head is the junction head h_j:
 *
 *   turbine    h_wave = K_d - Zo q,  h = h_wave - f_p q^2,  q = G sqrt(h)     (closed form)
 *   penstock   inflow Q_u = K_u + h_j / Zo
 *   junction   q_s = q_t - Q_u,  h_j = h_s + f_o q_s |q_s|                    (closed form)
 *   tunnel     Tw_t dq_t/dt = 1 - h_j - f_t q_t |q_t|
 *   tank       Cs dh_s/dt = q_s
 *
 * Tunnel and tank by RK4 in sub-steps of at most Te/10, each stage solving the junction
 * against the penstock's history. Co-simulation only: the memory beyond the states (the gate
 * of the last step and the penstock's history) is saved with the FMU state.
 */
#include <math.h>

#include "base.h"
#include "config.h"
#include "limits.h"
#include "surge_tank.h"
#include "waves.h"

struct ModelData {
    HfParameters p;
    double zo, max_step;
    HfWaveLine line;  /* the penstock's history */
    double last_gate; /* the gate of the last step */
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    m->zo = p->Tw_p / p->Te_p;
    m->max_step = p->Te_p / 10.0;
    return hf_check_tank_limits(instance, p->tank_bottom, p->tank_top);
}

void model_release(ModelData *m) { hf_wave_release(&m->line); }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double g = hf_max(u[U_gate], HF_GATE_CLOSED);
    double q0 = 1.0 / sqrt(1.0 / (g * g) + p->f_t + p->f_p);
    double h_s = 1.0 - p->f_t * q0 * q0;
    hf_wave_line(&m->line, p->Te_p, m->zo);
    /* frictionless line at rest: the junction head along it */
    if (hf_wave_fill_steady(&m->line, h_s, h_s, q0, instance) != 0) return -1;
    x[X_q_tunnel] = q0;
    x[X_h_surge] = h_s;
    x[X_q_turbine] = q0;
    x[X_h_wave] = h_s;
    x[X_q_tank] = 0.0;
    m->last_gate = u[U_gate];
    return 0;
}

/* _junction: the tank inflow q_s and the junction head h_j at time t. */
static void junction(const ModelData *m, double t, double q_t, double h_s, double *q_s,
                     double *h_j) {
    double drive = q_t - hf_wave_upstream_known(&m->line, t) - h_s / m->zo;
    *q_s = hf_orifice_flow(drive, m->p.f_o / m->zo);
    *h_j = h_s + m->p.f_o * *q_s * fabs(*q_s);
}

/* _tunnel_tank: the derivatives of the tunnel flow and the tank level at time t. */
static void tunnel_tank(const ModelData *m, double t, double q_t, double h_s, double *dq_t,
                        double *dh_s) {
    double q_s, h_j;
    junction(m, t, q_t, h_s, &q_s, &h_j);
    *dq_t = (1.0 - h_j - m->p.f_t * q_t * fabs(q_t)) / m->p.Tw_t;
    *dh_s = q_s / m->p.Cs;
}

/* _turbine: the turbine flow and the head before friction at time t. */
static void turbine(const ModelData *m, double t, double gate, double *q, double *h_wave) {
    double known = hf_wave_downstream_known(&m->line, t);
    *q = hf_turbine_flow(known, m->zo, m->p.f_p, hf_max(gate, HF_GATE_CLOSED));
    *h_wave = known - m->zo * *q;
}

/* Te/10, or half the time constant of the tunnel's mode if it is faster (Python's
 * _step_bound): losses, the penstock's surge impedance and the mass oscillation with the tank. */
static double step_bound(const ModelData *m, double q_t, double q_s) {
    const HfParameters *p = &m->p;
    double rate = hf_max((2.0 * p->f_t * fabs(q_t) + 2.0 * p->f_o * fabs(q_s) + m->zo) / p->Tw_t,
                         1.0 / sqrt(p->Tw_t * p->Cs));
    return hf_min(m->max_step, 0.5 / rate);
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double q_t = x[X_q_tunnel], h_s = x[X_h_surge], q = x[X_q_turbine], h_wave = x[X_h_wave];
    double q_s = x[X_q_tank];
    double gate = u[U_gate];
    double t = hf_wave_now(&m->line), dt;
    HfCount n, k;
    if (gate != m->last_gate) { /* sharp front: the right limit at the jump */
        turbine(m, t, gate, &q, &h_wave);
        if (hf_wave_record(&m->line, t, m->line.samples[m->line.n - 1].head_up, h_wave, q,
                           instance) != 0)
            return -1;
    }
    if (hf_sub_steps(instance, h, step_bound(m, q_t, q_s), &n) != 0) return -1;
    dt = h / (double)n;
    for (k = 0; k < n; k++) {
        double t0 = t + (double)k * dt, t1, h_j;
        double k1[2], k2[2], k3[2], k4[2];
        tunnel_tank(m, t0, q_t, h_s, &k1[0], &k1[1]);
        tunnel_tank(m, t0 + 0.5 * dt, q_t + 0.5 * dt * k1[0], h_s + 0.5 * dt * k1[1], &k2[0],
                    &k2[1]);
        tunnel_tank(m, t0 + 0.5 * dt, q_t + 0.5 * dt * k2[0], h_s + 0.5 * dt * k2[1], &k3[0],
                    &k3[1]);
        tunnel_tank(m, t0 + dt, q_t + dt * k3[0], h_s + dt * k3[1], &k4[0], &k4[1]);
        q_t += dt / 6.0 * (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0]);
        h_s += dt / 6.0 * (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1]);
        t1 = t + (double)(k + 1) * dt;
        turbine(m, t1, gate, &q, &h_wave);
        junction(m, t1, q_t, h_s, &q_s, &h_j);
        if (hf_wave_record(&m->line, t1, h_j, h_wave, q, instance) != 0) return -1;
    }
    x[X_q_tunnel] = q_t;
    x[X_h_surge] = h_s;
    x[X_q_turbine] = q;
    x[X_h_wave] = h_wave;
    x[X_q_tank] = q_s;
    m->last_gate = gate;
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    const HfParameters *p = &m->p;
    double q_t = x[X_q_tunnel], h_s = x[X_h_surge], q = x[X_q_turbine], h_wave = x[X_h_wave];
    double gate = u[U_gate], speed = u[U_speed];
    double head = h_wave - p->f_p * q * q;
    y[Y_mech_power] = p->At * head * (q - p->q_nl) - p->D * gate * (speed - 1.0);
    y[Y_flow] = q;
    y[Y_head] = head;
    y[Y_tank_level] = h_s;
    y[Y_tunnel_flow] = q_t;
    y[Y_tank_inflow] = x[X_q_tank];
    y[Y_limit_flag] = hf_limit_flag_tank(h_s, head, p->tank_bottom, p->tank_top, gate);
}

/* state_to_list past the states: the last gate, then the history (WaveLine.to_list). */
size_t model_memory_size(const ModelData *m) { return hf_gate_and_line_size(&m->line); }

void model_memory_save(const ModelData *m, double *buffer) {
    hf_gate_and_line_save(m->last_gate, &m->line, buffer);
}

int model_memory_load(ModelData *m, const double *buffer, size_t n, HfInstance *instance) {
    return hf_gate_and_line_load(&m->last_gate, &m->line, m->p.Te_p, m->zo, buffer, n, instance);
}

#include "model_defaults.h"
