/*
 * What every governor shares (hydrofmu/models/governor.py): the gate limits' constraint and
 * the load reference that holds the initial gate.
 */
#ifndef HYDROFMU_GOVERNOR_H
#define HYDROFMU_GOVERNOR_H

#include "config.h"
#include "hydrofmu_model.h"

/* check_gate_limits: GMIN < GMAX, and the initial gate (named `what`) between them. */
static inline int hf_check_gate_limits(HfInstance *instance, double gmin, double gmax,
                                       double gate, const char *what) {
    char low[HF_REPR_SIZE], high[HF_REPR_SIZE];
    hf_repr(gmin, low);
    hf_repr(gmax, high);
    if (!(gmin < gmax))
        return hf_error(instance, "%s: GMIN = %s pu must be below GMAX = %s pu", HF_LABEL, low,
                        high);
    if (!(gmin <= gate && gate <= gmax))
        return hf_error(instance, "%s: %s = %.6g pu must lie within [GMIN, GMAX] = [%s, %s] pu",
                        HF_LABEL, what, gate, low, high);
    return 0;
}

/* gate_reference: the load reference (gate at reference speed) that holds gate_0. */
static inline double hf_gate_reference(double gate_0, double Rp, double speed, double speed_ref,
                                       double load_ref_change) {
    double offset = Rp > 0.0 ? (speed_ref - speed) / Rp : 0.0;
    return gate_0 - offset - load_ref_change;
}

#endif
