/*
 * Mechanical-hydraulic governor with transient droop (the paper's Fig. 13, sec. 3.1); the C
 * mirror of hydrofmu/models/governors/mechanical.py (MechanicalHydraulicGovernor):
 *
 *   error   e = (speed_ref - speed) - Rp (G - G_ref - dG_ref) - Rt (G - z)
 *   pilot   Tp dv/dt = e / Tg - v; with pilot_limited, v held inside [MXGTCR, MXGTOR]
 *   gate    dG/dt = min(max(v, MXGTCR), MXGTOR), zero while on GMIN/GMAX pushing out
 *   dashpot TR dz/dt = G - z
 *
 * Co-simulation: RK4 sub-steps, the gate (and with pilot_limited the pilot) projected onto
 * its limits after each. Model Exchange:
 * the same derivatives; event indicators at every switch in them (the rate limits, the gate
 * limits, the sign of the rate), and the same projection at each event.
 */
#include "base.h"
#include "config.h"
#include "governor.h"
#include "limits.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;
    HfServo servo; /* Tp, Tg, TR, MXGTOR, MXGTCR, GMAX, GMIN, pilot_limited */
    double max_step;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    HfServo *s = &m->servo;
    s->Tp = p->Tp;
    s->Tg = p->Tg;
    s->TR = p->TR;
    s->rate_open = p->MXGTOR;
    s->rate_close = p->MXGTCR;
    s->gate_max = p->GMAX;
    s->gate_min = p->GMIN;
    s->pilot_limited = p->pilot_limited == 1.0;
    /* RK4 resolves the pilot mode (-1/Tp) and the servo loop (-(Rp + Rt)/Tg) at half their
     * time constants. */
    m->max_step = 0.5 * hf_min(hf_min(s->Tp, s->TR), s->Tg / hf_max(p->Rp + p->Rt, 1e-12));
    return hf_check_gate_limits(instance, s->gate_min, s->gate_max, p->gate_0, "gate_0");
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    (void)instance;
    m->s.gate_ref = hf_gate_reference(p->gate_0, p->Rp, u[U_speed], u[U_speed_ref],
                                    u[U_load_ref_change]);
    x[X_pilot_velocity] = 0.0;
    x[X_gate_position] = p->gate_0;
    x[X_dashpot_gate] = p->gate_0;
    return 0;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double gate = x[X_gate_position], z = x[X_dashpot_gate];
    double error = (u[U_speed_ref] - u[U_speed])
                   - m->p.Rp * (gate - m->s.gate_ref - u[U_load_ref_change]) - m->p.Rt * (gate - z);
    /* the pilot velocity, the gate and the dashpot state, in that order */
    hf_servo_rates(&m->servo, error, x[X_pilot_velocity], gate, z, dx + X_pilot_velocity);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    (void)u;
    hf_servo_event_indicators(&m->servo, x[X_pilot_velocity], x[X_gate_position], z);
}

int model_limit(const ModelData *m, double *x, const double *u) {
    (void)u;
    return hf_servo_limit(&m->servo, &x[X_pilot_velocity], &x[X_gate_position]);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    (void)u;
    y[Y_gate] = x[X_gate_position];
    y[Y_limit_flag] = hf_demand_flag(x[X_gate_position], x[X_pilot_velocity],
                                     m->servo.gate_min, m->servo.gate_max);
}

double model_step_bound(const ModelData *m, const double *x, const double *u) {
    (void)x;
    (void)u;
    return m->max_step;
}

#include "model_defaults.h"
