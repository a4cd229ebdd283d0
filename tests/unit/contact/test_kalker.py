"""Kalker coefficients: table points, limits, interpolation, creep coefficients, linear forces, inversion."""
import math

import pytest

from railfmu.contact.kalker import (A_OVER_B_NODES, creep_coefficients, invert_creep_coefficients,
                                    kalker_c11_c22_c23, kalker_coefficients, linear_creep)
from railfmu.errors import ModelError
from railfmu.parameters import get_parameter_set

# model_spec.md 0.3, nu = 0.25 (Kalker 1967 via Garg & Dukkipati / Iwnicki), typed independently of the module.
SPEC_AB = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
SPEC_AB_ROWS = {
    "C11": [3.31, 3.37, 3.44, 3.53, 3.62, 3.72, 3.81, 3.91, 4.01, 4.12],
    "C22": [2.52, 2.63, 2.75, 2.88, 3.01, 3.14, 3.28, 3.41, 3.54, 3.67],
    "C23": [0.473, 0.603, 0.715, 0.823, 0.929, 1.03, 1.14, 1.25, 1.36, 1.47],
    "C33": [8.28, 4.27, 2.96, 2.32, 1.93, 1.68, 1.50, 1.37, 1.27, 1.19],
}
SPEC_BA = [0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1]
SPEC_BA_ROWS = {
    "C11": [4.22, 4.36, 4.54, 4.78, 5.10, 5.57, 6.34, 7.78, 11.7],
    "C22": [3.81, 3.99, 4.21, 4.50, 4.90, 5.48, 6.40, 8.14, 12.8],
    "C23": [1.59, 1.75, 1.95, 2.23, 2.62, 3.24, 4.32, 6.63, 14.6],
    "C33": [1.11, 1.04, 0.965, 0.892, 0.819, 0.747, 0.674, 0.601, 0.526],
}
# Kalker (1990) Table E3, nu = 0 and 0.5, a few spot values (as printed in the source cited by the module).
SPOT = {  # (a/b, nu): (C11, C22, C23)
    (0.1, 0.0): (2.51, 2.51, 0.334), (1.0, 0.0): (3.40, 3.40, 1.33), (10.0, 0.0): (10.7, 10.7, 12.2),
    (0.1, 0.5): (4.85, 2.53, 0.731), (1.0, 0.5): (5.20, 3.98, 1.63), (10.0, 0.5): (12.9, 16.0, 18.0),
    (0.5, 0.5): (4.83, 3.14, 1.07), (2.0, 0.0): (4.37, 4.37, 2.35),
}


@pytest.mark.parametrize("name", ["C11", "C22", "C23", "C33"])
def test_spec_table_reproduced_nu_025(name):
    for g, v in zip(SPEC_AB, SPEC_AB_ROWS[name]):
        assert getattr(kalker_coefficients(g, 0.25), name) == pytest.approx(v, rel=1e-12)
    for g, v in zip(SPEC_BA, SPEC_BA_ROWS[name]):
        assert getattr(kalker_coefficients(1.0 / g, 0.25), name) == pytest.approx(v, rel=1e-12)


def test_table_points_nu_0_and_05():
    for (ab, nu), ref in SPOT.items():
        assert kalker_c11_c22_c23(ab, nu) == pytest.approx(ref, rel=1e-12)


def test_zero_poisson_longitudinal_equals_lateral():
    # At nu = 0 the rolling and lateral directions are elastically indistinguishable: C11 = C22.
    for ab in A_OVER_B_NODES + (0.33, 1.7, 6.0):
        c11, c22, _ = kalker_c11_c22_c23(ab, 0.0)
        assert c11 == c22


@pytest.mark.parametrize("nu", [0.0, 0.25, 0.5])
def test_narrow_ellipse_limit(nu):
    # a/b -> 0 (Kalker 1967; Johnson, Contact Mechanics 8.3): C11 -> pi^2/(4(1-nu)), C22 -> pi^2/4.
    c11, c22, _ = kalker_c11_c22_c23(0.1, nu)
    assert c11 == pytest.approx(math.pi ** 2 / (4 * (1 - nu)), rel=0.03)
    assert c22 == pytest.approx(math.pi ** 2 / 4, rel=0.03)


def test_interpolation_in_a_over_b_is_continuous_and_between_nodes():
    nodes = A_OVER_B_NODES
    for lo, hi in zip(nodes, nodes[1:]):
        clo, chi = kalker_coefficients(lo), kalker_coefficients(hi)
        mid = kalker_coefficients(0.5 * (lo + hi))
        for k in range(4):
            assert min(clo[k], chi[k]) - 1e-12 <= mid[k] <= max(clo[k], chi[k]) + 1e-12
        # no jumps at the nodes
        left = kalker_coefficients(hi * (1 - 1e-10))
        right = kalker_coefficients(min(hi * (1 + 1e-10), 10.0))
        assert left == pytest.approx(right, rel=1e-7)
    # the two branches meet at a/b = 1 (b/a-branch interpolated linearly in b/a)
    assert kalker_coefficients(1.05) == pytest.approx(
        [v + (w - v) * (1 - 1 / 1.05) / 0.1 for v, w in zip(kalker_coefficients(1.0), kalker_coefficients(1 / 0.9))])


def test_interpolation_in_nu_is_smooth_and_exact_at_nodes():
    for ab in (0.3, 1.0, 3.0):
        exact = [kalker_c11_c22_c23(ab, nu) for nu in (0.0, 0.25, 0.5)]
        nus = [i * 0.01 for i in range(51)]
        vals = [kalker_c11_c22_c23(ab, nu) for nu in nus]
        assert vals[0] == exact[0] and vals[25] == pytest.approx(exact[1], rel=1e-14) and vals[50] == exact[2]
        # a quadratic: second differences constant, first differences without jumps
        for k in range(3):
            d2 = [vals[i + 1][k] - 2 * vals[i][k] + vals[i - 1][k] for i in range(1, 50)]
            assert max(d2) - min(d2) < 1e-12
        # C11 grows with nu (stiffer in the rolling direction) and so does C23
        assert all(v1[0] >= v0[0] - 1e-12 and v1[2] >= v0[2] - 1e-12 for v0, v1 in zip(vals, vals[1:]))


def test_creep_coefficient_formulas():
    G, a, b = 8.0e10, 6e-3, 4e-3
    c = kalker_coefficients(a / b)
    f = creep_coefficients(G, a, b)
    assert f.f33 == pytest.approx(G * a * b * c.C11)
    assert f.f11 == pytest.approx(G * a * b * c.C22)
    assert f.f12 == pytest.approx(G * (a * b) ** 1.5 * c.C23)
    assert f.f22 == pytest.approx(G * (a * b) ** 2 * c.C33)


def test_linear_creep_signs_and_values():
    Fx, Fy, Mz = linear_creep(1e-3, 2e-3, 0.05, 9.33e6, 8.63e6, 1.99e4, 50.8)
    assert Fx == pytest.approx(-9.33e3)
    assert Fy == pytest.approx(-8.63e6 * 2e-3 - 1.99e4 * 0.05)
    assert Mz == pytest.approx(1.99e4 * 2e-3 - 50.8 * 0.05)
    assert linear_creep(0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0) == (0.0, 0.0, 0.0)
    # odd in the creepages
    assert linear_creep(-1e-3, -2e-3, -0.05, 9.33e6, 8.63e6, 1.99e4, 50.8) == pytest.approx((-Fx, -Fy, -Mz))


def test_cheng_table_inverts_to_one_ellipse():
    ps = get_parameter_set("cheng2012")
    e = invert_creep_coefficients(ps["f33"], ps["f11"], ps["f12"], ps["f22"])
    assert e.a_over_b == pytest.approx(0.72, abs=0.005)
    assert e.Gab == pytest.approx(6.69e5, rel=0.002)
    assert e.sqrt_ab == pytest.approx(4.0e-3, rel=0.01)
    assert e.f22_predicted == pytest.approx(ps["f22"], rel=0.01)       # f22 consistent within 1 %
    assert e.G == pytest.approx(42e9, rel=0.02)                         # about half of steel
    # round trip: the ellipse reproduces all four coefficients
    f = creep_coefficients(e.G, e.a, e.b)
    assert (f.f33, f.f11, f.f12) == pytest.approx((ps["f33"], ps["f11"], ps["f12"]), rel=1e-9)


def test_errors():
    with pytest.raises(ModelError, match=r"kalker_coefficients: a_over_b = 12.0 is outside Kalker's table "
                                         r"0.1 <= a/b <= 10; check the Hertz ellipse"):
        kalker_coefficients(12.0)
    with pytest.raises(ModelError, match=r"kalker_coefficients: a_over_b = nan is NaN"):
        kalker_coefficients(float("nan"))
    with pytest.raises(ModelError, match=r"kalker_coefficients: nu = 0.5 has no sourced table of the spin "
                                         r"coefficient C33"):
        kalker_coefficients(1.0, 0.5)
    with pytest.raises(ModelError, match=r"kalker_c11_c22_c23: nu = 0.6 is outside Kalker's tabulated range"):
        kalker_c11_c22_c23(1.0, 0.6)
    with pytest.raises(ModelError, match=r"creep_coefficients: a = -0.006 m is negative; it must be > 0"):
        creep_coefficients(8e10, -6e-3, 4e-3)
    with pytest.raises(ModelError, match=r"linear_creep: xi_y = nan is not a finite number; check the speed V > 0"):
        linear_creep(0.0, float("nan"), 0.0, 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ModelError, match=r"linear_creep: f11 = -1.0 N is negative; it must be >= 0"):
        linear_creep(0.0, 0.0, 0.0, 1.0, -1.0, 1.0, 1.0)
