/*
 * PI/PID governor with pilot and servo dynamics (the paper's Fig. 15, sec. 3.2); the C mirror
 * of hydrofmu/models/governors/pid.py (PIDGovernor):
 *
 *   error   e = (speed_ref - speed) - Rp (F - F_ref - load_ref_change),  F = G or Pe
 *   PID     c = KP e + I + KD (e - d) / Td,  dI/dt = KI e,  Td dd/dt = e - d
 *   pilot   Tp dp/dt = c - p
 *   servo   Ta da/dt = p - a
 *   gate    dG/dt = clip((a - G) / Tg, MXGTCR, MXGTOR), zero while on GMIN/GMAX pushing out
 *
 * The integrator stops while the gate sits on a limit and the error pushes it further (no
 * wind-up). Co-simulation: RK4 sub-steps, the gate projected onto [GMIN, GMAX] after each.
 * Model Exchange: the same derivatives; event indicators at every switch in them (the rate
 * limits, the sign of the rate, the gate limits, the sign of the error), and the same
 * projection at each event.
 */
#include "base.h"
#include "config.h"
#include "governor.h"
#include "limits.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;
    double max_step;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    m->max_step = 0.5 * hf_min(hf_min(hf_min(p->Tp, p->Ta), p->Td), p->Tg);
    return hf_check_gate_limits(instance, p->GMIN, p->GMAX, p->gate_0, "gate_0");
}

/* The droop feedback: the electrical power, or the gate. */
static double feedback(const ModelData *m, double gate, double elec_power) {
    return m->p.droop_on_power != 0.0 ? elec_power : gate;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double offset = p->Rp > 0.0 ? (u[U_speed_ref] - u[U_speed]) / p->Rp : 0.0;
    double g = p->gate_0;
    (void)instance;
    m->s.droop_ref = feedback(m, p->gate_0, u[U_elec_power]) - offset - u[U_load_ref_change];
    x[X_integral] = g;
    x[X_derivative_filter] = 0.0;
    x[X_pilot] = g;
    x[X_servo] = g;
    x[X_gate_position] = g;
    return 0;
}

/* The speed error with the droop. */
static double error_of(const ModelData *m, double gate, const double *u) {
    return (u[U_speed_ref] - u[U_speed])
           - m->p.Rp * (feedback(m, gate, u[U_elec_power]) - m->s.droop_ref - u[U_load_ref_change]);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double integral = x[X_integral], filtered = x[X_derivative_filter], pilot = x[X_pilot];
    double servo = x[X_servo], gate = x[X_gate_position];
    double e = error_of(m, gate, u);
    double command = p->KP * e + integral + p->KD * (e - filtered) / p->Td;
    double rate = (servo - gate) / p->Tg;
    int wind;
    rate = rate > p->MXGTOR ? p->MXGTOR : rate < p->MXGTCR ? p->MXGTCR : rate;
    if ((gate >= p->GMAX && rate > 0.0) || (gate <= p->GMIN && rate < 0.0)) rate = 0.0;
    wind = (gate >= p->GMAX && e > 0.0) || (gate <= p->GMIN && e < 0.0);
    dx[X_integral] = wind ? 0.0 : p->KI * e;
    dx[X_derivative_filter] = (e - filtered) / p->Td;
    dx[X_pilot] = (command - pilot) / p->Tp;
    dx[X_servo] = (pilot - servo) / p->Ta;
    dx[X_gate_position] = rate;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double gate = x[X_gate_position];
    double held = hf_min(hf_max(gate, m->p.GMIN), m->p.GMAX);
    (void)u;
    x[X_gate_position] = held;
    return held != gate;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    const HfParameters *p = &m->p;
    double gate = x[X_gate_position];
    double rate = (x[X_servo] - gate) / p->Tg;
    z[0] = rate - p->MXGTOR;
    z[1] = rate - p->MXGTCR;
    z[2] = hf_reversal_on_limit(rate, gate, p->GMIN, p->GMAX);
    z[3] = gate - p->GMAX;
    z[4] = gate - p->GMIN;
    z[5] = hf_reversal_on_limit(error_of(m, gate, u), gate, p->GMIN, p->GMAX);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    (void)u;
    y[Y_gate] = x[X_gate_position];
    y[Y_limit_flag] = hf_demand_flag(x[X_gate_position], x[X_servo] - x[X_gate_position],
                                     m->p.GMIN, m->p.GMAX);
}

double model_step_bound(const ModelData *m, const double *x, const double *u) {
    (void)x;
    (void)u;
    return m->max_step;
}

#include "model_defaults.h"
