/*
 * The models' arithmetic alone, for tools/bench_engine.py: n calls of one FMU's fmi2DoStep
 * over h in a plain C loop (no master, no exchange of values, no recording), timed with the
 * monotonic clock. Returns the wall time in seconds, or -1 if a step fails.
 */
#define _POSIX_C_SOURCE 199309L
#include <time.h>

#include "fmi2Functions.h"

double hf_time_steps(fmi2Component component, fmi2DoStepTYPE *do_step, long n, double h) {
    struct timespec begin, end;
    long i;
    clock_gettime(CLOCK_MONOTONIC, &begin);
    for (i = 0; i < n; i++)
        if (do_step(component, i * h, h, fmi2True) > fmi2Warning) return -1.0;
    clock_gettime(CLOCK_MONOTONIC, &end);
    return (double)(end.tv_sec - begin.tv_sec) + 1e-9 * (double)(end.tv_nsec - begin.tv_nsec);
}
