"""Bad scenario input through ``railfmu run`` and ``railfmu sweep``: each case is refused with a message that
names the key or variable, its value and what is expected; a later valid run in the same process works."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from fmuhelp import refused, runner_fmus

from railfmu.cli import main

BASE = """
[scenario]
name = "{name}"
stop = {stop}
step = 0.005

[fmus.track]
fmu = "TrackCurvature"
parameters = {{ L_tan = 0.0, L_tr1 = 0.0, L_circ = 10000.0, L_tr2 = 0.0, R = 6250.0, phi_c = 0.0 }}

[fmus.bogie]
fmu = "Bogie12"
parameters = {{ {bogie} }}

[inputs]
"bogie.V" = {V}
"track.V" = "300 km/h"
"bogie.a_gy" = 0.0

[[connections]]
from = "track.curvature"
to = "bogie.curvature"

[record]
signals = ["bogie.QP_L1", "bogie.y1"]

[metrics]
QP_L1_max = {{ signal = "bogie.QP_L1", kind = "max", threshold = 0.8 }}
{extra}
"""


def scenario(tmp_path: Path, name: str = "case", stop: float = 0.05, bogie: str = "", V: str = '"300 km/h"',
             extra: str = "", file: str = "case.toml") -> Path:
    p = tmp_path / file
    p.write_text(BASE.format(name=name, stop=stop, bogie=bogie, V=V, extra=extra))
    return p


@pytest.fixture()
def fmus(fmu_dir, fmu_names, monkeypatch):
    return runner_fmus(("Bogie12", "TrackCurvature", "Earthquake"), fmu_dir, fmu_names, monkeypatch)


def a_valid_run_still_works(tmp_path: Path, capsys) -> None:
    p = scenario(tmp_path, name="valid", file="valid.toml")
    assert main(["run", str(p), "--out", str(tmp_path / "ok")]) == 0, capsys.readouterr().err
    s = json.loads((tmp_path / "ok" / "valid" / "valid.json").read_text())
    assert s["status"] == "ok" and s["t_end_reached"] == pytest.approx(0.05)


# --------------------------------------------------------------------------- units against the FMU's units
@pytest.mark.parametrize("bogie, V, msg", [
    ('K_px = "1800 km/h"', '"300 km/h"',
     "fmus.bogie.parameters: K_px = '1800 km/h' is in km/h (m.s-1), but K_px of FMU instance 'bogie' (Bogie12.fmu) "
     "is in N/m (kg.s-2); give a value in N/m or in another unit of that dimension, or a plain number in SI units"),
    ('K_px = "1800 kN"', '"300 km/h"',
     "fmus.bogie.parameters: K_px = '1800 kN' is in kN (kg.m.s-2), but K_px of FMU instance 'bogie' (Bogie12.fmu) "
     "is in N/m (kg.s-2); give a value in N/m or in another unit of that dimension, or a plain number in SI units"),
    ("", '"300 kN/m"',
     "[inputs]: bogie.V = '300 kN/m' is in kN/m (kg.s-2), but V of FMU instance 'bogie' (Bogie12.fmu) is in m/s "
     "(m.s-1); give a value in m/s or in another unit of that dimension, or a plain number in SI units"),
    ('solver = "2 kN"', '"300 km/h"',
     "fmus.bogie.parameters: solver = '2 kN' does not fit the Integer variable of FMU instance 'bogie' "
     "(Bogie12.fmu); give a plain number (a unit fits Real variables only)"),
])
def test_a_unit_of_the_wrong_dimension_is_refused(fmus, tmp_path, capsys, bogie, V, msg):
    p = scenario(tmp_path, bogie=bogie, V=V)
    assert refused(["run", str(p), "--out", str(tmp_path / "out")], capsys) == f"{p}: {msg}"
    assert not (tmp_path / "out" / "case").exists()
    a_valid_run_still_works(tmp_path, capsys)


def test_a_choice_is_given_by_name_or_number_and_an_unknown_name_is_refused(fmus, tmp_path, capsys):
    res = []
    for i, g in enumerate(('geometry = "G0"', "geometry = 1")):
        p = scenario(tmp_path, name=f"g{i}", bogie=g, file=f"g{i}.toml", stop=0.2)
        assert main(["run", str(p), "--out", str(tmp_path)]) == 0, capsys.readouterr().err
        res.append((tmp_path / f"g{i}" / f"g{i}.csv").read_text())
    assert res[0] == res[1]
    p = scenario(tmp_path, bogie='geometry = "S1002-60E1-1:30"')
    assert refused(["run", str(p), "--out", str(tmp_path / "out")], capsys) == (
        f"{p}: fmus.bogie.parameters: geometry = 'S1002-60E1-1:30' is not a choice of geometry of FMU instance "
        f"'bogie' (Bogie12.fmu) (did you mean 'S1002-60E1-1:40', 'S1002-60E1-1:20'?); give one of 'G1', 'G0', "
        f"'G2', 'S1002-60E1-1:40', 'S1002-60E1-1:20', 'table_file' or its number 0-5")
    p = scenario(tmp_path, bogie='K_px = "soft"')
    assert "K_px = 'soft'" in refused(["run", str(p), "--out", str(tmp_path / "out")], capsys)


def test_a_unit_of_the_right_dimension_is_converted(fmus, tmp_path, capsys):
    """"1800 kN/m" and 1.8e6 (plain SI) give the same run."""
    res = []
    for i, k in enumerate(('K_px = "1800 kN/m"', "K_px = 1.8e6")):
        p = scenario(tmp_path, name=f"k{i}", bogie=k, file=f"k{i}.toml", stop=0.2)
        assert main(["run", str(p), "--out", str(tmp_path)]) == 0, capsys.readouterr().err
        res.append((tmp_path / f"k{i}" / f"k{i}.csv").read_text())
    assert res[0] == res[1]


def test_a_sweep_axis_unit_of_the_wrong_dimension_is_refused_before_any_run(fmus, tmp_path, capsys):
    axis = '[[sweep.axis]]\nname = "K_px"\ntargets = ["bogie.K_px"]\nunit = "km/h"\nvalues = [250, 300]\n'
    p = scenario(tmp_path, extra=axis)
    msg = refused(["sweep", str(p), "--out", str(tmp_path / "out")], capsys)
    assert msg == (f"{p}: sweep.axis 'K_px': bogie.K_px = '250 km/h' is in km/h (m.s-1), but K_px of FMU instance "
                   f"'bogie' (Bogie12.fmu) is in N/m (kg.s-2); give a value in N/m or in another unit of that "
                   f"dimension, or a plain number in SI units")
    assert not (tmp_path / "out" / "case" / "runs").exists()


# --------------------------------------------------------------------------- grids that would run the wrong thing
@pytest.mark.parametrize("axes, msg", [
    ('[[sweep.axis]]\nname = "V"\ntargets = ["bogie.K_px"]\nvalues = [9e5, 1.8e6]\n'
     '[[sweep.axis]]\nname = "V"\ntargets = ["bogie.V"]\nvalues = [50, 60]\n',
     "sweep.axis[1] ('V'): the name 'V' is already used by sweep.axis[0]; give every axis its own name"),
    ('[[sweep.axis]]\nname = "V"\ntargets = []\nvalues = [50, 60]\n',
     "sweep.axis[0] ('V'): targets = [] sets nothing, so every run would be the same; give the "
     "'instance.variable' names the axis value goes to, e.g. [\"bogie.V\"]"),
    ('[[sweep.axis]]\nname = "A"\ntargets = ["bogie.K_px"]\nvalues = [9e5]\n'
     '[[sweep.axis]]\nname = "B"\ntargets = ["bogie.K_px"]\nvalues = [1.8e6]\n',
     "sweep.axis[1] ('B'): target 'bogie.K_px' is also a target of axis 'A'; a variable can follow one axis only"),
])
def test_a_grid_that_would_run_the_wrong_points_is_refused(fmus, tmp_path, capsys, axes, msg):
    p = scenario(tmp_path, extra=axes)
    assert refused(["sweep", str(p), "--out", str(tmp_path / "out")], capsys) == f"{p}: {msg}"


# --------------------------------------------------------------------------- names and times
@pytest.mark.parametrize("name", ["../../escape", "/tmp/abs", ".hidden", "a/b"])
def test_a_name_that_would_leave_out_is_refused(fmus, tmp_path, capsys, name):
    p = scenario(tmp_path, name=name)
    msg = refused(["run", str(p), "--out", str(tmp_path / "out")], capsys)
    assert msg == (f"{p}: scenario.name = {name!r} must be a string of letters, digits, '_', '-' and '.' that does "
                   f"not start with '.' (it names the results directory inside --out), e.g. \"earthquake_curve\"")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["case.toml"]


def test_a_name_that_is_not_a_string_is_refused(fmus, tmp_path, capsys):
    p = scenario(tmp_path)
    p.write_text(p.read_text().replace('name = "case"', "name = 42"))
    assert refused(["run", str(p), "--out", str(tmp_path / "out")], capsys).startswith(
        f"{p}: scenario.name = 42 must be a string")


def test_a_step_longer_than_the_run_says_so(fmus, tmp_path, capsys):
    p = scenario(tmp_path, stop=0.001)
    assert refused(["run", str(p), "--out", str(tmp_path / "out")], capsys) == (
        f"{p}: scenario.step = 0.005 s is longer than the run (stop - start = 0.001 s); give a step of at most "
        f"0.001 s that divides it")


# --------------------------------------------------------------------------- nothing computed is lost
def test_an_unwritable_out_is_refused_before_the_run(fmus, tmp_path, capsys):
    p = scenario(tmp_path)
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    msg = refused(["run", str(p), "--out", str(blocker / "sub")], capsys)
    assert msg == (f"--out: cannot write into '{blocker / 'sub' / 'case'}' (Not a directory); give a folder you "
                   f"can write to")
    a_valid_run_still_works(tmp_path, capsys)


def test_results_that_cannot_be_written_after_the_run_are_kept_elsewhere(fmus, tmp_path, capsys, monkeypatch):
    from railfmu.cosim import report
    real, calls = report.write_run, []

    def full_disk_once(sc, r, out):
        calls.append(out)
        if len(calls) == 1:
            raise OSError(28, "No space left on device")
        return real(sc, r, out)
    monkeypatch.setattr(report, "write_run", full_disk_once)
    p = scenario(tmp_path)
    msg = refused(["run", str(p), "--out", str(tmp_path / "out")], capsys)
    keep = calls[1]
    assert msg == (f"--out: writing the results into '{tmp_path / 'out' / 'case'}' failed (No space left on "
                   f"device); they are in {keep}/ instead")
    s = json.loads((keep / "case.json").read_text())
    assert s["status"] == "ok" and s["t_end_reached"] == pytest.approx(0.05)


def test_a_failed_run_marks_its_metrics_as_partial(fmus, tmp_path, capsys):
    """The paper's 5 ms RK4 step diverges (model_spec.md 1.10): the metrics cover the part before it."""
    p = scenario(tmp_path, stop=2.0, bogie="solver_step = 5e-3")
    assert main(["run", str(p), "--out", str(tmp_path / "out")]) == 3
    out = capsys.readouterr().out
    s = json.loads((tmp_path / "out" / "case" / "case.json").read_text())
    assert s["status"] == "failed" and 0 < s["failed_at"] < 2.0
    assert s["metrics_note"] == (f"the run failed at t = {s['failed_at']:.6g} s: the metrics cover t = 0 to "
                                 f"{s['t_end_reached']:.6g} s only")
    line = next(ln for ln in out.splitlines() if ln.strip().startswith("QP_L1_max = "))
    assert line.endswith(f"(run failed at t = {s['failed_at']:.6g} s: over the part up to t = "
                         f"{s['t_end_reached']:.6g} s only)")


def test_threshold_crossings_say_where_runs_failed(fmus, tmp_path, capsys):
    axis = '[[sweep.axis]]\nname = "m_w"\ntargets = ["bogie.m_w"]\nvalues = [-5.0, 1400.0, 1600.0]\n'
    p = scenario(tmp_path, extra=axis)
    assert main(["sweep", str(p), "--out", str(tmp_path / "out")]) == 3
    out = capsys.readouterr().out
    doc = json.loads((tmp_path / "out" / "case" / "sweep.json").read_text())
    (c,) = doc["threshold_crossings"]
    assert c["metric"] == "QP_L1_max" and c["failed"] == [-5.0]
    assert "  QP_L1_max: runs failed at m_w = -5 (left out of the crossing)" in out.splitlines()
    bad = next(r for r in doc["results"] if r["status"] != "ok")
    assert bad["point"] == {"m_w": -5.0} and bad["failed_at"] is None and "m_w" in bad["message"]
    assert "refused initialisation (Error)" in bad["message"]
