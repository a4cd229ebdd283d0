/* A minimal non-Python FMI 2.0 co-simulation host: loads an FMU's shared library with dlopen,
 * steps it with a fixed communication step and prints one output after every step.
 * usage: fmi2_host <unzipped FMU dir> <modelIdentifier> <guid> <input vr> <input value>
 *                  <output vr> <step> <n steps> */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void *fmi2Component;
typedef int fmi2Status;
typedef struct {
    void (*logger)(void *, const char *, fmi2Status, const char *, const char *, ...);
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(void *, fmi2Status);
    void *componentEnvironment;
} fmi2CallbackFunctions;

static void logger(void *env, const char *name, fmi2Status status, const char *cat, const char *msg, ...) {
    fprintf(stderr, "[%s status=%d %s] %s\n", name, status, cat, msg);
}

#define LOAD(T, name) T name = (T)dlsym(lib, #name); if (!name) { fprintf(stderr, "no %s\n", #name); return 3; }

int main(int argc, char **argv) {
    if (argc != 9) { fprintf(stderr, "usage: see source\n"); return 2; }
    char path[4096], uri[4096];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 3; }
    typedef fmi2Component (*inst_t)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int);
    typedef fmi2Status (*setup_t)(fmi2Component, int, double, double, int, double);
    typedef fmi2Status (*mode_t)(fmi2Component);
    typedef fmi2Status (*real_t)(fmi2Component, const unsigned *, size_t, double *);
    typedef fmi2Status (*step_t)(fmi2Component, double, double, int);
    typedef void (*free_t)(fmi2Component);
    LOAD(inst_t, fmi2Instantiate) LOAD(setup_t, fmi2SetupExperiment)
    LOAD(mode_t, fmi2EnterInitializationMode) LOAD(mode_t, fmi2ExitInitializationMode)
    LOAD(real_t, fmi2SetReal) LOAD(real_t, fmi2GetReal) LOAD(step_t, fmi2DoStep)
    LOAD(mode_t, fmi2Terminate) LOAD(free_t, fmi2FreeInstance)
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = fmi2Instantiate("c_host", 1, argv[3], uri, &cb, 0, 1);
    if (!c) { fprintf(stderr, "instantiate failed\n"); return 4; }
    unsigned vin = (unsigned)atoi(argv[4]), vout = (unsigned)atoi(argv[6]);
    double uin = atof(argv[5]), h = atof(argv[7]), y;
    int n = atoi(argv[8]);
    if (fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) || fmi2EnterInitializationMode(c) ||
        fmi2SetReal(c, &vin, 1, &uin) || fmi2ExitInitializationMode(c)) return 5;
    for (int k = 0; k < n; k++) {
        fmi2Status st = fmi2DoStep(c, k * h, h, 1);
        if (st != 0) { printf("status %d at step %d\n", st, k); return 6; }
        fmi2GetReal(c, &vout, 1, &y);
        printf("%.17g\n", y);
        fflush(stdout);
    }
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    return 0;
}
