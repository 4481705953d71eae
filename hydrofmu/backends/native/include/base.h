/*
 * What every model shares (hydrofmu/models/base.py): the default Model.advance, classical
 * Runge-Kutta (RK4) in equal sub-steps with the projection onto the limits after each.
 */
#ifndef HYDROFMU_BASE_H
#define HYDROFMU_BASE_H

#include <stddef.h>

#include "hydrofmu_model.h"

#define HF_RK4_MAX_STATES 32 /* the RK4 work arrays; model_defaults.h checks HF_N_STATES */

/* A count of sub-steps: 64 bits on every platform (long is 32 bits on win64). */
typedef unsigned long long HfCount;

/* The number of sub-steps no longer than `bound` in a step of h seconds, as Python's
 * Model.advance counts them: n = max(1, ceil(h / bound - 1e-9)), into *n. A bound that is not
 * positive, or a count past 2^53 (where Python's ceil fails or the count stops being exact in
 * a double), is an error naming the bound; 0 otherwise. */
int hf_sub_steps(HfInstance *instance, double h, double bound, HfCount *n);

typedef void HfDerivatives(const ModelData *m, const double *x, const double *u, double *dx);
typedef int HfLimit(const ModelData *m, double *x, const double *u);

/* Model.advance: x after h seconds with u held, in hf_sub_steps(h, max_step) equal RK4
 * sub-steps (max_step may be INFINITY: one step), x projected by limit (NULL: none) after
 * each. n_states <= HF_RK4_MAX_STATES (an error otherwise). 0 on success. */
int hf_rk4_advance(const ModelData *m, HfDerivatives *f, HfLimit *limit, size_t n_states,
                   double *x, const double *u, double h, double max_step,
                   HfInstance *instance);

/* Python's max(a, b) and min(a, b) for numbers: the first unless the second is larger
 * (smaller). */
static inline double hf_max(double a, double b) { return b > a ? b : a; }
static inline double hf_min(double a, double b) { return b < a ? b : a; }

#endif
