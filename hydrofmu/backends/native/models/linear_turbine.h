/*
 * What the linearised turbines share (hydrofmu/models/conduits/linear_turbine.py;
 * ClassicalLinearTurbine inherits them from LinearTurbine): the open gate to linearise about,
 * and the flow lag of the small-signal model, dq = K dG / (1 + T s) (eqs. 7 and 8).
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

/* The flow lag both models linearise to, from their operating point (the setpoints gate_0,
 * flow_0, head_0, power_0): its gain K and time constant T. */
typedef struct {
    double gain, lag;
} HfFlowLag;

/* LinearTurbine.derivatives: T d(dq)/dt = K (G - G0) - dq. */
static inline double hf_flow_lag_rate(const HfFlowLag *f, double gate, double gate_0,
                                      double dq) {
    return (f->gain * (gate - gate_0) - dq) / f->lag;
}

/* LinearTurbine.advance: the exact solution of the flow lag over h with the gate held. */
static inline double hf_flow_lag_advance(const HfFlowLag *f, double gate, double gate_0,
                                         double dq, double h) {
    double target = f->gain * (gate - gate_0);
    return target + (dq - target) * exp(-h / f->lag);
}

#endif
