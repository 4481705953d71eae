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
    HfParameters p;
    HfSetpoints s;
    double max_step;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE];
    m->max_step = 0.5 * hf_min(hf_min(p->T1, p->T3), 0.5 * p->T4);
    if (!(p->PMIN < p->PMAX)) {
        hf_repr(p->PMIN, a);
        hf_repr(p->PMAX, b);
        return hf_error(instance, "%s: PMIN = %s pu must be below PMAX = %s pu", HF_LABEL, a, b);
    }
    if (!(p->PMIN <= p->Pm_0 && p->Pm_0 <= p->PMAX)) {
        hf_repr(p->Pm_0, a);
        hf_repr(p->PMIN, b);
        hf_repr(p->PMAX, c);
        return hf_error(instance, "%s: Pm_0 = %s pu must lie within [PMIN, PMAX] = [%s, %s] pu",
                        HF_LABEL, a, b, c);
    }
    return 0;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double speed = u[U_speed], load_ref_change = u[U_load_ref_change];
    double lead_lag = m->p.K * (speed - 1.0);
    (void)instance;
    m->s.Pref = m->p.Pm_0 + lead_lag - load_ref_change;
    x[X_lead_lag] = lead_lag;
    x[X_actuator] = lead_lag;
    x[X_water] = 3.0 * m->p.Pm_0;
    return 0;
}

/* Ieeeg2._demand: the gate demand before the clamp. */
static double demand(const ModelData *m, const double *x, const double *u) {
    return m->s.Pref + u[U_load_ref_change] - x[X_actuator];
}

/* Ieeeg2._gate: the demand clamped to [PMIN, PMAX]. */
static double clamped(const ModelData *m, double value) {
    return hf_min(hf_max(value, m->p.PMIN), m->p.PMAX);
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double d_lead_lag = (p->K * (u[U_speed] - 1.0) - x[X_lead_lag]) / p->T1;
    double governor = x[X_lead_lag] + p->T2 * d_lead_lag;
    double gate = clamped(m, demand(m, x, u));
    dx[X_lead_lag] = d_lead_lag;
    dx[X_actuator] = (governor - x[X_actuator]) / p->T3;
    dx[X_water] = (3.0 * gate - x[X_water]) / (0.5 * p->T4);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double d = demand(m, x, u);
    z[0] = d - m->p.PMAX;
    z[1] = d - m->p.PMIN;
}

double model_step_bound(const ModelData *m, const double *x, const double *u) {
    (void)x;
    (void)u;
    return m->max_step;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double d = demand(m, x, u);
    double gate = clamped(m, d);
    y[Y_mech_power] = x[X_water] - 2.0 * gate;
    y[Y_gate] = gate;
    y[Y_limit_flag] = (d > m->p.PMAX || d < m->p.PMIN) ? HF_DEMAND_BEYOND : 0.0;
}

#include "model_defaults.h"
