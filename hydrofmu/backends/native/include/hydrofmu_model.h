/*
 * The interface between hydrofmu's generic FMI layer (src/instance.c) and one model file
 * (models/<name>.c), the C mirror of a Python model (hydrofmu/models/base.py).
 *
 * A native FMU is compiled from the generic layer, its own model file and three headers
 * generated from the model's variable table (hydrofmu/backends/native/headers.py):
 * - config.h: the model's identity, counts, the index names of the input, output, state and
 *   setpoint arrays (U_gate, Y_mech_power, X_q_penstock, S_gate_ref), the shared constants,
 *   and two structs: HfParameters, the parameters by name, and HfSetpoints;
 * - variables.h: the variable table for the generic layer (names, units, ranges, choices);
 * - model_defaults.h, which the model file includes last: the size of ModelData, the
 *   parameters read into m->p, the setpoints saved from and restored into m->s, and the
 *   default of every function below that the model file does not define.
 *
 * A model file defines struct ModelData with `HfParameters p` (m->p.Tw; the parameters of a
 * plant's n units, Tw_1 .. Tw_n, are m->p.Tw[0 .. n-1]), `HfSetpoints s` if the model has
 * setpoints, and what derives from the parameters; then its equations: model_initialize,
 * model_output, and model_derivatives or model_advance (both where it has both); and, where
 * it needs them, the others. Nothing is global: every instance has its own ModelData.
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

/* Written by model_defaults.h: the size of ModelData, for the generic layer to allocate it
 * (zeroed), and the parameters p[] (each already checked against its range) read into m->p. */
size_t model_data_size(void);
void model_read_parameters(ModelData *m, const double *p);

/* From the parameters in m->p: the constraints between them (Parameters.check_consistency)
 * and every derived coefficient (the Python model's __init__). 0 on success. Called at
 * initialisation and when a saved state is restored. Default: nothing derives. */
int model_setup(ModelData *m, HfInstance *instance);

/* Free what model_setup allocated (ModelData itself is freed by the caller). Default:
 * nothing. */
void model_release(ModelData *m);

/* Model.initialize: set the setpoints and write the steady state for the inputs u into x.
 * 0 on success. */
int model_initialize(ModelData *m, const double *u, double *x, HfInstance *instance);

/* Model.setpoint_values / restore_setpoints. Default: m->s, member by member, and then, if
 * the model file defines it, model_setpoints_changed (Model.setpoints_changed: what derives
 * from the setpoints). */
void model_setpoints(const ModelData *m, double *s);
void model_restore_setpoints(ModelData *m, const double *s);
void model_setpoints_changed(ModelData *m);

/* Model.output: y from the state x and the inputs u (limit_flag as a double). */
void model_output(const ModelData *m, const double *x, const double *u, double *y);

/* Model.advance: the state after h seconds with u held, in place. 0 on success. Default:
 * RK4 (hf_rk4_advance) in sub-steps no longer than model_step_bound (Model.step_bound;
 * default: one step), x projected by model_limit after each. */
int model_advance(ModelData *m, double *x, const double *u, double h, HfInstance *instance);
double model_step_bound(const ModelData *m, const double *x, const double *u);

/* The ODE form, for Model Exchange (config.h: HF_HAS_ODE): Model.derivatives, the switching
 * surfaces of the derivatives as event indicators (Model.event_indicators; default: none),
 * and the projection onto the admissible set applied at every event (Model.limit; returns
 * whether x changed; default: nothing to project). */
void model_derivatives(const ModelData *m, const double *x, const double *u, double *dx);
void model_event_indicators(const ModelData *m, const double *x, const double *u, double *z);
int model_limit(const ModelData *m, double *x, const double *u);

/* Memory beyond the named states (Model.state_to_list / state_from_list past the states): its
 * length in doubles, saved into and loaded from a buffer of that length. model_memory_load
 * gets the length the buffer holds; 0 on success. Default: no memory. */
size_t model_memory_size(const ModelData *m);
void model_memory_save(const ModelData *m, double *buffer);
int model_memory_load(ModelData *m, const double *buffer, size_t n, HfInstance *instance);

#endif
