/*
 * What every model shares (hydrofmu/models/base.py): the default Model.advance, classical
 * Runge-Kutta (RK4) in equal sub-steps with the projection onto the limits after each.
 */
#ifndef HYDROFMU_BASE_H
#define HYDROFMU_BASE_H

#include <stddef.h>

#include "hydrofmu_model.h"

#define HF_RK4_MAX_STATES 32

typedef void HfDerivatives(const ModelData *m, const double *x, const double *u, double *dx);
typedef int HfLimit(const ModelData *m, double *x, const double *u);

/* Model.advance: x after h seconds with u held, in n = max(1, ceil(h / max_step - 1e-9)) equal
 * RK4 sub-steps (max_step may be INFINITY: one step), x projected by limit (NULL: none) after
 * each. n_states <= HF_RK4_MAX_STATES. A step bound that is not positive, or a number of
 * sub-steps past counting, is an error (where Python's ceil fails), 0 otherwise. */
int hf_rk4_advance(const ModelData *m, HfDerivatives *f, HfLimit *limit, size_t n_states,
                   double *x, const double *u, double h, double max_step,
                   HfInstance *instance);

/* Python's max(a, b) and min(a, b) for numbers: the first unless the second is larger
 * (smaller). */
static inline double hf_max(double a, double b) { return b > a ? b : a; }
static inline double hf_min(double a, double b) { return b < a ? b : a; }

#endif
