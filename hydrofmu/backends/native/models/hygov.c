/*
 * HYGOV, the PSS/E hydro governor-turbine (PSS/E's CONs R, r, Tr, Tf, Tg, VELM, GMAX, GMIN,
 * TW, At, Dturb, qNL): the Fig. 2 turbine (no friction) driven by a Fig. 13-type governor in
 * filtered PI form; the C mirror of hydrofmu/models/utility/hygov.py (Hygov):
 *
 *   filter    Tf dx/dt = (Pref - dw - R c) - x                   (dw = speed - 1)
 *   governor  dc/dt = (x + Tr dx/dt) / (r Tr), limited to +-VELM, c within [GMIN, GMAX]
 *             without wind-up (VELM limits the desired gate c, as in PSS/E)
 *   servo     Tg dg/dt = c - g
 *   turbine   TW dq/dt = 1 - h,  h = (q / g)^2
 *             Pm = At h (q - qNL) - Dturb g dw
 *
 * Co-simulation (Hygov.advance): the governor states by RK4 with the desired gate projected
 * onto [GMIN, GMAX] after each sub-step, the flow by the exact Riccati solution with the gate
 * held at each sub-step's midpoint. Model Exchange: the derivatives, event indicators at every
 * switch in them (the velocity limits, the sign of the demanded rate, the desired gate on
 * GMAX/GMIN, the gate on the turbine's closed-gate guard 1e-6), and the projection at each
 * event. 1e-6 is the Python module's literal for that guard.
 */
#include <math.h>
#include <stdio.h>

#include "base.h"
#include "config.h"
#include "governor.h"
#include "limits.h"

struct ModelData {
    double R, r, Tr, Tf, Tg, VELM, GMAX, GMIN, TW, At, Dturb, qNL, Pm_0;
    double Pref; /* setpoint */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    char power[HF_REPR_SIZE], what[HF_REPR_SIZE + 64];
    m->R = p[P_R];
    m->r = p[P_r];
    m->Tr = p[P_Tr];
    m->Tf = p[P_Tf];
    m->Tg = p[P_Tg];
    m->VELM = p[P_VELM];
    m->GMAX = p[P_GMAX];
    m->GMIN = p[P_GMIN];
    m->TW = p[P_TW];
    m->At = p[P_At];
    m->Dturb = p[P_Dturb];
    m->qNL = p[P_qNL];
    m->Pm_0 = p[P_Pm_0];
    hf_repr(m->Pm_0, power);
    snprintf(what, sizeof what, "the gate that Pm_0 = %s pu needs", power);
    return hf_check_gate_limits(instance, m->GMIN, m->GMAX, m->Pm_0 / m->At + m->qNL, what);
}

void model_release(ModelData *m) { (void)m; }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double gate = m->Pm_0 / m->At + m->qNL; /* steady state: h = 1, q = g */
    double speed = u[U_speed], load_ref_change = u[U_load_ref_change];
    if (fabs(speed - 1.0) > 1e-12 && m->R == 0.0)
        return hf_error(instance, "HYGOV: with R = 0 the initial speed must be 1 pu");
    m->Pref = m->R * gate + (speed - 1.0) - load_ref_change;
    x[X_filter] = 0.0;
    x[X_desired_gate] = gate;
    x[X_gate_position] = gate;
    x[X_q_penstock] = gate;
    return 0;
}

void model_setpoints(const ModelData *m, double *s) { s[S_Pref] = m->Pref; }

void model_restore_setpoints(ModelData *m, const double *s) { m->Pref = s[S_Pref]; }

HF_NO_MEMORY

/* Hygov._demand: the filter rate (into d_filter) and the PI's demanded rate of the desired
 * gate (returned), before its limits. */
static double demand(const ModelData *m, double filtered, double desired, const double *u,
                     double *d_filter) {
    double error = m->Pref + u[U_load_ref_change] - (u[U_speed] - 1.0) - m->R * desired;
    *d_filter = (error - filtered) / m->Tf;
    return (filtered + m->Tr * *d_filter) / (m->r * m->Tr);
}

/* Hygov._governor_rates: the rates of filter, desired gate (limited) and gate, from y =
 * (filter, desired gate, gate). */
static void governor_rates(const ModelData *m, const double *y, const double *u, double *dy) {
    double filtered = y[0], desired = y[1], gate = y[2];
    double d_filter;
    double rate = demand(m, filtered, desired, u, &d_filter);
    rate = rate > m->VELM ? m->VELM : rate < -m->VELM ? -m->VELM : rate;
    if ((desired >= m->GMAX && rate > 0.0) || (desired <= m->GMIN && rate < 0.0)) rate = 0.0;
    dy[0] = d_filter;
    dy[1] = rate;
    dy[2] = (desired - gate) / m->Tg;
}

/* The governor states of x, in governor_rates' order. */
static void governor_states(const double *x, double *y) {
    y[0] = x[X_filter];
    y[1] = x[X_desired_gate];
    y[2] = x[X_gate_position];
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double gate = x[X_gate_position], q = x[X_q_penstock];
    double g = hf_max(gate, 1e-6);
    double y[3], dy[3];
    governor_states(x, y);
    governor_rates(m, y, u, dy);
    dx[X_filter] = dy[0];
    dx[X_desired_gate] = dy[1];
    dx[X_gate_position] = dy[2];
    dx[X_q_penstock] = (1.0 - pow(q / g, 2.0)) / m->TW;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double desired = x[X_desired_gate];
    (void)u;
    x[X_desired_gate] = hf_min(hf_max(desired, m->GMIN), m->GMAX);
    return x[X_desired_gate] != desired;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double d_filter;
    double rate = demand(m, x[X_filter], x[X_desired_gate], u, &d_filter);
    z[0] = rate - m->VELM;
    z[1] = rate + m->VELM;
    z[2] = rate;
    z[3] = x[X_desired_gate] - m->GMAX;
    z[4] = x[X_desired_gate] - m->GMIN;
    z[5] = x[X_gate_position] - 1e-6;
}

/* Hygov.advance: the governor states by RK4 (they do not depend on the flow), the flow by the
 * exact Riccati solution of the turbine with the gate held at each sub-step's midpoint value:
 * stable however far the gate closes. */
int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double steps = ceil(h / (0.5 * hf_min(m->Tf, m->Tg)) - 1e-9);
    long n = steps > 1.0 ? (long)steps : 1;
    double dt = h / (double)n;
    double y[3], k1[3], k2[3], k3[3], k4[3], stage[3], next[3];
    double q = x[X_q_penstock];
    long step;
    int i;
    (void)instance;
    governor_states(x, y);
    for (step = 0; step < n; step++) {
        double g, s, t, u0;
        governor_rates(m, y, u, k1);
        for (i = 0; i < 3; i++) stage[i] = y[i] + 0.5 * dt * k1[i];
        governor_rates(m, stage, u, k2);
        for (i = 0; i < 3; i++) stage[i] = y[i] + 0.5 * dt * k2[i];
        governor_rates(m, stage, u, k3);
        for (i = 0; i < 3; i++) stage[i] = y[i] + dt * k3[i];
        governor_rates(m, stage, u, k4);
        for (i = 0; i < 3; i++)
            next[i] = y[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        next[1] = hf_min(hf_max(next[1], m->GMIN), m->GMAX);
        g = hf_max(0.5 * (y[2] + next[2]), 1e-6);
        s = 1.0 / g; /* Riccati: TW dq/dt = 1 - (q/g)^2, u = q/g */
        t = tanh(s * dt / m->TW);
        u0 = s * q;
        q = (u0 + t) / (1.0 + u0 * t) / s;
        for (i = 0; i < 3; i++) y[i] = next[i];
    }
    x[X_filter] = y[0];
    x[X_desired_gate] = y[1];
    x[X_gate_position] = y[2];
    x[X_q_penstock] = q;
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double filtered = x[X_filter], desired = x[X_desired_gate], gate = x[X_gate_position];
    double q = x[X_q_penstock];
    double head = pow(q / hf_max(gate, 1e-6), 2.0);
    double power = m->At * head * (q - m->qNL) - m->Dturb * gate * (u[U_speed] - 1.0);
    double d_filter;
    double push = demand(m, filtered, desired, u, &d_filter);
    y[Y_mech_power] = power;
    y[Y_flow] = q;
    y[Y_head] = head;
    y[Y_gate] = gate;
    y[Y_limit_flag] = hf_demand_flag(desired, push, m->GMIN, m->GMAX);
}
