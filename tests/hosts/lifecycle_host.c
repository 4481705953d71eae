/*
 * A plain C host (no Python in the process) that loads, runs, frees and unloads two FMI 2.0
 * co-simulation FMUs, A and B, in the orders that real hosts use, for the tests of the
 * pythonfmu FMUs' life cycle (tests/test_python_in_c_hosts.py).
 *
 *   lifecycle_host SCENARIO A_DIR A_ID A_GUID B_DIR B_ID B_GUID B_INPUT_VR B_INPUT B_OUTPUT_VR
 *
 * Each FMU is unzipped in its DIR; ID is its model identifier. After initialisation B's input
 * B_INPUT_VR is set to B_INPUT; when B has stepped, the host prints "B_OUTPUT <value>" (B's
 * output B_OUTPUT_VR, 17 digits). Scenarios:
 *   both     A and B are instantiated, initialised and stepped 1 s; both freed and unloaded
 *   unload   as both, but A is freed and its binary unloaded after 0.1 s, and B steps on
 *   atexit   as both, but the instances are freed by an exit handler that the host
 *            registered before it loaded the FMUs, and the binaries are never unloaded
 *   threads  four threads at once (two on A, two on B) instantiate, initialise, step 1 s and
 *            free their own instance
 * Exit status: 0 every call returned fmi2OK, 1 an FMI call did not, 2 a bad command line or a
 * binary that does not load.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define STEP 0.01
#define STOP 1.0

typedef struct {
    char dir[2048], identifier[256], guid[256], resources[2200];
    void *library;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter_init;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2GetRealTYPE *get_real;
    fmi2SetRealTYPE *set_real;
    fmi2DoStepTYPE *do_step;
} Fmu;

static Fmu fmus[2];
static fmi2Component at_exit[2];
static fmi2ValueReference b_input_vr, b_output_vr;
static double b_input;
static pthread_barrier_t start_together;

#include "fmi2_logger.h"

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

static void *symbol(Fmu *fmu, const char *name) {
    void *f = dlsym(fmu->library, name);
    if (!f) {
        fprintf(stderr, "%s: no symbol %s\n", fmu->identifier, name);
        exit(2);
    }
    return f;
}

static void load(Fmu *fmu) {
    char path[2600];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", fmu->dir, fmu->identifier);
    fmu->library = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!fmu->library) {
        fprintf(stderr, "cannot load %s: %s\n", path, dlerror());
        exit(2);
    }
    fmu->instantiate = (fmi2InstantiateTYPE *)symbol(fmu, "fmi2Instantiate");
    fmu->free_instance = (fmi2FreeInstanceTYPE *)symbol(fmu, "fmi2FreeInstance");
    fmu->setup = (fmi2SetupExperimentTYPE *)symbol(fmu, "fmi2SetupExperiment");
    fmu->enter_init = (fmi2EnterInitializationModeTYPE *)symbol(fmu, "fmi2EnterInitializationMode");
    fmu->exit_init = (fmi2ExitInitializationModeTYPE *)symbol(fmu, "fmi2ExitInitializationMode");
    fmu->get_real = (fmi2GetRealTYPE *)symbol(fmu, "fmi2GetReal");
    fmu->set_real = (fmi2SetRealTYPE *)symbol(fmu, "fmi2SetReal");
    fmu->do_step = (fmi2DoStepTYPE *)symbol(fmu, "fmi2DoStep");
}

static void unload(Fmu *fmu) {
    dlclose(fmu->library);
    fmu->library = NULL;
}

static void check(fmi2Status status, const char *call, const Fmu *fmu) {
    if (status == fmi2OK) return;
    fprintf(stderr, "%s of %s returned %d\n", call, fmu->identifier, (int)status);
    exit(1);
}

/* Instantiate and initialise; B's input is set as the command line says. */
static fmi2Component start(Fmu *fmu, const char *name) {
    fmi2Component c = fmu->instantiate(name, fmi2CoSimulation, fmu->guid, fmu->resources,
                                       &callbacks, fmi2False, fmi2False);
    if (!c) {
        fprintf(stderr, "fmi2Instantiate of %s failed\n", fmu->identifier);
        exit(1);
    }
    check(fmu->setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), "fmi2SetupExperiment", fmu);
    check(fmu->enter_init(c), "fmi2EnterInitializationMode", fmu);
    check(fmu->exit_init(c), "fmi2ExitInitializationMode", fmu);
    if (fmu == &fmus[1]) check(fmu->set_real(c, &b_input_vr, 1, &b_input), "fmi2SetReal", fmu);
    return c;
}

/* Steps n of the communication points from step `first` on. */
static void step(Fmu *fmu, fmi2Component c, int first, int n) {
    int k;
    for (k = first; k < first + n; k++)
        check(fmu->do_step(c, k * STEP, STEP, fmi2True), "fmi2DoStep", fmu);
}

static void print_b_output(fmi2Component b) {
    double value;
    check(fmus[1].get_real(b, &b_output_vr, 1, &value), "fmi2GetReal", &fmus[1]);
    printf("B_OUTPUT %.17g\n", value);
}

static void free_at_exit(void) {
    int i;
    for (i = 0; i < 2; i++)
        if (at_exit[i]) fmus[i].free_instance(at_exit[i]);
    fputs("freed at exit\n", stderr);
}

static void *thread_main(void *argument) {
    Fmu *fmu = (Fmu *)argument;
    fmi2Component c;
    pthread_barrier_wait(&start_together);
    c = start(fmu, "thread");
    step(fmu, c, 0, (int)(STOP / STEP + 0.5));
    fmu->free_instance(c);
    return NULL;
}

int main(int argc, char **argv) {
    const char *scenario;
    int i, steps = (int)(STOP / STEP + 0.5);
    fmi2Component a, b;
    if (argc != 11) {
        fprintf(stderr, "usage: lifecycle_host both|unload|atexit|threads A_DIR A_ID A_GUID "
                        "B_DIR B_ID B_GUID B_INPUT_VR B_INPUT B_OUTPUT_VR\n");
        return 2;
    }
    scenario = argv[1];
    if (strcmp(scenario, "both") && strcmp(scenario, "unload") && strcmp(scenario, "atexit")
        && strcmp(scenario, "threads")) {
        fprintf(stderr, "unknown scenario %s\n", scenario);
        return 2;
    }
    for (i = 0; i < 2; i++) {
        snprintf(fmus[i].dir, sizeof fmus[i].dir, "%s", argv[2 + 3 * i]);
        snprintf(fmus[i].identifier, sizeof fmus[i].identifier, "%s", argv[3 + 3 * i]);
        snprintf(fmus[i].guid, sizeof fmus[i].guid, "%s", argv[4 + 3 * i]);
        snprintf(fmus[i].resources, sizeof fmus[i].resources, "file://%s/resources",
                 fmus[i].dir);
    }
    b_input_vr = (fmi2ValueReference)atol(argv[8]);
    b_input = atof(argv[9]);
    b_output_vr = (fmi2ValueReference)atol(argv[10]);
    if (strcmp(scenario, "atexit") == 0) atexit(free_at_exit); /* before the FMUs load */
    load(&fmus[0]);
    load(&fmus[1]);
    if (strcmp(scenario, "threads") == 0) {
        pthread_t threads[4];
        pthread_barrier_init(&start_together, NULL, 4);
        for (i = 0; i < 4; i++) pthread_create(&threads[i], NULL, thread_main, &fmus[i % 2]);
        for (i = 0; i < 4; i++) pthread_join(threads[i], NULL);
        unload(&fmus[0]);
        unload(&fmus[1]);
        return 0;
    }
    a = start(&fmus[0], "A");
    b = start(&fmus[1], "B");
    if (strcmp(scenario, "unload") == 0) {
        step(&fmus[0], a, 0, 10);
        step(&fmus[1], b, 0, 10);
        fmus[0].free_instance(a);
        unload(&fmus[0]);
        step(&fmus[1], b, 10, steps - 10);
    } else {
        step(&fmus[0], a, 0, steps);
        step(&fmus[1], b, 0, steps);
    }
    print_b_output(b);
    if (strcmp(scenario, "atexit") == 0) {
        at_exit[0] = a;
        at_exit[1] = b;
        return 0;
    }
    if (strcmp(scenario, "both") == 0) {
        fmus[0].free_instance(a);
        unload(&fmus[0]);
    }
    fmus[1].free_instance(b);
    unload(&fmus[1]);
    return 0;
}
