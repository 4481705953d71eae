/*
 * What the linearised turbines share (hydrofmu/models/conduits/linear_turbine.py; ClassicalLinearTurbine
 * inherits them from LinearTurbine): the open gate to linearise about, and the flow lag of the
 * small-signal model, dq = K dG / (1 + T s) (eqs. 7 and 8).
 */
#ifndef HYDROFMU_LINEAR_TURBINE_H
#define HYDROFMU_LINEAR_TURBINE_H

#include <math.h>

#include "config.h"
#include "hydrofmu_model.h"

/* The initialize() check of both models: a linear model needs an open gate to linearise about
 * (HF_MIN_OPERATING_GATE, MIN_OPERATING_GATE of the Python module). */
static inline int hf_check_operating_gate(HfInstance *instance, double gate) {
    char text[HF_REPR_SIZE], minimum[HF_REPR_SIZE];
    if (gate >= HF_MIN_OPERATING_GATE) return 0;
    hf_repr(gate, text);
    hf_repr(HF_MIN_OPERATING_GATE, minimum);
    return hf_error(instance, "%s: cannot linearise at gate = %s pu; the operating gate must be "
                              ">= %s pu", HF_LABEL, text, minimum);
}

/* The operating point both models linearise about (their setpoints) and the flow lag's gain K
 * and time constant T, which derive from it. */
typedef struct {
    double gate_0, flow_0, head_0, power_0;
    double gain, lag;
} HfOperatingPoint;

/* Model.setpoint_values / restore_setpoints of both models (S_gate_0 ... S_power_0). */
static inline void hf_save_operating_point(const HfOperatingPoint *point, double *s) {
    s[S_gate_0] = point->gate_0;
    s[S_flow_0] = point->flow_0;
    s[S_head_0] = point->head_0;
    s[S_power_0] = point->power_0;
}

static inline void hf_load_operating_point(HfOperatingPoint *point, const double *s) {
    point->gate_0 = s[S_gate_0];
    point->flow_0 = s[S_flow_0];
    point->head_0 = s[S_head_0];
    point->power_0 = s[S_power_0];
}

/* LinearTurbine.derivatives: T d(dq)/dt = K (G - G0) - dq. */
static inline double hf_flow_lag_rate(const HfOperatingPoint *point, double gate, double dq) {
    return (point->gain * (gate - point->gate_0) - dq) / point->lag;
}

/* LinearTurbine.advance: the exact solution of the flow lag over h with the gate held. */
static inline double hf_flow_lag_advance(const HfOperatingPoint *point, double gate, double dq,
                                         double h) {
    double target = point->gain * (gate - point->gate_0);
    return target + (dq - target) * exp(-h / point->lag);
}

/* The functions both linear turbines share, for a ModelData with the operating point in
 * `point` and a setpoints_changed(m) deriving K and T from it (each model's own): setpoints,
 * the flow lag's derivative and its exact advance; no memory, no switches. */
#define HF_LINEAR_TURBINE_FLOW_LAG                                                         \
    void model_setpoints(const ModelData *m, double *s) {                                  \
        hf_save_operating_point(&m->point, s);                                             \
    }                                                                                      \
    void model_restore_setpoints(ModelData *m, const double *s) {                          \
        hf_load_operating_point(&m->point, s);                                             \
        setpoints_changed(m);                                                              \
    }                                                                                      \
    void model_derivatives(const ModelData *m, const double *x, const double *u,           \
                           double *dx) {                                                   \
        dx[X_dq_penstock] = hf_flow_lag_rate(&m->point, u[U_gate], x[X_dq_penstock]);      \
    }                                                                                      \
    int model_advance(ModelData *m, double *x, const double *u, double h,                  \
                      HfInstance *instance) {                                              \
        (void)instance;                                                                    \
        x[X_dq_penstock] = hf_flow_lag_advance(&m->point, u[U_gate], x[X_dq_penstock], h); \
        return 0;                                                                          \
    }                                                                                      \
    HF_NO_MEMORY                                                                           \
    HF_NO_SWITCHES

#endif
