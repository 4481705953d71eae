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
    double q_nl, At, D, Tw, f_p;
    HfOperatingPoint point; /* the setpoints, and K and T from them */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    (void)instance;
    m->q_nl = p[P_q_nl];
    m->At = p[P_At];
    m->D = p[P_D];
    m->Tw = p[P_Tw];
    m->f_p = p[P_f_p];
    return 0;
}

void model_release(ModelData *m) { (void)m; }

static void setpoints_changed(ModelData *m) {
    double q0 = m->point.flow_0, h0 = m->point.head_0;
    double a = sqrt(h0), b = m->point.gate_0 / (2.0 * sqrt(h0));
    double c = 1.0 + 2.0 * b * m->f_p * q0;
    m->point.gain = a / c;
    m->point.lag = b * m->Tw / c;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double gate = u[U_gate], g, q0;
    if (hf_check_operating_gate(instance, gate) != 0) return -1;
    /* Fig. 2's steady state at this gate (InelasticTurbine.initialize, no relief valve) */
    g = hf_max(gate, HF_GATE_CLOSED);
    q0 = g / sqrt(1.0 + m->f_p * g * g);
    m->point.gate_0 = gate;
    m->point.flow_0 = q0;
    m->point.head_0 = pow(q0 / gate, 2.0);
    m->point.power_0 = m->At * m->point.head_0 * (q0 - m->q_nl);
    setpoints_changed(m);
    x[X_dq_penstock] = 0.0;
    return 0;
}

HF_LINEAR_TURBINE_FLOW_LAG

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double dq = x[X_dq_penstock], gate = u[U_gate], speed = u[U_speed];
    double dq_dt = hf_flow_lag_rate(&m->point, gate, dq);
    double dh = -(m->Tw * dq_dt + 2.0 * m->f_p * m->point.flow_0 * dq);
    double dp = m->At * (m->point.head_0 * dq + (m->point.flow_0 - m->q_nl) * dh)
                - m->D * m->point.gate_0 * (speed - 1.0);
    y[Y_mech_power] = m->point.power_0 + dp;
    y[Y_flow] = m->point.flow_0 + dq;
    y[Y_head] = m->point.head_0 + dh;
}
