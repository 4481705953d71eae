/* The default Model.advance of hydrofmu/models/base.py, the same arithmetic in the same order,
 * and what the models share: the count of sub-steps, numbers as Python writes them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base.h"

void hf_repr(double value, char text[HF_REPR_SIZE]) {
    int digits;
    if (!isfinite(value)) {
        snprintf(text, HF_REPR_SIZE, "%s", isnan(value) ? "nan" : value > 0 ? "inf" : "-inf");
        return;
    }
    for (digits = 1; digits < 17; digits++) {
        snprintf(text, HF_REPR_SIZE, "%.*g", digits, value);
        if (strtod(text, NULL) == value) break;
    }
    if (digits == 17) snprintf(text, HF_REPR_SIZE, "%.17g", value);
    if (!strpbrk(text, ".e")) strncat(text, ".0", HF_REPR_SIZE - strlen(text) - 1);
}

int hf_sub_steps(HfInstance *instance, double h, double bound, HfCount *n) {
    double steps = ceil(h / bound - 1e-9);
    if (!(bound > 0.0) || !(steps <= 9007199254740992.0)) { /* 2^53; NaN fails too */
        char text[HF_REPR_SIZE];
        hf_repr(bound, text);
        return hf_error(instance, "internal step bound %s s gives no whole number of "
                                  "sub-steps for a step of %g s", text, h);
    }
    *n = steps > 1.0 ? (HfCount)steps : 1;
    return 0;
}

int hf_rk4_advance(const ModelData *m, HfDerivatives *f, HfLimit *limit, size_t n_states,
                   double *x, const double *u, double h, double max_step,
                   HfInstance *instance) {
    double k1[HF_RK4_MAX_STATES], k2[HF_RK4_MAX_STATES], k3[HF_RK4_MAX_STATES];
    double k4[HF_RK4_MAX_STATES], y[HF_RK4_MAX_STATES];
    HfCount n, step;
    double dt, half, sixth;
    size_t i;
    if (n_states > HF_RK4_MAX_STATES)
        return hf_error(instance, "%zu states: RK4's work arrays hold %d", n_states,
                        HF_RK4_MAX_STATES);
    if (hf_sub_steps(instance, h, max_step, &n) != 0) return -1;
    dt = h / (double)n;
    half = 0.5 * dt;
    sixth = dt / 6.0;
    for (step = 0; step < n; step++) {
        f(m, x, u, k1);
        for (i = 0; i < n_states; i++) y[i] = x[i] + half * k1[i];
        f(m, y, u, k2);
        for (i = 0; i < n_states; i++) y[i] = x[i] + half * k2[i];
        f(m, y, u, k3);
        for (i = 0; i < n_states; i++) y[i] = x[i] + dt * k3[i];
        f(m, y, u, k4);
        for (i = 0; i < n_states; i++)
            x[i] = x[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        if (limit) limit(m, x, u);
    }
    return 0;
}
