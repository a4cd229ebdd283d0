"""Saturation laws: limits, continuity, the Coulomb bound, and Polach's closed form."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from railfmu.contact.saturation import (SATURATION_LAWS, get_saturation_law, heuristic_alpha, polach,
                                        polach_ratio, saturate_heuristic, saturate_heuristic_pair,
                                        shen_hedrick_elkins)
from railfmu.errors import ModelError


def test_alpha_at_zero_is_one():
    assert heuristic_alpha(0.0) == 1.0
    assert polach_ratio(0.0) == 1.0


def test_alpha_beta_matches_closed_form_cubic():
    # Independent form: alpha*beta = 1 - (1 - beta/3)^3 below 3, = 1 above.
    for beta in [1e-6, 0.1, 0.5, 1.0, 2.0, 2.9, 3.0]:
        assert heuristic_alpha(beta) * beta == pytest.approx(1.0 - (1.0 - beta / 3.0) ** 3, rel=1e-12)
    for beta in [3.0001, 4.0, 10.0, 1e6]:
        assert heuristic_alpha(beta) * beta == pytest.approx(1.0, rel=1e-15)


def test_alpha_beta_c1_at_three():
    f = lambda b: heuristic_alpha(b) * b
    assert f(3.0) == pytest.approx(1.0, abs=1e-15)
    for h in [1e-2, 1e-3, 1e-4]:
        left_slope = (f(3.0) - f(3.0 - h)) / h
        right_slope = (f(3.0 + h) - f(3.0)) / h
        assert abs(left_slope) < 1.0 * h       # slope (1 - beta/3)^2 -> 0 quadratically
        assert abs(right_slope) < 1e-12
    # and the value is continuous
    assert f(3.0 - 1e-9) == pytest.approx(f(3.0 + 1e-9), abs=1e-12)


def test_heuristic_scales_all_three_by_alpha_and_keeps_direction():
    Fx, Fy, Mz, N, mu = 1.2e4, -2.5e4, 37.0, 4.0e4, 0.3
    sx, sy, sm, a = saturate_heuristic(Fx, Fy, Mz, N, mu)
    beta = math.hypot(Fx, Fy) / (mu * N)
    assert a == pytest.approx(1 - beta / 3 + beta ** 2 / 27)
    assert (sx / Fx, sy / Fy, sm / Mz) == pytest.approx((a, a, a))


def test_linear_limit_large_mu():
    Fx, Fy, Mz = 1e3, 2e3, 5.0
    sx, sy, sm, a = saturate_heuristic(Fx, Fy, Mz, 5e4, 1e9)
    assert a == pytest.approx(1.0, abs=1e-9)
    sx, sy, sm, a = polach(Fx, Fy, Mz, 5e4, 1e9)
    assert a == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("law", ["heuristic", "polach", "she"])
def test_lifted_wheel_carries_nothing(law):
    f = SATURATION_LAWS[law]
    assert f(1e4, 1e4, 10.0, 0.0, 0.3) == (0.0, 0.0, 0.0, 0.0)
    assert f(1e4, 1e4, 10.0, -5.0, 0.3) == (0.0, 0.0, 0.0, 0.0)


forces = st.floats(min_value=-1e8, max_value=1e8, allow_nan=False)
loads = st.floats(min_value=1e-3, max_value=1e7, allow_nan=False)
frictions = st.floats(min_value=1e-3, max_value=2.0, allow_nan=False)


@settings(max_examples=400, deadline=None)
@given(Fx=forces, Fy=forces, Mz=forces, N=loads, mu=frictions)
def test_saturated_force_never_exceeds_coulomb_limit(Fx, Fy, Mz, N, mu):
    for law in (saturate_heuristic, polach, shen_hedrick_elkins):
        sx, sy, _, a = law(Fx, Fy, Mz, N, mu)
        assert 0.0 < a <= 1.0
        assert math.hypot(sx, sy) <= mu * N * (1.0 + 1e-12)


@settings(max_examples=200, deadline=None)
@given(FxL=forces, FyL=forces, FxR=forces, FyR=forces, N=loads, mu=frictions)
def test_pair_equals_per_wheel_when_both_wheels_alike(FxL, FyL, FxR, FyR, N, mu):
    # Same beta on both wheels -> the wheelset average is the per-wheel factor.
    out = saturate_heuristic_pair(FxL, FyL, 1.0, N, FxL, FyL, 1.0, N, mu)
    ref = saturate_heuristic(FxL, FyL, 1.0, N, mu)
    assert out[0:3] == pytest.approx(ref[0:3], rel=1e-12, abs=1e-300)
    assert out[6] == out[7] == pytest.approx(ref[3], rel=1e-12)


def test_pair_average_can_exceed_coulomb_on_loaded_wheel():
    # Load transfer: the outer wheel is heavily loaded in creep, the inner almost free.
    mu = 0.2
    NL, NR = 2e4, 6e4
    FxL, FyL = 0.0, 5e4    # beta_L = 12.5
    FxR, FyR = 0.0, 1e2    # beta_R ~ 0.008
    sL = saturate_heuristic_pair(FxL, FyL, 0.0, NL, FxR, FyR, 0.0, NR, mu)
    assert abs(sL[1]) > mu * NL           # the paper's variant breaks the Coulomb bound ...
    assert abs(saturate_heuristic(FxL, FyL, 0.0, NL, mu)[1]) <= mu * NL   # ... per wheel does not


def test_pair_with_one_wheel_lifted():
    out = saturate_heuristic_pair(1e4, 1e4, 1.0, 0.0, 1e4, 2e4, 2.0, 3e4, 0.3)
    ref = saturate_heuristic(1e4, 2e4, 2.0, 3e4, 0.3)
    assert out[:3] == (0.0, 0.0, 0.0) and out[6] == 0.0
    assert out[3:6] == pytest.approx(ref[:3]) and out[7] == pytest.approx(ref[3])


def test_polach_matches_its_creepage_form():
    # Polach (1999): F = 2 Q mu/pi (eps/(1+eps^2) + atan eps), eps = G pi a b c11 s/(4 Q mu).
    G, a, b, c11, Q, mu = 8.2e10, 6e-3, 4e-3, 4.5, 5e4, 0.3
    for s in [1e-5, 1e-4, 1e-3, 5e-3, 2e-2]:
        eps = G * math.pi * a * b * c11 * s / (4 * Q * mu)
        F_ref = 2 * Q * mu / math.pi * (eps / (1 + eps ** 2) + math.atan(eps))
        F_lin = G * a * b * c11 * s
        Fx, _, _, _ = polach(-F_lin, 0.0, 0.0, Q, mu)
        assert -Fx == pytest.approx(F_ref, rel=1e-12)


def test_polach_tends_to_coulomb_limit():
    Fx, _, _, _ = polach(1e12, 0.0, 0.0, 1e4, 0.25)
    assert Fx == pytest.approx(0.25 * 1e4, rel=1e-6)
    # small-beta series branch joins the exact expression
    assert polach_ratio(1e-4 / (0.25 * math.pi) * 0.999) == pytest.approx(polach_ratio(1.0001e-4 / (0.25 * math.pi)), abs=1e-10)


def test_laws_share_one_interface():
    for name, law in SATURATION_LAWS.items():
        assert get_saturation_law(name) is law
        out = law(1e3, 2e3, 3.0, 1e4, 0.3, V=50.0, a=5e-3)   # context keywords are accepted
        assert len(out) == 4


def test_error_messages():
    with pytest.raises(ModelError, match=r"saturate_heuristic: Fx = nan N is not a finite number; "
                                         r"check the creepages \(V > 0\?\) and the creep coefficients"):
        saturate_heuristic(float("nan"), 0.0, 0.0, 1e4, 0.3)
    with pytest.raises(ModelError, match=r"saturate_heuristic: N = nan N is not a finite number"):
        saturate_heuristic(1.0, 0.0, 0.0, float("nan"), 0.3)
    with pytest.raises(ModelError, match=r"polach: mu = -0.1 is not a finite friction coefficient > 0"):
        polach(1.0, 0.0, 0.0, 1e4, -0.1)
    with pytest.raises(ModelError, match=r"heuristic_alpha: beta = -1.0 is negative or NaN; it must be >= 0"):
        heuristic_alpha(-1.0)
    with pytest.raises(ModelError, match=r"shen_hedrick_elkins: Fy = inf N is not a finite number"):
        shen_hedrick_elkins(0.0, float("inf"), 0.0, 1e4, 0.3)
    with pytest.raises(ModelError, match=r"get_saturation_law: name = 'polak' is not a saturation law; "
                                         r"choose one of 'heuristic', 'polach', 'she'"):
        get_saturation_law("polak")


def test_the_models_kernel_dispatch_runs_the_registered_laws():
    """saturate_wheelset, which the models' right-hand sides call with a law's code, gives what the
    registered checking law gives on each wheel (and the wheelset average what the pair law gives)."""
    from railfmu import jit
    from railfmu.contact.saturation import SATURATION_CODES, saturate_heuristic_pair, saturate_wheelset

    left, right = (3e3, -2e4, 40.0, 4e4), (-1e3, 9e3, -15.0, 0.0)   # the right wheel has lifted
    mu = 0.3
    for dispatch in (saturate_wheelset, jit.python(saturate_wheelset)):
        for name, law in SATURATION_LAWS.items():
            got = dispatch(SATURATION_CODES[name], *left, *right, mu)
            (lx, ly, lm, la), (rx, ry, rm, ra) = law(*left, mu), law(*right, mu)
            assert got == pytest.approx((lx, ly, lm, rx, ry, rm, la, ra), rel=1e-15, abs=0.0)
        got = dispatch(SATURATION_CODES["heuristic_wheelset"], *left, *right, mu)
        assert got == pytest.approx(saturate_heuristic_pair(*left, *right, mu), rel=1e-15, abs=0.0)


# ------------------------------------------------------------------ Shen-Hedrick-Elkins (as DYTSI applies it)
def _she_closed_form(F, N, mu):
    """Shen, Hedrick & Elkins (1983): F_sat = mu N (u - u^2/3 + u^3/27), u = F/(mu N), for u < 3; mu N above."""
    u = F / (mu * N)
    return mu * N * (u - u * u / 3.0 + u ** 3 / 27.0) if u < 3.0 else mu * N


def test_she_against_its_closed_form_in_the_direction_of_the_linear_force():
    N, mu = 6.66e4, 0.15          # DYTSI's Cooperrider: 66.6 kN centred (RSGEO.dat), mu = 0.15
    for Fx, Fy in [(1.0, -2.0), (1e3, 2e3), (-4e3, 3e3), (6e3, -8e3), (2e4, 1e4), (-3e4, -4e4), (1e6, 1.0)]:
        F = math.hypot(Fx, Fy)
        sx, sy, sm, a = shen_hedrick_elkins(Fx, Fy, 123.0, N, mu)
        assert math.hypot(sx, sy) == pytest.approx(_she_closed_form(F, N, mu), rel=1e-12)
        assert (sx * Fy - sy * Fx) == pytest.approx(0.0, abs=1e-9 * F * F)     # direction kept
        assert sx * Fx + sy * Fy > 0.0
        assert sm == 0.0                                                       # no spin moment, as DYTSI
        assert a == pytest.approx(_she_closed_form(F, N, mu) / F, rel=1e-12)


def test_she_limits_kalker_small_and_coulomb_large():
    N, mu = 5e4, 0.2
    # small creep: the linear Kalker force, to first order in beta (alpha = 1 - beta/3 + ...)
    for F in [1e-3, 1.0, 10.0]:
        sx, _, _, a = shen_hedrick_elkins(F, 0.0, 0.0, N, mu)
        beta = F / (mu * N)
        assert sx == pytest.approx(F, rel=beta)
        assert 1.0 - a == pytest.approx(beta / 3.0, rel=1e-3)
    # large creep: mu N, reached exactly at beta = 3 and kept beyond
    for F in [3 * mu * N, 3.0001 * mu * N, 10 * mu * N, 1e6 * mu * N]:
        sx, sy, _, _ = shen_hedrick_elkins(0.6 * F, 0.8 * F, 0.0, N, mu)
        assert math.hypot(sx, sy) == pytest.approx(mu * N, rel=1e-12)


def test_she_is_monotone_in_the_linear_force():
    N, mu = 5e4, 0.2
    mags = [math.hypot(*shen_hedrick_elkins(F, 0.0, 0.0, N, mu)[:2]) for F in
            [0.01 * k * mu * N for k in range(0, 500)]]
    assert all(b >= a * (1.0 - 1e-15) for a, b in zip(mags, mags[1:]))   # (mu N to the last bit above 3)
    assert all(b > a for a, b in zip(mags[:300], mags[1:300]))   # strictly below beta = 3


def test_she_forces_are_the_heuristic_cubic_and_only_the_spin_moment_differs():
    for Fx, Fy, Mz in [(1.2e4, -2.5e4, 37.0), (10.0, 5.0, -2.0), (-5e5, 1e5, 1e3)]:
        h = saturate_heuristic(Fx, Fy, Mz, 4e4, 0.3)
        s = shen_hedrick_elkins(Fx, Fy, Mz, 4e4, 0.3)
        assert (s[0], s[1], s[3]) == pytest.approx((h[0], h[1], h[3]), rel=1e-15)
        assert s[2] == 0.0 and h[2] != 0.0
