/*
 * The exact delay form of the travelling-wave equations of one elastic conduit (sec. 2.3); the
 * C mirror of hydrofmu/models/conduits/waves.py (WaveLine, orifice_flow), whose docstring
 * derives it. Along the characteristics dx/dt = +-a of a frictionless line of surge impedance
 * Zo and travel time Te (the time-domain form of eq. 9, dh = -Zo tanh(Te s) dq):
 *
 *   H_d(t) = K_d(t) - Zo Q_d(t),  K_d(t) = 2 H_u(t - Te) - H_d(t - 2 Te) + Zo Q_d(t - 2 Te)
 *   Q_u(t) = K_u(t) + H_u(t) / Zo, K_u(t) = Q_d(t - Te) - H_d(t - Te) / Zo
 *
 * HfWaveLine keeps the history of H_u, H_d and Q_d as samples at the times the model was
 * evaluated (a jump recorded twice at the same time), interpolated linearly between them,
 * grown with realloc and trimmed exactly as the Python list is (the same rule, the same
 * bisect). Also travelling_wave.py's turbine_flow, which the three elastic models share.
 */
#ifndef HYDROFMU_WAVES_H
#define HYDROFMU_WAVES_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hydrofmu_model.h"

typedef struct {
    double time, head_up, head_down, flow_down;
} HfWaveSample;

typedef struct {
    double Te, Zo;
    size_t n, capacity;
    HfWaveSample *samples; /* n of them, oldest first; malloc'd */
} HfWaveLine;

#define HF_WAVE_MIN_CAPACITY 128

/* WaveLine(Te, Zo): a line without history (storage from an earlier history is reused). */
static inline void hf_wave_line(HfWaveLine *line, double Te, double Zo) {
    line->Te = Te;
    line->Zo = Zo;
    line->n = 0;
}

/* Free the history's storage. */
static inline void hf_wave_release(HfWaveLine *line) {
    free(line->samples);
    line->samples = NULL;
    line->n = 0;
    line->capacity = 0;
}

/* Room for `count` samples; 0 on success. */
static inline int hf_wave_reserve(HfWaveLine *line, size_t count, HfInstance *instance) {
    size_t capacity = line->capacity > 0 ? line->capacity : HF_WAVE_MIN_CAPACITY;
    HfWaveSample *grown;
    if (count <= line->capacity) return 0;
    while (capacity < count) {
        if (capacity > (size_t)-1 / 2 / sizeof(HfWaveSample))
            return hf_error(instance, "wave history: %zu samples do not fit in memory", count);
        capacity *= 2;
    }
    grown = (HfWaveSample *)realloc(line->samples, capacity * sizeof(HfWaveSample));
    if (!grown)
        return hf_error(instance, "wave history: out of memory for %zu samples", capacity);
    line->samples = grown;
    line->capacity = capacity;
    return 0;
}

/* now: time of the newest sample (the line's own clock, 0 at initialisation). */
static inline double hf_wave_now(const HfWaveLine *line) {
    return line->samples[line->n - 1].time;
}

/* fill_steady: a history that has been at this steady state for ever. 0 on success. */
static inline int hf_wave_fill_steady(HfWaveLine *line, double head_up, double head_down,
                                      double flow_down, HfInstance *instance) {
    HfWaveSample *s;
    if (hf_wave_reserve(line, 2, instance) != 0) return -1;
    s = line->samples;
    s[0].time = -2.0 * line->Te - 1.0;
    s[1].time = 0.0;
    s[0].head_up = s[1].head_up = head_up;
    s[0].head_down = s[1].head_down = head_down;
    s[0].flow_down = s[1].flow_down = flow_down;
    line->n = 2;
    return 0;
}

/* Python's bisect_right(times, t): the number of samples at or before t, by the same
 * halving. */
static inline size_t hf_wave_bisect_right(const HfWaveLine *line, double t) {
    size_t lo = 0, hi = line->n;
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (t < line->samples[mid].time)
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo;
}

/* _at: (H_u, H_d, Q_d) at time t (not after the newest sample), interpolated; returned as a
 * sample at t. */
static inline HfWaveSample hf_wave_at(const HfWaveLine *line, double t) {
    size_t after = hf_wave_bisect_right(line, t), i;
    const HfWaveSample *a, *b;
    HfWaveSample at;
    double w;
    /* i = after - 1 >= len - 1: the newest sample; so with a single sample, which trimming
     * leaves only where t - 2 Te rounds to t */
    if (after >= line->n || line->n < 2) {
        at = line->samples[line->n - 1];
        at.time = t;
        return at;
    }
    i = after > 0 ? after - 1 : 0;
    a = &line->samples[i];
    b = &line->samples[i + 1];
    w = b->time > a->time ? (t - a->time) / (b->time - a->time) : 1.0;
    at.time = t;
    at.head_up = a->head_up + w * (b->head_up - a->head_up);
    at.head_down = a->head_down + w * (b->head_down - a->head_down);
    at.flow_down = a->flow_down + w * (b->flow_down - a->flow_down);
    return at;
}

/* downstream_known: K_d(t), the downstream head is K_d - Zo Q_d (C+ and C- from the
 * history). */
static inline double hf_wave_downstream_known(const HfWaveLine *line, double t) {
    HfWaveSample up = hf_wave_at(line, t - line->Te);
    HfWaveSample down = hf_wave_at(line, t - 2.0 * line->Te);
    return 2.0 * up.head_up - down.head_down + line->Zo * down.flow_down;
}

/* upstream_known: K_u(t), the upstream flow is K_u + H_u / Zo. */
static inline double hf_wave_upstream_known(const HfWaveLine *line, double t) {
    HfWaveSample down = hf_wave_at(line, t - line->Te);
    return down.flow_down - down.head_down / line->Zo;
}

/* record: append a sample; forget what lies more than 2 Te behind. 0 on success. */
static inline int hf_wave_record(HfWaveLine *line, double t, double head_up, double head_down,
                                 double flow_down, HfInstance *instance) {
    HfWaveSample *s;
    if (hf_wave_reserve(line, line->n + 1, instance) != 0) return -1;
    s = &line->samples[line->n++];
    s->time = t;
    s->head_up = head_up;
    s->head_down = head_down;
    s->flow_down = flow_down;
    if (line->n > 64 && line->samples[line->n / 2].time < t - 2.0 * line->Te) {
        size_t keep = hf_wave_bisect_right(line, t - 2.0 * line->Te) - 1;
        memmove(line->samples, line->samples + keep, (line->n - keep) * sizeof(HfWaveSample));
        line->n -= keep;
    }
    return 0;
}

/* The length of to_list: the sample count, then the four columns. */
static inline size_t hf_wave_list_size(const HfWaveLine *line) { return 1 + 4 * line->n; }

/* to_list: the history as plain doubles (FMU state), [n, times, H_u, H_d, Q_d]; returns the
 * position after it. */
static inline double *hf_wave_to_list(const HfWaveLine *line, double *values) {
    size_t n = line->n, k;
    values[0] = (double)n;
    for (k = 0; k < n; k++) {
        values[1 + k] = line->samples[k].time;
        values[1 + n + k] = line->samples[k].head_up;
        values[1 + 2 * n + k] = line->samples[k].head_down;
        values[1 + 3 * n + k] = line->samples[k].flow_down;
    }
    return values + 1 + 4 * n;
}

/* from_list: the line of travel time Te and impedance Zo with the history saved by to_list
 * at values[0 .. available); *used gets its length. 0 on success. */
static inline int hf_wave_from_list(HfWaveLine *line, double Te, double Zo,
                                    const double *values, size_t available, size_t *used,
                                    HfInstance *instance) {
    double count = available > 0 ? values[0] : 0.0;
    int whole = count >= 2.0 && count == floor(count) && count <= (double)available;
    size_t n = whole ? (size_t)count : 0, k;
    if (!whole || 1 + 4 * n > available)
        return hf_error(instance, "saved state: %zu values do not hold a wave history (a count "
                                  "of at least 2 samples, then 4 values a sample); the count "
                                  "is %g", available, count);
    hf_wave_line(line, Te, Zo);
    if (hf_wave_reserve(line, n, instance) != 0) return -1;
    for (k = 0; k < n; k++) {
        line->samples[k].time = values[1 + k];
        line->samples[k].head_up = values[1 + n + k];
        line->samples[k].head_down = values[1 + 2 * n + k];
        line->samples[k].flow_down = values[1 + 3 * n + k];
    }
    for (k = 0; k < n; k++) { /* a history the lookups can trust: finite, times in order
                                 * (a jump's two sides share a time) */
        const HfWaveSample *s = &line->samples[k];
        if (!isfinite(s->time) || !isfinite(s->head_up) || !isfinite(s->head_down)
            || !isfinite(s->flow_down) || (k > 0 && !(s->time >= line->samples[k - 1].time)))
            return hf_error(instance, "saved state: sample %zu of the wave history is not "
                                      "finite or earlier than the one before", k);
    }
    line->n = n;
    *used = 1 + 4 * n;
    return 0;
}

/* orifice_flow: the flow q with q + ratio q|q| = drive (an orifice loss against an elastic
 * line), the root with the sign of drive, written without cancellation; ratio >= 0. */
static inline double hf_orifice_flow(double drive, double ratio) {
    double magnitude = 2.0 * fabs(drive) / (1.0 + sqrt(1.0 + 4.0 * ratio * fabs(drive)));
    return copysign(magnitude, drive);
}

/* travelling_wave.py's turbine_flow: the flow through the gate when the head upstream of it
 * is known - zo q - f q^2, the positive root of q^2 (1 + f G^2) + zo G^2 q - G^2 known = 0
 * written without cancellation; zero when known <= 0 (no head left: column separation). */
static inline double hf_turbine_flow(double known, double zo, double f, double gate) {
    double g2;
    if (known <= 0.0) return 0.0;
    g2 = gate * gate;
    return 2.0 * g2 * known / (zo * g2 + sqrt(pow(zo * g2, 2.0) + 4.0 * (1.0 + f * g2) * g2
                                               * known));
}

/* The memory of a turbine on one elastic line (Fig. 4, Fig. 6): state_to_list past the states,
 * the last gate, then the line's history (WaveLine.to_list). */
static inline size_t hf_gate_and_line_size(const HfWaveLine *line) {
    return 1 + hf_wave_list_size(line);
}

static inline void hf_gate_and_line_save(double last_gate, const HfWaveLine *line,
                                         double *buffer) {
    buffer[0] = last_gate;
    hf_wave_to_list(line, buffer + 1);
}

static inline int hf_gate_and_line_load(double *last_gate, HfWaveLine *line, double Te,
                                        double zo, const double *buffer, size_t n,
                                        HfInstance *instance) {
    size_t used = 0;
    if (n < 1) return hf_error(instance, "saved state: no memory beyond the states; expected "
                                         "the last gate and the penstock's history");
    *last_gate = buffer[0];
    if (hf_wave_from_list(line, Te, zo, buffer + 1, n - 1, &used, instance) != 0) return -1;
    if (used != n - 1)
        return hf_error(instance, "saved state: %zu values of memory, %zu expected", n,
                        1 + used);
    return 0;
}

#endif
