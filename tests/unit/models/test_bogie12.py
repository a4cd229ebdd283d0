"""Physics checks of the Cheng (2012) 12-DOF bogie (model_spec.md section 3: T2-T5, T8, T10)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import fsolve

from railfmu.analysis import stability as st
from railfmu.analysis.cheng_figs import PANELS, qp_speed_study
from railfmu.errors import IntegrationError, ModelError, ParameterError
from railfmu.integrate import RK4, simulate
from railfmu.models.bogie12 import Bogie12
from railfmu.parameters import get_parameter_set
from railfmu.units import G_ACC

PS = get_parameter_set("cheng2012")
TANGENT = {"curvature": 0.0, "cant": 0.0}
LAT = ["y1", "phi1", "psi1", "y2", "phi2", "psi2", "yt", "phit", "psit"]


def mirror(model: Bogie12) -> np.ndarray:
    """Diagonal of the mirror map y, phi, psi -> -y, -phi, -psi (z unchanged), states and rates."""
    s = np.ones(24)
    for k, n in enumerate(model.state_names()):
        if n.split("_")[0] in LAT:
            s[k] = -1.0
    return s


def busy_state(model: Bogie12) -> np.ndarray:
    """A state with the front wheelset in left flange contact, the rear one near the right flange,
    large creepages (saturation active) and every coordinate non-zero."""
    names = model.state_names()
    lam_a = PS["lam"] / PS["a"]
    vals = dict(y1=12e-3, z1=-5e-6, phi1=lam_a * 12e-3 + 8e-6, psi1=3e-3, y2=-10.5e-3, z2=4e-6,
                phi2=-lam_a * 10.5e-3 - 5e-6, psi2=-2e-3, yt=4e-3, zt=3e-4, phit=1e-3, psit=-1e-3)
    rates = dict(y1=0.05, z1=1e-3, phi1=2e-3, psi1=0.02, y2=-0.04, z2=-2e-3, phi2=1e-3, psi2=-0.03,
                 yt=0.01, zt=2e-3, phit=-4e-3, psit=5e-3)
    x = np.zeros(24)
    for k, v in vals.items():
        x[names.index(k)] = v
        x[names.index(f"{k}_dot")] = rates[k]
    return x


# ------------------------------------------------------------------ the contract
def test_declares_states_inputs_outputs_options_with_units():
    m = Bogie12()
    assert m.state_names()[:12] == ["y1", "z1", "phi1", "psi1", "y2", "z2", "phi2", "psi2",
                                    "yt", "zt", "phit", "psit"]
    assert m.state_names()[12:] == [f"{n}_dot" for n in m.state_names()[:12]]
    irr = [f"{c}{r}{w}" for w in (1, 2) for r in ("", "_rate") for c in ("alignment", "level", "cross_level", "gauge")]
    port = [f"body_{c}{r}" for r in ("", "_dot") for c in ("y", "z", "phi", "psi")]
    assert [v.name for v in m.INPUTS] == ["V", "curvature", "cant", "a_gy", "a_gz"] + irr + port
    assert all(v.unit == ("m/s" if "_rate" in v.name else "m") and v.description and v.start == 0.0
               for v in m.INPUTS[5:21])
    assert [v.unit for v in m.INPUTS[21:]] == ["m", "m", "rad", "rad", "m/s", "m/s", "rad/s", "rad/s"]
    assert all(v.start == 0.0 and v.description for v in m.INPUTS[21:])
    u = m.default_inputs()
    assert u[0] == pytest.approx(300 / 3.6)
    assert u[1] == pytest.approx(1 / PS["R"]) and u[2] == PS["phi_se"] and u[3] == 0 and u[4] == 0
    for w in ("L1", "R1", "L2", "R2"):
        for pre in ("QP_", "P_", "Fy_", "alpha_", "flange_"):
            assert pre + w in m.output_names()
    assert all(v.unit for v in m.STATES + m.INPUTS + m.OUTPUTS)
    assert {o.name: o.default for o in m.OPTIONS} == {
        "normal_contact": "penalty", "saturation": "per_wheel", "geometry": "G1", "yaw_curvature": "corrected",
        "car_body_load": "wheelsets", "track": "rigid"}
    assert [(v.name, v.unit) for v in m.OUTPUTS[41:45]] == [("body_Fy", "N"), ("body_Fz", "N"), ("body_Mx", "N.m"),
                                                           ("body_Mz", "N.m")]
    # the flexible track's rail deflections follow, 0 on rigid track
    assert [v.name for v in m.OUTPUTS[45:]] == [f"rail_{k}_{w}" for w in ("L1", "R1", "L2", "R2") for k in "yz"]
    assert len(m.outputs(0.0, m.initial_state(), u)) == len(m.OUTPUTS)


def test_input_start_values_follow_the_parameter_set():
    m = Bogie12(PS.with_overrides(R=2000.0, phi_se=0.05))
    u = m.default_inputs()
    assert u[1] == pytest.approx(1 / 2000.0) and u[2] == pytest.approx(0.05)


def test_bad_option_and_bad_inputs_raise_typed_errors():
    with pytest.raises(ModelError, match="geometry"):
        Bogie12(geometry="G9")
    m = Bogie12()
    x = m.initial_state()
    for V in (0.0, -3.0, float("nan")):
        with pytest.raises(ModelError, match=r"V = .* must be a finite speed > 0"):
            m.rhs(0.0, x, np.array([V, 0.0, 0.0, 0.0, 0.0]))
    with pytest.raises(ModelError, match="curvature"):
        m.rhs(0.0, x, np.array([50.0, float("nan"), 0.0, 0.0, 0.0]))


def test_g2_needs_a_flange_jump_beyond_the_clearance():
    with pytest.raises(ParameterError, match=r"d2 = 0.007 m is not beyond it; override d2 > d_f"):
        Bogie12(PS.with_overrides(d2=7e-3), geometry="G2")
    assert PS["d2"] > PS["d_f"]          # the default set is consistent
    m = Bogie12(geometry="G2")
    assert np.all(np.isfinite(m.rhs(0.0, busy_state(m), m.default_inputs())))


# ------------------------------------------------------------------ T2 steady curving
def test_T2_steady_curving_offset_at_balance_cant():
    """Free wheelset yaw (K_px = 0) at balance cant: pure rolling y = a*r0/(lam*R), outward (+y)."""
    V, R = 300 / 3.6, PS["R"]
    m = Bogie12(PS.with_overrides(K_px=0.0, C_px=0.0))
    u = st.input_vector(m, {"curvature": 1 / R, "cant": V * V / (G_ACC * R)}, V=V)
    x = st.equilibrium(m, u)
    y_ref = PS["a"] * PS["r0"] / (PS["lam"] * R)  # 0.987 mm
    assert x[0] == pytest.approx(y_ref, rel=2e-3)
    assert x[4] == pytest.approx(y_ref, rel=2e-3)
    # Table I yaw stiffness: both wheelsets still outward; the front one further (angle of attack)
    xs = st.equilibrium(Bogie12(), u)
    assert xs[0] > y_ref and 0 < xs[4]


# ------------------------------------------------------------------ T3 symmetry
@pytest.mark.parametrize("opts", [{}, {"saturation": "wheelset_average"}, {"normal_contact": "paper"},
                                  {"normal_contact": "constrained"}, {"geometry": "G0"}])
def test_T3_mirror_symmetry_on_tangent_track(opts):
    m = Bogie12(**opts)
    u = st.input_vector(m, TANGENT, V=120.0)
    x = busy_state(m)
    if opts.get("normal_contact") == "constrained":
        x = m.initial_state({n: x[k] for k, n in enumerate(m.state_names())})
    out = dict(zip(m.output_names(), m.outputs(0.0, x, u)))
    if not opts.get("normal_contact") == "constrained" and opts.get("geometry") != "G0":
        assert out["flange_L1"] == 1.0 and out["F_flange_1"] < -1e3   # flange engaged
    assert min(out["alpha_L1"], out["alpha_R1"]) < 0.8                  # saturation engaged
    assert min(out["P_L1"], out["P_R1"], out["P_L2"], out["P_R2"]) > 1e4  # no wheel lifted
    S = mirror(m)
    f = m.rhs(0.0, x, u)
    fm = m.rhs(0.0, S * x, u)
    assert np.max(np.abs(fm - S * f)) <= 1e-12 * np.max(np.abs(f))
    om = dict(zip(m.output_names(), m.outputs(0.0, S * x, u)))
    for a, b in (("QP_L1", "QP_R1"), ("QP_L2", "QP_R2"), ("P_L1", "P_R1"), ("alpha_L2", "alpha_R2")):
        assert om[a] == pytest.approx(out[b], rel=1e-12, abs=1e-12)


def test_T3_lateral_and_vertical_decouple_at_the_centred_state():
    m = Bogie12()
    A = st.jacobian(m, np.zeros(24), st.input_vector(m, TANGENT, V=100.0))
    S = mirror(m)
    odd, even = S < 0, S > 0
    scale = np.max(np.abs(A))
    assert np.max(np.abs(A[np.ix_(odd, even)])) <= 1e-9 * scale
    assert np.max(np.abs(A[np.ix_(even, odd)])) <= 1e-9 * scale


# ------------------------------------------------------------------ T4 linear limit
def test_T4_linearisation_tends_to_the_linear_creep_model():
    """At the centred state each wheel carries the spin force +-f12*sin(lam)/r0 (beta ~ 0.05), so the
    Jacobians differ at finite mu by O(1/mu); the mu -> infinity (Richardson) limit is the linear one.
    Per-wheel and wheelset-averaged saturation linearise identically (equal beta on both wheels)."""
    u = st.input_vector(Bogie12(), TANGENT, V=100.0)
    x0 = np.zeros(24)
    A_lin = st.jacobian(Bogie12(saturation="linear"), x0, u)
    A = {mu: st.jacobian(Bogie12(PS.with_overrides(mu=mu)), x0, u) for mu in (5.0, 10.0)}
    d10 = np.max(np.abs(A[10.0] - A_lin))
    assert d10 > 0
    assert np.max(np.abs(2 * A[10.0] - A[5.0] - A_lin)) <= 0.02 * d10


def test_T4_large_mu_tends_to_the_linear_model():
    """f(mu) - f_lin = O(1/mu); Richardson's mu -> infinity limit from mu = 5, 10 is the linear model."""
    u = st.input_vector(Bogie12(), TANGENT, V=100.0)
    x = busy_state(Bogie12())
    x[0], x[4] = 2e-3, -1.5e-3    # on the tread: no flange
    x[2], x[6] = PS["lam"] / PS["a"] * x[0], PS["lam"] / PS["a"] * x[4]
    f_lin = Bogie12(saturation="linear").rhs(0.0, x, u)
    f = {mu: Bogie12(PS.with_overrides(mu=mu)).rhs(0.0, x, u) for mu in (5.0, 10.0)}
    d10 = np.linalg.norm(f[10.0] - f_lin)
    d5 = np.linalg.norm(f[5.0] - f_lin)
    assert d5 / d10 == pytest.approx(2.0, rel=0.1)
    assert np.linalg.norm(2 * f[10.0] - f[5.0] - f_lin) <= 0.1 * d10
    al = dict(zip(Bogie12().output_names(), Bogie12(PS.with_overrides(mu=10.0)).outputs(0.0, x, u)))
    assert 0.9 < al["alpha_L1"] < 1.0


# ------------------------------------------------------------------ T5 third law
def test_T5_internal_suspension_forces_cancel_exactly():
    m = Bogie12()
    x = busy_state(m)
    u = np.array([110.0, 1 / 3000.0, 0.03, 1.2, -0.7])       # curve, cant and earthquake all on
    a = m.rhs(0.0, x, u)[12:]
    f = m.forces(0.0, x, u)
    V, kap, cant, agy, agz = u
    a_lat = V * V * kap - G_ACC * cant - agy
    a_ver = G_ACC + V * V * kap * cant + agz
    p = PS
    m_load = p["W_ext"] / G_ACC + p["m_w"]
    W0 = p["W_ext"] + p["m_w"] * G_ACC
    names = m.state_names()
    xs = {n: x[k] for k, n in enumerate(names)}
    # lateral: momentum of all bodies changes only through contact, secondary and body loads
    sec_y = -2 * p["K_sy"] * xs["yt"] - 2 * p["C_sy"] * xs["yt_dot"]
    lhs = p["m_w"] * (a[0] + a[4]) + p["m_t"] * a[8]
    rhs = f["Fy_contact_1"] + f["Fy_contact_2"] + sec_y + (2 * m_load + p["m_t"]) * a_lat
    big = max(abs(f["Fy_contact_1"]), abs(f["Fy_contact_2"]), abs(sec_y))
    assert abs(lhs - rhs) <= 1e-11 * big
    assert f["Fy_secondary"] == pytest.approx(sec_y, rel=1e-14)
    # vertical likewise (secondary vertical springs at +-b2, dampers at +-b3)
    sec_z = -2 * p["K_sz"] * xs["zt"] - 2 * p["C_sz"] * xs["zt_dot"]
    lhs = p["m_w"] * (a[1] + a[5]) + p["m_t"] * a[9]
    rhs = (f["Fz_contact_1"] + f["Fz_contact_2"] - 2 * W0 * a_ver / G_ACC + sec_z
           - p["m_t"] * (a_ver - G_ACC))
    assert abs(lhs - rhs) <= 1e-11 * max(abs(f["Fz_contact_1"]), abs(sec_z))


def test_T5_rigid_translation_strains_only_the_secondary_suspension():
    m = Bogie12()
    q = np.zeros(12)
    q[[0, 4, 8]] = 1.0           # all bodies 1 m to the left
    F = -(m.K @ q)
    assert np.allclose(F[[0, 1, 2, 3, 4, 5, 6, 7]], 0.0, atol=1e-6)
    assert F[8] == pytest.approx(-2 * PS["K_sy"])
    assert np.allclose(m.K, m.K.T) and np.allclose(m.C, m.C.T)


# ------------------------------------------------------------------ gravitational stiffness (spec 0.5 note)
def _condensed_lateral_stiffness(m: Bogie12) -> float:
    """-dF/dy of the front wheelset's contact forces with its z, phi, psi in static equilibrium
    and the frame held (the primary lateral spring removed), creep forces off."""
    u = st.input_vector(m, TANGENT, V=50.0)
    A = st.jacobian(m, np.zeros(24), u, step=1e-9)
    K = -(m.mass[:, None] * A[12:, :12])
    c = [1, 2, 3]
    k = K[0, 0] - K[0, c] @ np.linalg.solve(K[np.ix_(c, c)], K[c, 0])
    return k - 2 * m.params["K_py"]


def _kg_penalty_formula(p) -> float:
    """Linear gravitational stiffness of the penalty-contact wheelset (derived in docs/validation.md, Cheng 12-DOF)."""
    W0 = p["W_ext"] + p["m_w"] * G_ACC
    lam, a, r0, kc = p["lam"], p["a"], p["r0"], p["k_c"]
    t0 = math.tan(lam)
    s = 1 + t0 * t0
    A = a - r0 * t0
    S = r0 * s * W0 - p["h"] * p["W_ext"] + 2 * p["K_pz"] * p["b1"] ** 2
    B = W0 * (1 + lam * t0)
    phi_y = (2 * kc * A * lam - B) / (2 * kc * A * a + S)
    dN_y = 2 * kc * (lam - a * phi_y)
    return t0 * dN_y + s * W0 * phi_y


def _kg_rigid_cone_exact(r0: float, lam: float, a: float, W0: float) -> float:
    """W0 * d2(z_cg)/dy2 of a rigid cone wheelset on knife-edge rails, exact 2-D geometry (energy)."""
    def z_contact(yc, zc, phi, side):
        c, s = math.cos(phi), math.sin(phi)

        def radius(sa):
            return r0 + lam * (a - sa) if side > 0 else r0 + lam * (a + sa)
        sa = fsolve(lambda v: [yc + v[0] * c + radius(v[0]) * s - side * a], [side * a], xtol=1e-14)[0]
        return zc + sa * s - radius(sa) * c

    def zcg(y):
        return fsolve(lambda v: [z_contact(y, v[0], v[1], 1), z_contact(y, v[0], v[1], -1)],
                      [r0, lam * y / a], xtol=1e-14)[0]
    h = 1e-4
    return W0 * (zcg(h) - 2 * zcg(0.0) + zcg(-h)) / h ** 2


def test_gravitational_stiffness_of_the_penalty_geometry():
    off = dict(f11=0.0, f12=0.0, f22=0.0, f33=0.0)
    # Table I: the derived linear value, including roll coupling through the primary vertical springs
    m = Bogie12(PS.with_overrides(**off), geometry="G0")
    assert _condensed_lateral_stiffness(m) == pytest.approx(_kg_penalty_formula(m.params), rel=1e-5)
    # rigid, suspension-free limit: the exact knife-edge cone value (CG rise), about 2*W0*lam/a
    p = PS.with_overrides(**off, h=0.0, K_pz=0.0, k_c=1e12)
    kg = _condensed_lateral_stiffness(Bogie12(p, geometry="G0"))
    W0 = p["W_ext"] + p["m_w"] * G_ACC
    assert kg == pytest.approx(_kg_rigid_cone_exact(p["r0"], p["lam"], p["a"], W0), rel=0.02)
    assert kg == pytest.approx(_kg_penalty_formula(p), rel=1e-4)


def test_paper_normal_forces_give_roll_not_shift_stiffness():
    """N-P: lateral normal-force resultant -W0*(1 + tan^2 lam)*phi, independent of y (spec 0.6)."""
    m = Bogie12(PS.with_overrides(f11=0.0, f12=0.0, f22=0.0, f33=0.0), geometry="G0", normal_contact="paper")
    A = st.jacobian(m, np.zeros(24), st.input_vector(m, TANGENT, V=50.0), step=1e-9)
    K = -(m.mass[:, None] * A[12:, :12])
    W0 = PS["W_ext"] + PS["m_w"] * G_ACC
    assert K[0, 0] - 2 * PS["K_py"] == pytest.approx(0.0, abs=1e-3 * W0 * PS["lam"] / PS["a"])
    assert K[0, 2] == pytest.approx(W0 * (1 + math.tan(PS["lam"]) ** 2), rel=1e-5)


# ------------------------------------------------------------------ options agree where they must
def test_constrained_and_penalty_contact_agree_in_steady_curving():
    u = st.input_vector(Bogie12(), {}, V=200 / 3.6)
    res = {}
    for mode in ("penalty", "constrained"):
        m = Bogie12(normal_contact=mode)
        r = simulate(m, 6.0, inputs=lambda t: u, integrator=RK4(m.DEFAULT_STEP), dt_out=0.05)
        res[mode] = {k: r[k][-1] for k in ("y1", "P_L1", "P_R1", "QP_L1")}
    for k in ("y1", "P_L1", "P_R1", "QP_L1"):
        assert res["constrained"][k] == pytest.approx(res["penalty"][k], rel=0.02), k


# ------------------------------------------------------------------ T10 time step
def test_T10_rk4_converges_and_the_paper_step_is_caught():
    m = Bogie12()
    u = m.default_inputs()                      # 300 km/h on R = 6250 m
    ref = simulate(m, 3.0, integrator=RK4(2.5e-4))["y1"]
    err = {}
    for h in (5e-4, 1e-3):
        y = simulate(m, 3.0, integrator=RK4(h))["y1"]
        err[h] = np.max(np.abs(y - ref)) / np.max(np.abs(ref))
    assert err[5e-4] < 1e-3
    assert err[1e-3] < 5e-3
    assert err[1e-3] / err[5e-4] > 8          # fourth order: 16 in the asymptotic range
    assert m.DEFAULT_STEP <= 5e-4
    with pytest.raises(IntegrationError, match=r"diverged at t = [0-9.]+ s") as ei:
        simulate(m, 3.0, inputs=lambda t: u, integrator=RK4(5e-3))
    assert ei.value.t is not None and 0 < ei.value.t < 1.0


def test_a_derailing_run_raises_instead_of_returning_nan():
    """G0 (no flange) at 500 km/h uncanted: cant deficiency 0.31 g > mu, the wheelsets slide off."""
    with pytest.raises(IntegrationError, match=r"V = 500 km/h: .*diverged at t = [0-9.]+ s: \|y") as ei:
        qp_speed_study(speeds_kmh=[500.0], t_end=4.0, panels=PANELS[:1], options={"geometry": "G0"})
    assert 0 < ei.value.t < 4.0


# ------------------------------------------------------------------ T8 Q/P trend
@pytest.mark.slow
def test_T8_rms_qp_rises_with_speed_for_every_variant():
    study = qp_speed_study(reduced=True)
    assert len(study.points) == 8 * 3
    for _, name, vals, _, _ in PANELS:
        for v in vals:
            V, r = study.curve(name, v)
            assert np.all(np.diff(r) > 0), (name, v, r)
            assert np.all(np.isfinite(r)) and r[0] > 0
    # direction of Fig. 4b at 500 km/h: low K_py >= high K_py
    assert study.curve("K_py", 1.5e5)[1][-1] >= study.curve("K_py", 3.9e5)[1][-1]


# ------------------------------------------------------------------ expanded equations (spec 1.8)
def test_linearised_rows_match_the_papers_expanded_equations():
    """N-P, G0, linear creep, tangent track: the Jacobian rows of the front wheelset's lateral (18) and
    yaw (21) equations and the frame's lateral (17a) and yaw (17d) equations, coefficient by coefficient.
    The model is exact in the contact-plane angle where (18), (21) are first order (cos(lam),
    1 + tan(lam)^2), hence the 0.4 % tolerance on the wheelset rows; the frame rows are exact."""
    m = Bogie12(geometry="G0", normal_contact="paper", saturation="linear")
    V = 80.0
    A = st.jacobian(m, np.zeros(24), st.input_vector(m, TANGENT, V=V), step=1e-8)
    p = PS
    n = {k: i for i, k in enumerate(m.state_names())}
    W0 = p["W_ext"] + p["m_w"] * G_ACC
    f11, f12, f22, f33, a, r0, lam = p["f11"], p["f12"], p["f22"], p["f33"], p["a"], p["r0"], p["lam"]
    rows = {
        ("y1_dot", p["m_w"], 4e-3): {
            "y1_dot": -2 * f11 / V, "psi1": 2 * f11, "phi1_dot": -2 * f11 * r0 / V, "psi1_dot": -2 * f12 / V,
            "phi1": -W0, "y1": -2 * p["K_py"], "yt": 2 * p["K_py"], "psit": 2 * p["K_py"] * p["L1"],
            "phit": 2 * p["K_py"] * p["h_T"]},
        ("psi1_dot", p["I_wz"], 4e-3): {
            "y1": -2 * a * lam * f33 / r0, "y1_dot": 2 * f12 / V,
            "phi1_dot": 2 * f12 * r0 / V - p["I_wy"] * V / r0,
            "psi1": -2 * f12 + a * lam * W0 - 2 * p["K_px"] * p["b1"] ** 2,
            "psi1_dot": -2 * (a * a * f33 + f22) / V, "psit": 2 * p["K_px"] * p["b1"] ** 2},
        ("yt_dot", p["m_t"], 1e-6): {
            "y1": 2 * p["K_py"], "y2": 2 * p["K_py"], "phit": -4 * p["K_py"] * p["h_T"],
            "yt": -(4 * p["K_py"] + 2 * p["K_sy"]), "yt_dot": -(4 * p["C_py"] + 2 * p["C_sy"])},
        ("psit_dot", p["I_tz"], 1e-6): {
            "psit": -(4 * p["K_py"] * p["L1"] ** 2 + 4 * p["K_px"] * p["b1"] ** 2 + 2 * p["K_sx"] * p["b2"] ** 2),
            "psit_dot": -(4 * p["C_py"] * p["L2"] ** 2 + 4 * p["C_px"] * p["b1"] ** 2 + 2 * p["C_sx"] * p["b3"] ** 2),
            "y1": 2 * p["K_py"] * p["L1"], "y2": -2 * p["K_py"] * p["L1"],
            "psi1": 2 * p["K_px"] * p["b1"] ** 2, "psi2": 2 * p["K_px"] * p["b1"] ** 2},
    }
    for (row, inertia, rtol), coef in rows.items():
        got = A[n[row]] * inertia
        scale = np.max(np.abs(got))
        for state, c in coef.items():
            assert got[n[state]] == pytest.approx(c, rel=rtol, abs=1e-9 * scale), (row, state)
        others = [j for j, s in enumerate(m.state_names()) if s not in coef]
        assert np.max(np.abs(got[others])) <= 2e-3 * scale, (row, m.state_names()[others[np.argmax(np.abs(got[others]))]])


def test_synthetic_earthquake_is_seeded_and_scaled():
    from railfmu.analysis.cheng_figs import synthetic_ground_motion
    g1 = synthetic_ground_motion(6.0, pga_lateral=2.0, seed=7)
    g2 = synthetic_ground_motion(6.0, pga_lateral=2.0, seed=7)
    g3 = synthetic_ground_motion(6.0, pga_lateral=2.0, seed=8)
    assert np.array_equal(g1.a_gy, g2.a_gy) and not np.array_equal(g1.a_gy, g3.a_gy)
    assert np.max(np.abs(g1.a_gy)) == pytest.approx(2.0, rel=1e-12)
    assert np.max(np.abs(g1.a_gz)) == pytest.approx(2.0 * g1.source.params["vh_ratio"], rel=1e-12)
