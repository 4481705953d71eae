/*
 * The benchmark's floor (tools/bench.py): a native FMU with a model's ports that computes
 * nothing. Every output is 1 (limit_flag 0), there is no state; the generic FMI layer around it
 * is the one every native hydrofmu FMU has, so stepping it costs what the FMI calls and the
 * master cost, and nothing of the model. It has no parameters (no HfParameters), no setpoints
 * and no states; model_defaults.h writes the rest.
 */
#include "config.h"
#include "hydrofmu_model.h"

struct ModelData {
    int unused;
};

int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance) {
    (void)m; (void)u; (void)x; (void)instance;
    return 0;
}

void model_output(const ModelData *m, const double *x, const double *u, double *y) {
    int i;
    (void)m; (void)x; (void)u;
    for (i = 0; i < HF_N_OUTPUTS; i++) y[i] = 1.0;
#if HF_LIMIT_FLAG_OUTPUT >= 0
    y[HF_LIMIT_FLAG_OUTPUT] = 0.0;
#endif
}

int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance) {
    (void)m; (void)x; (void)u; (void)h; (void)instance;
    return 0;
}

#include "model_defaults.h"
