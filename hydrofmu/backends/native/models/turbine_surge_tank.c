/*
 * Turbine, penstock, surge tank and tunnel, inelastic water columns (the paper's Fig. 5,
 * sec. 2.4, eqs. 14 and 25); the C mirror of hydrofmu/models/conduits/surge_tank.py (SurgeTankTurbine):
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
    double q_nl, At, D, Tw_t, f_t, Cs, f_o, Tw_p, f_p, tank_bottom, tank_top, G_quasi_steady;
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    m->q_nl = p[P_q_nl];
    m->At = p[P_At];
    m->D = p[P_D];
    m->Tw_t = p[P_Tw_t];
    m->f_t = p[P_f_t];
    m->Cs = p[P_Cs];
    m->f_o = p[P_f_o];
    m->Tw_p = p[P_Tw_p];
    m->f_p = p[P_f_p];
    m->tank_bottom = p[P_tank_bottom];
    m->tank_top = p[P_tank_top];
    m->G_quasi_steady = p[P_G_quasi_steady];
    return hf_check_tank_limits(instance, m->tank_bottom, m->tank_top);
}

void model_release(ModelData *m) { (void)m; }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double g = hf_max(u[U_gate], HF_GATE_CLOSED);
    double q0 = 1.0 / sqrt(1.0 / (g * g) + m->f_t + m->f_p);
    (void)instance;
    x[X_q_tunnel] = q0;
    x[X_h_surge] = 1.0 - m->f_t * q0 * q0;
    x[X_q_penstock] = q0;
    return 0;
}

HF_NO_SETPOINTS
HF_NO_MEMORY

/* _quasi_steady: the penstock flow at steady state for the current junction head, a fixed
 * point (the orifice couples the two weakly at such small gates, so a few iterations
 * converge). */
static double quasi_steady(const ModelData *m, double q_t, double h_s, double gate) {
    double g = hf_max(gate, HF_GATE_CLOSED);
    double scale = g / sqrt(1.0 + m->f_p * g * g);
    double q_p = scale * sqrt(hf_max(h_s, 0.0));
    int iteration;
    for (iteration = 0; iteration < 20; iteration++) {
        double q_s = q_t - q_p, previous = q_p;
        q_p = scale * sqrt(hf_max(h_s + m->f_o * q_s * fabs(q_s), 0.0));
        if (fabs(q_p - previous) <= 1e-15 * q_p) break;
    }
    return q_p;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double q_t = x[X_q_tunnel], h_s = x[X_h_surge], q_p = x[X_q_penstock], gate = u[U_gate];
    double q_s = q_t - q_p;
    double h_j = h_s + m->f_o * q_s * fabs(q_s);
    double dq_p;
    if (gate < m->G_quasi_steady) {
        dq_p = 0.0; /* algebraic: set by model_limit */
    } else {
        double h = pow(q_p / gate, 2.0);
        dq_p = (h_j - h - m->f_p * q_p * fabs(q_p)) / m->Tw_p;
    }
    dx[X_q_tunnel] = (1.0 - h_j - m->f_t * q_t * fabs(q_t)) / m->Tw_t;
    dx[X_h_surge] = q_s / m->Cs;
    dx[X_q_penstock] = dq_p;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    (void)x;
    z[0] = u[U_gate] - m->G_quasi_steady;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double q_p;
    if (!(u[U_gate] < m->G_quasi_steady)) return 0;
    q_p = quasi_steady(m, x[X_q_tunnel], x[X_h_surge], u[U_gate]);
    if (q_p == x[X_q_penstock]) return 0;
    x[X_q_penstock] = q_p;
    return 1;
}

/* step_bound: the fastest of the penstock mode, -(2 |q_p| / G^2 + 2 f_p |q_p| + 2 f_o |q_s|) /
 * Tw_p (it follows the state), the tunnel's, -(2 f_t |q_t| + 2 f_o |q_s|) / Tw_t, and the mass
 * oscillation of the tank, 1 / sqrt(Tw Cs); each resolved at half its time constant. */
static double step_bound(const ModelData *m, const double *x, const double *u) {
    double gate = u[U_gate];
    double q_t = fabs(x[X_q_tunnel]), q_p = fabs(x[X_q_penstock]);
    double q_s = fabs(x[X_q_tunnel] - x[X_q_penstock]);
    double rate = hf_max((2.0 * m->f_t * q_t + 2.0 * m->f_o * q_s) / m->Tw_t,
                         1.0 / sqrt(hf_min(m->Tw_t, m->Tw_p) * m->Cs));
    if (gate >= m->G_quasi_steady)
        rate = hf_max(rate, (2.0 * q_p / (gate * gate) + 2.0 * m->f_p * q_p
                             + 2.0 * m->f_o * q_s) / m->Tw_p);
    return hf_min(0.1, 0.5 / rate);
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    return hf_rk4_advance(m, model_derivatives, model_limit, HF_N_STATES, x, u, h,
                          step_bound(m, x, u), instance);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double q_t = x[X_q_tunnel], h_s = x[X_h_surge], q_p = x[X_q_penstock];
    double gate = u[U_gate], speed = u[U_speed];
    double g = hf_max(gate, HF_GATE_CLOSED), h;
    if (gate < m->G_quasi_steady) {
        double q_s = q_t - q_p;
        h = (h_s + m->f_o * q_s * fabs(q_s)) / (1.0 + m->f_p * g * g);
    } else {
        h = pow(q_p / g, 2.0);
    }
    y[Y_mech_power] = m->At * h * (q_p - m->q_nl) - m->D * gate * (speed - 1.0);
    y[Y_flow] = q_p;
    y[Y_head] = h;
    y[Y_tank_level] = h_s;
    y[Y_tunnel_flow] = q_t;
    y[Y_tank_inflow] = q_t - q_p;
    y[Y_limit_flag] = hf_limit_flag_tank(h_s, h, m->tank_bottom, m->tank_top, gate);
}
