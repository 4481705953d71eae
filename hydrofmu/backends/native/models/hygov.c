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
    HfParameters p;
    HfSetpoints s;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    char power[HF_REPR_SIZE], what[HF_REPR_SIZE + 64];
    hf_repr(p->Pm_0, power);
    snprintf(what, sizeof what, "the gate that Pm_0 = %s pu needs", power);
    return hf_check_gate_limits(instance, p->GMIN, p->GMAX, p->Pm_0 / p->At + p->qNL, what);
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double gate = p->Pm_0 / p->At + p->qNL; /* steady state: h = 1, q = g */
    double speed = u[U_speed], load_ref_change = u[U_load_ref_change];
    if (fabs(speed - 1.0) > 1e-12 && p->R == 0.0)
        return hf_error(instance, "HYGOV: with R = 0 the initial speed must be 1 pu");
    m->s.Pref = p->R * gate + (speed - 1.0) - load_ref_change;
    x[X_filter] = 0.0;
    x[X_desired_gate] = gate;
    x[X_gate_position] = gate;
    x[X_q_penstock] = gate;
    return 0;
}

/* Hygov._demand: the filter rate (into d_filter) and the PI's demanded rate of the desired
 * gate (returned), before its limits. */
static double demand(const ModelData *m, double filtered, double desired, const double *u,
                     double *d_filter) {
    double error = m->s.Pref + u[U_load_ref_change] - (u[U_speed] - 1.0) - m->p.R * desired;
    *d_filter = (error - filtered) / m->p.Tf;
    return (filtered + m->p.Tr * *d_filter) / (m->p.r * m->p.Tr);
}

/* Hygov._governor_rates: the rates of filter, desired gate (limited) and gate, from y =
 * (filter, desired gate, gate). */
static void governor_rates(const ModelData *m, const double *y, const double *u, double *dy) {
    const HfParameters *p = &m->p;
    double filtered = y[0], desired = y[1], gate = y[2];
    double d_filter;
    double rate = demand(m, filtered, desired, u, &d_filter);
    rate = rate > p->VELM ? p->VELM : rate < -p->VELM ? -p->VELM : rate;
    if ((desired >= p->GMAX && rate > 0.0) || (desired <= p->GMIN && rate < 0.0)) rate = 0.0;
    dy[0] = d_filter;
    dy[1] = rate;
    dy[2] = (desired - gate) / p->Tg;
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
    dx[X_q_penstock] = (1.0 - pow(q / g, 2.0)) / m->p.TW;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double desired = x[X_desired_gate];
    (void)u;
    x[X_desired_gate] = hf_min(hf_max(desired, m->p.GMIN), m->p.GMAX);
    return x[X_desired_gate] != desired;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    const HfParameters *p = &m->p;
    double d_filter;
    double rate = demand(m, x[X_filter], x[X_desired_gate], u, &d_filter);
    z[0] = rate - p->VELM;
    z[1] = rate + p->VELM;
    z[2] = hf_reversal_on_limit(rate, x[X_desired_gate], p->GMIN, p->GMAX);
    z[3] = x[X_desired_gate] - p->GMAX;
    z[4] = x[X_desired_gate] - p->GMIN;
    z[5] = x[X_gate_position] - 1e-6;
}

/* Hygov.advance: the governor states by RK4 (they do not depend on the flow), the flow by the
 * exact Riccati solution of the turbine with the gate held at each sub-step's midpoint value:
 * stable however far the gate closes. */
int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double dt, y[3], k1[3], k2[3], k3[3], k4[3], stage[3], next[3];
    double q = x[X_q_penstock];
    HfCount n, step;
    int i;
    if (hf_sub_steps(instance, h, 0.5 * hf_min(p->Tf, p->Tg), &n) != 0) return -1;
    dt = h / (double)n;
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
        next[1] = hf_min(hf_max(next[1], p->GMIN), p->GMAX);
        g = hf_max(0.5 * (y[2] + next[2]), 1e-6);
        s = 1.0 / g; /* Riccati: TW dq/dt = 1 - (q/g)^2, u = q/g */
        t = tanh(s * dt / p->TW);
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
    const HfParameters *p = &m->p;
    double filtered = x[X_filter], desired = x[X_desired_gate], gate = x[X_gate_position];
    double q = x[X_q_penstock];
    double head = pow(q / hf_max(gate, 1e-6), 2.0);
    double power = p->At * head * (q - p->qNL) - p->Dturb * gate * (u[U_speed] - 1.0);
    double d_filter;
    double push = demand(m, filtered, desired, u, &d_filter);
    y[Y_mech_power] = power;
    y[Y_flow] = q;
    y[Y_head] = head;
    y[Y_gate] = gate;
    y[Y_limit_flag] = hf_demand_flag(desired, push, p->GMIN, p->GMAX);
}

#include "model_defaults.h"
