"""The linearised crane and the linearised closed loops of the built-in controllers.

`linearize` differentiates the generated Lagrangian model (`seacrane.plant.model`, the same
M(q) q̈ = F(q, q̇, f) the plant integrates; no second, hand-written model) about the payload
hanging plumb under the trolley on a still ship, by central differences:

* the trolley axis (``axis="trolley"``): state (y, θ, ẏ, θ̇) [m, rad, m/s, rad/s], input
  the trolley force f_y [N], from `planar_accelerations`;
* the gantry axis (``axis="gantry"``): state (x, δ, ẋ, δ̇), input the gantry force f_x
  [N], from the gantry model (`_model_generated.gantry_mass_matrix_and_forcing`, the cart
  mass m_g + m_t); at the equilibrium the two axes are decoupled (docs/controllers.md,
  "The 3-D LQR").

Outputs C = I (every state measured, the rig measures y, θ* and the roll, and the
controllers estimate the rest), D = 0. `LinearPlant.to_control` gives a
`control.StateSpace` when python-control is installed (extra ``control``).

`closed_loop_poles` closes the loop of a built-in controller on the linearised *nominal*
crane (what the controller believes): every built-in law is, about the target with a still
ship, a linear state feedback u = −K·(e, θ, ė, θ̇) (the LQR, PD and ZVD directly; the
(F)SMC inside its boundary layer, where sat(s/λ) = s/λ and κ is K, or for the FSMC the
fuzzy gain at s = ṡ = 0). K comes from the controller's own law (`control_force` is
differentiated, the baselines report theirs); the loop is discretised with the zero-order
hold of the control period (exact, `zoh_discretize`) and its eigenvalues z are reported as
the continuous-equivalent poles p = ln(z)/T_s [rad/s].
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from seacrane.control.baselines import zoh_discretize
from seacrane.control.measurement import NominalModel, pack_nominal
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted
from seacrane.plant import _model_generated as gen
from seacrane.plant.model import CraneParameters, planar_accelerations, solve_gantry_mass_matrix

__all__ = ["LinearPlant", "linearize", "linearize_crane", "state_feedback_gain",
           "closed_loop_poles", "closed_loop_matrix", "fit_warning", "fit_warnings", "format_poles",
           "own_controller_name"]  # fmt: skip

_STEP = 1e-6
"""Central-difference step of the Jacobians (relative to 1 in each state's unit; the model
is smooth, the truncation error is ~1e-12 and the round-off ~1e-10)."""


@dataclass(frozen=True)
class LinearPlant:
    """ẋ = A x + B u, y = C x + D u, with the names of x, u and y.

    Parameters
    ----------
    A, B, C, D : ndarray
        (n, n), (n, m), (p, n), (p, m).
    state_names, input_names, output_names : tuple of str
        Names with their units, e.g. ``"trolley_y [m]"``.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        for name in ("A", "B", "C", "D"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        if not self.output_names:
            object.__setattr__(self, "output_names", self.state_names)

    @property
    def poles(self) -> np.ndarray:
        """Eigenvalues of A [rad/s], sorted by real part."""
        return np.array(sorted(np.linalg.eigvals(self.A), key=lambda p: (p.real, p.imag)))

    def to_control(self) -> Any:
        """The plant as a `control.StateSpace` (python-control, extra ``control``)."""
        try:
            import control
        except ImportError:
            raise SeacraneInputError(
                "linearize: to_control needs python-control (pip install 'seacrane[control]')"
            ) from None
        strip = [n.split(" ")[0] for n in self.state_names]
        return control.ss(self.A, self.B, self.C, self.D, states=strip,
                          inputs=[n.split(" ")[0] for n in self.input_names],
                          outputs=[n.split(" ")[0] for n in self.output_names])  # fmt: skip


def _jacobian(f: Any, n: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """(∂f/∂x, ∂f/∂u) at x = 0, u = 0 by central differences; f(x, u) -> ẋ."""
    x0, u0 = np.zeros(n), np.zeros(m)
    A, B = np.empty((n, n)), np.empty((n, m))
    for j in range(n):
        dx = np.zeros(n)
        dx[j] = _STEP
        A[:, j] = (f(x0 + dx, u0) - f(x0 - dx, u0)) / (2 * _STEP)
    for j in range(m):
        du = np.zeros(m)
        du[j] = _STEP
        B[:, j] = (f(x0, u0 + du) - f(x0, u0 - du)) / (2 * _STEP)
    return A, B


def linearize_crane(crane: CraneParameters, rope_length: float, axis: str = "trolley",
                    force_scale: float | None = None) -> LinearPlant:  # fmt: skip
    """The crane linearised about the hanging payload on a still ship (module docstring).

    Parameters
    ----------
    crane : CraneParameters
        Masses [kg], h [m], g [m/s²].
    rope_length : float
        l [m].
    axis : str
        ``"trolley"`` (y, θ; f_y) or ``"gantry"`` (x, δ; f_x).
    force_scale : float, optional
        The force step of the input derivative [N] (default: the payload's weight, so that
        the step is relative to the forces of the problem).
    """
    mt, mp, g, h = crane.trolley_mass, crane.payload_mass, crane.gravity, crane.crane_height
    fs = mp * g if force_scale is None else force_scale
    planar = interpreted(planar_accelerations)
    solve4 = interpreted(solve_gantry_mass_matrix)
    if axis == "trolley":
        def f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
            y_dd, th_dd, _, _ = planar(x[0], x[1], x[2], x[3], u[0] * fs, 0.0, 0.0, 1.0, 0.0,
                                       0.0, rope_length, mt, mp, g, h)  # fmt: skip
            return np.array([x[2], x[3], y_dd, th_dd])

        names = ("trolley_y [m]", "sway_theta [rad]", "trolley_y_dot [m/s]",
                 "sway_theta_dot [rad/s]")  # fmt: skip
        inputs = ("force [N]",)
    elif axis == "gantry":
        mg = crane.gantry_mass

        def f(x: np.ndarray, u: np.ndarray) -> np.ndarray:
            out = gen.gantry_mass_matrix_and_forcing(
                crane.gantry_position + x[0], 0.0, 0.0, x[1], x[2], 0.0, 0.0, x[3], 0.0, 0.0,
                0.0, 0.0, 0.0, 0.0, 0.0, rope_length, 0.0, 0.0, u[0] * fs, 0.0, mg, mt, mp,
                g, h)  # fmt: skip
            x_dd, _, _, de_dd = solve4(*out)
            return np.array([x[2], x[3], x_dd, de_dd])

        names = ("gantry_x [m]", "sway_delta [rad]", "gantry_x_dot [m/s]",
                 "sway_delta_dot [rad/s]")  # fmt: skip
        inputs = ("force_x [N]",)
    else:
        raise SeacraneInputError(f"linearize: axis must be 'trolley' or 'gantry', got {axis!r}")
    A, B = _jacobian(f, 4, 1)
    return LinearPlant(A, B / fs, np.eye(4), np.zeros((4, 1)), names, inputs)


def linearize(scenario: Any, axis: str = "trolley", nominal: bool = False) -> LinearPlant:
    """The linearised plant of a scenario (duck-typed `seacrane.loop.config.Scenario`):
    its crane and rope (``nominal=True``: the controller's nominal crane), about the payload
    hanging plumb on a still ship; see `linearize_crane`."""
    if nominal:
        return linearize_crane(scenario.nominal.crane, scenario.nominal.rope_length, axis)
    return linearize_crane(scenario.crane, scenario.rope_length, axis)


def state_feedback_gain(controller: Any) -> np.ndarray:
    """K of u = −K·(e, θ, ė, θ̇) [N/m, N/rad, N·s/m, N·s/rad] of a built-in trolley
    controller (`seacrane.control.dispatch.CONTROLLERS`) linearised about the target on a
    still ship (module docstring)."""
    from seacrane.control.protocol import ControllerKind
    from seacrane.control.smc import Switching, control_force

    kind = controller.kind
    if kind in (ControllerKind.LQR, ControllerKind.PD, ControllerKind.ZVD):
        return np.asarray(controller.K, dtype=float)
    if kind is ControllerKind.LQR_3D:  # the trolley axis' gain (K_x is the gantry's)
        return np.asarray(controller.K, dtype=float)
    if kind in (ControllerKind.SLIDING_MODE, ControllerKind.SLIDING_MODE_3D):
        p = controller.params
        if p.fuzzy:
            kappa = _fuzzy_gain_at_zero(p)
        else:
            kappa = p.switching_gain
        nominal: NominalModel = controller.nominal
        packed = pack_nominal(nominal)
        law = interpreted(control_force)
        # sign switching has no linear part: inside a layer of any width it acts as a very
        # stiff sat; take the layer λ = K·T_s (the discrete limit of its chattering)
        saturated = True
        width = (p.saturation_width if p.switching is Switching.SATURATION
                 else kappa * controller.sample_period)

        def u(x: np.ndarray) -> float:
            return float(law(p.k1, p.k2, kappa, saturated, width, packed, 0, 0.0, 0.0, 0.0,
                             x[0], x[2], x[1], x[3], 0.0, 0.0, 0.0, 0.0))  # fmt: skip

        K = np.empty(4)
        for j in range(4):
            dx = np.zeros(4)
            dx[j] = _STEP
            K[j] = -(u(dx) - u(-dx)) / (2 * _STEP)
        return K
    raise SeacraneInputError(f"linearize: no linear form for controller kind {kind!r}")


def _fuzzy_gain_at_zero(params: Any) -> float:
    from seacrane.control.fuzzy import FuzzyGainScheduler, table1_gain_system

    sched = FuzzyGainScheduler(table1_gain_system(params.sliding_range,
                                                  params.sliding_rate_range,
                                                  params.fuzzy_gain_range))  # fmt: skip
    return float(sched(0.0, 0.0))


def closed_loop_matrix(plant: LinearPlant, K: np.ndarray, sample_period: float | None
                       ) -> np.ndarray:  # fmt: skip
    """A_d − B_d K (ZOH at ``sample_period`` [s]) or, for None, the continuous A − B K."""
    K = np.asarray(K, dtype=float).reshape(1, -1)
    if sample_period is None:
        return plant.A - plant.B @ K
    Ad, Bd = zoh_discretize(np.asarray(plant.A), np.asarray(plant.B), sample_period)
    return Ad - Bd @ K


def closed_loop_poles(scenario: Any, name: str, discrete: bool = True) -> np.ndarray:
    """Poles [rad/s] of built-in controller ``name`` (trolley axis) in closed loop with the
    linearised nominal crane, the slowest (largest real part) first.

    ``discrete=True``: the sampled loop (ZOH at the control period), its eigenvalues z as
    p = ln(z)/T_s; ``False``: the continuous loop A − B K.
    """
    from seacrane.control.dispatch import make_controller

    # the 3-D controllers' trolley channel is the planar law (smc-3d: the scenario's own
    # 3-D SMC, whose trolley channel is its SMC)
    ctl = make_controller({"smc-3d": "smc"}.get(name, name), scenario)
    plant = linearize(scenario, "trolley", nominal=True)
    K = state_feedback_gain(ctl)
    ts = scenario.simulation.control_period
    if not discrete:
        eig = np.linalg.eigvals(closed_loop_matrix(plant, K, None))
    else:
        z = np.linalg.eigvals(closed_loop_matrix(plant, K, ts))
        eig = np.array([cmath.log(complex(v)) / ts if v != 0 else complex(-math.inf, 0.0)
                        for v in z])  # fmt: skip
    return np.array(sorted(eig, key=lambda p: (-p.real, p.imag)))


SLOW_POLE_FRACTION = 0.1
"""A closed loop whose slowest pole has |Re p| below this fraction of ω₀ = √(g/l) (the
nominal crane's pendulum frequency) is too slow for its crane: a disturbance at the
pendulum frequency is then barely damped. On the lab crane the paper's gains have
|Re p|/ω₀ = 0.25 (FSMC), the LQR 0.42, the PD 0.63; the lab gains on the 25 m user crane
(examples/user-crane-barge.toml) 0.008, 0.001 and 0.02."""
SLOW_POLE_FRACTION_ZVD = 0.01
"""The same limit for the ZVD, whose trolley loop leaves the sway mode to the shaper (its
sway pole on the lab crane is 0.03·ω₀ by design)."""
NOMINAL_FACTOR = 2.0
"""A nominal mass or rope that differs from the plant's by more than this factor."""
FIT_ADVICE = 'set [controller] design = "auto" or run seacrane tune'
"""What the warning tells the user to do."""


def fit_warning(scenario: Any, name: str) -> str | None:
    """Why built-in controller ``name`` does not fit the scenario's crane, or None.

    Checks, in order (the first that fails is reported): the nominal crane against the
    plant (trolley or payload mass, or rope, off by more than `NOMINAL_FACTOR`); the
    sampled linearised closed loop on the nominal crane (`closed_loop_poles`) unstable, or
    its slowest pole slower than `SLOW_POLE_FRACTION`·√(g/l). The text is one line:
    ``<name>: <what>; set [controller] design = "auto" or run seacrane tune``.
    """
    nom, plant = scenario.nominal, scenario.crane
    pairs = (("trolley mass", nom.crane.trolley_mass, plant.trolley_mass, "kg"),
             ("payload mass", nom.crane.payload_mass, plant.payload_mass, "kg"),
             ("rope length", nom.rope_length, scenario.rope_length, "m"))  # fmt: skip
    for what, believed, real, unit in pairs:
        ratio = believed / real
        if not 1.0 / NOMINAL_FACTOR <= ratio <= NOMINAL_FACTOR:
            return (f"{name}: the nominal {what} ({believed:g} {unit}, [controller.nominal]) "
                    f"differs from the crane's ({real:g} {unit}) by more than a factor "
                    f"{NOMINAL_FACTOR:g}; {FIT_ADVICE}")
    try:
        poles = closed_loop_poles(scenario, name)
    except SeacraneInputError as exc:  # e.g. a baseline that refuses unstable gains
        return f"{name}: {str(exc).removeprefix(f'{name}: ')}; {FIT_ADVICE}"
    omega0 = math.sqrt(nom.crane.gravity / nom.rope_length)
    slowest = poles[0]
    if not slowest.real < 0.0:
        return (f"{name}: the linearised closed loop on the nominal crane is unstable "
                f"(pole {_pole(slowest)} rad/s); {FIT_ADVICE}")
    limit = (SLOW_POLE_FRACTION_ZVD if name == "zvd" else SLOW_POLE_FRACTION) * omega0
    if -slowest.real < limit:
        return (f"{name}: the gains do not fit this crane (l = {nom.rope_length:g} m, "
                f"m_t = {nom.crane.trolley_mass:g} kg, m_p = {nom.crane.payload_mass:g} kg): "
                f"the slowest closed-loop pole, {_pole(slowest)} rad/s, decays more slowly "
                f"than {limit / omega0:g}·sqrt(g/l) = {limit:.3g} 1/s; {FIT_ADVICE}")
    return None


def _pole(p: complex) -> str:
    if abs(p.imag) < 1e-12 * max(1.0, abs(p.real)):
        return f"{p.real:.3g}"
    return f"{p.real:.3g}±{abs(p.imag):.3g}j"


def format_poles(poles: np.ndarray) -> str:
    """Poles as ``-0.952±2.54j, -3.47, -29.9`` (conjugate pairs once)."""
    parts: list[str] = []
    for p in poles:
        if p.imag < -1e-12 * max(1.0, abs(p.real)):
            continue
        if p.imag > 1e-12 * max(1.0, abs(p.real)):
            parts.append(f"{p.real:.3g}±{p.imag:.3g}j")
        else:
            parts.append(f"{p.real:.3g}")
    return ", ".join(parts)


def own_controller_name(scenario: Any) -> str | None:
    """The name of the scenario's own controller (``fsmc``, ``smc``, ``fsmc-3d``,
    ``smc-3d``: 3-D where ``scenario.own_3d`` is given), None for a user controller."""
    if scenario.user_controller is not None:
        return None
    base = "fsmc" if scenario.controller.fuzzy else "smc"
    return f"{base}-3d" if scenario.own_3d is not None else base


def fit_warnings(scenario: Any, names: Any = None) -> list[str]:
    """The `fit_warning` lines of the built-in controllers ``names`` (default: the
    scenario's own; user controllers, ``file.py:name``, are skipped), one per controller
    that does not fit, then one per drive whose compensation is scaled back
    (`seacrane.control.motion.reference_warnings`), each starting ``seacrane: warning: ``."""
    from seacrane.control.user import is_user_spec

    if names is None:
        own = own_controller_name(scenario)
        names = [] if own is None else [own]
    lines = []
    for name in names:
        if is_user_spec(name):
            continue
        try:
            text = fit_warning(scenario, name)
        except (ArithmeticError, ValueError, np.linalg.LinAlgError):  # an advice, never a
            continue  # failure: a crane the linear analysis cannot handle gets none
        if text is not None:
            lines.append(f"seacrane: warning: {text}")
    from seacrane.control.motion import reference_warnings

    gantry = any(n in ("fsmc-3d", "smc-3d", "lqr-3d") for n in names)
    try:
        lines += [f"seacrane: warning: {t}" for t in reference_warnings(scenario, gantry)]
    except (AttributeError, ArithmeticError, ValueError):  # an advice, never a failure
        pass
    return lines
