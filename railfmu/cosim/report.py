"""Writing a run's or a sweep's results directory, and its figures."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from ..units import from_si
from .master import RunResult
from .results import (default_plot_signals, plot_time_histories, read_csv, summary, write_csv, write_json)
from .scenario import Scenario


def write_run(sc: Scenario, r: RunResult, out: Path) -> dict:
    """``<out>/<name>.csv``, ``<name>.json`` and ``<name>.png``; returns the summary with the paths."""
    out.mkdir(parents=True, exist_ok=True)
    s = summary(sc, r)
    paths = {"csv": str(write_csv(r, out / f"{sc.name}.csv"))}
    names = [sc.headline] if sc.headline and sc.headline in r.signals else []
    names += [n for n in default_plot_signals(r.signals) if n not in names]
    paths["figure"] = str(plot_time_histories(r.t, r.signals, r.units, out / f"{sc.name}.png",
                                              f"{sc.name}: {sc.description}"[:110], names, r.failed_at))
    s["files"] = paths
    write_json(s, out / f"{sc.name}.json")
    return s


def _axis_display(name: str, unit_hint: str | None) -> tuple[str, float]:
    if name.lower() in ("v", "speed"):
        return "km/h", 3.6
    return unit_hint or "", 1.0


def write_sweep(sc: Scenario, summaries: list[dict], out: Path) -> dict:
    """``sweep.csv`` (one row per run: grid values, status, metrics), ``sweep.json`` and a figure per metric."""
    out.mkdir(parents=True, exist_ok=True)
    axes = [a.name for a in sc.sweep]
    mnames = [m.name for m in sc.metrics]
    with (out / "sweep.csv").open("w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["run_id"] + [f"{a} [SI]" for a in axes] + ["status", "failed_at [s]"] + mnames)
        for s in summaries:
            wr.writerow([s["run_id"]] + [s["point"][a] for a in axes] + [s["status"], s.get("failed_at")]
                        + [s["metrics"].get(m) for m in mnames])
    figs = [str(plot_sweep(sc, summaries, m, out / f"sweep_{m}.png")) for m in mnames] if axes else []
    doc = {"scenario": sc.name, "runs": len(summaries),
           "failed": [s["run_id"] for s in summaries if s["status"] != "ok"],
           "axes": {a.name: list(a.values) for a in sc.sweep}, "figures": figs,
           "results": [{"run_id": s["run_id"], "point": s["point"], "status": s["status"],
                        "message": s["message"], "metrics": s["metrics"]} for s in summaries]}
    write_json(doc, out / "sweep.json")
    return doc


def plot_sweep(sc: Scenario, summaries: list[dict], metric: str, path: Path, ax=None) -> Path:
    """The metric against the first axis, one curve per combination of the other axes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes = [a.name for a in sc.sweep]
    x_name, others = axes[0], axes[1:]
    unit, fac = _axis_display(x_name, None)
    groups: dict[tuple, list[tuple[float, float]]] = {}
    for s in summaries:
        key = tuple(s["point"][o] for o in others)
        v = s["metrics"].get(metric)
        groups.setdefault(key, []).append((s["point"][x_name] * fac, math.nan if v is None else v))
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6, 4))
    for key, pts in groups.items():
        pts.sort()
        lab = ", ".join(f"{o} = {_fmt(o, k)}" for o, k in zip(others, key)) or metric
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", ms=4, label=lab)
    m = next((mm for mm in sc.metrics if mm.name == metric), None)
    if m is not None and m.threshold is not None:
        ax.axhline(m.threshold, color="k", ls="--", lw=0.8)
        ax.text(ax.get_xlim()[0], m.threshold, "  dangerous region", va="bottom", fontsize=8)
        ax.text(ax.get_xlim()[0], m.threshold, "  safe region", va="top", fontsize=8)
    ax.set_xlabel(f"{x_name} [{unit}]" if unit else x_name)
    ax.set_ylabel(metric)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(sc.name, fontsize=9)
    if own:
        fig.tight_layout()
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return path


def _fmt(name: str, v: float) -> str:
    n = name.lower()
    if n.startswith("k_"):
        return f"{from_si(v, 'kN/m'):g} kN/m"
    if n.startswith("c_"):
        return f"{from_si(v, 'kN.s/m'):g} kN*s/m"
    return f"{v:g}"


def replot(results: Path) -> list[Path]:
    """Redraw the figures of a results directory from its CSV and JSON files."""
    results = Path(results)
    made = []
    for js in sorted(results.glob("*.json")):
        d = json.loads(js.read_text())
        if js.name == "sweep.json" or "metrics" not in d:
            continue
        csvp = results / f"{js.stem}.csv"
        if csvp.exists():
            t, sig, units = read_csv(csvp)
            made.append(plot_time_histories(t, sig, units, results / f"{js.stem}.png", js.stem,
                                            default_plot_signals(sig), d.get("failed_at")))
    if (results / "sweep.json").exists():
        from .scenario import load_scenario
        d = json.loads((results / "sweep.json").read_text())
        first = d["results"][0]["run_id"] if d["results"] else None
        scp = json.loads((results / "runs" / f"{first}.json").read_text()).get("file") if first else None
        if scp:
            sc = load_scenario(scp)
            sums = [{"run_id": r["run_id"], "point": r["point"], "metrics": r["metrics"]} for r in d["results"]]
            for m in sc.metrics:
                made.append(plot_sweep(sc, sums, m.name, results / f"sweep_{m.name}.png"))
    return made
