"""Where a process's start goes before it steps an FMU: the sweep's workers' server, and the bytecode the FMUs carry.

Usage (from the repository root)::

    python benchmarks/profile_start.py [--rounds R] [--fmu-dir DIR] [--json FILE]     # about 30 s

1. **The workers' server.** A fresh interpreter does what a sweep's forkserver does for the benchmark's sweep
   (TrackCurvature and Bogie12, ``benchmarks/run.py``): it imports numpy, fmpy, numba and the runner's
   modules (``railfmu.cosim.sweep.WORKER_PRELOAD``), then per FMU unpacks its ``resources/``, imports its slave
   module and loads the kernels an FMU calls (``railfmu.cosim._preload``). Each lap [s] is timed in the
   process; the interpreter's own start is the wall time of ``python -c pass``. Best of ``R`` rounds per lap.
2. **The FMUs' bytecode.** The first run of the benchmark's sweep in a fresh process (``run_sweep`` with one
   worker, one run), with the FMUs as built and with copies of them without their ``__pycache__`` files;
   the two alternate, ``R`` rounds each, best of each [s].

The FMUs are built from the current sources into a temporary folder unless ``--fmu-dir`` names them.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FMUS = ("TrackCurvature", "Bogie12")

_SERVER = r"""
import json, sys, time
t0 = time.perf_counter()
laps = []
def lap(name):
    global t0
    t = time.perf_counter(); laps.append([name, t - t0]); t0 = t
import numpy; lap("numpy")
import fmpy, fmpy.fmi2; lap("fmpy")
import numba; lap("numba's import")
import railfmu.cosim.master, railfmu.cosim.results, railfmu.cosim.sweep; lap("the runner's modules")
import importlib, zipfile
from pathlib import Path
from railfmu.cosim import _preload
d = Path(sys.argv[1])
for i, f in enumerate(sys.argv[2:]):
    dest = d / str(i)
    with zipfile.ZipFile(f) as z:
        z.extractall(dest, [n for n in z.namelist() if n.startswith("resources/")])
    res = dest / "resources"
    name = _preload._slave_module(res)
    sys.path.insert(0, str(res))
    mod = importlib.import_module(name)
    lap(Path(f).stem + ": unpack and import the slave module")
    for obj in list(vars(mod).values()):
        mc = getattr(obj, "model_class", None) if isinstance(obj, type) else None
        if mc is not None:
            _preload._warm(mc)
    lap(Path(f).stem + ": its kernels")
print(json.dumps(laps))
"""

_FIRST_RUN = r"""
import json, sys, tempfile, time
sys.path.insert(0, {root!r})
from pathlib import Path
from railfmu.cosim.scenario import load_scenario
from railfmu.cosim.sweep import run_sweep
sc = load_scenario({scenario!r})
with tempfile.TemporaryDirectory() as out:
    t = time.perf_counter()
    run_sweep(sc, Path(out), workers=1, fmu_dir=Path(sys.argv[1]), progress=False, stop_after=1)
    wall = time.perf_counter() - t
print(json.dumps(wall))
"""


def _py(code: str, *args: str) -> object:
    p = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=str(ROOT),
                       timeout=900)
    if p.returncode != 0:
        raise RuntimeError(f"profile subprocess failed (exit status {p.returncode}):\n{p.stderr[-3000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def without_bytecode(src: Path, dest: Path) -> None:
    """Copy the FMUs of ``src`` into ``dest`` without their ``__pycache__`` files."""
    dest.mkdir(parents=True, exist_ok=True)
    for f in src.glob("*.fmu"):
        with zipfile.ZipFile(f) as zi, zipfile.ZipFile(dest / f.name, "w", zipfile.ZIP_DEFLATED) as zo:
            for info in zi.infolist():
                if "/__pycache__/" not in info.filename:
                    zo.writestr(info, zi.read(info.filename))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=5, help="rounds of each measurement (default 5)")
    ap.add_argument("--fmu-dir", default=None, help="use these FMUs instead of building them")
    ap.add_argument("--json", default=None, help="also write the numbers to this file")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="railfmu-start-") as td:
        work = Path(td)
        if args.fmu_dir:
            fmu_dir = Path(args.fmu_dir).resolve()
        else:
            from railfmu.fmu.build import build_all
            fmu_dir = work / "fmus"
            build_all(fmu_dir, names=list(FMUS))
        fmus = [str(fmu_dir / f"{n}.fmu") for n in FMUS]
        best: dict[str, float] = {}
        for r in range(args.rounds):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-c", "pass"], check=True)
            laps = [["the interpreter", time.perf_counter() - t]]
            laps += _py(_SERVER, str(work / f"server{r}"), *fmus)
            for name, s in laps:
                best[name] = min(best.get(name, float("inf")), s)
        print(f"The workers' server (best of {args.rounds} rounds, {', '.join(FMUS)}):")
        for name, s in best.items():
            print(f"  {name:55s} {s:6.3f} s")
        print(f"  {'sum':55s} {sum(best.values()):6.3f} s")

        sys.path.insert(0, str(ROOT))
        from benchmarks.run import SIZES, write_scenarios
        scenario = write_scenarios(work / "scenarios", SIZES["full"])["sweep_speed"]
        bare = work / "no_bytecode"
        without_bytecode(fmu_dir, bare)
        code = _FIRST_RUN.format(root=str(ROOT), scenario=str(scenario))
        with_pyc, without_pyc = [], []
        for _ in range(args.rounds):
            with_pyc.append(_py(code, str(fmu_dir)))
            without_pyc.append(_py(code, str(bare)))
        print(f"The first run of the benchmark's sweep in a fresh process (best of {args.rounds}):")
        print(f"  FMUs with their bytecode {min(with_pyc):.3f} s, without {min(without_pyc):.3f} s "
              f"(saved {1e3 * (min(without_pyc) - min(with_pyc)):.0f} ms)")
        out = {"server_laps_s": best, "first_run_with_bytecode_s": with_pyc,
               "first_run_without_bytecode_s": without_pyc}
        if args.json:
            Path(args.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
