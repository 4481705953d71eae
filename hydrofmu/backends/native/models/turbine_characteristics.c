/*
 * Method of characteristics: tunnel, surge chamber, penstock and turbine (sec. 4.4, Fig. 23,
 * eqs. 22-23); the C mirror of hydrofmu/models/conduits/characteristics.py (Characteristics), whose
 * docstring has the derivation. Each conduit is a space-time lattice of N segments; along the
 * characteristics, with B = Zo (surge impedance) and R = f / N (loss per segment):
 *
 *   C+  H_P = H_A - B (Q_P - Q_A) - R Q_A |Q_A|   (A: the node upstream, one step before)
 *   C-  H_P = H_B + B (Q_P - Q_B) + R Q_B |Q_B|   (B: the node downstream, one step before)
 *
 * so an interior node is Q_P = (C_P - C_M) / 2B, H_P = (C_P + C_M) / 2. Boundaries, each in
 * closed form: the reservoir (H = 1); the surge chamber between tunnel and penstock (tank
 * Cs dh_s/dt = q_s, trapezoidal over the step, orifice H_j = h_s + f_o q_s |q_s|); the turbine,
 * whose needle (G) and relief valve (RV) discharge Q = (G + RV) sqrt(H), of which the runner
 * gets Q G / (G + RV) min(1, DEF / G) (eqs. 22-23); Pm = At H (q_runner - q_nl) - D G dw.
 *
 * One time step dt = Te / N serves both conduits (Lattice.of). The lattice advances by whole
 * steps up to the communication point; the outputs there interpolate between the committed
 * lattice and the next one computed with the inputs held (the view). The conduits' part of a
 * step, which does not depend on the inputs, is computed once per committed lattice.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base.h"
#include "config.h"
#include "limits.h"
#include "turbine.h"

/* Where each of a lattice's values sits in its array of `size` doubles, in the order of
 * Python's tuple (h_t, q_t, h_p, q_p, h_s, q_s) and of state_to_list; h_t starts at 0. */
typedef struct {
    size_t q_t, h_p, q_p, h_s, q_s;
} Layout;

struct ModelData {
    HfParameters p;
    HfSetpoints s;
    /* Lattice.of: the common time step, each conduit's segments and lattice travel time */
    double dt;
    size_t n_tunnel, n_penstock;
    double b_t, b_p, r_t, r_p; /* B = Zo on the lattice, R per segment */
    size_t stations[3];        /* the penstock node below each output head_penstock_25/50/75 */
    double fractions[3];       /* and the fraction of a segment to the station beyond it */
    size_t size;               /* values of one lattice */
    Layout at;
    double *values;            /* committed, ahead and view, one allocation */
    double *committed, *ahead, *view;
    double lag;                /* time of the view past the committed lattice */
    int conduit_step;          /* ahead holds the conduits' step from committed (_conduit_step) */
    double cp;                 /* ... and the penstock's C+ at the turbine */
};

static int no_memory(HfInstance *instance, double n_tunnel, double n_penstock) {
    return hf_error(instance, "%s: no memory for a lattice of %.17g tunnel and %.17g penstock "
                              "segments", HF_LABEL, n_tunnel, n_penstock);
}

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double segments = p->segments, dt, n_tunnel, n_penstock;
    size_t nt, np;
    if (segments != trunc(segments)) {
        char text[HF_REPR_SIZE];
        hf_repr(segments, text);
        return hf_error(instance, "%s: segments = %s must be a whole number", HF_LABEL, text);
    }
    /* Lattice.of (nearbyint rounds half to even, as Python's round) */
    dt = hf_min(p->Te_t, p->Te_p) / segments;
    n_tunnel = hf_max(segments, nearbyint(p->Te_t / dt));
    n_penstock = hf_max(segments, nearbyint(p->Te_p / dt));
    if ((n_tunnel + n_penstock) / dt > HF_MAX_LATTICE_WORK) { /* check_consistency */
        char te_t[HF_REPR_SIZE], te_p[HF_REPR_SIZE];
        hf_repr(p->Te_t, te_t);
        hf_repr(p->Te_p, te_p);
        return hf_error(instance, "%s: the lattice would update %.0f tunnel and %.0f penstock "
                                  "segments every %.3g s, %.3g segment updates per simulated "
                                  "second (segments = %g for the conduit of shorter travel "
                                  "time, Te_t = %s s, Te_p = %s s); at most %.3g: fewer "
                                  "segments, or travel times closer to each other", HF_LABEL,
                        n_tunnel, n_penstock, dt, (n_tunnel + n_penstock) / dt, segments, te_t,
                        te_p, HF_MAX_LATTICE_WORK);
    }
    m->dt = dt;
    m->n_tunnel = (size_t)n_tunnel;
    m->n_penstock = (size_t)n_penstock;
    m->s.tunnel_Te_lattice = n_tunnel * dt;
    m->s.penstock_Te_lattice = n_penstock * dt;
    m->b_t = p->Tw_t / m->s.tunnel_Te_lattice;
    m->b_p = p->Tw_p / m->s.penstock_Te_lattice;
    m->r_t = p->f_t / n_tunnel;
    m->r_p = p->f_p / n_penstock;
    if (m->r_t > 0.5 * m->b_t || m->r_p > 0.5 * m->b_p) { /* check_consistency */
        int tunnel = m->r_t > 0.5 * m->b_t;
        return hf_error(instance, "%s: the %s lattice is unstable: the friction of one of its "
                                  "%.0f segments, %.3g pu, exceeds half its surge impedance "
                                  "Tw / Te = %.3g pu (b - r |q| in the characteristics must "
                                  "stay positive for flows up to 2 pu): more segments, or a "
                                  "water starting time consistent with the travel time",
                        HF_LABEL, tunnel ? "tunnel" : "penstock",
                        tunnel ? n_tunnel : n_penstock, tunnel ? m->r_t : m->r_p,
                        tunnel ? m->b_t : m->b_p);
    }
    {
        const double at[3] = {HF_STATION_25 * n_penstock, HF_STATION_50 * n_penstock,
                              HF_STATION_75 * n_penstock};
        int k;
        for (k = 0; k < 3; k++) {
            m->stations[k] = (size_t)at[k];
            m->fractions[k] = at[k] - (double)m->stations[k];
        }
    }
    nt = m->n_tunnel + 1;
    np = m->n_penstock + 1;
    m->at.q_t = nt;
    m->at.h_p = 2 * nt;
    m->at.q_p = 2 * nt + np;
    m->at.h_s = 2 * nt + 2 * np;
    m->at.q_s = 2 * nt + 2 * np + 1;
    m->size = 2 * nt + 2 * np + 2;
    m->values = (double *)calloc(3 * m->size, sizeof(double));
    if (!m->values) return no_memory(instance, n_tunnel, n_penstock);
    m->committed = m->values;
    m->ahead = m->values + m->size;
    m->view = m->values + 2 * m->size;
    return 0;
}

void model_release(ModelData *m) {
    free(m->values);
    m->values = NULL;
}

void model_setpoints(const ModelData *m, double *s) {
    s[S_time_step] = m->dt;
    s[S_tunnel_segments] = (double)m->n_tunnel;
    s[S_penstock_segments] = (double)m->n_penstock;
    s[S_tunnel_Te_lattice] = m->s.tunnel_Te_lattice;
    s[S_penstock_Te_lattice] = m->s.penstock_Te_lattice;
}

/* The lattice follows from the parameters; nothing to restore. */
void model_restore_setpoints(ModelData *m, const double *s) {
    (void)m;
    (void)s;
}

/* The named states from the view. */
static void named_states(const ModelData *m, double *x) {
    x[X_h_surge] = m->view[m->at.h_s];
    x[X_q_surge] = m->view[m->at.q_s];
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    double *h_t = m->committed, *q_t = h_t + m->at.q_t;
    double *h_p = h_t + m->at.h_p, *q_p = h_t + m->at.q_p;
    double open_area = hf_max(u[U_gate] + u[U_relief_valve], HF_GATE_CLOSED);
    double q0 = 1.0 / sqrt(1.0 / pow(open_area, 2.0) + p->f_t + p->f_p);
    double loss_t = p->f_t * q0 * q0, loss_p = p->f_p * q0 * q0;
    double h_s = 1.0 - loss_t;
    double n_t = (double)m->n_tunnel, n_p = (double)m->n_penstock;
    size_t k;
    (void)instance;
    for (k = 0; k <= m->n_tunnel; k++) {
        h_t[k] = 1.0 - loss_t * (double)k / n_t;
        q_t[k] = q0;
    }
    for (k = 0; k <= m->n_penstock; k++) {
        h_p[k] = h_s - loss_p * (double)k / n_p;
        q_p[k] = q0;
    }
    m->committed[m->at.h_s] = h_s;
    m->committed[m->at.q_s] = 0.0;
    memcpy(m->view, m->committed, m->size * sizeof(double));
    m->lag = 0.0;
    m->conduit_step = 0;
    named_states(m, x);
    return 0;
}

/* travelling_wave.turbine_flow: the flow through the gate when the head upstream of it is
 * known - zo q - f q^2, the positive root of q^2 (1 + f G^2) + zo G^2 q - G^2 known = 0
 * without cancellation; zero when known <= 0 (column separation). */
static double turbine_flow(double known, double zo, double f, double gate) {
    double g2;
    if (known <= 0.0) return 0.0;
    g2 = gate * gate;
    return 2.0 * g2 * known
           / (zo * g2 + sqrt(pow(zo * g2, 2.0) + 4.0 * (1.0 + f * g2) * g2 * known));
}

/* waves.orifice_flow: q with q + ratio q|q| = drive, the root with the sign of drive. */
static double orifice_flow(double drive, double ratio) {
    double magnitude = 2.0 * fabs(drive) / (1.0 + sqrt(1.0 + 4.0 * ratio * fabs(drive)));
    return copysign(magnitude, drive);
}

/* The characteristics C+ and C- of a node (head h, flow q) one step before. */
static double c_plus(double h, double q, double b, double r) { return h + q * (b - r * fabs(q)); }
static double c_minus(double h, double q, double b, double r) { return h - q * (b - r * fabs(q)); }

/* The interior nodes 1 .. n-1 of a conduit of n segments: C+ from the node upstream, C- from
 * the node downstream. */
static void interior(const double *h, const double *q, size_t n, double b, double r,
                     double *new_h, double *new_q) {
    size_t i;
    for (i = 1; i < n; i++) {
        double cp = c_plus(h[i - 1], q[i - 1], b, r), cm = c_minus(h[i + 1], q[i + 1], b, r);
        new_h[i] = 0.5 * (cp + cm);
        new_q[i] = (cp - cm) / (2.0 * b);
    }
}

/* Characteristics._conduits: one lattice time step of the tunnel, the surge chamber and the
 * penstock up to the turbine, from the committed lattice into ahead (the turbine node not
 * set); the penstock's C+ at the turbine into m->cp. */
static void conduits(ModelData *m) {
    const double *h_t = m->committed, *q_t = h_t + m->at.q_t;
    const double *h_p = h_t + m->at.h_p, *q_p = h_t + m->at.q_p;
    double h_s = h_t[m->at.h_s], q_s = h_t[m->at.q_s];
    double *new_h_t = m->ahead, *new_q_t = new_h_t + m->at.q_t;
    double *new_h_p = new_h_t + m->at.h_p, *new_q_p = new_h_t + m->at.q_p;
    size_t n_t = m->n_tunnel, n_p = m->n_penstock;
    double b_t = m->b_t, b_p = m->b_p, r_t = m->r_t, r_p = m->r_p;
    double cp, cm, y, k, drive, new_q_s, new_h_s, h_j;
    interior(h_t, q_t, n_t, b_t, r_t, new_h_t, new_q_t);
    interior(h_p, q_p, n_p, b_p, r_p, new_h_p, new_q_p);
    /* Reservoir: H = 1 against C- of the tunnel's first segment. */
    new_h_t[0] = 1.0;
    new_q_t[0] = (1.0 - c_minus(h_t[1], q_t[1], b_t, r_t)) / b_t;
    /* Surge chamber: C+ of the tunnel, C- of the penstock, orifice and tank (trapezoidal). */
    cp = c_plus(h_t[n_t - 1], q_t[n_t - 1], b_t, r_t);
    cm = c_minus(h_p[1], q_p[1], b_p, r_p);
    y = 1.0 / b_t + 1.0 / b_p;
    k = m->dt / (2.0 * m->p.Cs);
    drive = cp / b_t + cm / b_p - y * (h_s + k * q_s);
    new_q_s = orifice_flow(drive / (1.0 + y * k), y * m->p.f_o / (1.0 + y * k));
    new_h_s = h_s + k * (q_s + new_q_s);
    h_j = new_h_s + m->p.f_o * new_q_s * fabs(new_q_s);
    new_h_t[n_t] = h_j;
    new_q_t[n_t] = (cp - h_j) / b_t;
    new_h_p[0] = h_j;
    new_q_p[0] = (h_j - cm) / b_p;
    m->ahead[m->at.h_s] = new_h_s;
    m->ahead[m->at.q_s] = new_q_s;
    m->cp = c_plus(h_p[n_p - 1], q_p[n_p - 1], b_p, r_p);
}

/* Characteristics._step: one lattice time step from the committed lattice into ahead with the
 * inputs u. The conduits' part is computed once per committed lattice (it does not depend on
 * the inputs): the look-ahead steps the outputs interpolate towards and the step finally
 * committed differ only at the turbine node. */
static void step(ModelData *m, const double *u) {
    double q;
    if (!m->conduit_step) {
        conduits(m);
        m->conduit_step = 1;
    }
    /* Turbine: needle and relief valve discharge Q = (G + RV) sqrt(H) against C+. */
    q = turbine_flow(m->cp, m->b_p, 0.0,
                     hf_max(u[U_gate] + u[U_relief_valve], HF_GATE_CLOSED));
    m->ahead[m->at.h_p + m->n_penstock] = m->cp - m->b_p * q;
    m->ahead[m->at.q_p + m->n_penstock] = q;
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    double lag = m->lag + h, dt = m->dt;
    (void)instance;
    while (lag >= dt * (1.0 - 1e-9)) {
        double *next;
        step(m, u);
        next = m->ahead; /* committed; the old lattice's buffer takes the next step */
        m->ahead = m->committed;
        m->committed = next;
        m->conduit_step = 0;
        lag -= dt;
    }
    if (lag <= dt * 1e-9) {
        memcpy(m->view, m->committed, m->size * sizeof(double));
        m->lag = 0.0;
    } else {
        const double *a = m->committed, *b = m->ahead;
        double w = lag / dt;
        size_t i;
        step(m, u);
        for (i = 0; i < m->size; i++) m->view[i] = a[i] + w * (b[i] - a[i]);
        m->lag = lag;
    }
    named_states(m, x);
    return 0;
}

/* numpy's min of an array: the smallest value, NaN if any is. */
static double array_min(const double *v, size_t n) {
    double lowest = v[0];
    size_t i;
    for (i = 1; i < n; i++)
        if (v[i] < lowest || isnan(v[i])) lowest = v[i];
    return lowest;
}

/* The head at station k, between its node and the next, linearly (characteristics.py's
 * _between). */
static double station_head(const ModelData *m, const double *h_p, int k) {
    size_t node = m->stations[k];
    if (m->fractions[k] == 0.0) return h_p[node];
    return h_p[node] + m->fractions[k] * (h_p[node + 1] - h_p[node]);
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    const HfParameters *p = &m->p;
    const double *view = m->view, *h_p = view + m->at.h_p;
    double gate = u[U_gate], speed = u[U_speed], relief = u[U_relief_valve];
    double head = h_p[m->n_penstock], q_pen = view[m->at.q_p + m->n_penstock];
    double h_s = view[m->at.h_s];
    double runner = hf_runner_flow(q_pen, gate, relief, u[U_deflector]);
    double through_gate = gate + relief > HF_GATE_CLOSED ? q_pen * gate / (gate + relief) : 0.0;
    double power = p->At * head * (runner - p->q_nl) - p->D * gate * (speed - 1.0);
    /* column separation anywhere in the penstock */
    double lowest = hf_min(head, array_min(h_p, m->n_penstock + 1));
    (void)x;
    y[Y_mech_power] = power;
    y[Y_flow] = runner;
    y[Y_head] = head;
    y[Y_tank_level] = h_s;
    y[Y_tunnel_flow] = view[m->at.q_t + m->n_tunnel];
    y[Y_tank_inflow] = view[m->at.q_s];
    y[Y_penstock_flow] = q_pen;
    y[Y_relief_flow] = q_pen - through_gate;
    y[Y_head_penstock_25] = station_head(m, h_p, 0);
    y[Y_head_penstock_50] = station_head(m, h_p, 1);
    y[Y_head_penstock_75] = station_head(m, h_p, 2);
    y[Y_limit_flag] = hf_limit_flag_tank(h_s, lowest, p->tank_bottom, p->tank_top, gate);
}

/* Memory beyond the named states, as state_to_list: the lag, the committed lattice, the
 * view. */
size_t model_memory_size(const ModelData *m) { return 1 + 2 * m->size; }

void model_memory_save(const ModelData *m, double *buffer) {
    buffer[0] = m->lag;
    memcpy(buffer + 1, m->committed, m->size * sizeof(double));
    memcpy(buffer + 1 + m->size, m->view, m->size * sizeof(double));
}

int model_memory_load(ModelData *m, const double *buffer, size_t n, HfInstance *instance) {
    size_t k;
    if (n != 1 + 2 * m->size)
        return hf_error(instance, "%s: saved state has %zu values, expected %zu for this "
                                  "lattice", HF_LABEL, n, 1 + 2 * m->size);
    for (k = 1; k < n; k++)
        if (!isfinite(buffer[k]))
            return hf_error(instance, "%s: saved state: lattice value %zu is not finite",
                            HF_LABEL, k - 1);
    if (!(buffer[0] >= 0.0 && buffer[0] < m->dt)) /* the time past the committed lattice */
        return hf_error(instance, "%s: saved state: the lattice's lag %g s is not within one "
                                  "time step (%g s)", HF_LABEL, buffer[0], m->dt);
    m->lag = buffer[0];
    memcpy(m->committed, buffer + 1, m->size * sizeof(double));
    memcpy(m->view, buffer + 1 + m->size, m->size * sizeof(double));
    m->conduit_step = 0;
    return 0;
}

#include "model_defaults.h"
