/*
 * G2WSCC, the WECC "G2" double-derivative hydro governor and turbine (PSLF's g2wscc, CGMES
 * GovHydroDD, PSS/E WSHYDD), with PSLF's parameters (Trate, Pmax, Pmin, R, Td, Tf, Tp, Velopen,
 * Velclose, K1, K2, Ki, Kg, Tturb, Aturb, Bturb, Tt, db1, Eps, db2, Gv1..Pgv6) and Pm_0, MBASE,
 * fnom; the C mirror of hydrofmu/models/utility/g2wscc.py (G2wscc):
 *
 *   speed      Td dx_d/dt = DB(w - 1) - x_d, x = x_d (x = DB(w - 1) when Td = 0)
 *   derivative Tf dy_1/dt = x - y_1, Tf dy_2/dt = y_1 - y_2,
 *              c = x + K1/Tf (x - y_1) + K2/Tf^2 (x - 2 y_1 + y_2)
 *   feedback   F = CV (Tt = 0) or Tt dx_t/dt = Pe/k - x_t, F = x_t   (k = Trate/MBASE)
 *   governor   e = Pref + dL - c - R F,  dCV/dt = Ki e
 *
 * then wecc_servo.h's gate servo, backlash, curve and turbine. Co-simulation: the default RK4
 * (Model.advance) in sub-steps no longer than half the shortest time constant, the projection
 * after each. Model Exchange: the derivatives, event indicators at every switch in them, and
 * the projection at each event.
 */
#include <stdio.h>

#include "base.h"
#include "config.h"
#include "limits.h"
#include "pslf.h"
#include "wecc_servo.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;
    HfWeccServo w;
    double c1, c2;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double times[4];
    if (hf_wecc_check_servo(instance, p, &m->w)) return -1;
    if (hf_wecc_initial_gate(instance, p, &m->w)) return -1;
    m->c1 = p->K1 / p->Tf;
    m->c2 = p->K2 / (p->Tf * p->Tf);
    times[0] = p->Td;
    times[1] = p->Tf;
    times[2] = p->Tt;
    times[3] = p->Tt == 0.0 && p->R > 0.0 ? 1.0 / (p->Ki * p->R) : 0.0;
    hf_wecc_set_max_step(&m->w, p, times, 4);
    return 0;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double gate = m->w.gate_0;
    double speed_signal = hf_dead_band(u[U_speed], m->w.band);
    double power_filter = p->Tt > 0.0 ? u[U_elec_power] / m->w.power_base : 0.0;
    double feedback = p->Tt > 0.0 ? power_filter : gate;
    (void)instance;
    m->s.Pref = (speed_signal + p->R * feedback) - u[U_load_ref_change];
    x[X_power_filter] = power_filter;
    x[X_speed_filter] = speed_signal;
    x[X_derivative_1] = speed_signal;
    x[X_derivative_2] = speed_signal;
    x[X_governor_output] = gate;
    hf_wecc_initial_state(&m->w, x);
    return 0;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double speed_signal = hf_dead_band(u[U_speed], m->w.band);
    double filtered = p->Td > 0.0 ? x[X_speed_filter] : speed_signal;
    double signal = filtered + m->c1 * (filtered - x[X_derivative_1])
                    + m->c2 * (filtered - 2.0 * x[X_derivative_1] + x[X_derivative_2]);
    double feedback = p->Tt > 0.0 ? x[X_power_filter] : x[X_governor_output];
    double error = m->s.Pref + u[U_load_ref_change] - signal - p->R * feedback;
    dx[X_power_filter] = p->Tt > 0.0 ? (u[U_elec_power] / m->w.power_base - x[X_power_filter])
                                        / p->Tt : 0.0;
    dx[X_speed_filter] = p->Td > 0.0 ? (speed_signal - x[X_speed_filter]) / p->Td : 0.0;
    dx[X_derivative_1] = (filtered - x[X_derivative_1]) / p->Tf;
    dx[X_derivative_2] = (x[X_derivative_1] - x[X_derivative_2]) / p->Tf;
    dx[X_governor_output] = p->Ki * error;
    hf_wecc_derivatives(&m->w, p, x, x[X_governor_output], dx);
}

int model_limit(const ModelData *m, double *x, const double *u) {
    (void)u;
    return hf_wecc_limit(&m->w, &m->p, x[X_governor_output], x);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    hf_wecc_event_indicators(&m->w, &m->p, x, u[U_speed], x[X_governor_output], z);
}

double model_step_bound(const ModelData *m, const double *x, const double *u) {
    (void)x;
    (void)u;
    return m->w.max_step;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    (void)u;
    hf_wecc_output(&m->w, &m->p, x, y);
}

#include "model_defaults.h"
