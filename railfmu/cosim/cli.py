"""``railfmu run``, ``sweep`` and ``plot``."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..errors import RailFmuError


def _progress_bar(total_label: str):
    from tqdm import tqdm
    bar = {"b": None}

    def cb(done: int, total: int) -> None:
        if bar["b"] is None:
            bar["b"] = tqdm(total=total, desc=total_label, unit="step", file=sys.stderr, leave=False,
                            mininterval=1.0)
        bar["b"].update(done - bar["b"].n)
        if done >= total:
            bar["b"].close()
    return cb


def cmd_run(args: argparse.Namespace) -> int:
    from .master import run_scenario
    from .report import write_run
    from .scenario import load_scenario

    sc = load_scenario(args.scenario)
    if sc.sweep:
        print(f"note: {sc.where()} has a [sweep]; 'railfmu run' runs its base point only "
              f"(use 'railfmu sweep' for the grid)", file=sys.stderr)
    out = Path(args.out) / sc.name
    r = run_scenario(sc, progress=_progress_bar(sc.name), log=lambda m: print(m, file=sys.stderr))
    s = write_run(sc, r, out)
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        print(f"{sc.name}: {r.status}, {len(r.t) - 1} steps to t = {r.t[-1]:.6g} s")
        for k, v in s["metrics"].items():
            print(f"  {k} = {v:.6g}" if v is not None else f"  {k} = n/a")
        print(f"results: {out}/ ({Path(s['files']['csv']).name}, {Path(s['files']['figure']).name}, {sc.name}.json)")
    if r.status != "ok":
        print(f"railfmu: error: {r.message}", file=sys.stderr)
        return 3
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from .report import write_sweep
    from .scenario import load_scenario
    from .sweep import run_sweep

    sc = load_scenario(args.scenario)
    out = Path(args.out) / sc.name
    sums = run_sweep(sc, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                     reduced=args.reduced)
    doc = write_sweep(sc, sums, out)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(f"{sc.name}: {doc['runs']} runs, {len(doc['failed'])} failed")
        for r in doc["results"]:
            if r["status"] != "ok":
                print(f"  {r['run_id']} {r['point']}: {r['message']}")
        from .report import _axis_display, _fmt
        unit, fac = _axis_display(sc.sweep[0])
        for c in doc["threshold_crossings"]:
            if c["crossing"] is not None:
                other = ", ".join(f"{a.name} = {_fmt(a, c['others'][a.name])}" for a in sc.sweep[1:])
                print(f"  {c['metric']} rises above {c['threshold']:g} at {c['axis']} = "
                      f"{c['crossing'] * fac:.4g} {unit}".rstrip() + (f" for {other}" if other else ""))
        print(f"results: {out}/ (sweep.csv, sweep.json, {', '.join(Path(f).name for f in doc['figures'])})")
    if doc["failed"]:
        print(f"railfmu: error: {len(doc['failed'])} of {doc['runs']} runs failed (their messages are in "
              f"sweep.json); the others are complete", file=sys.stderr)
        return 3
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from .report import replot

    for r in args.results:
        if not Path(r).is_dir():
            raise RailFmuError(f"results directory {r!r} does not exist; write one with 'railfmu run' or "
                               f"'railfmu sweep' (their --out)")
    made = replot([Path(r) for r in args.results], metric=args.metric, out=Path(args.out) if args.out else None)
    if not made:
        raise RailFmuError(f"no results to plot in {', '.join(args.results)}; write some with 'railfmu run' or "
                           f"'railfmu sweep'")
    for p in made:
        print(p)
    return 0


def cmd_export_ssp(args: argparse.Namespace) -> int:
    from .scenario import load_scenario
    from .ssp import export_ssp

    sc = load_scenario(args.scenario)
    out = Path(args.out) if args.out else Path("results") / f"{sc.name}_ssp"
    print(export_ssp(sc, out))
    return 0
