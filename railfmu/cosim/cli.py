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

    def close() -> None:
        if bar["b"] is not None:
            bar["b"].close()
    cb.close = close
    return cb


def _writable_out(out: Path) -> None:
    """Refuse an --out that cannot be written before anything is computed."""
    import tempfile
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".railfmu-probe-"):
            pass
    except OSError as e:
        raise RailFmuError(f"--out: cannot write into {str(out)!r} ({e.strerror or e}); give a folder you can "
                           f"write to") from None


def _metric_lines(s: dict) -> list[str]:
    failed = s.get("status", "ok") != "ok"
    note = ""
    if failed:
        t = s.get("t_end_reached")
        note = (f"  (run failed at t = {s['failed_at']:.6g} s: over the part up to t = {t:.6g} s only)"
                if s.get("failed_at") is not None and t is not None else "  (run failed: no result)")
    from .results import assessment_line, threshold_text
    units, assessed = s.get("metric_units", {}), s.get("assessments", {})
    checks = s.get("threshold_checks", {})
    why = s.get("metric_notes", {})
    lines = []
    for k, v in s["metrics"].items():
        if k in assessed:
            lines.append(f"  {k}: {assessment_line(assessed[k])}" + note)
        else:
            u = units.get(k, "1")
            check = threshold_text(checks[k], u) if k in checks and v is not None else ""
            lines.append((f"  {k} = {v:.6g}" + (f" {u}" if u not in ("1", "") else "") + check if v is not None
                          else f"  {k} = n/a" + (f" ({why[k]})" if k in why else "")) + note)
    return lines


def cmd_run(args: argparse.Namespace) -> int:
    from .master import StopFlag, check_scenario, signal_name, stop_on_signals
    from .scenario import load_scenario

    sc = load_scenario(args.scenario)
    if sc.sweep:
        print(f"note: {sc.where()} has a [sweep]; 'railfmu run' runs its base point only "
              f"(use 'railfmu sweep' for the grid)", file=sys.stderr)
    out = Path(args.out) / sc.name
    log = lambda m: print(m, file=sys.stderr)  # noqa: E731
    check_scenario(sc, log=log)       # refuse bad input before anything is written
    _writable_out(out)
    stop = StopFlag()
    with stop_on_signals(stop):       # SIGINT/SIGTERM end the run at the next step; what it computed is written
        r, s = _run_and_write(sc, out, log, stop)
    if r.status == "stopped":
        if args.json:
            print(json.dumps(s, indent=2))
        else:
            print(f"{sc.name}: stopped by {signal_name(stop.signum)} at t = {r.failed_at:.6g} s")
        print(f"railfmu: error: run {sc.name!r} stopped by {signal_name(stop.signum)}: the results up to "
              f"t = {r.t[-1]:.6g} s are in {out}/", file=sys.stderr)
        return 128 + stop.signum
    if args.json:
        print(json.dumps(s, indent=2))
    else:
        print(f"{sc.name}: {r.status}, {len(r.t) - 1} steps to t = {r.t[-1]:.6g} s")
        for line in _metric_lines(s):
            print(line)
        figs = [Path(s["files"][k]).name for k in ("figure", "assessment_figure") if k in s["files"]]
        print(f"results: {out}/ ({Path(s['files']['csv']).name}, {', '.join(figs)}, {sc.name}.json)")
    if r.status != "ok":
        print(f"railfmu: error: {r.message}", file=sys.stderr)
        return 3
    return 0


def _run_and_write(sc, out: Path, log, stop) -> tuple:
    from .master import run_scenario
    from .report import write_run
    bar = _progress_bar(sc.name)
    try:
        r = run_scenario(sc, progress=bar, log=log, should_stop=stop, keep_on_stop=True)
    finally:
        bar.close()
    from .results import summary
    try:
        s = write_run(sc, r, out)
    except OSError as e:   # the folder was writable when the run started: keep the result elsewhere
        raise RailFmuError(_kept_elsewhere(out, e, sc.name, lambda d: write_run(sc, r, d),
                                           lambda: summary(sc, r))) from None
    return r, s


def _kept_elsewhere(out: Path, e: OSError, name: str, write_all, make_summary) -> str:
    """After writing into ``out`` failed with ``e``: write everything into a temporary folder instead, or, if
    that fails too, the summary alone, or, if even that fails, print the summary to stdout; the message says
    which and where."""
    import tempfile

    from .results import write_json
    why = f"{e.strerror or e}" + (f", at {e.filename}" if e.filename else "")
    head = f"--out: writing the results into {str(out)!r} failed ({why}); "
    try:
        keep = Path(tempfile.mkdtemp(prefix=f"railfmu-{name}-"))
    except OSError:
        keep = None
    if keep is not None:
        try:
            write_all(keep)
            return head + f"they are in {keep}/ instead"
        except OSError as e2:
            try:
                p = write_json(make_summary(), keep / f"{name}.summary.json")
                return head + (f"the summary is in {p} instead (the other files could not be written there "
                               f"either: {e2.strerror or e2})")
            except OSError:
                pass
    print(json.dumps(make_summary(), indent=2))
    return head + "no folder could be written, so the summary is printed on stdout above"


def cmd_sweep(args: argparse.Namespace) -> int:
    from .scenario import load_scenario
    from .sweep import SweepInterrupted, run_sweep

    sc = load_scenario(args.scenario)
    out = Path(args.out) / sc.name
    try:
        sums = run_sweep(sc, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                         reduced=args.reduced)
    except SweepInterrupted as e:
        doc = _write_sweep_or_keep(sc, e.summaries, out)
        print(f"railfmu: error: {e}; sweep.csv and sweep.json list the {doc['runs']} finished runs",
              file=sys.stderr)
        return 128 + e.signum
    doc = _write_sweep_or_keep(sc, sums, out)
    unsaved = [s for s in sums if s.get("write_error")]
    if unsaved:
        print(f"railfmu: error: {len(unsaved)} of {len(sums)} runs could not write their files (first: "
              f"{unsaved[0]['write_error']}); their summaries are in sweep.json, and --resume runs them again",
              file=sys.stderr)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(f"{sc.name}: {doc['runs']} runs, {len(doc['failed'])} failed")
        for r in doc["results"]:
            if r["status"] != "ok":
                print(f"  {r['run_id']} {r['point']}: {r['message']}")
        from .report import axis_display, format_axis_value
        unit, fac = axis_display(sc.sweep[0])
        for c in doc["threshold_crossings"]:
            other = ", ".join(f"{a.name} = {format_axis_value(a, c['others'][a.name])}" for a in sc.sweep[1:])
            where = f" for {other}" if other else ""
            if c["crossing"] is not None:
                print(f"  {c['metric']} rises above {c['threshold']:g} at {c['axis']} = "
                      f"{c['crossing'] * fac:.4g} {unit}".rstrip() + where)
            if c["failed"]:
                shown = ", ".join(f"{x * fac:.4g}" for x in c["failed"])
                print(f"  {c['metric']}: runs failed at {c['axis']} = {shown} {unit}".rstrip() + where
                      + " (left out of the crossing)")
        if len(sc.sweep) > 1:
            for c in doc["crossing_spread"]:
                if c["median"] is None:
                    continue
                print(f"  {c['metric']}: crossing over the {c['n']} combinations of {', '.join(a.name for a in sc.sweep[1:])}: "
                      f"median {c['median'] * fac:.4g} {unit}, range {c['min'] * fac:.4g}-{c['max'] * fac:.4g} {unit}"
                      + (f", sd {c['std'] * fac:.3g} {unit}" if c["std"] is not None else "")
                      + (f"; not reached in {c['not_reached']}" if c["not_reached"] else "")
                      + (f"; above at the first point in {c['at_first_point']}" if c["at_first_point"] else ""))
        print(f"results: {out}/ (sweep.csv, sweep.json, {', '.join(Path(f).name for f in doc['figures'])})")
    if doc["failed"]:
        print(f"railfmu: error: {len(doc['failed'])} of {doc['runs']} runs failed (their messages are in "
              f"sweep.json); the others are complete", file=sys.stderr)
        return 3
    return 3 if unsaved else 0


def _write_sweep_or_keep(sc, sums: list[dict], out: Path) -> dict:
    """:func:`~railfmu.cosim.report.write_sweep`; if writing into ``out`` fails, the summaries are kept
    elsewhere and the error says where."""
    from .report import write_sweep
    try:
        return write_sweep(sc, sums, out)
    except OSError as e:
        raise RailFmuError(_kept_elsewhere(out, e, sc.name, lambda d: write_sweep(sc, sums, d),
                                           lambda: {"scenario": sc.name, "runs": len(sums), "results": sums})
                           ) from None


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
