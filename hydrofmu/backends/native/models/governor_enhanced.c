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
    HfParameters p;
    HfSetpoints s;
    double max_step;
};

int model_setup(ModelData *m, HfInstance *instance) {
    const HfParameters *p = &m->p;
    m->max_step = 0.5 * hf_min(hf_min(p->Tp, p->TR), p->Tg / hf_max(p->Rp + p->Rt, 1e-12));
    return hf_check_gate_limits(instance, p->GMIN, p->GMAX, p->gate_0, "gate_0");
}

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    const HfParameters *p = &m->p;
    (void)instance;
    m->s.gate_ref = hf_gate_reference(p->gate_0, p->Rp, u[U_speed], u[U_speed_ref],
                                    u[U_load_ref_change]);
    x[X_pilot_velocity] = 0.0;
    x[X_gate_position] = p->gate_0;
    x[X_dashpot_gate] = p->gate_0;
    x[X_relief_opening] = 0.0;
    x[X_deflector_position] = p->JDEF != 0.0 ? p->gate_0 : p->GMAX;
    return 0;
}

/* The opening the runner sees (the droops' feedback). */
static double feedback(const ModelData *m, double gate, double deflector) {
    return m->p.JDEF != 0.0 ? hf_min(gate, deflector) : gate;
}

/* The gate rate: the pilot velocity within the (buffered) rate limits, zero on a limit. */
static double gate_rate(const ModelData *m, double v, double gate) {
    const HfParameters *p = &m->p;
    double low = gate < p->GBUF ? p->MXBGCR : p->MXGTCR;
    double high = gate < p->GBUF ? p->MXBGOR : p->MXGTOR;
    double rate = v > high ? high : v < low ? low : v;
    if ((gate >= p->GMAX && rate > 0.0) || (gate <= p->GMIN && rate < 0.0)) return 0.0;
    return rate;
}

void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx) {
    const HfParameters *p = &m->p;
    double v = x[X_pilot_velocity], gate = x[X_gate_position], z = x[X_dashpot_gate];
    double relief = x[X_relief_opening], deflector = x[X_deflector_position];
    double opening = feedback(m, gate, deflector);
    double error = (u[U_speed_ref] - u[U_speed])
                   - p->Rp * (opening - m->s.gate_ref - u[U_load_ref_change])
                   - p->Rt * (opening - z);
    double rate = gate_rate(m, v, gate);
    double relief_rate, deflector_rate;
    if (p->RVLMAX > 0.0) {
        relief_rate = rate < 0.0 ? -rate : p->RVLVCR;
        if ((relief >= p->RVLMAX && relief_rate > 0.0) || (relief <= 0.0 && relief_rate < 0.0))
            relief_rate = 0.0;
    } else {
        relief_rate = 0.0;
    }
    deflector_rate = 0.0;
    if (p->JDEF != 0.0) {
        deflector_rate = v > p->MXJDOR ? p->MXJDOR : v < p->MXJDCR ? p->MXJDCR : v;
        if ((deflector >= p->GMAX && deflector_rate > 0.0)
            || (deflector <= p->GMIN && deflector_rate < 0.0))
            deflector_rate = 0.0;
    }
    dx[X_pilot_velocity] = (error / p->Tg - v) / p->Tp;
    dx[X_gate_position] = rate;
    dx[X_dashpot_gate] = (opening - z) / p->TR;
    dx[X_relief_opening] = relief_rate;
    dx[X_deflector_position] = deflector_rate;
}

int model_limit(const ModelData *m, double *x, const double *u) {
    const HfParameters *p = &m->p;
    double gate = x[X_gate_position], relief = x[X_relief_opening];
    double deflector = x[X_deflector_position];
    (void)u;
    x[X_gate_position] = hf_min(hf_max(gate, p->GMIN), p->GMAX);
    x[X_relief_opening] = hf_min(hf_max(relief, 0.0), p->RVLMAX);
    x[X_deflector_position] = hf_min(hf_max(deflector, p->GMIN), p->GMAX);
    return x[X_gate_position] != gate || x[X_relief_opening] != relief
           || x[X_deflector_position] != deflector;
}

/* EnhancedGovernor._pilot_reversal: the indicator of the pilot velocity's sign where it
 * switches a rate (gate or deflector on a limit, relief valve open). */
static double pilot_reversal(const ModelData *m, double v, double gate, double relief,
                             double deflector) {
    const HfParameters *p = &m->p;
    int jet = p->JDEF != 0.0;
    int up = gate >= p->GMAX || (jet && deflector >= p->GMAX);
    int down = gate <= p->GMIN || (p->RVLMAX > 0.0 && relief > 0.0)
               || (jet && deflector <= p->GMIN);
    if (up && down) return v;
    return up ? v : down ? -v : 1.0;
}

void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z) {
    const HfParameters *p = &m->p;
    double v = x[X_pilot_velocity], gate = x[X_gate_position];
    double relief = x[X_relief_opening], deflector = x[X_deflector_position];
    int valve = p->RVLMAX > 0.0, jet = p->JDEF != 0.0;
    (void)u;
    z[0] = v - p->MXGTOR;
    z[1] = v - p->MXGTCR;
    z[2] = v - p->MXBGOR;
    z[3] = v - p->MXBGCR;
    z[4] = pilot_reversal(m, v, gate, relief, deflector);
    z[5] = gate - p->GBUF;
    z[6] = gate - p->GMAX;
    z[7] = gate - p->GMIN;
    /* a device's switches are 1.0 (never zero) without it */
    z[8] = valve ? relief - p->RVLMAX : 1.0;
    z[9] = valve ? relief : 1.0;
    z[10] = jet ? v - p->MXJDOR : 1.0;
    z[11] = jet ? v - p->MXJDCR : 1.0;
    z[12] = jet ? deflector - p->GMAX : 1.0;
    z[13] = jet ? deflector - p->GMIN : 1.0;
    z[14] = jet ? gate - deflector : 1.0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    (void)u;
    y[Y_gate] = x[X_gate_position];
    y[Y_relief_valve] = x[X_relief_opening];
    y[Y_deflector] = x[X_deflector_position];
    y[Y_limit_flag] = hf_demand_flag(x[X_gate_position], x[X_pilot_velocity], m->p.GMIN, m->p.GMAX);
}

double model_step_bound(const ModelData *m, const double *x, const double *u) {
    (void)x;
    (void)u;
    return m->max_step;
}

#include "model_defaults.h"
