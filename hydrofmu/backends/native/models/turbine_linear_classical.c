/*
 * Classical linear turbine (the paper's eq. 8); the C mirror of
 * hydrofmu/models/conduits/linear_turbine.py (ClassicalLinearTurbine): the ideal lossless
 * turbine (no friction, no no-load flow, no damping) about the gate G0 given at initialisation,
 *
 *   dPm / dG = At (1 - G0 Tw s) / (1 + G0 Tw s / 2)
 *
 * as Fig. 3's flow lag dq = dG / (1 + T s), T = G0 Tw / 2 (steady state h0 = 1, q0 = G0,
 * Pm0 = At G0), head dh = -Tw s dq and power dPm = At (dq + G0 dh). advance() is the exact
 * solution of the flow lag with the gate held.
 */
#include "base.h"
#include "config.h"
#include "linear_turbine.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;     /* the operating point */
    HfFlowLag flow_lag; /* K and T from it */
};

void model_setpoints_changed(ModelData *m) {
    m->flow_lag.gain = 1.0;
    m->flow_lag.lag = m->s.gate_0 * m->p.Tw / 2.0;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double gate = u[U_gate];
    if (hf_check_operating_gate(instance, gate) != 0) return -1;
    /* The ideal turbine at h0 = 1: q0 = G0, Pm0 = At G0. */
    m->s.gate_0 = gate;
    m->s.flow_0 = gate;
    m->s.head_0 = 1.0;
    m->s.power_0 = m->p.At * gate;
    model_setpoints_changed(m);
    x[X_dq_penstock] = 0.0;
    return 0;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    dx[X_dq_penstock] = hf_flow_lag_rate(&m->flow_lag, u[U_gate], m->s.gate_0,
                                         x[X_dq_penstock]);
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    (void)instance;
    x[X_dq_penstock] = hf_flow_lag_advance(&m->flow_lag, u[U_gate], m->s.gate_0,
                                           x[X_dq_penstock], h);
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double dq = x[X_dq_penstock];
    double dh = -m->p.Tw * (u[U_gate] - m->s.gate_0 - dq) / m->flow_lag.lag;
    y[Y_mech_power] = m->s.power_0 + m->p.At * (dq + m->s.gate_0 * dh);
    y[Y_flow] = m->s.gate_0 + dq;
    y[Y_head] = 1.0 + dh;
}

#include "model_defaults.h"
