"""Scenario files: parsing, unit conversion and the errors for bad input (messages pinned)."""

import pytest

from railfmu.cosim.scenario import load_scenario, parse_scenario, quantity
from railfmu.errors import ScenarioError

BASE = {
    "scenario": {"name": "t", "stop": 1.0, "step": 0.01},
    "fmus": {"track": {"fmu": "TrackCurvature"}, "bogie": {"fmu": "Bogie12", "parameters": {"K_px": "1800 kN/m"}}},
    "inputs": {"bogie.V": "300 km/h"},
    "connections": [{"from": "track.curvature", "to": "bogie.curvature"}],
}


def make(**patch):
    import copy
    d = copy.deepcopy(BASE)
    for k, v in patch.items():
        d[k] = v
    return d


def test_values_with_units_become_si():
    sc = parse_scenario(make())
    assert sc.inputs["bogie.V"] == pytest.approx(300 / 3.6)
    assert sc.fmu("bogie").parameters["K_px"] == pytest.approx(1.8e6)
    assert sc.n_steps == 100 and sc.algorithm == "gauss-seidel"
    assert quantity("69 deg", "x") == pytest.approx(1.2043, abs=1e-4)
    assert quantity(5, "x") == 5.0


def test_grid_is_cartesian_and_reduced():
    d = make(sweep={"axis": [
        {"name": "V", "targets": ["bogie.V"], "values": [100, 200, 300], "unit": "km/h", "reduced": [100, 300]},
        {"name": "K_px", "targets": "bogie.K_px", "values": ["900 kN/m", "1800 kN/m"]}]})
    d.pop("inputs")
    sc = parse_scenario(d)
    g = sc.grid()
    assert len(g) == 6 and g[0] == {"V": pytest.approx(100 / 3.6), "K_px": 9e5}
    assert len(sc.grid(reduced=True)) == 4


@pytest.mark.parametrize("patch, msg", [
    ({"scenario": {"stop": 1.0, "step": 0.01, "stpe": 1}},
     "scenario: [scenario]: unknown key 'stpe' (did you mean 'stop', 'step'?); valid keys: algorithm, description, "
     "extrapolate, headline, name, order, start, step, stop"),
    ({"scenario": {"stop": 1.0, "step": 0.0}},
     "scenario: scenario.step = 0.0 s must be > 0 (the communication step)"),
    ({"scenario": {"stop": 1.0, "step": -0.01}},
     "scenario: scenario.step = -0.01 s must be > 0 (the communication step)"),
    ({"scenario": {"stop": 1.0, "step": 0.003}},
     "scenario: (stop - start)/step = 333.333 is not a whole number of communication steps; choose stop or "
     "step so that it is"),
    ({"scenario": {"start": -1.797693134862316e+306, "stop": 1.0, "step": 0.01}},
     "scenario: (stop - start)/step = inf communication steps (start = -1.797693134862316e+306 s, stop = 1.0 s, "
     "step = 0.01 s) is more than any run can take; give a shorter run or a longer step"),
    ({"scenario": {"stop": 1.0, "step": 0.01, "algorithm": "newton"}},
     "scenario: scenario.algorithm = 'newton'; choose one of gauss-seidel, jacobi"),
    ({"fmus": {"bogie": {"fmu": "Bogie13"}}},
     "scenario: fmus.bogie.fmu = 'Bogie13' is neither a built-in FMU (did you mean 'Bogie12'?) "
     "(Bogie12, RollerRig, TrackCurvature, Earthquake, TrackIrregularity, CarBody) nor a path to a .fmu file"),
    ({"fmus": {"bogie": {"fmu": "missing/Nope.fmu"}}},
     "scenario: fmus.bogie.fmu: file 'missing/Nope.fmu' does not exist"),
    ({"connections": [{"from": "trak.curvature", "to": "bogie.curvature"}]},
     "scenario: connections[0].from: unknown FMU instance 'trak' in 'trak.curvature' (did you mean 'track'?); "
     "instances: track, bogie"),
    ({"inputs": {"bogie.V": "300 kmh"}},
     "scenario: inputs.'bogie.V': unknown unit 'kmh' in '300 kmh'; known units:"),
    ({"inputs": {"bogie.curvature": 0.001}},
     "scenario: input 'bogie.curvature' is both connected and set in [inputs]; keep one"),
    ({"wrong": {}}, "scenario: unknown key 'wrong'"),
])
def test_bad_scenarios_name_the_key(patch, msg):
    with pytest.raises(ScenarioError) as e:
        parse_scenario(make(**patch))
    assert str(e.value).startswith(msg)


def test_missing_file_and_unknown_name(tmp_path):
    with pytest.raises(ScenarioError, match=r"scenario file '.*nope.toml' does not exist; shipped scenarios:"):
        load_scenario(tmp_path / "nope.toml")
    with pytest.raises(ScenarioError, match=r"^no scenario 'earthquak_curve'"):
        load_scenario("earthquak_curve")


def test_bad_toml_names_the_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[scenario\nstop = 1")
    with pytest.raises(ScenarioError, match=r"bad.toml: not valid TOML"):
        load_scenario(p)


def test_a_value_with_a_unit_keeps_its_unit_for_the_dimension_check():
    import pickle

    from railfmu.cosim.scenario import Quantity
    q = quantity("300 km/h", "x")
    assert isinstance(q, Quantity) and q.unit == "km/h" and q.text == "300 km/h" and q == pytest.approx(300 / 3.6)
    back = pickle.loads(pickle.dumps(q))          # sweep jobs travel to worker processes
    assert isinstance(back, Quantity) and back.unit == "km/h" and back == q
    assert type(quantity(5, "x")) is float and type(quantity("5", "x")) is float   # plain numbers stay SI
    with pytest.raises(ScenarioError, match=r"^scenario: scenario.step = '5 mm' is not a time; give seconds"):
        parse_scenario(make(scenario={"stop": 1.0, "step": "5 mm"}))


def test_any_value_of_any_key_is_a_scenario_or_a_scenario_error():
    """Whatever a TOML file holds at any key of the schema, the parser answers with a Scenario or a
    ScenarioError, never another exception (a traceback for the user)."""
    from hypothesis import given, settings, strategies as st

    from railfmu.cosim.scenario import SCHEMA

    leaf = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.floats(allow_nan=True), st.text(max_size=6),
                     st.sampled_from(["bogie.V", "track.s", "300 km/h", "1 s", "rms", "jacobi", "../x"]))
    value = st.recursive(leaf, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(st.text(max_size=4), inner, max_size=3)),
                         max_leaves=6)
    places = [(table, key) for table, keys in SCHEMA.items() for key in keys]

    @settings(max_examples=300, deadline=None)
    @given(st.sampled_from(places), value.filter(lambda v: v is not None))
    def check(place, v):
        raw = make()
        raw["metrics"] = {"m": {"signal": "bogie.y1"}}
        raw["sweep"] = {"axis": [{"name": "V", "targets": ["bogie.V"], "values": [50.0]}]}
        table, key = place
        target = {"": raw, "scenario": raw["scenario"], "fmus.*": raw["fmus"]["bogie"],
                  "connections[]": raw["connections"][0], "record": raw.setdefault("record", {}),
                  "sweep": raw["sweep"], "sweep.axis[]": raw["sweep"]["axis"][0],
                  "metrics.*": raw["metrics"]["m"]}[table]
        target[key] = v
        try:
            parse_scenario(raw)
        except ScenarioError:
            pass
    check()
