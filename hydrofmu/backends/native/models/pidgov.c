/*
 * PIDGOV, PSS/E's "PID governor" (CGMES GovHydroPID2; PSS/E's ICON M and CONs RPERM, TREG,
 * KP, KI, KD, TA, TB, DTURB, G0, G1, P1, G2, P2, P3, GMAX, GMIN, ATW, TW, VELMAX, VELMIN); the C
 * mirror of hydrofmu/models/utility/pidgov.py (Pidgov):
 *
 *   feedback  F = Pe (M = 0) or G (M = 1)
 *   droop     TREG dx_1/dt = RPERM (Pref + dL - F) - x_1,  u = x_1 - dw   (dw = speed - 1)
 *   PI        dI/dt = KI u,  TA dx_3/dt = KP u + I - x_3
 *   D         TA dx_4/dt = -(KD/TA u + x_4)                    (KD s/(1 + s TA))
 *             TA dx_5/dt = x_3 + x_4 + KD/TA u - x_5
 *   gate      dG/dt = clip((x_5 - G)/TB, VELMIN, VELMAX), G in [GMIN, GMAX] without wind-up
 *   curve     Pg: straight lines through (G0, 0), (G1, P1), (G2, P2), (1, P3)
 *   water     (Tz/2) dx_w/dt = 3 Pg - x_w,  Pm = x_w - 2 Pg - DTURB dw,  Tz = ATW TW
 *
 * Co-simulation: the default RK4 (Model.advance) in sub-steps no longer than
 * 0.5 min(TREG, TA, TB, Tz/2), the gate projected onto [GMIN, GMAX] after each. Model
 * Exchange: the derivatives, event indicators at every switch in them (the velocity limits,
 * the sign of the demanded gate rate, the gate on GMAX/GMIN and on the curve's points G0, G1,
 * G2), and the projection at each event.
 */
#include "base.h"
#include "config.h"
#include "governor.h"
#include "limits.h"

#include <stdio.h>

struct ModelData {
    HfParameters p;
    HfSetpoints s;
    double max_step;
};

/* initial_gate: the curve's inverse at Pm_0 (G0 for 0). */
static double initial_gate(const ModelData *m) {
    const HfParameters *p = &m->p;
    double power = p->Pm_0;
    if (power <= p->P1) return p->G0 + (p->G1 - p->G0) * power / p->P1;
    if (power <= p->P2) return p->G1 + (p->G2 - p->G1) * (power - p->P1) / (p->P2 - p->P1);
    return p->G2 + (1.0 - p->G2) * (power - p->P2) / (p->P3 - p->P2);
}

/* gate_power: the curve; 0 at and below G0, its last segment continued beyond 1. */
static double gate_power(const ModelData *m, double gate) {
    const HfParameters *p = &m->p;
    if (gate <= p->G0) return 0.0;
    if (gate <= p->G1) return p->P1 * (gate - p->G0) / (p->G1 - p->G0);
    if (gate <= p->G2) return p->P1 + (p->P2 - p->P1) * (gate - p->G1) / (p->G2 - p->G1);
    return p->P2 + (p->P3 - p->P2) * (gate - p->G2) / (1.0 - p->G2);
}

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE], what[HF_REPR_SIZE + 64];
    m->max_step = 0.5 * hf_min(hf_min(p->TREG, p->TA), hf_min(p->TB, 0.5 * p->ATW * p->TW));
    if (!(0.0 <= p->G0 && p->G0 < p->G1 && p->G1 < p->G2 && p->G2 < 1.0)) {
        hf_repr(p->G0, a);
        hf_repr(p->G1, b);
        hf_repr(p->G2, c);
        return hf_error(instance, "%s: the curve's gates must rise, 0 <= G0 < G1 < G2 < 1; got "
                        "G0 = %s, G1 = %s, G2 = %s pu", HF_LABEL, a, b, c);
    }
    if (!(0.0 < p->P1 && p->P1 < p->P2 && p->P2 < p->P3)) {
        hf_repr(p->P1, a);
        hf_repr(p->P2, b);
        hf_repr(p->P3, c);
        return hf_error(instance, "%s: the curve's powers must rise, 0 < P1 < P2 < P3; got "
                        "P1 = %s, P2 = %s, P3 = %s pu", HF_LABEL, a, b, c);
    }
    hf_repr(p->Pm_0, a);
    if (!(p->Pm_0 >= 0.0))
        return hf_error(instance, "%s: Pm_0 = %s pu must be at least 0 (the curve gives no "
                        "power below G0)", HF_LABEL, a);
    snprintf(what, sizeof what, "the gate that Pm_0 = %s pu needs on the curve", a);
    return hf_check_gate_limits(instance, p->GMIN, p->GMAX, initial_gate(m), what);
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double dw = u[U_speed] - 1.0;
    double gate = initial_gate(m);
    double feedback = p->M != 0.0 ? gate : u[U_elec_power];
    x[X_pi_lag] = gate;
    x[X_gate_demand] = gate;
    x[X_gate_position] = gate;
    x[X_water] = 3.0 * p->Pm_0;
    if (p->RPERM > 0.0) { /* the droop filter carries dw, the PID input is 0 */
        m->s.Pref = feedback + dw / p->RPERM - u[U_load_ref_change];
        x[X_droop_filter] = dw;
        x[X_integral] = gate;
        x[X_derivative] = 0.0;
        return 0;
    }
    if (dw != 0.0 && p->KI > 0.0)
        return hf_error(instance, "PIDGOV: with RPERM = 0 and KI > 0 the initial speed must be "
                        "1 pu");
    m->s.Pref = feedback - u[U_load_ref_change]; /* no droop: u = -dw, held by KP alone */
    x[X_droop_filter] = 0.0;
    x[X_integral] = gate + p->KP * dw;
    x[X_derivative] = p->KD / p->TA * dw;
    return 0;
}

/* Pidgov._rate_demand: the gate rate the servo demands, before its velocity limits. */
static double rate_demand(const ModelData *m, const double *x) {
    return (x[X_gate_demand] - x[X_gate_position]) / m->p.TB;
}

/* Pidgov._gate: the gate held in [GMIN, GMAX]. */
static double clamped_gate(const ModelData *m, const double *x) {
    return hf_min(hf_max(x[X_gate_position], m->p.GMIN), m->p.GMAX);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double gate = x[X_gate_position];
    double feedback = p->M != 0.0 ? gate : u[U_elec_power];
    double error = p->RPERM * (m->s.Pref + u[U_load_ref_change] - feedback);
    double pid_input = x[X_droop_filter] - (u[U_speed] - 1.0);
    double kd = p->KD / p->TA * pid_input;
    double rate = rate_demand(m, x);
    double power = gate_power(m, clamped_gate(m, x));
    rate = rate > p->VELMAX ? p->VELMAX : rate < p->VELMIN ? p->VELMIN : rate;
    if ((gate >= p->GMAX && rate > 0.0) || (gate <= p->GMIN && rate < 0.0)) rate = 0.0;
    dx[X_droop_filter] = (error - x[X_droop_filter]) / p->TREG;
    dx[X_integral] = p->KI * pid_input;
    dx[X_pi_lag] = (p->KP * pid_input + x[X_integral] - x[X_pi_lag]) / p->TA;
    dx[X_derivative] = -(kd + x[X_derivative]) / p->TA;
    dx[X_gate_demand] = (x[X_pi_lag] + x[X_derivative] + kd - x[X_gate_demand]) / p->TA;
    dx[X_gate_position] = rate;
    dx[X_water] = (3.0 * power - x[X_water]) / (0.5 * p->ATW * p->TW);
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double gate = x[X_gate_position];
    (void)u;
    x[X_gate_position] = clamped_gate(m, x);
    return x[X_gate_position] != gate;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    const HfParameters *p = &m->p;
    double rate = rate_demand(m, x), gate = x[X_gate_position];
    (void)u;
    z[0] = rate - p->VELMAX;
    z[1] = rate - p->VELMIN;
    z[2] = hf_reversal_on_limit(rate, gate, p->GMIN, p->GMAX);
    z[3] = gate - p->GMAX;
    z[4] = gate - p->GMIN;
    z[5] = gate - p->G0;
    z[6] = gate - p->G1;
    z[7] = gate - p->G2;
}

double model_step_bound(const ModelData *m, const double *x, const double *u) {
    (void)x;
    (void)u;
    return m->max_step;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double gate = clamped_gate(m, x);
    y[Y_mech_power] = x[X_water] - 2.0 * gate_power(m, gate) - m->p.DTURB * (u[U_speed] - 1.0);
    y[Y_gate] = gate;
    y[Y_limit_flag] = hf_demand_flag(x[X_gate_position], rate_demand(m, x), m->p.GMIN, m->p.GMAX);
}

#include "model_defaults.h"
