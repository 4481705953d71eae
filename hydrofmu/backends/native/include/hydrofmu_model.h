/*
 * The interface between hydrofmu's generic FMI layer (fmi2Functions.c) and one model file
 * (models/<name>.c), the C mirror of a Python model (hydrofmu/models/base.py).
 *
 * A native FMU is compiled from the generic layer, its own model file and the generated header
 * config.h (hydrofmu/backends/native/headers.py): the model's identity, its variable table (names, value
 * references, units, ranges, start values) and its constants, written from the same table that
 * writes the model description. Each model file reads the parameters, inputs, outputs, states
 * and setpoints through the index names config.h defines (P_Tw, U_gate, Y_mech_power,
 * X_q_penstock, S_gate_ref) and implements the functions below for its own struct ModelData,
 * which holds what derives from the parameters (and any memory beyond the named states, such
 * as a travelling-wave history or a characteristics lattice). Nothing is global: every
 * instance has its own ModelData.
 *
 * The functions mirror the Python Model's methods one for one, with the same arithmetic in the
 * same order, so that the two give the same numbers (the equivalence test holds them to it).
 */
#ifndef HYDROFMU_MODEL_H
#define HYDROFMU_MODEL_H

#include <stddef.h>

typedef struct HfInstance HfInstance; /* the FMU instance, opaque to the models */
typedef struct ModelData ModelData;   /* each model file defines its own */

/* Report an error of the model (no steady state, inconsistent parameters, a state that left
 * its domain): logged with fmi2Error, the instance fails until fmi2Reset. printf-style;
 * returns -1 so that a model function can `return hf_error(...)`. */
int hf_error(HfInstance *instance, const char *format, ...)
#if defined(__MINGW32__)
    __attribute__((format(gnu_printf, 2, 3))) /* with __USE_MINGW_ANSI_STDIO: C99 formats */
#elif defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* A number as Python's repr writes it (the shortest text that reads back as the same double,
 * with ".0" on whole numbers), for messages that match the Python models'. */
#define HF_REPR_SIZE 32
void hf_repr(double value, char text[HF_REPR_SIZE]);

/* The size of ModelData, for the generic layer to allocate it (zeroed). */
size_t model_data_size(void);

/* From the parameters p[] (each already checked against its range): the constraints between
 * parameters (Parameters.check_consistency) and every derived coefficient (the Python model's
 * __init__). 0 on success. Called at initialisation and when a saved state is restored. */
int model_setup(ModelData *m, const double *p, HfInstance *instance);

/* Free what model_setup allocated (ModelData itself is freed by the caller). */
void model_release(ModelData *m);

/* Model.initialize: set the setpoints and write the steady state for the inputs u into x.
 * 0 on success. */
int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance);

/* Model.setpoint_values / restore_setpoints. */
void model_setpoints(const ModelData *m, double *s);
void model_restore_setpoints(ModelData *m, const double *s);

/* Model.output: y from the state x and the inputs u (limit_flag as a double). */
void model_output(const ModelData *m, const double *x, const double *u, double *y);

/* Model.advance: the state after h seconds with u held, in place. 0 on success. */
int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance);

/* The ODE form, for Model Exchange (config.h: HF_HAS_ODE): Model.derivatives, the switching
 * surfaces of the derivatives as event indicators (Model.event_indicators), and the projection
 * onto the admissible set applied at every event (Model.limit; returns whether x changed). */
void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx);
void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z);
int model_limit(const ModelData *m, double *x, const double *u);

/* Memory beyond the named states (Model.state_to_list / state_from_list past the states): its
 * length in doubles, saved into and loaded from a buffer of that length. Models without such
 * memory use HF_NO_MEMORY. model_memory_load gets the length the buffer holds; 0 on success. */
size_t model_memory_size(const ModelData *m);
void model_memory_save(const ModelData *m, double *buffer);
int model_memory_load(ModelData *m, const double *buffer, size_t n, HfInstance *instance);

#define HF_NO_MEMORY                                                                      \
    size_t model_memory_size(const ModelData *m) { (void)m; return 0; }                  \
    void model_memory_save(const ModelData *m, double *buffer) { (void)m; (void)buffer; } \
    int model_memory_load(ModelData *m, const double *buffer, size_t n,                   \
                          HfInstance *instance) {                                         \
        (void)m; (void)buffer; (void)instance;                                            \
        return n == 0 ? 0 : hf_error(instance, "saved state holds %zu values of memory "  \
                                               "beyond the states; this model has none", n); \
    }

/* For a model whose limits act on its outputs and derivatives only, not on its states:
 * nothing to project. */
#define HF_NOTHING_TO_PROJECT                                                             \
    int model_limit(const ModelData *m, double *x, const double *u) {                     \
        (void)m; (void)x; (void)u;                                                        \
        return 0;                                                                         \
    }

/* For an ODE form without switches: no event indicators, nothing to project. */
#define HF_NO_SWITCHES                                                                    \
    void model_event_indicators(const ModelData *m, const double *x, const double *u,     \
                                double *z) {                                              \
        (void)m; (void)x; (void)u; (void)z;                                               \
    }                                                                                     \
    HF_NOTHING_TO_PROJECT

#define HF_NO_SETPOINTS                                                                   \
    void model_setpoints(const ModelData *m, double *s) { (void)m; (void)s; }             \
    void model_restore_setpoints(ModelData *m, const double *s) { (void)m; (void)s; }

#endif
