/* fmi2DoStep, fmi2GetReal and fmi2SetReal that do nothing and return fmi2OK: what calling an FMU through
 * fmpy costs when the FMU itself costs nothing (benchmarks/run.py, "fmpy's ctypes floor"). */
#include "fmi2Functions.h"

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set_prior) {
    (void)c; (void)t; (void)h; (void)no_set_prior;
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    (void)c; (void)vr; (void)nvr; (void)value;
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    (void)c; (void)vr; (void)nvr; (void)value;
    return fmi2OK;
}
