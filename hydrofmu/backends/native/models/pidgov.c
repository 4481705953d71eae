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
    double M, RPERM, TREG, KP, KI, KD, TA, TB, DTURB, G0, G1, P1, G2, P2, P3, GMAX, GMIN, ATW,
        TW, VELMAX, VELMIN, Pm_0;
    double max_step;
    double Pref; /* setpoint */
};

size_t model_data_size(void) { return sizeof(ModelData); }

/* initial_gate: the curve's inverse at Pm_0 (G0 for 0). */
static double initial_gate(const ModelData *m) {
    double power = m->Pm_0;
    if (power <= m->P1) return m->G0 + (m->G1 - m->G0) * power / m->P1;
    if (power <= m->P2) return m->G1 + (m->G2 - m->G1) * (power - m->P1) / (m->P2 - m->P1);
    return m->G2 + (1.0 - m->G2) * (power - m->P2) / (m->P3 - m->P2);
}

/* gate_power: the curve; 0 at and below G0, its last segment continued beyond 1. */
static double gate_power(const ModelData *m, double gate) {
    if (gate <= m->G0) return 0.0;
    if (gate <= m->G1) return m->P1 * (gate - m->G0) / (m->G1 - m->G0);
    if (gate <= m->G2) return m->P1 + (m->P2 - m->P1) * (gate - m->G1) / (m->G2 - m->G1);
    return m->P2 + (m->P3 - m->P2) * (gate - m->G2) / (1.0 - m->G2);
}

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE], what[HF_REPR_SIZE + 64];
    m->M = p[P_M];
    m->RPERM = p[P_RPERM];
    m->TREG = p[P_TREG];
    m->KP = p[P_KP];
    m->KI = p[P_KI];
    m->KD = p[P_KD];
    m->TA = p[P_TA];
    m->TB = p[P_TB];
    m->DTURB = p[P_DTURB];
    m->G0 = p[P_G0];
    m->G1 = p[P_G1];
    m->P1 = p[P_P1];
    m->G2 = p[P_G2];
    m->P2 = p[P_P2];
    m->P3 = p[P_P3];
    m->GMAX = p[P_GMAX];
    m->GMIN = p[P_GMIN];
    m->ATW = p[P_ATW];
    m->TW = p[P_TW];
    m->VELMAX = p[P_VELMAX];
    m->VELMIN = p[P_VELMIN];
    m->Pm_0 = p[P_Pm_0];
    m->max_step = 0.5 * hf_min(hf_min(m->TREG, m->TA), hf_min(m->TB, 0.5 * m->ATW * m->TW));
    if (!(m->M == 0.0 || m->M == 1.0)) {
        hf_repr(m->M, a);
        return hf_error(instance, "%s: M = %s must be 0 (feedback of the electrical power) or "
                        "1 (feedback of the gate)", HF_LABEL, a);
    }
    if (!(0.0 <= m->G0 && m->G0 < m->G1 && m->G1 < m->G2 && m->G2 < 1.0)) {
        hf_repr(m->G0, a);
        hf_repr(m->G1, b);
        hf_repr(m->G2, c);
        return hf_error(instance, "%s: the curve's gates must rise, 0 <= G0 < G1 < G2 < 1; got "
                        "G0 = %s, G1 = %s, G2 = %s pu", HF_LABEL, a, b, c);
    }
    if (!(0.0 < m->P1 && m->P1 < m->P2 && m->P2 < m->P3)) {
        hf_repr(m->P1, a);
        hf_repr(m->P2, b);
        hf_repr(m->P3, c);
        return hf_error(instance, "%s: the curve's powers must rise, 0 < P1 < P2 < P3; got "
                        "P1 = %s, P2 = %s, P3 = %s pu", HF_LABEL, a, b, c);
    }
    hf_repr(m->Pm_0, a);
    if (!(m->Pm_0 >= 0.0))
        return hf_error(instance, "%s: Pm_0 = %s pu must be at least 0 (the curve gives no "
                        "power below G0)", HF_LABEL, a);
    snprintf(what, sizeof what, "the gate that Pm_0 = %s pu needs on the curve", a);
    return hf_check_gate_limits(instance, m->GMIN, m->GMAX, initial_gate(m), what);
}

void model_release(ModelData *m) { (void)m; }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double dw = u[U_speed] - 1.0;
    double gate = initial_gate(m);
    double feedback = m->M != 0.0 ? gate : u[U_elec_power];
    x[X_pi_lag] = gate;
    x[X_gate_demand] = gate;
    x[X_gate_position] = gate;
    x[X_water] = 3.0 * m->Pm_0;
    if (m->RPERM > 0.0) { /* the droop filter carries dw, the PID input is 0 */
        m->Pref = feedback + dw / m->RPERM - u[U_load_ref_change];
        x[X_droop_filter] = dw;
        x[X_integral] = gate;
        x[X_derivative] = 0.0;
        return 0;
    }
    if (dw != 0.0 && m->KI > 0.0)
        return hf_error(instance, "PIDGOV: with RPERM = 0 and KI > 0 the initial speed must be "
                        "1 pu");
    m->Pref = feedback - u[U_load_ref_change]; /* no droop: u = -dw, held by KP alone */
    x[X_droop_filter] = 0.0;
    x[X_integral] = gate + m->KP * dw;
    x[X_derivative] = m->KD / m->TA * dw;
    return 0;
}

void model_setpoints(const ModelData *m, double *s) { s[S_Pref] = m->Pref; }

void model_restore_setpoints(ModelData *m, const double *s) { m->Pref = s[S_Pref]; }

HF_NO_MEMORY

/* Pidgov._rate_demand: the gate rate the servo demands, before its velocity limits. */
static double rate_demand(const ModelData *m, const double *x) {
    return (x[X_gate_demand] - x[X_gate_position]) / m->TB;
}

/* Pidgov._gate: the gate held in [GMIN, GMAX]. */
static double clamped_gate(const ModelData *m, const double *x) {
    return hf_min(hf_max(x[X_gate_position], m->GMIN), m->GMAX);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double gate = x[X_gate_position];
    double feedback = m->M != 0.0 ? gate : u[U_elec_power];
    double error = m->RPERM * (m->Pref + u[U_load_ref_change] - feedback);
    double pid_input = x[X_droop_filter] - (u[U_speed] - 1.0);
    double kd = m->KD / m->TA * pid_input;
    double rate = rate_demand(m, x);
    double power = gate_power(m, clamped_gate(m, x));
    rate = rate > m->VELMAX ? m->VELMAX : rate < m->VELMIN ? m->VELMIN : rate;
    if ((gate >= m->GMAX && rate > 0.0) || (gate <= m->GMIN && rate < 0.0)) rate = 0.0;
    dx[X_droop_filter] = (error - x[X_droop_filter]) / m->TREG;
    dx[X_integral] = m->KI * pid_input;
    dx[X_pi_lag] = (m->KP * pid_input + x[X_integral] - x[X_pi_lag]) / m->TA;
    dx[X_derivative] = -(kd + x[X_derivative]) / m->TA;
    dx[X_gate_demand] = (x[X_pi_lag] + x[X_derivative] + kd - x[X_gate_demand]) / m->TA;
    dx[X_gate_position] = rate;
    dx[X_water] = (3.0 * power - x[X_water]) / (0.5 * m->ATW * m->TW);
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double gate = x[X_gate_position];
    (void)u;
    x[X_gate_position] = clamped_gate(m, x);
    return x[X_gate_position] != gate;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double rate = rate_demand(m, x), gate = x[X_gate_position];
    (void)u;
    z[0] = rate - m->VELMAX;
    z[1] = rate - m->VELMIN;
    z[2] = rate;
    z[3] = gate - m->GMAX;
    z[4] = gate - m->GMIN;
    z[5] = gate - m->G0;
    z[6] = gate - m->G1;
    z[7] = gate - m->G2;
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    return hf_rk4_advance(m, model_derivatives, model_limit, HF_N_STATES, x, u, h,
                          m->max_step, instance);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double gate = clamped_gate(m, x);
    y[Y_mech_power] = x[X_water] - 2.0 * gate_power(m, gate) - m->DTURB * (u[U_speed] - 1.0);
    y[Y_gate] = gate;
    y[Y_limit_flag] = hf_demand_flag(x[X_gate_position], rate_demand(m, x), m->GMIN, m->GMAX);
}
