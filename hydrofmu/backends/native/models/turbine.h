/*
 * What every turbine shares (hydrofmu/models/conduits/turbine.py): the closed-gate guard and
 * the flow that reaches the runner through the relief valve and the jet deflector (eqs. 22-23).
 */
#ifndef HYDROFMU_TURBINE_H
#define HYDROFMU_TURBINE_H

#include "config.h"

/* runner_flow: the gate's share of the penstock flow (eq. 22), reduced by the jet deflector
 * (eq. 23). */
static inline double hf_runner_flow(double penstock_flow, double gate, double relief,
                                    double deflector) {
    double deflected;
    if (gate <= HF_GATE_CLOSED) return 0.0;
    deflected = deflector / gate;
    return penstock_flow * gate / (gate + relief) * (deflected < 1.0 ? deflected : 1.0);
}

#endif
