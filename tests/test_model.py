"""Tests of the derived crane-on-ship model (`seacrane.plant.model`, generated code)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted
from seacrane.plant import _model_generated as gen
from seacrane.plant import derivation, model
from seacrane.plant.model import CraneParameters, RopeKinematics, StateIndex
from seacrane.plant.ship import ShipKinematics

PARAMS = CraneParameters(
    trolley_mass=12.0, payload_mass=7.0, crane_height=1.8, gantry_position=0.4, gravity=9.81
)
RTOL_ODE = 1e-12


def _random_args(rng: np.random.Generator) -> dict[str, float]:
    """Random values for every argument of mass_matrix_and_forcing (a generic 3-D state)."""
    u = rng.uniform
    return {
        "y": u(-2, 2), "theta": u(-1.2, 1.2), "delta": u(-1.2, 1.2),
        "y_dot": u(-1, 1), "theta_dot": u(-1, 1), "delta_dot": u(-1, 1),
        "z_ddot": u(-2, 2), "phi": u(-0.5, 0.5), "phi_dot": u(-0.5, 0.5),
        "phi_ddot": u(-1, 1), "psi": u(-0.5, 0.5), "psi_dot": u(-0.5, 0.5),
        "psi_ddot": u(-1, 1), "l": u(0.5, 3), "l_dot": u(-0.5, 0.5), "l_ddot": u(-1, 1),
        "f_y": u(-50, 50), "m_t": u(1, 20), "m_p": u(1, 20), "g": 9.81, "h": u(0.5, 3),
        "x": u(-1, 1),
    }  # fmt: skip


# ---------------------------------------------------------------------------------------
# generated code == symbolic model
# ---------------------------------------------------------------------------------------
def test_generated_mass_matrix_and_forcing_equal_symbolic_model() -> None:
    d = derivation.derive()
    syms = [derivation.SYMBOLS[n] for n in derivation.MASS_FORCING_ARGS]
    mass = d.mass_matrix
    exprs = [mass[0, 0], mass[0, 1], mass[0, 2], mass[1, 1], mass[1, 2], mass[2, 2],
             *d.forcing]  # fmt: skip
    f = sp.lambdify(syms, exprs, modules="math")
    # the full (not the upper-triangle) symbolic matrix is symmetric
    assert all(sp.simplify(mass[i, j] - mass[j, i]) == 0 for i in range(3) for j in range(3))
    rng = np.random.default_rng(20240611)
    for _ in range(50):
        a = _random_args(rng)
        got = gen.mass_matrix_and_forcing(*(a[n] for n in derivation.MASS_FORCING_ARGS))
        want = f(*(a[n] for n in derivation.MASS_FORCING_ARGS))
        np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-10)


def test_generated_energies_and_positions_equal_symbolic_model() -> None:
    d = derivation.derive()
    sym = derivation.SYMBOLS
    e_args = [sym[n] for n in derivation.ENERGY_ARGS]
    t_args = [sym[n] for n in derivation.TIME_PARTIAL_ARGS]
    energy = sp.lambdify(e_args, d.kinetic + d.potential, modules="math")
    jacobi = sp.lambdify(e_args, d.jacobi, modules="math")
    partial = sp.lambdify(t_args, d.lagrangian_time_partial, modules="math")
    payload = sp.lambdify([sym[n] for n in derivation.PAYLOAD_ARGS],
                          list(derivation.payload_position_expr()), modules="math")  # fmt: skip
    rng = np.random.default_rng(7)
    for _ in range(50):
        a = _random_args(rng)
        a["z"], a["z_dot"] = rng.uniform(-1, 1), rng.uniform(-1, 1)
        ea = [a[n] for n in derivation.ENERGY_ARGS]
        ta = [a[n] for n in derivation.TIME_PARTIAL_ARGS]
        pa = [a[n] for n in derivation.PAYLOAD_ARGS]
        assert gen.energy(*ea) == pytest.approx(energy(*ea), rel=1e-10, abs=1e-10)
        assert gen.jacobi_energy(*ea) == pytest.approx(jacobi(*ea), rel=1e-10, abs=1e-10)
        assert gen.lagrangian_time_partial(*ta) == pytest.approx(partial(*ta), rel=1e-10,
                                                                 abs=1e-10)  # fmt: skip
        np.testing.assert_allclose(gen.payload_position(*pa), payload(*pa), rtol=1e-12,
                                   atol=1e-12)  # fmt: skip


def test_scalar_solver_matches_linear_solve_and_reduced_dynamics() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        a = _random_args(rng)
        args = [a[n] for n in derivation.MASS_FORCING_ARGS]
        m = gen.mass_matrix_and_forcing(*args)
        M = np.array([[m[0], m[1], m[2]], [m[1], m[3], m[4]], [m[2], m[4], m[5]]])
        want = np.linalg.solve(M, m[6:])
        got = model.accelerations_scalar(*args)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)
        no_force = [a[n] for n in derivation.MASS_FORCING_ARGS if n != "f_y"]
        m11, w11 = model.reduced_trolley_dynamics(*no_force)
        assert m11 >= a["m_t"] * (1 - 1e-12)
        assert (a["f_y"] - w11) / m11 == pytest.approx(got[0], rel=1e-9, abs=1e-9)


def test_generalized_accelerations_wraps_scalar_path() -> None:
    state = [0.2, 0.3, -0.25, 0.1, -0.4, 0.3]
    ship = ShipKinematics(heave=0.1, heave_dot=0.2, heave_ddot=-0.3, roll=0.05,
                          roll_dot=0.1, roll_ddot=-0.2, pitch=0.02, pitch_dot=-0.05,
                          pitch_ddot=0.1)  # fmt: skip
    rope = RopeKinematics(1.5, 0.1, -0.2)
    got = model.generalized_accelerations(state, ship, rope, 12.0, PARAMS)
    want = model.accelerations_scalar(*state, -0.3, 0.05, 0.1, -0.2, 0.02, -0.05, 0.1,
                                      1.5, 0.1, -0.2, 12.0, *PARAMS.args)  # fmt: skip
    assert got.shape == (3,)
    np.testing.assert_array_equal(got, want)
    M, F = model.mass_matrix_and_forcing(state, ship, rope, 12.0, PARAMS)
    np.testing.assert_allclose(M, M.T)
    np.testing.assert_allclose(M @ got, F, rtol=1e-12, atol=1e-10)
    with pytest.raises(ValueError, match="state"):
        model.generalized_accelerations(state[:5], ship, rope, 0.0, PARAMS)


def test_state_names_and_indices_agree() -> None:
    assert [i.value for i in StateIndex] == list(range(6))
    assert len(model.STATE_NAMES) == 6
    for idx, name in zip(StateIndex, model.STATE_NAMES, strict=True):
        assert idx.name.lower() == name


# ---------------------------------------------------------------------------------------
# energy
# ---------------------------------------------------------------------------------------
def _rhs(
    ship_at, rope_at, force_at, params: CraneParameters, with_power: bool = False
):  # type: ignore[no-untyped-def]
    m_t, m_p, g, h, x = params.args

    def rhs(t: float, s: np.ndarray) -> list[float]:
        k, r, f = ship_at(t), rope_at(t), force_at(t)
        acc = model.accelerations_scalar(
            s[0], s[1], s[2], s[3], s[4], s[5], k.heave_ddot, k.roll, k.roll_dot,
            k.roll_ddot, k.pitch, k.pitch_dot, k.pitch_ddot, r.length, r.length_dot,
            r.length_ddot, f, m_t, m_p, g, h, x,
        )  # fmt: skip
        out = [s[3], s[4], s[5], *acc]
        if with_power:
            out.append(model.jacobi_energy_rate(s[:6], k, r, f, params))
        return out

    return rhs


def test_energy_conserved_free_swing_still_ship() -> None:
    still = ShipKinematics()
    rope = RopeKinematics(1.3)
    s0 = np.array([0.1, 0.3, 0.3, 0.2, -0.5, 0.4])
    rhs = _rhs(lambda t: still, lambda t: rope, lambda t: 0.0, PARAMS)
    sol = solve_ivp(rhs, (0.0, 10.0), s0, method="DOP853", rtol=RTOL_ODE, atol=RTOL_ODE,
                    dense_output=False, t_eval=np.linspace(0, 10, 101))  # fmt: skip
    assert sol.success
    energies = np.array([model.mechanical_energy(s, still, rope, PARAMS) for s in sol.y.T])
    jac = np.array([model.jacobi_energy(s, still, rope, PARAMS) for s in sol.y.T])
    np.testing.assert_allclose(jac, energies, rtol=1e-13, atol=1e-12)
    kinetic0 = energies[0] - model.mechanical_energy(
        np.r_[s0[:3], 0, 0, 0], still, rope, PARAMS
    )
    assert kinetic0 > 1.0  # genuinely moving
    # the motion is 3-D and far from linear
    assert np.ptp(sol.y[1]) > 0.5 and np.ptp(sol.y[2]) > 0.5 and np.ptp(sol.y[0]) > 0.1
    # relative to the total energy and, stricter, to the kinetic energy (V has an offset)
    drift = np.max(np.abs(energies - energies[0]))
    assert drift / abs(energies[0]) < 1e-9, drift
    assert drift / kinetic0 < 1e-9, drift


def _harmonic(a: float, w: float, p: float) -> tuple:  # type: ignore[type-arg]
    def f(t: float) -> tuple[float, float, float]:
        s, c = math.sin(w * t + p), math.cos(w * t + p)
        return a * s, a * w * c, -a * w * w * s

    return f


def test_work_energy_with_ship_motion_hoisting_and_force() -> None:
    roll, pitch, heave = _harmonic(0.08, 1.1, 0.3), _harmonic(0.04, 0.7, 1.0), _harmonic(
        0.5, 0.9, -0.4
    )
    hoist = _harmonic(0.3, 0.6, 0.2)

    def ship_at(t: float) -> ShipKinematics:
        (r, rd, rdd), (p, pd, pdd), (z, zd, zdd) = roll(t), pitch(t), heave(t)
        return ShipKinematics(heave=z, heave_dot=zd, heave_ddot=zdd, roll=r, roll_dot=rd,
                              roll_ddot=rdd, pitch=p, pitch_dot=pd, pitch_ddot=pdd)  # fmt: skip

    def rope_at(t: float) -> RopeKinematics:
        a, ad, add = hoist(t)
        return RopeKinematics(1.4 + a, ad, add)

    def force_at(t: float) -> float:
        return 25.0 * math.sin(1.7 * t) - 5.0

    s0 = np.array([0.1, 0.25, -0.2, 0.0, 0.3, -0.2, 0.0])
    rhs = _rhs(ship_at, rope_at, force_at, PARAMS, with_power=True)
    sol = solve_ivp(rhs, (0.0, 10.0), s0, method="DOP853", rtol=RTOL_ODE, atol=RTOL_ODE,
                    t_eval=np.linspace(0, 10, 41))  # fmt: skip
    assert sol.success
    h = np.array([model.jacobi_energy(s[:6], ship_at(t), rope_at(t), PARAMS)
                  for t, s in zip(sol.t, sol.y.T, strict=True)])  # fmt: skip
    work = sol.y[6]
    scale = np.max(np.abs(h - h[0]))
    assert scale > 10.0  # the ship, rope and force do substantial work
    np.testing.assert_allclose(h - h[0], work, rtol=0, atol=1e-9 * scale)
    # T + V alone is not conserved, and not balanced by f·ẏ alone: the ship does work
    e = np.array([model.mechanical_energy(s[:6], ship_at(t), rope_at(t), PARAMS)
                  for t, s in zip(sol.t, sol.y.T, strict=True)])  # fmt: skip
    assert np.max(np.abs(e - e[0] - work)) > 1e-3 * scale


# ---------------------------------------------------------------------------------------
# physical sanity
# ---------------------------------------------------------------------------------------
def _measured_period(index: int, s0: np.ndarray, l_rope: float, params: CraneParameters,
                     t_end: float) -> float:  # fmt: skip
    still = ShipKinematics()
    rope = RopeKinematics(l_rope)
    rhs = _rhs(lambda t: still, lambda t: rope, lambda t: 0.0, params)

    def upward(t: float, s: np.ndarray) -> float:
        return s[index]

    upward.direction = 1.0  # type: ignore[attr-defined]
    sol = solve_ivp(rhs, (0.0, t_end), s0, method="DOP853", rtol=1e-12, atol=1e-14,
                    events=upward)  # fmt: skip
    crossings = sol.t_events[0]
    assert len(crossings) >= 3
    return float(np.mean(np.diff(crossings)))


def test_small_angle_pendulum_frequency_with_free_trolley() -> None:
    l_rope = 1.2
    m_t, m_p, g = PARAMS.trolley_mass, PARAMS.payload_mass, PARAMS.gravity
    omega = math.sqrt(g / l_rope * (1 + m_p / m_t))
    period = _measured_period(1, np.array([0.0, 1e-3, 0, 0, 0, 0]), l_rope, PARAMS, 12.0)
    assert period == pytest.approx(2 * math.pi / omega, rel=1e-5)
    # the bare pendulum frequency would be clearly wrong
    assert abs(period - 2 * math.pi * math.sqrt(l_rope / g)) > 1e-2
    # the lateral sway δ does not couple to the trolley on an upright ship: √(g/l)
    period_d = _measured_period(2, np.array([0.0, 0, 1e-3, 0, 0, 0]), l_rope, PARAMS, 12.0)
    assert period_d == pytest.approx(2 * math.pi * math.sqrt(l_rope / g), rel=1e-5)


def test_tilted_still_ship_trolley_accelerates_downhill() -> None:
    phi = 0.05  # +y_s side lifted
    ship = ShipKinematics(roll=phi)
    rope = RopeKinematics(1.5)
    acc = model.generalized_accelerations([0.3, 0.0, 0.0, 0, 0, 0], ship, rope, 0.0, PARAMS)
    m_t, m_p, g = PARAMS.trolley_mass, PARAMS.payload_mass, PARAMS.gravity
    want = -(m_t + m_p) * g * math.sin(phi) / (m_t + m_p * math.sin(phi) ** 2)
    assert acc[0] < 0.0
    assert acc[0] == pytest.approx(want, rel=1e-12)
    # the payload, hanging vertically, lags behind: θ̈ = −C ÿ / l > 0 (C = cos φ)
    assert acc[1] == pytest.approx(-math.cos(phi) * acc[0] / 1.5, rel=1e-12)
    assert acc[2] == 0.0
    # and the opposite tilt sends it the other way
    acc_neg = model.generalized_accelerations(
        [0.3, 0.0, 0.0, 0, 0, 0], ShipKinematics(roll=-phi), rope, 0.0, PARAMS
    )
    assert acc_neg[0] == pytest.approx(-acc[0], rel=1e-12)


def test_hanging_payload_on_still_ship_is_an_equilibrium() -> None:
    acc = model.generalized_accelerations(
        [0.7, 0.0, 0.0, 0, 0, 0], ShipKinematics(), RopeKinematics(2.0), 0.0, PARAMS
    )
    np.testing.assert_allclose(acc, 0.0, atol=1e-15)
    # a force accelerates the whole crane: ÿ = f / m_t at θ = 0 (payload initially at rest)
    acc = model.generalized_accelerations(
        [0.7, 0.0, 0.0, 0, 0, 0], ShipKinematics(), RopeKinematics(2.0), 10.0, PARAMS
    )
    assert acc[0] == pytest.approx(10.0 / PARAMS.trolley_mass, rel=1e-12)


def test_positions_geometry_and_trajectory_eq4() -> None:
    rng = np.random.default_rng(11)
    n = 20
    y, th, de = rng.uniform(-2, 2, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    phi, psi, z, l_rope = (rng.uniform(-0.3, 0.3, n), rng.uniform(-0.3, 0.3, n),
                           rng.uniform(-1, 1, n), rng.uniform(0.5, 3, n))  # fmt: skip
    pt = np.array(model.trolley_position(y, phi, psi, z, PARAMS))
    pp = np.array(model.payload_position(y, th, de, phi, psi, z, l_rope, PARAMS))
    assert pt.shape == (3, n)
    np.testing.assert_allclose(np.linalg.norm(pp - pt, axis=0), l_rope, rtol=1e-12)
    # scalar call gives floats and agrees with the array call
    scalar = model.payload_position(y[0], th[0], de[0], phi[0], psi[0], z[0], l_rope[0],
                                    PARAMS)  # fmt: skip
    assert all(isinstance(v, float) for v in scalar)
    np.testing.assert_allclose(scalar, pp[:, 0], rtol=1e-15)
    # eq. (4): y_d = (Y_d + h sin φ)/cos φ keeps the trolley (and a vertical rope's
    # payload) at Y = Y_d in the reference frame (pure roll)
    y_target, h = 0.5, PARAMS.crane_height
    roll = np.linspace(-0.2, 0.2, 9)
    y_d = (y_target + h * np.sin(roll)) / np.cos(roll)
    _, yy, _ = model.payload_position(y_d, 0.0, 0.0, roll, 0.0, 0.0, 1.0, PARAMS)
    np.testing.assert_allclose(yy, y_target, atol=1e-12)
    # a positive roll lifts the +y_s side: a trolley at y > 0 rises
    _, _, z_up = model.trolley_position(1.0, 0.1, 0.0, 0.0, PARAMS)
    _, _, z_level = model.trolley_position(1.0, 0.0, 0.0, 0.0, PARAMS)
    assert z_up > z_level


# ---------------------------------------------------------------------------------------
# eq. (9)
# ---------------------------------------------------------------------------------------
def _paper_form(corrected: bool):  # type: ignore[no-untyped-def]
    c1, c2, _ = derivation.printed_coefficients(corrected=corrected)
    sym = derivation.SYMBOLS
    big_c = (sp.sin(sym["phi"]) * sp.sin(sym["theta"]) * sp.cos(sym["delta"] - sym["psi"])
             + sp.cos(sym["phi"]) * sp.cos(sym["theta"]))  # fmt: skip
    m11 = (sym["m_t"] + sym["m_p"]) - sym["m_p"] * big_c**2
    w11 = c1 - c2 * big_c
    names = [n for n in derivation.MASS_FORCING_ARGS if n != "f_y"]
    return names, sp.lambdify([sym[n] for n in names], [m11, w11], modules="math")


@pytest.mark.parametrize("common", [0.0, 0.17, -0.3])
def test_reduced_dynamics_equals_paper_form_when_delta_equals_psi(common: float) -> None:
    names, paper = _paper_form(corrected=True)
    rng = np.random.default_rng(5)
    for _ in range(20):
        a = _random_args(rng)
        a["delta"] = a["psi"] = common  # sin(δ − ψ) = 0, ψ̇, ψ̈ still arbitrary
        args = [a[n] for n in names]
        m11, w11 = model.reduced_trolley_dynamics(*args)
        pm11, pw11 = paper(*args)
        assert m11 == pytest.approx(pm11, rel=1e-12)
        assert w11 == pytest.approx(pw11, rel=1e-10, abs=1e-10)


def test_reduced_dynamics_differs_from_paper_form_otherwise() -> None:
    names, paper = _paper_form(corrected=True)
    names_p, printed = _paper_form(corrected=False)
    rng = np.random.default_rng(6)
    a = _random_args(rng)
    a["delta"], a["psi"] = 0.4, -0.1
    args = [a[n] for n in names]
    m11, w11 = model.reduced_trolley_dynamics(*args)
    pm11, pw11 = paper(*args)
    assert m11 < pm11 - 1e-3  # eliminating δ̈ too lowers the effective mass
    assert abs(w11 - pw11) > 1e-3
    # and the uncorrected print is wrong even in the nominal case δ = ψ = 0
    a["delta"] = a["psi"] = 0.0
    args = [a[n] for n in names]
    _, w11 = model.reduced_trolley_dynamics(*args)
    _, pw11_printed = printed(*args)
    assert abs(w11 - pw11_printed) > 1e-3


# ---------------------------------------------------------------------------------------
# validation
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"trolley_mass": -1.0}, "crane.trolley_mass"),
        ({"payload_mass": -1.0}, "crane.payload_mass"),
        ({"payload_mass": 0.0}, "crane.payload_mass"),
        ({"crane_height": 0.0}, "crane.crane_height"),
        ({"gantry_position": float("nan")}, "crane.gantry_position"),
        ({"gravity": 0.0}, "crane.gravity"),
        ({"trolley_mass": "heavy"}, "crane.trolley_mass"),
    ],
)
def test_crane_parameters_validation(kwargs: dict, field: str) -> None:  # type: ignore[type-arg]
    base = {"trolley_mass": 10.0, "payload_mass": 5.0, "crane_height": 2.0}
    base.update(kwargs)
    with pytest.raises(SeacraneInputError, match=f"^{field}: must be"):
        CraneParameters(**base)


def test_crane_parameters_valid_and_frozen() -> None:
    p = CraneParameters(10, 5, 2)
    assert p.args == (10.0, 5.0, 9.81, 2.0, 0.0)
    assert isinstance(p.trolley_mass, float)
    with pytest.raises(AttributeError):
        p.payload_mass = 1.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("args", "field"),
    [((0.0,), "rope.length"), ((-1.0,), "rope.length"), ((1.0, math.inf), "rope.length_dot"),
     ((1.0, 0.0, math.nan), "rope.length_ddot")],
)  # fmt: skip
def test_rope_kinematics_validation(args: tuple, field: str) -> None:  # type: ignore[type-arg]
    with pytest.raises(SeacraneInputError, match=f"^{field}: must be"):
        RopeKinematics(*args)


def _smooth_motion(rng: np.random.Generator):
    """Random smooth q(t), ship(t), l(t) (sums of sines) and their exact derivatives."""
    def channel(scale: float):
        a, w, p = rng.uniform(0.2, 1.0, 3) * scale, rng.uniform(0.5, 2.0, 3), rng.uniform(0, 6, 3)
        return (lambda t: float(np.sum(a * np.sin(w * t + p))),
                lambda t: float(np.sum(a * w * np.cos(w * t + p))),
                lambda t: float(np.sum(-a * w * w * np.sin(w * t + p))))
    return {name: channel(s) for name, s in (("y", 0.5), ("theta", 0.3), ("delta", 0.3),
                                              ("z", 0.2), ("phi", 0.05), ("psi", 0.05),
                                              ("l", 0.1))}


@pytest.mark.parametrize("seed", range(5))
def test_rope_tension_is_the_payload_equation_of_motion(seed: int) -> None:
    """T from the generated code equals −m_p u·(p̈_p + g e_z) with p̈_p by central
    differences of the generated payload position along a random smooth 3-D motion
    (hoisting included): an independent check of the symbolic second derivative."""
    rng = np.random.default_rng(seed)
    mo = _smooth_motion(rng)
    h_, x_, m_p, g = 1.8, 0.4, 7.0, 9.81

    def pos(t: float) -> np.ndarray:
        return np.array(gen.payload_position(mo["y"][0](t), mo["theta"][0](t),
                                             mo["delta"][0](t), mo["phi"][0](t),
                                             mo["psi"][0](t), mo["z"][0](t),
                                             1.0 + mo["l"][0](t), h_, x_))

    for t in rng.uniform(0, 10, 4):
        step = 1e-4
        acc = (pos(t + step) - 2 * pos(t) + pos(t - step)) / step**2
        th, de = mo["theta"][0](t), mo["delta"][0](t)
        u = np.array([-math.cos(th) * math.sin(de), math.sin(th), -math.cos(th) * math.cos(de)])
        expected = -m_p * (u @ acc + g * u[2])
        v = {k: tuple(f(t) for f in fs) for k, fs in mo.items()}
        got = gen.rope_tension(v["y"][0], th, de, v["y"][1], v["theta"][1], v["delta"][1],
                               v["y"][2], v["z"][2], v["phi"][0], v["phi"][1], v["phi"][2],
                               v["psi"][0], v["psi"][1], v["psi"][2], 1.0 + v["l"][0],
                               v["l"][2], m_p, g, h_, x_)
        assert got == pytest.approx(expected, rel=1e-5, abs=1e-5)


def test_planar_rope_tension_equals_the_full_one_and_is_static_at_rest() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        y, th, yd, thd, ydd = rng.uniform(-1, 1, 5)
        zdd, phi, phid, phidd, l_ = rng.uniform(-0.3, 0.3, 5) + np.array([0, 0, 0, 0, 1.0])
        full = gen.rope_tension(y, th, 0.0, yd, thd, 0.0, ydd, zdd, phi, phid, phidd, 0.0,
                                0.0, 0.0, l_, 0.0, 7.0, 9.81, 1.8, 0.4)
        planar = gen.planar_rope_tension(y, th, yd, thd, ydd, zdd, math.sin(phi),
                                         math.cos(phi), phid, phidd, l_, 7.0, 9.81, 1.8)
        assert planar == pytest.approx(full, rel=1e-12, abs=1e-12)
    hanging = gen.rope_tension(0.3, 0.0, 0.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.7, 0, 7.0,
                               9.81, 1.8, 0.4)
    assert hanging == pytest.approx(7.0 * 9.81, rel=1e-15)
    swinging = gen.rope_tension(0.0, 0.2, 0.0, 0, 0.5, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.7, 0, 7.0,
                                9.81, 1.8, 0.4)  # pendulum on a fixed trolley
    assert swinging == pytest.approx(7.0 * (9.81 * math.cos(0.2) + 0.7 * 0.25), rel=1e-14)


# ---------------------------------------------------------------------------------------
# the gantry model: q = (x, y, θ, δ), hoisting l(t)
# ---------------------------------------------------------------------------------------
def _gantry_args(rng: np.random.Generator) -> dict[str, float]:
    u = rng.uniform
    return {
        "x": u(-1, 1), "y": u(-2, 2), "theta": u(-1.0, 1.0), "delta": u(-1.0, 1.0),
        "x_dot": u(-1, 1), "y_dot": u(-1, 1), "theta_dot": u(-1, 1), "delta_dot": u(-1, 1),
        "z_ddot": u(-2, 2), "phi": u(-0.4, 0.4), "phi_dot": u(-0.5, 0.5),
        "phi_ddot": u(-1, 1), "psi": u(-0.4, 0.4), "psi_dot": u(-0.5, 0.5),
        "psi_ddot": u(-1, 1), "l": u(0.3, 2.0), "l_dot": u(-0.5, 0.5), "l_ddot": u(-1, 1),
        "f_x": u(-50, 50), "f_y": u(-50, 50), "m_g": u(5, 30), "m_t": u(1, 10),
        "m_p": u(0.5, 8), "g": 9.81, "h": u(0.5, 3),
    }  # fmt: skip


def _gantry_accelerations(a: dict[str, float]) -> tuple[float, float, float, float]:
    out = gen.gantry_mass_matrix_and_forcing(*(a[k] for k in derivation.GANTRY_ARGS))
    return interpreted(model.solve_gantry_mass_matrix)(*out)


def test_gantry_model_with_the_gantry_fixed_is_the_paper_model() -> None:
    rng = np.random.default_rng(11)
    for _ in range(20):
        a = _gantry_args(rng)
        a["x_dot"] = 0.0
        G = gen.gantry_mass_matrix_and_forcing(*(a[k] for k in derivation.GANTRY_ARGS))
        M = gen.mass_matrix_and_forcing(*(a[k] for k in derivation.MASS_FORCING_ARGS))
        g = dict(zip((*derivation.GANTRY_MASS_NAMES, "F1", "F2", "F3", "F4"), G, strict=True))
        want = (g["G22"], g["G23"], g["G24"], g["G33"], g["G34"], g["G44"], g["F2"], g["F3"],
                g["F4"])  # fmt: skip
        np.testing.assert_allclose(want, M, rtol=1e-12, atol=1e-12)
        assert g["G12"] == 0.0 and g["G34"] == 0.0  # x_s ⊥ y_s, ∂u/∂θ ⊥ ∂u/∂δ


@pytest.mark.parametrize("seed", range(4))
def test_gantry_accelerations_equal_newton_euler(seed: int) -> None:
    """Independent of the Lagrangian: Newton's law for the payload (rope tension T along
    −u), for the trolley along its rail y_s and for gantry + trolley along x_s (rail
    reactions are normal to the rails), solved for (ẍ, ÿ, θ̈, δ̈, T)."""
    rng = np.random.default_rng(100 + seed)
    a = _gantry_args(rng)
    S = derivation.SYMBOLS
    chain = derivation._GANTRY_CHAIN
    dd = derivation._ddt
    subs = {S[k]: v for k, v in a.items() if k in S}
    qdd = [S[n] for n in ("x_ddot", "y_ddot", "theta_ddot", "delta_ddot")]

    def acc(p: sp.Matrix) -> tuple[np.ndarray, np.ndarray]:
        """p̈ = a0 + J q̈ at the state: (a0 (3,), J (3, 4))."""
        e = p.applyfunc(lambda c: dd(dd(c, chain), chain)).subs(subs)
        jac = np.array([[float(sp.diff(e[i], s)) for s in qdd] for i in range(3)])
        a0 = np.array([float(e[i].subs({s: 0 for s in qdd})) for i in range(3)])
        return a0, jac

    R = np.array(derivation.rotation().subs(subs), dtype=float)
    xs, ys, ez = R[:, 0], R[:, 1], np.array([0.0, 0.0, 1.0])
    u = np.array(derivation.rope_direction_expr().subs(subs), dtype=float).ravel()
    ag0, Jg = acc(derivation.gantry_position_expr())
    at0, Jt = acc(derivation.trolley_position_expr())
    ap0, Jp = acc(derivation.payload_position_expr())
    m_g, m_t, m_p, g = a["m_g"], a["m_t"], a["m_p"], a["g"]
    A = np.zeros((5, 5))
    b = np.zeros(5)
    A[:3, :4] = m_p * Jp  # m_p p̈_p + T u = −m_p g e_z
    A[:3, 4] = u
    b[:3] = -m_p * g * ez - m_p * ap0
    A[3, :4] = m_t * ys @ Jt  # trolley along y_s
    A[3, 4] = -u @ ys
    b[3] = a["f_y"] - m_t * g * (ez @ ys) - m_t * ys @ at0
    A[4, :4] = m_g * xs @ Jg + m_t * xs @ Jt  # gantry + trolley along x_s
    A[4, 4] = -u @ xs
    b[4] = a["f_x"] - (m_g + m_t) * g * (ez @ xs) - xs @ (m_g * ag0 + m_t * at0)
    sol = np.linalg.solve(A, b)
    np.testing.assert_allclose(_gantry_accelerations(a), sol[:4], rtol=1e-9, atol=1e-9)
    solved = {**a, "x_ddot": sol[0], "y_ddot": sol[1]}
    tension = gen.gantry_rope_tension(*(solved[k] for k in derivation.GANTRY_TENSION_ARGS))
    assert tension == pytest.approx(sol[4], rel=1e-9)


def test_gantry_work_energy_balance_with_hoisting_to_the_integrators_order() -> None:
    """h(t) − h(0) = ∫ (−∂L/∂t + f_x ẋ + f_y ẏ) dt along a solution with a moving gantry,
    a hoisted rope l(t), a heaving, rolling and pitching ship and both drive forces; the
    residual of fixed-step RK4 falls by at least ≈ 2⁴ per halving of the step (measured:
    ×36 and ×45 from 0.08 to 0.02 s, then round-off at ~1e-10)."""
    m = {"m_g": 20.0, "m_t": 4.5, "m_p": 1.5, "g": 9.81, "h": 1.0}

    def prescribed(t: float) -> dict[str, float]:
        w = (0.8, 1.25, 0.9, 0.7)
        return {
            "z": 0.02 * math.sin(w[0] * t), "z_dot": 0.02 * w[0] * math.cos(w[0] * t),
            "z_ddot": -0.02 * w[0] ** 2 * math.sin(w[0] * t),
            "phi": 0.05 * math.sin(w[1] * t), "phi_dot": 0.05 * w[1] * math.cos(w[1] * t),
            "phi_ddot": -0.05 * w[1] ** 2 * math.sin(w[1] * t),
            "psi": 0.04 * math.cos(w[2] * t), "psi_dot": -0.04 * w[2] * math.sin(w[2] * t),
            "psi_ddot": -0.04 * w[2] ** 2 * math.cos(w[2] * t),
            "l": 0.7 + 0.2 * math.sin(w[3] * t), "l_dot": 0.2 * w[3] * math.cos(w[3] * t),
            "l_ddot": -0.2 * w[3] ** 2 * math.sin(w[3] * t),
            "f_x": 3.0 * math.sin(t), "f_y": 2.0 * math.cos(1.3 * t),
        }  # fmt: skip

    names = ("x", "y", "theta", "delta", "x_dot", "y_dot", "theta_dot", "delta_dot")

    def rhs(t: float, s: np.ndarray) -> np.ndarray:
        a = {**dict(zip(names, s[:8], strict=True)), **prescribed(t), **m}
        qdd = _gantry_accelerations(a)
        power = (-gen.gantry_lagrangian_time_partial(
            *(a[k] for k in derivation.GANTRY_TIME_PARTIAL_ARGS))
            + a["f_x"] * a["x_dot"] + a["f_y"] * a["y_dot"])  # fmt: skip
        return np.array([*s[4:8], *qdd, power])

    def jacobi(t: float, s: np.ndarray) -> float:
        a = {**dict(zip(names, s[:8], strict=True)), **prescribed(t), **m}
        return gen.gantry_jacobi_energy(*(a[k] for k in derivation.GANTRY_ENERGY_ARGS))

    def residual(dt: float, t_end: float = 4.0) -> float:
        s = np.array([0.1, -0.2, 0.15, -0.1, 0.0, 0.1, 0.0, 0.2, 0.0])
        h0 = jacobi(0.0, s)
        t = 0.0
        for _ in range(round(t_end / dt)):
            k1 = rhs(t, s)
            k2 = rhs(t + dt / 2, s + dt / 2 * k1)
            k3 = rhs(t + dt / 2, s + dt / 2 * k2)
            k4 = rhs(t + dt, s + dt * k3)
            s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += dt
        return abs(jacobi(t, s) - h0 - s[8])

    coarse, fine = residual(0.04), residual(0.02)
    assert fine < 1e-6
    assert coarse / fine > 10.0, (coarse, fine)
