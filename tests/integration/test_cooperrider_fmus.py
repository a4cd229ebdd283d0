"""DYTSI's Cooperrider car through FMUs (a CarBody on two Bogie12s, DYTSI's contact table read from the
contact_table_file String parameter, Shen-Hedrick-Elkins saturation): its linear critical speed is the Python
API's. At a speed below and one above the API's critical speed (railfmu.analysis.cooperrider.linear_critical_speed)
the growth rate of the leading wheelset's envelope in the co-simulation equals the one-piece vehicle's, measured
the same way (within 10 %), and has the sign of the hunting eigenvalue's real part (and its size within 25 %: above the
critical speed the 10 Hz motion grows more slowly than its linear rate once it passes 0.3 mm, so a 6 s
envelope under-reads it), so the
sign change, the FMUs' critical speed, lies where the API puts it."""
from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from fmuhelp import runner_fmus
from railfmu.analysis import cooperrider as coop
from railfmu.analysis import stability as st
from railfmu.analysis.vehicle_modes import HUNTING_BAND_HZ, TANGENT, _BOGIE_LATERAL, _with_rates
from railfmu.contact.external_table import DYTSI_TABLE
from railfmu.cosim.master import run_scenario
from railfmu.cosim.scenario import load_scenario, parse_scenario
from railfmu.parameters import get_parameter_set

DATA = Path(__file__).resolve().parents[1] / "data"
#: speeds [m/s] below and above the API's 221.4 m/s (docs/validation.md, "The Cooperrider car"); the hunting
#: eigenvalue there is -0.64 + 43.2i and +0.50 + 65.1i 1/s
SPEEDS = (215.0, 225.0)
#: short enough that the growing run stays off the flange (0.1 mm grows about 20 times in 6 s)
T_RUN = 6.0
#: FMUs against the one-piece vehicle, same measurement: 10 % of the rate plus 0.01 1/s (measured: 0.003 1/s at
#: 225 m/s, 0.06 1/s at 215 m/s, where the decaying run carries the car body's modes too)
TOL_REL, TOL_ABS = 0.10, 0.01


def _scenario(V: float):
    raw = copy.deepcopy(dict(load_scenario(DATA / "vehicle_release.toml").raw))
    raw["scenario"].update(name="cooperrider_release", stop=T_RUN, step=0.005)
    bogie = get_parameter_set("cooperrider")
    body = get_parameter_set("carbody_cooperrider")
    v = coop.vehicle()
    common = {k: bogie[k] for k in bogie} | {"W_ext": v.W_ext, "car_body_load": "port",
                                                    "geometry": "table_file", "saturation": "she",
                                                    "contact_table_file": str(DYTSI_TABLE)}
    raw["fmus"]["body"]["parameters"] = {k: body[k] for k in body}
    raw["fmus"]["front"]["parameters"] = common | {"y1_0": coop.Y_START}
    raw["fmus"]["rear"]["parameters"] = common | {"y1_0": 0.0}
    raw["inputs"] = {f"{i}.{n}": val for i in ("body", "front", "rear")
                     for n, val in (("V", V), ("curvature", 0.0), ("cant", 0.0))}
    raw["record"] = {"signals": ["front.y1"]}
    return parse_scenario(raw, DATA / "vehicle_release.toml")


def growth_rate(t: np.ndarray, y: np.ndarray, f_hz: float) -> float:
    """Exponential rate [1/s] of the envelope of ``y``: the log of the peaks of |y - moving mean| (one period
    window) fitted by a line over the second half of the record."""
    n = max(3, int(round(1.0 / (f_hz * (t[1] - t[0])))))
    yc = y - np.convolve(y, np.ones(n) / n, mode="same")
    peaks = [k for k in range(1, len(yc) - 1) if abs(yc[k]) >= abs(yc[k - 1]) and abs(yc[k]) > abs(yc[k + 1])
             and t[k] > 0.5 * t[-1] and t[k] < t[-1] - 1.0]
    tp, ap = t[peaks], np.abs(yc[peaks])
    return float(np.polyfit(tp, np.log(ap), 1)[0])


def test_fmus_linear_critical_speed_is_the_apis(fmu_dir, fmu_names, monkeypatch):
    runner_fmus(["CarBody", "Bogie12"], fmu_dir, fmu_names, monkeypatch)
    v = coop.vehicle()
    V_cr = coop.linear_critical_speed(v).V
    assert SPEEDS[0] < V_cr < SPEEDS[1]
    measured = []
    for V in SPEEDS:
        e = st.eigen(v, V, inputs=TANGENT)
        k = st.hunting_mode(e, HUNTING_BAND_HZ, _with_rates(_BOGIE_LATERAL), 0.5)
        lam = e.values[k]
        r = run_scenario(_scenario(V), fmu_dir=fmu_dir)
        assert r.status == "ok", r.message
        f = lam.imag / (2 * math.pi)
        rate = growth_rate(np.asarray(r["time"]), np.asarray(r["front.y1"]), f)
        measured.append(rate)
        u = coop.track_inputs(v, V, False)[None, :]
        x = v.initial_state({"front_y1": coop.Y_START})
        iy = v.state_names().index("front_y1")
        ys = [x[iy]]
        for _ in range(int(round(T_RUN / 0.005))):
            x = v.rk4_steps(x, u, 0.0, 5e-4, 10)
            ys.append(x[iy])
        one_piece = growth_rate(0.005 * np.arange(len(ys)), np.array(ys), f)
        assert abs(rate - one_piece) <= TOL_REL * abs(one_piece) + TOL_ABS, (V, rate, one_piece)
        assert rate == pytest.approx(lam.real, rel=0.25), (V, rate, lam)
    assert measured[0] < 0.0 < measured[1]            # the FMUs' critical speed is between the two speeds
