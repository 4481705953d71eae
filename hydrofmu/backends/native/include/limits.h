/*
 * Physical limits a model reports, not hides (hydrofmu/models/limits.py): the bits of the
 * limit_flag output. The bit values and meanings come from config.h (HF_TANK_EMPTY, ...),
 * written from the Python module.
 */
#ifndef HYDROFMU_LIMITS_H
#define HYDROFMU_LIMITS_H

#include "config.h"

/* demand_flag: DEMAND_BEYOND when the gate sits on a limit and the demand pushes further out. */
static inline double hf_demand_flag(double gate, double push, double low, double high) {
    return ((gate >= high && push > 0.0) || (gate <= low && push < 0.0)) ? HF_DEMAND_BEYOND
                                                                         : 0.0;
}

/* reversal_on_limit: the event indicator of a switch that acts only while `value` sits on a
 * limit and `push` drives it further out: push on the upper limit, -push on the lower, 1.0
 * between them (no indicator at zero at a steady state off the limits). */
static inline double hf_reversal_on_limit(double push, double value, double low, double high) {
    if (value >= high) return push;
    if (value <= low) return -push;
    return 1.0;
}

/* limit_flag for a head and a gate (no tank). */
static inline double hf_limit_flag(double head, double gate) {
    double flag = head < 0.0 ? HF_NEGATIVE_HEAD : 0.0;
    if (!(0.0 <= gate && gate <= 1.0)) flag += HF_GATE_OUTSIDE;
    return flag;
}

/* limit_flag for a tank level between bottom and top, a head and a gate. */
static inline double hf_limit_flag_tank(double level, double head, double bottom, double top,
                                        double gate) {
    double flag = hf_limit_flag(head, gate);
    flag += level < bottom ? HF_TANK_EMPTY : level > top ? HF_TANK_OVERFLOW : 0.0;
    return flag;
}

#endif
