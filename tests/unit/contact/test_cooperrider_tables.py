"""DYTSI's contact table beside railfmu's S1002/60E1 1:40 (docs/contact.md, 'External contact tables'): the
EN 15302 equivalent conicities and flank onsets, and the stated differences."""
import numpy as np
import pytest

from railfmu.analysis.cooperrider import conicity_comparison


@pytest.fixture(scope="module")
def rows():
    return conicity_comparison(gauges=(1.435, 1.440), amplitudes=(1e-3, 3e-3, 4e-3, 5e-3, 6e-3))


def test_dytsi_table_is_a_low_conicity_one_flanging_late(rows):
    dytsi = rows[0]
    assert dytsi.conicity == pytest.approx([0.0278, 0.0473, 0.0689, 0.0820, 0.0882], abs=5e-4)
    assert dytsi.flank_onset_m == pytest.approx(8.85e-3)
    # the conicity at 1 mm is the table's own slope at the centre: (r(1) - r(-1))/(2 x 1 mm) = 0.0275
    assert dytsi.conicity[0] == pytest.approx(0.0275, abs=1e-3)


def test_new_s1002_at_nominal_gauge_is_not_dytsis_table(rows):
    dytsi, nominal = rows[0], rows[1]
    assert nominal.gauge_m == 1.435
    assert nominal.conicity[1] > 3 * dytsi.conicity[1]                  # 0.18 against 0.047 at 3 mm
    assert nominal.flank_onset_m == pytest.approx(6.3e-3, abs=0.05e-3)  # 2.55 mm earlier on the flank


def test_at_1440_mm_gauge_railfmus_table_flanks_with_dytsis_but_does_not_match_it_point_by_point(rows):
    dytsi, wide = rows[0], rows[2]
    assert wide.flank_onset_m == pytest.approx(dytsi.flank_onset_m, abs=0.1e-3)
    assert np.max(np.abs(np.subtract(wide.conicity[2:], dytsi.conicity[2:]))) < 0.02      # 4-6 mm
    assert wide.conicity[1] - dytsi.conicity[1] > 0.015                                    # 3 mm: 0.067 vs 0.047


def test_point_by_point_at_1440_mm_except_between_2_and_4_mm():
    """docs/contact.md's table: railfmu's rigid search at 1440 mm gauge (1360 mm flange backs, r0 = 0.425 m)
    against DYTSI's table, the left wheel's radius rise and contact angle."""
    from railfmu.contact.contact_table import RigidWheelset
    from railfmu.contact.external_table import DYTSI_TABLE, read_contact_table
    t = read_contact_table(DYTSI_TABLE)
    w = RigidWheelset("1:40", 1.440, 0.425, du=1e-5)
    r0 = w.contact(0.0).r_L
    for y in (-6e-3, -3e-3, -1e-3, 1e-3, 5e-3, 6e-3, 7e-3, 8e-3, 9e-3):
        c = w.contact(y)
        assert c.r_L - r0 == pytest.approx(t.at("r", y) - t.at("r", 0.0), abs=0.12e-3 if y < 9e-3 else 1.1e-3), y
        assert c.delta_L == pytest.approx(t.at("delta", y), abs=0.02), y
    c = w.contact(3e-3)
    assert (c.r_L - r0) - (t.at("r", 3e-3) - t.at("r", 0.0)) > 0.25e-3          # 0.60 against 0.29 mm
