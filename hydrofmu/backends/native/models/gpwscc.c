/*
 * GPWSCC, the WECC "GP" PID hydro governor and turbine (PSLF's gpwscc, CGMES GovHydroPID,
 * PSS/E WSHYGP), with PSLF's parameters (Trate, Pmax, Pmin, R, Td, Tf, Tp, Velopen, Velclose,
 * Kp, Kd, Ki, Kg, Tturb, Aturb, Bturb, Tt, db1, Eps, db2, Gv1..Pgv6) and Pm_0, MBASE, fnom; the C
 * mirror of hydrofmu/models/utility/gpwscc.py (Gpwscc):
 *
 *   dead band  dw_d = dw -+ db1/fnom outside +-db1/fnom, else 0       (dw = speed - 1)
 *   feedback   F = CV (Tt = 0) or Tt dx_t/dt = Pe/k - x_t, F = x_t   (k = Trate/MBASE)
 *   error      e = Pref + dL - dw_d - R F;  Td dx_d/dt = e - x_d, u = x_d (u = e when Td = 0)
 *   PID        dI/dt = Ki u,  Tf dx_f/dt = u - x_f,  CV = Kp u + I + Kd/Tf (u - x_f)
 *   gate       Tp dv/dt = Kg (CV - Gv) - v within [Velclose, Velopen] without wind-up
 *              dG/dt = v, G in [Pmin, Pmax]
 *   backlash   Gv follows G with a play of +-db2/Trate
 *   turbine    Bturb Tturb dy/dt = NGV(Gv) - y,  Pt = y + Aturb/Bturb (NGV(Gv) - y)
 *              Pm = k Pt
 *
 * The servo, backlash, curve and turbine are wecc_servo.h's. Co-simulation: the default RK4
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
    double c;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double times[4];
    if (hf_wecc_check_servo(instance, p, &m->w)) return -1;
    if (p->Ki == 0.0 && p->Kp == 0.0)
        return hf_error(instance, "%s: Kp = Ki = 0: the governor has no gain to hold the gate "
                        "with", HF_LABEL);
    if (hf_wecc_initial_gate(instance, p, &m->w)) return -1;
    m->c = p->Kd / p->Tf;
    times[0] = p->Td;
    times[1] = p->Tf;
    times[2] = p->Tt;
    times[3] = p->Td == 0.0 && p->Tt == 0.0 && p->Ki * p->R > 0.0
               ? (1.0 + p->R * (p->Kp + m->c)) / (p->Ki * p->R) : 0.0;
    hf_wecc_set_max_step(&m->w, p, times, 4);
    return 0;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double gate = m->w.gate_0;
    double pid_input = p->Ki > 0.0 ? 0.0 : gate / p->Kp;
    double power_filter = p->Tt > 0.0 ? u[U_elec_power] / m->w.power_base : 0.0;
    double feedback = p->Tt > 0.0 ? power_filter : gate;
    (void)instance;
    m->s.Pref = (pid_input + hf_dead_band(u[U_speed], m->w.band) + p->R * feedback)
                - u[U_load_ref_change];
    x[X_power_filter] = power_filter;
    x[X_error_filter] = pid_input;
    x[X_integral] = gate - p->Kp * pid_input;
    x[X_derivative] = pid_input;
    hf_wecc_initial_state(&m->w, x);
    return 0;
}

/* Gpwscc._governor: the error e, the PID input u and the governor output CV. */
static void controller(const ModelData *m, const double *x, const double *u, double *error,
                       double *pid_input, double *output) {
    const HfParameters *p = &m->p;
    double bias = m->s.Pref + u[U_load_ref_change] - hf_dead_band(u[U_speed], m->w.band);
    if (p->Tt > 0.0) {
        *error = bias - p->R * x[X_power_filter];
        *pid_input = p->Td > 0.0 ? x[X_error_filter] : *error;
        *output = p->Kp * *pid_input + x[X_integral] + m->c * (*pid_input - x[X_derivative]);
        return;
    }
    if (p->Td > 0.0) {
        *pid_input = x[X_error_filter];
        *output = p->Kp * *pid_input + x[X_integral] + m->c * (*pid_input - x[X_derivative]);
        *error = bias - p->R * *output;
        return;
    }
    *pid_input = (bias - p->R * (x[X_integral] - m->c * x[X_derivative]))
                 / (1.0 + p->R * (p->Kp + m->c));
    *error = *pid_input;
    *output = p->Kp * *pid_input + x[X_integral] + m->c * (*pid_input - x[X_derivative]);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double error, pid_input, output;
    controller(m, x, u, &error, &pid_input, &output);
    dx[X_power_filter] = p->Tt > 0.0 ? (u[U_elec_power] / m->w.power_base - x[X_power_filter])
                                        / p->Tt : 0.0;
    dx[X_error_filter] = p->Td > 0.0 ? (error - x[X_error_filter]) / p->Td : 0.0;
    dx[X_integral] = p->Ki * pid_input;
    dx[X_derivative] = (pid_input - x[X_derivative]) / p->Tf;
    hf_wecc_derivatives(&m->w, p, x, output, dx);
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double error, pid_input, output;
    controller(m, x, u, &error, &pid_input, &output);
    return hf_wecc_limit(&m->w, &m->p, output, x);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double error, pid_input, output;
    controller(m, x, u, &error, &pid_input, &output);
    hf_wecc_event_indicators(&m->w, &m->p, x, u[U_speed], output, z);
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
