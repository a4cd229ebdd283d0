/* The FMI call costs as a native host sees them: loads one FMU's binary, initialises it, takes a few steps,
 * then times fmi2DoStep and fmi2GetReal of the value references given, each repeated N times.
 *
 * usage: fmi_call_host <library> <fmuResourceLocation URI> <guid> <N> <step size in s> <vr>...
 * Prints "doStep_us <mean>" and "getReal_us <mean>" (microseconds per call). Exit status 0, 2 usage,
 * 3 the library cannot be loaded, 4 instantiation failed, 5 a call failed. Linux and macOS. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fmi2_api.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env; (void)name; (void)category;
    if (status > fmi2Warning) fprintf(stderr, "FMU: %s\n", message);
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void *find(void *lib, const char *name) { return dlsym(lib, name); }

int main(int argc, char **argv) {
    if (argc < 6) { fprintf(stderr, "usage: fmi_call_host LIBRARY RESOURCE_URI GUID N STEP VR...\n"); return 2; }
    long n = atol(argv[4]);
    double h = atof(argv[5]);
    size_t nvr = (size_t)(argc - 6);
    fmi2ValueReference *vr = (fmi2ValueReference *)calloc(nvr ? nvr : 1, sizeof *vr);
    fmi2Real *val = (fmi2Real *)calloc(nvr ? nvr : 1, sizeof *val);
    if (!vr || !val || n <= 0 || !(h > 0)) return 2;
    for (size_t i = 0; i < nvr; i++) vr[i] = (fmi2ValueReference)strtoul(argv[6 + i], NULL, 10);
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "cannot load %s: %s\n", argv[1], dlerror()); return 3; }
    Fmi2Api f;
    const char *missing = fmi2_api_load(&f, lib, find);
    if (missing) { fprintf(stderr, "the library has no %s\n", missing); return 3; }
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = f.instantiate("bench", fmi2CoSimulation, argv[3], argv[2], &cb, fmi2False, fmi2False);
    if (!c) return 4;
    if (f.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning || f.enter(c) > fmi2Warning ||
        f.exit_(c) > fmi2Warning) return 5;
    long k = 0;
    for (; k < 10; k++)
        if (f.step(c, (double)k * h, h, fmi2True) > fmi2Warning) return 5;
    double t0 = now();
    for (long i = 0; i < n; i++, k++)
        if (f.step(c, (double)k * h, h, fmi2True) > fmi2Warning) return 5;
    double t1 = now();
    for (long i = 0; i < n; i++)
        if (f.get_real(c, vr, nvr, val) > fmi2Warning) return 5;
    double t2 = now();
    printf("doStep_us %.6f\ngetReal_us %.6f\n", (t1 - t0) / (double)n * 1e6, (t2 - t1) / (double)n * 1e6);
    f.terminate(c);
    f.free_instance(c);
    return 0;
}
