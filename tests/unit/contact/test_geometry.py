"""Contact geometry G0, G1, G2: closed forms, symmetry, continuity, flange angle."""
import math

import pytest

from railfmu.contact.geometry import ConeFlangeSpring, ConeKnifeEdge, PiecewiseProfile, delta_r_function
from railfmu.errors import ModelError
from railfmu.parameters import get_parameter_set

YS = [-0.012, -0.008, -0.0065, -0.004, -1e-4, 0.0, 2e-4, 0.003, 0.0055, 0.006, 0.0071, 0.01, 0.02]


def anyakwo_g2():
    ps = get_parameter_set("anyakwo2012_full")
    return PiecewiseProfile(ps["r0"], ps["lam_e"], ps["l0"], ps["d_f"], ps["d2"], ps["lam_r"], ps["delta_f"])


def geometries():
    return [ConeKnifeEdge(0.43, 0.05, 0.7175),
            ConeFlangeSpring(0.5, 0.18, 0.7175, 5.5e-3, 1.46e7, 1e-4),
            anyakwo_g2()]


def test_g0_closed_form():
    g = ConeKnifeEdge(0.43, 0.05, 0.7175)
    for y in YS:
        rL, rR, dL, dR = g.contact(y)
        assert rL - rR == pytest.approx(2 * 0.05 * y, abs=1e-15)       # Anyakwo eq. 7
        assert 0.5 * (rL + rR) == pytest.approx(0.43, abs=1e-15)
        assert dL == dR == 0.05
        assert g.roll(y) == pytest.approx(0.05 * y / 0.7175, rel=1e-12, abs=1e-18)
        assert g.flange_force(y) == 0.0


@pytest.mark.parametrize("g", geometries(), ids=["G0", "G1", "G2"])
def test_mirror_symmetry(g):
    # Shifting the wheelset by -y swaps the roles of the two wheels.
    for y in YS:
        rL, rR, dL, dR = g.contact(y)
        mL, mR, mdL, mdR = g.contact(-y)
        assert (rL, rR, dL, dR) == pytest.approx((mR, mL, mdR, mdL), abs=1e-15)
        assert g.roll(y) == pytest.approx(-g.roll(-y), abs=1e-15)
        assert g.roll(y) == pytest.approx((rL - rR) / (2 * g.a_half), abs=1e-15)
        assert g.flange_force(y) == pytest.approx(-g.flange_force(-y), abs=1e-9)


def test_g1_exact_flange_spring():
    g = ConeFlangeSpring(0.5, 0.18, 0.7175, 5.5e-3, 1.46e7, eps=0.0)
    assert g.flange_force(0.0) == 0.0
    assert g.flange_force(5.5e-3) == 0.0
    assert g.flange_force(-5.4e-3) == 0.0
    assert g.flange_force(6.5e-3) == pytest.approx(-1.46e7 * 1e-3)
    assert g.flange_force(-7.5e-3) == pytest.approx(1.46e7 * 2e-3)
    assert g.contact(0.004) == ConeKnifeEdge(0.5, 0.18, 0.7175).contact(0.004)
    assert g.in_flange_contact(6e-3) and not g.in_flange_contact(5e-3)


def test_g1_smoothed_converges_and_is_smooth():
    k, d, eps = 1.46e7, 5.5e-3, 1e-4
    exact = ConeFlangeSpring(0.5, 0.18, 0.7175, d, k, 0.0)
    smooth = ConeFlangeSpring(0.5, 0.18, 0.7175, d, k, eps)
    ys = [i * 1e-5 for i in range(-1500, 1501)]
    for y in ys:
        assert abs(smooth.flange_force(y) - exact.flange_force(y)) <= k * eps / 2 * (1 + 1e-9)
    assert smooth.flange_force(0.0) == 0.0
    # far from the kink the two agree to O(eps^2)
    assert smooth.flange_force(0.012) == pytest.approx(exact.flange_force(0.012), rel=1e-3)
    # C1: the numerical slope is continuous everywhere, in particular across y = 0 and y = d_f
    h = 1e-7
    slopes = [(smooth.flange_force(y + h) - smooth.flange_force(y - h)) / (2 * h) for y in ys]
    jumps = max(abs(s1 - s0) for s0, s1 in zip(slopes, slopes[1:]))
    assert jumps < 0.05 * k
    # smaller eps -> closer
    tighter = ConeFlangeSpring(0.5, 0.18, 0.7175, d, k, 1e-5)
    assert abs(tighter.flange_force(d) - exact.flange_force(d)) < abs(smooth.flange_force(d) - exact.flange_force(d))


def test_g2_piecewise_values():
    g = PiecewiseProfile(0.5, 0.18, 0.7175, 5.5e-3, 7e-3, 1.2, 1.204)
    # tread
    rL, rR, dL, dR = g.contact(0.004)
    assert (rL, rR, dL, dR) == pytest.approx((0.5 + 0.18 * 0.004, 0.5 - 0.18 * 0.004, 0.18, 0.18))
    # flange root on the left wheel, tread (field side) on the right
    rL, rR, dL, dR = g.contact(0.006)
    assert rL == pytest.approx(0.5 + 0.18 * 0.006 + 1.2 * 0.0005)
    assert dL == pytest.approx(math.atan(1.38))
    assert (rR, dR) == pytest.approx((0.5 - 0.18 * 0.006, 0.18))
    # flange
    rL, _, dL, _ = g.contact(0.009)
    assert rL == pytest.approx(0.5 + 0.18 * 0.007 + 1.2 * 0.0015 + math.tan(1.204) * 0.002)
    assert dL == 1.204


def test_g2_radius_continuous_angle_jumps_at_7mm():
    g = anyakwo_g2()
    for u in (5.5e-3, 7e-3):
        below = g.contact(u - 1e-12)[0]
        above = g.contact(u + 1e-12)[0]
        assert above == pytest.approx(below, abs=1e-11)
    assert g.contact(7e-3 - 1e-9)[2] == pytest.approx(math.atan(g.lam_e + g.lam_r))
    assert g.contact(7e-3 + 1e-9)[2] == pytest.approx(1.204)


def test_g2_flange_contact_angle_is_1_204_rad():
    g = anyakwo_g2()
    _, _, dL, _ = g.contact(0.010)
    _, _, _, dR = g.contact(-0.010)
    assert dL == dR == pytest.approx(1.204, abs=1e-12)
    assert math.degrees(dL) == pytest.approx(69.0, abs=0.02)
    assert math.tan(dL) == pytest.approx(2.61, abs=0.01)


def test_delta_r_function():
    f = delta_r_function(ConeKnifeEdge(0.5, 0.1, 0.75))
    assert f(0.003) == pytest.approx(2 * 0.1 * 0.003)


def test_errors():
    with pytest.raises(ModelError, match=r"ConeKnifeEdge: r0 = -0.43 m is negative; it must be > 0; "
                                         r"pass a positive value in m"):
        ConeKnifeEdge(-0.43, 0.05, 0.7175)
    with pytest.raises(ModelError, match=r"ConeKnifeEdge: lam = nan rad is not a finite number"):
        ConeKnifeEdge(0.43, float("nan"), 0.7175)
    with pytest.raises(ModelError, match=r"ConeKnifeEdge.contact: y = nan m is not a finite number; "
                                         r"pass the wheelset's lateral shift in m"):
        ConeKnifeEdge(0.43, 0.05, 0.7175).contact(float("nan"))
    with pytest.raises(ModelError, match=r"ConeFlangeSpring: k_f = -1.0 N/m is negative; it must be >= 0"):
        ConeFlangeSpring(0.5, 0.18, 0.7175, 5.5e-3, -1.0)
    with pytest.raises(ModelError, match=r"PiecewiseProfile: delta_f = 2.3 rad is >= pi/2"):
        PiecewiseProfile(0.5, 0.18, 0.7175, 5.5e-3, 7e-3, 1.2, 2.3)
    with pytest.raises(ModelError, match=r"PiecewiseProfile: d2 = 0.005 m is not larger than d1 = 0.0055 m"):
        PiecewiseProfile(0.5, 0.18, 0.7175, 5.5e-3, 5e-3, 1.2, 1.204)
    with pytest.raises(ModelError, match=r"PiecewiseProfile.contact: y = inf m is not a finite number"):
        anyakwo_g2().contact(math.inf)


# ---------------------------------------------------------------- tabulated profiles
from railfmu.contact.geometry import TabulatedProfile  # noqa: E402


def test_g0_is_a_special_case_of_tabulated():
    g0 = ConeKnifeEdge(0.43, 0.05, 0.7175)
    tab = TabulatedProfile.cone_knife_edge(0.43, 0.05, 0.7175)
    for y in YS:
        rL, rR, dL, dR = tab.contact(y)
        gL, gR, gdL, gdR = g0.contact(y)
        assert (rL, rR) == pytest.approx((gL, gR), abs=1e-15)
        assert tab.roll(y) == pytest.approx(g0.roll(y), abs=1e-15)
        # the table gives the exact angle atan(lam); G0 uses its first-order value lam
        assert dL == dR == pytest.approx(math.atan(0.05), abs=1e-15)
        assert abs(dL - gdL) <= 0.05 ** 3 / 3 * 1.001


def test_g2_is_a_special_case_of_tabulated():
    g2 = anyakwo_g2()
    tab = TabulatedProfile.piecewise(g2)
    for y in YS + [5.5e-3, 7e-3, -7e-3]:
        rL, rR, dL, dR = tab.contact(y)
        gL, gR, gdL, gdR = g2.contact(y)
        assert (rL, rR) == pytest.approx((gL, gR), abs=1e-15)
        assert tab.roll(y) == pytest.approx(g2.roll(y), abs=1e-15)
        for d_tab, d_g2 in ((dL, gdL), (dR, gdR)):
            if d_g2 == g2.lam_e:     # tread: exact atan(lam_e) against G2's first-order lam_e
                assert d_tab == pytest.approx(math.atan(g2.lam_e), abs=1e-15)
            else:                    # flange root and flange: identical
                assert d_tab == pytest.approx(d_g2, abs=1e-12)


def _circle_rail(R, half_width=0.03, step=5e-5):
    n = int(round(half_width / step))
    return [(i * step, math.sqrt(R * R - (i * step) ** 2) - R) for i in range(-n, n + 1)]


def test_cone_on_crowned_rail():
    # A cone on a round rail head: contact where the rail slope equals the cone's,
    # v* = R lam/sqrt(1 + lam^2), fixed; so Delta_r = 2 lam y and roll = lam y/a exactly.
    lam, R = 0.1, 0.3
    tab = TabulatedProfile([(-0.06, -lam * 0.06), (0.06, lam * 0.06)], _circle_rail(R), 0.75, 0.5)
    for y in (-0.008, -0.002, 0.001, 0.004, 0.009):
        rL, rR, dL, dR = tab.contact(y)
        assert rL - rR == pytest.approx(2 * lam * y, rel=1e-9)
        assert tab.roll(y) == pytest.approx(lam * y / 0.75, rel=1e-9)
        assert dL == pytest.approx(math.atan(lam), abs=1e-12)
        assert tab.rail_contact_position(y) == pytest.approx(R * lam / math.sqrt(1 + lam ** 2), abs=5e-5)


def test_hollow_wheel_on_crowned_rail_classical_conicity():
    # Parabolic profiles: wheel dr = lam u + u^2/(2 Rw) (hollow), rail z = -v^2/(2 Rr), Rw > Rr.
    # Contact: lam + u/Rw = v/Rr; Delta_r = 2 * lam0 * Rw/(Rw - Rr) * y exactly, lam0 = lam Rw/(Rw - Rr)
    # the contact slope at y = 0 (the classical formula for circular profiles, roll neglected).
    lam, Rw, Rr = 0.01, 0.5, 0.3      # contact 7.5 mm gauge-side of the crown at y = 0
    us = [i * 1e-4 for i in range(-600, 601)]
    wheel = [(u, lam * u + u * u / (2 * Rw)) for u in us]
    rail = [(i * 5e-5, -(i * 5e-5) ** 2 / (2 * Rr)) for i in range(-800, 801)]
    tab = TabulatedProfile(wheel, rail, 0.75, 0.45, y_max=0.01)
    lam0 = lam * Rw / (Rw - Rr)
    expected = lam0 * Rw / (Rw - Rr)
    for y in (0.0005, 0.002, 0.006):
        rL, rR, _, _ = tab.contact(y)
        assert (rL - rR) / (2 * y) == pytest.approx(expected, rel=5e-3)
    assert tab.contact(0.0)[2] == pytest.approx(math.atan(lam0), abs=2e-4)


def test_tabulated_flange_contact_jump():
    # Cone tread (lam) with a straight flange (angle delta_f) from u_f on, on a round rail head of radius Rr.
    # Tread contact: v_t = Rr sin(atan lam); flange contact: v_f = Rr sin(delta_f). The contact jumps to the
    # flange where the two candidate heights F = dr(v + d) + z(v) are equal: a closed-form shift d_jump.
    lam, u_f, delta_f, Rr = 0.05, 0.0194, math.radians(70.0), 0.02
    tf = math.tan(delta_f)
    wheel = [(-0.03, -lam * 0.03), (u_f, lam * u_f), (0.04, lam * u_f + tf * (0.04 - u_f))]
    rail = [(v, math.sqrt(Rr * Rr - v * v) - Rr) for v in [i * 2e-5 for i in range(-995, 996)]]
    tab = TabulatedProfile(wheel, rail, 0.75, 0.45, y_max=0.01, dy=2e-5)
    v_t, v_f = Rr * math.sin(math.atan(lam)), Rr * math.sin(delta_f)
    z = lambda v: math.sqrt(Rr * Rr - v * v) - Rr
    # F_tread(d) = lam (v_t + d) + z(v_t);  F_flange(d) = lam u_f + tf (v_f + d - u_f) + z(v_f)
    d_jump = (lam * v_t + z(v_t) - lam * u_f - tf * (v_f - u_f) - z(v_f)) / (tf - lam)
    assert 0.0 < d_jump < 0.01
    below = tab.contact(d_jump - 1e-4)
    above = tab.contact(d_jump + 1e-4)
    assert below[2] == pytest.approx(math.atan(lam), abs=1e-9)
    assert above[2] == pytest.approx(delta_f, abs=1e-9)
    assert tab.rail_contact_position(d_jump - 1e-4) == pytest.approx(v_t, abs=3e-5)
    assert tab.rail_contact_position(d_jump + 1e-4) == pytest.approx(v_f, abs=3e-5)
    # rolling radius jumps by the wheel-profile difference between the two contact points
    r_jump = above[0] - below[0]
    expected = (lam * u_f + tf * (v_f + d_jump + 1e-4 - u_f)) - lam * (v_t + d_jump - 1e-4)
    assert r_jump == pytest.approx(expected, rel=2e-3)


def test_tabulated_errors():
    with pytest.raises(ModelError, match=r"TabulatedProfile: wheel_pts = \(0.0, 0.0\) m lateral coordinates are not strictly increasing"):
        TabulatedProfile([(0.0, 0.0), (0.0, 1e-3)], [(0.0, 0.0)], 0.75, 0.5)
    with pytest.raises(ModelError, match=r"TabulatedProfile: wheel_pts = \(nan, 0.0\) m contains a non-finite point"):
        TabulatedProfile([(float("nan"), 0.0), (0.01, 1e-3)], [(0.0, 0.0)], 0.75, 0.5)
    with pytest.raises(ModelError, match=r"TabulatedProfile: r0 = -0.5 m is negative"):
        TabulatedProfile([(-0.01, 0.0), (0.01, 1e-3)], [(0.0, 0.0)], 0.75, -0.5)
    with pytest.raises(ModelError, match=r"TabulatedProfile: wheel_pts = 'max \|r - r0\|' m reaches r0"):
        TabulatedProfile([(-0.01, 0.5), (0.01, 0.5)], [(0.0, 0.0)], 0.75, 0.5)
    tab = TabulatedProfile.cone_knife_edge(0.5, 0.1, 0.75, u_max=0.01)
    with pytest.raises(ModelError, match=r"TabulatedProfile.contact: u = 0.02 m falls outside the wheel table"):
        tab.contact(0.02)
