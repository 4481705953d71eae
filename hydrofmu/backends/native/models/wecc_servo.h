/*
 * What the WECC hydro governors share (hydrofmu/models/utility/wecc_servo.py: PSLF's gpwscc and
 * g2wscc): the gate servo Kg/(1 + s Tp) within [Velclose, Velopen] and the gate demand within
 * [Pmin, Pmax], both without wind-up, the backlash, the six-point gate-power curve begun by
 * (0, 0) and closed by (1, 1), the turbine (1 + s Aturb Tturb)/(1 + s Bturb Tturb) and
 * Trate/MBASE. A model includes it after its config.h (its parameters Pmax, Pmin, Velopen,
 * Velclose, Kg, Tp, Tturb, Aturb, Bturb, Tt, db1, Eps, db2, Gv1..Pgv6, Trate, MBASE, Pm_0, fnom
 * and its states gate_velocity, gate_servo, gate_position, turbine) and keeps an HfWeccServo.
 */
#ifndef HYDROFMU_WECC_SERVO_H
#define HYDROFMU_WECC_SERVO_H

#include <math.h>

#include "config.h"
#include "hydrofmu_model.h"
#include "limits.h"
#include "pslf.h"

#define HF_WECC_POINTS 8

typedef struct {
    double band, play, taken_up, power_base, gate_0, max_step;
    double near; /* the band on a velocity limit (ONTO_LIMIT of the range) */
    double gates[HF_WECC_POINTS], powers[HF_WECC_POINTS];
    double breaks[6];
    int is_break[6];
    int points;
} HfWeccServo;

/* curve_points: the points up to the last one not (0, 0), (0, 0) before them when Gv1 > 0 and
 * (1, 1) after them when the last gate is below 1; and the interior breakpoints. */
static inline void hf_wecc_set_curve(HfWeccServo *w, const HfParameters *p) {
    const double gate_value[6] = {p->Gv1, p->Gv2, p->Gv3, p->Gv4, p->Gv5, p->Gv6};
    const double power_value[6] = {p->Pgv1, p->Pgv2, p->Pgv3, p->Pgv4, p->Pgv5, p->Pgv6};
    int k, j, used = 0, n = 0;
    for (k = 0; k < 6; k++)
        if (gate_value[k] != 0.0 || power_value[k] != 0.0) used = k + 1;
    if (!used || gate_value[0] > 0.0) {
        w->gates[n] = w->powers[n] = 0.0;
        n++;
    }
    for (k = 0; k < used; k++) {
        w->gates[n] = gate_value[k];
        w->powers[n] = power_value[k];
        n++;
    }
    if (w->gates[n - 1] < 1.0) {
        w->gates[n] = w->powers[n] = 1.0;
        n++;
    }
    w->points = n;
    for (k = 0; k < 6; k++) {
        w->is_break[k] = 0;
        w->breaks[k] = gate_value[k];
        for (j = 1; j < n - 1; j++)
            if (w->gates[j] == gate_value[k]) w->is_break[k] = 1;
    }
}

static inline double hf_wecc_curve_power(const HfWeccServo *w, double gate) {
    return hf_interpolate(w->gates, w->powers, w->points, gate);
}

/* WeccServoParameters.check_servo: the dead bands, the gate limits, the curve rising in gate
 * and not falling in power, Pm_0 not below its lowest power. */
static inline int hf_wecc_check_servo(HfInstance *instance, const HfParameters *p,
                                      HfWeccServo *w) {
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE], d[HF_REPR_SIZE];
    double turbine_base = p->Trate > 0.0 ? p->Trate : p->MBASE;
    int k;
    if (hf_check_dead_bands_and_gate_limits(instance, p->Eps, p->Pmin, p->Pmax)) return -1;
    hf_wecc_set_curve(w, p);
    for (k = 1; k < w->points; k++) {
        if (!(w->gates[k] > w->gates[k - 1] && w->powers[k] >= w->powers[k - 1])) {
            hf_repr(w->gates[k - 1], a);
            hf_repr(w->powers[k - 1], b);
            hf_repr(w->gates[k], c);
            hf_repr(w->powers[k], d);
            return hf_error(instance, "%s: the gate-power curve must rise in gate and not fall "
                            "in power from (%s, %s) to (%s, %s) pu ((0, 0) begins it, (1, 1) "
                            "closes it)", HF_LABEL, a, b, c, d);
        }
    }
    if (!(w->powers[w->points - 1] > w->powers[0]))
        return hf_error(instance, "%s: the gate-power curve gives one power at every gate: "
                        "expected it to rise", HF_LABEL);
    if (!(w->powers[0] <= p->Pm_0 * p->MBASE / turbine_base)) {
        hf_repr(p->Pm_0, a);
        hf_repr(w->powers[0], b);
        return hf_error(instance, "%s: Pm_0 = %s pu is below the curve's lowest power %s pu "
                        "(on Trate)", HF_LABEL, a, b);
    }
    w->band = p->db1 / p->fnom;
    w->play = p->db2 / turbine_base;
    w->taken_up = HF_TAKEN_UP * w->play;
    w->power_base = turbine_base / p->MBASE;
    w->near = HF_ONTO_LIMIT * (p->Velopen - p->Velclose);
    return 0;
}

/* WeccServoParameters.initial_gate and check_initial_gate: the curve's inverse at Pm_0
 * MBASE/Trate on the first segment rising through it (the last continued), within
 * [Pmin, Pmax]. */
static inline int hf_wecc_initial_gate(HfInstance *instance, const HfParameters *p,
                                       HfWeccServo *w) {
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE];
    double power = p->Pm_0 * p->MBASE / (p->Trate > 0.0 ? p->Trate : p->MBASE);
    int k, n = w->points;
    w->gate_0 = NAN;
    for (k = 1; k < n; k++) {
        if (w->powers[k] > w->powers[k - 1] && (power <= w->powers[k] || k == n - 1)) {
            w->gate_0 = w->gates[k - 1] + (w->gates[k] - w->gates[k - 1])
                        * (power - w->powers[k - 1]) / (w->powers[k] - w->powers[k - 1]);
            break;
        }
    }
    hf_repr(p->Pm_0, a);
    if (isnan(w->gate_0)) {
        hf_repr(w->powers[n - 1], b);
        return hf_error(instance, "%s: Pm_0 = %s pu is above the curve's highest power %s pu "
                        "(on Trate), where it no longer rises", HF_LABEL, a, b);
    }
    return hf_check_initial_gate(instance, a, w->gate_0, p->Pmin, p->Pmax);
}

/* The sub-step: half the shortest of the governor's n time constants and the servo's (Tp,
 * Bturb Tturb, 1/Kg) that are above 0. */
static inline void hf_wecc_set_max_step(HfWeccServo *w, const HfParameters *p,
                                        const double *times, int n) {
    double servo[3];
    int k;
    servo[0] = p->Tp;
    servo[1] = p->Bturb * p->Tturb;
    servo[2] = 1.0 / p->Kg;
    w->max_step = INFINITY;
    for (k = 0; k < n; k++)
        if (times[k] > 0.0) w->max_step = hf_min(w->max_step, times[k]);
    for (k = 0; k < 3; k++)
        if (servo[k] > 0.0) w->max_step = hf_min(w->max_step, servo[k]);
    w->max_step = 0.5 * w->max_step;
}

/* WeccGovernor.initialize: the servo's states at rest with the gate gate_0. */
static inline void hf_wecc_initial_state(const HfWeccServo *w, double *x) {
    x[X_gate_velocity] = 0.0;
    x[X_gate_servo] = w->gate_0;
    x[X_gate_position] = w->gate_0;
    x[X_turbine] = hf_wecc_curve_power(w, w->gate_0);
}

/* WeccGovernor._velocity: the lag's state within the velocity limits. */
static inline double hf_wecc_velocity(const HfParameters *p, const double *x) {
    double v = x[X_gate_velocity];
    return v > p->Velopen ? p->Velopen : v < p->Velclose ? p->Velclose : v;
}

/* WeccGovernor.derivatives, the servo's part, from the governor output CV. */
static inline void hf_wecc_derivatives(const HfWeccServo *w, const HfParameters *p,
                                       const double *x, double output, double *dx) {
    double velocity = hf_wecc_velocity(p, x);
    double d_velocity = (p->Kg * (output - x[X_gate_position]) - x[X_gate_velocity]) / p->Tp;
    double servo = x[X_gate_servo], gate = x[X_gate_position], rate = velocity;
    if ((x[X_gate_velocity] >= p->Velopen - w->near && d_velocity > 0.0)
        || (x[X_gate_velocity] <= p->Velclose + w->near && d_velocity < 0.0))
        d_velocity = 0.0;
    if ((servo >= p->Pmax && rate > 0.0) || (servo <= p->Pmin && rate < 0.0)) rate = 0.0;
    dx[X_gate_velocity] = d_velocity;
    dx[X_gate_servo] = rate;
    dx[X_gate_position] = hf_gate_follows(servo, gate, rate, w->play, w->taken_up) ? rate : 0.0;
    dx[X_turbine] = p->Tturb > 0.0 ? (hf_wecc_curve_power(w, gate) - x[X_turbine])
                                     / (p->Bturb * p->Tturb) : 0.0;
}

/* WeccGovernor.limit, from the governor output CV: the velocity within its limits (and on one
 * it is within twice the band w->near of while the lag's input pushes it on), the gate demand
 * within [Pmin, Pmax] and the gate within the play of it; nonzero when one moved. */
static inline int hf_wecc_limit(const HfWeccServo *w, const HfParameters *p, double output,
                                double *x) {
    double demand = p->Kg * (output - x[X_gate_position]), v = x[X_gate_velocity];
    double near = 2.0 * w->near; /* from short of the band's edge */
    double velocity = v > p->Velopen || (v >= p->Velopen - near && demand > v) ? p->Velopen
                      : v < p->Velclose || (v <= p->Velclose + near && demand < v) ? p->Velclose
                      : v;
    double servo = hf_min(hf_max(x[X_gate_servo], p->Pmin), p->Pmax);
    double gate = hf_min(hf_max(x[X_gate_position], servo - w->play), servo + w->play);
    int moved = velocity != x[X_gate_velocity] || servo != x[X_gate_servo]
                || gate != x[X_gate_position];
    x[X_gate_velocity] = velocity;
    x[X_gate_servo] = servo;
    x[X_gate_position] = gate;
    return moved;
}

/* WeccGovernor.event_indicators, from the governor output CV: z[0..14]; each velocity limit
 * one indicator, never 0 while the lag is held on it (the band w->near its edge). */
static inline void hf_wecc_event_indicators(const HfWeccServo *w, const HfParameters *p,
                                            const double *x, double speed, double output,
                                            double *z) {
    double demand = p->Kg * (output - x[X_gate_position]);
    double velocity = hf_wecc_velocity(p, x);
    double servo = x[X_gate_servo], gate = x[X_gate_position], dw = speed - 1.0;
    double v = x[X_gate_velocity];
    int k;
    z[0] = v < p->Velopen - w->near ? p->Velopen - w->near - v : v - demand;
    z[1] = v > p->Velclose + w->near ? v - p->Velclose - w->near : demand - v;
    z[2] = hf_reversal_on_limit(velocity, servo, p->Pmin, p->Pmax);
    z[3] = servo - p->Pmax;
    z[4] = servo - p->Pmin;
    z[5] = w->play > 0.0 ? servo - gate - w->taken_up : 1.0;
    z[6] = w->play > 0.0 ? servo - gate + w->taken_up : 1.0;
    z[7] = w->band > 0.0 ? dw - w->band : 1.0;
    z[8] = w->band > 0.0 ? dw + w->band : 1.0;
    for (k = 0; k < 6; k++) z[9 + k] = w->is_break[k] ? gate - w->breaks[k] : 1.0;
}

/* WeccGovernor.output: mech_power, gate, limit_flag from the states. */
static inline void hf_wecc_output(const HfWeccServo *w, const HfParameters *p, const double *x,
                                  double *y) {
    double power = hf_wecc_curve_power(w, x[X_gate_position]);
    if (p->Tturb > 0.0) power = x[X_turbine] + p->Aturb / p->Bturb * (power - x[X_turbine]);
    y[Y_mech_power] = w->power_base * power;
    y[Y_gate] = x[X_gate_position];
    y[Y_limit_flag] = hf_demand_flag(x[X_gate_servo], hf_wecc_velocity(p, x), p->Pmin,
                                     p->Pmax);
}

#endif
