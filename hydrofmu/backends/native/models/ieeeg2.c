/*
 * IEEEG2, PSS/E's "IEEE type 2 speed-governing model" (CGMES GovHydroIEEE0; PSS/E's CONs K,
 * T1, T2, T3, PMAX, PMIN, T4): a linear governor-turbine; the C mirror of
 * hydrofmu/models/utility/ieeeg2.py (Ieeeg2):
 *
 *   lead-lag   T1 dx_1/dt = K dw - x_1,  y_1 = x_1 + T2 dx_1/dt       (dw = speed - 1)
 *   actuator   T3 dy/dt = y_1 - y
 *   limit      G = clamp(Pref + dL - y, PMIN, PMAX)  (a plain clamp: no state is limited)
 *   water      (T4/2) dx_w/dt = 3 G - x_w,  Pm = x_w - 2 G
 *
 * Co-simulation: the default RK4 (Model.advance) in sub-steps no longer than
 * 0.5 min(T1, T3, T4/2). Model Exchange: the derivatives, and event indicators where the clamp
 * switches (the demand at PMAX and at PMIN); nothing to project.
 */
#include "base.h"
#include "config.h"
#include "limits.h"

struct ModelData {
    double K, T1, T2, T3, PMAX, PMIN, T4, Pm_0;
    double max_step;
    double Pref; /* setpoint */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE];
    m->K = p[P_K];
    m->T1 = p[P_T1];
    m->T2 = p[P_T2];
    m->T3 = p[P_T3];
    m->PMAX = p[P_PMAX];
    m->PMIN = p[P_PMIN];
    m->T4 = p[P_T4];
    m->Pm_0 = p[P_Pm_0];
    m->max_step = 0.5 * hf_min(hf_min(m->T1, m->T3), 0.5 * m->T4);
    if (!(m->PMIN < m->PMAX)) {
        hf_repr(m->PMIN, a);
        hf_repr(m->PMAX, b);
        return hf_error(instance, "%s: PMIN = %s pu must be below PMAX = %s pu", HF_LABEL, a, b);
    }
    if (!(m->PMIN <= m->Pm_0 && m->Pm_0 <= m->PMAX)) {
        hf_repr(m->Pm_0, a);
        hf_repr(m->PMIN, b);
        hf_repr(m->PMAX, c);
        return hf_error(instance, "%s: Pm_0 = %s pu must lie within [PMIN, PMAX] = [%s, %s] pu",
                        HF_LABEL, a, b, c);
    }
    return 0;
}

void model_release(ModelData *m) { (void)m; }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double speed = u[U_speed], load_ref_change = u[U_load_ref_change];
    double lead_lag = m->K * (speed - 1.0);
    (void)instance;
    m->Pref = m->Pm_0 + lead_lag - load_ref_change;
    x[X_lead_lag] = lead_lag;
    x[X_actuator] = lead_lag;
    x[X_water] = 3.0 * m->Pm_0;
    return 0;
}

void model_setpoints(const ModelData *m, double *s) { s[S_Pref] = m->Pref; }

void model_restore_setpoints(ModelData *m, const double *s) { m->Pref = s[S_Pref]; }

HF_NO_MEMORY

/* Ieeeg2._demand: the gate demand before the clamp. */
static double demand(const ModelData *m, const double *x, const double *u) {
    return m->Pref + u[U_load_ref_change] - x[X_actuator];
}

/* Ieeeg2._gate: the demand clamped to [PMIN, PMAX]. */
static double clamped(const ModelData *m, double value) {
    return hf_min(hf_max(value, m->PMIN), m->PMAX);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double d_lead_lag = (m->K * (u[U_speed] - 1.0) - x[X_lead_lag]) / m->T1;
    double governor = x[X_lead_lag] + m->T2 * d_lead_lag;
    double gate = clamped(m, demand(m, x, u));
    dx[X_lead_lag] = d_lead_lag;
    dx[X_actuator] = (governor - x[X_actuator]) / m->T3;
    dx[X_water] = (3.0 * gate - x[X_water]) / (0.5 * m->T4);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double d = demand(m, x, u);
    z[0] = d - m->PMAX;
    z[1] = d - m->PMIN;
}

HF_NOTHING_TO_PROJECT

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    return hf_rk4_advance(m, model_derivatives, model_limit, HF_N_STATES, x, u, h,
                          m->max_step, instance);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double d = demand(m, x, u);
    double gate = clamped(m, d);
    y[Y_mech_power] = x[X_water] - 2.0 * gate;
    y[Y_gate] = gate;
    y[Y_limit_flag] = (d > m->PMAX || d < m->PMIN) ? HF_DEMAND_BEYOND : 0.0;
}
