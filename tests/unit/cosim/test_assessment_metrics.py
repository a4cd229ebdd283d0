"""The runner's EN 14363 metric kinds (yq_2m, sum_y_2m, frame_rms, nadal) against closed forms."""
from __future__ import annotations

import math

import numpy as np
import pytest

from railfmu.cosim.master import RunResult
from railfmu.cosim.results import assessment, assessment_fields, assessment_line, metric_limits, metric_value
from railfmu.cosim.scenario import parse_scenario
from railfmu.errors import ScenarioError

BASE = {
    "scenario": {"name": "t", "stop": 1.0, "step": 0.01},
    "fmus": {"track": {"fmu": "TrackCurvature"}, "bogie": {"fmu": "Bogie12"}},
    "inputs": {"bogie.V": "300 km/h"},
    "connections": [{"from": "track.curvature", "to": "bogie.curvature"}],
    "record": {"signals": ["bogie.y1"]},
}


def scenario(**metrics):
    import copy
    d = copy.deepcopy(BASE)
    d["metrics"] = metrics
    return parse_scenario(d)


def run(t, **signals):
    return RunResult("t", np.asarray(t, float), {k: np.asarray(v, float) for k, v in signals.items()}, {})


def test_yq_2m_is_the_percentile_of_the_2m_mean_in_distance():
    """Y/Q = c + A sin(2 pi s / L) sampled unevenly in time: the 2 m mean of the sine is
    A sin(pi*2/L)/(pi*2/L) in amplitude, whatever the speed; its 99.85 % percentile c + that times
    cos(0.0015 pi) (a sinusoid's percentile); the 20 Hz low-pass keeps these 0.3-0.5 Hz."""
    sc = scenario(q={"signal": "bogie.QP_L1", "kind": "yq_2m", "distance": "track.s"})
    m = sc.metrics[0]
    assert m.threshold == 0.8 and "track.s" in sc.signals       # the limit is the threshold; s is recorded
    # the speed varies (20 to 30 m/s) slowly: a causal filter delays by a time, which a fast change of speed
    # would turn into a varying shift in distance
    s = np.cumsum(np.r_[0.0, 0.002 + 0.001 * np.sin(np.arange(200000) * 2e-5) ** 2])
    t = np.arange(s.size) * 1e-4
    L, A, c = 10.0, 0.3, 0.2
    r = run(t, **{"bogie.QP_L1": c + A * np.sin(2 * np.pi * s / L), "track.s": s})
    x = math.pi * 2.0 / L
    amp = A * math.sin(x) / x
    # the percentile of ~1000 sliding means of a sinusoid: between the continuous distribution's and the peak,
    # within 3e-4 (the filter's 21 ms delay is a shift in distance that changes with the speed)
    v = metric_value(m, r)
    assert (c + amp * math.cos(0.0015 * math.pi)) * (1 - 3e-4) <= v <= (c + amp) * (1 + 3e-4)
    lim = metric_limits(sc, r)["q"]
    assert lim["limit"] == 0.8 and "EN 14363" in lim["source"]


def test_sum_y_2m_limit_is_prudhomme():
    sc = scenario(f={"signal": "bogie.SumY_1", "kind": "sum_y_2m", "distance": "track.s", "axle_load": "90 kN",
                     "alpha": 0.85})
    m = sc.metrics[0]
    assert m.threshold == pytest.approx(0.85 * (10e3 + 30e3))
    s = np.linspace(0.0, 100.0, 5001)
    r = run(s / 50.0, **{"bogie.SumY_1": np.full(s.size, -12e3), "track.s": s})
    a = assessment(m, r)
    assert a.value == pytest.approx(12e3) and a.limit == pytest.approx(34e3) and "Prud'homme" in a.source
    assert (a.unit, a.limit_name, a.verdict) == ("N", "Prud'homme limit", "ok")
    assert assessment_line(assessment_fields(a)) == "sum Y (2 m) 12 kN, Prud'homme limit 34 kN: 35 %, ok"


def test_frame_rms_of_a_hunting_sine_and_a_short_record():
    """A 5 Hz frame acceleration of amplitude 2 m/s^2 plus a 0.5 Hz one: the band-pass 3-7 Hz keeps
    the first, whose 100 m RMS is 2/sqrt(2); the limit is (12 - m_b/5)/2."""
    sc = scenario(a={"signal": "bogie.ay_t1", "kind": "frame_rms", "distance": "track.s", "bogie_mass": "2500 kg"})
    m = sc.metrics[0]
    assert m.threshold == pytest.approx((12 - 0.5) / 2)
    t = np.arange(0.0, 8.0, 1e-3)
    V = 60.0
    a = 2.0 * np.sin(2 * np.pi * 5.0 * t) + 1.0 * np.sin(2 * np.pi * 0.5 * t)
    r = assessment(m, run(t, **{"bogie.ay_t1": a, "track.s": V * t}))
    assert r.value == pytest.approx(2.0 / math.sqrt(2.0), rel=0.03)
    assert "f0 = 5 Hz" in r.source and r.verdict == "ok" and r.unit == "m/s2"
    assert np.allclose(np.diff(r.s), 10.0) and r.curve.size == r.s.size
    # less than 100 m of track: no value, and the source says why
    r = assessment(m, run(t[:1000], **{"bogie.ay_t1": a[:1000], "track.s": V * t[:1000]}))
    assert r.value is None and "less than 100 m" in r.source and r.verdict == "not assessed"
    assert assessment_line(assessment_fields(r)) == ("frame acceleration (RMS): not assessed (the record covers "
                                                     "less than 100 m of track)")


def test_nadal_limit_at_the_largest_contact_angle():
    sc = scenario(n={"signal": "bogie.QP_L1", "kind": "nadal", "angle": "bogie.delta_L1", "mu": 0.36})
    m = sc.metrics[0]
    t = np.linspace(0, 1, 11)
    ang = np.linspace(0.05, math.radians(60.0), 11)
    a = assessment(m, run(t, **{"bogie.QP_L1": np.linspace(0, 0.5, 11), "bogie.delta_L1": ang}))
    tan = math.tan(math.radians(60.0))
    assert a.value == 0.5 and a.limit == pytest.approx((tan - 0.36) / (1 + 0.36 * tan))
    assert assessment_line(assessment_fields(a)) == "Y/Q (largest) 0.5, Nadal limit 0.845: 59 %, ok"
    # no flange: the contact angle stays below atan(mu), no limit
    a = assessment(m, run(t, **{"bogie.QP_L1": t, "bogie.delta_L1": np.full(11, 0.05)}))
    assert a.limit is None and "no flange climbing" in a.source and a.verdict == "no limit"


@pytest.mark.parametrize("metric, msg", [
    ({"signal": "bogie.QP_L1", "kind": "yq_2m"}, "kind = 'yq_2m' needs key 'distance'"),
    ({"signal": "bogie.SumY_1", "kind": "sum_y_2m", "distance": "track.s", "axle_load": "90 km/h"},
     "metrics.m.axle_load = '90 km/h' has the wrong dimension; give a force"),
    ({"signal": "bogie.ay_t1", "kind": "frame_rms", "distance": "track.s", "bogie_mass": -1.0},
     "metrics.m.bogie_mass = -1.0 must be a finite number > 0"),
    ({"signal": "bogie.QP_L1", "kind": "max", "distance": "track.s"}, "unknown key 'distance'"),
])
def test_bad_assessment_metrics_are_refused(metric, msg):
    with pytest.raises(ScenarioError) as e:
        scenario(m=metric)
    assert msg in str(e.value)


def test_a_run_reports_each_assessment_with_unit_limit_ratio_and_verdict_and_draws_them(tmp_path):
    """The JSON fields, the printed line and the assessment figure of a run with three EN 14363 metrics."""
    from railfmu.cosim.cli import _metric_lines
    from railfmu.cosim.report import write_run
    sc = scenario(
        q={"signal": "bogie.QP_L1", "kind": "yq_2m", "distance": "track.s"},
        f={"signal": "bogie.SumY_1", "kind": "sum_y_2m", "distance": "track.s", "axle_load": "66.967 kN"},
        a={"signal": "bogie.ay_t1", "kind": "frame_rms", "distance": "track.s", "bogie_mass": "2586.06 kg",
           "from": 1.0},              # after the band-pass's start-up on the sine that starts at t = 0
        y={"signal": "bogie.y1", "kind": "maxabs"})
    t = np.arange(0.0, 3.0, 5e-4)
    s = 100.0 * t                      # a 100 m window holds 5 periods of the 5 Hz
    r = RunResult("t", t, {"bogie.QP_L1": np.full(t.size, 0.3), "bogie.SumY_1": np.full(t.size, 40e3),
                           "bogie.ay_t1": 2.0 * np.sin(2 * np.pi * 5.0 * t), "bogie.y1": np.full(t.size, 0.004),
                           "track.s": s}, {"bogie.y1": "m", "bogie.SumY_1": "N"})
    out = write_run(sc, r, tmp_path)
    f = out["assessments"]
    assert f["f"]["verdict"] == "limit exceeded" and f["f"]["unit"] == "N"
    assert f["f"]["ratio"] == pytest.approx(40e3 / (10e3 + 66967.0 / 3), rel=1e-9)
    assert f["q"]["value"] == pytest.approx(0.3) and f["q"]["limit"] == 0.8 and f["q"]["verdict"] == "ok"
    assert f["a"]["limit"] == pytest.approx((12 - 2.58606 / 5) / 2)
    lines = _metric_lines(out)
    assert "  q: Y/Q (2 m) 0.3, EN 14363 limit 0.8: 38 %, ok" in lines
    assert "  f: sum Y (2 m) 40 kN, Prud'homme limit 32.3 kN: 124 %, limit exceeded" in lines
    assert any(x.startswith("  a: frame acceleration (RMS) 1.41 m/s2, EN 14363 limit 5.74 m/s2: 25 %, ok")
               for x in lines), lines
    assert "  y = 0.004 m" in lines
    assert (tmp_path / "t_assessment.png").stat().st_size > 10_000
    assert out["files"]["assessment_figure"].endswith("t_assessment.png")


def test_a_record_the_processing_refuses_gives_no_value_and_says_why():
    """A NaN in the record (a run that diverged at its end) is not assessed; the summary survives."""
    sc = scenario(f={"signal": "bogie.SumY_1", "kind": "sum_y_2m", "distance": "track.s", "axle_load": "90 kN"})
    t = np.arange(0.0, 1.0, 1e-3)
    y = np.full(t.size, 1e3)
    y[-1] = math.nan
    a = assessment(sc.metrics[0], run(t, **{"bogie.SumY_1": y, "track.s": 30.0 * t}))
    assert a.value is None and a.verdict == "not assessed" and "nan at index 999" in a.source and "not assessed" in a.source
    assert a.limit == pytest.approx(40e3)


def test_a_plain_metric_with_a_threshold_prints_it_as_its_limit_with_ratio_and_verdict(tmp_path):
    """``max``/``rms``/``min`` with a threshold: limit, ratio and verdict in the JSON and the printed line;
    ``time_above``'s threshold is a level, not a limit, and gets none."""
    from railfmu.cosim.cli import _metric_lines
    from railfmu.cosim.report import write_run
    sc = scenario(hi={"signal": "bogie.QP_L1", "kind": "max", "threshold": 0.8},
                  lo={"signal": "bogie.QP_L1", "kind": "min", "threshold": 0.5},
                  r={"signal": "bogie.y1", "kind": "rms", "threshold": 0.001},
                  ta={"signal": "bogie.QP_L1", "kind": "time_above", "threshold": 0.5})
    t = np.arange(0.0, 1.0, 0.01)
    q = 0.2 + 0.2 * t                  # 0.2 ... 0.398: max 0.398, min 0.2
    r = RunResult("t", t, {"bogie.QP_L1": q, "bogie.y1": np.full(t.size, 0.004)}, {"bogie.y1": "m"})
    out = write_run(sc, r, tmp_path)
    c = out["threshold_checks"]
    assert set(c) == {"hi", "lo", "r"}
    assert c["hi"]["verdict"] == "ok" and c["hi"]["ratio"] == pytest.approx(q.max() / 0.8, rel=1e-12)
    assert c["lo"]["verdict"] == "limit exceeded" and c["lo"]["bound"] == "lower"
    assert c["r"]["verdict"] == "limit exceeded" and c["r"]["ratio"] == pytest.approx(4.0, rel=1e-12)
    lines = _metric_lines(out)
    assert "  hi = 0.398, limit 0.8 (the scenario's threshold): 50 %, ok" in lines
    assert "  lo = 0.2, lower limit 0.5 (the scenario's threshold): 40 %, limit exceeded" in lines
    assert "  r = 0.004 m, limit 0.001 m (the scenario's threshold): 400 %, limit exceeded" in lines
    assert any(x.startswith("  ta = ") and "limit" not in x for x in lines), lines
