"""railfmu critical-speed: the table and the JSON, for both models."""
import json

import pytest

from railfmu.cli import main


def test_roller_rig_linear_table_scales_by_five(capsys):
    assert main(["critical-speed"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[:2] == ["case", "definition"] and out[7] == "" and "--definition both" in out[8]
    assert main(["critical-speed", "--json"]) == 0
    rows = {r["case"]: r for r in json.loads(capsys.readouterr().out)["rows"]}
    full, ideal = rows["full scale, on track"], rows["1/5 ideal, on track"]
    # ideal similarity with time scale 1: V_cr scales exactly with the length scale, f unchanged (T7)
    assert full["V_cr_m_s"] / ideal["V_cr_m_s"] == pytest.approx(5.0, rel=1e-5)
    assert full["frequency_Hz"] == pytest.approx(ideal["frequency_Hz"], rel=1e-5)


def test_json_has_speeds_in_both_units_and_the_parameters(capsys):
    assert main(["critical-speed", "--params", "anyakwo2012_rig", "--set", "K_px=2e5", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    r = d["rows"][0]
    assert r["V_cr_km_h"] == pytest.approx(3.6 * r["V_cr_m_s"])
    assert r["definition"] == "linear" and r["frequency_Hz"] > 0 and r["lam_e"] > 0
    assert d["model"] == "roller_rig"


def test_bogie12_linear(capsys):
    assert main(["critical-speed", "--model", "bogie12", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)["rows"][0]
    assert 60.0 < r["V_cr_m_s"] < 250.0
    assert r["wavelength_m"] == pytest.approx(r["V_cr_m_s"] / r["frequency_Hz"])


def test_bogie12_nonlinear_is_refused_with_a_reason(capsys):
    assert main(["critical-speed", "--model", "bogie12", "--definition", "nonlinear"]) == 2
    assert "only --definition linear is available" in capsys.readouterr().err
