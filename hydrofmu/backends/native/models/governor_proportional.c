/*
 * Proportional governor (the paper's Fig. 10, sec. 3.0): dG = -K dw; the C mirror of
 * hydrofmu/models/governors/proportional.py (ProportionalGovernor):
 *
 *   demand  G_d = G_ref + K (speed_ref - speed) + load_ref_change
 *   gate    G = min(max(G_d, GMIN), GMAX)
 *
 * No dynamics and no states: the gate follows the inputs at once (direct feedthrough), and
 * there is nothing to integrate. Model Exchange (no states): event indicators where the demand
 * reaches GMAX or GMIN, so that limit_flag changes at events.
 */
#include "base.h"
#include "config.h"
#include "governor.h"
#include "limits.h"

struct ModelData {
    HfParameters p;
    HfSetpoints s;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    return hf_check_gate_limits(instance, p->GMIN, p->GMAX, p->gate_0, "gate_0");
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    (void)x;
    (void)instance;
    m->s.gate_ref = m->p.gate_0 - m->p.K * (u[U_speed_ref] - u[U_speed]) - u[U_load_ref_change];
    return 0;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    (void)m;
    (void)x;
    (void)u;
    (void)dx;
}

/* The gate demand's limits: no switch in the (empty) derivatives, but where the gate output
 * stops following the demand and limit_flag, a discrete output, changes. Nothing to project. */
void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double demand = m->s.gate_ref + m->p.K * (u[U_speed_ref] - u[U_speed]) + u[U_load_ref_change];
    (void)x;
    z[0] = demand - m->p.GMAX;
    z[1] = demand - m->p.GMIN;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    const HfParameters *p = &m->p;
    double demand = m->s.gate_ref + p->K * (u[U_speed_ref] - u[U_speed]) + u[U_load_ref_change];
    double gate = hf_min(hf_max(demand, p->GMIN), p->GMAX);
    (void)x;
    y[Y_gate] = gate;
    y[Y_limit_flag] = hf_demand_flag(gate, demand - gate, p->GMIN, p->GMAX);
}

#include "model_defaults.h"
