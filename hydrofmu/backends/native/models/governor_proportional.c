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
    double K, GMAX, GMIN, gate_0;
    double gate_ref; /* setpoint */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    m->K = p[P_K];
    m->GMAX = p[P_GMAX];
    m->GMIN = p[P_GMIN];
    m->gate_0 = p[P_gate_0];
    return hf_check_gate_limits(instance, m->GMIN, m->GMAX, m->gate_0, "gate_0");
}

void model_release(ModelData *m) { (void)m; }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    (void)x;
    (void)instance;
    m->gate_ref = m->gate_0 - m->K * (u[U_speed_ref] - u[U_speed]) - u[U_load_ref_change];
    return 0;
}

void model_setpoints(const ModelData *m, double *s) { s[S_gate_ref] = m->gate_ref; }

void model_restore_setpoints(ModelData *m, const double *s) { m->gate_ref = s[S_gate_ref]; }

HF_NO_MEMORY

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    (void)m;
    (void)x;
    (void)u;
    (void)dx;
}

/* The gate demand's limits: no switch in the (empty) derivatives, but where the gate output
 * stops following the demand and limit_flag, a discrete output, changes. Nothing to project. */
void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double demand = m->gate_ref + m->K * (u[U_speed_ref] - u[U_speed]) + u[U_load_ref_change];
    (void)x;
    z[0] = demand - m->GMAX;
    z[1] = demand - m->GMIN;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    (void)m;
    (void)x;
    (void)u;
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    double demand = m->gate_ref + m->K * (u[U_speed_ref] - u[U_speed]) + u[U_load_ref_change];
    double gate = hf_min(hf_max(demand, m->GMIN), m->GMAX);
    (void)x;
    y[Y_gate] = gate;
    y[Y_limit_flag] = hf_demand_flag(gate, demand - gate, m->GMIN, m->GMAX);
}

/* The default Model.advance has no states to integrate: nothing changes. */
int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    (void)m;
    (void)x;
    (void)u;
    (void)h;
    (void)instance;
    return 0;
}
