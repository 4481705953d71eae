/*
 * WPIDHY, PSS/E's "Woodward PID hydro governor" (CGMES GovHydroWPID; PSS/E's CONs TREG, REG,
 * KP, KI, KD, TA, TB, VELMX, VELMN, GATMX, GATMN, TW, PMAX, PMIN, D, G0, G1, P1, G2, P2, P3):
 * the C mirror of hydrofmu/models/utility/wpidhy.py (Wpidhy):
 *
 *   regulator  TREG dx_r/dt = REG (Pe - Pref - dL) - x_r,  e = x_r - dw     (dw = speed - 1)
 *              (TREG = 0: no lag, e = REG (Pe - Pref - dL) - dw, x_r held)
 *   PID        dI/dt = KI e,  TA dx_d/dt = -(KD'/TA) e - x_d,
 *              c = KP' e + I + x_d + (KD'/TA) e,  TA da/dt = c - a
 *              (KP' = KP - TA KI, KD' = KD - TA KP + TA^2 KI: (KP + KI/s + KD s)/(1 + s TA)^2)
 *   servo      dG/dt = clamp((a - G)/TB, VELMN, VELMX),  gate = clamp(G, GATMN, GATMX)
 *   turbine    Pg = NGV(gate), straight lines through (G0, 0), (G1, P1), (G2, P2), (1, P3)
 *   water      (TW/2) dx_w/dt = 3 Pg - x_w,  Pw = x_w - 2 Pg
 *   power      Pm = clamp(Pw, PMIN, PMAX) - D dw
 *
 * The clamps hold no state (wind-up). Co-simulation: the default RK4 (Model.advance) in
 * sub-steps no longer than 0.5 min(TREG, TA, TB, TW/2) (TREG left out when 0). Model
 * Exchange: the derivatives, and event indicators where they switch (the servo speed at
 * VELMX and VELMN, the servo's state at GATMX and GATMN, the gate at the curve's points G0,
 * G1, G2); nothing to project.
 */
#include <math.h>
#include <stdio.h>

#include "base.h"
#include "config.h"
#include "limits.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;
    double gates[4], powers[4]; /* the curve's points, n_points of them */
    int n_points;
    double kp, kd; /* KP' and KD'/TA */
    double max_step;
};

/* _segment: linear interpolation through the points from one axis to the other, the first
 * and last segments going on beyond the ends. */
static double segment(const ModelData *m, const double *from, const double *to, double value) {
    int i = 1;
    while (i < m->n_points - 1 && value > from[i]) i++;
    return to[i - 1] + (to[i] - to[i - 1]) * (value - from[i - 1]) / (from[i] - from[i - 1]);
}

static double power_at_gate(const ModelData *m, double gate) {
    return segment(m, m->gates, m->powers, gate);
}

static double gate_at_power(const ModelData *m, double power) {
    return segment(m, m->powers, m->gates, power);
}

/* check_operating_point: the gate that holds `power`, or an error naming the limit. */
static int operating_gate(const ModelData *m, double power, const char *where, double *gate,
                          HfInstance *instance) {
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE], d[HF_REPR_SIZE];
    hf_repr(m->p.Pm_0, a);
    if (!(m->p.PMIN <= power && power <= m->p.PMAX)) {
        hf_repr(power, b);
        hf_repr(m->p.PMIN, c);
        hf_repr(m->p.PMAX, d);
        return hf_error(instance, "%s: Pm_0 = %s pu needs a turbine power of %s pu %s, outside "
                        "[PMIN, PMAX] = [%s, %s] pu", HF_LABEL, a, b, where, c, d);
    }
    *gate = gate_at_power(m, power);
    if (!(m->p.GATMN <= *gate && *gate <= m->p.GATMX)) {
        hf_repr(*gate, b);
        hf_repr(m->p.GATMN, c);
        hf_repr(m->p.GATMX, d);
        return hf_error(instance, "%s: Pm_0 = %s pu needs a gate of %s pu %s, outside "
                        "[GATMN, GATMX] = [%s, %s] pu", HF_LABEL, a, b, where, c, d);
    }
    return 0;
}

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE], d[HF_REPR_SIZE], e[HF_REPR_SIZE],
        f[HF_REPR_SIZE];
    double gate, lags;
    int i, rising = 1;
    m->gates[0] = p->G0;
    m->powers[0] = 0.0;
    if (p->G1 == 0.0 && p->P1 == 0.0 && p->G2 == 0.0 && p->P2 == 0.0) {
        m->n_points = 2;
    } else {
        m->n_points = 4;
        m->gates[1] = p->G1;
        m->powers[1] = p->P1;
        m->gates[2] = p->G2;
        m->powers[2] = p->P2;
    }
    m->gates[m->n_points - 1] = 1.0;
    m->powers[m->n_points - 1] = p->P3;
    m->kp = p->KP - p->TA * p->KI;
    m->kd = (p->KD - p->TA * p->KP + p->TA * p->TA * p->KI) / p->TA;
    lags = hf_min(p->TA, hf_min(p->TB, 0.5 * p->TW));
    m->max_step = 0.5 * (p->TREG > 0.0 ? hf_min(p->TREG, lags) : lags);
    if (p->TREG > 0.0 && p->TREG < 0.001) {
        hf_repr(p->TREG, a);
        return hf_error(instance, "%s: TREG = %s s must be 0 (no lag) or at least 0.001 s",
                        HF_LABEL, a);
    }
    if (!(p->GATMN < p->GATMX)) {
        hf_repr(p->GATMN, a);
        hf_repr(p->GATMX, b);
        return hf_error(instance, "%s: GATMN = %s pu must be below GATMX = %s pu", HF_LABEL, a,
                        b);
    }
    if (!(p->PMIN < p->PMAX)) {
        hf_repr(p->PMIN, a);
        hf_repr(p->PMAX, b);
        return hf_error(instance, "%s: PMIN = %s pu must be below PMAX = %s pu", HF_LABEL, a, b);
    }
    for (i = 1; i < m->n_points; i++)
        if (!(m->gates[i - 1] < m->gates[i] && m->powers[i - 1] < m->powers[i])) rising = 0;
    if (!rising) {
        hf_repr(p->G0, a);
        hf_repr(p->G1, b);
        hf_repr(p->P1, c);
        hf_repr(p->G2, d);
        hf_repr(p->P2, e);
        hf_repr(p->P3, f);
        return hf_error(instance, "%s: the gate-power curve must rise: G0 < G1 < G2 < 1 and "
                        "0 < P1 < P2 < P3 (or G1 = P1 = G2 = P2 = 0 for a straight line); got "
                        "G0 = %s, G1 = %s, P1 = %s, G2 = %s, P2 = %s, P3 = %s",
                        HF_LABEL, a, b, c, d, e, f);
    }
    return operating_gate(m, p->Pm_0, "at rated speed", &gate, instance);
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    char where[HF_REPR_SIZE + 16], text[HF_REPR_SIZE];
    double speed = u[U_speed], dw = speed - 1.0, gate;
    if (p->REG == 0.0) {
        if (fabs(dw) > 1e-12)
            return hf_error(instance, "%s: with REG = 0 the initial speed must be 1 pu",
                            HF_LABEL);
        m->s.Pref = u[U_elec_power] - u[U_load_ref_change];
    } else {
        m->s.Pref = u[U_elec_power] - u[U_load_ref_change] - dw / p->REG;
    }
    hf_repr(speed, text);
    snprintf(where, sizeof where, "at speed %s pu", text);
    if (operating_gate(m, p->Pm_0 + p->D * dw, where, &gate, instance) != 0) return -1;
    x[X_regulator] = dw;
    x[X_integral] = gate;
    x[X_derivative] = 0.0;
    x[X_gate_demand] = gate;
    x[X_gate_servo] = gate;
    x[X_water] = 3.0 * power_at_gate(m, gate);
    return 0;
}

/* Wpidhy._servo_speed: the servo's speed before its velocity limits. */
static double servo_speed(const ModelData *m, const double *x) {
    return (x[X_gate_demand] - x[X_gate_servo]) / m->p.TB;
}

/* Wpidhy._gate: the servo's state clamped to [GATMN, GATMX]. */
static double clamped_gate(const ModelData *m, double servo) {
    return hf_min(hf_max(servo, m->p.GATMN), m->p.GATMX);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double droop = p->REG * (u[U_elec_power] - m->s.Pref - u[U_load_ref_change]);
    double e = (p->TREG > 0.0 ? x[X_regulator] : droop) - (u[U_speed] - 1.0);
    double command = m->kp * e + x[X_integral] + x[X_derivative] + m->kd * e;
    double rate = hf_min(hf_max(servo_speed(m, x), p->VELMN), p->VELMX);
    double turbine = power_at_gate(m, clamped_gate(m, x[X_gate_servo]));
    dx[X_regulator] = p->TREG > 0.0 ? (droop - x[X_regulator]) / p->TREG : 0.0;
    dx[X_integral] = p->KI * e;
    dx[X_derivative] = (-m->kd * e - x[X_derivative]) / p->TA;
    dx[X_gate_demand] = (command - x[X_gate_demand]) / p->TA;
    dx[X_gate_servo] = rate;
    dx[X_water] = (3.0 * turbine - x[X_water]) / (0.5 * p->TW);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    const HfParameters *p = &m->p;
    double rate = servo_speed(m, x), gate = clamped_gate(m, x[X_gate_servo]);
    (void)u;
    z[0] = rate - p->VELMX;
    z[1] = rate - p->VELMN;
    z[2] = x[X_gate_servo] - p->GATMX;
    z[3] = x[X_gate_servo] - p->GATMN;
    z[4] = gate - p->G0;
    z[5] = gate - p->G1;
    z[6] = gate - p->G2;
}

double model_step_bound(const ModelData *m, const double *x, const double *u) {
    (void)x;
    (void)u;
    return m->max_step;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    const HfParameters *p = &m->p;
    double servo = x[X_gate_servo], gate = clamped_gate(m, servo);
    double water = x[X_water] - 2.0 * power_at_gate(m, gate);
    y[Y_mech_power] = hf_min(hf_max(water, p->PMIN), p->PMAX) - p->D * (u[U_speed] - 1.0);
    y[Y_gate] = gate;
    y[Y_limit_flag] = (servo > p->GATMX || servo < p->GATMN || water > p->PMAX
                       || water < p->PMIN) ? HF_DEMAND_BEYOND : 0.0;
}

#include "model_defaults.h"
