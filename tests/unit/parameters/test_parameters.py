"""Parameter sets: completeness of metadata, the derived 1/5 set against the paper, error messages."""
import math
import re

import pytest

from railfmu.errors import ParameterError
from railfmu.parameters import available, get_parameter_set
from railfmu.parameters.scaling import length_exponent, scale_ideal
from railfmu.units import UNITS


@pytest.mark.parametrize("name", available())
def test_every_field_has_unit_range_description_and_source(name):
    ps = get_parameter_set(name)
    assert len(ps) >= 5
    for f in ps.fields.values():
        assert f.unit in UNITS, (f.name, f.unit)
        assert f.description.strip(), f.name
        assert f.source.strip(), f.name
        assert f.range.contains(f.value), (f.name, f.value, str(f.range))
        assert math.isfinite(f.value)


def test_assumptions_are_marked_with_a_reason():
    ps = get_parameter_set("cheng2012")
    for k in ("C_px", "C_py", "W_ext", "phi_se", "d_f", "k_c"):
        src = ps.field(k).source
        assert src.startswith("assumption: ") and len(src) > len("assumption: ") + 10, (k, src)
    # Table I values carry the table as their source
    for k in ("m_w", "K_px", "f11", "f33", "mu"):
        assert ps.field(k).source.startswith("Cheng 2012, Table I")


def test_cheng_table_values_and_corrected_creep_units():
    ps = get_parameter_set("cheng2012")
    assert ps["m_w"] == 1117.9 and ps["m_t"] == 350.26
    assert ps["K_px"] == 9e5 and ps["K_py"] == 3.9e5 and ps["C_sx"] == 3.2e4 and ps["C_sy"] == 1e4
    # Table I prints these units swapped: f12 is a force times length, f22 force times length squared
    assert ps.field("f12").unit == "N.m" and ps["f12"] == 3120.0
    assert ps.field("f22").unit == "N.m2" and ps["f22"] == 16.0


# Anyakwo Table 1, 1/5 column as printed (value, printed decimals of the mantissa)
RIG_TABLE = {
    "m": (12.7, 0.05), "m_b": (20.9, 0.05), "I_w": (0.32, 0.005), "I_b": (1.26, 0.005),
    "K_py": (36e3, 0.5e3), "K_px": (100e3, 0.5e3), "C_py": (2.67e2, 0.005e2), "C_px": (12.05e2, 0.005e2),
    "b": (0.25, 0.005), "r0": (0.1, 0.05), "R_roller": (0.18, 0.005), "l0": (0.287 / 2, 0.0005 / 2),
}
# half the last printed digit of the full-scale column, for the same rows
FULL_ROUNDING = {"m": 0.05, "m_b": 0.05, "I_w": 0.5, "I_b": 0.05, "K_py": 0.05e6, "K_px": 0.05e6,
                 "C_py": 0.005e4, "C_px": 0.005e5, "b": 0.005, "r0": 0.05, "R_roller": 0.0, "l0": 0.0005 / 2}


@pytest.mark.parametrize("key", sorted(RIG_TABLE))
def test_derived_rig_values_match_table_1_within_printed_rounding(key):
    full, rig = get_parameter_set("anyakwo2012_full"), get_parameter_set("anyakwo2012_rig")
    printed, half_digit = RIG_TABLE[key]
    e = length_exponent(full.field(key).unit)
    tol = half_digit + FULL_ROUNDING[key] / 5.0 ** e
    assert rig[key] == pytest.approx(full[key] / 5.0 ** e, rel=1e-12)
    assert abs(rig[key] - printed) <= tol * (1 + 1e-9), (key, rig[key], printed, tol)
    assert rig.field(key).source.startswith("derived: ")


def test_scaling_exponents_follow_time_scale_one():
    assert length_exponent("kg") == 3 and length_exponent("kg.m2") == 5
    assert length_exponent("N/m") == 3 and length_exponent("N.s/m") == 3
    assert length_exponent("N") == 4 and length_exponent("N.m") == 5 and length_exponent("N.m2") == 6
    assert length_exponent("m/s") == 1 and length_exponent("1") == 0 and length_exponent("Hz") == 0


def test_rig_set_is_derived_not_typed():
    rig = get_parameter_set("anyakwo2012_rig")
    assert rig.derived_from == "anyakwo2012_full"
    full2 = get_parameter_set("anyakwo2012_full").with_overrides(m=2000.0)
    rig2 = scale_ideal(full2, 5.0, name="x", title="x")
    assert rig2["m"] == pytest.approx(2000.0 / 125.0)
    assert rig["lam_e"] == get_parameter_set("anyakwo2012_full")["lam_e"]
    assert rig["N0"] == pytest.approx(50e3 / 5 ** 4)


def test_unknown_set_lists_valid_names():
    with pytest.raises(ParameterError) as e:
        get_parameter_set("cheng2013")
    assert str(e.value) == ("unknown parameter set 'cheng2013' (did you mean 'cheng2012'?); valid names: "
                            "cheng2012, anyakwo2012_full, anyakwo2012_rig, anyakwo2012_rig_physical, track_layout, earthquake, "
                            "track_irregularity, carbody_mpe2019, cooperrider, carbody_cooperrider")


def test_unknown_field_gives_nearest_names():
    with pytest.raises(ParameterError) as e:
        get_parameter_set("cheng2012").with_overrides(K_pxx=1.0)
    assert str(e.value) == "parameter set 'cheng2012' has no parameter 'K_pxx'; did you mean 'K_px', 'K_sx', 'K_pz'?"


@pytest.mark.parametrize("bad, msg", [
    (-3.0, "parameter set 'cheng2012': parameter 'm_w' = -3.0 kg is outside its valid range (0, 100000]; "
           "give a finite value within (0, 100000] (wheelset mass)"),
    (float("nan"), "parameter set 'cheng2012': parameter 'm_w' = nan is not finite; "
                   "give a finite value in kg within (0, 100000] (wheelset mass)"),
    (float("inf"), "parameter set 'cheng2012': parameter 'm_w' = inf is not finite; "
                   "give a finite value in kg within (0, 100000] (wheelset mass)"),
    ("heavy", "parameter set 'cheng2012': parameter 'm_w' = 'heavy' is not a number; "
              "give a number in kg within (0, 100000]"),
])
def test_bad_values_name_field_value_and_range(bad, msg):
    with pytest.raises(ParameterError) as e:
        get_parameter_set("cheng2012").with_overrides(m_w=bad)
    assert str(e.value) == msg


def test_override_keeps_the_original_untouched_and_records_the_source():
    ps = get_parameter_set("cheng2012")
    ps2 = ps.with_overrides(K_px=1.8e6)
    assert ps["K_px"] == 9e5 and ps2["K_px"] == 1.8e6
    assert re.match(r"override \(set value 1\.8e\+06 N/m", ps2.field("K_px").source)


def test_carbody_values_are_those_of_their_source_table():
    """carbody_mpe2019 against Math. Probl. Eng. 2019, Article ID 7163732, Table 2 (as printed, SI)."""
    table = {"m_c": 28000.0, "I_cx": 84560.0, "I_cz": 1102730.0, "h_c": 0.852, "l_c": 8.75}
    ps = get_parameter_set("carbody_mpe2019")
    for k, v in table.items():
        assert ps[k] == v and "7163732" in ps.field(k).source, k
    for k in ("I_cy", "h_floor", "l_floor"):            # what the paper's lateral model does not have
        assert ps.field(k).source.startswith("assumption:"), k
