"""railfmu benchmarks: model throughput, co-simulation overhead, sweep scaling and memory.

Usage (from the repository root)::

    python benchmarks/run.py [--quick] [--out benchmarks/results.json] [--fmu-dir DIR]

Prints a table and writes it, with the machine and every raw number, as JSON.
``benchmarks/README.md`` explains each measurement and its target.

The FMUs are built from the current sources into a temporary directory (about 1 s)
unless ``--fmu-dir`` names a directory of FMUs built from them. Heavy parts run in
fresh subprocesses (JIT warm-up, sweeps, peak memory) so that every number is what a
user's process sees.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

#: The speed and memory targets (see benchmarks/README.md).
TARGET_REALTIME = 100.0      # Bogie12, default accuracy, one core: simulated s per wall s
TARGET_OVERHEAD = 1.3        # co-simulation stepping time / direct integration stepping time
TARGET_FMU_SHARE = 0.90      # Bogie12 FMU stepping throughput under the runner / direct throughput
TARGET_GET10_US = 0.5        # fmi2GetReal of 10 outputs from a native host [us]
TARGET_STEP_ABOVE_FLOOR_US = 3.0   # a stateless FMU's doStep above fmpy's own call cost [us]
TARGET_EFFICIENCY = 0.80     # 2-worker sweep: t1 / (2 t2)
TARGET_MEM_GROWTH = 0.05     # "flat": RSS growth over the last 90 % of a 100-run sweep, fraction of the peak

# durations [s of simulated time] and sizes: full, quick
SIZES = {
    "full": dict(direct=10.0, python=2.0, fmu=10.0, cosim=10.0, sweep_runs=16, sweep_stop=10.0,
                 mem_runs=100, mem_stop=0.5, repeats=3, short_repeats=9),
    "quick": dict(direct=2.0, python=0.5, fmu=1.0, cosim=2.0, sweep_runs=4, sweep_stop=1.0,
                  mem_runs=100, mem_stop=0.05, repeats=1, short_repeats=1),
}


# --------------------------------------------------------------------------- machine
def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = os.getloadavg()
    except OSError:
        load = (math.nan,) * 3
    from railfmu import jit
    try:
        import numba
        nb = numba.__version__
    except Exception:  # noqa: BLE001
        nb = None
    import numpy
    import scipy
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "platform": platform.platform(), "numpy": numpy.__version__, "scipy": scipy.__version__,
            "numba": nb, "compiled_kernels": jit.AVAILABLE, "load_average_at_start": list(load)}


def rss_kb(pid: int | str = "self", field: str = "VmRSS") -> int:
    """Resident set size [kB] of a process from /proc (0 if unreadable); ``field="VmHWM"`` gives its peak.

    (``getrusage().ru_maxrss`` is not used for peaks: on Linux a child inherits its parent's
    high-water mark at fork, so a small child of a big benchmark process would report the parent's.)
    """
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def children_of(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d.name))
    return out


# --------------------------------------------------------------------------- scenarios
def write_scenarios(d: Path, size: dict) -> dict[str, Path]:
    """Scenario files of the benchmarks (data, like scenarios/*.toml)."""
    d.mkdir(parents=True, exist_ok=True)
    track = ('[fmus.track]\nfmu = "TrackCurvature"\nparameters = { L_tan = 0.0, L_tr1 = 0.0, '
             'L_circ = 100000.0, L_tr2 = 0.0, R = 6250.0, phi_c = 0.0 }\n')
    conn = ('[[connections]]\nfrom = "track.curvature"\nto = "bogie.curvature"\n\n'
            '[[connections]]\nfrom = "track.cant"\nto = "bogie.cant"\n')
    files = {
        "bogie_alone": f"""[scenario]
name = "bench_bogie12"
stop = {size['fmu']}
step = 0.005

[fmus.bogie]
fmu = "Bogie12"

[record]
signals = ["bogie.y1", "bogie.QP_L1"]
""",
        "rig_alone": f"""[scenario]
name = "bench_roller_rig"
stop = {size['fmu']}
step = 0.005

[fmus.rig]
fmu = "RollerRig"

[record]
signals = ["rig.y1", "rig.psi1"]
""",
    }
    speeds = np.linspace(150.0, 400.0, size["sweep_runs"]).round(3).tolist()
    files["sweep_speed"] = f"""[scenario]
name = "bench_sweep"
stop = {size['sweep_stop']}
step = 0.005

{track}
[fmus.bogie]
fmu = "Bogie12"

[inputs]
"bogie.a_gy" = 0.0
"bogie.a_gz" = 0.0

{conn}
[record]
signals = ["bogie.QP_L1", "bogie.y1"]

[metrics]
QP_L1_max = {{ signal = "bogie.QP_L1", kind = "max" }}

[[sweep.axis]]
name = "V"
targets = ["bogie.V", "track.V"]
unit = "km/h"
values = {speeds}
"""
    # the same sweep with runs ten times as long (100 s each): how the 2 workers scale when the runs, not the
    # fixed start of the workers, make up the sweep
    files["sweep_long"] = files["sweep_speed"].replace(f"stop = {size['sweep_stop']}",
                                                      f"stop = {10 * size['sweep_stop']}") \
        .replace('name = "bench_sweep"', 'name = "bench_sweep_long"')
    mem_speeds = np.linspace(100.0, 400.0, size["mem_runs"]).round(4).tolist()
    files["sweep_memory"] = files["sweep_speed"].replace(f"stop = {size['sweep_stop']}",
                                                        f"stop = {size['mem_stop']}") \
        .replace(f"values = {speeds}", f"values = {mem_speeds}").replace('name = "bench_sweep"',
                                                                         'name = "bench_sweep_memory"')
    out = {}
    for k, text in files.items():
        p = d / f"{k}.toml"
        p.write_text(text)
        out[k] = p
    return out


def truncated(sc, stop: float):
    """The scenario ``sc`` with another stop time."""
    from railfmu.cosim.scenario import parse_scenario
    raw = dict(sc.raw)
    raw["scenario"] = dict(raw["scenario"], stop=stop)
    return parse_scenario(raw, sc.path)


# --------------------------------------------------------------------------- (a) direct throughput
def best_of(fn, repeats: int) -> float:
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def best_of_interleaved(fns: dict, repeats: int, rounds: int = 5) -> dict:
    """The best wall time of each function of ``fns``, measured in ``rounds`` alternating rounds of
    ``repeats`` calls, so that a passing load on the machine affects each alike."""
    best = {k: math.inf for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            best[k] = min(best[k], best_of(fn, repeats))
    return best


def direct_throughput(model_cls, T: float, repeats: int, python: bool = False) -> dict:
    from railfmu.integrate import RK4, simulate
    m = model_cls()
    if python:
        m.use_python()
    h = getattr(model_cls, "DEFAULT_STEP", 5e-4)
    x0 = m.initial_state({"y1": 1e-3})
    simulate(m, min(T, 0.05), x0=x0, integrator=RK4(h))     # warm-up (JIT cache load)
    wall = best_of(lambda: simulate(m, T, x0=x0, integrator=RK4(h)), repeats)
    return {"simulated_s": T, "step_s": h, "wall_s": wall, "realtime_factor": T / wall,
            "path": "compiled" if m.compiled else "python"}


#: Bogie12 direct at the validated accuracy: simulated s per wall s on one core.
TARGET_REALTIME_KERNEL = 250.0


def bogie12_profile(T: float, repeats: int) -> dict:
    """Where Bogie12's direct time goes: the fused RK4 kernel alone over ``T`` s (RK4 at 0.5 ms: 4 right-hand
    sides per step, 8000 per simulated second, no Python inside), one output evaluation called from Python,
    and the whole ``simulate`` (outputs every 5 ms, all in one call of the advance-and-output kernel); the
    rest of ``simulate`` is its cost per output sample (the outputs and each interval's set-up, compiled,
    and the Python of the call)."""
    from railfmu.integrate import RK4, simulate
    from railfmu.models.bogie12 import Bogie12
    m = Bogie12()
    h = Bogie12.DEFAULT_STEP
    x0 = m.initial_state({"y1": 1e-3})
    u = m.default_inputs().reshape(1, -1)
    n = int(round(T / h))
    m.rk4_steps(x0, u, 0.0, h, 10)                      # warm-up (JIT cache load)
    kernel = best_of(lambda: m.rk4_steps(x0, u, 0.0, h, n), repeats)
    k_out = 2000
    m.outputs(0.0, x0, u[0])
    t = time.perf_counter()
    for _ in range(k_out):
        m.outputs(0.0, x0, u[0])
    out_us = (time.perf_counter() - t) / k_out * 1e6
    simulate(m, min(T, 0.05), x0=x0, integrator=RK4(h))
    whole = best_of(lambda: simulate(m, T, x0=x0, integrator=RK4(h)), repeats)
    samples = int(round(T / 5e-3))
    return {"simulated_s": T, "step_s": h, "rhs_per_simulated_s": 4 / h, "kernel_wall_s": kernel,
            "kernel_realtime_factor": T / kernel, "rhs_us": kernel / (4 * n) * 1e6, "outputs_us": out_us,
            "simulate_wall_s": whole, "simulate_realtime_factor": T / whole,
            "rest_per_sample_us": (whole - kernel) / samples * 1e6, "kernel_fraction": kernel / whole,
            "path": "compiled" if m.compiled else "python"}


#: Cost of a run on irregular track over the same run on perfect track: at most this.
TARGET_IRREGULARITY_RATIO = 1.3


def irregular_stage_inputs(m, V: float, n: int, h: float) -> np.ndarray:
    """Bogie12's inputs at the three RK4 stage times of ``n`` steps of ``h`` [s] at speed ``V`` [m/s] on
    tangent track with the irregularity of TrackIrregularity's defaults (German low disturbance)."""
    from railfmu.models.irregularity import TrackIrregularity
    irr = TrackIrregularity()
    t = np.repeat(np.arange(n) * h, 3) + np.tile([0.0, 0.5, 1.0], n) * h
    U = np.zeros((3 * n, len(m.INPUTS)))
    U[:, 0] = V
    names = m.input_names()
    cols = [names.index(v.name) for v in irr.OUTPUTS]
    for i, tt in enumerate(t):
        U[i, cols] = irr.outputs(tt, np.array([V * tt]), np.array([V]))
    return U


def irregularity_cost(T: float, repeats: int, chunk: int = 10) -> dict:
    """Bogie12 at 300 km/h on tangent track, RK4 0.5 ms through the fused kernel in chunks of ``chunk``
    steps (a 5 ms communication step), with the irregularity of German low-disturbance track (the
    TrackIrregularity model's outputs at every stage time, computed beforehand) against the same run
    with the same 21 inputs all 0 (perfect track). Returns the wall times and their ratio."""
    from railfmu.models.bogie12 import Bogie12
    m = Bogie12()
    if not m.compiled:
        return {"error": "compiled kernels not available"}
    h = Bogie12.DEFAULT_STEP
    n = int(round(T / h))
    U = irregular_stage_inputs(m, 300.0 / 3.6, n, h)
    flat = U.copy()
    flat[:, 5:] = 0.0
    x0 = m.initial_state({"y1": 1e-3})

    def run(UU):
        x = x0
        for k in range(n // chunk):
            x = m.rk4_steps(x, UU[3 * k * chunk:3 * (k + 1) * chunk], 0.0, h, chunk)
        return x

    run(U[:3 * chunk * 2])
    w = best_of_interleaved({"irregular": lambda: run(U), "perfect": lambda: run(flat)}, repeats)
    w_irr, w_flat = w["irregular"], w["perfect"]
    return {"simulated_s": T, "step_s": h, "chunk_steps": chunk, "wall_irregular_s": w_irr,
            "wall_perfect_s": w_flat, "ratio": w_irr / w_flat}


def geometry_cost(T: float, repeats: int, chunk: int = 10) -> dict:
    """Bogie12 at 200 km/h on German low-disturbance tangent track (fused RK4, 0.5 ms, chunks of
    ``chunk`` steps) on the S1002/60E1 1:40 contact table against the same run on the G1 cone: the
    cost of the table lookups. Returns the wall times and their ratio."""
    from railfmu.models.bogie12 import Bogie12
    cone, table = Bogie12(), Bogie12(geometry="S1002-60E1-1:40")
    if not (cone.compiled and table.compiled):
        return {"error": "compiled kernels not available"}
    h = Bogie12.DEFAULT_STEP
    n = int(round(T / h))
    U = irregular_stage_inputs(cone, 200.0 / 3.6, n, h)
    runs = {}
    for key, m in (("cone", cone), ("table", table)):
        x0 = m.initial_state({"y1": 1e-3})

        def run(m=m, x0=x0):
            x = x0
            for k in range(n // chunk):
                x = m.rk4_steps(x, U[3 * k * chunk:3 * (k + 1) * chunk], 0.0, h, chunk)
            return x

        run()
        runs[key] = run
    walls = best_of_interleaved(runs, repeats)
    return {"simulated_s": T, "step_s": h, "wall_table_s": walls["table"], "wall_cone_s": walls["cone"],
            "ratio": walls["table"] / walls["cone"]}


def flexible_track_cost(T: float, repeats: int, chunk: int = 10) -> dict:
    """Bogie12 at 300 km/h on German low-disturbance tangent track (fused RK4, chunks of ``chunk`` steps, G1) on
    the flexible track (16 more states) against the same run on the rigid track: the cost per step at the same
    0.5 ms, and the cost of a run at each track's own step (rigid 0.5 ms, flexible FLEXIBLE_TRACK_STEP).
    Returns the wall times and both ratios."""
    from railfmu.models.bogie12 import FLEXIBLE_TRACK_STEP, Bogie12
    rigid, flexible = Bogie12(), Bogie12(track="flexible")
    if not (rigid.compiled and flexible.compiled):
        return {"error": "compiled kernels not available"}
    runs = {}
    for key, m, h in (("rigid", rigid, Bogie12.DEFAULT_STEP), ("flexible_same_step", flexible, Bogie12.DEFAULT_STEP),
                      ("flexible_own_step", flexible, FLEXIBLE_TRACK_STEP)):
        n = int(round(T / h))
        U = irregular_stage_inputs(m, 300.0 / 3.6, n, h)
        x0 = m.initial_state({"y1": 1e-3})

        def run(m=m, x0=x0, U=U, n=n, h=h):
            x = x0
            for k in range(n // chunk):
                x = m.rk4_steps(x, U[3 * k * chunk:3 * (k + 1) * chunk], 0.0, h, chunk)
            if x is None:
                raise RuntimeError("flexible_track_cost: a run diverged")
            return x

        run()
        runs[key] = run
    w = best_of_interleaved(runs, repeats)
    return {"simulated_s": T, "step_rigid_s": Bogie12.DEFAULT_STEP, "step_flexible_s": FLEXIBLE_TRACK_STEP,
            "wall_rigid_s": w["rigid"], "wall_flexible_same_step_s": w["flexible_same_step"],
            "wall_flexible_own_step_s": w["flexible_own_step"],
            "ratio_same_step": w["flexible_same_step"] / w["rigid"], "ratio_own_step": w["flexible_own_step"] / w["rigid"]}


# --------------------------------------------------------------------------- (a') against a previous commit
#: Throughput ratio (this tree / the previous commit) below which the speed has fallen.
TARGET_SPEED_RATIO = 0.95

_THROUGHPUT_CHILD = r"""
import json, sys, time
sys.path.insert(0, {src!r})
from railfmu.integrate import RK4, simulate
from railfmu.models.bogie12 import Bogie12
from railfmu.models.roller_rig import RollerRig
assert Bogie12.__module__ and sys.modules["railfmu"].__file__.startswith({src!r}), sys.modules["railfmu"].__file__
out = {{}}
for cls in (Bogie12, RollerRig):
    m = cls()
    h = getattr(cls, "DEFAULT_STEP", 5e-4)
    x0 = m.initial_state({{"y1": 1e-3}})
    simulate(m, 0.05, x0=x0, integrator=RK4(h))
    best = float("inf")
    for _ in range({repeats}):
        t = time.process_time()
        simulate(m, {T!r}, x0=x0, integrator=RK4(h))
        best = min(best, time.process_time() - t)
    out[cls.__name__] = {T!r} / best
print(json.dumps(out))
"""


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], cwd=str(ROOT), capture_output=True, text=True, check=True).stdout.strip()


def against_previous_commit(T: float, repeats: int, rev: str = "HEAD~1", rounds: int = 3) -> dict:
    """Direct Bogie12 and RollerRig throughput of this tree and of commit ``rev``, in one run.

    ``rev``'s ``railfmu/`` is exported with ``git archive`` into a temporary directory; the two
    trees are measured in alternating fresh subprocesses (``rounds`` each, best of ``repeats`` (at least 5) runs of
    ``T`` simulated seconds each), so that machine load affects both alike; the time is the process's
    CPU time, which other processes on a shared machine disturb less than the wall clock. The ratio is
    this tree's simulated seconds per CPU second over ``rev``'s; the working tree counts as "this tree"
    (uncommitted changes included).
    """
    commit = _git("rev-parse", "--short", rev)
    with tempfile.TemporaryDirectory(prefix="railfmu-bench-prev-") as d:
        tar = subprocess.run(["git", "archive", commit, "railfmu"], cwd=str(ROOT), capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", d], input=tar.stdout, check=True)
        best: dict[str, dict[str, float]] = {"this": {}, "previous": {}}
        for _ in range(rounds):
            for which, src in (("previous", d), ("this", str(ROOT))):
                r = child(_THROUGHPUT_CHILD.format(src=src, T=T, repeats=max(5, repeats)))
                for k, v in r.items():
                    best[which][k] = max(best[which].get(k, 0.0), v)
    return {"previous_commit": commit, "simulated_s": T,
            **{k: {"this_realtime": best["this"][k], "previous_realtime": best["previous"][k],
                   "ratio": best["this"][k] / best["previous"][k]} for k in best["this"]}}


# --------------------------------------------------------------------------- (a, b) runner
def timed_run(sc, fmu_dir: Path, overrides=None) -> dict:
    """run_scenario wall time, and the stepping phase timed through the progress callback."""
    from railfmu.cosim.master import run_scenario
    marks: list[tuple[int, float]] = []
    t = time.perf_counter()
    r = run_scenario(sc, overrides=overrides, fmu_dir=fmu_dir,
                     progress=lambda done, n: marks.append((done, time.perf_counter())))
    wall = time.perf_counter() - t
    if r.status != "ok":
        raise RuntimeError(f"benchmark run {sc.name} failed: {r.message}")
    (n0, t0), (n1, t1) = marks[0], marks[-1]
    per_step = (t1 - t0) / (n1 - n0)
    return {"wall_s": wall, "stepping_s": per_step * sc.n_steps, "steps": sc.n_steps, "result": r}


def fmu_throughput(path: Path, fmu_dir: Path, repeats: int) -> dict:
    from railfmu.cosim.scenario import load_scenario
    sc = load_scenario(path)
    best = None
    for _ in range(repeats):
        r = timed_run(sc, fmu_dir)
        if best is None or r["wall_s"] < best["wall_s"]:
            best = r
    T = sc.stop - sc.start
    return {"simulated_s": T, "comm_step_s": sc.step, "wall_s": best["wall_s"], "stepping_s": best["stepping_s"],
            "realtime_factor": T / best["wall_s"], "realtime_factor_stepping": T / best["stepping_s"]}


def direct_earthquake_curve(sc) -> dict:
    """The earthquake_curve chain without FMI: the same three models, step and Gauss-Seidel order; the bogie
    steps by its advance-and-output kernel, one call per communication step, as its FMU does."""
    from railfmu.integrate import RK4, ModelRhs
    from railfmu.models.bogie12 import Bogie12
    from railfmu.models.earthquake import Earthquake
    from railfmu.models.track import TrackCurvature
    from railfmu.parameters.earthquake import earthquake_default
    from railfmu.parameters.track_layout import track_layout_default

    t_start = time.perf_counter()
    spec = {f.instance: f for f in sc.fmus}

    def params(ps, inst):
        fields = {k: v for k, v in spec[inst].parameters.items() if k in ps}
        return ps.with_overrides(fields, source="benchmark") if fields else ps

    track = TrackCurvature(params(track_layout_default(), "track"))
    quake = Earthquake(params(earthquake_default(), "quake"))
    from railfmu.parameters import get_parameter_set
    bogie = Bogie12(params(get_parameter_set("cheng2012"), "bogie"))
    V_b = sc.inputs.get("bogie.V", bogie.default_inputs()[0])
    V_t = sc.inputs.get("track.V", track.default_inputs()[0])
    rk_t = RK4(getattr(TrackCurvature, "DEFAULT_STEP", 5e-4))
    rk_b = RK4(Bogie12.DEFAULT_STEP)
    t0, h, N = sc.start, sc.step, sc.n_steps
    ut = np.array([V_t])
    xt = track.initial_state()
    xb = bogie.initial_state()
    kc = track.outputs(t0, xt, ut)
    ag = quake.outputs(t0, np.zeros(0), np.zeros(0))
    ub = np.array([V_b, kc[0], kc[1], ag[0], ag[1]])
    y1 = np.empty(N + 1)
    qp = np.empty(N + 1)
    yb = bogie.outputs(t0, xb, ub)
    y1[0], qp[0] = xb[0], yb[0]
    ts, Xb, Yb = np.empty(2), np.empty((1, len(xb))), np.empty((1, len(yb)))
    t_loop = time.perf_counter()
    for k in range(N):
        t = t0 + k * h
        t1 = t + h
        xt = rk_t.advance(ModelRhs(track, u=ut), t, xt, t1)
        track.check_state(t1, xt)
        kc = track.outputs(t1, xt, ut)
        ag = quake.outputs(t1, np.zeros(0), np.zeros(0))
        ub = np.array([V_b, kc[0], kc[1], ag[0], ag[1]])
        ts[0], ts[1] = t, t1
        if bogie.advance_samples(xb, ub, ts, rk_b.h, Xb, Yb) == 1:   # one compiled call, as the FMU's doStep
            xb, yb = Xb[0].copy(), Yb[0]
        else:
            xb = rk_b.advance(ModelRhs(bogie, u=ub), t, xb, t1)
            bogie.check_state(t1, xb)
            yb = bogie.outputs(t1, xb, ub)
        y1[k + 1], qp[k + 1] = xb[0], yb[0]
    t_end = time.perf_counter()
    return {"wall_s": t_end - t_start, "stepping_s": t_end - t_loop, "y1": y1, "QP_L1": qp}


def cosim_overhead(fmu_dir: Path, T: float, repeats: int) -> dict:
    from railfmu.cosim.scenario import load_scenario
    sc = truncated(load_scenario("earthquake_curve"), T)
    co = None
    for _ in range(repeats):
        r = timed_run(sc, fmu_dir)
        if co is None or r["wall_s"] < co["wall_s"]:
            co = r
    direct_earthquake_curve(truncated(sc, min(T, 0.1)))      # warm-up
    di = None
    for _ in range(repeats):
        r = direct_earthquake_curve(sc)
        if di is None or r["wall_s"] < di["wall_s"]:
            di = r
    res = co["result"]
    y1_c = res["bogie.y1"]
    qp_c = res["bogie.QP_L1"]
    agree = {"y1_max_abs_diff_m": float(np.max(np.abs(y1_c - di["y1"]))),
             "y1_max_abs_m": float(np.max(np.abs(di["y1"]))),
             "QP_L1_max_abs_diff": float(np.max(np.abs(qp_c - di["QP_L1"])))}
    return {"simulated_s": T, "comm_step_s": sc.step, "cosim_wall_s": co["wall_s"],
            "cosim_stepping_s": co["stepping_s"], "direct_wall_s": di["wall_s"],
            "direct_stepping_s": di["stepping_s"], "ratio_total": co["wall_s"] / di["wall_s"],
            "ratio_stepping": co["stepping_s"] / di["stepping_s"],
            "cosim_realtime_factor": T / co["wall_s"], "direct_realtime_factor": T / di["wall_s"],
            "agreement": agree}


class _FmiCallTimer:
    """Patch the master's per-step FMI calls (:class:`railfmu.cosim.master._Calls`: fmi2DoStep, fmi2GetReal,
    fmi2SetReal through ctypes) to add up their wall time and count, while the context is open."""

    METHODS = ("step", "get", "set")

    def __init__(self):
        self.seconds = 0.0
        self.calls = 0

    def __enter__(self):
        from railfmu.cosim.master import _Calls
        self._saved = {m: getattr(_Calls, m) for m in self.METHODS}
        for name, fn in self._saved.items():
            setattr(_Calls, name, self._timed(fn))
        return self

    def _timed(self, fn):
        def call(*args, **kw):
            t = time.perf_counter()
            try:
                return fn(*args, **kw)
            finally:
                self.seconds += time.perf_counter() - t
                self.calls += 1
        return call

    def __exit__(self, *exc):
        from railfmu.cosim.master import _Calls
        for name, fn in self._saved.items():
            setattr(_Calls, name, fn)


def vehicle_cost(fmu_dir: Path, T: float, repeats: int) -> dict:
    """The whole vehicle (tests/data/vehicle_release.toml: a CarBody on two Bogie12s, 5 ms, Gauss-Seidel) through
    the FMUs against the one-piece Vehicle on the same run; and the one-piece vehicle's real-time factor."""
    from railfmu.analysis.vehicle_study import RELEASE, release_start
    from railfmu.cosim.scenario import load_scenario
    from railfmu.integrate import RK4, simulate
    sc = truncated(load_scenario(RELEASE), T)
    v, x0, u = release_start(sc)
    run = lambda: simulate(v, T, x0=x0, inputs=lambda t: u, integrator=RK4(v.DEFAULT_STEP), dt_out=sc.step)  # noqa: E731
    simulate(v, 0.05, x0=x0, inputs=lambda t: u)        # warm-up (JIT cache load)
    direct = best_of(run, repeats)
    co = min((timed_run(sc, fmu_dir) for _ in range(repeats)), key=lambda r: r["stepping_s"])
    return {"simulated_s": T, "direct_wall_s": direct, "direct_realtime_factor": T / direct,
            "cosim_wall_s": co["wall_s"], "cosim_stepping_s": co["stepping_s"],
            "ratio_stepping": co["stepping_s"] / direct, "path": "compiled" if v.compiled else "python"}


def master_time_split(fmu_dir: Path, T: float, repeats: int) -> dict:
    """The stepping phase of earthquake_curve in the runner's Python loop (``RAILFMU_RUNNER_LOOP=python``: the
    C loop's calls cannot be timed one by one from Python) split into the FMI calls the master makes (their
    sum is the floor: what the FMUs and the ctypes calls cost) and the master's own time (the rest)."""
    from railfmu.cosim.master import run_scenario
    from railfmu.cosim.scenario import load_scenario
    sc = truncated(load_scenario("earthquake_curve"), T)
    best = None
    saved = os.environ.get("RAILFMU_RUNNER_LOOP")
    os.environ["RAILFMU_RUNNER_LOOP"] = "python"
    try:
        best = _timed_split(sc, fmu_dir, repeats, run_scenario)
    finally:
        if saved is None:
            os.environ.pop("RAILFMU_RUNNER_LOOP", None)
        else:
            os.environ["RAILFMU_RUNNER_LOOP"] = saved
    best["master_own_fraction"] = best["master_own_us"] / best["step_us"]
    return best


def _timed_split(sc, fmu_dir: Path, repeats: int, run_scenario) -> dict:
    best = None
    for _ in range(repeats):
        marks: list[tuple[int, float, float, int]] = []
        with _FmiCallTimer() as timer:
            r = run_scenario(sc, fmu_dir=fmu_dir, progress=lambda done, n: marks.append(
                (done, time.perf_counter(), timer.seconds, timer.calls)))
        if r.status != "ok":
            raise RuntimeError(f"benchmark run {sc.name} failed: {r.message}")
        (n0, t0, f0, c0), (n1, t1, f1, c1) = marks[0], marks[-1]
        steps = n1 - n0
        if steps <= 0:
            raise RuntimeError(f"benchmark run {sc.name}: the progress callback saw no stepping")
        got = {"steps": steps, "step_us": (t1 - t0) / steps * 1e6, "fmi_calls_us": (f1 - f0) / steps * 1e6,
               "fmi_calls_per_step": (c1 - c0) / steps}
        got["master_own_us"] = got["step_us"] - got["fmi_calls_us"]
        if best is None or got["step_us"] < best["step_us"]:
            best = got
    return best


def fmi_call_costs(fmu_dir: Path, n: int = 2000) -> dict:
    """Wall time of single FMI calls [us] on the Earthquake FMU (no states: doStep is the adapter's own cost
    plus two interpolations) and on Bogie12 (setReal of one input)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    out = {}
    tmp = Path(tempfile.mkdtemp(prefix="railfmu-bench-fmi-"))
    try:
        slaves = {}
        for name in ("Earthquake", "Bogie12"):
            path = str(fmu_dir / f"{name}.fmu")
            md = read_model_description(path, validate=False)
            s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, unzipdir=str(tmp / name)),
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name.lower())
            s.instantiate()
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
            vr = {v.name: v.valueReference for v in md.modelVariables}
            slaves[name] = (s, vr)
        q, vq = slaves["Earthquake"]
        b, vb = slaves["Bogie12"]
        h = 0.005
        t = time.perf_counter()
        for k in range(n):
            q.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        out["doStep_stateless_us"] = (time.perf_counter() - t) / n * 1e6
        ids = [vq["a_gy"]]
        t = time.perf_counter()
        for _ in range(n):
            q.getReal(ids)
        out["getReal_1_us"] = (time.perf_counter() - t) / n * 1e6
        ids = [vq["a_gy"], vq["a_gz"]]
        t = time.perf_counter()
        for _ in range(n):
            q.getReal(ids)
        out["getReal_2_us"] = (time.perf_counter() - t) / n * 1e6
        iv = [vb["a_gy"]]
        t = time.perf_counter()
        for _ in range(n):
            b.setReal(iv, [0.0])
        out["setReal_1_us"] = (time.perf_counter() - t) / n * 1e6
        for s, _ in slaves.values():
            s.terminate()
            s.freeInstance()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


def fmpy_floor(n: int = 20000) -> dict:
    """fmpy's own cost of a call [us]: ``FMU2Slave.doStep`` and ``getReal`` of 1 and 10 value references on
    functions that do nothing (``benchmarks/native/noop_fmi2.c``), put in the place of an FMU's (fmpy 0.3.32
    keeps its ctypes functions in ``FMU2Slave._functions``)."""
    import ctypes
    from fmpy.fmi2 import FMU2Slave
    from railfmu.fmu.binaries import host_library_name, host_program
    lib = ctypes.CDLL(str(host_program(ROOT / "benchmarks" / "native" / "noop_fmi2.c", "bench-noop",
                                       host_library_name("noop_fmi2"), shared=True)))
    s = FMU2Slave.__new__(FMU2Slave)   # no FMU: only the call path fmpy puts in front of a C function
    s.component, s.fmiCallLogger, s._functions = None, None, {}
    for name, args in (("fmi2DoStep", [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]),
                       ("fmi2GetReal", [ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint), ctypes.c_size_t,
                                        ctypes.POINTER(ctypes.c_double)])):
        f = lib[name]
        f.argtypes, f.restype = args, ctypes.c_int
        f.argnames = ["c", "a", "b", "d"]
        s._functions[name] = f
    out = {}
    t = time.perf_counter()
    for k in range(n):
        s.doStep(currentCommunicationPoint=k * 0.005, communicationStepSize=0.005)
    out["doStep_us"] = (time.perf_counter() - t) / n * 1e6
    for m in (1, 10):
        vrs = list(range(m))
        t = time.perf_counter()
        for _ in range(n):
            s.getReal(vrs)
        out[f"getReal_{m}_us"] = (time.perf_counter() - t) / n * 1e6
    return out


def native_call_costs(fmu_dir: Path, n: int = 20000) -> dict:
    """FMI call costs [us] from railfmu's own native host (``benchmarks/native/fmi_call_host.c``, no Python in
    the host): fmi2DoStep of the stateless Earthquake FMU, and fmi2GetReal of 10 outputs of Bogie12."""
    from fmpy import extract, read_model_description
    from railfmu.fmu.binaries import host_program
    exe = host_program(ROOT / "benchmarks" / "native" / "fmi_call_host.c", "bench-host", "fmi_call_host", ["-ldl"])
    out = {}
    tmp = Path(tempfile.mkdtemp(prefix="railfmu-bench-native-"))
    try:
        for name, key in (("Earthquake", "doStep_stateless_us"), ("Bogie12", "getReal_10_outputs_us")):
            path = fmu_dir / f"{name}.fmu"
            md = read_model_description(str(path), validate=False)
            d = Path(extract(str(path), unzipdir=str(tmp / name)))
            ident = md.coSimulation.modelIdentifier
            lib = d / "binaries" / ("darwin64" if sys.platform == "darwin" else "linux64") / \
                (ident + (".dylib" if sys.platform == "darwin" else ".so"))
            outs = [str(v.valueReference) for v in md.modelVariables if v.causality == "output"][-10:]
            p = subprocess.run([str(exe), str(lib), (d / "resources").as_uri(), md.guid, str(n), "0.005", *outs],
                               capture_output=True, text=True, timeout=600)
            if p.returncode != 0:
                raise RuntimeError(f"fmi_call_host on {name} failed ({p.returncode}): {p.stderr[-2000:]}")
            got = dict(line.split() for line in p.stdout.split("\n") if line.strip())
            out[key] = float(got["doStep_us" if key.startswith("doStep") else "getReal_us"])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out


# --------------------------------------------------------------------------- subprocess helpers
_SWEEP_CHILD = r"""
import json, os, sys, time, tempfile
from pathlib import Path
sys.path.insert(0, {root!r})
from benchmarks.run import rss_kb, children_of
from railfmu.cosim.scenario import load_scenario
from railfmu.cosim.sweep import run_sweep
sc = load_scenario({path!r})
series = []
times = []
me = os.getpid()
def on_result(s):
    times.append(time.perf_counter() - t)
    kids = children_of(me)
    series.append([len(series) + 1, rss_kb(), sum(rss_kb(k) for k in kids), max([rss_kb(k) for k in kids] or [0]),
                   rss_kb(field="VmHWM"), sum(rss_kb(k, "VmHWM") for k in kids)])
out = tempfile.mkdtemp(prefix="railfmu-bench-sweep-")
t = time.perf_counter()
res = run_sweep(sc, Path(out), workers={workers}, fmu_dir=Path({fmu_dir!r}), progress=False, on_result=on_result)
wall = time.perf_counter() - t
import shutil; shutil.rmtree(out, ignore_errors=True)
print(json.dumps({{"wall_s": wall, "runs": len(res), "series": series, "result_s": times,
                  "hwm_self_kb": rss_kb(field="VmHWM")}}))
"""

_RUN_CHILD = r"""
import json, sys, time
sys.path.insert(0, {root!r})
from pathlib import Path
from benchmarks.run import rss_kb
from railfmu.cosim.scenario import load_scenario
from railfmu.cosim.master import run_scenario
t = time.perf_counter()
r = run_scenario(load_scenario({name!r}), fmu_dir=Path({fmu_dir!r}))
print(json.dumps({{"wall_s": time.perf_counter() - t, "status": r.status,
                  "hwm_self_kb": rss_kb(field="VmHWM")}}))
"""

_JIT_CHILD = r"""
import json, sys, time
sys.path.insert(0, {root!r})
t = time.perf_counter()
try:
    import numba
except Exception:
    numba = None
t_numba = time.perf_counter() - t
from railfmu import jit
from railfmu.models.warmup import warm_up
w = warm_up()
print(json.dumps({{"numba_import_s": t_numba, "warm_up_s": w, "available": jit.AVAILABLE}}))
"""


_COSIM_CHILD = r"""
import json, sys
sys.path.insert(0, {root!r})
from pathlib import Path
from benchmarks.run import cosim_overhead
r = cosim_overhead(Path({fmu_dir!r}), {T!r}, 1)
print(json.dumps(r))
"""


def child(code: str, env: dict | None = None, timeout: float = 900) -> dict:
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout,
                       env=env or os.environ.copy(), cwd=str(ROOT))
    if p.returncode != 0:
        raise RuntimeError(f"benchmark subprocess failed (exit status {p.returncode}); its script:\n{code}\n"
                           f"its stdout:\n{p.stdout[-2000:]}\nits stderr:\n{p.stderr[-3000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def jit_warm_up() -> dict:
    env = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="railfmu-bench-cache-") as cache:
        env["RAILFMU_CACHE_DIR"] = cache
        cold = child(_JIT_CHILD.format(root=str(ROOT)), env)
        warm = child(_JIT_CHILD.format(root=str(ROOT)), env)
        # the same load with numba's whole compiler set-up first, as numba itself loads a cached function
        full = child(_JIT_CHILD.format(root=str(ROOT)), dict(env, RAILFMU_FULL_CACHE_LOAD="1"))
    return {"available": cold["available"], "numba_import_s": warm["numba_import_s"],
            "compile_cold_cache_s": cold["warm_up_s"], "load_warm_cache_s": warm["warm_up_s"],
            "load_warm_cache_full_setup_s": full["warm_up_s"]}


def steady_throughput(result_s: list[float], workers: int) -> tuple[float, float]:
    """Runs per second [1/s] of a sweep once each of its ``workers`` has sent its first result, and when that
    was [s after the sweep's start]: the runs finished after the ``workers``-th result over the time from it to
    the last. With runs of equal length this is the workers' summed rate, free of the sweep's start cost."""
    t = sorted(result_s)
    if len(t) <= workers:
        return math.nan, t[-1] if t else math.nan
    return (len(t) - workers) / (t[-1] - t[workers - 1]), t[workers - 1]


def sweep_scaling(path: Path, fmu_dir: Path, repeats: int = 1) -> dict:
    """The sweep with 1 and with 2 workers, each in a fresh process, alternating, ``repeats`` times: the
    fastest of each (a run slowed by the machine's other work would make the efficiency too high or too
    low), with every wall time kept."""
    ones, twos = [], []
    for _ in range(repeats):
        ones.append(child(_SWEEP_CHILD.format(root=str(ROOT), path=str(path), workers=1, fmu_dir=str(fmu_dir))))
        twos.append(child(_SWEEP_CHILD.format(root=str(ROOT), path=str(path), workers=2, fmu_dir=str(fmu_dir))))
    r1 = min(ones, key=lambda r: r["wall_s"])
    r2 = min(twos, key=lambda r: r["wall_s"])
    x1, first1 = steady_throughput(r1["result_s"], 1)
    x2, first2 = steady_throughput(r2["result_s"], 2)
    return {"runs": r1["runs"], "t1_s": r1["wall_s"], "t2_s": r2["wall_s"],
            "runs_per_s_1": r1["runs"] / r1["wall_s"], "runs_per_s_2": r2["runs"] / r2["wall_s"],
            "efficiency": r1["wall_s"] / (2.0 * r2["wall_s"]),
            "steady_runs_per_s_1": x1, "steady_runs_per_s_2": x2, "steady_efficiency": x2 / (2.0 * x1),
            "first_results_s_1": first1, "first_results_s_2": first2,
            "result_s_1": r1["result_s"], "result_s_2": r2["result_s"],
            "t1_all_s": [r["wall_s"] for r in ones], "t2_all_s": [r["wall_s"] for r in twos]}


def memory(path: Path, fmu_dir: Path) -> dict:
    run = child(_RUN_CHILD.format(root=str(ROOT), name="earthquake_curve", fmu_dir=str(fmu_dir)))
    sw = child(_SWEEP_CHILD.format(root=str(ROOT), path=str(path), workers=2, fmu_dir=str(fmu_dir)))
    # runs done, parent kB, workers' sum kB, largest worker kB, parent peak kB, workers' peaks summed kB
    s = np.array(sw["series"], dtype=float)
    total = s[:, 1] + s[:, 2]
    n = len(s)
    i10 = max(0, n // 10 - 1)
    growth_total = float(total[-1] - total[i10])
    growth_worker = float(s[-1, 3] - s[i10, 3])
    k = np.arange(i10, n)
    slope = float(np.polyfit(s[k, 0], total[k], 1)[0]) if len(k) > 2 else 0.0
    peak = float(max(total.max(), 1.0))
    return {"three_fmu_run_peak_rss_mb": run["hwm_self_kb"] / 1024.0,
            "sweep_runs": sw["runs"], "sweep_wall_s": sw["wall_s"],
            "sweep_parent_peak_rss_mb": sw["hwm_self_kb"] / 1024.0,
            "sweep_workers_peak_rss_sum_mb": float(s[:, 5].max()) / 1024.0,
            "sweep_peak_rss_mb": (sw["hwm_self_kb"] + float(s[:, 5].max())) / 1024.0,
            "sweep_total_rss_max_sampled_mb": peak / 1024.0,
            "sweep_total_rss_at_10pct_mb": float(total[i10]) / 1024.0,
            "sweep_total_rss_at_end_mb": float(total[-1]) / 1024.0,
            "growth_last_90pct_mb": growth_total / 1024.0,
            "largest_worker_growth_last_90pct_mb": growth_worker / 1024.0,
            "slope_kb_per_run": slope,
            "growth_fraction": growth_total / peak,
            "series_kb": sw["series"]}


# --------------------------------------------------------------------------- table
def rows_of(r: dict) -> list[tuple[str, str, str, str]]:
    a = r["throughput"]
    rows = []

    def ok(v: bool | None) -> str:
        return "-" if v is None else ("yes" if v else "NO")

    ic = r.get("irregularity", {})
    if "ratio" in ic:
        rows.append(("Bogie12 on German low-disturbance track / on perfect track (same run, fused RK4)",
                     f"{ic['ratio']:.2f}x the wall time", f"<= {TARGET_IRREGULARITY_RATIO:g}x",
                     ok(ic["ratio"] <= TARGET_IRREGULARITY_RATIO)))
    elif ic:
        rows.append(("Bogie12 on irregular / on perfect track", f"not measured ({ic['error']})", "", "-"))
    gc = r.get("geometry", {})
    if "ratio" in gc:
        rows.append(("Bogie12 on the S1002/60E1 table / on the G1 cone (irregular track, fused RK4)",
                     f"{gc['ratio']:.2f}x the wall time", "", "-"))
    elif gc:
        rows.append(("Bogie12 on the S1002/60E1 table / on the G1 cone", f"not measured ({gc['error']})", "", "-"))
    ft = r.get("flexible_track", {})
    if "ratio_same_step" in ft:
        rows.append(("Bogie12 on the flexible / on the rigid track (irregular track, fused RK4, same run)",
                     f"{ft['ratio_same_step']:.2f}x the wall time at 0.5 ms; {ft['ratio_own_step']:.2f}x at its "
                     f"{ft['step_flexible_s'] * 1e3:g} ms", "", "-"))
    elif ft:
        rows.append(("Bogie12 on the flexible / on the rigid track", f"not measured ({ft['error']})", "", "-"))
    for name in ("Bogie12", "RollerRig"):
        d = a[f"{name}_direct"]
        tgt = f">= {TARGET_REALTIME:g}x" if name == "Bogie12" else ""
        met = d["realtime_factor"] >= TARGET_REALTIME if name == "Bogie12" else None
        rows.append((f"{name} direct, {d['path']} (simulate, RK4 h = {d['step_s'] * 1e3:g} ms)",
                     f"{d['realtime_factor']:.1f}x real time", tgt, ok(met)))
        p = a[f"{name}_python"]
        rows.append((f"{name} direct, pure Python (reference path)", f"{p['realtime_factor']:.1f}x real time",
                     "", "-"))
        f = a[f"{name}_fmu"]
        rows.append((f"{name} FMU under railfmu runner ({f['comm_step_s'] * 1e3:g} ms comm. step)",
                     f"{f['realtime_factor']:.1f}x real time ({f['realtime_factor_stepping']:.1f}x stepping)",
                     "", "-"))
        share = f["realtime_factor_stepping"] / d["realtime_factor"]
        rows.append((f"{name} FMU stepping under the runner / direct throughput", f"{100 * share:.0f} %",
                     f">= {100 * TARGET_FMU_SHARE:g} %" if name == "Bogie12" else "",
                     ok(share >= TARGET_FMU_SHARE) if name == "Bogie12" else "-"))
    bp = r.get("bogie12_profile")
    if bp:
        rows.append((f"Bogie12 fused RK4 kernel alone, {bp['path']} ({bp['rhs_per_simulated_s']:.0f} rhs per simulated s)",
                     f"{bp['kernel_realtime_factor']:.0f}x real time ({bp['rhs_us']:.2f} us per rhs)",
                     f">= {TARGET_REALTIME_KERNEL:g}x", ok(bp["kernel_realtime_factor"] >= TARGET_REALTIME_KERNEL)))
        rows.append(("  Bogie12 simulate: kernel share / the rest per 5 ms output sample",
                     f"{100 * bp['kernel_fraction']:.0f} % / {bp['rest_per_sample_us']:.1f} us "
                     f"(an outputs call from Python {bp['outputs_us']:.1f} us)", "", "-"))
    v = r.get("vs_previous") or {}
    if "error" in v:
        rows.append(("direct throughput against a previous commit", f"not measured ({v['error']})", "", "-"))
    elif v:
        for name in ("Bogie12", "RollerRig"):
            rows.append((f"{name} direct, this tree / commit {v['previous_commit']} (same run)",
                         f"{v[name]['ratio']:.3f} ({v[name]['this_realtime']:.0f}x / "
                         f"{v[name]['previous_realtime']:.0f}x, simulated s per CPU s)",
                         f">= {TARGET_SPEED_RATIO:g}", ok(v[name]["ratio"] >= TARGET_SPEED_RATIO)))
    vc = r.get("vehicle")
    if vc:
        rows.append(("Vehicle (car body + 2 bogies, 58 states) one piece, " + vc["path"],
                     f"{vc['direct_realtime_factor']:.1f}x real time", "", "-"))
        rows.append(("Vehicle through 3 FMUs (5 ms, Gauss-Seidel) / one piece, stepping",
                     f"{vc['ratio_stepping']:.2f} ({vc['cosim_stepping_s']:.2f} s / {vc['direct_wall_s']:.2f} s)",
                     "", "-"))
    c = r["cosim_overhead"]
    rows.append(("earthquake_curve co-sim / direct, whole run (incl. FMU load)",
                 f"{c['ratio_total']:.2f} ({c['cosim_wall_s']:.2f} s / {c['direct_wall_s']:.2f} s)", "", "-"))
    rows.append(("earthquake_curve co-sim / direct, stepping",
                 f"{c['ratio_stepping']:.2f} ({c['cosim_stepping_s']:.2f} s / {c['direct_stepping_s']:.2f} s)",
                 f"<= {TARGET_OVERHEAD:g}", ok(c["ratio_stepping"] <= TARGET_OVERHEAD)))
    c = r["cosim_overhead_python"]
    rows.append(("  the same, pure-Python models (RAILFMU_JIT=0), stepping",
                 f"{c['ratio_stepping']:.2f} ({c['cosim_stepping_s']:.2f} s / {c['direct_stepping_s']:.2f} s)",
                 "", "-"))
    m = r.get("master_time_split")
    if m:
        rows.append(("earthquake_curve co-sim step, Python loop: FMI calls + master's own time",
                     f"{m['step_us']:.0f} us = {m['fmi_calls_us']:.0f} us in {m['fmi_calls_per_step']:.0f} calls "
                     f"+ {m['master_own_us']:.0f} us master ({100 * m['master_own_fraction']:.0f} %)", "", "-"))
    f = r["fmi_call_costs"]
    rows.append(("FMI call cost through fmpy: doStep (stateless FMU) / getReal / setReal",
                 f"{f['doStep_stateless_us']:.1f} / {f['getReal_1_us']:.1f} / {f['setReal_1_us']:.1f} us", "", "-"))
    fl = r.get("fmpy_floor")
    if fl:
        rows.append(("fmpy's ctypes floor (functions that do nothing): doStep / getReal of 1 / of 10",
                     f"{fl['doStep_us']:.1f} / {fl['getReal_1_us']:.1f} / {fl['getReal_10_us']:.1f} us", "", "-"))
        above = f["doStep_stateless_us"] - fl["doStep_us"]
        rows.append(("stateless FMU's doStep above fmpy's floor", f"{above:.1f} us",
                     f"<= {TARGET_STEP_ABOVE_FLOOR_US:g} us", ok(above <= TARGET_STEP_ABOVE_FLOOR_US)))
    nc = r.get("native_call_costs")
    if nc:
        rows.append(("from railfmu's C host: fmi2GetReal of 10 outputs (Bogie12)", f"{nc['getReal_10_outputs_us']:.2f} us",
                     f"<= {TARGET_GET10_US:g} us", ok(nc["getReal_10_outputs_us"] <= TARGET_GET10_US)))
        rows.append(("from railfmu's C host: fmi2DoStep of the stateless FMU", f"{nc['doStep_stateless_us']:.1f} us",
                     "", "-"))
    s = r["sweep"]
    rows.append((f"sweep of {s['runs']} runs, 1 worker / 2 workers",
                 f"{s['runs_per_s_1']:.2f} / {s['runs_per_s_2']:.2f} runs/s", "", "-"))
    rows.append(("sweep 2-worker efficiency t1/(2 t2)", f"{100 * s['efficiency']:.0f} %" + _spread(s),
                 f">= {100 * TARGET_EFFICIENCY:g} %", ok(s["efficiency"] >= TARGET_EFFICIENCY)))
    rows.append(("  steady state, after each worker's first result: 2 workers / 2 x 1",
                 f"{100 * s['steady_efficiency']:.0f} % ({s['steady_runs_per_s_2']:.2f} / "
                 f"{s['steady_runs_per_s_1']:.2f} runs/s)", "", "-"))
    rows.append(("  the start: first result (of every worker) after, 1 worker / 2 workers",
                 f"{s['first_results_s_1']:.2f} / {s['first_results_s_2']:.2f} s", "", "-"))
    s = r.get("sweep_long")
    if s:
        rows.append((f"  the same {s['runs']} runs ten times as long: efficiency t1/(2 t2) (1 / 2 workers)",
                     f"{100 * s['efficiency']:.0f} % ({s['t1_s']:.1f} s / {s['t2_s']:.1f} s)" + _spread(s), "", "-"))
    m = r["memory"]
    rows.append(("peak RSS, three-FMU run (earthquake_curve)", f"{m['three_fmu_run_peak_rss_mb']:.0f} MB", "", "-"))
    rows.append((f"peak RSS, {m['sweep_runs']}-run sweep, parent + 2 workers",
                 f"{m['sweep_peak_rss_mb']:.0f} MB ({m['sweep_parent_peak_rss_mb']:.0f} + "
                 f"{m['sweep_workers_peak_rss_sum_mb']:.0f})", "", "-"))
    rows.append(("  RSS growth over its last 90 % of runs",
                 f"{m['growth_last_90pct_mb']:+.1f} MB ({m['slope_kb_per_run']:+.0f} kB/run)",
                 f"<= {100 * TARGET_MEM_GROWTH:g} % of peak", ok(m["growth_fraction"] <= TARGET_MEM_GROWTH)))
    j = r["jit"]
    if j["available"]:
        rows.append(("JIT per process: compile (empty cache) / load (cached)",
                     f"{j['compile_cold_cache_s']:.1f} s / {j['load_warm_cache_s']:.2f} s", "", "-"))
        rows.append(("  numba's import / the cached load with numba's compiler set-up",
                     f"{j['numba_import_s']:.2f} s / {j['load_warm_cache_full_setup_s']:.2f} s", "", "-"))
    else:
        rows.append(("compiled kernels", "not available (numba missing or RAILFMU_JIT=0)", "", "-"))
    return rows


def _spread(s: dict) -> str:
    """`` (fastest of n; t1 a-b s, t2 c-d s)`` when the sweep was repeated, else nothing."""
    t1, t2 = s.get("t1_all_s", []), s.get("t2_all_s", [])
    if len(t1) < 2:
        return ""
    return f" (fastest of {len(t1)}: t1 {min(t1):.2f}-{max(t1):.2f} s, t2 {min(t2):.2f}-{max(t2):.2f} s)"


def table(rows) -> str:
    header = ("measurement", "value", "target", "met")
    w = [max(len(str(x[i])) for x in [header, *rows]) for i in range(4)]
    line = lambda r: "| " + " | ".join(str(c).ljust(w[i]) for i, c in enumerate(r)) + " |"  # noqa: E731
    return "\n".join([line(header), "|" + "|".join("-" * (x + 2) for x in w) + "|", *map(line, rows)])


# --------------------------------------------------------------------------- main
def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs (CI smoke test, about a minute)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results.json"), help="JSON result file")
    ap.add_argument("--fmu-dir", default=None, help="use these FMUs instead of building them")
    ap.add_argument("--previous", default="HEAD~1", metavar="REV",
                    help="commit whose direct throughput this tree is compared with (default HEAD~1; 'none' skips)")
    ap.add_argument("--only-previous", action="store_true",
                    help="measure only the comparison with --previous (prints it as JSON)")
    args = ap.parse_args(argv)
    mode = "quick" if args.quick else "full"
    size = SIZES[mode]
    if args.only_previous:
        print(json.dumps(against_previous_commit(size["direct"], size["repeats"], args.previous), indent=1))
        return 0
    t_all = time.perf_counter()
    work = Path(tempfile.mkdtemp(prefix="railfmu-bench-"))
    try:
        info = machine()
        print(f"railfmu benchmarks ({mode}) on {info['cpu']}, {info['cores']} cores, Python {info['python']}, "
              f"compiled kernels: {info['compiled_kernels']}", file=sys.stderr)
        if args.fmu_dir:
            fmu_dir = Path(args.fmu_dir).resolve()
        else:
            from railfmu.fmu.build import build_all
            fmu_dir = work / "fmus"
            build_all(fmu_dir)
        scen = write_scenarios(work / "scenarios", size)
        from railfmu.models.bogie12 import Bogie12
        from railfmu.models.roller_rig import RollerRig

        res: dict = {"machine": info, "mode": mode, "command": "python benchmarks/run.py" +
                     (" --quick" if args.quick else "")}
        print("  JIT warm-up ...", file=sys.stderr)
        res["jit"] = jit_warm_up()
        print("  throughput ...", file=sys.stderr)
        res["throughput"] = {
            "Bogie12_direct": direct_throughput(Bogie12, size["direct"], size["short_repeats"]),
            "Bogie12_python": direct_throughput(Bogie12, size["python"], 1, python=True),
            "RollerRig_direct": direct_throughput(RollerRig, size["direct"], size["short_repeats"]),
            "RollerRig_python": direct_throughput(RollerRig, size["python"], 1, python=True),
            "Bogie12_fmu": fmu_throughput(scen["bogie_alone"], fmu_dir, size["short_repeats"]),
            "RollerRig_fmu": fmu_throughput(scen["rig_alone"], fmu_dir, size["short_repeats"]),
        }
        res["bogie12_profile"] = bogie12_profile(size["direct"], size["short_repeats"])
        print("  irregular against perfect track ...", file=sys.stderr)
        res["irregularity"] = irregularity_cost(size["direct"], size["repeats"])
        print("  standard-profile table against the cone ...", file=sys.stderr)
        res["geometry"] = geometry_cost(size["direct"], size["repeats"])
        print("  flexible against rigid track ...", file=sys.stderr)
        res["flexible_track"] = flexible_track_cost(size["direct"], size["repeats"])
        if args.previous != "none":
            print(f"  throughput against {args.previous} ...", file=sys.stderr)
            try:
                res["vs_previous"] = against_previous_commit(size["direct"], size["repeats"], args.previous)
            except (subprocess.CalledProcessError, OSError) as e:   # no git, or no such commit (shallow clone)
                res["vs_previous"] = {"error": f"{args.previous}: {e}"}
        print("  co-simulation overhead ...", file=sys.stderr)
        res["cosim_overhead"] = cosim_overhead(fmu_dir, size["cosim"], size["repeats"])
        res["cosim_overhead_python"] = child(_COSIM_CHILD.format(root=str(ROOT), fmu_dir=str(fmu_dir),
                                                                 T=size["python"]),
                                             dict(os.environ, RAILFMU_JIT="0"))
        print("  the whole vehicle ...", file=sys.stderr)
        res["vehicle"] = vehicle_cost(fmu_dir, size["cosim"], size["repeats"])
        res["master_time_split"] = master_time_split(fmu_dir, size["cosim"], size["repeats"])
        res["fmi_call_costs"] = fmi_call_costs(fmu_dir)
        res["fmpy_floor"] = fmpy_floor()
        res["native_call_costs"] = native_call_costs(fmu_dir)
        print("  sweep scaling ...", file=sys.stderr)
        res["sweep"] = sweep_scaling(scen["sweep_speed"], fmu_dir, size["repeats"])
        res["sweep_long"] = sweep_scaling(scen["sweep_long"], fmu_dir, size["repeats"])
        print("  memory ...", file=sys.stderr)
        res["memory"] = memory(scen["sweep_memory"], fmu_dir)
        res["benchmark_wall_s"] = time.perf_counter() - t_all
        rows = rows_of(res)
        res["table"] = [dict(zip(("measurement", "value", "target", "met"), r)) for r in rows]
        text = table(rows)
        head = (f"Machine: {info['cpu']}, {info['cores']} cores, Python {info['python']}, numpy {info['numpy']}, "
                f"numba {info['numba'] or 'not installed'}; load average at start "
                f"{info['load_average_at_start'][0]:.2f}. Command: `{res['command']}` "
                f"({res['benchmark_wall_s']:.0f} s).")
        print(head)
        print()
        print(text)
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(res, indent=1, default=float) + "\n")
        print(f"\nwritten {out}", file=sys.stderr)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
