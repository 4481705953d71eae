/*
 * Classical linear turbine (the paper's eq. 8); the C mirror of
 * hydrofmu/models/conduits/linear_turbine.py (ClassicalLinearTurbine): the ideal lossless turbine (no
 * friction, no no-load flow, no damping) about the gate G0 given at initialisation,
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
    double Tw, At;
    HfOperatingPoint point; /* the setpoints, and K and T from them */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    (void)instance;
    m->Tw = p[P_Tw];
    m->At = p[P_At];
    return 0;
}

void model_release(ModelData *m) { (void)m; }

static void setpoints_changed(ModelData *m) {
    m->point.gain = 1.0;
    m->point.lag = m->point.gate_0 * m->Tw / 2.0;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double gate = u[U_gate];
    if (hf_check_operating_gate(instance, gate) != 0) return -1;
    /* The ideal turbine at h0 = 1: q0 = G0, Pm0 = At G0. */
    m->point.gate_0 = gate;
    m->point.flow_0 = gate;
    m->point.head_0 = 1.0;
    m->point.power_0 = m->At * gate;
    setpoints_changed(m);
    x[X_dq_penstock] = 0.0;
    return 0;
}

HF_LINEAR_TURBINE_FLOW_LAG

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double dq = x[X_dq_penstock];
    double dh = -m->Tw * (u[U_gate] - m->point.gate_0 - dq) / m->point.lag;
    y[Y_mech_power] = m->point.power_0 + m->At * (dq + m->point.gate_0 * dh);
    y[Y_flow] = m->point.gate_0 + dq;
    y[Y_head] = 1.0 + dh;
}
