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
    double Rp, droop_on_power, KP, KI, KD, Td, Tp, Ta, Tg, MXGTOR, MXGTCR, GMAX, GMIN, gate_0;
    double max_step;
    double droop_ref; /* setpoint */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    char text[HF_REPR_SIZE];
    m->Rp = p[P_Rp];
    m->droop_on_power = p[P_droop_on_power];
    m->KP = p[P_KP];
    m->KI = p[P_KI];
    m->KD = p[P_KD];
    m->Td = p[P_Td];
    m->Tp = p[P_Tp];
    m->Ta = p[P_Ta];
    m->Tg = p[P_Tg];
    m->MXGTOR = p[P_MXGTOR];
    m->MXGTCR = p[P_MXGTCR];
    m->GMAX = p[P_GMAX];
    m->GMIN = p[P_GMIN];
    m->gate_0 = p[P_gate_0];
    m->max_step = 0.5 * hf_min(hf_min(hf_min(m->Tp, m->Ta), m->Td), m->Tg);
    if (hf_check_gate_limits(instance, m->GMIN, m->GMAX, m->gate_0, "gate_0") != 0) return -1;
    if (m->droop_on_power != 0.0 && m->droop_on_power != 1.0) {
        hf_repr(m->droop_on_power, text);
        return hf_error(instance, "%s: droop_on_power = %s must be 0 or 1", HF_LABEL, text);
    }
    return 0;
}

void model_release(ModelData *m) { (void)m; }

/* The droop feedback: the electrical power, or the gate. */
static double feedback(const ModelData *m, double gate, double elec_power) {
    return m->droop_on_power != 0.0 ? elec_power : gate;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double offset = m->Rp > 0.0 ? (u[U_speed_ref] - u[U_speed]) / m->Rp : 0.0;
    double g = m->gate_0;
    (void)instance;
    m->droop_ref = feedback(m, m->gate_0, u[U_elec_power]) - offset - u[U_load_ref_change];
    x[X_integral] = g;
    x[X_derivative_filter] = 0.0;
    x[X_pilot] = g;
    x[X_servo] = g;
    x[X_gate_position] = g;
    return 0;
}

void model_setpoints(const ModelData *m, double *s) { s[S_droop_ref] = m->droop_ref; }

void model_restore_setpoints(ModelData *m, const double *s) { m->droop_ref = s[S_droop_ref]; }

HF_NO_MEMORY

/* The speed error with the droop. */
static double error_of(const ModelData *m, double gate, const double *u) {
    return (u[U_speed_ref] - u[U_speed])
           - m->Rp * (feedback(m, gate, u[U_elec_power]) - m->droop_ref - u[U_load_ref_change]);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double integral = x[X_integral], filtered = x[X_derivative_filter], pilot = x[X_pilot];
    double servo = x[X_servo], gate = x[X_gate_position];
    double e = error_of(m, gate, u);
    double command = m->KP * e + integral + m->KD * (e - filtered) / m->Td;
    double rate = (servo - gate) / m->Tg;
    int wind;
    rate = rate > m->MXGTOR ? m->MXGTOR : rate < m->MXGTCR ? m->MXGTCR : rate;
    if ((gate >= m->GMAX && rate > 0.0) || (gate <= m->GMIN && rate < 0.0)) rate = 0.0;
    wind = (gate >= m->GMAX && e > 0.0) || (gate <= m->GMIN && e < 0.0);
    dx[X_integral] = wind ? 0.0 : m->KI * e;
    dx[X_derivative_filter] = (e - filtered) / m->Td;
    dx[X_pilot] = (command - pilot) / m->Tp;
    dx[X_servo] = (pilot - servo) / m->Ta;
    dx[X_gate_position] = rate;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double gate = x[X_gate_position];
    double held = hf_min(hf_max(gate, m->GMIN), m->GMAX);
    (void)u;
    x[X_gate_position] = held;
    return held != gate;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double gate = x[X_gate_position];
    double rate = (x[X_servo] - gate) / m->Tg;
    z[0] = rate - m->MXGTOR;
    z[1] = rate - m->MXGTCR;
    z[2] = rate;
    z[3] = gate - m->GMAX;
    z[4] = gate - m->GMIN;
    z[5] = error_of(m, gate, u);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    (void)u;
    y[Y_gate] = x[X_gate_position];
    y[Y_limit_flag] = hf_demand_flag(x[X_gate_position], x[X_servo] - x[X_gate_position],
                                     m->GMIN, m->GMAX);
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    return hf_rk4_advance(m, model_derivatives, model_limit, HF_N_STATES, x, u, h,
                          m->max_step, instance);
}
