"""The flexible track (option ``track = "flexible"``): moving track masses under the wheels of Bogie12 and the
Vehicle, their parameters (railfmu.parameters.track_zhai2004), Newton's third law across the contact, static
deflections F/k, and the rigid track left as it was."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import solve_banded

from railfmu.analysis.stability import equilibrium
from railfmu.errors import ParameterError
from railfmu import jit
from railfmu.models.bogie12 import NX, TRACK_FIELDS, Bogie12
from railfmu.models.vehicle import NU_B, NX_C, Vehicle, _bogie_inputs
from railfmu.parameters import ParameterSet, get_parameter_set
from railfmu.parameters import track_zhai2004 as tz
from railfmu.units import G_ACC, kmh

WHEELS = ("L1", "R1", "L2", "R2")


# ------------------------------------------------------------------ the parameters
def _winkler_fd(EI: float, kappa: float, F: float, L: float = 40.0, n: int = 8001):
    """Deflection of an infinite rail on a Winkler foundation under a point load at x = 0, by finite
    differences on [-L/2, L/2] with w = w'' = 0 at the ends (an independent solution of EI w'''' + kappa w
    = F delta)."""
    x = np.linspace(-L / 2, L / 2, n)
    h = x[1] - x[0]
    m = n - 2                                   # interior nodes; w = 0 at both ends
    ab = np.zeros((5, m))
    c = EI / h**4
    ab[0, 2:] = c
    ab[1, 1:] = -4 * c
    ab[2, :] = 6 * c + kappa
    ab[3, :-1] = -4 * c
    ab[4, :-2] = c
    ab[2, 0] -= c                               # w'' = 0 at the ends: the ghost node is -w_1
    ab[2, -1] -= c
    f = np.zeros(m)
    f[m // 2] = F / h
    w = np.zeros(n)
    w[1:-1] = solve_banded((2, 2), ab, f)
    return x, w


@pytest.mark.parametrize("track", [tz.ZHAI2004_VERTICAL, tz.ZHAI2004_LATERAL], ids=["vertical", "lateral"])
def test_the_reduction_is_the_winkler_beam(track):
    mm = tz.moving_mass(track)
    x, w = _winkler_fd(track.EI, mm.kappa, 1.0e5)
    w0 = w[len(w) // 2]
    # Hetenyi's point stiffness 2 kappa / beta, and the effective length of the shape, 3 / (2 beta)
    assert 1.0e5 / w0 == pytest.approx(mm.k, rel=2e-3)
    assert np.trapezoid((w / w0) ** 2, x) == pytest.approx(mm.L_e, rel=2e-3)


def test_the_support_chain_shares_the_deflection_by_compliance():
    # two springs in series under a rail of no mass: the mass between them moves by k1/(k1 + k2) of the rail
    # seat, the dampers see 1 - r and r of it
    k1, k2, m, c1, c2 = 4.0e7, 6.0e7, 100.0, 1.0e4, 3.0e4
    t = tz.RailSeatTrack(0.0, 1.0e6, 0.5, (tz.Layer("a", k1, c1, 0.0), tz.Layer("b", k2, c2, m)))
    mm = tz.moving_mass(t)
    r = k1 / (k1 + k2)
    assert mm.kappa == pytest.approx(k1 * k2 / (k1 + k2) / 0.5)
    assert mm.m == pytest.approx(m * r**2 / 0.5 * mm.L_e)
    assert mm.c == pytest.approx((c1 * (1 - r) ** 2 + c2 * r**2) / 0.5 * mm.L_e)


def test_the_vehicle_set_carries_the_reduced_track_with_its_sources():
    ps = get_parameter_set("cheng2012")
    for name, value in zip(TRACK_FIELDS, (tz.LATERAL.m, tz.LATERAL.k, tz.LATERAL.c,
                                          tz.VERTICAL.m, tz.VERTICAL.k, tz.VERTICAL.c)):
        assert ps[name] == pytest.approx(value, rel=5e-4)     # rounded to four significant digits
    assert ps.field("k_rz").source.startswith("derived: Zhai, Wang & Lin 2004")
    assert ps.field("k_ry").source.startswith("assumption:") and "not verified" in ps.field("k_ry").source
    # the orders of magnitude of ballasted track: tens of MN/m per rail, a few hundred kg, 50-150 Hz
    assert 5e7 < tz.VERTICAL.k < 1.5e8 and 2e7 < tz.LATERAL.k < 1e8
    assert 50.0 < tz.VERTICAL.frequency < 150.0 and 50.0 < tz.LATERAL.frequency < 150.0


# ------------------------------------------------------------------ the model
def test_rigid_track_is_the_default_and_adds_nothing():
    rigid, default = Bogie12(track="rigid"), Bogie12()
    assert len(default.STATES) == NX and default.STATES == Bogie12.STATES
    x, u = default.initial_state(), default.default_inputs()
    assert np.array_equal(rigid.rhs(0.0, x, u), default.rhs(0.0, x, u))
    y = default.outputs(0.0, x, u)
    assert all(y[default.output_names().index(f"rail_{k}_{w}")] == 0.0 for w in WHEELS for k in "yz")


@pytest.mark.parametrize("geometry", ["G1", "S1002-60E1-1:40"])
@pytest.mark.parametrize("python", [False, True], ids=["compiled", "python"])
def test_undeflected_track_masses_give_the_rigid_bogie_to_the_bit(geometry, python):
    rigid, flex = Bogie12(geometry=geometry), Bogie12(geometry=geometry, track="flexible")
    if python:
        rigid.use_python()
        flex.use_python()
    rng = np.random.default_rng(3)
    x = rigid.initial_state({"y1": 7.5e-3, "y2": -2e-3, "psi1": 1e-3})
    x[12:] = rng.normal(0.0, 1e-2, 12)
    xf = np.concatenate([x, np.zeros(16)])
    u = rigid.default_inputs()
    assert len(flex.STATES) == NX + 16 and flex.state_names()[NX:NX + 2] == ["yr_L1", "zr_L1"]
    assert np.array_equal(flex.rhs(0.0, xf, u)[:NX], rigid.rhs(0.0, x, u))
    assert np.array_equal(flex.outputs(0.0, xf, u)[:45], rigid.outputs(0.0, x, u)[:45])


@pytest.mark.parametrize("normal_contact", ["penalty", "constrained", "paper"])
def test_the_track_masses_take_the_opposite_of_the_wheels_contact_forces(normal_contact):
    """Newton's third law across the contact, from the equations of motion: what the wheelset's lateral and
    vertical equations receive from the contacts, the two rails' equations receive with the opposite sign."""
    m = Bogie12(geometry="S1002-60E1-1:40", track="flexible", normal_contact=normal_contact)
    p = m.params
    x = m.initial_state({"y1": 7.0e-3, "y1_dot": 0.2, "psi1": 2e-3, "z1": -1e-5, "y2": -1e-3})
    rng = np.random.default_rng(5)
    x[NX:] = rng.normal(0.0, 1e-4, 16)          # deflected, moving rails
    u = m.default_inputs()
    u[0] = kmh(250.0)
    u[3], u[4] = 0.3, -0.2                      # an earthquake acts on the track masses too
    dx = m.rhs(0.0, x, u)
    q, qd = x[:12], x[12:24]
    susp = -(m.K @ q) - (m.C @ qd) + u[1] * m._q0_per_kappa
    a_lat = u[0] ** 2 * u[1] - G_ACC * u[2] - u[3]
    a_ver = G_ACC + u[0] ** 2 * u[1] * u[2] + u[4]
    for j in range(2):
        o = 4 * j
        # the wheelset's lateral equation: m_w y'' = suspension + contacts + m_load a_lat
        contact_y = m.mass[o] * dx[12 + o] - susp[o] - m.m_load * a_lat
        rails_y = 0.0
        rails_z = 0.0
        for s in range(2):
            iy = NX + 4 * j + 2 * s
            iz = iy + 1
            rails_y += (p["m_ry"] * (dx[iy + 8] - (-G_ACC * u[2] - u[3])) + p["k_ry"] * x[iy]
                        + p["c_ry"] * x[iy + 8])
            rails_z += (p["m_rz"] * (dx[iz + 8] + u[4]) + p["k_rz"] * x[iz] + p["c_rz"] * x[iz + 8]
                        - m.N0)
        assert rails_y == pytest.approx(-contact_y, rel=1e-9, abs=1e-6)
        det = m.forces(0.0, x, u)
        if normal_contact == "penalty":
            # vertically: the wheelset's equation m_w z'' = suspension + P_L + P_R - W_dyn
            W_dyn = m.W0 * a_ver / G_ACC
            contact_z = m.mass[o + 1] * dx[12 + o + 1] - susp[o + 1] + W_dyn
            assert rails_z == pytest.approx(-contact_z, rel=1e-9, abs=1e-6)
        assert rails_z == pytest.approx(-(det[f"Fz_contact_{j + 1}"]), rel=1e-9, abs=1e-6)
        if j == 0:
            assert abs(contact_y) > 1e3       # the front wheelset in flange contact: a real force, not 0 = 0


def _at_rest_on_the_curve(model_kw, V_kmh=300.0):
    m = Bogie12(track="flexible", **model_kw)
    u = m.default_inputs()
    u[0] = kmh(V_kmh)
    x = equilibrium(m, u, m.initial_state({"y1": 0.0}))
    assert np.max(np.abs(m.rhs(0.0, x, u))) < 1e-6
    return m, u, x


def test_a_static_load_deflects_each_track_mass_by_f_over_k():
    """At rest on Cheng's 6250 m curve at 300 km/h (a_lat = 1.11 m/s2, no cant) every rail stands at the
    static deflection F/k of the force its wheel puts on it, laterally and vertically; together the four
    rails carry the bogie's lateral load."""
    m, u, x = _at_rest_on_the_curve({})
    p = m.params
    y = dict(zip(m.output_names(), m.outputs(0.0, x, u)))
    for w in WHEELS:
        # the rail's lateral force is the opposite of the wheel's (Q_<w> is towards the track centre)
        F_y = y[f"Q_{w}"] if w.startswith("L") else -y[f"Q_{w}"]
        assert y[f"rail_y_{w}"] == pytest.approx(F_y / p["k_ry"], rel=1e-9)
        assert y[f"rail_z_{w}"] == pytest.approx(-(y[f"P_{w}"] - m.N0) / p["k_rz"], rel=1e-6, abs=1e-12)
    # the bogie's lateral load, less what the secondary suspension passes to Cheng's car body (fixed to the track)
    a_lat = u[0] ** 2 * u[1]
    total = p["k_ry"] * sum(y[f"rail_y_{w}"] for w in WHEELS)
    assert total == pytest.approx((2 * m.m_load + m.m_t) * a_lat + m.forces(0.0, x, u)["Fy_secondary"], rel=1e-9)
    assert 0.0 < y["rail_y_L1"] < 1e-3        # outward, a fraction of a millimetre


def test_a_set_without_the_track_fields_is_refused_by_name():
    ps = get_parameter_set("cheng2012")
    bare = ParameterSet.from_fields(ps.name, ps.title, ps.reference,
                                    [f for n, f in ps.fields.items() if n not in TRACK_FIELDS])
    Bogie12(bare)                               # rigid track does not need them
    with pytest.raises(ParameterError, match="track = 'flexible' needs the moving track masses' m_ry, k_ry"):
        Bogie12(bare, track="flexible")


def test_a_diverging_track_mass_is_named():
    m = Bogie12(track="flexible")
    x = m.initial_state()
    x[NX + 3] = 0.05                            # zr_R1 beyond the 20 mm of elastic track
    with pytest.raises(Exception, match="zr_R1"):
        m.check_state(0.1, x)


# ------------------------------------------------------------------ the vehicle
@pytest.mark.parametrize("python", [False, True], ids=["compiled", "python"])
def test_the_vehicle_on_undeflected_flexible_track_is_the_rigid_vehicle(python):
    rigid, flex = Vehicle(), Vehicle(track="flexible")
    if python:
        rigid.use_python()
        flex.use_python()
    x = rigid.initial_state({"front_y1": 3e-3, "rear_y2": -2e-3})
    xf = np.concatenate([x, np.zeros(32)])
    u = rigid.default_inputs()
    assert len(flex.STATES) == 90 and flex.state_names()[58] == "front_yr_L1"
    assert np.array_equal(flex.rhs(0.0, xf, u)[:58], rigid.rhs(0.0, x, u))
    assert np.array_equal(flex.outputs(0.0, xf, u), rigid.outputs(0.0, x, u))


def test_the_vehicle_track_masses_are_the_bogies():
    """Each bogie's track masses in the vehicle move as those of the same bogie alone, given the car body's
    motion at its pivot through the port (the kernels are shared, not copied)."""
    v = Vehicle(track="flexible")
    x = v.initial_state({"front_y1": 5e-3, "yc": 2e-3})
    rng = np.random.default_rng(2)
    x[58:] = rng.normal(0.0, 1e-4, 32)
    u = v.default_inputs()
    dk = v._to_kernel(v.rhs(0.0, x, u))
    xk = v._to_kernel(x)
    nxb = NX + 16
    for j in range(2):
        ub = [0.0] * NU_B
        jit.python(_bogie_inputs)(list(u), j, list(xk[:NX_C]), v.carbody._row, ub)
        o = NX_C + nxb * j
        alone = v.bogie.rhs(0.0, xk[o:o + nxb], np.array(ub))
        np.testing.assert_allclose(dk[o:o + nxb], alone, rtol=1e-12, atol=1e-12)
        assert np.max(np.abs(alone[NX + 8:])) > 0.0


# ------------------------------------------------------------------ the integrator and the flange impact
def test_the_flexible_tracks_step_resolves_its_modes():
    """The track masses add a 360 Hz wheel-on-track mode (rigid track: 213 Hz): 0.5 ms resolves it only to a few
    per cent, the flexible track's own 0.1 ms to 1e-4 of a 25 us reference (2 s at 300 km/h on the 6250 m
    curve from y1 = 1 mm, G1)."""
    from railfmu.integrate import RK4, simulate
    m = Bogie12(track="flexible")
    assert m.DEFAULT_STEP == 1e-4 and Bogie12.DEFAULT_STEP == 5e-4
    ref = simulate(m, 2.0, integrator=RK4(2.5e-5), dt_out=5e-3)
    run = simulate(m, 2.0, integrator=RK4(m.DEFAULT_STEP), dt_out=5e-3)
    for name, tol in (("y1", 1e-4), ("QP_L1", 1e-3), ("P_L1", 1e-3), ("rail_y_L1", 1e-3), ("rail_z_L1", 1e-3)):
        assert np.max(np.abs(run[name] - ref[name])) < tol * np.max(np.abs(ref[name])), name
    short = simulate(m, 0.05, dt_out=5e-3)          # without an integrator simulate steps at the model's step
    assert np.array_equal(short.x, simulate(m, 0.05, integrator=RK4(1e-4), dt_out=5e-3).x)
    assert not np.array_equal(short.x, simulate(m, 0.05, integrator=RK4(5e-4), dt_out=5e-3).x)


def test_a_wheelset_thrown_into_the_flange_hits_a_rail_that_gives_way():
    """The front wheelset of the bogie on new S1002/60E1 at 250 km/h, thrown at 0.6 m/s towards the left rail:
    against the rigid rail the penalty contact's impact is MN-level, on the flexible track the rail gives way by
    millimetres and the peak falls to a fifth or less. Both with a 50 us step, to which the peaks are converged
    to 1.5 % (100 / 50 / 25 us: 1825 / 1849 / 1862 kN rigid, 213.8 / 216.2 / 216.8 kN flexible)."""
    from railfmu.analysis.flange_impact import thrown
    _, rigid = thrown("rigid", 0.6)
    _, flex = thrown("flexible", 0.6)
    peak_rigid = np.max(np.abs(rigid["Q_L1"]))
    peak_flex = np.max(np.abs(flex["Q_L1"]))
    assert np.max(rigid["flange_L1"]) == 1.0 and peak_rigid > 1.0e6
    assert 1.0e5 < peak_flex < 0.2 * peak_rigid
    # the rail moves out under the flange force (+y, left) by a millimetre or two, and springs back
    assert 1.0e-3 < np.max(flex["rail_y_L1"]) < 3.0e-3
    assert abs(flex["rail_y_L1"][-1]) < 0.5e-3


def test_the_quasi_static_start_sets_only_the_states_an_fmu_declares():
    """The runner's quasi-static start of a Bogie12 FMU on flexible track gives the 24 declared `<state>_0`
    (the track masses start undeflected), near the rigid track's: the rails give way by a fraction of a mm."""
    from railfmu.cosim.initial import quasi_static_state
    flex = quasi_static_state("Bogie12", {"track": 1}, {"V": kmh(300.0)}, "test")
    rigid = quasi_static_state("Bogie12", {}, {"V": kmh(300.0)}, "test")
    assert list(flex) == [f"{n}_0" for n in Bogie12.state_names()]
    assert 0.0 < abs(flex["y1_0"] - rigid["y1_0"]) < 0.5e-3
