/*
 * Nonlinear turbine with an inelastic water column (the paper's Fig. 2, sec. 2.1); the C mirror
 * of hydrofmu/models/conduits/turbine.py (InelasticTurbine), whose docstring has the equations:
 *
 *   momentum (eq. 2)   Tw dq/dt = 1 - h - f_p q^2
 *   turbine (eq. 4)    q = (G + RV) sqrt(h)
 *   power (eq. 5)      Pm = At h (q_runner - q_nl) - D G dw,  q_runner by eqs. 22-23
 *
 * advance() is the exact solution of the momentum equation with the openings held (a Riccati
 * equation): any step size, robust as the gate closes.
 */
#include <math.h>

#include "base.h"
#include "config.h"
#include "limits.h"
#include "turbine.h"

struct ModelData {
    HfParameters p;
};

/* The penstock discharges through gate and relief valve. */
static double open_area(const double *u) { return hf_max(u[U_gate] + u[U_relief_valve],
                                                         HF_GATE_CLOSED); }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double g = open_area(u);
    (void)instance;
    x[X_q_penstock] = g / sqrt(1.0 + m->p.f_p * g * g);
    return 0;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double q = x[X_q_penstock], g = open_area(u);
    dx[X_q_penstock] = (1.0 - pow(q / g, 2.0) - m->p.f_p * q * q) / m->p.Tw;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double q = x[X_q_penstock];
    double gate = u[U_gate], speed = u[U_speed], relief = u[U_relief_valve];
    double h = pow(q / hf_max(gate + relief, HF_GATE_CLOSED), 2.0);
    double runner = hf_runner_flow(q, gate, relief, u[U_deflector]);
    y[Y_mech_power] = m->p.At * h * (runner - m->p.q_nl) - m->p.D * gate * (speed - 1.0);
    y[Y_flow] = runner;
    y[Y_head] = h;
    y[Y_limit_flag] = hf_limit_flag(h, gate);
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double g = open_area(u);
    double s = sqrt(1.0 / (g * g) + m->p.f_p);
    double u0 = s * x[X_q_penstock];
    double t = tanh(s * h / m->p.Tw);
    (void)instance;
    x[X_q_penstock] = (u0 + t) / (1.0 + u0 * t) / s;
    return 0;
}

#include "model_defaults.h"
