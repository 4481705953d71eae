/*
 * N elastic penstocks from one elastic tunnel (the paper's Fig. 9, sec. 2.7); the C mirror of
 * hydrofmu/models/conduits/penstocks.py (ElasticPenstocks, the family penstock_family(N,
 * True)), whose docstring has the equations. Tunnel and penstocks each obey the travelling-wave
 * relation of Fig. 4 (waves.h), friction lumped at their lower ends. At each instant:
 *
 *   turbine i   h_wave,i = K_d,i - Zo_i q_i,  h_i = h_wave,i - f_i q_i^2,  q_i = G_i sqrt(h_i)
 *   manifold    Q_t = sum(K_u,i) + h_m Y,  Y = sum(1 / Zo_i)             (continuity)
 *               h_m = K_t - Zo_t Q_t - f_t Q_t |Q_t|                     (the tunnel's end)
 *
 * the manifold an orifice-type quadratic in Q_t, in closed form (hf_orifice_flow). One file
 * for every N, the number of units derived from the ports (two inputs a unit). Co-simulation
 * only: the memory beyond the states (the gates of the last step and the histories of the
 * tunnel and of each penstock) is saved with the FMU state.
 */
#include <math.h>

#include "base.h"
#include "config.h"
#include "limits.h"
#include "waves.h"

#define N_UNITS (HF_N_INPUTS / 2)

/* The variables of unit i (0-based) from those of unit 1: the generated layout, checked. */
#define U_gate(i) (U_gate_1 + 2 * (i))
#define U_speed(i) (U_speed_1 + 2 * (i))
#define Y_mech_power(i) (Y_mech_power_1 + 3 * (i))
#define Y_flow(i) (Y_flow_1 + 3 * (i))
#define Y_head(i) (Y_head_1 + 3 * (i))
#define X_q(i) (X_q_1 + (i))
#define X_h(i) (X_h_1 + (i))

#if HF_N_INPUTS != 2 * N_UNITS || N_UNITS < 1                                              \
    || U_speed_1 != U_gate_1 + 1 || Y_flow_1 != Y_mech_power_1 + 1  \
    || Y_head_1 != Y_mech_power_1 + 2 || Y_manifold_head != Y_mech_power(N_UNITS)            \
    || X_h_1 != X_q(N_UNITS) || X_h_manifold != X_h(N_UNITS) || X_q_tunnel != X_h_manifold + 1
#error "penstocks_elastic.c: the variables are not laid out unit by unit"
#endif
#if N_UNITS >= 2
#if U_gate_2 != U_gate(1) || Y_mech_power_2 != Y_mech_power(1)          \
    || X_q_2 != X_q(1) || X_h_2 != X_h(1)
#error "penstocks_elastic.c: the variables are not laid out unit by unit"
#endif
#endif

struct ModelData {
    HfParameters p;
    double zo[N_UNITS];
    double zo_t, max_step;
    HfWaveLine tunnel, lines[N_UNITS]; /* the histories */
    double last_gates[N_UNITS];        /* the gates of the last step */
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double shortest;
    int i;
    (void)instance;
    for (i = 0; i < N_UNITS; i++) m->zo[i] = p->Tw[i] / p->Te[i];
    m->zo_t = p->Tw_t / p->Te_t;
    shortest = p->Te[0]; /* min(self._te + [p.Te_t]) */
    for (i = 1; i < N_UNITS; i++) shortest = hf_min(shortest, p->Te[i]);
    m->max_step = hf_min(shortest, p->Te_t) / 10.0;
    return 0;
}

void model_release(ModelData *m) {
    int i;
    hf_wave_release(&m->tunnel);
    for (i = 0; i < N_UNITS; i++) hf_wave_release(&m->lines[i]);
}

/* _steady_flows: h_m = 1 - f_t Q^2 = q_i^2 (1/G_i^2 + f_i), solved for h_m. */
static void steady_flows(const ModelData *m, const double *u, double *flows, double *h_m) {
    double scales[N_UNITS], s = 0.0;
    int i;
    for (i = 0; i < N_UNITS; i++)
        scales[i] = 1.0 / sqrt(1.0 / pow(hf_max(u[U_gate(i)], HF_GATE_CLOSED), 2.0) + m->p.f[i]);
    for (i = 0; i < N_UNITS; i++) s += scales[i]; /* Q = s sqrt(h_m), so h_m (1 + f_t s^2) = 1 */
    *h_m = 1.0 / (1.0 + m->p.f_t * s * s);
    for (i = 0; i < N_UNITS; i++) flows[i] = scales[i] * sqrt(*h_m);
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    double flows[N_UNITS], h_m, total = 0.0;
    int i;
    steady_flows(m, u, flows, &h_m);
    for (i = 0; i < N_UNITS; i++) total += flows[i];
    hf_wave_line(&m->tunnel, m->p.Te_t, m->zo_t);
    /* frictionless: head 1 along the tunnel */
    if (hf_wave_fill_steady(&m->tunnel, 1.0, 1.0, total, instance) != 0) return -1;
    for (i = 0; i < N_UNITS; i++) {
        hf_wave_line(&m->lines[i], m->p.Te[i], m->zo[i]);
        if (hf_wave_fill_steady(&m->lines[i], h_m, h_m, flows[i], instance) != 0) return -1;
    }
    for (i = 0; i < N_UNITS; i++) {
        x[X_q(i)] = flows[i];
        x[X_h(i)] = h_m - m->p.f[i] * flows[i] * flows[i];
        m->last_gates[i] = u[U_gate(i)];
    }
    x[X_h_manifold] = h_m;
    x[X_q_tunnel] = total;
    return 0;
}

/* _solve: turbine flows and heads before friction, manifold head, tunnel flow and the head at
 * the tunnel's end before friction at time t (closed form). */
static void solve(const ModelData *m, double t, const double *gates, double *flows,
                  double *waves, double *h_m, double *q_t, double *wave_t) {
    double y = 0.0, known_t, upstream = 0.0, drive, scale;
    int i;
    for (i = 0; i < N_UNITS; i++) {
        const HfWaveLine *line = &m->lines[i];
        double known = hf_wave_downstream_known(line, t);
        flows[i] = hf_turbine_flow(known, line->Zo, m->p.f[i], hf_max(gates[i], HF_GATE_CLOSED));
        waves[i] = known - line->Zo * flows[i];
    }
    /* Manifold: Q_t = sum(K_u,i) + h_m Y and h_m = K_t - Zo_t Q_t - f_t Q_t|Q_t|. */
    for (i = 0; i < N_UNITS; i++) y += 1.0 / m->zo[i];
    known_t = hf_wave_downstream_known(&m->tunnel, t);
    for (i = 0; i < N_UNITS; i++) upstream += hf_wave_upstream_known(&m->lines[i], t);
    drive = upstream + y * known_t;
    scale = 1.0 + y * m->zo_t;
    *q_t = hf_orifice_flow(drive / scale, y * m->p.f_t / scale);
    *wave_t = known_t - m->zo_t * *q_t;
    *h_m = *wave_t - m->p.f_t * *q_t * fabs(*q_t);
}

/* One instant of advance: solve at tk and record it in every history. */
static int solve_and_record(ModelData *m, double tk, const double *gates, double *flows,
                            double *waves, double *h_m, double *q_t, HfInstance *instance) {
    double wave_t;
    int i;
    solve(m, tk, gates, flows, waves, h_m, q_t, &wave_t);
    if (hf_wave_record(&m->tunnel, tk, 1.0, wave_t, *q_t, instance) != 0) return -1;
    for (i = 0; i < N_UNITS; i++)
        if (hf_wave_record(&m->lines[i], tk, *h_m, waves[i], flows[i], instance) != 0)
            return -1;
    return 0;
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double gates[N_UNITS], flows[N_UNITS], waves[N_UNITS], h_m = 0.0, q_t = 0.0;
    double t = hf_wave_now(&m->tunnel);
    HfCount n, k;
    int i, changed = 0;
    if (hf_sub_steps(instance, h, m->max_step, &n) != 0) return -1;
    for (i = 0; i < N_UNITS; i++) {
        gates[i] = u[U_gate(i)];
        if (gates[i] != m->last_gates[i]) changed = 1;
    }
    /* sharp fronts: the right limit at the jump */
    if (changed && solve_and_record(m, t, gates, flows, waves, &h_m, &q_t, instance) != 0)
        return -1;
    for (k = 1; k <= n; k++)
        if (solve_and_record(m, t + h * (double)k / (double)n, gates, flows, waves, &h_m, &q_t,
                             instance) != 0)
            return -1;
    for (i = 0; i < N_UNITS; i++) {
        x[X_q(i)] = flows[i];
        x[X_h(i)] = waves[i] - m->p.f[i] * flows[i] * flows[i];
        m->last_gates[i] = gates[i];
    }
    x[X_h_manifold] = h_m;
    x[X_q_tunnel] = q_t;
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    int i, flag = 0;
    for (i = 0; i < N_UNITS; i++) {
        double q = x[X_q(i)], h = x[X_h(i)], gate = u[U_gate(i)], speed = u[U_speed(i)];
        y[Y_mech_power(i)] = m->p.At * h * (q - m->p.q_nl) - m->p.D * gate * (speed - 1.0);
        y[Y_flow(i)] = q;
        y[Y_head(i)] = h;
        /* _limit_flag: any unit's negative head or gate outside [0, 1] */
        flag |= (int)hf_limit_flag(h, gate);
    }
    y[Y_manifold_head] = x[X_h_manifold];
    y[Y_tunnel_flow] = x[X_q_tunnel];
    y[Y_limit_flag] = (double)flag;
}

/* state_to_list past the states: the last gates, then the histories of the tunnel and of
 * each penstock (WaveLine.to_list). */
size_t model_memory_size(const ModelData *m) {
    size_t size = N_UNITS + hf_wave_list_size(&m->tunnel);
    int i;
    for (i = 0; i < N_UNITS; i++) size += hf_wave_list_size(&m->lines[i]);
    return size;
}

void model_memory_save(const ModelData *m, double *buffer) {
    int i;
    for (i = 0; i < N_UNITS; i++) buffer[i] = m->last_gates[i];
    buffer = hf_wave_to_list(&m->tunnel, buffer + N_UNITS);
    for (i = 0; i < N_UNITS; i++) buffer = hf_wave_to_list(&m->lines[i], buffer);
}

int model_memory_load(ModelData *m, const double *buffer, size_t n, HfInstance *instance) {
    size_t at = N_UNITS, used = 0;
    int i;
    if (n < N_UNITS)
        return hf_error(instance, "saved state: %zu values of memory beyond the states; "
                                  "expected the last gates of the %d units, then the "
                                  "histories", n, N_UNITS);
    for (i = 0; i < N_UNITS; i++) m->last_gates[i] = buffer[i];
    if (hf_wave_from_list(&m->tunnel, m->p.Te_t, m->zo_t, buffer + at, n - at, &used, instance)
        != 0)
        return -1;
    at += used;
    for (i = 0; i < N_UNITS; i++) {
        if (hf_wave_from_list(&m->lines[i], m->p.Te[i], m->zo[i], buffer + at, n - at, &used,
                              instance) != 0)
            return -1;
        at += used;
    }
    if (at != n)
        return hf_error(instance, "saved state: %zu values of memory, %zu expected", n, at);
    return 0;
}

#include "model_defaults.h"
