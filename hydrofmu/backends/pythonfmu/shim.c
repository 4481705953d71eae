/*
 * hydrofmu FMI status shim: the binary of every hydrofmu FMU.
 *
 * pythonfmu's binary reports any Python exception as fmi2Fatal (and frees the Python object),
 * and has no way for Python code to return fmi2Error. This small library sits in front of it:
 * at each fmi2Instantiate it has the Python the FMU runs in made ready (python_start.c:
 * the host's, or in a host without Python the interpreter the FMU was built with), loads
 * pythonfmu's binary from the same folder (RTLD_LOCAL, so two FMUs never share it), forwards
 * every FMI 2.0 co-simulation call, and after the calls that can fail reads the Integer
 * variable fmu_status (value reference HYDROFMU_STATUS_VR) that the Python slave sets
 * (0 OK, 1 warning, 2 discard, 3 error). An error makes the call return fmi2Error, and the
 * instance refuses further work until fmi2Reset, as the FMI standard asks.
 *
 * Logging: messages with status warning or worse always reach the host's logger; OK messages
 * only while the host has debug logging on. Messages are passed as data ("%s"), never as a
 * format string.
 *
 * The common path costs no extra call into Python: while stepping, getting Real variables and
 * setting finite Real inputs cannot fail once the value references are checked here, and a
 * successful fmi2DoStep needs no status. Anything else is settled by asking Python.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

/* The variable layout of this FMU, given by the builder (hydrofmu/backends/build.py). */
#ifndef HYDROFMU_STATUS_VR
#define HYDROFMU_STATUS_VR 0
#endif
#ifndef HYDROFMU_LAST_REAL_VR
#error "HYDROFMU_LAST_REAL_VR (Real variables are 1..HYDROFMU_LAST_REAL_VR) must be defined"
#endif
#ifndef HYDROFMU_FIRST_INPUT_VR
#error "HYDROFMU_FIRST_INPUT_VR and HYDROFMU_LAST_INPUT_VR (inputs, inclusive) must be defined"
#endif
#ifndef HYDROFMU_INTEGER_OUTPUT_VR
#define HYDROFMU_INTEGER_OUTPUT_VR -1 /* an Integer output among the Real ones (limit_flag) */
#endif
#define INNER_LIBRARY "pythonfmu-export.so"
#define PYTHON_STARTER "hydrofmu-python.so"

typedef struct {
    void *handle;
#define FMI_FUNCTION(name) name##TYPE *name;
#include "shim_functions.h"
#undef FMI_FUNCTION
} Inner;

typedef enum { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED } Mode;

typedef struct {
    fmi2Component inner;
    fmi2CallbackFunctions host;    /* the host's callbacks */
    fmi2CallbackFunctions wrapped; /* ours, given to pythonfmu */
    char *name;
    int logging_on;
    int failed;
    int broken; /* pythonfmu reported a fatal error of its own: no call but fmi2FreeInstance */
    Mode mode;
} Shim;

static Inner inner;
static int inner_loaded = 0;
static int live_instances = 0; /* of this FMU's binary: fmi2Instantiate minus fmi2FreeInstance */
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER; /* guards these and start_python */
static void release_inner(void);

static void host_log(const fmi2CallbackFunctions *host, const char *name, fmi2Status status,
                     const char *category, const char *message) {
    if (host && host->logger)
        host->logger(host->componentEnvironment, name, status, category, "%s", message);
}

/* The path of file `name` in the folder of this binary (binaries/linux64), in `path`. */
static int binary_folder_file(const char *name, char *path, size_t size) {
    Dl_info info;
    const char *slash;
    size_t length;
    if (!dladdr((void *)&binary_folder_file, &info) || !info.dli_fname) return 0;
    slash = strrchr(info.dli_fname, '/');
    length = slash ? (size_t)(slash - info.dli_fname + 1) : 0;
    if (length + strlen(name) + 1 > size) return 0;
    memcpy(path, info.dli_fname, length);
    strcpy(path + length, name);
    return 1;
}

/* Make the Python this FMU runs in ready (python_start.c): the first copy of
 * hydrofmu-python.so in the process's global scope does it for every FMU, under one lock. */
static int start_python(const fmi2CallbackFunctions *host, const char *name,
                        const char *resources) {
    static int (*start)(const char *, char *, size_t); /* found once, under the lock */
    char path[4096], requirements[4200], message[4096];
    if (!start) {
        if (!binary_folder_file(PYTHON_STARTER, path, sizeof path)
            || !dlopen(path, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE)) {
            snprintf(message, sizeof message, "hydrofmu: cannot load %s: %s", PYTHON_STARTER,
                     dlerror());
            host_log(host, name, fmi2Error, "logStatusError", message);
            return 0;
        }
        start = (int (*)(const char *, char *, size_t))dlsym(RTLD_DEFAULT,
                                                             "hydrofmu_python_start_v1");
        if (!start) {
            host_log(host, name, fmi2Error, "logStatusError",
                     "hydrofmu: " PYTHON_STARTER " has no hydrofmu_python_start_v1");
            return 0;
        }
    }
    snprintf(requirements, sizeof requirements, "%s/python.txt", resources);
    if (start(requirements, message, sizeof message)) return 1;
    host_log(host, name, fmi2Error, "logStatusError", message);
    return 0;
}

static int load_inner(const fmi2CallbackFunctions *host, const char *name) {
    char path[4096];
    if (inner_loaded) return 1;
    if (!binary_folder_file(INNER_LIBRARY, path, sizeof path)) {
        host_log(host, name, fmi2Error, "logStatusError", "hydrofmu: cannot locate the FMU binary");
        return 0;
    }
    inner.handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!inner.handle) {
        char message[4608];
        snprintf(message, sizeof message, "hydrofmu: cannot load %s: %s", path, dlerror());
        host_log(host, name, fmi2Error, "logStatusError", message);
        return 0;
    }
#define FMI_FUNCTION(fn)                                                                   \
    inner.fn = (fn##TYPE *)dlsym(inner.handle, #fn);                                       \
    if (!inner.fn) {                                                                       \
        host_log(host, name, fmi2Error, "logStatusError", "hydrofmu: missing " #fn);       \
        return 0;                                                                          \
    }
#include "shim_functions.h"
#undef FMI_FUNCTION
    inner_loaded = 1;
    atexit(release_inner);
    return 1;
}

/* Release pythonfmu's binary when this one is unloaded or the process exits.
 *
 * pythonfmu's binary keeps its Python state in a C++ global that its own library destructor
 * clears again (finalizePythonInterpreter). At process exit, with that library still loaded
 * (its unique C++ symbols make it impossible to unload), the exit handlers destroy the global
 * first and the library destructor then writes into the freed object: a use after free that
 * corrupts the heap at random ("corrupted double-linked list" as the host exits; valgrind
 * shows the invalid read in finalizePythonInterpreter). So the shim clears that state itself
 * with pythonfmu's own function, from a handler registered with atexit after pythonfmu was
 * loaded: exit handlers run in reverse order of registration, so this one runs before
 * pythonfmu's; and atexit in a shared library is bound to it, so the handler also runs when
 * the host unloads this FMU, while pythonfmu's binary is still loaded.
 *
 * Clearing it never ends Python (pythonfmu finalises only an interpreter it started, and
 * python_start.c starts it first) nor an instance (which does not hold that state). While
 * instances live (a host that frees them from its own exit handler, registered before it
 * loaded the FMU, frees them after this one ran), pythonfmu's binary stays loaded. */
static void release_inner(void) {
    void (*finalize)(void);
    pthread_mutex_lock(&lock);
    if (inner_loaded) {
        finalize = (void (*)(void))dlsym(inner.handle, "finalizePythonInterpreter");
        if (finalize) finalize();
        if (live_instances == 0) {
            inner_loaded = 0;
            dlclose(inner.handle);
        }
    }
    pthread_mutex_unlock(&lock);
}

/* The logger given to pythonfmu: filter, then pass the message on as data. */
static void shim_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                        fmi2String category, fmi2String message, ...) {
    static const char *const by_status[] = {"logAll", "logStatusWarning", "logStatusWarning",
                                            "logStatusError", "logStatusError"};
    Shim *s = (Shim *)env;
    if (!s) return;
    if (status == fmi2OK && !s->logging_on) return;
    if (status > fmi2Error) status = fmi2Error; /* the call's status says how it ended */
    if (!category) category = by_status[status];
    host_log(&s->host, name, status, category, message ? message : "");
}

#define BROKEN_TEXT "the FMU's Python side failed (an internal error, logged above); this " \
                    "instance cannot go on: free it (fmi2FreeInstance) and instantiate anew"

/* pythonfmu's status, never passed on as fmi2Fatal: a fatal error of its own (an exception
 * that escaped the Python slave) leaves the instance broken for good, and the call returns
 * fmi2Error; every later call but fmi2FreeInstance is refused. */
static fmi2Status checked(Shim *s, fmi2Status status) {
    if (status <= fmi2Error) return status;
    s->broken = s->failed = 1;
    host_log(&s->host, s->name, fmi2Error, "logStatusError", BROKEN_TEXT);
    return fmi2Error;
}

#define INNER(fn, ...) checked(s, inner.fn(s->inner, __VA_ARGS__))
#define INNER0(fn) checked(s, inner.fn(s->inner))

/* The status the Python slave recorded for the call just made. */
static fmi2Status python_status(Shim *s) {
    const fmi2ValueReference vr = HYDROFMU_STATUS_VR;
    fmi2Integer value = 0;
    if (INNER(fmi2GetInteger, &vr, 1, &value) > fmi2Warning) return fmi2Error;
    return value >= 3 ? fmi2Error : (fmi2Status)value;
}

/* Combine the inner call's status with the Python status; remember failures. */
static fmi2Status settle(Shim *s, fmi2Status status) {
    if (status <= fmi2Warning) {
        fmi2Status py = python_status(s);
        if (py > status) status = py;
    }
    if (status >= fmi2Error) s->failed = 1;
    return status;
}

static int all_in(const fmi2ValueReference vr[], size_t n, long first, long last) {
    size_t i;
    for (i = 0; i < n; i++)
        if ((long)vr[i] < first || (long)vr[i] > last
            || (long)vr[i] == HYDROFMU_INTEGER_OUTPUT_VR) return 0;
    return 1;
}

/* Gets stay allowed in error state (for diagnostics) and report only their own problems. */
static fmi2Status settle_get(Shim *s, fmi2Status status) {
    if (s->failed) return status;
    return settle(s, status);
}

#define SHIM(c)                                                                            \
    Shim *s = (Shim *)(c);                                                                 \
    if (!s) return fmi2Error;                                                              \
    if (s->broken) {                                                                       \
        host_log(&s->host, s->name, fmi2Error, "logStatusError", BROKEN_TEXT);             \
        return fmi2Error;                                                                  \
    }
#define REFUSE_IF_FAILED(fn)                                                               \
    if (s->failed) {                                                                       \
        host_log(&s->host, s->name, fmi2Error, "logStatusError",                           \
                 fn ": the instance is in error state after an earlier error; "            \
                 "call fmi2Reset or fmi2FreeInstance");                                    \
        return fmi2Error;                                                                  \
    }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

/* The folder a resources location names (a file:// URI, as FMI 2.0 gives it, or a plain
 * path), in `path`. */
static int resources_folder(const char *resources, char *path, size_t size) {
    size_t i, n = 0;
    if (!resources) return 0;
    if (strncmp(resources, "file://", 7) == 0) resources += 7;
    if (strncmp(resources, "localhost/", 10) == 0) resources += 9;
    for (i = 0; resources[i]; i++) { /* percent-decoding */
        unsigned int byte;
        if (n + 1 >= size) return 0;
        if (resources[i] == '%' && sscanf(resources + i + 1, "%2x", &byte) == 1) {
            path[n++] = (char)byte;
            i += 2;
        } else {
            path[n++] = resources[i];
        }
    }
    path[n] = '\0';
    return 1;
}

/* Whether the resources folder holds the slave's module: pythonfmu's binary crashes the host
 * when it does not (a failed constructor), so the shim looks first. */
static int has_slave_module(const char *folder) {
    char path[4200];
    FILE *file;
    snprintf(path, sizeof path, "%s/slavemodule.txt", folder);
    file = fopen(path, "r");
    if (file) fclose(file);
    return file != NULL;
}

/* Everything an instance needs before pythonfmu's binary can make one: its resources, the
 * Python it runs in, and pythonfmu's binary itself. Under the lock: two threads may
 * instantiate at once. */
static int ready_to_instantiate(fmi2Type type, fmi2String resources,
                                const fmi2CallbackFunctions *functions, fmi2String name) {
    char folder[4096];
    int ready;
    if (type != fmi2CoSimulation) {
        host_log(functions, name, fmi2Error, "logStatusError",
                 "hydrofmu FMUs support co-simulation only");
        return 0;
    }
    if (!resources_folder(resources, folder, sizeof folder) || !has_slave_module(folder)) {
        char message[4400];
        snprintf(message, sizeof message, "fmi2Instantiate: the FMU's resources folder %s has "
                 "no slavemodule.txt: give the resources location of the unzipped FMU",
                 resources ? resources : "(NULL)");
        host_log(functions, name, fmi2Error, "logStatusError", message);
        return 0;
    }
    pthread_mutex_lock(&lock);
    ready = start_python(functions, name, folder) && load_inner(functions, name);
    pthread_mutex_unlock(&lock);
    return ready;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean logging_on) {
    Shim *s;
    if (!ready_to_instantiate(type, resources, functions, name)) return NULL;
    s = (Shim *)calloc(1, sizeof *s);
    if (!s) return NULL;
    if (functions) s->host = *functions;
    s->wrapped = s->host;
    s->wrapped.logger = shim_logger;
    s->wrapped.componentEnvironment = s;
    s->name = strdup(name ? name : "");
    s->logging_on = logging_on;
    s->mode = INSTANTIATED;
    s->inner = inner.fmi2Instantiate(name, type, guid, resources, &s->wrapped, visible, fmi2True);
    if (!s->inner) {
        free(s->name);
        free(s);
        return NULL;
    }
    if (python_status(s) >= fmi2Error) {
        inner.fmi2FreeInstance(s->inner);
        free(s->name);
        free(s);
        return NULL;
    }
    pthread_mutex_lock(&lock);
    live_instances++;
    pthread_mutex_unlock(&lock);
    return s;
}

void fmi2FreeInstance(fmi2Component c) {
    Shim *s = (Shim *)c;
    if (!s) return;
    inner.fmi2FreeInstance(s->inner);
    free(s->name);
    free(s);
    pthread_mutex_lock(&lock);
    live_instances--;
    pthread_mutex_unlock(&lock);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                               const fmi2String categories[]) {
    SHIM(c);
    (void)n;
    (void)categories;
    s->logging_on = on;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolerance_defined, fmi2Real tolerance,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
    SHIM(c);
    REFUSE_IF_FAILED("fmi2SetupExperiment");
    return settle(s, INNER(fmi2SetupExperiment, tolerance_defined, tolerance, start,
                                               stop_defined, stop));
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    fmi2Status status;
    SHIM(c);
    REFUSE_IF_FAILED("fmi2EnterInitializationMode");
    status = settle(s, INNER0(fmi2EnterInitializationMode));
    if (status <= fmi2Warning) s->mode = INITIALIZATION;
    return status;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    fmi2Status status;
    SHIM(c);
    REFUSE_IF_FAILED("fmi2ExitInitializationMode");
    status = settle(s, INNER0(fmi2ExitInitializationMode));
    if (status <= fmi2Warning) s->mode = STEPPING;
    return status;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    SHIM(c);
    s->mode = TERMINATED;
    return INNER0(fmi2Terminate);
}

fmi2Status fmi2Reset(fmi2Component c) {
    fmi2Status status;
    SHIM(c);
    status = INNER0(fmi2Reset);
    if (status <= fmi2Warning) {
        s->failed = 0;
        s->mode = INSTANTIATED;
    }
    return status;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       fmi2Real value[]) {
    fmi2Status status;
    SHIM(c);
    status = INNER(fmi2GetReal, vr, n, value);
    if (s->mode == STEPPING && all_in(vr, n, 1, HYDROFMU_LAST_REAL_VR)) return status;
    return settle_get(s, status);
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer value[]) {
    SHIM(c);
    return settle_get(s, INNER(fmi2GetInteger, vr, n, value));
}

/* hydrofmu FMUs have no Boolean and no String variables: answered here, without Python (whose
 * conversion of the values pythonfmu's binary does not survive for every value reference). */
static fmi2Status no_variables(Shim *s, const char *fn, size_t n) {
    char message[256];
    if (s->failed) {
        snprintf(message, sizeof message, "%s: the instance is in error state after an earlier "
                 "error; call fmi2Reset or fmi2FreeInstance", fn);
        host_log(&s->host, s->name, fmi2Error, "logStatusError", message);
        return fmi2Error;
    }
    if (n == 0) return fmi2OK;
    snprintf(message, sizeof message, "%s: this FMU has no variables of that type", fn);
    host_log(&s->host, s->name, fmi2Error, "logStatusError", message);
    s->failed = 1;
    return fmi2Error;
}

#define NO_VARIABLES(fn, type)                                                             \
    fmi2Status fn(fmi2Component c, const fmi2ValueReference vr[], size_t n, type value[]) { \
        SHIM(c);                                                                           \
        (void)vr;                                                                          \
        (void)value;                                                                       \
        return no_variables(s, #fn, n);                                                    \
    }
NO_VARIABLES(fmi2GetBoolean, fmi2Boolean)
NO_VARIABLES(fmi2SetBoolean, const fmi2Boolean)
NO_VARIABLES(fmi2GetString, fmi2String)
NO_VARIABLES(fmi2SetString, const fmi2String)

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
    size_t i;
    int finite = 1;
    fmi2Status status;
    SHIM(c);
    REFUSE_IF_FAILED("fmi2SetReal");
    for (i = 0; i < n; i++)
        if (!isfinite(value[i])) finite = 0;
    status = INNER(fmi2SetReal, vr, n, value);
    if (!finite && status <= fmi2Warning) {
        /* Python has logged which variable; make sure the call fails even so. */
        s->failed = 1;
        return fmi2Error;
    }
    if (s->mode == STEPPING && all_in(vr, n, HYDROFMU_FIRST_INPUT_VR, HYDROFMU_LAST_INPUT_VR))
        return status;
    return settle(s, status);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer value[]) {
    SHIM(c);
    REFUSE_IF_FAILED("fmi2SetInteger");
    if (n == 0) return fmi2OK;
    return settle(s, INNER(fmi2SetInteger, vr, n, value));
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    SHIM(c);
    return settle(s, INNER(fmi2GetFMUstate, state));
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    fmi2Status status;
    SHIM(c);
    status = settle(s, INNER(fmi2SetFMUstate, state));
    return status;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    SHIM(c);
    return INNER(fmi2FreeFMUstate, state);
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    SHIM(c);
    return INNER(fmi2SerializedFMUstateSize, state, size);
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                 size_t size) {
    SHIM(c);
    return INNER(fmi2SerializeFMUstate, state, bytes, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                   fmi2FMUstate *state) {
    SHIM(c);
    return INNER(fmi2DeSerializeFMUstate, bytes, size, state);
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference unknown[],
                                        size_t n_unknown, const fmi2ValueReference known[],
                                        size_t n_known, const fmi2Real dv_known[],
                                        fmi2Real dv_unknown[]) {
    SHIM(c);
    (void)unknown; (void)n_unknown; (void)known; (void)n_known; (void)dv_known; (void)dv_unknown;
    host_log(&s->host, s->name, fmi2Error, "logStatusError",
             "fmi2GetDirectionalDerivative is not supported (providesDirectionalDerivative=false)");
    return fmi2Error;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    SHIM(c);
    (void)vr; (void)n; (void)order; (void)value;
    host_log(&s->host, s->name, fmi2Error, "logStatusError",
             "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs=false)");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real value[]) {
    SHIM(c);
    (void)vr; (void)n; (void)order; (void)value;
    host_log(&s->host, s->name, fmi2Error, "logStatusError",
             "fmi2GetRealOutputDerivatives is not supported (maxOutputDerivativeOrder=0)");
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set_prior) {
    fmi2Status status;
    SHIM(c);
    REFUSE_IF_FAILED("fmi2DoStep");
    status = INNER(fmi2DoStep, t, h, no_set_prior);
    if (status == fmi2OK) return fmi2OK; /* the common path: no extra call */
    if (status == fmi2Discard && python_status(s) >= fmi2Error) status = fmi2Error;
    if (status >= fmi2Error) s->failed = 1;
    return status;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    SHIM(c);
    host_log(&s->host, s->name, fmi2Error, "logStatusError",
             "fmi2CancelStep: this FMU steps synchronously (canRunAsynchronuously=false)");
    return fmi2Error;
}

static fmi2Status no_status(Shim *s, const char *fn) {
    char message[256];
    snprintf(message, sizeof message, "%s: this FMU steps synchronously; no status to ask", fn);
    host_log(&s->host, s->name, fmi2Discard, "logStatusDiscard", message);
    return fmi2Discard;
}

/* No asynchronous steps, hence no status to ask for (fmi2Discard, as the standard says). */
#define NO_STATUS(fn, type)                                                                \
    fmi2Status fn(fmi2Component c, const fmi2StatusKind k, type *value) {                  \
        SHIM(c);                                                                           \
        (void)k;                                                                           \
        (void)value;                                                                       \
        return no_status(s, #fn);                                                          \
    }
NO_STATUS(fmi2GetStatus, fmi2Status)
NO_STATUS(fmi2GetRealStatus, fmi2Real)
NO_STATUS(fmi2GetIntegerStatus, fmi2Integer)
NO_STATUS(fmi2GetBooleanStatus, fmi2Boolean)
NO_STATUS(fmi2GetStringStatus, fmi2String)
