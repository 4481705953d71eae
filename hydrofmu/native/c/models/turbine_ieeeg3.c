/*
 * The turbine of PSS/E's IEEEG3; the C mirror of hydrofmu/models/ieeeg3_turbine.py
 * (Ieeeg3Turbine), whose docstring derives it. A linearised turbine with fixed coefficients,
 * dq = A11 dh + A13 dG, dPm = A21 dh + A23 dG, dh = -TW s dq, which is IEEEG3's block
 *
 *   Pm / G = (A23 + (A11 A23 - A13 A21) TW s) / (1 + A11 TW s)
 *
 * at every gate:
 *
 *   flow    A11 TW dq/dt = A13 G - q
 *   head    h = 1 + dh,  dh = -(A13 G - q) / A11
 *   power   Pm = A23 G + A21 dh
 *
 * At rest q0 = A13 G0, h0 = 1, Pm0 = A23 G0; no damping, no friction. advance() is the exact
 * solution of the flow lag with the gate held.
 */
#include <math.h>

#include "base.h"
#include "config.h"

struct ModelData {
    double TW, A11, A13, A21, A23;
    double lag; /* the flow lag's time constant A11 TW [s] */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    (void)instance;
    m->TW = p[P_TW];
    m->A11 = p[P_A11];
    m->A13 = p[P_A13];
    m->A21 = p[P_A21];
    m->A23 = p[P_A23];
    m->lag = m->A11 * m->TW;
    return 0;
}

void model_release(ModelData *m) { (void)m; }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    (void)instance;
    x[X_q_penstock] = m->A13 * u[U_gate];
    return 0;
}

HF_NO_SETPOINTS
HF_NO_MEMORY
HF_NO_SWITCHES

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    dx[X_q_penstock] = (m->A13 * u[U_gate] - x[X_q_penstock]) / m->lag;
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double target = m->A13 * u[U_gate];
    (void)instance;
    x[X_q_penstock] = target + (x[X_q_penstock] - target) * exp(-h / m->lag);
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double q = x[X_q_penstock], gate = u[U_gate];
    double dh = -(m->A13 * gate - q) / m->A11;
    y[Y_mech_power] = m->A23 * gate + m->A21 * dh;
    y[Y_flow] = q;
    y[Y_head] = 1.0 + dh;
}
