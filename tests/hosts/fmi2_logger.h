/* The FMI 2.0 logger of the test hosts: every message on stderr as "[status] name (category):
 * text", the message formatted with its arguments as FMI 2.0 asks. */
#ifndef TEST_HOSTS_FMI2_LOGGER_H
#define TEST_HOSTS_FMI2_LOGGER_H

#include <stdarg.h>
#include <stdio.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list args;
    (void)env;
    va_start(args, message);
    fprintf(stderr, "[%d] %s (%s): ", (int)status, name ? name : "?", category ? category : "?");
    vfprintf(stderr, message, args);
    fputc('\n', stderr);
    va_end(args);
}

#endif
