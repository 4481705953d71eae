/*
 * The turbine of PSS/E's IEEEG3; the C mirror of hydrofmu/models/utility/ieeeg3_turbine.py
 * (Ieeeg3Turbine), whose docstring derives it. A linearised turbine with fixed coefficients,
 * dq = A11 dh + A13 dG, dPm = A21 dh + A23 dG, dh = -TW s dq, which is IEEEG3's block
 *
 *   Pm / G = (A23 + (A11 A23 - A13 A21) TW s) / (1 + A11 TW s)
 *
 * at every gate (the equations in ieeeg3_turbine.h, shared with the unit ieeeg3).
 * At rest q0 = A13 G0, h0 = 1, Pm0 = A23 G0; no damping, no friction. advance() is the exact
 * solution of the flow lag with the gate held.
 */
#include <math.h>

#include "base.h"
#include "config.h"
#include "ieeeg3_turbine.h"

struct ModelData {
    HfParameters p;
    HfIeeeg3Turbine turbine;
};

int model_setup(ModelData *m, HfInstance *instance) {
    (void)instance;
    hf_ieeeg3_turbine_setup(&m->turbine, &m->p);
    return 0;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    (void)instance;
    x[X_q_penstock] = m->turbine.A13 * u[U_gate];
    return 0;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    dx[X_q_penstock] = hf_ieeeg3_flow_rate(&m->turbine, u[U_gate], x[X_q_penstock]);
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double target = m->turbine.A13 * u[U_gate];
    (void)instance;
    x[X_q_penstock] = target + (x[X_q_penstock] - target) * exp(-h / m->turbine.lag);
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double head;
    y[Y_mech_power] = hf_ieeeg3_power_and_head(&m->turbine, u[U_gate], x[X_q_penstock], &head);
    y[Y_flow] = x[X_q_penstock];
    y[Y_head] = head;
}

#include "model_defaults.h"
