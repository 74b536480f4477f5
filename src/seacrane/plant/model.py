"""Public API of the derived crane-on-ship model.

The equations of motion M(q, t) q̈ = F(q, q̇, t, f_y), q = (y, θ, δ), come from the sympy
Lagrangian derivation in `seacrane.plant.derivation`, through the generated pure-Python module
``seacrane.plant._model_generated``. Frames, sign conventions and the comparison with the printed
equations of the paper are in ``docs/model.md``.

Prescribed inputs: the ship motion (`seacrane.plant.ship.ShipKinematics`: heave z, roll φ, pitch
ψ and their first two derivatives) and the rope length l(t) with l̇, l̈ (`RopeKinematics`).
The only generalized force is the trolley force f_y [N] on y.

The scalar hot path (`accelerations_scalar`) uses ``math`` only and solves the 3×3
symmetric system by explicit formulas: the (θ, δ) block of M is eliminated first (a Schur
complement), which is the same elimination as the paper's eq. (9).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from seacrane.jit import interpreted, jitable
from seacrane.plant import _model_generated as _gen
from seacrane.plant.ship import ShipKinematics
from seacrane.validation import finite, in_range, non_negative, positive

__all__ = [
    "STATE_NAMES",
    "StateIndex",
    "CraneParameters",
    "RopeKinematics",
    "ElasticRope",
    "elastic_rope_tension",
    "rope_elastic_energy",
    "solve_elastic_mass_matrix",
    "accelerations_scalar",
    "planar_base_trolley_dynamics",
    "base_acceleration",
    "base_motion_args",
    "solve_mass_matrix",
    "solve_gantry_mass_matrix",
    "planar_accelerations",
    "planar_trolley_dynamics",
    "generalized_accelerations",
    "mass_matrix_and_forcing",
    "reduced_trolley_dynamics",
    "trolley_position",
    "payload_position",
    "mechanical_energy",
    "jacobi_energy",
    "lagrangian_time_partial",
    "jacobi_energy_rate",
]

STATE_NAMES = (
    "trolley_y",
    "sway_theta",
    "sway_delta",
    "trolley_y_dot",
    "sway_theta_dot",
    "sway_delta_dot",
)
"""Names of the plant state x = [q, q̇], q = (y [m], θ [rad], δ [rad])."""


class StateIndex(enum.IntEnum):
    """Index of each plant state component (see `STATE_NAMES`)."""

    TROLLEY_Y = 0
    SWAY_THETA = 1
    SWAY_DELTA = 2
    TROLLEY_Y_DOT = 3
    SWAY_THETA_DOT = 4
    SWAY_DELTA_DOT = 5


@dataclass(frozen=True)
class CraneParameters:
    """Physical parameters of the crane (validated on construction).

    Attributes
    ----------
    trolley_mass : float
        m_t [kg], > 0.
    payload_mass : float
        m_p [kg], > 0.
    crane_height : float
        h [m], > 0: distance from the MH centre of gravity to the trolley along z_s.
    gantry_position : float
        x [m], finite: position of the gantry (trolley rail) along x_s.
    gravity : float
        g [m/s²], > 0.
    gantry_mass : float
        m_g [kg], >= 0: the gantry bridge, which moves with the gantry axis x only (the
        trolley and payload ride on it); used where the gantry is an actuated axis.

    Raises
    ------
    SeacraneInputError
        A value out of range; the message names the field, e.g. ``crane.payload_mass``.
    """

    trolley_mass: float
    payload_mass: float
    crane_height: float
    gantry_position: float = 0.0
    gravity: float = 9.81
    gantry_mass: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "trolley_mass", positive("crane.trolley_mass",
                                                          self.trolley_mass, "kg"))
        object.__setattr__(self, "payload_mass", positive("crane.payload_mass",
                                                          self.payload_mass, "kg"))
        object.__setattr__(self, "crane_height", positive("crane.crane_height",
                                                          self.crane_height, "m"))
        object.__setattr__(self, "gantry_position", finite("crane.gantry_position",
                                                           self.gantry_position, "m"))
        object.__setattr__(self, "gravity", positive("crane.gravity", self.gravity, "m/s^2"))
        object.__setattr__(self, "gantry_mass", non_negative("crane.gantry_mass",
                                                             self.gantry_mass, "kg"))

    @property
    def args(self) -> tuple[float, float, float, float, float]:
        """(m_t, m_p, g, h, x): the trailing arguments of the generated functions."""
        return (self.trolley_mass, self.payload_mass, self.gravity, self.crane_height,
                self.gantry_position)  # fmt: skip


@dataclass(frozen=True)
class RopeKinematics:
    """Prescribed rope length at one instant (validated on construction).

    Attributes
    ----------
    length : float
        l [m], > 0.
    length_dot : float
        l̇ [m/s] (positive when paying out, i.e. lowering the payload).
    length_ddot : float
        l̈ [m/s²].

    Raises
    ------
    SeacraneInputError
        A value out of range; the message names the field, e.g. ``rope.length``.
    """

    length: float
    length_dot: float = 0.0
    length_ddot: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "length", positive("rope.length", self.length, "m"))
        object.__setattr__(self, "length_dot", finite("rope.length_dot",
                                                      self.length_dot, "m/s"))
        object.__setattr__(self, "length_ddot", finite("rope.length_ddot",
                                                       self.length_ddot, "m/s^2"))


MAX_ROPE_DAMPING = 1.0
"""Largest damping ratio of the rope's axial mode [-] (critical damping)."""


@dataclass(frozen=True)
class ElasticRope:
    """An elastic hoisting wire (scenario section ``[rope]``; validated on construction).

    Without one the rope is rigid (the paper's model). With one, the distance r from the
    trolley to the payload is a coordinate: r = l + e with l the paid-out (unstretched)
    length, set by the hoist, and e the stretch. The wire pulls with
    T = max(0, k·e + c·ė): k = EA/l, c = 2·ζ·√(k·m_p), and it carries no compression
    (slack: T = 0, the payload flies free). ``docs/model.md``, "The elastic wire".

    Attributes
    ----------
    stiffness : float
        EA [N], > 0: the axial stiffness of the suspension (the effective modulus on the
        metallic area times that area, times the number of parallel falls); the spring rate
        is k = EA/l [N/m] at the paid-out length l [m].
    damping : float
        ζ [-], in [0, 1]: the damping ratio of the payload's axial mode on the rope at the
        current length (0 for none, 1 for critical): c = 2ζ√(k·m_p) [N·s/m], acting on the
        stretch rate ė only while the wire is taut.

    Raises
    ------
    SeacraneInputError
        A value out of range; the message names ``rope.stiffness`` or ``rope.damping``.
    """

    stiffness: float
    damping: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", positive("rope.stiffness", self.stiffness, "N"))
        object.__setattr__(self, "damping", in_range("rope.damping", self.damping, 0.0,
                                                     MAX_ROPE_DAMPING, "1"))  # fmt: skip

    def axial_frequency(self, length: float, payload_mass: float) -> float:
        """ω = √(EA / (l·m_p)) [rad/s] of the payload on the rope of length ``length`` [m]
        (the trolley held: its vertical motion is the rail's), ``payload_mass`` [kg]."""
        return math.sqrt(self.stiffness / (length * payload_mass))


# The generated functions as components of the compiled loop.
generated_mass_matrix_and_forcing = jitable(_gen.mass_matrix_and_forcing)
generated_planar_mass_matrix_and_forcing = jitable(_gen.planar_mass_matrix_and_forcing)
generated_payload_position = jitable(_gen.payload_position)
generated_planar_payload_position = jitable(_gen.planar_payload_position)
generated_rope_tension = jitable(_gen.rope_tension)
generated_planar_rope_tension = jitable(_gen.planar_rope_tension)
generated_gantry_mass_matrix_and_forcing = jitable(_gen.gantry_mass_matrix_and_forcing)
generated_gantry_rope_tension = jitable(_gen.gantry_rope_tension)
generated_payload_velocity = jitable(_gen.payload_velocity)
generated_elastic_mass_matrix_and_forcing = jitable(_gen.elastic_mass_matrix_and_forcing)
generated_elastic_energy = jitable(_gen.elastic_energy)
generated_base_forcing = jitable(_gen.base_forcing)
generated_planar_base_forcing = jitable(_gen.planar_base_forcing)
generated_gantry_base_forcing = jitable(_gen.gantry_base_forcing)
generated_elastic_base_forcing = jitable(_gen.elastic_base_forcing)
generated_base_rope_tension = jitable(_gen.base_rope_tension)
generated_planar_base_rope_tension = jitable(_gen.planar_base_rope_tension)


def base_acceleration(ship: ShipKinematics) -> tuple[float | np.ndarray, float | np.ndarray]:
    """(a_x, a_y) [m/s²]: the horizontal acceleration of the base origin, (Ẍ, Ÿ) in the
    earth-fixed frame n, expressed in the yaw-following frame h: R_z(χ)ᵀ(Ẍ, Ÿ) (floats or
    arrays, as ``ship``'s fields). Surge and sway reach the model only through it."""
    chi = np.asarray(ship.yaw, dtype=float)
    c, s = np.cos(chi), np.sin(chi)
    xdd = np.asarray(ship.surge_ddot, dtype=float)
    ydd = np.asarray(ship.sway_ddot, dtype=float)
    a_x, a_y = c * xdd + s * ydd, c * ydd - s * xdd
    if a_x.ndim == 0:
        return float(a_x), float(a_y)
    return a_x, a_y


def base_motion_args(ship: ShipKinematics) -> tuple[float, float, float, float]:
    """(a_x [m/s²], a_y [m/s²], χ̇ [rad/s], χ̈ [rad/s²]) of a scalar ``ship``: the base
    motions beyond heave, roll and pitch as the generated ``base_*`` functions take them
    (`seacrane.plant.derivation.BASE_MOTION`)."""
    a_x, a_y = base_acceleration(ship)
    return float(a_x), float(a_y), float(ship.yaw_dot), float(ship.yaw_ddot)


@jitable
def elastic_rope_tension(stretch: float, stretch_dot: float, length: float, stiffness: float,
                         damping: float, payload_mass: float) -> float:  # fmt: skip
    """Tension of the elastic wire, T = max(0, k·e + c·ė) [N]: k = EA/l, c = 2ζ√(k·m_p).

    Parameters
    ----------
    stretch, stretch_dot : float
        e = r − l [m] and ė [m/s]: the distance from trolley to payload minus the paid-out
        length, and its rate.
    length : float
        l, the paid-out (unstretched) length [m], > 0.
    stiffness : float
        EA [N].
    damping : float
        ζ, the damping ratio of the axial mode [-].
    payload_mass : float
        m_p [kg].

    Returns
    -------
    float
        T [N], >= 0: a wire carries no compression (slack: 0).
    """
    k = stiffness / length
    t = k * stretch + 2.0 * damping * math.sqrt(k * payload_mass) * stretch_dot
    return t if t > 0.0 else 0.0


def rope_elastic_energy(stretch: float | np.ndarray, length: float | np.ndarray,
                        stiffness: float) -> float | np.ndarray:  # fmt: skip
    """Elastic energy of the wire, V_e = ½·(EA/l)·max(e, 0)² [J] (a slack wire stores
    none), for the stretch ``stretch`` [m], paid-out length ``length`` [m] and EA
    ``stiffness`` [N]."""
    taut = np.maximum(stretch, 0.0)
    return 0.5 * stiffness / np.asarray(length) * taut * taut


@jitable
def solve_elastic_mass_matrix(
    E11: float, E13: float, E14: float, E15: float, E22: float, E23: float, E24: float,
    E25: float, E33: float, E44: float, E55: float, F1: float, F2: float, F3: float,
    F4: float, F5: float, gantry_free: bool,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """Solve the elastic model's M q̈ = F, q = (x, y, θ, δ, r), for (ẍ, ÿ, θ̈, δ̈, r̈).

    The derivation asserts the structure: E12 = 0 and the block B of (θ, δ, r) is diagonal
    (E33, E44, E55). B is eliminated first: K = A − C B⁻¹ Cᵀ and s = F_a − C B⁻¹ F_b with
    the axis block A = diag(E11, E22) and the coupling C (rows x, y; columns θ, δ, r);
    then q_b = B⁻¹(F_b − Cᵀ q_a). With ``gantry_free`` False the gantry is held (ẍ = 0,
    the x row is the rail's reaction) and only the y row of K is solved.
    """
    i3, i4, i5 = 1.0 / E33, 1.0 / E44, 1.0 / E55
    b3, b4, b5 = F3 * i3, F4 * i4, F5 * i5
    k22 = E22 - (E23 * E23 * i3 + E24 * E24 * i4 + E25 * E25 * i5)
    s2 = F2 - (E23 * b3 + E24 * b4 + E25 * b5)
    if gantry_free:
        k11 = E11 - (E13 * E13 * i3 + E14 * E14 * i4 + E15 * E15 * i5)
        k12 = -(E13 * E23 * i3 + E14 * E24 * i4 + E15 * E25 * i5)
        s1 = F1 - (E13 * b3 + E14 * b4 + E15 * b5)
        det_k = k11 * k22 - k12 * k12
        x_dd = (k22 * s1 - k12 * s2) / det_k
        y_dd = (k11 * s2 - k12 * s1) / det_k
    else:
        x_dd = 0.0
        y_dd = s2 / k22
    return (x_dd, y_dd, b3 - (E13 * x_dd + E23 * y_dd) * i3,
            b4 - (E14 * x_dd + E24 * y_dd) * i4, b5 - (E15 * x_dd + E25 * y_dd) * i5)


@jitable
def solve_gantry_mass_matrix(
    G11: float, G12: float, G13: float, G14: float, G22: float, G23: float, G24: float,
    G33: float, G34: float, G44: float, F1: float, F2: float, F3: float, F4: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """Solve the symmetric 4×4 system of the gantry model for (ẍ, ÿ, θ̈, δ̈).

    The sway block B = [[G33, G34], [G34, G44]] is eliminated first (as in
    `solve_mass_matrix`): K = A − C B⁻¹ Cᵀ and r = F_xy − C B⁻¹ F_θδ with the axis block
    A = [[G11, G12], [G12, G22]] and the coupling C = [[G13, G14], [G23, G24]]; K is the
    2×2 mass of the two axes with the sway eliminated (positive definite, as M is), solved
    for (ẍ, ÿ); then (θ̈, δ̈) = B⁻¹(F_θδ − Cᵀ(ẍ, ÿ)).
    """
    det_b = G33 * G44 - G34 * G34
    # B⁻¹ Cᵀ columns: for the x row (G13, G14) and the y row (G23, G24)
    bx3 = (G44 * G13 - G34 * G14) / det_b
    bx4 = (G33 * G14 - G34 * G13) / det_b
    by3 = (G44 * G23 - G34 * G24) / det_b
    by4 = (G33 * G24 - G34 * G23) / det_b
    bf3 = (G44 * F3 - G34 * F4) / det_b
    bf4 = (G33 * F4 - G34 * F3) / det_b
    k11 = G11 - (G13 * bx3 + G14 * bx4)
    k12 = G12 - (G13 * by3 + G14 * by4)
    k22 = G22 - (G23 * by3 + G24 * by4)
    r1 = F1 - (G13 * bf3 + G14 * bf4)
    r2 = F2 - (G23 * bf3 + G24 * bf4)
    det_k = k11 * k22 - k12 * k12
    x_dd = (k22 * r1 - k12 * r2) / det_k
    y_dd = (k11 * r2 - k12 * r1) / det_k
    return x_dd, y_dd, bf3 - bx3 * x_dd - by3 * y_dd, bf4 - bx4 * x_dd - by4 * y_dd


@jitable
def solve_mass_matrix(
    M11: float, M12: float, M13: float, M22: float, M23: float, M33: float,
    F1: float, F2: float, F3: float,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """Solve the symmetric 3×3 system; also return m11 and w11(f_y = 0) pieces.

    Returns (ÿ, θ̈, δ̈, m11, s) with m11 = M11 − [M12 M13] B⁻¹ [M12 M13]ᵀ and
    s = F1 − [M12 M13] B⁻¹ [F2 F3]ᵀ, B = [[M22, M23], [M23, M33]].
    """
    det_b = M22 * M33 - M23 * M23
    a2 = (M33 * M12 - M23 * M13) / det_b  # B⁻¹ [M12, M13]
    a3 = (M22 * M13 - M23 * M12) / det_b
    b2 = (M33 * F2 - M23 * F3) / det_b  # B⁻¹ [F2, F3]
    b3 = (M22 * F3 - M23 * F2) / det_b
    m11 = M11 - (M12 * a2 + M13 * a3)
    s = F1 - (M12 * b2 + M13 * b3)
    y_dd = s / m11
    return y_dd, b2 - a2 * y_dd, b3 - a3 * y_dd, m11, s


@jitable
def planar_accelerations(
    y: float, theta: float, y_dot: float, theta_dot: float, f_y: float, z_ddot: float,
    sin_phi: float, cos_phi: float, phi_dot: float, phi_ddot: float, l: float,  # noqa: E741
    m_t: float, m_p: float, g: float, h: float,
) -> tuple[float, float, float, float]:  # fmt: skip
    """(ÿ, θ̈, m11, s) of the planar case (δ = δ̇ = 0, no pitch, constant rope).

    The generated `planar_mass_matrix_and_forcing` (M13 = M23 = F3 = 0, so δ̈ = 0) solved
    as `solve_mass_matrix` does: m11 = M11 − M12²/M22, s = F1 − M12·F2/M22, ÿ = s/m11,
    θ̈ = (F2 − M12·ÿ)/M22. Units as in `accelerations_scalar`; the roll enters as
    sin φ, cos φ [-].
    """
    M11, M12, M22, F1, F2 = generated_planar_mass_matrix_and_forcing(
        y, theta, y_dot, theta_dot, z_ddot, sin_phi, cos_phi, phi_dot, phi_ddot, l, f_y,
        m_t, m_p, g, h,
    )  # fmt: skip
    a2 = M12 / M22
    b2 = F2 / M22
    m11 = M11 - M12 * a2
    s = F1 - M12 * b2
    y_dd = s / m11
    return y_dd, b2 - a2 * y_dd, m11, s


@jitable
def planar_trolley_dynamics(
    y: float, theta: float, y_dot: float, theta_dot: float, phi: float, phi_dot: float,
    phi_ddot: float, l: float, m_t: float, m_p: float, g: float, h: float,  # noqa: E741
) -> tuple[float, float]:  # fmt: skip
    """(m11 [kg], w11 [N]) of eq. (9) in the planar case with z̈ = 0 (the controllers'
    nominal model: δ, ψ, z̈ unmeasured, taken as zero). Equal to
    `reduced_trolley_dynamics` with those arguments, to round-off."""
    _, _, m11, s = planar_accelerations(
        y, theta, y_dot, theta_dot, 0.0, 0.0, math.sin(phi), math.cos(phi), phi_dot,
        phi_ddot, l, m_t, m_p, g, h,
    )  # fmt: skip
    return m11, -s


@jitable
def planar_base_trolley_dynamics(
    y: float, theta: float, y_dot: float, theta_dot: float, phi: float, phi_dot: float,
    phi_ddot: float, a_y: float, l: float, m_t: float, m_p: float, g: float,  # noqa: E741
    h: float,
) -> tuple[float, float]:  # fmt: skip
    """(m11 [kg], w11 [N]) of eq. (9) in the planar case with z̈ = 0 and the base's
    acceleration a_y [m/s²] along y of the frame h (`planar_base_forcing` added to F, then
    reduced as `planar_accelerations` does); arguments as `planar_trolley_dynamics`. With
    a_y = 0 it is `planar_trolley_dynamics` (same bits)."""
    if a_y == 0.0:
        return planar_trolley_dynamics(y, theta, y_dot, theta_dot, phi, phi_dot, phi_ddot, l,
                                       m_t, m_p, g, h)  # fmt: skip
    sin_phi, cos_phi = math.sin(phi), math.cos(phi)
    M11, M12, M22, F1, F2 = generated_planar_mass_matrix_and_forcing(
        y, theta, y_dot, theta_dot, 0.0, sin_phi, cos_phi, phi_dot, phi_ddot, l, 0.0, m_t,
        m_p, g, h)  # fmt: skip
    b1, b2 = generated_planar_base_forcing(theta, a_y, cos_phi, l, m_t, m_p)
    a2 = M12 / M22
    return M11 - M12 * a2, -((F1 + b1) - M12 * ((F2 + b2) / M22))


def accelerations_scalar(
    y: float, theta: float, delta: float, y_dot: float, theta_dot: float, delta_dot: float,
    z_ddot: float, phi: float, phi_dot: float, phi_ddot: float, psi: float, psi_dot: float,
    psi_ddot: float, l: float, l_dot: float, l_ddot: float, f_y: float, m_t: float,  # noqa: E741
    m_p: float, g: float, h: float, x: float, a_x: float = 0.0, a_y: float = 0.0,
    chi_dot: float = 0.0, chi_ddot: float = 0.0,
) -> tuple[float, float, float]:  # fmt: skip
    """Generalized accelerations (ÿ, θ̈, δ̈) from scalars (``math`` only).

    Arguments are those of ``_model_generated.mass_matrix_and_forcing``, then the base's
    horizontal acceleration a_x, a_y [m/s²] in the yaw-following frame h and the yaw rate
    χ̇ [rad/s] and acceleration χ̈ [rad/s²] (`base_motion_args`; their F increment is
    ``_model_generated.base_forcing``): state
    y [m], θ, δ [rad], ẏ [m/s], θ̇, δ̇ [rad/s]; heave acceleration z̈ [m/s²]; roll φ [rad],
    φ̇ [rad/s], φ̈ [rad/s²]; pitch ψ, ψ̇, ψ̈ (same units); rope l [m], l̇ [m/s], l̈ [m/s²];
    force f_y [N]; parameters m_t, m_p [kg], g [m/s²], h, x [m].

    The (θ, δ) block B = [[M22, M23], [M23, M33]] (M23 ≡ 0 for this model) is eliminated
    first: ÿ = (F1 − [M12 M13]B⁻¹[F2 F3]ᵀ) / m11 with m11 = M11 − [M12 M13]B⁻¹[M12 M13]ᵀ
    ≥ m_t > 0, then [θ̈, δ̈] = B⁻¹([F2, F3] − [M12, M13] ÿ). B is singular only at
    cos θ = 0 (M33 = m_p l² cos²θ), outside the model's domain.

    Returns
    -------
    (y_ddot, theta_ddot, delta_ddot) : tuple of float
        ÿ [m/s²], θ̈ [rad/s²], δ̈ [rad/s²].
    """
    out = _gen.mass_matrix_and_forcing(
        y, theta, delta, y_dot, theta_dot, delta_dot, z_ddot, phi, phi_dot, phi_ddot, psi,
        psi_dot, psi_ddot, l, l_dot, l_ddot, f_y, m_t, m_p, g, h, x,
    )  # fmt: skip
    if a_x != 0.0 or a_y != 0.0 or chi_dot != 0.0 or chi_ddot != 0.0:
        b1, b2, b3 = _gen.base_forcing(y, theta, delta, y_dot, theta_dot, delta_dot, phi,
                                       phi_dot, psi, psi_dot, l, l_dot, a_x, a_y, chi_dot,
                                       chi_ddot, m_t, m_p, h, x)  # fmt: skip
        out = (*out[:6], out[6] + b1, out[7] + b2, out[8] + b3)
    y_dd, th_dd, de_dd, _, _ = interpreted(solve_mass_matrix)(*out)
    return y_dd, th_dd, de_dd


def _state(state: Sequence[float] | np.ndarray) -> tuple[float, ...]:
    s = np.asarray(state, dtype=float)
    if s.shape != (6,):
        raise ValueError(f"state: expected shape (6,) ordered as {STATE_NAMES}, got {s.shape}")
    return tuple(float(v) for v in s)


def _ship_args(ship: ShipKinematics) -> tuple[float, ...]:
    return (
        float(ship.heave_ddot), float(ship.roll), float(ship.roll_dot), float(ship.roll_ddot),
        float(ship.pitch), float(ship.pitch_dot), float(ship.pitch_ddot),
    )  # fmt: skip


def mass_matrix_and_forcing(
    state: Sequence[float] | np.ndarray,
    ship: ShipKinematics,
    rope: RopeKinematics,
    force: float,
    params: CraneParameters,
) -> tuple[np.ndarray, np.ndarray]:
    """Mass matrix M (3×3, symmetric) and forcing F (3,) of M q̈ = F at one instant.

    Rows: y equation [N], θ equation [N·m], δ equation [N·m]. Arguments as in
    `generalized_accelerations`.
    """
    s = _state(state)
    M11, M12, M13, M22, M23, M33, F1, F2, F3 = _gen.mass_matrix_and_forcing(
        *s, *_ship_args(ship), rope.length, rope.length_dot, rope.length_ddot, float(force),
        *params.args,
    )  # fmt: skip
    b1, b2, b3 = _gen.base_forcing(
        *s, float(ship.roll), float(ship.roll_dot), float(ship.pitch), float(ship.pitch_dot),
        rope.length, rope.length_dot, *base_motion_args(ship), params.trolley_mass,
        params.payload_mass, params.crane_height, params.gantry_position,
    )  # fmt: skip
    F1, F2, F3 = F1 + b1, F2 + b2, F3 + b3
    M = np.array([[M11, M12, M13], [M12, M22, M23], [M13, M23, M33]])
    return M, np.array([F1, F2, F3])


def generalized_accelerations(
    state: Sequence[float] | np.ndarray,
    ship: ShipKinematics,
    rope: RopeKinematics,
    force: float,
    params: CraneParameters,
) -> np.ndarray:
    """Generalized accelerations q̈ = (ÿ, θ̈, δ̈) of the crane on the moving MH.

    Parameters
    ----------
    state : array_like, shape (6,)
        [y, θ, δ, ẏ, θ̇, δ̇] in [m, rad, rad, m/s, rad/s, rad/s], ordered as `STATE_NAMES`.
    ship : ShipKinematics
        Motion of the crane's base at this instant (scalar fields): all six motions; z, ż,
        the surge and sway X, Y, Ẋ, Ẏ and the yaw χ itself do not enter the dynamics
        (surge and sway only through `base_acceleration`).
    rope : RopeKinematics
        l [m], l̇ [m/s], l̈ [m/s²].
    force : float
        Trolley force f_y [N].
    params : CraneParameters
        Crane parameters.

    Returns
    -------
    ndarray, shape (3,)
        [ÿ [m/s²], θ̈ [rad/s²], δ̈ [rad/s²]].
    """
    s = _state(state)
    return np.array(
        accelerations_scalar(
            *s, *_ship_args(ship), rope.length, rope.length_dot, rope.length_ddot,
            float(force), *params.args, *base_motion_args(ship),
        )  # fmt: skip
    )


def reduced_trolley_dynamics(
    y: float, theta: float, delta: float, y_dot: float, theta_dot: float, delta_dot: float,
    z_ddot: float, phi: float, phi_dot: float, phi_ddot: float, psi: float, psi_dot: float,
    psi_ddot: float, l: float, l_dot: float, l_ddot: float, m_t: float, m_p: float,  # noqa: E741
    g: float, h: float, x: float,
) -> tuple[float, float]:  # fmt: skip
    """Trolley dynamics m11 ÿ + w11 = f_y of eq. (9), with θ̈ and δ̈ eliminated.

    Arguments as in `accelerations_scalar`, without f_y. The θ and δ equations are solved
    for θ̈, δ̈ and substituted into the y equation (Schur complement of the (θ, δ) block):

        m11 = M11 − [M12 M13] B⁻¹ [M12 M13]ᵀ,   w11 = [M12 M13] B⁻¹ [F2 F3]ᵀ − F1|_{f_y=0},

    B = [[M22, M23], [M23, M33]]; here M23 ≡ 0, so m11 = M11 − M12²/M22 − M13²/M33. This is
    exact for any δ, ψ: ÿ = (f_y − w11)/m11 is the ÿ of `accelerations_scalar`.

    When sin(δ − ψ) = 0 (M13 = 0; the controller's nominal case δ = ψ = 0) it equals the
    paper's m11 = (m_t + m_p) − m_p C², w11 = c1 − C c2 with
    C = sinφ sinθ cos(δ−ψ) + cosφ cosθ and c1, c2 as derived (the printed c1, c2 with the
    missing dots restored, ``docs/model.md``). Otherwise the paper's m11, w11, which
    eliminate θ̈ only, neglect the δ coupling m_p l sinφ cosθ sin(δ−ψ).

    Returns
    -------
    (m11, w11) : tuple of float
        m11 [kg] (≥ m_t > 0), w11 [N].
    """
    out = _gen.mass_matrix_and_forcing(
        y, theta, delta, y_dot, theta_dot, delta_dot, z_ddot, phi, phi_dot, phi_ddot, psi,
        psi_dot, psi_ddot, l, l_dot, l_ddot, 0.0, m_t, m_p, g, h, x,
    )  # fmt: skip
    _, _, _, m11, s = interpreted(solve_mass_matrix)(*out)
    return m11, -s


def _broadcast_call(func, *args: float | np.ndarray) -> tuple:  # type: ignore[no-untyped-def]
    """Call a scalar generated function on scalars or (broadcast) arrays."""
    if all(np.ndim(a) == 0 for a in args):
        return tuple(func(*(float(a) for a in args)))
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in args))
    out = np.vectorize(func, otypes=[float, float, float])(*arrays)
    return tuple(np.asarray(o) for o in out)


def trolley_position(
    y: float | np.ndarray,
    phi: float | np.ndarray,
    psi: float | np.ndarray,
    z: float | np.ndarray,
    params: CraneParameters,
) -> tuple[float | np.ndarray, float | np.ndarray, float | np.ndarray]:
    """Trolley position (X, Y, Z) [m] in the reference frame.

    Parameters
    ----------
    y : float or ndarray
        Trolley position along y_s [m].
    phi, psi : float or ndarray
        Roll φ and pitch ψ [rad].
    z : float or ndarray
        Heave [m].
    params : CraneParameters
        Uses h and x.
    """
    return _broadcast_call(  # type: ignore[return-value]
        _gen.trolley_position, y, phi, psi, z, params.crane_height, params.gantry_position
    )


def payload_position(
    y: float | np.ndarray,
    theta: float | np.ndarray,
    delta: float | np.ndarray,
    phi: float | np.ndarray,
    psi: float | np.ndarray,
    z: float | np.ndarray,
    l: float | np.ndarray,  # noqa: E741
    params: CraneParameters,
) -> tuple[float | np.ndarray, float | np.ndarray, float | np.ndarray]:
    """Payload position (X, Y, Z) [m] in the reference frame.

    Parameters
    ----------
    y : float or ndarray
        Trolley position along y_s [m].
    theta, delta : float or ndarray
        Absolute sway angles θ, δ [rad].
    phi, psi : float or ndarray
        Roll φ and pitch ψ [rad].
    z : float or ndarray
        Heave [m].
    l : float or ndarray
        Rope length [m].
    params : CraneParameters
        Uses h and x.
    """
    return _broadcast_call(  # type: ignore[return-value]
        _gen.payload_position, y, theta, delta, phi, psi, z, l, params.crane_height,
        params.gantry_position,
    )  # fmt: skip


def _energy_args(
    state: Sequence[float] | np.ndarray, ship: ShipKinematics, rope: RopeKinematics
) -> tuple[float, ...]:
    return (
        *_state(state), float(ship.heave), float(ship.heave_dot), float(ship.roll),
        float(ship.roll_dot), float(ship.pitch), float(ship.pitch_dot), rope.length,
        rope.length_dot,
    )  # fmt: skip


def mechanical_energy(
    state: Sequence[float] | np.ndarray,
    ship: ShipKinematics,
    rope: RopeKinematics,
    params: CraneParameters,
) -> float:
    """Total mechanical energy T + V [J] of trolley and payload in the reference frame.

    V = g (m_t z_t + m_p z_p) with z the reference-frame heights. Conserved when f_y = 0,
    the ship is still and the rope length is constant.
    """
    return _gen.energy(*_energy_args(state, ship, rope), *params.args)


def jacobi_energy(
    state: Sequence[float] | np.ndarray,
    ship: ShipKinematics,
    rope: RopeKinematics,
    params: CraneParameters,
) -> float:
    """Jacobi energy function h = Σ q̇_j ∂L/∂q̇_j − L [J], q = (y, θ, δ).

    Along a solution dh/dt = −∂L/∂t + f_y ẏ (`jacobi_energy_rate`); h = T + V when the
    ship is still and the rope length is constant.
    """
    return _gen.jacobi_energy(*_energy_args(state, ship, rope), *params.args)


def lagrangian_time_partial(
    state: Sequence[float] | np.ndarray,
    ship: ShipKinematics,
    rope: RopeKinematics,
    params: CraneParameters,
) -> float:
    """Explicit time derivative ∂L/∂t [W] of the Lagrangian (through z, φ, ψ, l)."""
    s = _state(state)
    return _gen.lagrangian_time_partial(
        *s, float(ship.heave), float(ship.heave_dot), float(ship.heave_ddot), float(ship.roll),
        float(ship.roll_dot), float(ship.roll_ddot), float(ship.pitch), float(ship.pitch_dot),
        float(ship.pitch_ddot), rope.length, rope.length_dot, rope.length_ddot, *params.args,
    )  # fmt: skip


def jacobi_energy_rate(
    state: Sequence[float] | np.ndarray,
    ship: ShipKinematics,
    rope: RopeKinematics,
    force: float,
    params: CraneParameters,
) -> float:
    """dh/dt = −∂L/∂t + f_y ẏ [W]: power of the ship/rope drive plus the trolley force."""
    s = _state(state)
    return -lagrangian_time_partial(s, ship, rope, params) + float(force) * s[
        StateIndex.TROLLEY_Y_DOT
    ]
