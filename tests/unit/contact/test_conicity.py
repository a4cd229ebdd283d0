"""Equivalent conicity: pure cone, analytic cubic and relay references, G2 behaviour."""
import math

import pytest

from railfmu.contact.conicity import equivalent_conicity_harmonic, equivalent_conicity_ls
from railfmu.contact.geometry import ConeKnifeEdge, PiecewiseProfile, TabulatedProfile, delta_r_function
from railfmu.errors import ModelError


@pytest.mark.parametrize("lam", [0.02, 0.05, 0.18, 0.4])
def test_pure_cone_returns_cone_angle(lam):
    f = delta_r_function(ConeKnifeEdge(0.5, lam, 0.75))
    for a in (1e-4, 3e-3, 8e-3):
        assert equivalent_conicity_ls(f, a) == pytest.approx(lam, rel=1e-12)
        assert equivalent_conicity_harmonic(f, a) == pytest.approx(lam, rel=1e-12)


def test_cubic_rolling_radius_difference():
    # Delta_r = 2 (lam y + c y^3): least squares -> lam + 3/5 c dy^2; harmonic -> lam + 3/4 c A^2.
    lam, c = 0.1, 2000.0
    f = lambda y: 2 * (lam * y + c * y ** 3)
    for a in (1e-3, 5e-3):
        assert equivalent_conicity_ls(f, a) == pytest.approx(lam + 0.6 * c * a * a, rel=1e-12)
        assert equivalent_conicity_harmonic(f, a) == pytest.approx(lam + 0.75 * c * a * a, rel=1e-12)


def test_relay_describing_function():
    # Delta_r = 2 D sign(y): harmonic -> 4 D/(pi A) (relay describing function); LS -> 3 D/(2 dy).
    D = 1e-3
    f = lambda y: 2 * D * (1.0 if y > 0 else -1.0 if y < 0 else 0.0)
    for a in (2e-3, 6e-3):
        assert equivalent_conicity_harmonic(f, a) == pytest.approx(4 * D / (math.pi * a), rel=1e-9)
        assert equivalent_conicity_ls(f, a) == pytest.approx(1.5 * D / a, rel=1e-9)


def test_g2_conicity_rises_past_flange_onset():
    g2 = PiecewiseProfile(0.5, 0.18, 0.7175, 5.5e-3, 7e-3, 1.2, 1.204)
    f = delta_r_function(g2)
    assert equivalent_conicity_harmonic(f, 5e-3) == pytest.approx(0.18, rel=1e-12)
    lams = [equivalent_conicity_harmonic(f, a) for a in (6e-3, 7e-3, 8e-3, 1e-2)]
    assert all(l1 > l0 for l0, l1 in zip([0.18] + lams, lams))
    # the tabulated form of G2 gives the same conicity
    ft = delta_r_function(TabulatedProfile.piecewise(g2))
    assert equivalent_conicity_harmonic(ft, 8e-3) == pytest.approx(lams[2], rel=1e-12)


def test_errors():
    f = delta_r_function(ConeKnifeEdge(0.5, 0.1, 0.75))
    with pytest.raises(ModelError, match=r"equivalent_conicity_ls: dy = 0.0 m is zero; it must be > 0"):
        equivalent_conicity_ls(f, 0.0)
    with pytest.raises(ModelError, match=r"equivalent_conicity_harmonic: amplitude = nan m is NaN"):
        equivalent_conicity_harmonic(f, float("nan"))
    with pytest.raises(ModelError, match=r"equivalent_conicity_ls: delta_r_func\(y\) = 'non-finite at y = "):
        equivalent_conicity_ls(lambda y: float("nan"), 1e-3)
