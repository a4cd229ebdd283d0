"""The whole vehicle as a co-simulation of FMUs (a CarBody on two Bogie12s) against the one-piece Vehicle.

* The runner's default master (Gauss-Seidel, the car body first, 5 ms) reproduces the one-piece vehicle
  (``railfmu.models.vehicle.Vehicle``, RK4 at the FMUs' internal 0.5 ms) within 5 % of each signal's
  peak: the bound is set from the communication-step study of docs/validation.md (errors first order in
  the step, 1.7 % on y1 and 3 % on the rear wheelset and the car-body roll at 5 ms; stable up to 100 ms).
* The SSP export of the vehicle runs in libcosim to the same numbers as the runner's Jacobi run.
* The vehicle's W_ext in the scenario is the static load the car body and frame put on each wheelset.
"""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from fmuhelp import runner_fmus
from railfmu.cosim.master import run_scenario
from railfmu.cosim.scenario import load_scenario, parse_scenario
from railfmu.analysis.vehicle_study import release_reference
from railfmu.models.vehicle import vehicle_w_ext
from railfmu.parameters import get_parameter_set

DATA = Path(__file__).resolve().parents[1] / "data"
#: (co-simulation signal, one-piece signal)
PAIRS = (("front.y1", "front_y1"), ("front.yt", "front_yt"), ("rear.y1", "rear_y1"), ("rear.yt", "rear_yt"),
         ("body.yc", "yc"), ("body.phic", "phic"), ("body.psic", "psic"), ("front.QP_L1", "front_QP_L1"),
         ("front.body_Fy", "front_body_Fy"))
TOL = 0.05


@pytest.fixture(scope="module")
def release():
    return load_scenario(DATA / "vehicle_release.toml")


def test_the_vehicle_scenarios_carry_the_static_load_of_their_car_body(release):
    """Every vehicle scenario (the shipped ones and the test's) gives both bogies the static load of the car body
    and frame, and reads the track at each bogie's own position (rear instances 2 l_c behind)."""
    from railfmu.cosim.scenario import shipped_scenarios
    cb = get_parameter_set("carbody_mpe2019")
    w = vehicle_w_ext(get_parameter_set("cheng2012"), cb)
    scs = [release] + [load_scenario(n) for n in shipped_scenarios() if n.startswith("vehicle_")]
    assert len(scs) >= 7
    for sc in scs:
        for inst in ("front", "rear"):
            assert sc.fmu(inst).parameters["W_ext"] == pytest.approx(w, rel=1e-9), sc.name
            assert sc.fmu(inst).parameters["car_body_load"] == "port", sc.name
        s0 = {f.instance: f.parameters.get("s_0", 0.0) for f in sc.fmus}
        for inst in s0:
            front = s0.get(inst.rsplit("_", 1)[0] + "_front", 0.0)
            if inst.endswith("_rear"):
                assert s0[inst] == front - 2 * cb["l_c"], (sc.name, inst)
            if inst.endswith("_body"):
                assert s0[inst] == front - cb["l_c"], (sc.name, inst)


def test_cosimulated_vehicle_equals_the_one_piece_vehicle(release, fmu_dir, fmu_names, monkeypatch):
    runner_fmus(["CarBody", "Bogie12"], fmu_dir, fmu_names, monkeypatch)
    assert release.algorithm == "gauss-seidel" and release.step == 0.005 and release.order[0] == "body"
    r = run_scenario(release, fmu_dir=fmu_dir)
    assert r.status == "ok", r.message
    ref = release_reference(release, release.step)
    for a, b in PAIRS:
        got, want = np.asarray(r[a]), ref[b]
        assert got.shape == want.shape
        peak = np.max(np.abs(want))
        assert peak > 0
        err = np.max(np.abs(got - want))
        assert err <= TOL * peak, (a, err, peak)
    # the car body steps first, under the loads of the start of the step: its floor accelerations are those
    # loads', one communication step old (docs/fmus.md)
    a, b = np.asarray(r["body.ay_floor1"])[1:], ref["ay_floor1"][:-1]
    assert np.max(np.abs(a - b)) <= TOL * np.max(np.abs(b))
    assert np.max(np.abs(a - ref["ay_floor1"][1:])) > 2 * np.max(np.abs(a - b))


def test_libcosim_runs_the_exported_vehicle_like_the_runner(release, fmu_dir, fmu_names, monkeypatch, tmp_path):
    runner_fmus(["CarBody", "Bogie12"], fmu_dir, fmu_names, monkeypatch)
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from railfmu.cosim.ssp import export_ssp

    raw = copy.deepcopy(dict(release.raw))
    raw["scenario"]["stop"] = 1.0
    sc = parse_scenario(raw, release.path)
    ssd = export_ssp(sc, tmp_path / "vehicle", fmu_dir, log=lambda m: None)
    jac = copy.deepcopy(raw)
    jac["scenario"]["algorithm"] = "jacobi"
    jac["scenario"].pop("order")
    ours = run_scenario(parse_scenario(jac, release.path), fmu_dir=fmu_dir)
    assert ours.status == "ok"
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(ssd.parent))
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    sigs = [a for a, _ in PAIRS]
    idx = {n: ex.slave_index_from_instance_name(n) for n in ("body", "front", "rear")}
    vrs = {n: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for n, i in idx.items()}
    theirs = {q: [] for q in sigs}
    for _ in range(sc.n_steps):
        assert ex.step(1), ex.status()
        for q in sigs:
            inst, var = q.split(".")
            theirs[q].append(obs.last_real_values(idx[inst], [vrs[inst][var]])[0])
    for q in sigs:
        a, b = np.asarray(ours[q])[1:], np.asarray(theirs[q])
        assert np.max(np.abs(a - b)) <= 1e-9 * max(1e-12, np.max(np.abs(a))), q
    assert np.max(np.abs(np.asarray(ours["body.yc"]))) > 1e-3
