/*
 * Several inelastic penstocks and turbines supplied from one inelastic tunnel (the paper's
 * Figs. 7-8, sec. 2.6); the C mirror of hydrofmu/models/conduits/penstocks.py
 * (InelasticPenstocks and what it takes from _Penstocks), one file for every number of units N
 * (the FMU's ports fix it: N = HF_N_INPUTS / 2). Per unit, in one unit's flow base, Q = sum q_i:
 *
 *   tunnel     Tw_t dQ/dt = 1 - h_m - f_t Q|Q|
 *   penstocks  Tw_i dq_i/dt = h_m - h_i - f_i q_i|q_i|,  h_i = (q_i / G_i)^2
 *   power      Pm_i = At h_i (q_i - q_nl) - D G_i dw_i
 *
 * The manifold head eliminated: M dq/dt = r with M = diag(Tw_i) + Tw_t 1 1^T, solved in O(N)
 * (Sherman-Morrison); M^-1 holds the self and mutual starting times (the setpoints). Below
 * G_quasi_steady a unit's penstock flow is solved as steady state at the current manifold head
 * (sec. 4.4): its derivative is zero and the projection (model_limit) sets it, after every RK4
 * sub-step in co-simulation and at every event in Model Exchange, where each gate crossing
 * G_quasi_steady is an event indicator.
 *
 * The variables of unit i (0-based) are at fixed strides from those of unit 1 (checked below):
 * gate u[U_gate_1 + 2 i], speed u[U_speed_1 + 2 i], outputs y[Y_mech_power_1 + 3 i] etc., flow
 * x[X_q_penstock_1 + i], M^-1 s[S_M_inverse_1_1 + N i + j].
 */
#include <math.h>

#include "base.h"
#include "config.h"
#include "limits.h"

#define N_UNITS (HF_N_INPUTS / 2)

#if HF_N_INPUTS != 2 * N_UNITS || HF_N_STATES != N_UNITS || HF_N_OUTPUTS != 3 * N_UNITS + 3 \
    || HF_N_SETPOINTS != N_UNITS * N_UNITS || HF_N_EVENT_INDICATORS != N_UNITS
#error "penstocks_inelastic.c: the ports are not those of N units (penstock_family)"
#endif
#ifdef U_gate_2
#if U_gate_2 != U_gate_1 + 2 || U_speed_2 != U_speed_1 + 2 \
    || Y_mech_power_2 != Y_mech_power_1 + 3 || Y_flow_2 != Y_flow_1 + 3 \
    || Y_head_2 != Y_head_1 + 3 || X_q_penstock_2 != X_q_penstock_1 + 1                    \
    || S_M_inverse_1_2 != S_M_inverse_1_1 + 1 || S_M_inverse_2_1 != S_M_inverse_1_1 + N_UNITS
#error "penstocks_inelastic.c: the units' variables are not at the strides this file reads"
#endif
#endif

struct ModelData {
    HfParameters p;
    double M_inverse[N_UNITS * N_UNITS]; /* setpoints, from the parameters */
};

static double gate_of(const double *u, int i) { return u[U_gate_1 + 2 * i]; }

static double speed_of(const double *u, int i) { return u[U_speed_1 + 2 * i]; }

/* starting_times: the self and mutual starting times, the inverse of M (Fig. 8) [1/s]. */
static void starting_times(ModelData *m) {
    const HfParameters *p = &m->p;
    double inverse_sum = 0.0, y;
    int i, j;
    for (i = 0; i < N_UNITS; i++) inverse_sum += 1.0 / p->Tw[i];
    y = 1.0 + p->Tw_t * inverse_sum;
    for (i = 0; i < N_UNITS; i++)
        for (j = 0; j < N_UNITS; j++)
            m->M_inverse[N_UNITS * i + j] = (i == j ? 1.0 / p->Tw[i] : 0.0)
                                            - p->Tw_t / (p->Tw[i] * p->Tw[j] * y);
}

int model_setup(ModelData *m, HfInstance *instance) {
    (void)instance;
    starting_times(m);
    return 0;
}

/* _steady_flows: h_m = 1 - f_t Q^2 = q_i^2 (1/G_i^2 + f_i), solved for h_m. */
int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double scales[N_UNITS], s = 0.0, h_m;
    int i;
    (void)instance;
    for (i = 0; i < N_UNITS; i++)
        scales[i] = 1.0 / sqrt(1.0 / pow(hf_max(gate_of(u, i), HF_GATE_CLOSED), 2.0) + m->p.f[i]);
    for (i = 0; i < N_UNITS; i++) s += scales[i]; /* Q = s sqrt(h_m): h_m (1 + f_t s^2) = 1 */
    h_m = 1.0 / (1.0 + m->p.f_t * s * s);
    for (i = 0; i < N_UNITS; i++) x[X_q_penstock_1 + i] = scales[i] * sqrt(h_m);
    return 0;
}

void model_setpoints(const ModelData *m, double *s) {
    int k;
    for (k = 0; k < N_UNITS * N_UNITS; k++) s[S_M_inverse_1_1 + k] = m->M_inverse[k];
}

/* The starting times follow from the parameters; nothing to restore. */
void model_restore_setpoints(ModelData *m, const double *s) {
    (void)m;
    (void)s;
}

/* _accelerations: the manifold head, and dq/dt into rates (unless NULL), from M dq/dt = r
 * (Sherman-Morrison, O(N)). */
static double accelerations(const ModelData *m, const double *x, const double *u,
                            double *rates) {
    double total = 0.0, base, r[N_UNITS], s = 0.0, inverse_sum = 0.0, y, total_rate;
    int quasi[N_UNITS], i;
    for (i = 0; i < N_UNITS; i++) total += x[X_q_penstock_1 + i];
    base = 1.0 - m->p.f_t * total * fabs(total);
    for (i = 0; i < N_UNITS; i++) {
        double q = x[X_q_penstock_1 + i], g = hf_max(gate_of(u, i), HF_GATE_CLOSED);
        r[i] = base - pow(q / g, 2.0) - m->p.f[i] * q * fabs(q);
    }
    for (i = 0; i < N_UNITS; i++) quasi[i] = gate_of(u, i) < m->p.G_quasi_steady;
    for (i = 0; i < N_UNITS; i++)
        if (!quasi[i]) s += r[i] / m->p.Tw[i];
    for (i = 0; i < N_UNITS; i++)
        if (!quasi[i]) inverse_sum += 1.0 / m->p.Tw[i];
    y = 1.0 + m->p.Tw_t * inverse_sum;
    total_rate = s / y;
    if (rates)
        for (i = 0; i < N_UNITS; i++)
            rates[i] = quasi[i] ? 0.0 : (r[i] - m->p.Tw_t * total_rate) / m->p.Tw[i];
    return base - m->p.Tw_t * total_rate;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    accelerations(m, x, u, dx + X_q_penstock_1);
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    int i;
    (void)x;
    for (i = 0; i < N_UNITS; i++) z[i] = gate_of(u, i) - m->p.G_quasi_steady;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double lowest = gate_of(u, 0), h_m;
    int i, changed = 0;
    for (i = 1; i < N_UNITS; i++) lowest = hf_min(lowest, gate_of(u, i));
    if (lowest >= m->p.G_quasi_steady) return 0;
    h_m = accelerations(m, x, u, NULL);
    for (i = 0; i < N_UNITS; i++) {
        double g = gate_of(u, i), q;
        if (!(g < m->p.G_quasi_steady)) continue;
        q = hf_max(g, HF_GATE_CLOSED) * sqrt(hf_max(h_m, 0.0) / (1.0 + m->p.f[i] * g * g));
        if (q != x[X_q_penstock_1 + i]) {
            x[X_q_penstock_1 + i] = q;
            changed = 1;
        }
    }
    return changed;
}

/* step_bound: each penstock's mode, -2 |q_i| / (G_i^2 Tw_i), follows the state (fast after a
 * sudden closure), and the tunnel's, -2 f_t |Q| / Tw_t; the fastest is resolved at half its
 * time constant (G_i >= G_quasi_steady >= 1e-3 here: no division by zero). */
double model_step_bound(const ModelData *m, const double *x, const double *u) {
    const HfParameters *p = &m->p;
    double total = 0.0, rate;
    int i;
    for (i = 0; i < N_UNITS; i++) total += x[X_q_penstock_1 + i];
    rate = 2.0 * p->f_t * fabs(total) / p->Tw_t;
    for (i = 0; i < N_UNITS; i++) {
        double q = x[X_q_penstock_1 + i], g = gate_of(u, i);
        if (!(g >= p->G_quasi_steady)) continue;
        rate = hf_max(rate, (2.0 * fabs(q) / (g * g) + 2.0 * p->f[i] * fabs(q)) / p->Tw[i]);
    }
    return rate > 0.0 ? hf_min(0.1, 0.5 / rate) : 0.1;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    const HfParameters *p = &m->p;
    double h_m = accelerations(m, x, u, NULL), total = 0.0;
    int i, flag = 0;
    for (i = 0; i < N_UNITS; i++) {
        double q = x[X_q_penstock_1 + i], gate = gate_of(u, i);
        double g = hf_max(gate, HF_GATE_CLOSED);
        double h = gate < p->G_quasi_steady ? h_m / (1.0 + p->f[i] * g * g) : pow(q / g, 2.0);
        y[Y_mech_power_1 + 3 * i] = p->At * h * (q - p->q_nl)
                                    - p->D * gate * (speed_of(u, i) - 1.0);
        y[Y_flow_1 + 3 * i] = q;
        y[Y_head_1 + 3 * i] = h;
        flag |= (int)hf_limit_flag(h, gate); /* any unit's; no tank in Figs. 7-9 */
    }
    for (i = 0; i < N_UNITS; i++) total += x[X_q_penstock_1 + i];
    y[Y_manifold_head] = h_m;
    y[Y_tunnel_flow] = total;
    y[Y_limit_flag] = (double)flag;
}

#include "model_defaults.h"
