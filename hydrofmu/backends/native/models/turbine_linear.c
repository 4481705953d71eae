/*
 * Linearised turbine with an inelastic water column (the paper's Fig. 3, eq. 7); the C mirror
 * of hydrofmu/models/conduits/linear_turbine.py (LinearTurbine), whose docstring derives it. Fig. 2
 * linearised about its steady state (G0, q0, h0) at the gate given at initialisation:
 *
 *   flow    dq = K dG / (1 + T s),  K = sqrt(h0) / c,  T = b Tw / c,
 *           b = G0 / (2 sqrt(h0)),  c = 1 + 2 b f_p q0
 *   head    dh = -(Tw s + 2 f_p q0) dq
 *   power   dPm = At (h0 dq + (q0 - q_nl) dh) - D G0 dw
 *
 * Without friction (h0 = 1, q0 = G0) this is eq. 7, At (1 - T1 s)/(1 + T2 s) with
 * T1 = (q0 - q_nl) Tw, T2 = G0 Tw / 2. advance() is the exact solution of the flow lag with the
 * gate held.
 */
#include <math.h>

#include "base.h"
#include "config.h"
#include "linear_turbine.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;     /* the operating point */
    HfFlowLag flow_lag; /* K and T from it */
};

void model_setpoints_changed(ModelData *m) {
    double q0 = m->s.flow_0, h0 = m->s.head_0;
    double a = sqrt(h0), b = m->s.gate_0 / (2.0 * sqrt(h0));
    double c = 1.0 + 2.0 * b * m->p.f_p * q0;
    m->flow_lag.gain = a / c;
    m->flow_lag.lag = b * m->p.Tw / c;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double gate = u[U_gate], g, q0;
    if (hf_check_operating_gate(instance, gate) != 0) return -1;
    /* Fig. 2's steady state at this gate (InelasticTurbine.initialize, no relief valve) */
    g = hf_max(gate, HF_GATE_CLOSED);
    q0 = g / sqrt(1.0 + m->p.f_p * g * g);
    m->s.gate_0 = gate;
    m->s.flow_0 = q0;
    m->s.head_0 = pow(q0 / gate, 2.0);
    m->s.power_0 = m->p.At * m->s.head_0 * (q0 - m->p.q_nl);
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
    const HfParameters *p = &m->p;
    double dq = x[X_dq_penstock], gate = u[U_gate], speed = u[U_speed];
    double dq_dt = hf_flow_lag_rate(&m->flow_lag, gate, m->s.gate_0, dq);
    double dh = -(p->Tw * dq_dt + 2.0 * p->f_p * m->s.flow_0 * dq);
    double dp = p->At * (m->s.head_0 * dq + (m->s.flow_0 - p->q_nl) * dh)
                - p->D * m->s.gate_0 * (speed - 1.0);
    y[Y_mech_power] = m->s.power_0 + dp;
    y[Y_flow] = m->s.flow_0 + dq;
    y[Y_head] = m->s.head_0 + dh;
}

#include "model_defaults.h"
