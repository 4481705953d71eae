/*
 * IEEEG3's turbine, which the turbine turbine_ieeeg3 and the unit ieeeg3 share
 * (hydrofmu/models/utility/ieeeg3_turbine.py: flow_rate, power_and_head):
 *
 *   flow    A11 TW dq/dt = A13 G - q
 *   head    h = 1 + dh,  dh = -(A13 G - q) / A11
 *   power   Pm = A23 G + A21 dh
 *
 * Both models name the coefficients alike (TW, A11, A13, A21, A23 of their HfParameters).
 */
#ifndef HYDROFMU_IEEEG3_TURBINE_H
#define HYDROFMU_IEEEG3_TURBINE_H

#include "config.h"

typedef struct {
    double TW, A11, A13, A21, A23;
    double lag; /* the flow lag's time constant A11 TW [s] */
} HfIeeeg3Turbine;

static inline void hf_ieeeg3_turbine_setup(HfIeeeg3Turbine *t, const HfParameters *p) {
    t->TW = p->TW;
    t->A11 = p->A11;
    t->A13 = p->A13;
    t->A21 = p->A21;
    t->A23 = p->A23;
    t->lag = t->A11 * t->TW;
}

/* flow_rate: dq/dt of the flow lag. */
static inline double hf_ieeeg3_flow_rate(const HfIeeeg3Turbine *t, double gate, double q) {
    return (t->A13 * gate - q) / t->lag;
}

/* power_and_head: the power, and the head into *head. */
static inline double hf_ieeeg3_power_and_head(const HfIeeeg3Turbine *t, double gate, double q,
                                              double *head) {
    double dh = -(t->A13 * gate - q) / t->A11;
    *head = 1.0 + dh;
    return t->A23 * gate + t->A21 * dh;
}

#endif
