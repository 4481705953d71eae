/*
 * Turbine, penstock, surge tank and tunnel, inelastic water columns (the paper's Fig. 5, sec.
 * 2.4, eqs. 14 and 25); the C mirror of hydrofmu/models/conduits/surge_tank.py
 * (SurgeTankTurbine):
 *
 *   tunnel    Tw_t dq_t/dt = 1 - h_j - f_t q_t |q_t|
 *   orifice   h_j = h_s + f_o q_s |q_s|,   q_s = q_t - q_p
 *   tank      Cs dh_s/dt = q_s                              (Cs = As h_base / q_base, eq. 14)
 *   penstock  Tw_p dq_p/dt = h_j - h - f_p q_p |q_p|,  h = (q_p / G)^2
 *   power     Pm = At h (q_p - q_nl) - D G dw
 *
 * Below G_quasi_steady the penstock flow is solved as steady state at the current junction
 * head (sec. 4.4), q_p = G sqrt(h_j / (1 + f_p G^2)): its derivative is zero and the projection
 * (model_limit) sets it, after every RK4 sub-step in co-simulation and at every event in Model
 * Exchange, where the gate crossing G_quasi_steady is the event indicator. The RK4 sub-step
 * follows the state: the penstock mode is fast after a sudden closure.
 */
#include <math.h>

#include "base.h"
#include "config.h"
#include "limits.h"
#include "surge_tank.h"

struct ModelData {
    HfParameters p;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    return hf_check_tank_limits(instance, p->tank_bottom, p->tank_top);
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double g = hf_max(u[U_gate], HF_GATE_CLOSED);
    double q0 = 1.0 / sqrt(1.0 / (g * g) + m->p.f_t + m->p.f_p);
    (void)instance;
    x[X_q_tunnel] = q0;
    x[X_h_surge] = 1.0 - m->p.f_t * q0 * q0;
    x[X_q_penstock] = q0;
    return 0;
}

/* _quasi_steady: the penstock flow at steady state for the current junction head, a fixed
 * point (the orifice couples the two weakly at such small gates, so a few iterations
 * converge). */
static double quasi_steady(const ModelData *m, double q_t, double h_s, double gate) {
    double g = hf_max(gate, HF_GATE_CLOSED);
    double scale = g / sqrt(1.0 + m->p.f_p * g * g);
    double q_p = scale * sqrt(hf_max(h_s, 0.0));
    int iteration;
    for (iteration = 0; iteration < 20; iteration++) {
        double q_s = q_t - q_p, previous = q_p;
        q_p = scale * sqrt(hf_max(h_s + m->p.f_o * q_s * fabs(q_s), 0.0));
        if (fabs(q_p - previous) <= 1e-15 * q_p) break;
    }
    return q_p;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double q_t = x[X_q_tunnel], h_s = x[X_h_surge], q_p = x[X_q_penstock], gate = u[U_gate];
    double q_s = q_t - q_p;
    double h_j = h_s + p->f_o * q_s * fabs(q_s);
    double dq_p;
    if (gate < p->G_quasi_steady) {
        dq_p = 0.0; /* algebraic: set by model_limit */
    } else {
        double h = pow(q_p / gate, 2.0);
        dq_p = (h_j - h - p->f_p * q_p * fabs(q_p)) / p->Tw_p;
    }
    dx[X_q_tunnel] = (1.0 - h_j - p->f_t * q_t * fabs(q_t)) / p->Tw_t;
    dx[X_h_surge] = q_s / p->Cs;
    dx[X_q_penstock] = dq_p;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    (void)x;
    z[0] = u[U_gate] - m->p.G_quasi_steady;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double q_p;
    if (!(u[U_gate] < m->p.G_quasi_steady)) return 0;
    q_p = quasi_steady(m, x[X_q_tunnel], x[X_h_surge], u[U_gate]);
    if (q_p == x[X_q_penstock]) return 0;
    x[X_q_penstock] = q_p;
    return 1;
}

/* step_bound: the fastest of the penstock mode, -(2 |q_p| / G^2 + 2 f_p |q_p| + 2 f_o |q_s|) /
 * Tw_p (it follows the state), the tunnel's, -(2 f_t |q_t| + 2 f_o |q_s|) / Tw_t, and the mass
 * oscillation of the tank, 1 / sqrt(Tw Cs); each resolved at half its time constant. */
double model_step_bound(const ModelData *m, const double *x, const double *u) {
    const HfParameters *p = &m->p;
    double gate = u[U_gate];
    double q_t = fabs(x[X_q_tunnel]), q_p = fabs(x[X_q_penstock]);
    double q_s = fabs(x[X_q_tunnel] - x[X_q_penstock]);
    double rate = hf_max((2.0 * p->f_t * q_t + 2.0 * p->f_o * q_s) / p->Tw_t,
                         1.0 / sqrt(hf_min(p->Tw_t, p->Tw_p) * p->Cs));
    if (gate >= p->G_quasi_steady)
        rate = hf_max(rate, (2.0 * q_p / (gate * gate) + 2.0 * p->f_p * q_p
                             + 2.0 * p->f_o * q_s) / p->Tw_p);
    return hf_min(0.1, 0.5 / rate);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    const HfParameters *p = &m->p;
    double q_t = x[X_q_tunnel], h_s = x[X_h_surge], q_p = x[X_q_penstock];
    double gate = u[U_gate], speed = u[U_speed];
    double g = hf_max(gate, HF_GATE_CLOSED), h;
    if (gate < p->G_quasi_steady) {
        double q_s = q_t - q_p;
        h = (h_s + p->f_o * q_s * fabs(q_s)) / (1.0 + p->f_p * g * g);
    } else {
        h = pow(q_p / g, 2.0);
    }
    y[Y_mech_power] = p->At * h * (q_p - p->q_nl) - p->D * gate * (speed - 1.0);
    y[Y_flow] = q_p;
    y[Y_head] = h;
    y[Y_tank_level] = h_s;
    y[Y_tunnel_flow] = q_t;
    y[Y_tank_inflow] = q_t - q_p;
    y[Y_limit_flag] = hf_limit_flag_tank(h_s, h, p->tank_bottom, p->tank_top, gate);
}

#include "model_defaults.h"
