/* The default Model.advance of hydrofmu/models/base.py, the same arithmetic in the same order. */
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

int hf_rk4_advance(const ModelData *m, HfDerivatives *f, HfLimit *limit, size_t n_states,
                   double *x, const double *u, double h, double max_step,
                   HfInstance *instance) {
    double k1[HF_RK4_MAX_STATES], k2[HF_RK4_MAX_STATES], k3[HF_RK4_MAX_STATES];
    double k4[HF_RK4_MAX_STATES], y[HF_RK4_MAX_STATES];
    double steps = ceil(h / max_step - 1e-9);
    long n, step;
    double dt, half, sixth;
    size_t i;
    if (!(max_step > 0.0) || !(steps < 1e15)) {
        char text[HF_REPR_SIZE];
        hf_repr(max_step, text);
        return hf_error(instance, "internal step bound %s s gives no whole number of RK4 "
                                  "sub-steps for a step of %g s", text, h);
    }
    n = steps > 1.0 ? (long)steps : 1;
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
