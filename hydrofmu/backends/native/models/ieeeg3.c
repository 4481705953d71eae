/*
 * IEEEG3, PSS/E's "IEEE type 3 speed-governing model" (PSS/E's CONs TG, TP, UO, UC, PMAX,
 * PMIN, SIGMA, DELTA, TR, TW, A11, A13, A21, A23): a governor and its linearised turbine as
 * one unit; the C mirror of hydrofmu/models/utility/ieeeg3.py (Ieeeg3):
 *
 *   error   e = Pref + dL - dw - SIGMA G - DELTA (G - z)              (dw = speed - 1)
 *   pilot   TP dv/dt = e / TG - v, v held inside [UC, UO]
 *   gate    dG/dt = v, zero while on PMIN/PMAX pushing out
 *   dashpot TR dz/dt = G - z
 *   flow    A11 TW dq/dt = A13 G - q
 *   power   Pm = A23 G + A21 dh,  dh = -(A13 G - q) / A11
 *
 * The governor's part is the Fig. 13 governor's (governor.h: hf_servo_rates), the turbine's
 * turbine_ieeeg3's (ieeeg3_turbine.h). Co-simulation: RK4 sub-steps no longer than
 * 0.5 min(TP, TR, TG/(SIGMA + DELTA), A11 TW), the pilot and the gate projected onto their
 * limits after each. Model Exchange: the same derivatives; event indicators at every switch
 * in them (the rate limits, the gate limits, the sign of the rate), and the same projection
 * at each event.
 */
#include "base.h"
#include "config.h"
#include "governor.h"
#include "ieeeg3_turbine.h"
#include "limits.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;
    HfServo servo; /* TP, TG, TR, UO, UC, PMAX, PMIN, the pilot lag held at UO/UC */
    HfIeeeg3Turbine turbine;
    double max_step;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    char a[HF_REPR_SIZE], b[HF_REPR_SIZE], c[HF_REPR_SIZE];
    HfServo *s = &m->servo;
    double gate;
    s->Tp = p->TP;
    s->Tg = p->TG;
    s->TR = p->TR;
    s->rate_open = p->UO;
    s->rate_close = p->UC;
    s->gate_max = p->PMAX;
    s->gate_min = p->PMIN;
    s->pilot_limited = 1;
    hf_ieeeg3_turbine_setup(&m->turbine, p);
    /* RK4 resolves the pilot mode (-1/TP), the servo loop (-(SIGMA + DELTA)/TG) and the flow
     * lag (-1/(A11 TW)) at half their time constants. */
    m->max_step = 0.5 * hf_min(hf_min(hf_min(s->Tp, s->TR),
                                      s->Tg / hf_max(p->SIGMA + p->DELTA, 1e-12)),
                               m->turbine.lag);
    if (!(s->gate_min < s->gate_max)) {
        hf_repr(s->gate_min, a);
        hf_repr(s->gate_max, b);
        return hf_error(instance, "%s: PMIN = %s pu must be below PMAX = %s pu", HF_LABEL, a, b);
    }
    gate = p->Pm_0 / m->turbine.A23;
    if (!(s->gate_min <= gate && gate <= s->gate_max)) {
        hf_repr(p->Pm_0, a);
        hf_repr(s->gate_min, b);
        hf_repr(s->gate_max, c);
        return hf_error(instance, "%s: the gate that Pm_0 = %s pu needs, Pm_0/A23 = %.6g pu, "
                        "must lie within [PMIN, PMAX] = [%s, %s] pu", HF_LABEL, a, gate, b, c);
    }
    return 0;
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double gate = m->p.Pm_0 / m->turbine.A23;
    (void)instance;
    m->s.Pref = m->p.SIGMA * gate + (u[U_speed] - 1.0) - u[U_load_ref_change];
    x[X_pilot_velocity] = 0.0;
    x[X_gate_position] = gate;
    x[X_dashpot_gate] = gate;
    x[X_q_penstock] = m->turbine.A13 * gate;
    return 0;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double gate = x[X_gate_position], z = x[X_dashpot_gate];
    double error = m->s.Pref + u[U_load_ref_change] - (u[U_speed] - 1.0) - m->p.SIGMA * gate
                   - m->p.DELTA * (gate - z);
    /* the pilot velocity, the gate and the dashpot state, in that order */
    hf_servo_rates(&m->servo, error, x[X_pilot_velocity], gate, z, dx + X_pilot_velocity);
    dx[X_q_penstock] = hf_ieeeg3_flow_rate(&m->turbine, gate, x[X_q_penstock]);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    (void)u;
    hf_servo_event_indicators(&m->servo, x[X_pilot_velocity], x[X_gate_position], z);
}

int model_limit(const ModelData *m, double *x, const double *u) {
    (void)u;
    return hf_servo_limit(&m->servo, &x[X_pilot_velocity], &x[X_gate_position]);
}

double model_step_bound(const ModelData *m, const double *x, const double *u) {
    (void)x;
    (void)u;
    return m->max_step;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double gate = x[X_gate_position], head;
    (void)u;
    y[Y_mech_power] = hf_ieeeg3_power_and_head(&m->turbine, gate, x[X_q_penstock], &head);
    y[Y_gate] = gate;
    y[Y_limit_flag] = hf_demand_flag(gate, x[X_pilot_velocity], m->servo.gate_min,
                                     m->servo.gate_max);
    y[Y_flow] = x[X_q_penstock];
}

#include "model_defaults.h"
