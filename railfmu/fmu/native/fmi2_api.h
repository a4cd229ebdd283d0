/* fmi2_api.h: the FMI 2.0 functions a small native host calls, looked up by name in a loaded FMU library.
 * Shared by railfmu's doctor host (doctor_host.c) and the benchmarks' call host (benchmarks/native/). */
#ifndef RAILFMU_FMI2_API_H
#define RAILFMU_FMI2_API_H

#include <stddef.h>

#include "fmi2Functions.h"

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_;
    fmi2DoStepTYPE *step;
    fmi2GetRealTYPE *get_real;
    fmi2TerminateTYPE *terminate;
    fmi2FreeInstanceTYPE *free_instance;
} Fmi2Api;

/* Fill api with find(lib, name) for each function; the name of the first one missing, or NULL. */
static const char *fmi2_api_load(Fmi2Api *api, void *lib, void *(*find)(void *, const char *)) {
    static const char *const names[] = {"fmi2Instantiate", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
                                        "fmi2ExitInitializationMode", "fmi2DoStep", "fmi2GetReal", "fmi2Terminate",
                                        "fmi2FreeInstance"};
    void **slots[] = {(void **)&api->instantiate, (void **)&api->setup, (void **)&api->enter,
                      (void **)&api->exit_, (void **)&api->step, (void **)&api->get_real,
                      (void **)&api->terminate, (void **)&api->free_instance};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++)
        if (!(*slots[i] = find(lib, names[i]))) return names[i];
    return NULL;
}

#endif
