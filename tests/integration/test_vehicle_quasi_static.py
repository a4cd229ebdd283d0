"""The whole vehicle's quasi-static start through FMUs: the car body and its two bogies, which feed each other,
are solved together, and start at the one-piece vehicle's equilibrium (railfmu.models.vehicle.Vehicle, solved by
the stability module's Newton iteration), at rest and off the flanges on the 6250 m curve."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from fmuhelp import runner_fmus
from railfmu.analysis.stability import equilibrium, input_vector
from railfmu.cosim.master import run_scenario
from railfmu.cosim.scenario import load_scenario, parse_scenario
from railfmu.errors import ScenarioError
from railfmu.models.vehicle import Vehicle

DATA = Path(__file__).resolve().parents[1] / "data"
KAPPA = 1.0 / 6250.0
V = 300.0 / 3.6
#: (FMU signal, one-piece state)
PAIRS = (("body.yc", "yc"), ("body.phic", "phic"), ("body.psic", "psic"), ("front.y1", "front_y1"),
         ("front.yt", "front_yt"), ("rear.y1", "rear_y1"), ("rear.yt", "rear_yt"), ("front.psit", "front_psit"))


def _curve(start: str, stop: float = 1.0) -> dict:
    sc = load_scenario(DATA / "vehicle_release.toml")
    raw = copy.deepcopy(dict(sc.raw))
    raw["scenario"]["stop"] = stop
    for n in ("body", "front", "rear"):
        raw["fmus"][n]["initial_state"] = start
        raw["fmus"][n]["parameters"] = {k: v for k, v in raw["fmus"][n].get("parameters", {}).items()
                                        if not k.endswith("_0")}
        raw["inputs"][f"{n}.curvature"] = KAPPA
    raw["record"]["signals"] = sorted({s for s, _ in PAIRS} | {f"{b}.flange_{w}" for b in ("front", "rear")
                                                               for w in ("L1", "R1", "L2", "R2")})
    return raw


def test_the_vehicle_starts_at_the_one_piece_vehicles_equilibrium_and_stays_there(fmu_dir, fmu_names,
                                                                                monkeypatch):
    runner_fmus(["CarBody", "Bogie12"], fmu_dir, fmu_names, monkeypatch)
    raw = _curve("quasi_static")
    r = run_scenario(parse_scenario(raw, DATA / "vehicle_release.toml"), fmu_dir=fmu_dir)
    assert r.status == "ok"
    v = Vehicle()
    x = dict(zip(v.state_names(), equilibrium(v, input_vector(v, {"V": V, "curvature": KAPPA, "front_curvature":
                                                                     KAPPA, "rear_curvature": KAPPA}))))
    # on this uncanted curve the car body leans out onto its lateral bump stops: the start is not trivial
    assert x["yc"] > 0.05 and x["phic"] < -0.01
    for sig, state in PAIRS:
        s = r.signals[sig]
        assert s[0] == pytest.approx(x[state], rel=1e-6, abs=1e-12), sig
        assert np.ptp(s) <= 1e-9 * max(abs(x[state]), 1e-3), sig      # at rest through the first second
    assert all(np.max(r.signals[k]) == 0.0 for k in r.signals if ".flange_" in k)


def test_from_the_centred_start_the_car_body_swings_out(fmu_dir, fmu_names, monkeypatch):
    """The same curve from the given (centred) start: the car body moves by centimetres in the first second,
    which is what the coupled quasi-static start removes."""
    runner_fmus(["CarBody", "Bogie12"], fmu_dir, fmu_names, monkeypatch)
    r = run_scenario(parse_scenario(_curve("given"), DATA / "vehicle_release.toml"), fmu_dir=fmu_dir)
    assert r.status == "ok" and np.ptp(r.signals["body.yc"]) > 0.02


def test_a_coupled_start_that_needs_an_fmu_initialised_later_is_refused(fmu_dir, fmu_names, monkeypatch):
    runner_fmus(["CarBody", "Bogie12", "TrackCurvature"], fmu_dir, fmu_names, monkeypatch)
    raw = _curve("quasi_static", stop=0.01)
    del raw["inputs"]["front.curvature"]
    raw["fmus"]["track"] = {"fmu": "TrackCurvature", "parameters": {"L_tan": 0.0, "L_tr1": 0.0, "L_circ": 1e5,
                                                                    "L_tr2": 0.0, "R": 6250.0, "phi_c": 0.0}}
    raw["inputs"]["track.V"] = V
    raw["connections"] = list(raw.get("connections", [])) + [{"from": "track.curvature", "to": "front.curvature"}]
    raw["scenario"]["order"] = ["body", "front", "rear", "track"]
    with pytest.raises(ScenarioError, match=r"the quasi-static start of body, front, rear needs the outputs of "
                                            r"track first; put it before body in scenario.order"):
        run_scenario(parse_scenario(raw, DATA / "vehicle_release.toml"), fmu_dir=fmu_dir)
