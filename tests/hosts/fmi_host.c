/*
 * A plain FMI co-simulation master in C, for the tests: no Python in the process. It builds for
 * FMI 2.0 (the default) or, with -DFMI_VERSION=3, for FMI 3.0; for Linux and, cross-compiled
 * with mingw-w64, for Windows (run under wine in the tests).
 *
 * It loads FMUs that are already unzipped (FMI 2.0: binaries/linux64/<identifier>.so, or on
 * Windows binaries/win64/<identifier>.dll; FMI 3.0: binaries/x86_64-linux, x86_64-windows),
 * co-simulates them as hydrofmu's master does (values passed along the connections during
 * initialisation until they settle; steps at t0 + n h; Jacobi exchange; events applied at the
 * first communication point at or after their time) and writes every recorded output as CSV
 * with 17 significant digits.
 *
 *   fmi_host PLAN OUT.csv            one run, as the plan says
 *   fmi_host PLAN OUT.csv threads N  the same run N times at once in N threads, every
 *                                     instance its own; each thread's result must be equal
 *                                     (exit status 3 otherwise), the first is written
 *
 * The plan is a text file, one item per line:
 *   fmu NAME UNZIPPED_DIR IDENTIFIER TOKEN     (FMI 2.0: the GUID)
 *   real NAME VR VALUE                 a start value (parameter or input) set in initialisation
 *   link SOURCE VR TARGET VR           an output connected to an input
 *   event TIME NAME VR VALUE           a scheduled input change
 *   record NAME VR COLUMN              an output to record (Real)
 *   stop STOP_TIME STEP
 * Exit status: 0 done, 1 an FMI call failed (its messages are on stderr), 2 a bad plan.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef FMI_VERSION
#define FMI_VERSION 2
#endif
#if FMI_VERSION == 3
#include "fmi3Functions.h"
typedef fmi3ValueReference ValueReference;
typedef fmi3Instance Instance;
#define LINUX_PLATFORM "x86_64-linux"
#define WINDOWS_PLATFORM "x86_64-windows"
#else
#include "fmi2Functions.h"
typedef fmi2ValueReference ValueReference;
typedef fmi2Component Instance;
#define LINUX_PLATFORM "linux64"
#define WINDOWS_PLATFORM "win64"
#endif

#ifdef _WIN32
#include <windows.h>
#define PLATFORM WINDOWS_PLATFORM
#define SUFFIX ".dll"
typedef HMODULE Library;
static Library open_library(const char *path) { return LoadLibraryA(path); }
static void *library_symbol(Library l, const char *name) { return (void *)GetProcAddress(l, name); }
static void close_library(Library l) { FreeLibrary(l); }
static const char *library_error(void) { return "LoadLibrary failed"; }
typedef HANDLE Thread;
static DWORD WINAPI thread_main(LPVOID argument);
static void start_thread(Thread *t, void *argument) {
    *t = CreateThread(NULL, 0, thread_main, argument, 0, NULL);
}
static void join_thread(Thread t) {
    WaitForSingleObject(t, INFINITE);
    CloseHandle(t);
}
#else
#include <dlfcn.h>
#include <pthread.h>
#define PLATFORM LINUX_PLATFORM
#define SUFFIX ".so"
typedef void *Library;
static Library open_library(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *library_symbol(Library l, const char *name) { return dlsym(l, name); }
static void close_library(Library l) { dlclose(l); }
static const char *library_error(void) { return dlerror(); }
typedef pthread_t Thread;
static void *thread_main(void *argument);
static void start_thread(Thread *t, void *argument) {
    pthread_create(t, NULL, thread_main, argument);
}
static void join_thread(Thread t) { pthread_join(t, NULL); }
#endif

#define MAX_FMUS 16
#define MAX_ITEMS 256

typedef struct {
    char name[64], dir[1024], identifier[128], guid[128];
    Library library;
#if FMI_VERSION == 3
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter_init;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3GetFloat64TYPE *get_real;
    fmi3SetFloat64TYPE *set_real;
    fmi3DoStepTYPE *do_step;
    fmi3TerminateTYPE *terminate;
#else
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
#endif
} Fmu;

typedef struct { int fmu; ValueReference vr; double value; double time; } Setting;
typedef struct { int source; ValueReference source_vr; int target; ValueReference target_vr; } Link;
typedef struct { int fmu; ValueReference vr; char column[128]; } Record;

typedef struct {
    Fmu fmus[MAX_FMUS];
    int n_fmus;
    Setting starts[MAX_ITEMS], events[MAX_ITEMS];
    int n_starts, n_events;
    Link links[MAX_ITEMS];
    int n_links;
    Record records[MAX_ITEMS];
    int n_records;
    double stop, step;
} Plan;

typedef struct {
    const Plan *plan;
    double *data; /* (steps + 1) x (1 + records) */
    int status;
} Run;

#if FMI_VERSION == 3
static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    fprintf(stderr, "[%d] %s (%s): %s\n", (int)status, env ? (const char *)env : "?",
            category ? category : "?", message);
}
#else
#include "fmi2_logger.h"
#endif

static int find_fmu(const Plan *plan, const char *name) {
    int i;
    for (i = 0; i < plan->n_fmus; i++)
        if (strcmp(plan->fmus[i].name, name) == 0) return i;
    fprintf(stderr, "plan: no fmu named %s\n", name);
    exit(2);
}

static void *symbol(Fmu *fmu, const char *name) {
    void *f = library_symbol(fmu->library, name);
    if (!f) {
        fprintf(stderr, "%s: no symbol %s\n", fmu->identifier, name);
        exit(2);
    }
    return f;
}

static void load(Fmu *fmu) {
    char path[1400];
    snprintf(path, sizeof path, "%s/binaries/" PLATFORM "/%s" SUFFIX, fmu->dir,
             fmu->identifier);
    fmu->library = open_library(path);
    if (!fmu->library) {
        fprintf(stderr, "cannot load %s: %s\n", path, library_error());
        exit(2);
    }
#if FMI_VERSION == 3
    fmu->instantiate = (fmi3InstantiateCoSimulationTYPE *)symbol(fmu, "fmi3InstantiateCoSimulation");
    fmu->free_instance = (fmi3FreeInstanceTYPE *)symbol(fmu, "fmi3FreeInstance");
    fmu->enter_init = (fmi3EnterInitializationModeTYPE *)symbol(fmu, "fmi3EnterInitializationMode");
    fmu->exit_init = (fmi3ExitInitializationModeTYPE *)symbol(fmu, "fmi3ExitInitializationMode");
    fmu->get_real = (fmi3GetFloat64TYPE *)symbol(fmu, "fmi3GetFloat64");
    fmu->set_real = (fmi3SetFloat64TYPE *)symbol(fmu, "fmi3SetFloat64");
    fmu->do_step = (fmi3DoStepTYPE *)symbol(fmu, "fmi3DoStep");
    fmu->terminate = (fmi3TerminateTYPE *)symbol(fmu, "fmi3Terminate");
#else
    fmu->instantiate = (fmi2InstantiateTYPE *)symbol(fmu, "fmi2Instantiate");
    fmu->free_instance = (fmi2FreeInstanceTYPE *)symbol(fmu, "fmi2FreeInstance");
    fmu->setup = (fmi2SetupExperimentTYPE *)symbol(fmu, "fmi2SetupExperiment");
    fmu->enter_init = (fmi2EnterInitializationModeTYPE *)symbol(fmu, "fmi2EnterInitializationMode");
    fmu->exit_init = (fmi2ExitInitializationModeTYPE *)symbol(fmu, "fmi2ExitInitializationMode");
    fmu->get_real = (fmi2GetRealTYPE *)symbol(fmu, "fmi2GetReal");
    fmu->set_real = (fmi2SetRealTYPE *)symbol(fmu, "fmi2SetReal");
    fmu->do_step = (fmi2DoStepTYPE *)symbol(fmu, "fmi2DoStep");
    fmu->terminate = (fmi2TerminateTYPE *)symbol(fmu, "fmi2Terminate");
#endif
}

/* The calls of the master, the same in both versions. */
#if FMI_VERSION == 3
static Instance instantiate(const Fmu *f, const char *resources) {
    return f->instantiate(f->name, f->guid, resources, fmi3False, fmi3False, fmi3False,
                          fmi3False, NULL, 0, (void *)f->name, logger, NULL);
}
static int start(const Fmu *f, Instance c, double stop) {
    return f->enter_init(c, fmi3False, 0.0, 0.0, fmi3True, stop);
}
static int get_real(const Fmu *f, Instance c, const ValueReference *vr, double *value) {
    return f->get_real(c, vr, 1, value, 1);
}
static int set_real(const Fmu *f, Instance c, const ValueReference *vr, const double *value) {
    return f->set_real(c, vr, 1, value, 1);
}
static int do_step(const Fmu *f, Instance c, double t, double h) {
    fmi3Boolean event, terminate, early;
    double last;
    return f->do_step(c, t, h, fmi3True, &event, &terminate, &early, &last);
}
#else
static fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
static Instance instantiate(const Fmu *f, const char *resources) {
    return f->instantiate(f->name, fmi2CoSimulation, f->guid, resources, &callbacks, fmi2False,
                          fmi2False);
}
static int start(const Fmu *f, Instance c, double stop) {
    int status = f->setup(c, fmi2False, 0.0, 0.0, fmi2True, stop);
    return status > fmi2Warning ? status : (int)f->enter_init(c);
}
static int get_real(const Fmu *f, Instance c, const ValueReference *vr, double *value) {
    return f->get_real(c, vr, 1, value);
}
static int set_real(const Fmu *f, Instance c, const ValueReference *vr, const double *value) {
    return f->set_real(c, vr, 1, value);
}
static int do_step(const Fmu *f, Instance c, double t, double h) {
    return f->do_step(c, t, h, fmi2True);
}
#endif

static void read_plan(const char *file, Plan *plan) {
    char line[2048], word[32];
    FILE *in = fopen(file, "r");
    if (!in) {
        fprintf(stderr, "cannot read %s\n", file);
        exit(2);
    }
    memset(plan, 0, sizeof *plan);
    while (fgets(line, sizeof line, in)) {
        char a[1024], b[1024];
        unsigned vr, vr2;
        double value, time;
        if (sscanf(line, "%31s", word) != 1) continue;
        if (strcmp(word, "fmu") == 0 && plan->n_fmus < MAX_FMUS) {
            Fmu *f = &plan->fmus[plan->n_fmus++];
            if (sscanf(line, "fmu %63s %1023s %127s %127s", f->name, f->dir, f->identifier,
                       f->guid) != 4) goto bad;
        } else if (strcmp(word, "real") == 0 && plan->n_starts < MAX_ITEMS) {
            Setting *s = &plan->starts[plan->n_starts++];
            if (sscanf(line, "real %1023s %u %lf", a, &vr, &value) != 3) goto bad;
            s->fmu = find_fmu(plan, a);
            s->vr = vr;
            s->value = value;
        } else if (strcmp(word, "link") == 0 && plan->n_links < MAX_ITEMS) {
            Link *l = &plan->links[plan->n_links++];
            if (sscanf(line, "link %1023s %u %1023s %u", a, &vr, b, &vr2) != 4) goto bad;
            l->source = find_fmu(plan, a);
            l->source_vr = vr;
            l->target = find_fmu(plan, b);
            l->target_vr = vr2;
        } else if (strcmp(word, "event") == 0 && plan->n_events < MAX_ITEMS) {
            Setting *s = &plan->events[plan->n_events++];
            if (sscanf(line, "event %lf %1023s %u %lf", &time, a, &vr, &value) != 4) goto bad;
            s->time = time;
            s->fmu = find_fmu(plan, a);
            s->vr = vr;
            s->value = value;
        } else if (strcmp(word, "record") == 0 && plan->n_records < MAX_ITEMS) {
            Record *r = &plan->records[plan->n_records++];
            if (sscanf(line, "record %1023s %u %127s", a, &vr, r->column) != 3) goto bad;
            r->fmu = find_fmu(plan, a);
            r->vr = vr;
        } else if (strcmp(word, "stop") == 0) {
            if (sscanf(line, "stop %lf %lf", &plan->stop, &plan->step) != 2) goto bad;
        } else {
            goto bad;
        }
        continue;
    bad:
        fprintf(stderr, "plan: cannot read line: %s", line);
        exit(2);
    }
    fclose(in);
}

#define CHECK(call, what)                                                                 \
    if ((call) > 1 /* worse than a warning */) {                                          \
        fprintf(stderr, "%s failed\n", what);                                             \
        run->status = 1;                                                                  \
        goto done;                                                                        \
    }

/* The connected outputs, read after a step (before any event), as hydrofmu's master does. */
static void collect(const Plan *plan, Instance *c, double *values, Run *run) {
    int i;
    for (i = 0; i < plan->n_links && !run->status; i++) {
        const Link *l = &plan->links[i];
        if (get_real(&plan->fmus[l->source], c[l->source], &l->source_vr, &values[i]) > 1)
            run->status = 1;
    }
}

static void deliver(const Plan *plan, Instance *c, const double *values, Run *run) {
    int i;
    for (i = 0; i < plan->n_links && !run->status; i++) {
        const Link *l = &plan->links[i];
        if (set_real(&plan->fmus[l->target], c[l->target], &l->target_vr, &values[i]) > 1)
            run->status = 1;
    }
}

static void simulate(void *argument) {
    Run *run = (Run *)argument;
    const Plan *plan = run->plan;
    Instance c[MAX_FMUS] = {0};
    double linked[MAX_ITEMS];
    long n_steps = (long)(plan->stop / plan->step + 0.5), n;
    int i, k, pass, next_event = 0, columns = 1 + plan->n_records;
    char resources[1200];
    for (i = 0; i < plan->n_fmus; i++) {
        const Fmu *f = &plan->fmus[i];
        /* FMI 2.0: a URI; FMI 3.0: a path ending in a separator */
        snprintf(resources, sizeof resources, FMI_VERSION == 3 ? "%s/resources/"
                 : "file://%s/resources", f->dir);
        c[i] = instantiate(f, resources);
        if (!c[i]) {
            fprintf(stderr, "%s: instantiation failed\n", f->name);
            run->status = 1;
            goto done;
        }
        CHECK(start(f, c[i], plan->stop), "entering initialisation");
    }
    for (k = 0; k < plan->n_starts; k++) {
        const Setting *s = &plan->starts[k];
        CHECK(set_real(&plan->fmus[s->fmu], c[s->fmu], &s->vr, &s->value), "start value");
    }
    for (pass = 0; pass < 50 && !run->status; pass++) {
        collect(plan, c, linked, run);
        deliver(plan, c, linked, run);
    }
    if (run->status) goto done;
    for (i = 0; i < plan->n_fmus; i++)
        CHECK(plan->fmus[i].exit_init(c[i]), "ExitInitializationMode");
    for (n = 0; n <= n_steps; n++) {
        double t = n * plan->step;
        double *row = run->data + n * columns;
        row[0] = t;
        for (k = 0; k < plan->n_records; k++) {
            const Record *r = &plan->records[k];
            CHECK(get_real(&plan->fmus[r->fmu], c[r->fmu], &r->vr, &row[1 + k]), "getting a value");
        }
        if (n == n_steps) break;
        collect(plan, c, linked, run);
        while (next_event < plan->n_events
               && plan->events[next_event].time <= t + 1e-9 * (plan->stop > 1 ? plan->stop : 1)) {
            const Setting *s = &plan->events[next_event++];
            CHECK(set_real(&plan->fmus[s->fmu], c[s->fmu], &s->vr, &s->value), "event");
        }
        deliver(plan, c, linked, run);
        if (run->status) goto done;
        for (i = 0; i < plan->n_fmus; i++)
            CHECK(do_step(&plan->fmus[i], c[i], t, plan->step), "DoStep");
    }
    for (i = 0; i < plan->n_fmus; i++) plan->fmus[i].terminate(c[i]);
done:
    for (i = 0; i < plan->n_fmus; i++)
        if (c[i]) plan->fmus[i].free_instance(c[i]);
}

#ifdef _WIN32
static DWORD WINAPI thread_main(LPVOID argument) {
    simulate(argument);
    return 0;
}
#else
static void *thread_main(void *argument) {
    simulate(argument);
    return NULL;
}
#endif

int main(int argc, char **argv) {
    static Plan plan;
    Run runs[8];
    int threads = 1, i, k, columns;
    long n_steps, n;
    FILE *out;
    if (argc != 3 && !(argc == 5 && strcmp(argv[3], "threads") == 0)) {
        fprintf(stderr, "usage: fmi_host PLAN OUT.csv [threads N]\n");
        return 2;
    }
    if (argc == 5) threads = atoi(argv[4]);
    if (threads < 1 || threads > 8) return 2;
    read_plan(argv[1], &plan);
    for (i = 0; i < plan.n_fmus; i++) load(&plan.fmus[i]);
    n_steps = (long)(plan.stop / plan.step + 0.5);
    columns = 1 + plan.n_records;
    for (k = 0; k < threads; k++) {
        runs[k].plan = &plan;
        runs[k].status = 0;
        runs[k].data = (double *)calloc((size_t)(n_steps + 1) * columns, sizeof(double));
        if (!runs[k].data) return 1;
    }
    if (threads == 1) {
        simulate(&runs[0]);
    } else {
        Thread ids[8];
        for (k = 0; k < threads; k++) start_thread(&ids[k], &runs[k]);
        for (k = 0; k < threads; k++) join_thread(ids[k]);
    }
    for (k = 0; k < threads; k++)
        if (runs[k].status) return runs[k].status;
    for (k = 1; k < threads; k++)
        if (memcmp(runs[k].data, runs[0].data, (size_t)(n_steps + 1) * columns * sizeof(double)))
            return 3;
    out = fopen(argv[2], "w");
    if (!out) return 2;
    fprintf(out, "time");
    for (i = 0; i < plan.n_records; i++) fprintf(out, ",%s", plan.records[i].column);
    fputc('\n', out);
    for (n = 0; n <= n_steps; n++) {
        for (i = 0; i < columns; i++)
            fprintf(out, "%s%.17g", i ? "," : "", runs[0].data[n * columns + i]);
        fputc('\n', out);
    }
    fclose(out);
    for (k = 0; k < threads; k++) free(runs[k].data);
    for (i = 0; i < plan.n_fmus; i++) close_library(plan.fmus[i].library);
    return 0;
}
