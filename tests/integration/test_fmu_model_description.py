"""The built FMUs' modelDescriptions: fmpy validation, units, ranges, dependencies, variability."""
from __future__ import annotations

import zipfile
import xml.etree.ElementTree as ET

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from railfmu.fmu.build import validate_all
from railfmu.parameters import get_parameter_set
from railfmu.units import UNITS


def _xml(path):
    with zipfile.ZipFile(path) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def test_every_fmu_validates_with_zero_problems(fmu_dir, fmu_names):
    problems = validate_all(fmu_dir)
    assert set(fmu_names) | {"Oscillator"} <= set(problems)
    assert problems == {k: [] for k in problems}
    for n in fmu_names:  # the library call itself, not only our wrapper
        assert validate_fmu(str(fmu_dir / f"{n}.fmu")) == []


def test_units_ranges_and_variability(fmu_dir, fmu_names):
    for n in fmu_names + ["Oscillator"]:
        root = _xml(fmu_dir / f"{n}.fmu")
        tags = [c.tag for c in root]
        assert tags.index("UnitDefinitions") == tags.index("CoSimulation") + 1
        defined = {u.get("name"): u.find("BaseUnit").attrib for u in root.find("UnitDefinitions")}
        for u, exps in defined.items():
            assert {k: int(v) for k, v in exps.items()} == UNITS[u][1]
        for sv in root.find("ModelVariables"):
            assert sv.get("description"), sv.get("name")
            assert sv.get("variability") in ("fixed", "tunable", "continuous"), sv.get("name")
            if sv.get("causality") == "parameter":
                assert sv.get("variability") in ("fixed", "tunable")
                assert sv[0].get("start") is not None
            if sv[0].tag == "Real" and sv.get("name") != "solver_atol":
                assert sv[0].get("unit") in defined, f"{n}.{sv.get('name')} has no defined unit"


def test_bogie12_parameters_carry_the_sets_metadata(fmu_dir, fmu_names):
    if "Bogie12" not in fmu_names:
        pytest.skip("Bogie12 model not available")
    md = read_model_description(str(fmu_dir / "Bogie12.fmu"))
    ps = get_parameter_set("cheng2012")
    by = {v.name: v for v in md.modelVariables}
    for f in ps.fields.values():
        v = by[f.name]
        assert float(v.start) == f.value and v.unit == f.unit and v.causality == "parameter"
        if f.range.low > -float("inf"):
            assert float(v.min) == f.range.low
        assert f.source in v.description
    # one initial condition per state, from the set where it has one
    for s in ("y1", "psit", "y1_dot"):
        assert f"{s}_0" in by
    assert float(by["y1_0"].start) == ps["y1_0"]


def test_outputs_dependencies_and_initial_unknowns(fmu_dir):
    root = _xml(fmu_dir / "Oscillator.fmu")
    names = [sv.get("name") for sv in root.find("ModelVariables")]
    idx = {n: str(i + 1) for i, n in enumerate(names)}
    outs = {u.get("index"): u.get("dependencies") for u in root.find("ModelStructure/Outputs")}
    assert outs == {idx["x"]: "", idx["v"]: "", idx["a"]: idx["F"], idx["weight"]: ""}
    init = [u.get("index") for u in root.find("ModelStructure/InitialUnknowns")]
    assert sorted(init) == sorted(outs)
    by = {sv.get("name"): sv for sv in root.find("ModelVariables")}
    assert by["k"].get("variability") == "tunable" and by["m"].get("variability") == "fixed"
    assert by["damping"][0].tag == "Boolean" and by["damping"][0].get("start") == "true"
    assert by["force_sign"][0].tag == "Integer" and by["force_sign"][0].get("max") == "1"
    assert by["x_0"][0].get("start") == "0.01" and by["v_0"][0].get("start") == "0.0"
    root_cs = root.find("CoSimulation").attrib
    assert root_cs["canGetAndSetFMUstate"] == "true" and root_cs["canSerializeFMUstate"] == "true"


def test_docs_reference_lists_every_variable(fmu_dir, fmu_names):
    from railfmu.fmu.docs import BEGIN, END, reference, splice

    ref = reference(fmu_dir)
    for n in fmu_names:
        md = read_model_description(str(fmu_dir / f"{n}.fmu"))
        assert f"### {n}" in ref
        for v in md.modelVariables:
            assert f"| `{v.name}` |" in ref
    doc = splice("# t\n\ntext\n" + BEGIN + "\nold\n" + END + "\ntail\n", "NEW")
    assert "old" not in doc and "NEW" in doc and doc.endswith("tail\n")
