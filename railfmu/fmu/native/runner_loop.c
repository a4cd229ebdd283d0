/* runner_loop.c: the stepping loop of railfmu's co-simulation runner (railfmu.cosim.master.step) in C.
 *
 * The runner loads, instantiates and initialises the FMUs through fmpy; then, for runs that record Real
 * values only, it steps them here: per communication step the same FMI calls in the same order as the
 * runner's Python loop (Jacobi: every FMU's inputs, every doStep, every getReal; Gauss-Seidel: per FMU in
 * the binding's order its inputs, doStep, getReal), the same arithmetic on the inputs (extrapolation), and
 * the recorded values into the caller's rows. It runs a chunk of steps per call, so that the runner can
 * report progress and ask whether to stop between chunks, and it stops at the first call that answers
 * above fmi2Warning, saying which instance, which call and what status. Compiled per machine by
 * railfmu.fmu.binaries.host_program (ziglang), loaded by ctypes.
 */
#include <stddef.h>

#include "fmi2Functions.h"

typedef struct {
    fmi2Component c;
    fmi2DoStepTYPE *step;
    fmi2GetRealTYPE *get;
    fmi2SetRealTYPE *set;
    const fmi2ValueReference *gvr;  /* the Real values read after each step */
    size_t ng;
    double *gval;                   /* their values (the couplings' and the recording's source) */
    const fmi2ValueReference *svr;  /* the connected inputs */
    size_t ns;
    double *sval;                   /* the values set */
    const long *fsrc, *fpos;        /* per input: the source instance and the position in its gval */
    double *prev;                   /* per input: its source's value at the step before (extrapolation) */
    size_t nrec;                    /* recorded Real values: position in gval -> column of the row */
    const long *rpos, *rcol;
} rf_inst;

enum { RF_GET = 1, RF_SET = 2, RF_STEP = 3 };
enum { RF_HOLD, RF_JACOBI_EXTRAPOLATE, RF_MIDSTEP };   /* how a connected input is fed */

/* x's connected inputs from their sources' values now: held, extrapolated over the step (Jacobi, from the
 * second step: u + (u - u_before)/2) or the mid-step estimate (Gauss-Seidel: (u + u_before)/2); the status
 * of fmi2SetReal. */
static int feed(const rf_inst *in, rf_inst *x, int how) {
    for (size_t j = 0; j < x->ns; j++) {
        double u = in[x->fsrc[j]].gval[x->fpos[j]];
        if (how == RF_HOLD) {
            x->sval[j] = u;
            continue;
        }
        x->sval[j] = how == RF_JACOBI_EXTRAPOLATE ? u + 0.5 * (u - x->prev[j]) : 0.5 * (u + x->prev[j]);
        x->prev[j] = u;
    }
    return (int)x->set(x->c, x->svr, x->ns, x->sval);
}

/* a call answered above fmi2Warning: say which, and end the chunk with the steps done before this one */
#define FAIL(i, call, status) do { bad[0] = (i); bad[1] = (call); bad[2] = (status); return k - k0; } while (0)

/* Steps k = k0 .. k1-1 of t = t0 + k*h; row k+1 of data (ncol columns) gets each step's recorded values.
 * Returns the number of steps done; when a call answered above fmi2Warning, bad[0..2] = instance, call
 * (RF_GET, RF_SET, RF_STEP), status, and that step is not recorded. */
#if defined(_WIN32)
__declspec(dllexport)
#else
__attribute__((visibility("default")))
#endif
long rf_steps(rf_inst *in, long n, const long *order, int jacobi, int extrapolate, double t0, double h, long k0,
              long k1, double *data, long ncol, long *bad) {
    for (long k = k0; k < k1; k++) {
        double t = t0 + k * h;
        int st;
        if (jacobi) {
            int how = extrapolate && k > 0 ? RF_JACOBI_EXTRAPOLATE : RF_HOLD;
            for (long i = 0; i < n; i++)
                if (in[i].ns && (st = feed(in, &in[i], how)) > fmi2Warning) FAIL(i, RF_SET, st);
            for (long i = 0; i < n; i++)
                if ((st = (int)in[i].step(in[i].c, t, h, fmi2True)) > fmi2Warning) FAIL(i, RF_STEP, st);
            for (long i = 0; i < n; i++)
                if (in[i].ng && (st = (int)in[i].get(in[i].c, in[i].gvr, in[i].ng, in[i].gval)) > fmi2Warning)
                    FAIL(i, RF_GET, st);
        } else {
            for (long o = 0; o < n; o++) {
                long i = order[o];
                rf_inst *x = &in[i];
                if (x->ns && (st = feed(in, x, extrapolate ? RF_MIDSTEP : RF_HOLD)) > fmi2Warning) FAIL(i, RF_SET, st);
                if ((st = (int)x->step(x->c, t, h, fmi2True)) > fmi2Warning) FAIL(i, RF_STEP, st);
                if (x->ng && (st = (int)x->get(x->c, x->gvr, x->ng, x->gval)) > fmi2Warning) FAIL(i, RF_GET, st);
            }
        }
        double *row = data + (size_t)(k + 1) * (size_t)ncol;
        for (long i = 0; i < n; i++)
            for (size_t r = 0; r < in[i].nrec; r++) row[in[i].rcol[r]] = in[i].gval[in[i].rpos[r]];
    }
    return k1 - k0;
}
