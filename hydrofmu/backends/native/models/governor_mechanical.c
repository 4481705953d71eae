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
    double Rp, Rt, gate_0;
    HfServo servo; /* Tp, Tg, TR, MXGTOR, MXGTCR, GMAX, GMIN, pilot_limited */
    double max_step;
    double gate_ref; /* setpoint */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    HfServo *s = &m->servo;
    m->Rp = p[P_Rp];
    m->Rt = p[P_Rt];
    m->gate_0 = p[P_gate_0];
    s->Tp = p[P_Tp];
    s->Tg = p[P_Tg];
    s->TR = p[P_TR];
    s->rate_open = p[P_MXGTOR];
    s->rate_close = p[P_MXGTCR];
    s->gate_max = p[P_GMAX];
    s->gate_min = p[P_GMIN];
    if (p[P_pilot_limited] != 0.0 && p[P_pilot_limited] != 1.0) {
        char value[HF_REPR_SIZE];
        hf_repr(p[P_pilot_limited], value);
        return hf_error(instance, "%s: pilot_limited = %s must be 0 (rate limits on the "
                        "gate's velocity) or 1 (on the pilot lag)", HF_LABEL, value);
    }
    s->pilot_limited = p[P_pilot_limited] == 1.0;
    /* RK4 resolves the pilot mode (-1/Tp) and the servo loop (-(Rp + Rt)/Tg) at half their
     * time constants. */
    m->max_step = 0.5 * hf_min(hf_min(s->Tp, s->TR), s->Tg / hf_max(m->Rp + m->Rt, 1e-12));
    return hf_check_gate_limits(instance, s->gate_min, s->gate_max, m->gate_0, "gate_0");
}

void model_release(ModelData *m) { (void)m; }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    (void)instance;
    m->gate_ref = hf_gate_reference(m->gate_0, m->Rp, u[U_speed], u[U_speed_ref],
                                    u[U_load_ref_change]);
    x[X_pilot_velocity] = 0.0;
    x[X_gate_position] = m->gate_0;
    x[X_dashpot_gate] = m->gate_0;
    return 0;
}

void model_setpoints(const ModelData *m, double *s) { s[S_gate_ref] = m->gate_ref; }

void model_restore_setpoints(ModelData *m, const double *s) { m->gate_ref = s[S_gate_ref]; }

HF_NO_MEMORY

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double gate = x[X_gate_position], z = x[X_dashpot_gate];
    double error = (u[U_speed_ref] - u[U_speed])
                   - m->Rp * (gate - m->gate_ref - u[U_load_ref_change]) - m->Rt * (gate - z);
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

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    return hf_rk4_advance(m, model_derivatives, model_limit, HF_N_STATES, x, u, h,
                          m->max_step, instance);
}
