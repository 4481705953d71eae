/*
 * Enhanced governor for load rejection studies (the paper's Fig. 18, sec. 3.3); the C mirror
 * of hydrofmu/models/governors/enhanced.py (EnhancedGovernor): the Fig. 13 governor with gate
 * buffering, a relief valve (eq. 22) and a jet deflector (eq. 23):
 *
 *   error     e = (speed_ref - speed) - Rp (F - G_ref - dG_ref) - Rt (F - z),
 *               F = min(G, DEF) with a deflector (JDEF = 1), G without
 *   pilot     Tp dv/dt = e / Tg - v
 *   gate      dG/dt = clip(v, MXBGCR, MXBGOR) if G < GBUF else clip(v, MXGTCR, MXGTOR),
 *             zero while on GMIN/GMAX pushing out
 *   dashpot   TR dz/dt = F - z
 *   valve     dRV/dt = -dG/dt while the gate closes, else RVLVCR; 0 <= RV <= RVLMAX
 *   deflector dDEF/dt = clip(v, MXJDCR, MXJDOR); GMIN <= DEF <= GMAX
 *
 * Co-simulation: RK4 sub-steps, gate, valve and deflector projected onto their limits after
 * each. Model Exchange: the same derivatives; event indicators at every switch in them (a
 * device's are 1.0 without it), and the same projection at each event.
 */
#include "base.h"
#include "config.h"
#include "governor.h"
#include "limits.h"

struct ModelData {
    double Rp, Rt, TR, Tp, Tg, MXGTOR, MXGTCR, MXBGOR, MXBGCR, GBUF, GMAX, GMIN;
    double RVLVCR, RVLMAX, MXJDOR, MXJDCR, JDEF, gate_0;
    double max_step;
    double gate_ref; /* setpoint */
};

size_t model_data_size(void) { return sizeof(ModelData); }

int model_setup(ModelData *m, const double *p, HfInstance *instance) {
    char text[HF_REPR_SIZE];
    m->Rp = p[P_Rp];
    m->Rt = p[P_Rt];
    m->TR = p[P_TR];
    m->Tp = p[P_Tp];
    m->Tg = p[P_Tg];
    m->MXGTOR = p[P_MXGTOR];
    m->MXGTCR = p[P_MXGTCR];
    m->MXBGOR = p[P_MXBGOR];
    m->MXBGCR = p[P_MXBGCR];
    m->GBUF = p[P_GBUF];
    m->GMAX = p[P_GMAX];
    m->GMIN = p[P_GMIN];
    m->RVLVCR = p[P_RVLVCR];
    m->RVLMAX = p[P_RVLMAX];
    m->MXJDOR = p[P_MXJDOR];
    m->MXJDCR = p[P_MXJDCR];
    m->JDEF = p[P_JDEF];
    m->gate_0 = p[P_gate_0];
    m->max_step = 0.5 * hf_min(hf_min(m->Tp, m->TR), m->Tg / hf_max(m->Rp + m->Rt, 1e-12));
    if (hf_check_gate_limits(instance, m->GMIN, m->GMAX, m->gate_0, "gate_0") != 0) return -1;
    if (m->JDEF != 0.0 && m->JDEF != 1.0) {
        hf_repr(m->JDEF, text);
        return hf_error(instance, "%s: JDEF = %s must be 0 (no jet deflector) or 1", HF_LABEL,
                        text);
    }
    return 0;
}

void model_release(ModelData *m) { (void)m; }

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    (void)instance;
    m->gate_ref = hf_gate_reference(m->gate_0, m->Rp, u[U_speed], u[U_speed_ref],
                                    u[U_load_ref_change]);
    x[X_pilot_velocity] = 0.0;
    x[X_gate_position] = m->gate_0;
    x[X_dashpot_gate] = m->gate_0;
    x[X_relief_opening] = 0.0;
    x[X_deflector_position] = m->JDEF != 0.0 ? m->gate_0 : m->GMAX;
    return 0;
}

void model_setpoints(const ModelData *m, double *s) { s[S_gate_ref] = m->gate_ref; }

void model_restore_setpoints(ModelData *m, const double *s) { m->gate_ref = s[S_gate_ref]; }

HF_NO_MEMORY

/* The opening the runner sees (the droops' feedback). */
static double feedback(const ModelData *m, double gate, double deflector) {
    return m->JDEF != 0.0 ? hf_min(gate, deflector) : gate;
}

/* The gate rate: the pilot velocity within the (buffered) rate limits, zero on a limit. */
static double gate_rate(const ModelData *m, double v, double gate) {
    double low = gate < m->GBUF ? m->MXBGCR : m->MXGTCR;
    double high = gate < m->GBUF ? m->MXBGOR : m->MXGTOR;
    double rate = v > high ? high : v < low ? low : v;
    if ((gate >= m->GMAX && rate > 0.0) || (gate <= m->GMIN && rate < 0.0)) return 0.0;
    return rate;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    double v = x[X_pilot_velocity], gate = x[X_gate_position], z = x[X_dashpot_gate];
    double relief = x[X_relief_opening], deflector = x[X_deflector_position];
    double opening = feedback(m, gate, deflector);
    double error = (u[U_speed_ref] - u[U_speed])
                   - m->Rp * (opening - m->gate_ref - u[U_load_ref_change])
                   - m->Rt * (opening - z);
    double rate = gate_rate(m, v, gate);
    double relief_rate, deflector_rate;
    if (m->RVLMAX > 0.0) {
        relief_rate = rate < 0.0 ? -rate : m->RVLVCR;
        if ((relief >= m->RVLMAX && relief_rate > 0.0) || (relief <= 0.0 && relief_rate < 0.0))
            relief_rate = 0.0;
    } else {
        relief_rate = 0.0;
    }
    deflector_rate = 0.0;
    if (m->JDEF != 0.0) {
        deflector_rate = v > m->MXJDOR ? m->MXJDOR : v < m->MXJDCR ? m->MXJDCR : v;
        if ((deflector >= m->GMAX && deflector_rate > 0.0)
            || (deflector <= m->GMIN && deflector_rate < 0.0))
            deflector_rate = 0.0;
    }
    dx[X_pilot_velocity] = (error / m->Tg - v) / m->Tp;
    dx[X_gate_position] = rate;
    dx[X_dashpot_gate] = (opening - z) / m->TR;
    dx[X_relief_opening] = relief_rate;
    dx[X_deflector_position] = deflector_rate;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    double gate = x[X_gate_position], relief = x[X_relief_opening];
    double deflector = x[X_deflector_position];
    (void)u;
    x[X_gate_position] = hf_min(hf_max(gate, m->GMIN), m->GMAX);
    x[X_relief_opening] = hf_min(hf_max(relief, 0.0), m->RVLMAX);
    x[X_deflector_position] = hf_min(hf_max(deflector, m->GMIN), m->GMAX);
    return x[X_gate_position] != gate || x[X_relief_opening] != relief
           || x[X_deflector_position] != deflector;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    double v = x[X_pilot_velocity], gate = x[X_gate_position];
    double relief = x[X_relief_opening], deflector = x[X_deflector_position];
    int valve = m->RVLMAX > 0.0, jet = m->JDEF != 0.0;
    (void)u;
    z[0] = v - m->MXGTOR;
    z[1] = v - m->MXGTCR;
    z[2] = v - m->MXBGOR;
    z[3] = v - m->MXBGCR;
    z[4] = v;
    z[5] = gate - m->GBUF;
    z[6] = gate - m->GMAX;
    z[7] = gate - m->GMIN;
    /* a device's switches are 1.0 (never zero) without it */
    z[8] = valve ? relief - m->RVLMAX : 1.0;
    z[9] = valve ? relief : 1.0;
    z[10] = jet ? v - m->MXJDOR : 1.0;
    z[11] = jet ? v - m->MXJDCR : 1.0;
    z[12] = jet ? deflector - m->GMAX : 1.0;
    z[13] = jet ? deflector - m->GMIN : 1.0;
    z[14] = jet ? gate - deflector : 1.0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    (void)u;
    y[Y_gate] = x[X_gate_position];
    y[Y_relief_valve] = x[X_relief_opening];
    y[Y_deflector] = x[X_deflector_position];
    y[Y_limit_flag] = hf_demand_flag(x[X_gate_position], x[X_pilot_velocity], m->GMIN, m->GMAX);
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    return hf_rk4_advance(m, model_derivatives, model_limit, HF_N_STATES, x, u, h,
                          m->max_step, instance);
}
