/*
 * hydrofmu-python.so: the Python that a pythonfmu FMU runs in, made ready once per process.
 *
 * pythonfmu's binary calls the Python C API but does not link libpython: in a Python host
 * (fmpy, libcosimpy, mosaik) the host's interpreter provides it; a plain C host has none, and
 * the binary does not even load. Before the shim (shim.c) loads pythonfmu's binary it calls
 * hydrofmu_python_start_v1, which
 *
 *   - in a process that has Python already, checks its version against the FMU's minimum;
 *   - in a process without Python, loads the library of the interpreter the FMU was built with
 *     (RTLD_GLOBAL, so that pythonfmu's binary and the extension modules numpy and scipy find
 *     its symbols) and starts that interpreter as if its own executable had been run: its
 *     virtual environment, site-packages and environment variables, no signal handlers;
 *   - checks that the interpreter finds the modules the model code needs (numpy, scipy).
 *
 * Anything missing is reported as a message naming it; nothing here aborts the host (Python's
 * start goes through Py_InitializeFromConfig, which returns its error).
 *
 * The interpreter this file starts is never finalised: FMUs of one build share it, and
 * extension modules such as numpy cannot be loaded again after a Py_Finalize, so a later FMU
 * in the same process could not run. pythonfmu's binary finalises only an interpreter it
 * started itself, which it never does once this file has run.
 *
 * Every FMU carries a copy of this library and loads it RTLD_GLOBAL; the shim then calls the
 * first copy in the process's global scope, so all FMUs share one lock and two threads (or
 * two FMUs) never start Python at once. The exported name carries the version of its
 * interface, which builds of hydrofmu that differ must keep.
 *
 * What the FMU needs is in its resources folder, python.txt (written by hydrofmu/backends/build.py),
 * one "key value" pair per line: minimum (the lowest Python version the model code runs on),
 * built (the version of the build interpreter), executable, library, modules.
 */
#define _GNU_SOURCE
#include <Python.h>

#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#define EXPORT __attribute__((visibility("default")))

/* The Python C API functions used here, looked up at run time (this library links no Python). */
#define PYTHON_FUNCTIONS(F)                                                                \
    F(Py_IsInitialized) F(Py_GetVersion) F(PyConfig_InitPythonConfig)                      \
    F(PyConfig_SetBytesString) F(Py_InitializeFromConfig) F(PyConfig_Clear)                \
    F(PyStatus_Exception) F(PyEval_SaveThread) F(PyGILState_Ensure) F(PyGILState_Release)  \
    F(PyImport_ImportModule) F(PyErr_Fetch) F(PyObject_Str) F(PyUnicode_AsUTF8)            \
    F(Py_DecRef) F(PySys_GetObject) F(PyObject_CallMethod) F(PyObject_IsTrue)

static struct {
#define MEMBER(name) __typeof__(name) *name;
    PYTHON_FUNCTIONS(MEMBER)
#undef MEMBER
} api;

typedef struct {
    char minimum[32], built[32], executable[2048], library[2048], modules[256];
} Requirements;

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static char failed_start[2048]; /* set once a start of Python failed: it is not tried again */

static int read_requirements(const char *path, Requirements *r, char *message, size_t size) {
    struct { const char *key; char *value; size_t size; } fields[] = {
        {"minimum", r->minimum, sizeof r->minimum}, {"built", r->built, sizeof r->built},
        {"executable", r->executable, sizeof r->executable},
        {"library", r->library, sizeof r->library}, {"modules", r->modules, sizeof r->modules}};
    const size_t n_fields = sizeof fields / sizeof fields[0];
    char line[4200], key[64], value[4096];
    size_t i;
    FILE *file = fopen(path, "r");
    memset(r, 0, sizeof *r);
    if (!file) {
        snprintf(message, size, "cannot read %s, which says which Python this FMU needs", path);
        return 0;
    }
    while (fgets(line, sizeof line, file)) {
        if (sscanf(line, "%63s %4095[^\n]", key, value) != 2 || key[0] == '#') continue;
        for (i = 0; i < n_fields; i++) {
            if (strcmp(key, fields[i].key) != 0) continue;
            if (strlen(value) >= fields[i].size) {
                snprintf(message, size, "%s: the %s is longer than %zu characters", path, key,
                         fields[i].size - 1);
                fclose(file);
                return 0;
            }
            memcpy(fields[i].value, value, strlen(value) + 1);
        }
    }
    fclose(file);
    for (i = 0; i < n_fields; i++)
        if (!fields[i].value[0]) {
            snprintf(message, size, "%s has no line '%s'", path, fields[i].key);
            return 0;
        }
    return 1;
}

/* Major and minor of a version text ("3.11", or Py_GetVersion's "3.11.7 (main, ...)"). */
static long version_number(const char *text) {
    int major = 0, minor = 0;
    if (sscanf(text, "%d.%d", &major, &minor) != 2) return -1;
    return 100L * major + minor;
}

/* The version part ("3.11.7") of Py_GetVersion's text, in `text`. */
static const char *short_version(const char *full, char *text, size_t size) {
    size_t n = strcspn(full, " ");
    if (n >= size) n = size - 1;
    memcpy(text, full, n);
    text[n] = '\0';
    return text;
}

/* Look the API up in `where` (a library handle, or RTLD_DEFAULT: the process's global scope);
 * 0 if some function is missing (its name in *missing). */
static int bind(void *where, const char **missing) {
#define LOOKUP(name)                                                                       \
    api.name = (__typeof__(name) *)dlsym(where, #name);                                    \
    if (!api.name) {                                                                       \
        *missing = #name;                                                                  \
        return 0;                                                                          \
    }
    PYTHON_FUNCTIONS(LOOKUP)
#undef LOOKUP
    return 1;
}

/* Start the interpreter as its executable would start: Py_InitializeFromConfig reports a
 * failure (no standard library, say) as a status, where Py_Initialize would abort the host. */
static int start_interpreter(const Requirements *r, char *message, size_t size) {
    PyConfig config;
    PyStatus status;
    api.PyConfig_InitPythonConfig(&config);
    config.install_signal_handlers = 0; /* the host's signals stay the host's */
    config.parse_argv = 0;
    status = api.PyConfig_SetBytesString(&config, &config.executable, r->executable);
    if (!api.PyStatus_Exception(status))
        status = api.PyConfig_SetBytesString(&config, &config.program_name, r->executable);
    if (!api.PyStatus_Exception(status)) status = api.Py_InitializeFromConfig(&config);
    api.PyConfig_Clear(&config);
    if (api.PyStatus_Exception(status)) {
        snprintf(message, size, "starting Python %s (%s) failed: %s%s%s", r->built,
                 r->executable, status.func ? status.func : "", status.func ? ": " : "",
                 status.err_msg ? status.err_msg : "unknown error");
        snprintf(failed_start, sizeof failed_start, "%s", message);
        return 0;
    }
    api.PyEval_SaveThread(); /* release the GIL: pythonfmu takes it per call, from any thread */
    return 1;
}

/* The text of the Python exception being raised (and cleared). */
static void exception_text(char *text, size_t size) {
    PyObject *type = NULL, *value = NULL, *traceback = NULL, *str;
    const char *utf8 = NULL;
    api.PyErr_Fetch(&type, &value, &traceback);
    str = value ? api.PyObject_Str(value) : NULL;
    if (str) utf8 = api.PyUnicode_AsUTF8(str);
    snprintf(text, size, "%s", utf8 ? utf8 : "unknown error");
    api.Py_DecRef(str);
    api.Py_DecRef(type);
    api.Py_DecRef(value);
    api.Py_DecRef(traceback);
}

/* Whether the running interpreter finds every module the model code needs. They are looked
 * up (importlib.util.find_spec), not imported: the model code imports them when it runs. */
static int modules_found(const Requirements *r, char *message, size_t size) {
    char modules[sizeof r->modules], *name, *rest = NULL;
    int found = 1;
    PyGILState_STATE gil = api.PyGILState_Ensure();
    PyObject *util = api.PyImport_ImportModule("importlib.util");
    if (!util) {
        char reason[512];
        exception_text(reason, sizeof reason);
        snprintf(message, size, "the Python this FMU runs in cannot import importlib.util: %s",
                 reason);
        found = 0;
    }
    snprintf(modules, sizeof modules, "%s", r->modules);
    for (name = strtok_r(modules, " ", &rest); name && found; name = strtok_r(NULL, " ", &rest)) {
        PyObject *spec = api.PyObject_CallMethod(util, "find_spec", "s", name);
        if (!spec || api.PyObject_IsTrue(spec) != 1) {
            char reason[512], version[32];
            PyObject *executable = api.PySys_GetObject("executable");
            const char *where = executable ? api.PyUnicode_AsUTF8(executable) : NULL;
            if (spec) snprintf(reason, sizeof reason, "No module named '%s'", name);
            else exception_text(reason, sizeof reason);
            snprintf(message, size, "the Python this FMU runs in (%s, Python %s) cannot "
                     "import %s, which the model code needs (%s): pip install %s",
                     where && where[0] ? where : "the host's",
                     short_version(api.Py_GetVersion(), version, sizeof version), name,
                     reason, r->modules);
            found = 0;
        }
        api.Py_DecRef(spec);
    }
    api.Py_DecRef(util);
    api.PyGILState_Release(gil);
    return found;
}

static int start(const char *requirements_path, char *message, size_t size) {
    Requirements r;
    const char *missing = NULL;
    char version[32];
    void *python = RTLD_DEFAULT; /* the process's own Python, if it has one */
    long running;
    if (!read_requirements(requirements_path, &r, message, size)) return 0;
    if (failed_start[0]) {
        snprintf(message, size, "%s (an earlier attempt in this process)", failed_start);
        return 0;
    }
    if (!dlsym(RTLD_DEFAULT, "Py_GetVersion")) {
        /* No Python in the process: load the build interpreter's library. */
        python = dlopen(r.library, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
        if (!python) {
            snprintf(message, size, "this FMU runs Python %s, the interpreter it was built "
                     "with (%s), and cannot load its library: %s. Install that Python with "
                     "%s, build the FMU on this machine (hydrofmu build --backend python), or "
                     "use the native FMU (hydrofmu build)", r.built, r.executable, dlerror(),
                     r.modules);
            return 0;
        }
    }
    short_version(((__typeof__(Py_GetVersion) *)dlsym(python, "Py_GetVersion"))(), version,
                  sizeof version);
    running = version_number(version);
    if (running < version_number(r.minimum)) {
        snprintf(message, size, "this FMU needs Python %s or newer (its model code does), but "
                 "the host process runs Python %s: run it in a host with Python %s or "
                 "newer, or use the native FMU, which needs no Python", r.minimum, version,
                 r.minimum);
        return 0;
    }
    if (!bind(python, &missing)) {
        snprintf(message, size, "the Python library in the process (Python %s) lacks %s",
                 version, missing);
        return 0;
    }
    if (!api.Py_IsInitialized()) {
        if (running != version_number(r.built)) {
            snprintf(message, size, "the process has Python %s, not started; this FMU can "
                     "start only Python %s, the version it was built with", version, r.built);
            return 0;
        }
        if (access(r.executable, X_OK) != 0) {
            snprintf(message, size, "this FMU runs Python %s, the interpreter it was built "
                     "with, %s, which is not there (%s): build the FMU on this machine "
                     "(hydrofmu build --backend python), or use the native FMU", r.built,
                     r.executable, strerror(errno));
            return 0;
        }
        if (!start_interpreter(&r, message, size)) return 0;
    }
    return modules_found(&r, message, size);
}

/* Make the Python of this FMU ready (see above): 1 if it is, else 0 with the reason in
 * message. Thread-safe; cheap once Python runs. */
EXPORT int hydrofmu_python_start_v1(const char *requirements_path, char *message, size_t size) {
    int ready;
    pthread_mutex_lock(&lock);
    ready = start(requirements_path, message, size);
    pthread_mutex_unlock(&lock);
    return ready;
}
