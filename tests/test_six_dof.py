"""The crane's base in all six motions (issue 20): surge, sway and yaw join heave, roll and
pitch in the model (`seacrane.plant.derivation.derive_base_motion`, the generated
``base_*`` functions and their plumbing in `seacrane.plant.dynamics`)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp

from seacrane.jit import interpreted
from seacrane.loop.kernel import RunParam
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import prepare, simulate
from seacrane.plant import _model_generated as gen
from seacrane.plant import derivation, dynamics, model
from seacrane.plant.dynamics import GRID_ROWS, Mode, PlantParam
from seacrane.plant.model import CraneParameters, RopeKinematics
from seacrane.plant.ship import ShipKinematics
from seacrane.study.scenarios import load_scenario

S = derivation.SYMBOLS
# the inertial frame n: the base origin's surge X, sway Y and the yaw χ, with their rates
X, X_dot, X_ddot = sp.symbols("X X_dot X_ddot", real=True)
Y, Y_dot, Y_ddot = sp.symbols("Y Y_dot Y_ddot", real=True)
chi = sp.Symbol("chi", real=True)
_INERTIAL = {X: X_dot, X_dot: X_ddot, Y: Y_dot, Y_dot: Y_ddot, chi: S["chi_dot"],
             S["chi_dot"]: S["chi_ddot"]}  # fmt: skip
_RZ = sp.Matrix([[sp.cos(chi), -sp.sin(chi), 0], [sp.sin(chi), sp.cos(chi), 0], [0, 0, 1]])


def _to_inertial(p: sp.Matrix) -> sp.Matrix:
    """A point of the model (frame h) in the earth-fixed frame n: (X, Y, 0) + R_z(χ)·p."""
    return sp.Matrix([X, Y, 0]) + _RZ * p


def _random_motion(rng: np.random.Generator) -> dict[str, float]:
    """All six motions nonzero at one instant (positions, rates, accelerations)."""
    u = rng.uniform
    return {
        "z": u(-1, 1), "z_dot": u(-1, 1), "z_ddot": u(-2, 2),
        "phi": u(-0.4, 0.4), "phi_dot": u(-0.5, 0.5), "phi_ddot": u(-1, 1),
        "psi": u(-0.4, 0.4), "psi_dot": u(-0.5, 0.5), "psi_ddot": u(-1, 1),
        "X": u(-3, 3), "X_dot": u(-2, 2), "X_ddot": u(-2, 2),
        "Y": u(-3, 3), "Y_dot": u(-2, 2), "Y_ddot": u(-2, 2),
        "chi": u(-math.pi, math.pi), "chi_dot": u(-0.5, 0.5), "chi_ddot": u(-1, 1),
    }  # fmt: skip


def _ship(m: dict[str, float]) -> ShipKinematics:
    return ShipKinematics(
        heave=m["z"], heave_dot=m["z_dot"], heave_ddot=m["z_ddot"], roll=m["phi"],
        roll_dot=m["phi_dot"], roll_ddot=m["phi_ddot"], pitch=m["psi"],
        pitch_dot=m["psi_dot"], pitch_ddot=m["psi_ddot"], surge=m["X"], surge_dot=m["X_dot"],
        surge_ddot=m["X_ddot"], sway=m["Y"], sway_dot=m["Y_dot"], sway_ddot=m["Y_ddot"],
        yaw=m["chi"], yaw_dot=m["chi_dot"], yaw_ddot=m["chi_ddot"],
    )  # fmt: skip


def _grid_point(ship: ShipKinematics) -> tuple:
    """The `ShipRow` values of one instant (as a grid column), as `ship_point`'s tuple."""
    a_x, a_y, chi_dot, chi_ddot = model.base_motion_args(ship)
    row = [float(getattr(ship, n)) for n in dynamics.SHIP_ROWS]
    row += [math.sin(ship.roll), math.cos(ship.roll), a_x, a_y, chi_dot, chi_ddot,
            float(ship.surge), float(ship.sway), float(ship.yaw)]
    assert len(row) == GRID_ROWS
    return tuple(row)


def _plant(m_t: float, m_p: float, h: float, x: float, m_g: float = 0.0, rope: float = 1.0,
           ea: float = 0.0, zeta: float = 0.0) -> np.ndarray:  # fmt: skip
    pp = np.zeros(len(PlantParam))
    pp[PlantParam.TROLLEY_MASS], pp[PlantParam.PAYLOAD_MASS] = m_t, m_p
    pp[PlantParam.GRAVITY], pp[PlantParam.CRANE_HEIGHT] = 9.81, h
    pp[PlantParam.GANTRY_POSITION], pp[PlantParam.ROPE_LENGTH] = x, rope
    pp[PlantParam.GANTRY_MASS] = m_g
    pp[PlantParam.ROPE_STIFFNESS], pp[PlantParam.ROPE_DAMPING] = ea, zeta
    return pp


# ---------------------------------------------------------------------------------------
# reduction to the paper's motions
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["full", "gantry", "elastic"])
def test_base_terms_vanish_term_by_term_without_surge_sway_yaw(kind: str) -> None:
    """With a_x = a_y = χ̇ = χ̈ = 0 the Lagrangian in h is the paper-motion one term by
    term (L_b and every ΔF are identically 0), and the terms are linear in a_x, a_y, χ̈ and
    at most quadratic in χ̇ (no χ itself: the model sees no trigonometry of the yaw)."""
    terms = derivation.derive_base_motion(kind)
    zero = {s: 0 for s in derivation.BASE_MOTION}
    assert sp.expand(terms.lagrangian.subs(zero)) == 0
    for f in terms.forcing:
        assert sp.expand(f.subs(zero)) == 0
        poly = sp.Poly(f, *derivation.BASE_MOTION)
        assert poly.total_degree() <= 2
        assert all(m[0] + m[1] + m[3] <= 1 for m in poly.monoms())
    if terms.tension is not None:
        assert sp.expand(terms.tension.subs(zero)) == 0


def test_generated_base_functions_are_exactly_zero_without_base_motion() -> None:
    rng = np.random.default_rng(5)
    for _ in range(10):
        v = rng.uniform(-1, 1, 12)
        assert gen.base_forcing(*v[:10], 1.2, 0.3, 0.0, 0.0, 0.0, 0.0, 10.0, 5.0, 1.8,
                                0.4) == (0.0, 0.0, 0.0)  # fmt: skip
        assert gen.base_rope_tension(*v[:12], 1.2, 0.3, 0.0, 0.0, 0.0, 0.0, 5.0, 1.8) == 0.0
    assert gen.planar_base_forcing(0.3, 0.0, 0.9, 1.2, 10.0, 5.0) == (0.0, 0.0)


def test_paper_motion_model_is_unchanged_numerically() -> None:
    """A ShipKinematics without surge, sway and yaw gives the same bits as the paper's
    arguments (the base terms are not even added: `accelerations_scalar`)."""
    params = CraneParameters(trolley_mass=12.0, payload_mass=7.0, crane_height=1.8,
                             gantry_position=0.4)  # fmt: skip
    state = [0.2, 0.3, -0.25, 0.1, -0.4, 0.3]
    ship = ShipKinematics(heave_ddot=-0.3, roll=0.05, roll_dot=0.1, roll_ddot=-0.2,
                          pitch=0.02, pitch_dot=-0.05, pitch_ddot=0.1, surge=5.0,
                          surge_dot=1.0, sway=-3.0, sway_dot=0.5, yaw=0.7)  # fmt: skip
    rope = RopeKinematics(1.5, 0.1, -0.2)
    got = model.generalized_accelerations(state, ship, rope, 12.0, params)
    want = model.accelerations_scalar(*state, -0.3, 0.05, 0.1, -0.2, 0.02, -0.05, 0.1,
                                      1.5, 0.1, -0.2, 12.0, *params.args)  # fmt: skip
    np.testing.assert_array_equal(got, want)  # constant surge/sway speed, a yaw angle: nothing


# ---------------------------------------------------------------------------------------
# the Lagrangian in h against Newton–Euler in the inertial frame n
# ---------------------------------------------------------------------------------------
def _newton_euler(parts: list[tuple[str, sp.Matrix]], chain: dict, qdd: list[sp.Symbol],
                  subs: dict) -> tuple[dict, np.ndarray, np.ndarray]:  # fmt: skip
    """Inertial accelerations a = a0 + J q̈ [m/s²] of the named points at the state."""
    full_chain = {**chain, **_INERTIAL}
    dd = derivation._ddt
    out = {}
    for name, p in parts:
        e = _to_inertial(p).applyfunc(lambda c: dd(dd(c, full_chain), full_chain)).subs(subs)
        jac = np.array([[float(sp.diff(e[i], s)) for s in qdd] for i in range(3)])
        a0 = np.array([float(e[i].subs({s: 0 for s in qdd})) for i in range(3)])
        out[name] = (a0, jac)
    R = np.array(_RZ.subs(subs), dtype=float) @ np.array(derivation.rotation().subs(subs),
                                                          dtype=float)  # fmt: skip
    u = (np.array(_RZ.subs(subs), dtype=float)
         @ np.array(derivation.rope_direction_expr().subs(subs), dtype=float).ravel())
    return out, R, u


@pytest.mark.parametrize("seed", range(3))
def test_full_model_equals_newton_euler_with_all_six_motions(seed: int) -> None:
    """Independent of the Lagrangian: the trolley on its rail y_s (the rail's reaction
    normal to it) and the payload on the rope (tension T along −u), Newton's law in the
    inertial frame n with the base surging, swaying, heaving, rolling, pitching and yawing,
    solved for (ÿ, θ̈, δ̈, T) with the hoist's l̈; against `generalized_accelerations`, the
    compiled loop's `full_derivative` and the tension of `full_sample`."""
    rng = np.random.default_rng(200 + seed)
    m = _random_motion(rng)
    u_ = rng.uniform
    st = {"y": u_(-2, 2), "theta": u_(-1, 1), "delta": u_(-1, 1), "y_dot": u_(-1, 1),
          "theta_dot": u_(-1, 1), "delta_dot": u_(-1, 1), "l": u_(0.5, 3),
          "l_dot": u_(-0.5, 0.5), "l_ddot": u_(-1, 1)}  # fmt: skip
    m_t, m_p, h, x, g, f_y = u_(1, 20), u_(1, 20), u_(0.5, 3), u_(-1, 1), 9.81, u_(-50, 50)
    subs = {S[k]: v for k, v in {**st, **m}.items() if k in S}
    subs.update({X: m["X"], X_dot: m["X_dot"], X_ddot: m["X_ddot"], Y: m["Y"],
                 Y_dot: m["Y_dot"], Y_ddot: m["Y_ddot"], chi: m["chi"],
                 S["h"]: h, S["x"]: x})  # fmt: skip
    qdd = [S["y_ddot"], S["theta_ddot"], S["delta_ddot"]]
    acc, R, u = _newton_euler([("t", derivation.trolley_position_expr()),
                               ("p", derivation.payload_position_expr())],
                              derivation._CHAIN, qdd, subs)  # fmt: skip
    (at0, Jt), (ap0, Jp) = acc["t"], acc["p"]
    ys, ez = R[:, 1], np.array([0.0, 0.0, 1.0])
    A, b = np.zeros((4, 4)), np.zeros(4)
    A[:3, :3], A[:3, 3] = m_p * Jp, u  # m_p p̈_p + T u = −m_p g e_z
    b[:3] = -m_p * g * ez - m_p * ap0
    A[3, :3], A[3, 3] = m_t * ys @ Jt, -u @ ys  # the trolley along its rail
    b[3] = f_y - m_t * g * (ez @ ys) - m_t * ys @ at0
    want = np.linalg.solve(A, b)

    params = CraneParameters(trolley_mass=m_t, payload_mass=m_p, crane_height=h,
                             gantry_position=x, gravity=g)  # fmt: skip
    ship = _ship(m)
    state = [st[k] for k in ("y", "theta", "delta", "y_dot", "theta_dot", "delta_dot")]
    rope = RopeKinematics(st["l"], st["l_dot"], st["l_ddot"])
    got = model.generalized_accelerations(state, ship, rope, f_y, params)
    np.testing.assert_allclose(got, want[:3], rtol=1e-10, atol=1e-10 * np.max(np.abs(want)))
    M, F = model.mass_matrix_and_forcing(state, ship, rope, f_y, params)
    np.testing.assert_allclose(np.linalg.solve(M, F), want[:3], rtol=1e-10, atol=1e-10)
    # the compiled loop's right-hand side (interpreted here) and its sample
    pp = _plant(m_t, m_p, h, x)
    sh = _grid_point(ship)
    ydd, thdd, dedd, _, _ = interpreted(dynamics.full_derivative)(
        *state, x, 0.0, 0.0, 0.0, f_y, 0.0, sh, st["l"], st["l_dot"], st["l_ddot"], pp, pp, 0,
        False)  # fmt: skip
    np.testing.assert_allclose((ydd, thdd, dedd), want[:3], rtol=1e-10, atol=1e-10)
    xs = np.zeros(dynamics.PLANT_STATE_SIZE)
    xs[:6] = state
    xs[dynamics.PlantState.GANTRY_X] = x
    xs[dynamics.PlantState.ROPE_LENGTH] = st["l"]
    xs[dynamics.PlantState.ROPE_LENGTH_DOT] = st["l_dot"]
    out = interpreted(dynamics.full_sample)(xs, np.array(sh), f_y, pp, st["l_ddot"])
    assert out[5] == pytest.approx(want[0], rel=1e-10)  # ÿ under the hoist's l̈
    assert out[3] == pytest.approx(want[3], rel=1e-10)  # and T, with its −m_p l̈ term


def _gantry_state(rng: np.random.Generator) -> dict[str, float]:
    u = rng.uniform
    return {"x": u(-1, 1), "y": u(-2, 2), "theta": u(-1, 1), "delta": u(-1, 1),
            "x_dot": u(-1, 1), "y_dot": u(-1, 1), "theta_dot": u(-1, 1),
            "delta_dot": u(-1, 1), "l": u(0.5, 2.5), "l_dot": u(-0.5, 0.5),
            "l_ddot": u(-1, 1)}  # fmt: skip


@pytest.mark.parametrize("seed", range(3))
def test_gantry_model_equals_newton_euler_with_all_six_motions(seed: int) -> None:
    """`gantry_derivative` and the tension of `gantry_sample` against Newton's law in n:
    the payload, the trolley along y_s and gantry + trolley along x_s, solved for
    (ẍ, ÿ, θ̈, δ̈, T) with the hoist's l̈."""
    rng = np.random.default_rng(300 + seed)
    m = _random_motion(rng)
    st = _gantry_state(rng)
    m_g, m_t, m_p, h, g = rng.uniform(5, 30), rng.uniform(1, 10), rng.uniform(0.5, 8), 1.3, 9.81
    f_x, f_y = rng.uniform(-50, 50, 2)
    subs = {S[k]: v for k, v in {**st, **m}.items() if k in S}
    subs.update({X: m["X"], X_dot: m["X_dot"], X_ddot: m["X_ddot"], Y: m["Y"],
                 Y_dot: m["Y_dot"], Y_ddot: m["Y_ddot"], chi: m["chi"], S["h"]: h})
    qdd = [S["x_ddot"], S["y_ddot"], S["theta_ddot"], S["delta_ddot"]]
    acc, R, u = _newton_euler([("g", derivation.gantry_position_expr()),
                               ("t", derivation.trolley_position_expr()),
                               ("p", derivation.payload_position_expr())],
                              derivation._GANTRY_CHAIN, qdd, subs)  # fmt: skip
    (ag0, Jg), (at0, Jt), (ap0, Jp) = acc["g"], acc["t"], acc["p"]
    xs, ys, ez = R[:, 0], R[:, 1], np.array([0.0, 0.0, 1.0])
    A, b = np.zeros((5, 5)), np.zeros(5)
    A[:3, :4], A[:3, 4] = m_p * Jp, u
    b[:3] = -m_p * g * ez - m_p * ap0
    A[3, :4], A[3, 4] = m_t * ys @ Jt, -u @ ys
    b[3] = f_y - m_t * g * (ez @ ys) - m_t * ys @ at0
    A[4, :4], A[4, 4] = m_g * xs @ Jg + m_t * xs @ Jt, -u @ xs
    b[4] = f_x - (m_g + m_t) * g * (ez @ xs) - xs @ (m_g * ag0 + m_t * at0)
    want = np.linalg.solve(A, b)
    pp = _plant(m_t, m_p, h, 0.0, m_g=m_g)
    sh = _grid_point(_ship(m))
    ydd, thdd, dedd, xdd, _ = interpreted(dynamics.gantry_derivative)(
        st["y"], st["theta"], st["delta"], st["y_dot"], st["theta_dot"], st["delta_dot"],
        st["x"], st["x_dot"], 0.0, 0.0, f_y, f_x, sh, st["l"], st["l_dot"], st["l_ddot"], pp,
        pp, 0, False)  # fmt: skip
    np.testing.assert_allclose((xdd, ydd, thdd, dedd), want[:4], rtol=1e-10, atol=1e-10)
    x = np.zeros(dynamics.PLANT_STATE_SIZE)
    x[:6] = [st[k] for k in ("y", "theta", "delta", "y_dot", "theta_dot", "delta_dot")]
    x[6], x[7], x[8], x[9] = st["x"], st["x_dot"], st["l"], st["l_dot"]
    out = interpreted(dynamics.gantry_sample)(x, np.array(sh), f_y, f_x, pp, st["l_ddot"])
    assert out[3] == pytest.approx(want[4], rel=1e-10)
    assert (out[5], out[6]) == pytest.approx((want[1], want[0]), rel=1e-10)


@pytest.mark.parametrize(("seed", "gantry_free"), [(0, True), (1, False), (2, True)])
def test_elastic_model_equals_newton_euler_with_all_six_motions(seed: int,
                                                                gantry_free: bool) -> None:
    """The elastic rope: r a coordinate, the wire's tension T known from the stretch;
    Newton's law in n for the payload, the trolley along y_s and (gantry free) gantry +
    trolley along x_s, solved for (ẍ, ÿ, θ̈, δ̈, r̈), against `elastic_derivative` and
    `elastic_gantry_derivative`."""
    rng = np.random.default_rng(400 + seed)
    m = _random_motion(rng)
    st = _gantry_state(rng)
    if not gantry_free:
        st["x_dot"] = 0.0
    e, e_dot = rng.uniform(0.0, 2e-3), rng.uniform(-0.01, 0.01)
    st["r"], st["r_dot"] = st["l"] + e, st["l_dot"] + e_dot
    m_g, m_t, m_p, h, g = rng.uniform(5, 30), rng.uniform(1, 10), rng.uniform(0.5, 8), 1.3, 9.81
    ea, zeta = 2e5, 0.05
    f_x, f_y = rng.uniform(-50, 50, 2)
    tension = model.elastic_rope_tension(e, e_dot, st["l"], ea, zeta, m_p)
    assert tension > 0.0
    subs = {S[k]: v for k, v in {**st, **m}.items() if k in S and k not in ("l", "l_dot")}
    subs.update({X: m["X"], X_dot: m["X_dot"], X_ddot: m["X_ddot"], Y: m["Y"],
                 Y_dot: m["Y_dot"], Y_ddot: m["Y_ddot"], chi: m["chi"], S["h"]: h})
    names = ("x_ddot", "y_ddot", "theta_ddot", "delta_ddot", "r_ddot")
    qdd = [S[n] for n in names]
    acc, R, u = _newton_euler([("g", derivation.gantry_position_expr()),
                               ("t", derivation.trolley_position_expr()),
                               ("p", derivation.elastic_payload_position_expr())],
                              derivation._ELASTIC_CHAIN, qdd, subs)  # fmt: skip
    (ag0, Jg), (at0, Jt), (ap0, Jp) = acc["g"], acc["t"], acc["p"]
    xs, ys, ez = R[:, 0], R[:, 1], np.array([0.0, 0.0, 1.0])
    A, b = np.zeros((5, 5)), np.zeros(5)
    A[:3] = m_p * Jp  # m_p p̈_p = −T u − m_p g e_z
    b[:3] = -tension * u - m_p * g * ez - m_p * ap0
    A[3] = m_t * Jt.T @ ys  # the trolley along y_s: m_t p̈_t·y_s = f_y + T u·y_s − m_t g e_z·y_s
    b[3] = f_y + tension * (u @ ys) - m_t * g * (ez @ ys) - m_t * ys @ at0
    if gantry_free:
        A[4] = xs @ (m_g * Jg + m_t * Jt)
        b[4] = f_x + tension * (u @ xs) - (m_g + m_t) * g * (ez @ xs) - xs @ (m_g * ag0
                                                                             + m_t * at0)
    else:
        A[4, 0], b[4] = 1.0, 0.0  # ẍ = 0: the rail holds the gantry
    want = np.linalg.solve(A, b)
    pp = _plant(m_t, m_p, h, st["x"], m_g=m_g, ea=ea, zeta=zeta)
    sh = _grid_point(_ship(m))
    rhs = dynamics.elastic_gantry_derivative if gantry_free else dynamics.elastic_derivative
    ydd, thdd, dedd, xdd, edd = interpreted(rhs)(
        st["y"], st["theta"], st["delta"], st["y_dot"], st["theta_dot"], st["delta_dot"],
        st["x"], st["x_dot"], e, e_dot, f_y, f_x, sh, st["l"], st["l_dot"], st["l_ddot"], pp,
        pp, 0, False)  # fmt: skip
    got = (xdd, ydd, thdd, dedd, edd + st["l_ddot"])
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9 * np.max(np.abs(want)))


def test_planar_model_with_the_base_swaying_is_the_full_one() -> None:
    """a_y alone keeps δ ≡ 0 exact (the full model's δ̈ is 0 at δ = δ̇ = 0 without pitch,
    a_x and yaw), and `planar_derivative` with it equals `full_derivative`; a_x or a yaw
    rate excite δ."""
    rng = np.random.default_rng(9)
    pp = _plant(12.0, 7.0, 1.8, 0.4, rope=1.3)
    for _ in range(10):
        y, th, yd, thd = rng.uniform(-1, 1, 4)
        ship = ShipKinematics(heave_ddot=rng.uniform(-1, 1), roll=rng.uniform(-0.3, 0.3),
                              roll_dot=rng.uniform(-0.3, 0.3), roll_ddot=rng.uniform(-1, 1),
                              sway_ddot=rng.uniform(-2, 2))
        sh = _grid_point(ship)
        f = rng.uniform(-30, 30)
        planar = interpreted(dynamics.planar_derivative)(y, th, 0.0, yd, thd, 0.0, 0.4, 0.0,
                                                         0.0, 0.0, f, 0.0, sh, 1.3, 0.0, 0.0,
                                                         pp, pp, 0, False)  # fmt: skip
        full = interpreted(dynamics.full_derivative)(y, th, 0.0, yd, thd, 0.0, 0.4, 0.0, 0.0,
                                                     0.0, f, 0.0, sh, 1.3, 0.0, 0.0, pp, pp, 0,
                                                     False)  # fmt: skip
        assert full[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(planar, full, rtol=1e-12, atol=1e-12)
        xs = np.zeros(dynamics.PLANT_STATE_SIZE)
        xs[:6] = [y, th, 0.0, yd, thd, 0.0]
        xs[dynamics.PlantState.GANTRY_X], xs[dynamics.PlantState.ROPE_LENGTH] = 0.4, 1.3
        ps = interpreted(dynamics.planar_sample)(xs, np.array(sh), f, pp)
        fs = interpreted(dynamics.full_sample)(xs, np.array(sh), f, pp, 0.0)
        np.testing.assert_allclose(ps[:4], fs[:4], rtol=1e-12, atol=1e-12)
        for extra in ({"surge_ddot": 1.0}, {"yaw_dot": 0.3}, {"yaw_ddot": 0.5}):
            out = interpreted(dynamics.full_derivative)(
                y, th, 0.0, yd, thd, 0.0, 0.4, 0.0, 0.0, 0.0, f, 0.0,
                _grid_point(dataclasses.replace(ship, **extra)), 1.3, 0.0, 0.0, pp, pp, 0,
                False)  # fmt: skip
            assert abs(out[2]) > 1e-3, extra


# ---------------------------------------------------------------------------------------
# a pure translation of the base is a shifted gravity field
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(("a_x", "a_y", "a_z"), [(1.5, 0.0, 0.0), (0.0, -2.0, 0.0),
                                                 (1.2, 0.8, -1.5), (-0.7, 1.9, 2.0)])
def test_pure_translation_is_a_shifted_gravity_field(a_x: float, a_y: float,
                                                     a_z: float) -> None:  # fmt: skip
    """A base accelerating uniformly by (a_x, a_y, a_z) without rotating is gravity
    g_eff = −(a_x, a_y, g + a_z): the payload of a held trolley (f_y = (m_t + m_p)·a_y on a
    level rail) hangs still along g_eff, at sin θ = −a_y/G, tan δ = a_x/(g + a_z), with the
    tension m_p·G, and swings about it at √(G/l) in both directions (G = |g_eff|)."""
    g, l_rope = 9.81, 1.4
    G = math.sqrt(a_x**2 + a_y**2 + (g + a_z) ** 2)
    theta, delta = math.asin(-a_y / G), math.atan2(a_x, g + a_z)
    m_t, m_p = 1e12, 5.0  # a trolley that the force holds (its own ÿ is O(m_p/m_t))
    params = CraneParameters(trolley_mass=m_t, payload_mass=m_p, crane_height=1.8,
                             gantry_position=0.4, gravity=g)  # fmt: skip
    ship = ShipKinematics(heave_ddot=a_z, surge_ddot=a_x, sway_ddot=a_y)
    rope = RopeKinematics(l_rope)
    f_y = (m_t + m_p) * a_y

    def qdd(th: float, de: float) -> np.ndarray:
        return model.generalized_accelerations([0.0, th, de, 0.0, 0.0, 0.0], ship, rope,
                                               f_y, params)  # fmt: skip

    np.testing.assert_allclose(qdd(theta, delta), 0.0, atol=1e-10)
    pp = _plant(m_t, m_p, 1.8, 0.4, rope=l_rope)
    xs = np.zeros(dynamics.PLANT_STATE_SIZE)
    xs[1], xs[2], xs[6], xs[8] = theta, delta, 0.4, l_rope
    tension = interpreted(dynamics.full_sample)(xs, np.array(_grid_point(ship)), f_y, pp,
                                                0.0)[3]  # fmt: skip
    assert tension == pytest.approx(m_p * G, rel=1e-9)
    step = 1e-6
    jac = np.column_stack([(qdd(theta + step, delta)[1:] - qdd(theta - step, delta)[1:]),
                           (qdd(theta, delta + step)[1:] - qdd(theta, delta - step)[1:])])
    jac /= 2 * step
    # (θ, δ) are not orthonormal on the sphere: the metric diag(1, cos²θ) makes the
    # stiffness symmetric; the eigenvalues of the linearisation are −G/l twice
    eig = np.sort(np.linalg.eigvals(jac).real)
    np.testing.assert_allclose(eig, [-G / l_rope, -G / l_rope], rtol=1e-6)
    # and the still-base pendulum frequency √(g/l) is clearly not it
    assert abs(math.sqrt(G / l_rope) - math.sqrt(g / l_rope)) > 1e-2


# ---------------------------------------------------------------------------------------
# work–energy balance in the inertial frame with the base in all six motions
# ---------------------------------------------------------------------------------------
def _inertial_functions():  # type: ignore[no-untyped-def]
    """Lambdified inertial position, velocity and acceleration of trolley and payload and
    the rope direction, as functions of the state, the motion and ÿ, θ̈, δ̈."""
    chain = {**derivation._CHAIN, **_INERTIAL}
    dd = derivation._ddt
    p_t = _to_inertial(derivation.trolley_position_expr())
    p_p = _to_inertial(derivation.payload_position_expr())
    v_t, v_p = p_t.applyfunc(lambda e: dd(e, chain)), p_p.applyfunc(lambda e: dd(e, chain))
    a_t = v_t.applyfunc(lambda e: dd(e, chain))
    u = _RZ * derivation.rope_direction_expr()
    names = ("y", "theta", "delta", "y_dot", "theta_dot", "delta_dot", "y_ddot", "z", "z_dot",
             "z_ddot", "phi", "phi_dot", "phi_ddot", "psi", "psi_dot", "psi_ddot", "l",
             "l_dot", "l_ddot", "h", "x", "chi_dot", "chi_ddot")
    args = [S[n] for n in names] + [X, X_dot, X_ddot, Y, Y_dot, Y_ddot, chi]
    exprs = [list(e) for e in (p_t, p_p, v_t, v_p, a_t, u)]
    return names, sp.lambdify(args, exprs, modules="math")


def _harmonic(a: float, w: float, p: float):  # type: ignore[no-untyped-def]
    def f(t: float) -> tuple[float, float, float]:
        s, c = math.sin(w * t + p), math.cos(w * t + p)
        return a * s, a * w * c, -a * w * w * s

    return f


def test_work_energy_balance_in_the_inertial_frame_with_all_six_motions() -> None:
    """E(t) − E(0) = ∫ P dt for the inertial energy E = Σ ½ m|v|² + m g Z of trolley and
    payload with the base in all six motions, a hoisted rope and a trolley force: P is the
    power of the crane on the trolley (rail reaction and f_y: m_t(a_t + g e_z) − T u, the
    rail moving) minus the hoist's T·l̇. The residual of fixed-step RK4 falls at the
    integrator's order (≈ 2⁴ per halving of the step)."""
    names, kin = _inertial_functions()
    params = CraneParameters(trolley_mass=6.0, payload_mass=3.0, crane_height=1.5,
                             gantry_position=0.3)  # fmt: skip
    channels = {"heave": _harmonic(0.3, 0.9, 0.1), "roll": _harmonic(0.06, 1.1, 0.4),
                "pitch": _harmonic(0.04, 0.7, 1.0), "surge": _harmonic(0.8, 0.6, 0.2),
                "sway": _harmonic(0.9, 0.8, -0.5), "yaw": _harmonic(0.3, 0.5, 0.7)}
    hoist = _harmonic(0.2, 0.6, 0.2)

    def ship_at(t: float) -> ShipKinematics:
        kw = {}
        for name, f in channels.items():
            kw[name], kw[f"{name}_dot"], kw[f"{name}_ddot"] = f(t)
        return ShipKinematics(**kw)

    def rope_at(t: float) -> RopeKinematics:
        a, ad, add = hoist(t)
        return RopeKinematics(1.2 + a, ad, add)

    def force_at(t: float) -> float:
        return 8.0 * math.sin(1.3 * t)

    def values(t: float, s: np.ndarray, qdd: np.ndarray) -> dict[str, float]:
        k, r = ship_at(t), rope_at(t)
        return {"y": s[0], "theta": s[1], "delta": s[2], "y_dot": s[3], "theta_dot": s[4],
                "delta_dot": s[5], "y_ddot": qdd[0], "z": k.heave, "z_dot": k.heave_dot,
                "z_ddot": k.heave_ddot, "phi": k.roll, "phi_dot": k.roll_dot,
                "phi_ddot": k.roll_ddot, "psi": k.pitch, "psi_dot": k.pitch_dot,
                "psi_ddot": k.pitch_ddot, "l": r.length, "l_dot": r.length_dot,
                "l_ddot": r.length_ddot, "h": params.crane_height,
                "x": params.gantry_position, "chi_dot": k.yaw_dot, "chi_ddot": k.yaw_ddot,
                "_base": (k.surge, k.surge_dot, k.surge_ddot, k.sway, k.sway_dot, k.sway_ddot,
                          k.yaw)}  # fmt: skip

    def evaluate(t: float, s: np.ndarray) -> tuple[np.ndarray, float, float]:
        qdd = model.generalized_accelerations(s[:6], ship_at(t), rope_at(t), force_at(t),
                                              params)  # fmt: skip
        v = values(t, s, qdd)
        p_t, p_p, v_t, v_p, a_t, u = (np.asarray(a, dtype=float).ravel() for a in
                                      kin(*(v[n] for n in names), *v["_base"]))
        m_t, m_p, g = params.trolley_mass, params.payload_mass, params.gravity
        ez = np.array([0.0, 0.0, 1.0])
        energy = (0.5 * m_t * v_t @ v_t + 0.5 * m_p * v_p @ v_p
                  + g * (m_t * p_t[2] + m_p * p_p[2]))  # fmt: skip
        ship = ship_at(t)
        tension = (gen.rope_tension(s[0], s[1], s[2], s[3], s[4], s[5], qdd[0],
                                    ship.heave_ddot, ship.roll, ship.roll_dot,
                                    ship.roll_ddot, ship.pitch, ship.pitch_dot,
                                    ship.pitch_ddot, v["l"], v["l_ddot"], m_p, g,
                                    params.crane_height, params.gantry_position)
                   + gen.base_rope_tension(params.gantry_position, s[0], s[1], s[2], 0.0,
                                           s[3], s[4], s[5], ship.roll, ship.roll_dot,
                                           ship.pitch, ship.pitch_dot, v["l"], v["l_dot"],
                                           *model.base_motion_args(ship), m_p,
                                           params.crane_height))  # fmt: skip
        power = (m_t * (a_t + g * ez) - tension * u) @ v_t - tension * v["l_dot"]
        return np.array([*s[3:6], *qdd, power]), energy, tension

    def residual(dt: float, t_end: float = 3.0) -> tuple[float, float]:
        s = np.array([0.1, 0.2, -0.15, 0.0, 0.1, 0.2, 0.0])
        _, e0, _ = evaluate(0.0, s)
        t, spread = 0.0, 0.0
        for _ in range(round(t_end / dt)):
            k1, e, _ = evaluate(t, s)
            spread = max(spread, abs(e - e0))
            k2, _, _ = evaluate(t + dt / 2, s + dt / 2 * k1)
            k3, _, _ = evaluate(t + dt / 2, s + dt / 2 * k2)
            k4, _, _ = evaluate(t + dt, s + dt * k3)
            s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += dt
        _, e1, _ = evaluate(t, s)
        return abs(e1 - e0 - s[6]), spread

    coarse, spread = residual(0.04)
    fine, _ = residual(0.02)
    assert spread > 10.0  # the base does substantial work on the crane
    assert fine < 1e-5 * spread
    assert coarse / fine > 10.0, (coarse, fine)


# ---------------------------------------------------------------------------------------
# through the loop: mode selection, compiled == interpreted
# ---------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class _SixMotion:
    """A test motion: harmonic roll plus the given harmonic surge, sway and yaw."""

    surge: float = 0.0
    sway: float = 0.0
    yaw: float = 0.0

    def kinematics(self, t: float | np.ndarray) -> ShipKinematics:
        tt = np.asarray(t, dtype=float)
        kw: dict[str, np.ndarray] = {}
        for name, amp, w, p in (("roll", 0.05, 1.1, 0.0), ("heave", 0.2, 0.8, 0.3),
                                ("surge", self.surge, 0.7, 0.5), ("sway", self.sway, 0.9, 1.0),
                                ("yaw", self.yaw, 0.6, -0.4)):  # fmt: skip
            s, c = np.sin(w * tt + p), np.cos(w * tt + p)
            kw[name], kw[f"{name}_dot"], kw[f"{name}_ddot"] = amp * s, amp * w * c, -amp * w * w * s
        return ShipKinematics(**kw)


def test_a_harmonic_surge_sway_or_yaw_goes_the_grid_path() -> None:
    """The kernel's harmonic source has heave, roll and pitch channels only."""
    from seacrane.loop.simulate import _kernel_harmonic

    class Harmonic:
        def __init__(self, **amplitudes: float) -> None:
            self.amplitudes = amplitudes

        def channels(self) -> dict[str, tuple[float, float, float]]:
            return {n: (a, 1.0, 0.0) for n, a in self.amplitudes.items()}

    assert _kernel_harmonic(Harmonic(heave=0.1, roll=0.05, pitch=0.02))
    assert _kernel_harmonic(Harmonic(heave=0.1, roll=0.05, pitch=0.0, surge=0.0, yaw=0.0))
    assert not _kernel_harmonic(Harmonic(heave=0.1, roll=0.05, pitch=0.0, sway=0.3))
    other = Harmonic(heave=0.1, roll=0.05, pitch=0.0)
    other.yaw_amplitude = 0.02  # type: ignore[attr-defined]
    assert not _kernel_harmonic(other)


def _mode(sc) -> int:  # type: ignore[no-untyped-def]
    return int(prepare(sc).rp[RunParam.MODE])


def test_mode_selection_keeps_the_planar_model_only_where_it_is_exact() -> None:
    fig5 = load_scenario("fig5").with_simulation(duration=2.0)
    assert _mode(fig5) == Mode.PLANAR
    assert _mode(dataclasses.replace(fig5, ship=_SixMotion())) == Mode.PLANAR
    assert _mode(dataclasses.replace(fig5, ship=_SixMotion(sway=0.5))) == Mode.PLANAR
    assert _mode(dataclasses.replace(fig5, ship=_SixMotion(surge=0.5))) == Mode.FULL
    assert _mode(dataclasses.replace(fig5, ship=_SixMotion(yaw=0.05))) == Mode.FULL


@pytest.mark.parametrize(("sid", "motion"), [
    ("fig5", _SixMotion(surge=0.6, sway=0.8, yaw=0.05)),
    ("fig5", _SixMotion(sway=0.8)),
    ("harmonic-3d", _SixMotion(surge=0.6, sway=0.8, yaw=0.05)),
])  # fmt: skip
def test_six_motion_runs_compiled_equal_interpreted(sid: str, motion: _SixMotion) -> None:
    sc = dataclasses.replace(load_scenario(sid).with_simulation(duration=2.0), ship=motion)
    a, b = simulate(sc, engine="compiled"), simulate(sc, engine="interpreted")
    assert a.status == b.status == "ok"
    ma, mb = compute_all(a), compute_all(b)
    for k, v in ma.items():
        assert (math.isnan(v) and math.isnan(mb[k])) or abs(v - mb[k]) <= 1e-12 * max(
            abs(v), 1e-300), (k, v, mb[k])
    for name in ("sway_theta", "sway_delta", "trolley_y", "rope_tension"):
        np.testing.assert_allclose(a[name], b[name], rtol=0, atol=1e-12, err_msg=name)
    # the base's motion moves the payload: not the run without it
    still = simulate(dataclasses.replace(sc, ship=_SixMotion()), engine="compiled")
    assert np.max(np.abs(a["sway_theta"] - still["sway_theta"])) > 1e-3
