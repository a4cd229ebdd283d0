/* railfmu's doctor host: loads one FMU's binary as a native (non-Python) FMI 2.0 host would, with the
 * environment it is given, and prints every message the FMU logs (logging on) and the status of each call:
 * instantiate, setup, initialise, one step, terminate, free. Used by `railfmu doctor FMU`.
 *
 * usage: railfmu_doctor_host <library> <fmuResourceLocation URI> <guid> <step size in s>
 * Exit status: 0 all OK (warnings included), 2 usage, 3 the library cannot be loaded, 4 instantiation
 * failed, 5 a call failed. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2_api.h"

#ifdef _WIN32
#  define WIN32_LEAN_AND_MEAN
#  include <windows.h>
static void *open_lib(const char *path) {
    int n = MultiByteToWideChar(CP_UTF8, 0, path, -1, NULL, 0);
    wchar_t *w = (wchar_t *)malloc(sizeof(wchar_t) * (n > 0 ? n : 1));
    if (!w) return NULL;
    MultiByteToWideChar(CP_UTF8, 0, path, -1, w, n);
    HMODULE h = LoadLibraryExW(w, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
    free(w);
    return (void *)h;
}
static void *find(void *lib, const char *name) { return (void *)GetProcAddress((HMODULE)lib, name); }
static const char *why(void) { return "LoadLibrary failed"; }
#else
#  include <dlfcn.h>
static void *open_lib(const char *path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void *find(void *lib, const char *name) { return dlsym(lib, name); }
static const char *why(void) { const char *e = dlerror(); return e ? e : "?"; }
#endif

static const char *const STATUS[] = {"OK", "Warning", "Discard", "Error", "Fatal", "Pending"};

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    char buf[16384];
    va_list ap;
    (void)env; (void)name; (void)category;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    printf("message %s: %s\n", (unsigned)status < 6 ? STATUS[status] : "?", buf);
    fflush(stdout);
}

static int report(const char *call, fmi2Status st) {
    printf("call %s: %s\n", call, (unsigned)st < 6 ? STATUS[st] : "?");
    fflush(stdout);
    return st > fmi2Warning;
}

int main(int argc, char **argv) {
    if (argc != 5) { fprintf(stderr, "usage: railfmu_doctor_host LIBRARY RESOURCE_URI GUID STEP\n"); return 2; }
    double h = atof(argv[4]);
    void *lib = open_lib(argv[1]);
    if (!lib) { printf("error: cannot load %s: %s\n", argv[1], why()); return 3; }
    Fmi2Api f;
    const char *missing = fmi2_api_load(&f, lib, find);
    if (missing) { printf("error: the library has no %s\n", missing); return 3; }
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c = f.instantiate("doctor", fmi2CoSimulation, argv[3], argv[2], &cb, fmi2False, fmi2True);
    printf("call fmi2Instantiate: %s\n", c ? "OK" : "NULL");
    fflush(stdout);
    if (!c) return 4;
    int bad = report("fmi2SetupExperiment", f.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    if (!bad) bad = report("fmi2EnterInitializationMode", f.enter(c));
    if (!bad) bad = report("fmi2ExitInitializationMode", f.exit_(c));
    if (!bad) bad = report("fmi2DoStep", f.step(c, 0.0, h, fmi2True));
    if (!bad) bad = report("fmi2Terminate", f.terminate(c));
    f.free_instance(c);
    printf("call fmi2FreeInstance: done\n");
    return bad ? 5 : 0;
}
