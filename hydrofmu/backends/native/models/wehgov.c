/*
 * WEHGOV, PSS/E's "Woodward electric hydro governor" (CGMES GovHydroWEH; PSS/E's ICON M and
 * CONs R_PERM_GATE, R_PERM_PE, TPE, KP, KI, KD, TD, TP, TDV, TG, GTMXOP, GTMXCL, GMAX, GMIN,
 * DTURB, TW, DB, DPV, DICN and the tables GATE1..5/FLOWG1..5, FLOWP1..10/PMECH1..10); the C
 * mirror of hydrofmu/models/utility/wehgov.py (Wehgov):
 *
 *   feedback   M = 0: F = R_PERM_PE x_pe + R_PERM_GATE G;  M = 1: F = R_PERM_GATE y_pid
 *   error      e = Pref + dL - dw - F, e_d = e through the dead band DB  (dw = speed - 1)
 *   PID        y_pid = KP e_d + KD (e_d - x_d)/TD + I,  dI/dt = KI e_d
 *   valves     TP dx_p/dt = y_pid - x_p,  TDV dx_dv/dt = x_p - G - x_dv,  dG/dt = x_dv/TG
 *   turbine    h = (q / FLOWG(G))^2,  TW dq/dt = 1 - h,  Pm = PMECH(q) h - DTURB dw G
 *
 * I, x_p, x_dv and G are held without wind-up in [GMIN - DICN, GMAX + DICN], [GMIN - DPV,
 * GMAX + DPV], [GTMXCL TG, GTMXOP TG] and [GMIN, GMAX]. With M = 1 the algebraic loop through
 * the PID is solved exactly. The tables interpolate linearly and extend their end segments.
 *
 * Co-simulation (Wehgov.advance): the governor states by RK4 with the projection onto their
 * limits after each sub-step, the flow by the exact Riccati solution with the steady-state
 * flow held at each sub-step's midpoint gate. Model Exchange: the derivatives, event
 * indicators at every switch (Wehgov.switches) and the projection at each event. 1e-6 is
 * the Python module's FLOW_GUARD.
 */
#include <math.h>
#include <stdio.h>

#include "base.h"
#include "config.h"
#include "governor.h"
#include "limits.h"

#define GATE_POINTS 5
#define POWER_POINTS 10
#define FLOW_GUARD 1e-6

struct ModelData {
    HfParameters p;
    HfSetpoints s;
    double gates[GATE_POINTS], gate_flows[GATE_POINTS];
    double flows[POWER_POINTS], powers[POWER_POINTS];
    double gain;     /* KP + KD/TD: y_pid per unit of e_d at the same instant */
    double max_step;
};

/* interpolate: the table (xs rising) at x, linear between its points, the end segments
 * extended. */
static double interpolate(double x, const double *xs, const double *ys, int n) {
    int i = 0;
    while (i < n - 2 && x >= xs[i + 1]) i++;
    return ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i]);
}

/* inverse: the x at which the table (ys not falling) reaches y on its first rising segment;
 * 0 if found (into *x), -1 outside [ys[0], ys[n-1]]. */
static int inverse(double y, const double *xs, const double *ys, int n, double *x) {
    int i;
    for (i = 0; i < n - 1; i++) {
        if (ys[i + 1] > ys[i] && ys[i] <= y && y <= ys[i + 1]) {
            *x = xs[i] + (xs[i + 1] - xs[i]) * (y - ys[i]) / (ys[i + 1] - ys[i]);
            return 0;
        }
    }
    return -1;
}

/* WehgovParameters._check_order: each point of `values` above (strict) or at least the one
 * before; names are "<prefix><n>". */
static int check_order(HfInstance *instance, const double *values, int n, const char *prefix,
                       int strict, const char *what) {
    int i;
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE];
    for (i = 1; i < n; i++) {
        if (strict ? !(values[i] > values[i - 1]) : !(values[i] >= values[i - 1])) {
            hf_repr(values[i - 1], a);
            hf_repr(values[i], b);
            return hf_error(instance, "%s: %s%d = %s pu must be %s %s%d = %s pu (%s)", HF_LABEL,
                            prefix, i + 1, b, strict ? "above" : "at least", prefix, i, a,
                            what);
        }
    }
    return 0;
}

/* WehgovParameters.initial_flow and initial_gate; 0 if both exist. */
static int initial_flow(const ModelData *m, double *flow) {
    return inverse(m->p.Pm_0, m->flows, m->powers, POWER_POINTS, flow);
}

static int initial_gate(const ModelData *m, double flow, double *gate) {
    return inverse(flow, m->gates, m->gate_flows, GATE_POINTS, gate);
}

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    const double gate_value[GATE_POINTS] = {p->GATE1, p->GATE2, p->GATE3, p->GATE4, p->GATE5};
    const double flowg_value[GATE_POINTS] = {p->FLOWG1, p->FLOWG2, p->FLOWG3, p->FLOWG4,
                                                 p->FLOWG5};
    const double flowp_value[POWER_POINTS] = {p->FLOWP1, p->FLOWP2, p->FLOWP3, p->FLOWP4,
                                                  p->FLOWP5, p->FLOWP6, p->FLOWP7, p->FLOWP8,
                                                  p->FLOWP9, p->FLOWP10};
    const double pmech_value[POWER_POINTS] = {p->PMECH1, p->PMECH2, p->PMECH3, p->PMECH4,
                                                  p->PMECH5, p->PMECH6, p->PMECH7, p->PMECH8,
                                                  p->PMECH9, p->PMECH10};
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE], what[HF_REPR_SIZE + 64];
    double flow, gate;
    int i;
    for (i = 0; i < GATE_POINTS; i++) {
        m->gates[i] = gate_value[i];
        m->gate_flows[i] = flowg_value[i];
    }
    for (i = 0; i < POWER_POINTS; i++) {
        m->flows[i] = flowp_value[i];
        m->powers[i] = pmech_value[i];
    }
    m->gain = p->KP + p->KD / p->TD;
    m->max_step = 0.5 * hf_min(hf_min(hf_min(p->TPE, p->TD), hf_min(p->TP, p->TDV)),
                               p->TG / (1.0 + m->gain * p->R_PERM_GATE));
    if (check_order(instance, m->gates, GATE_POINTS, "GATE", 1,
                    "the gate points of the flow-gate table rise") ||
        check_order(instance, m->gate_flows, GATE_POINTS, "FLOWG", 0,
                    "the flows of the flow-gate table do not fall") ||
        check_order(instance, m->flows, POWER_POINTS, "FLOWP", 1,
                    "the flow points of the power table rise") ||
        check_order(instance, m->powers, POWER_POINTS, "PMECH", 0,
                    "the powers of the power table do not fall"))
        return -1;
    hf_repr(p->Pm_0, a);
    if (initial_flow(m, &flow) != 0) {
        hf_repr(m->powers[0], b);
        hf_repr(m->powers[POWER_POINTS - 1], c);
        return hf_error(instance, "%s: Pm_0 = %s pu must lie within [PMECH1, PMECH10] = [%s, "
                        "%s] pu", HF_LABEL, a, b, c);
    }
    if (initial_gate(m, flow, &gate) != 0 || flow <= 0.0) {
        hf_repr(m->gate_flows[0], b);
        hf_repr(m->gate_flows[GATE_POINTS - 1], c);
        return hf_error(instance, "%s: the flow that Pm_0 = %s pu needs, %.6g pu, must be "
                        "positive and lie within [FLOWG1, FLOWG5] = [%s, %s] pu", HF_LABEL, a,
                        flow, b, c);
    }
    snprintf(what, sizeof what, "the gate that Pm_0 = %s pu needs", a);
    return hf_check_gate_limits(instance, p->GMIN, p->GMAX, gate, what);
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double speed = u[U_speed], load_ref_change = u[U_load_ref_change];
    double elec_power = u[U_elec_power];
    double flow = 0.0, gate = 0.0, power_droop;
    (void)instance;
    initial_flow(m, &flow); /* both exist: model_setup checked them */
    initial_gate(m, flow, &gate);
    power_droop = m->p.M == 0.0 ? m->p.R_PERM_PE * elec_power : 0.0;
    m->s.Pref = m->p.R_PERM_GATE * gate + power_droop + (speed - 1.0) - load_ref_change;
    x[X_power_transducer] = elec_power;
    x[X_derivative_filter] = 0.0;
    x[X_integral] = gate;
    x[X_pilot_valve] = gate;
    x[X_distribution_valve] = 0.0;
    x[X_gate_position] = gate;
    x[X_q_penstock] = flow;
    return 0;
}

/* _dead_band: 0 within +-band, the excess beyond. */
static double dead_band(double e, double band) {
    return e > band ? e - band : e < -band ? e + band : 0.0;
}

/* _held: a non-windup limit's rate, 0 on a limit while the rate pushes further out. */
static double held(double x, double rate, double low, double high) {
    return ((x >= high && rate > 0.0) || (x <= low && rate < 0.0)) ? 0.0 : rate;
}

/* Wehgov._error: the governor error e (returned), after the dead band (*e_d), the PID output
 * (*pid); x holds the governor states in the order of X_ (the first six). */
static double governor_error(const ModelData *m, const double *x, const double *u, double *e_d,
                    double *pid) {
    double reference = m->s.Pref + u[U_load_ref_change] - (u[U_speed] - 1.0);
    double derivative = m->p.KD / m->p.TD;
    double filtered = x[X_derivative_filter], integral = x[X_integral];
    double e;
    if (m->p.M == 0.0) {
        e = reference - m->p.R_PERM_PE * x[X_power_transducer] -
            m->p.R_PERM_GATE * x[X_gate_position];
        *e_d = dead_band(e, m->p.DB);
    } else {
        double e_0 = reference - m->p.R_PERM_GATE * (integral - derivative * filtered);
        *e_d = dead_band(e_0, m->p.DB) / (1.0 + m->p.R_PERM_GATE * m->gain);
        e = e_0 - m->p.R_PERM_GATE * m->gain * *e_d;
    }
    *pid = m->p.KP * *e_d + derivative * (*e_d - filtered) + integral;
    return e;
}

/* Wehgov._governor_rates: the rates of the first six states. */
static void governor_rates(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double e_d, pid;
    double pilot = x[X_pilot_valve], valve = x[X_distribution_valve], gate = x[X_gate_position];
    (void)governor_error(m, x, u, &e_d, &pid);
    dx[X_power_transducer] = (u[U_elec_power] - x[X_power_transducer]) / p->TPE;
    dx[X_derivative_filter] = (e_d - x[X_derivative_filter]) / p->TD;
    dx[X_integral] = held(x[X_integral], p->KI * e_d, p->GMIN - p->DICN, p->GMAX + p->DICN);
    dx[X_pilot_valve] = held(pilot, (pid - pilot) / p->TP, p->GMIN - p->DPV, p->GMAX + p->DPV);
    dx[X_distribution_valve] = held(valve, (pilot - gate - valve) / p->TDV, p->GTMXCL * p->TG,
                                    p->GTMXOP * p->TG);
    dx[X_gate_position] = held(gate, valve / p->TG, p->GMIN, p->GMAX);
}

static double steady_flow(const ModelData *m, double gate) {
    return interpolate(gate, m->gates, m->gate_flows, GATE_POINTS);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double q_ss = hf_max(steady_flow(m, x[X_gate_position]), FLOW_GUARD);
    governor_rates(m, x, u, dx);
    dx[X_q_penstock] = (1.0 - pow(x[X_q_penstock] / q_ss, 2.0)) / m->p.TW;
}

/* Wehgov._project: the limited states onto their limits; returns whether x changed. */
static int project(const ModelData *m, double *x) {
    const HfParameters *p = &m->p;
    double before[4];
    before[0] = x[X_integral];
    before[1] = x[X_pilot_valve];
    before[2] = x[X_distribution_valve];
    before[3] = x[X_gate_position];
    x[X_integral] = hf_min(hf_max(before[0], p->GMIN - p->DICN), p->GMAX + p->DICN);
    x[X_pilot_valve] = hf_min(hf_max(before[1], p->GMIN - p->DPV), p->GMAX + p->DPV);
    x[X_distribution_valve] = hf_min(hf_max(before[2], p->GTMXCL * p->TG), p->GTMXOP * p->TG);
    x[X_gate_position] = hf_min(hf_max(before[3], p->GMIN), p->GMAX);
    return x[X_integral] != before[0] || x[X_pilot_valve] != before[1] ||
           x[X_distribution_valve] != before[2] || x[X_gate_position] != before[3];
}

int model_limit(const ModelData *m, double *x, const double *u) {
    (void)u;
    return project(m, x);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    const HfParameters *p = &m->p;
    double e_d, pid;
    double e = governor_error(m, x, u, &e_d, &pid);
    double integral = x[X_integral], pilot = x[X_pilot_valve];
    double valve = x[X_distribution_valve], gate = x[X_gate_position];
    int band = p->DB > 0.0; /* without a dead band its edges switch nothing */
    z[0] = band ? e - p->DB : 1.0;
    z[1] = band ? e + p->DB : 1.0;
    z[2] = integral - (p->GMAX + p->DICN);
    z[3] = integral - (p->GMIN - p->DICN);
    z[4] = hf_reversal_on_limit(pid - pilot, pilot, p->GMIN - p->DPV, p->GMAX + p->DPV);
    z[5] = pilot - (p->GMAX + p->DPV);
    z[6] = pilot - (p->GMIN - p->DPV);
    z[7] = hf_reversal_on_limit(pilot - gate - valve, valve, p->GTMXCL * p->TG,
                                p->GTMXOP * p->TG);
    z[8] = valve - p->GTMXOP * p->TG;
    z[9] = valve - p->GTMXCL * p->TG;
    z[10] = hf_reversal_on_limit(valve, gate, p->GMIN, p->GMAX);
    z[11] = gate - p->GMAX;
    z[12] = gate - p->GMIN;
    z[13] = steady_flow(m, gate) - FLOW_GUARD;
}

/* Wehgov.advance: the governor states by RK4 (they do not depend on the flow), projected onto
 * their limits after each sub-step; the flow by the exact Riccati solution of the water column
 * with the steady-state flow held at the sub-step's midpoint gate. */
int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double dt, y[HF_N_STATES], k1[HF_N_STATES], k2[HF_N_STATES], k3[HF_N_STATES];
    double k4[HF_N_STATES], stage[HF_N_STATES], next[HF_N_STATES];
    double q = x[X_q_penstock];
    HfCount n, step;
    int i;
    const int governed = X_q_penstock; /* the six governor states come first */
    if (hf_sub_steps(instance, h, m->max_step, &n) != 0) return -1;
    dt = h / (double)n;
    for (i = 0; i < HF_N_STATES; i++) y[i] = x[i];
    for (step = 0; step < n; step++) {
        double s, t, u0;
        governor_rates(m, y, u, k1);
        for (i = 0; i < governed; i++) stage[i] = y[i] + 0.5 * dt * k1[i];
        governor_rates(m, stage, u, k2);
        for (i = 0; i < governed; i++) stage[i] = y[i] + 0.5 * dt * k2[i];
        governor_rates(m, stage, u, k3);
        for (i = 0; i < governed; i++) stage[i] = y[i] + dt * k3[i];
        governor_rates(m, stage, u, k4);
        for (i = 0; i < governed; i++)
            next[i] = y[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        project(m, next);
        s = 1.0 / hf_max(steady_flow(m, 0.5 * (y[X_gate_position] + next[X_gate_position])),
                         FLOW_GUARD);
        t = tanh(s * dt / m->p.TW); /* TW dq/dt = 1 - (s q)^2 with s held */
        u0 = s * q;
        q = (u0 + t) / (1.0 + u0 * t) / s;
        for (i = 0; i < governed; i++) y[i] = next[i];
    }
    for (i = 0; i < governed; i++) x[i] = y[i];
    x[X_q_penstock] = q;
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double gate = x[X_gate_position], q = x[X_q_penstock];
    double e_d, pid;
    double head = pow(q / hf_max(steady_flow(m, gate), FLOW_GUARD), 2.0);
    double power = interpolate(q, m->flows, m->powers, POWER_POINTS) * head -
                   m->p.DTURB * (u[U_speed] - 1.0) * gate;
    y[Y_mech_power] = power;
    y[Y_flow] = q;
    y[Y_head] = head;
    y[Y_gate] = gate;
    (void)governor_error(m, x, u, &e_d, &pid); /* pid: the gate the governor demands */
    y[Y_limit_flag] = (pid > m->p.GMAX || pid < m->p.GMIN) ? HF_DEMAND_BEYOND : 0.0;
}

#include "model_defaults.h"
