/*
 * Rotor of the generating unit with an isolated load; the C mirror of
 * hydrofmu/models/machines/rotor.py (RotorIsolatedLoad):
 *
 *   2 H d(speed)/dt = (Pm - Pe) / speed
 *   Pe = breaker (load_0 + load_change) (1 + D_load (speed - 1))
 *
 * load_0 balances the mechanical power at initialisation. advance() is exact while the load
 * does not depend on speed (w^2 grows linearly), RK4 otherwise. Below HF_STALL_SPEED (the
 * state's minimum in the variable table) the unit has stalled: the instance reports it.
 */
#include <math.h>

#include "base.h"
#include "config.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;
};

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double breaker = u[U_breaker];
    (void)instance;
    if (breaker > 0.0)
        m->s.load_0 = u[U_mech_power] / breaker - u[U_load_change];
    else /* starting with the breaker open: no load to balance */
        m->s.load_0 = -u[U_load_change];
    x[X_rotor_speed] = 1.0;
    return 0;
}

static double elec_power(const ModelData *m, double speed, double load_change, double breaker) {
    return breaker * (m->s.load_0 + load_change) * (1.0 + m->p.D_load * (speed - 1.0));
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double speed = x[X_rotor_speed];
    dx[X_rotor_speed] = (u[U_mech_power] - elec_power(m, speed, u[U_load_change], u[U_breaker]))
                        / (2.0 * m->p.H * speed);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double speed = x[X_rotor_speed];
    y[Y_speed] = speed;
    y[Y_elec_power] = elec_power(m, speed, u[U_load_change], u[U_breaker]);
}

static double max_step(const ModelData *m) { return 0.2 * 2.0 * m->p.H / (1.0 + m->p.D_load); }

/* Sub-steps shrink with the speed below 1 pu (the rate grows as 1 / speed), so that RK4
 * reaches HF_STALL_SPEED (the state's minimum: an error) rather than stepping past standstill. */
static double step_bound(const ModelData *m, const double *x) {
    return max_step(m) * hf_min(1.0, hf_max(x[X_rotor_speed], HF_STALL_SPEED));
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double accelerating, squared;
    if (m->p.D_load != 0.0) {
        return hf_rk4_advance(m, model_derivatives, model_limit, HF_N_STATES, x, u, h,
                              step_bound(m, x), instance);
    }
    accelerating = u[U_mech_power] - u[U_breaker] * (m->s.load_0 + u[U_load_change]);
    squared = x[X_rotor_speed] * x[X_rotor_speed] + accelerating * h / m->p.H;
    /* the unit stops within the step (below HF_STALL_SPEED: an error) */
    x[X_rotor_speed] = squared <= 0.0 ? 0.0 : sqrt(squared);
    return 0;
}

#include "model_defaults.h"
