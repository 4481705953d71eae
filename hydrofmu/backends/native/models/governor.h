/*
 * What every governor shares (hydrofmu/models/governors/mechanical.py): the gate limits'
 * constraint and the load reference that holds the initial gate; and Fig. 13's pilot, gate
 * servo and dashpot, which the Fig. 13 governor and PSS/E's IEEEG3 share (servo_rates,
 * servo_limit, servo_event_indicators).
 */
#ifndef HYDROFMU_GOVERNOR_H
#define HYDROFMU_GOVERNOR_H

#include "config.h"
#include "hydrofmu_model.h"
#include "limits.h"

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

/* The servo tuple of servo_rates: Tp, Tg, TR, the rate limits (MXGTOR, MXGTCR or UO, UC),
 * the gate limits (GMAX, GMIN or PMAX, PMIN) and whether the pilot lag itself is held at the
 * rate limits. */
typedef struct {
    double Tp, Tg, TR, rate_open, rate_close, gate_max, gate_min;
    int pilot_limited;
} HfServo;

static inline double hf_servo_rate_clip(const HfServo *s, double v) {
    return v > s->rate_open ? s->rate_open : v < s->rate_close ? s->rate_close : v;
}

/* servo_rates: from the speed error on, dv/dt, dG/dt and dz/dt into dx[0..2]. */
static inline void hf_servo_rates(const HfServo *s, double error, double v, double gate,
                                  double z, double *dx) {
    double rate = hf_servo_rate_clip(s, v);
    double pilot = (error / s->Tg - v) / s->Tp;
    if ((gate >= s->gate_max && rate > 0.0) || (gate <= s->gate_min && rate < 0.0)) rate = 0.0;
    if (s->pilot_limited
        && ((v >= s->rate_open && pilot > 0.0) || (v <= s->rate_close && pilot < 0.0)))
        pilot = 0.0;
    dx[0] = pilot;
    dx[1] = rate;
    dx[2] = (gate - z) / s->TR;
}

/* servo_limit: the pilot velocity (with pilot_limited) and the gate projected onto their
 * limits; nonzero when either moved. */
static inline int hf_servo_limit(const HfServo *s, double *v, double *gate) {
    double held = *gate > s->gate_max ? s->gate_max : *gate < s->gate_min ? s->gate_min : *gate;
    double pilot = s->pilot_limited ? hf_servo_rate_clip(s, *v) : *v;
    int moved = held != *gate || pilot != *v;
    *gate = held;
    *v = pilot;
    return moved;
}

/* servo_event_indicators: the pilot velocity at each rate limit, its reversal while the gate
 * is on a limit, the gate at each limit, into z[0..4]. */
static inline void hf_servo_event_indicators(const HfServo *s, double v, double gate,
                                             double *z) {
    z[0] = v - s->rate_open;
    z[1] = v - s->rate_close;
    z[2] = hf_reversal_on_limit(v, gate, s->gate_min, s->gate_max);
    z[3] = gate - s->gate_max;
    z[4] = gate - s->gate_min;
}

#endif
