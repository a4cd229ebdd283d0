"""Hertz ellipse: closed forms, Johnson's integral conditions, the m-n table, the worked examples."""
import math

import pytest
from scipy.special import ellipe, ellipk

from railfmu.contact.hertz import E_STEEL, NU_STEEL, axis_ratio, hertz_ellipse, hertz_mn, shear_modulus
from railfmu.contact.kalker import creep_coefficients
from railfmu.errors import ModelError
from railfmu.parameters import get_parameter_set

# model_spec.md 0.3 table (Garg & Dukkipati), theta in degrees -> (m, n)
MN_TABLE = {10: (6.604, 0.311), 20: (3.813, 0.412), 30: (2.731, 0.493), 40: (2.136, 0.567),
            50: (1.754, 0.641), 60: (1.486, 0.717), 70: (1.284, 0.802), 80: (1.128, 0.893),
            85: (1.061, 0.944), 90: (1.0, 1.0)}


def sphere_on_plane_radius(N, R, E=E_STEEL, nu=NU_STEEL):
    # Johnson (1985) eq. 4.22: a = (3 N R / (4 E*))^(1/3), 1/E* = 2 (1 - nu^2)/E for identical bodies
    Estar = E / (2 * (1 - nu ** 2))
    return (3 * N * R / (4 * Estar)) ** (1 / 3)


@pytest.mark.parametrize("N,R", [(1e3, 0.01), (5e4, 0.5), (1e5, 0.3)])
def test_sphere_on_plane(N, R):
    a, b = hertz_ellipse(N, R, R_wheel_transverse=R)          # a sphere of radius R on a flat rail
    ref = sphere_on_plane_radius(N, R)
    assert a == pytest.approx(ref, rel=1e-12)
    assert b == pytest.approx(ref, rel=1e-12)
    # crossed equal cylinders are the same contact (Johnson 4.2)
    a2, b2 = hertz_ellipse(N, R, R_rail_crown=R)
    assert (a2, b2) == pytest.approx((ref, ref), rel=1e-12)


@pytest.mark.parametrize("theta_deg", sorted(MN_TABLE))
def test_mn_table(theta_deg):
    m, n = hertz_mn(math.radians(theta_deg))
    mt, nt = MN_TABLE[theta_deg]
    assert m == pytest.approx(mt, rel=3e-3)      # the table's own accuracy (model_spec.md 0.3)
    assert n == pytest.approx(nt, rel=3e-3)


@pytest.mark.parametrize("kw", [dict(r_wheel=0.5, R_rail_crown=0.3),
                                dict(r_wheel=0.43, R_rail_crown=0.08, R_wheel_transverse=-0.2),
                                dict(r_wheel=0.1, R_rail_crown=0.06, R_roller=0.18),
                                dict(r_wheel=0.05, R_rail_crown=1.0)])
def test_satisfies_johnson_integral_conditions(kw):
    # Johnson (1985) eq. 4.39: with a >= b along the axes of curvature sums A' <= B',
    # A' = (p0/E*) (b/(e^2 a^2)) (K - E),  B' = (p0/E*) (b/(e^2 a^2)) ((a/b)^2 E - K),  p0 = 3N/(2 pi a b).
    N = 3e4
    ra, rb = hertz_ellipse(N, **kw)
    A = 0.5 * (1 / kw["r_wheel"] + 1 / kw.get("R_roller", math.inf))
    B = 0.5 * (1 / kw.get("R_rail_crown", math.inf) + 1 / kw.get("R_wheel_transverse", math.inf))
    (al, bl), (Al, Bl) = ((ra, rb), (A, B)) if ra >= rb else ((rb, ra), (B, A))
    e2 = 1 - (bl / al) ** 2
    Estar = E_STEEL / (2 * (1 - NU_STEEL ** 2))
    p0 = 3 * N / (2 * math.pi * al * bl)
    K, E = ellipk(e2), ellipe(e2)
    fac = p0 / Estar * bl / (e2 * al ** 2)
    assert fac * (K - E) == pytest.approx(Al, rel=1e-9)
    assert fac * ((al / bl) ** 2 * E - K) == pytest.approx(Bl, rel=1e-9)


def test_scaling_and_orientation():
    a1, b1 = hertz_ellipse(1e4, 0.5, R_rail_crown=0.3)
    a8, b8 = hertz_ellipse(8e4, 0.5, R_rail_crown=0.3)
    assert (a8 / a1, b8 / b1) == pytest.approx((2.0, 2.0), rel=1e-12)        # N^(1/3)
    assert a1 > b1                                                            # A < B: long in rolling
    # swap the curvature sums -> swap the axes
    aa, bb = hertz_ellipse(1e4, 0.3, R_rail_crown=0.5)
    assert (aa, bb) == pytest.approx((b1, a1), rel=1e-12)
    assert axis_ratio(1.0) == 1.0


def test_worked_example_full_scale():
    # model_spec.md 0.3: N = 50 kN, r = 0.5 m, crown 0.3 m -> a = 5.95 mm, b = 4.24 mm.
    a, b = hertz_ellipse(5e4, 0.5, R_rail_crown=0.3)
    # The spec's figures were computed with the m-n table, whose stated accuracy is 0.3 %;
    # the exact solution gives a = 5.944 mm, b = 4.230 mm.
    assert a == pytest.approx(5.95e-3, rel=3e-3)
    assert b == pytest.approx(4.24e-3, rel=3e-3)
    f = creep_coefficients(shear_modulus(), a, b)
    assert f.f33 == pytest.approx(9.33e6, rel=3e-3)
    assert f.f11 == pytest.approx(8.63e6, rel=3e-3)
    assert f.f12 == pytest.approx(1.99e4, rel=3e-3)
    assert f.f22 == pytest.approx(50.8, rel=7e-3)    # ~ (ab)^2: twice the relative error of a*b


def test_anyakwo_full_parameter_set_f_values():
    ps = get_parameter_set("anyakwo2012_full")
    a, b = hertz_ellipse(ps["N0"], ps["r0"], R_rail_crown=ps["R_crown"])
    f = creep_coefficients(ps["G_mod"], a, b)
    # within the printed rounding (half a unit of the last printed digit):
    assert abs(f.f11 - ps["f11"]) <= 0.005e6
    assert abs(f.f12 - ps["f12"]) <= 0.005e4
    # outside it, by the 0.2 % difference between the m-n table and the exact ellipse:
    # f33 9.319e6 (printed 9.33e6, -0.12 %), f22 50.50 (printed 50.8, -0.6 %)
    assert f.f33 == pytest.approx(ps["f33"], rel=2e-3)
    assert f.f22 == pytest.approx(ps["f22"], rel=7e-3)


def test_physical_rig_example():
    # model_spec.md 2.4 (ii): N0 = 400 N, r0 = 0.1 m, crown 0.06 m, roller 0.18 m
    a, b = hertz_ellipse(400.0, 0.1, R_rail_crown=0.06, R_roller=0.18)
    assert a == pytest.approx(0.56e-3, rel=5e-3)
    assert b == pytest.approx(0.535e-3, rel=5e-3)
    assert creep_coefficients(shear_modulus(), a, b).f33 == pytest.approx(1.02e5, rel=5e-3)


def test_errors():
    with pytest.raises(ModelError, match=r"hertz_ellipse: N = -1.0 N is negative; it must be > 0; pass a positive value in N"):
        hertz_ellipse(-1.0, 0.5)
    with pytest.raises(ModelError, match=r"hertz_ellipse: N = nan N is NaN"):
        hertz_ellipse(float("nan"), 0.5)
    with pytest.raises(ModelError, match=r"hertz_ellipse: r_wheel = -0.5 m is negative"):
        hertz_ellipse(1e4, -0.5)
    with pytest.raises(ModelError, match=r"hertz_ellipse: R_rail_crown = 0.0 m is zero; it must be > 0; "
                                         r"pass a positive value in m \(inf for a flat surface\)"):
        hertz_ellipse(1e4, 0.5, R_rail_crown=0.0)
    with pytest.raises(ModelError, match=r"hertz_ellipse: R_wheel_transverse = -0.2 m makes the lateral curvature "
                                         r"sum B = .* 1/m non-positive \(conformal contact\)"):
        hertz_ellipse(1e4, 0.5, R_rail_crown=0.3, R_wheel_transverse=-0.2)
    with pytest.raises(ModelError, match=r"hertz_mn: theta_rad = 2.0 rad is outside \(0, pi/2\]"):
        hertz_mn(2.0)
