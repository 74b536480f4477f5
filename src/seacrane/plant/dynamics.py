"""The plant step of the closed loop: ship sampling, model accelerations, fixed-step RK4.

Components of the compiled loop (`seacrane.jit.jitable`): the same functions run in
CPython for the interpreted path.

Ship motion reaches the plant as a *ship source*: a small float vector (`ShipSource`) and a
grid of the motion on the RK4 half-step grid t_i = i·dt/2 (rows `ShipRow`, with sin φ and
cos φ). A still ship needs no grid; harmonic channels (heave, roll, pitch, each
A·sin(ωt + phase)) are filled into the grid by `fill_harmonic_grid` inside the loop (in
parallel in a batch); every other motion (a recorded record, a spectral sea, a scaled or
selected motion) is sampled by its own ``kinematics`` (a spectral sea through its faster
``grid_kinematics``, equal to it within the rounding of the phases ω·t: about 1e-14 of the
amplitude). A realisation does not depend on the integrator step beyond that rounding,
and each grid point's sines and cosines are computed once.

Planar case: with δ(0) = 0, no pitch and a constant rope the δ row decouples (δ̈ = 0), and
the generated `planar_mass_matrix_and_forcing` is used; it takes sin φ and cos φ.
"""

from __future__ import annotations

import enum
import math

import numpy as np

from seacrane.jit import jitable, specialise
from seacrane.plant.model import (
    base_acceleration,
    elastic_rope_tension,
    generated_base_forcing,
    generated_base_rope_tension,
    generated_elastic_base_forcing,
    generated_elastic_mass_matrix_and_forcing,
    generated_gantry_base_forcing,
    generated_gantry_mass_matrix_and_forcing,
    generated_gantry_rope_tension,
    generated_mass_matrix_and_forcing,
    generated_payload_position,
    generated_payload_velocity,
    generated_planar_base_forcing,
    generated_planar_base_rope_tension,
    generated_planar_mass_matrix_and_forcing,
    generated_planar_payload_position,
    generated_planar_rope_tension,
    generated_rope_tension,
    planar_accelerations,
    solve_elastic_mass_matrix,
    solve_gantry_mass_matrix,
    solve_mass_matrix,
)
from seacrane.plant.rig import drive_force
from seacrane.plant.ship import ShipKinematics, deck_spot

__all__ = [
    "ShipKind",
    "ShipSource",
    "ShipRow",
    "PlantParam",
    "PlantState",
    "PLANT_STATE_SIZE",
    "Mode",
    "SHIP_ROWS",
    "ship_point",
    "pack_deck",
    "deck_at",
    "fill_harmonic_grid",
    "fill_roll_trig",
    "fill_base_rows",
    "base_column",
    "BASE_ROWS",
    "payload_in_mean_frame",
    "planar_derivative",
    "full_derivative",
    "rk4_planar_steps",
    "rk4_full_steps",
    "rk4_period",
    "rk4_planar_period",
    "rk4_full_period",
    "rk4_gantry_period",
    "rk4_gantry_steps",
    "gantry_derivative",
    "gantry_sample",
    "elastic_derivative",
    "elastic_gantry_derivative",
    "rk4_elastic_steps",
    "rk4_elastic_gantry_steps",
    "rk4_elastic_period",
    "rk4_elastic_gantry_period",
    "elastic_sample",
    "sample_elastic_only",
    "ELASTIC_MODES",
    "ROPE_COLLAPSE_FRACTION",
    "sample_full_only",
    "sample_gantry_only",
    "planar_sample",
    "full_sample",
    "sample",
    "sample_planar_only",
    "accelerations",
    "accelerations_planar_only",
    "accelerations_full_only",
    "accelerations_gantry_only",
    "accelerations_elastic_only",
]


class ShipKind(enum.IntEnum):
    """How a ship source is evaluated."""

    STILL = 0
    HARMONIC = 1
    GRID = 2


class ShipSource(enum.IntEnum):
    """Layout of the ship-source vector: kind, then (A, ω, phase) per harmonic channel
    (heave [m], roll [rad], pitch [rad]; ω [rad/s], phase [rad]), then the landing deck
    (`pack_deck`): its rest position, heave, roll and y lever, then (appended) its pitch,
    surge, sway, yaw and x lever."""

    KIND = 0
    HEAVE_AMPLITUDE = 1
    HEAVE_FREQUENCY = 2
    HEAVE_PHASE = 3
    ROLL_AMPLITUDE = 4
    ROLL_FREQUENCY = 5
    ROLL_PHASE = 6
    PITCH_AMPLITUDE = 7
    PITCH_FREQUENCY = 8
    PITCH_PHASE = 9
    HAS_DECK = 10
    """1: a landing deck (`seacrane.plant.ship.LandingDeck`) follows."""
    DECK_X = 11
    DECK_Y = 12
    DECK_HEIGHT = 13
    DECK_HEAVE_AMPLITUDE = 14
    DECK_HEAVE_FREQUENCY = 15
    DECK_HEAVE_PHASE = 16
    DECK_ROLL_AMPLITUDE = 17
    DECK_ROLL_FREQUENCY = 18
    DECK_ROLL_PHASE = 19
    DECK_ROLL_LEVER = 20
    """The spot's y lever l_y [m] (`LandingDeck.roll_lever`)."""
    DECK_PITCH_AMPLITUDE = 21
    DECK_PITCH_FREQUENCY = 22
    DECK_PITCH_PHASE = 23
    DECK_SURGE_AMPLITUDE = 24
    DECK_SURGE_FREQUENCY = 25
    DECK_SURGE_PHASE = 26
    DECK_SWAY_AMPLITUDE = 27
    DECK_SWAY_FREQUENCY = 28
    DECK_SWAY_PHASE = 29
    DECK_YAW_AMPLITUDE = 30
    DECK_YAW_FREQUENCY = 31
    DECK_YAW_PHASE = 32
    DECK_LEVER_X = 33
    """The spot's x lever l_x [m] (`LandingDeck.lever_x`)."""


SHIP_SOURCE_SIZE = len(ShipSource)


def pack_deck(deck: object | None, sp: np.ndarray) -> None:
    """Write a `seacrane.plant.ship.LandingDeck` (or none) into a ship-source vector."""
    if deck is None:
        sp[ShipSource.HAS_DECK] = 0.0
        return
    sp[ShipSource.HAS_DECK] = 1.0
    for slot, name in _DECK_SLOTS:
        sp[slot] = float(getattr(deck, name))


_DECK_SLOTS = ((ShipSource.DECK_X, "target_x"), (ShipSource.DECK_Y, "target_y"),
               (ShipSource.DECK_HEIGHT, "height"), (ShipSource.DECK_ROLL_LEVER, "roll_lever"),
               (ShipSource.DECK_LEVER_X, "lever_x"),
               *((ShipSource[f"DECK_{c.upper()}_{k.upper()}"], f"{c}_{k}")
                 for c in ("heave", "roll", "pitch", "surge", "sway", "yaw")
                 for k in ("amplitude", "frequency", "phase")))  # fmt: skip
"""(slot, `LandingDeck` field) of every deck slot of the ship-source vector."""


@jitable
def deck_at(t: float, sp: np.ndarray) -> tuple[float, float, float, float]:
    """(X [m], Y [m], Z [m], Ż [m/s]) of the ship source's landing spot at ``t`` [s]
    (`seacrane.plant.ship.deck_spot`; NaN, NaN, −inf, 0 without one: nothing to land on)."""
    if sp[ShipSource.HAS_DECK] == 0.0:
        return math.nan, math.nan, -math.inf, 0.0
    return deck_spot(t, sp[ShipSource.DECK_X], sp[ShipSource.DECK_Y],
                     sp[ShipSource.DECK_HEIGHT], sp[ShipSource.DECK_HEAVE_AMPLITUDE],
                     sp[ShipSource.DECK_HEAVE_FREQUENCY], sp[ShipSource.DECK_HEAVE_PHASE],
                     sp[ShipSource.DECK_ROLL_AMPLITUDE], sp[ShipSource.DECK_ROLL_FREQUENCY],
                     sp[ShipSource.DECK_ROLL_PHASE], sp[ShipSource.DECK_ROLL_LEVER],
                     sp[ShipSource.DECK_PITCH_AMPLITUDE], sp[ShipSource.DECK_PITCH_FREQUENCY],
                     sp[ShipSource.DECK_PITCH_PHASE], sp[ShipSource.DECK_SURGE_AMPLITUDE],
                     sp[ShipSource.DECK_SURGE_FREQUENCY], sp[ShipSource.DECK_SURGE_PHASE],
                     sp[ShipSource.DECK_SWAY_AMPLITUDE], sp[ShipSource.DECK_SWAY_FREQUENCY],
                     sp[ShipSource.DECK_SWAY_PHASE], sp[ShipSource.DECK_YAW_AMPLITUDE],
                     sp[ShipSource.DECK_YAW_FREQUENCY], sp[ShipSource.DECK_YAW_PHASE],
                     sp[ShipSource.DECK_LEVER_X])  # fmt: skip


class ShipRow(enum.IntEnum):
    """Rows of a ship grid (and the fields of `ship_point`)."""

    HEAVE = 0
    HEAVE_DOT = 1
    HEAVE_DDOT = 2
    ROLL = 3
    ROLL_DOT = 4
    ROLL_DDOT = 5
    PITCH = 6
    PITCH_DOT = 7
    PITCH_DDOT = 8
    SIN_ROLL = 9
    COS_ROLL = 10
    BASE_ACCEL_X = 11
    """a_x: the base origin's horizontal acceleration along x of the yaw-following frame h,
    cos χ·Ẍ + sin χ·Ÿ [m/s²] (`seacrane.plant.model.base_acceleration`)."""
    BASE_ACCEL_Y = 12
    """a_y = cos χ·Ÿ − sin χ·Ẍ [m/s²]."""
    YAW_DOT = 13
    """χ̇ [rad/s]."""
    YAW_DDOT = 14
    """χ̈ [rad/s²]."""
    BASE_X = 15
    """X_b: the base origin's surge in its mean frame (the crane's n_c) [m]. Not read by
    the dynamics (the model sees surge only through a_x, a_y): the MRU measurement
    (`seacrane.control.measurement.Meas.BASE_X`) and the payload's position in n_c
    (`payload_in_mean_frame`)."""
    BASE_Y = 16
    """Y_b: the base origin's sway [m]."""
    YAW = 17
    """χ: the base's yaw [rad]."""


GRID_ROWS = len(ShipRow)
_HEAVE, _ROLL, _PITCH = int(ShipRow.HEAVE), int(ShipRow.ROLL), int(ShipRow.PITCH)
_SIN_ROLL, _COS_ROLL = int(ShipRow.SIN_ROLL), int(ShipRow.COS_ROLL)
_BASE_FIRST = int(ShipRow.BASE_ACCEL_X)
_GRID_KIND = float(ShipKind.GRID)
_PLANAR = 1
_GANTRY = 2
_ELASTIC = 3
_ELASTIC_GANTRY = 4
SHIP_ROWS = tuple(r.name.lower() for r in ShipRow)[:9]
"""Names of the kinematic grid rows, as the fields of `seacrane.plant.ship.ShipKinematics`
(followed by sin φ and cos φ, then the base rows `BASE_ROWS`)."""
BASE_ROWS = (int(ShipRow.BASE_ACCEL_X), int(ShipRow.BASE_ACCEL_Y), int(ShipRow.YAW_DOT),
             int(ShipRow.YAW_DDOT), int(ShipRow.BASE_X), int(ShipRow.BASE_Y),
             int(ShipRow.YAW))  # fmt: skip
"""The rows of the base motions beyond heave, roll and pitch (surge, sway through a_x, a_y;
yaw through χ̇, χ̈): zero for the paper's sources."""


class PlantParam(enum.IntEnum):
    """Layout of the plant vector: m_t, m_p [kg], g [m/s²], h, x, l [m], m_g [kg], the
    elastic rope's EA [N] and damping ratio ζ [-] (0 for a rigid rope)."""

    TROLLEY_MASS = 0
    PAYLOAD_MASS = 1
    GRAVITY = 2
    CRANE_HEIGHT = 3
    GANTRY_POSITION = 4
    """The gantry position where the gantry is not an actuated axis [m]."""
    ROPE_LENGTH = 5
    """The rope length where there is no hoist [m]."""
    GANTRY_MASS = 6
    ROPE_STIFFNESS = 7
    """EA of an elastic rope [N] (`seacrane.plant.model.ElasticRope`; unused when rigid)."""
    ROPE_DAMPING = 8
    """ζ, the damping ratio of the elastic rope's axial mode [-]."""


PLANT_SIZE = len(PlantParam)


class PlantState(enum.IntEnum):
    """Layout of the plant state vector."""

    TROLLEY_Y = 0
    SWAY_THETA = 1
    SWAY_DELTA = 2
    TROLLEY_Y_DOT = 3
    SWAY_THETA_DOT = 4
    SWAY_DELTA_DOT = 5
    GANTRY_X = 6
    """The gantry position x [m] (constant unless the gantry is actuated)."""
    GANTRY_X_DOT = 7
    ROPE_LENGTH = 8
    """l [m] (constant without a hoist)."""
    ROPE_LENGTH_DOT = 9
    ROPE_STRETCH = 10
    """e [m]: the elastic rope's stretch, the trolley–payload distance r = l + e (0 with a
    rigid rope, where it stays 0)."""
    ROPE_STRETCH_DOT = 11
    """ė [m/s]."""


PLANT_STATE_SIZE = len(PlantState)


class Mode(enum.IntEnum):
    """Which model a run integrates."""

    FULL = 0
    """(y, θ, δ) with the gantry fixed; pitch, heave and hoisting allowed."""
    PLANAR = 1
    """δ ≡ 0, no pitch, constant rope: the planar model."""
    GANTRY = 2
    """(x, y, θ, δ): the gantry an actuated axis (`derive_gantry`)."""
    ELASTIC = 3
    """(y, θ, δ, r) with an elastic rope (`derive_elastic` with the gantry held): r = l + e
    a coordinate, l the hoist's paid-out length."""
    ELASTIC_GANTRY = 4
    """(x, y, θ, δ, r): the elastic rope with the gantry an actuated axis."""


ELASTIC_MODES = (int(Mode.ELASTIC), int(Mode.ELASTIC_GANTRY))
"""The modes with an elastic rope."""
ROPE_COLLAPSE_FRACTION = 0.01
"""An elastic run stops (`seacrane.loop.kernel.Status.BAD_ROPE`) when the slack rope's
payload comes closer to the trolley than this fraction of the paid-out length: the polar
coordinates (θ, δ, r) are singular at r = 0."""


GRID_ANCHOR = 32
"""Grid points per exact evaluation of a harmonic channel: in between, its sine and cosine
advance by the rotation through ω·dt/2 (4 multiplications instead of a sine and a cosine;
error below 1e-14 relative, tested)."""


@jitable
def fill_harmonic_channel(amplitude: float, frequency: float, phase: float, half_dt: float,
                          count: int, grid: np.ndarray, row: int) -> None:  # fmt: skip
    """Rows ``row`` … ``row + 2`` of a grid: x = A·sin(ωt + phase), ẋ and ẍ at
    t_i = i·dt/2 [s] (`harmonic_channel`), for i < ``count``. The sine and cosine are
    evaluated exactly every `GRID_ANCHOR` points and rotated in between."""
    if amplitude == 0.0:
        for i in range(count):
            grid[row, i] = 0.0
            grid[row + 1, i] = 0.0
            grid[row + 2, i] = 0.0
        return
    rot_c, rot_s = math.cos(frequency * half_dt), math.sin(frequency * half_dt)
    a_w = amplitude * frequency
    a_ww = -amplitude * frequency * frequency
    for i0 in range(0, count, GRID_ANCHOR):
        arg = frequency * (i0 * half_dt) + phase
        sn, cs = math.sin(arg), math.cos(arg)
        for i in range(i0, min(i0 + GRID_ANCHOR, count)):
            grid[row, i] = amplitude * sn
            grid[row + 1, i] = a_w * cs
            grid[row + 2, i] = a_ww * sn
            sn, cs = sn * rot_c + cs * rot_s, cs * rot_c - sn * rot_s


_SIN_COEFFS = (1.0 / 6.0, 1.0 / 120.0, 1.0 / 5040.0, 1.0 / 362880.0, 1.0 / 39916800.0,
               1.0 / 6227020800.0, 1.0 / 1307674368000.0, 1.0 / 355687428096000.0)
"""1/(2k+1)! for k = 1 … 8: sin x by its Taylor series to x¹⁷ (remainder < 2e-23 for
|x| <= `SMALL_ANGLE`)."""
SMALL_ANGLE = 0.5
"""|φ| [rad] up to which `fill_roll_trig_small` uses the series (every harmonic roll is
within it: its amplitude is at most 0.5 rad); beyond, ``math.sin`` and ``math.cos``."""


@jitable
def fill_roll_trig_small(count: int, grid: np.ndarray) -> None:
    """The sin φ and cos φ rows of the first ``count`` grid points from the roll row: a
    Taylor polynomial (1 ulp; a plain loop of multiplications and additions the compiler
    vectorises) where |φ| <= `SMALL_ANGLE`, ``math.sin``/``math.cos`` elsewhere."""
    s1, s2, s3, s4, s5, s6, s7, s8 = _SIN_COEFFS
    for i in range(count):
        x = grid[_ROLL, i]
        x2 = x * x
        sn = s7 - x2 * s8
        sn = s6 - x2 * sn
        sn = s5 - x2 * sn
        sn = s4 - x2 * sn
        sn = s3 - x2 * sn
        sn = s2 - x2 * sn
        sn = s1 - x2 * sn
        grid[_SIN_ROLL, i] = x - x * x2 * sn
        # cos x = 1 − x²/2 + x⁴/4! − …, the coefficients 1/(2k)! = (2k+1)/(2k+1)!
        cn = 15.0 * s7 - x2 * (17.0 * s8)
        cn = 13.0 * s6 - x2 * cn
        cn = 11.0 * s5 - x2 * cn
        cn = 9.0 * s4 - x2 * cn
        cn = 7.0 * s3 - x2 * cn
        cn = 5.0 * s2 - x2 * cn
        cn = 3.0 * s1 - x2 * cn
        grid[_COS_ROLL, i] = 1.0 - x2 * cn
    for i in range(count):
        x = grid[_ROLL, i]
        if not abs(x) <= SMALL_ANGLE:
            grid[_SIN_ROLL, i] = math.sin(x)
            grid[_COS_ROLL, i] = math.cos(x)


@jitable
def fill_harmonic_grid(sp: np.ndarray, half_dt: float, count: int, grid: np.ndarray) -> None:
    """Fill the first ``count`` grid points of a harmonic ship source, t_i = i·dt/2 [s]."""
    fill_harmonic_channel(sp[ShipSource.HEAVE_AMPLITUDE], sp[ShipSource.HEAVE_FREQUENCY],
                          sp[ShipSource.HEAVE_PHASE], half_dt, count, grid,
                          _HEAVE)  # fmt: skip
    fill_harmonic_channel(sp[ShipSource.ROLL_AMPLITUDE], sp[ShipSource.ROLL_FREQUENCY],
                          sp[ShipSource.ROLL_PHASE], half_dt, count, grid,
                          _ROLL)  # fmt: skip
    fill_harmonic_channel(sp[ShipSource.PITCH_AMPLITUDE], sp[ShipSource.PITCH_FREQUENCY],
                          sp[ShipSource.PITCH_PHASE], half_dt, count, grid,
                          _PITCH)  # fmt: skip
    fill_roll_trig_small(count, grid)
    for r in range(_BASE_FIRST, GRID_ROWS):  # no surge, sway or yaw: column 0 is read
        grid[r, 0] = 0.0  # for every point (`base_column`)


def fill_base_rows(kin: ShipKinematics, grid: np.ndarray) -> None:
    """The `BASE_ROWS` of a grid from a motion's kinematics (a
    `seacrane.plant.ship.ShipKinematics` on the grid; numpy): a_x, a_y
    (`seacrane.plant.model.base_acceleration`), χ̇, χ̈, and surge, sway and yaw."""
    shape = grid.shape[1:]
    fields = (kin.surge_ddot, kin.sway_ddot, kin.yaw_dot, kin.yaw_ddot, kin.surge, kin.sway,
              kin.yaw)  # fmt: skip
    if not any(np.any(f) for f in fields):  # the paper's motions: no trigonometry
        grid[_BASE_FIRST:] = 0.0
        return
    a_x, a_y = base_acceleration(kin)
    grid[ShipRow.BASE_ACCEL_X] = np.broadcast_to(a_x, shape)
    grid[ShipRow.BASE_ACCEL_Y] = np.broadcast_to(a_y, shape)
    grid[ShipRow.YAW_DOT] = np.broadcast_to(kin.yaw_dot, shape)
    grid[ShipRow.YAW_DDOT] = np.broadcast_to(kin.yaw_ddot, shape)
    grid[ShipRow.BASE_X] = np.broadcast_to(kin.surge, shape)
    grid[ShipRow.BASE_Y] = np.broadcast_to(kin.sway, shape)
    grid[ShipRow.YAW] = np.broadcast_to(kin.yaw, shape)


def fill_roll_trig(grid: np.ndarray) -> None:
    """The sin φ and cos φ rows of a grid filled from a motion's kinematics (numpy)."""
    np.sin(grid[ShipRow.ROLL], out=grid[ShipRow.SIN_ROLL])
    np.cos(grid[ShipRow.ROLL], out=grid[ShipRow.COS_ROLL])


@jitable
def payload_in_mean_frame(px: float, py: float, ship: np.ndarray) -> tuple[float, float]:
    """(X, Y) [m]: the payload's horizontal position (X_h, Y_h) [m] of the base's frame h
    (what the model's `payload_position` gives) in the base's mean frame, earth-fixed:
    (X_b, Y_b) + R_z(χ)·(X_h, Y_h) with the ship point ``ship`` (`ShipRow` values). The
    same bits where the base neither surges, sways nor yaws."""
    c, s = math.cos(ship[ShipRow.YAW]), math.sin(ship[ShipRow.YAW])
    return (ship[ShipRow.BASE_X] + (c * px - s * py),
            ship[ShipRow.BASE_Y] + (s * px + c * py))  # fmt: skip


@jitable
def ship_point(sp: np.ndarray, grid: np.ndarray, i: int) -> tuple:
    """Ship kinematics at grid point ``i``, in the order of `ShipRow` (its first 15 values,
    the ones the dynamics read)."""
    j = i * int(sp[ShipSource.KIND] != 0.0)  # ShipKind.STILL: the grid is one still point
    b = base_column(sp, i)
    return (grid[0, j], grid[1, j], grid[2, j], grid[3, j], grid[4, j], grid[5, j],
            grid[6, j], grid[7, j], grid[8, j], grid[9, j], grid[10, j], grid[11, b],
            grid[12, b], grid[13, b], grid[14, b])  # fmt: skip


@jitable
def base_column(sp: np.ndarray, i: int) -> int:
    """The grid column of the `BASE_ROWS` at grid point ``i``: ``i`` for a sampled motion
    (`ShipKind.GRID`), 0 for a still ship and the kernel's harmonic source, whose base
    rows are one zero column (`fill_harmonic_grid`)."""
    return i * int(sp[ShipSource.KIND] == _GRID_KIND)


@jitable
def _ship_tuple(ship: np.ndarray) -> tuple:
    """A ship point (`ShipRow` values, an array) as the tuple of `ship_point`."""
    return (ship[0], ship[1], ship[2], ship[3], ship[4], ship[5], ship[6], ship[7], ship[8],
            ship[9], ship[10], ship[11], ship[12], ship[13], ship[14])  # fmt: skip


@jitable
def _base_moves(sh: tuple) -> bool:
    """Whether the base surges, sways or yaws at the ship point ``sh`` (a_x, a_y, χ̇ or χ̈
    nonzero): only then are the base terms (`seacrane.plant.derivation.derive_base_motion`)
    evaluated, so that the paper's motions run the same operations as before them."""
    return sh[11] != 0.0 or sh[12] != 0.0 or sh[13] != 0.0 or sh[14] != 0.0


@jitable
def _force(u: float, velocity: float, dp: np.ndarray, do: int, has_drive: bool) -> float:
    """Trolley force [N] of the held input ``u``: the force itself, or through the drive."""
    if has_drive:
        return drive_force(u, velocity, dp, do)
    return u


@jitable
def planar_derivative(
    x0: float, x1: float, x2: float, x3: float, x4: float, x5: float, x6: float, x7: float,
    x8: float, x9: float, u: float, u_x: float, sh: tuple, rope: float, rope_dot: float,
    rope_ddot: float, pp: np.ndarray, dp: np.ndarray, do: int, has_drive: bool,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """(ÿ, θ̈, δ̈ = 0, ẍ = 0, ë = 0) of the planar case (`planar_accelerations`) for the held
    input ``u`` (force [N], or voltage [V] with the rig drive ``dp[do:]``) at state
    x = (y, θ, δ, ẏ, θ̇, δ̇, x, ẋ, e, ė) and ship point ``sh`` (`ship_point`); the rope is
    the constant ``pp`` one (``u_x``, the stretch and the rope arguments are unused)."""
    f = _force(u, x3, dp, do, has_drive)
    if sh[12] != 0.0:  # the base's sway acceleration a_y, the only base motion in plane
        return _planar_swaying(x0, x1, x3, x4, f, sh, pp)
    ydd, thdd, _, _ = planar_accelerations(
        x0, x1, x3, x4, f, sh[2], sh[9], sh[10], sh[4], sh[5], pp[PlantParam.ROPE_LENGTH],
        pp[PlantParam.TROLLEY_MASS], pp[PlantParam.PAYLOAD_MASS], pp[PlantParam.GRAVITY],
        pp[PlantParam.CRANE_HEIGHT],
    )  # fmt: skip
    return ydd, thdd, 0.0, 0.0, 0.0


@jitable
def _planar_swaying(x0: float, x1: float, x3: float, x4: float, f: float, sh: tuple,
                    pp: np.ndarray) -> tuple[float, float, float, float, float]:  # fmt: skip
    """`planar_derivative` with the base's sway acceleration a_y = ``sh[12]``
    (`planar_base_forcing` added to F, then solved as `planar_accelerations` does)."""
    rope, m_t, m_p = (pp[PlantParam.ROPE_LENGTH], pp[PlantParam.TROLLEY_MASS],
                      pp[PlantParam.PAYLOAD_MASS])  # fmt: skip
    M11, M12, M22, F1, F2 = generated_planar_mass_matrix_and_forcing(
        x0, x1, x3, x4, sh[2], sh[9], sh[10], sh[4], sh[5], rope, f, m_t, m_p,
        pp[PlantParam.GRAVITY], pp[PlantParam.CRANE_HEIGHT])  # fmt: skip
    b1, b2 = generated_planar_base_forcing(x1, sh[12], sh[10], rope, m_t, m_p)
    F1, F2 = F1 + b1, F2 + b2
    a2 = M12 / M22
    b2 = F2 / M22
    y_dd = (F1 - M12 * b2) / (M11 - M12 * a2)
    return y_dd, b2 - a2 * y_dd, 0.0, 0.0, 0.0


@jitable
def full_derivative(
    x0: float, x1: float, x2: float, x3: float, x4: float, x5: float, x6: float, x7: float,
    x8: float, x9: float, u: float, u_x: float, sh: tuple, rope: float, rope_dot: float,
    rope_ddot: float, pp: np.ndarray, dp: np.ndarray, do: int, has_drive: bool,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """(ÿ, θ̈, δ̈, ẍ = 0, ë = 0) of the full model with the gantry fixed (generated M, F solved by
    `solve_mass_matrix`) and the rope l, l̇, l̈ given; the arguments as in
    `planar_derivative`."""
    f = _force(u, x3, dp, do, has_drive)
    c = generated_mass_matrix_and_forcing(
        x0, x1, x2, x3, x4, x5, sh[2], sh[3], sh[4], sh[5], sh[6], sh[7], sh[8], rope,
        rope_dot, rope_ddot, f, pp[PlantParam.TROLLEY_MASS], pp[PlantParam.PAYLOAD_MASS],
        pp[PlantParam.GRAVITY], pp[PlantParam.CRANE_HEIGHT], pp[PlantParam.GANTRY_POSITION],
    )  # fmt: skip
    F1, F2, F3 = c[6], c[7], c[8]
    if _base_moves(sh):
        b1, b2, b3 = generated_base_forcing(
            x0, x1, x2, x3, x4, x5, sh[3], sh[4], sh[6], sh[7], rope, rope_dot, sh[11], sh[12],
            sh[13], sh[14], pp[PlantParam.TROLLEY_MASS], pp[PlantParam.PAYLOAD_MASS],
            pp[PlantParam.CRANE_HEIGHT], pp[PlantParam.GANTRY_POSITION])  # fmt: skip
        F1, F2, F3 = F1 + b1, F2 + b2, F3 + b3
    ydd, thdd, dedd, _, _ = solve_mass_matrix(c[0], c[1], c[2], c[3], c[4], c[5], F1, F2,
                                              F3)  # fmt: skip
    return ydd, thdd, dedd, 0.0, 0.0


@jitable
def gantry_derivative(
    x0: float, x1: float, x2: float, x3: float, x4: float, x5: float, x6: float, x7: float,
    x8: float, x9: float, u: float, u_x: float, sh: tuple, rope: float, rope_dot: float,
    rope_ddot: float, pp: np.ndarray, dp: np.ndarray, do: int, has_drive: bool,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """(ÿ, θ̈, δ̈, ẍ, ë = 0) of the gantry model (`derive_gantry`: generated 4×4 M, F solved by
    `solve_gantry_mass_matrix`) with the gantry force ``u_x`` [N]; the arguments as in
    `planar_derivative`."""
    f = _force(u, x3, dp, do, has_drive)
    c = generated_gantry_mass_matrix_and_forcing(
        x6, x0, x1, x2, x7, x3, x4, x5, sh[2], sh[3], sh[4], sh[5], sh[6], sh[7], sh[8], rope,
        rope_dot, rope_ddot, u_x, f, pp[PlantParam.GANTRY_MASS], pp[PlantParam.TROLLEY_MASS],
        pp[PlantParam.PAYLOAD_MASS], pp[PlantParam.GRAVITY], pp[PlantParam.CRANE_HEIGHT],
    )  # fmt: skip
    F1, F2, F3, F4 = c[10], c[11], c[12], c[13]
    if _base_moves(sh):
        b1, b2, b3, b4 = generated_gantry_base_forcing(
            x6, x0, x1, x2, x7, x3, x4, x5, sh[3], sh[4], sh[6], sh[7], rope, rope_dot, sh[11],
            sh[12], sh[13], sh[14], pp[PlantParam.GANTRY_MASS], pp[PlantParam.TROLLEY_MASS],
            pp[PlantParam.PAYLOAD_MASS], pp[PlantParam.CRANE_HEIGHT])  # fmt: skip
        F1, F2, F3, F4 = F1 + b1, F2 + b2, F3 + b3, F4 + b4
    xdd, ydd, thdd, dedd = solve_gantry_mass_matrix(c[0], c[1], c[2], c[3], c[4], c[5], c[6],
                                                    c[7], c[8], c[9], F1, F2, F3,
                                                    F4)  # fmt: skip
    return ydd, thdd, dedd, xdd, 0.0


@jitable
def _elastic_accelerations(
    x0: float, x1: float, x2: float, x3: float, x4: float, x5: float, x6: float, x7: float,
    x8: float, x9: float, u: float, u_x: float, sh: tuple, rope: float, rope_dot: float,
    rope_ddot: float, pp: np.ndarray, dp: np.ndarray, do: int, has_drive: bool,
    gantry_free: bool,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """(ÿ, θ̈, δ̈, ẍ, ë) of the elastic model (`derive_elastic`: generated M, F solved by
    `solve_elastic_mass_matrix`): r = l + e, ṙ = l̇ + ė, the wire's tension
    `elastic_rope_tension` the generalized force −T on r, and ë = r̈ − l̈."""
    f = _force(u, x3, dp, do, has_drive)
    m_p = pp[PlantParam.PAYLOAD_MASS]
    tension = elastic_rope_tension(x8, x9, rope, pp[PlantParam.ROPE_STIFFNESS],
                                   pp[PlantParam.ROPE_DAMPING], m_p)  # fmt: skip
    c = generated_elastic_mass_matrix_and_forcing(
        x6, x0, x1, x2, rope + x8, x7, x3, x4, x5, rope_dot + x9, sh[2], sh[3], sh[4], sh[5],
        sh[6], sh[7], sh[8], u_x, f, tension, pp[PlantParam.GANTRY_MASS],
        pp[PlantParam.TROLLEY_MASS], m_p, pp[PlantParam.GRAVITY], pp[PlantParam.CRANE_HEIGHT],
    )  # fmt: skip
    F1, F2, F3, F4, F5 = c[11], c[12], c[13], c[14], c[15]
    if _base_moves(sh):
        b1, b2, b3, b4, b5 = generated_elastic_base_forcing(
            x6, x0, x1, x2, rope + x8, x7, x3, x4, x5, rope_dot + x9, sh[3], sh[4], sh[6],
            sh[7], sh[11], sh[12], sh[13], sh[14], pp[PlantParam.GANTRY_MASS],
            pp[PlantParam.TROLLEY_MASS], m_p, pp[PlantParam.CRANE_HEIGHT])  # fmt: skip
        F1, F2, F3, F4, F5 = F1 + b1, F2 + b2, F3 + b3, F4 + b4, F5 + b5
    xdd, ydd, thdd, dedd, rdd = solve_elastic_mass_matrix(
        c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], F1, F2, F3, F4,
        F5, gantry_free)  # fmt: skip
    return ydd, thdd, dedd, xdd, rdd - rope_ddot


@jitable
def elastic_derivative(
    x0: float, x1: float, x2: float, x3: float, x4: float, x5: float, x6: float, x7: float,
    x8: float, x9: float, u: float, u_x: float, sh: tuple, rope: float, rope_dot: float,
    rope_ddot: float, pp: np.ndarray, dp: np.ndarray, do: int, has_drive: bool,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """(ÿ, θ̈, δ̈, ẍ = 0, ë) of the elastic rope with the gantry held (`Mode.ELASTIC`);
    the arguments as in `planar_derivative`, the rope l, l̇, l̈ the paid-out length's."""
    return _elastic_accelerations(x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, u, 0.0, sh, rope,
                                  rope_dot, rope_ddot, pp, dp, do, has_drive,
                                  False)  # fmt: skip


@jitable
def elastic_gantry_derivative(
    x0: float, x1: float, x2: float, x3: float, x4: float, x5: float, x6: float, x7: float,
    x8: float, x9: float, u: float, u_x: float, sh: tuple, rope: float, rope_dot: float,
    rope_ddot: float, pp: np.ndarray, dp: np.ndarray, do: int, has_drive: bool,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """(ÿ, θ̈, δ̈, ẍ, ë) of the elastic rope with the gantry actuated by ``u_x`` [N]
    (`Mode.ELASTIC_GANTRY`)."""
    return _elastic_accelerations(x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, u, u_x, sh, rope,
                                  rope_dot, rope_ddot, pp, dp, do, has_drive,
                                  True)  # fmt: skip


def _rk4_steps(
    x: np.ndarray, sp: np.ndarray, grid: np.ndarray, i0: int, n_sub: int, dt: float,
    u: float, u_x: float, hoist_accel: float, pp: np.ndarray, dp: np.ndarray, do: int,
    has_drive: bool,
) -> None:  # fmt: skip
    """``n_sub`` classic RK4 steps of ``dt`` [s] of the plant state ``x`` (`PlantState`) in
    place, from grid point ``i0`` with the inputs ``u`` (trolley) and ``u_x`` (gantry)
    held. The mechanical states are (y, θ, δ, x, e) and their rates (e, the elastic rope's
    stretch, stays 0 with a rigid rope, whose right-hand sides return ë = 0). The
    rope's paid-out length follows l(τ) = l + l̇τ + ½aτ² with the hoist acceleration
    a = ``hoist_accel`` [m/s²] held (exact: it is integrated in closed form). The
    right-hand side is the global ``derivative``, fixed per specialisation
    (`rk4_planar_steps`, `rk4_full_steps`, `rk4_gantry_steps`, `rk4_elastic_steps`,
    `rk4_elastic_gantry_steps`), so that it inlines."""
    hd = 0.5 * dt
    c6 = dt / 6.0
    s0, s1, s2, s3, s4, s5, s6, s7 = x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]
    s8, s9 = x[10], x[11]
    l0, ld0, a = x[8], x[9], hoist_accel
    ta = ship_point(sp, grid, i0)
    for j in range(n_sub):
        i = i0 + 2 * j
        tb = ship_point(sp, grid, i + 1)
        tc = ship_point(sp, grid, i + 2)
        tau = j * dt
        la, lda = l0 + ld0 * tau + 0.5 * a * tau * tau, ld0 + a * tau
        tau = tau + hd
        lb, ldb = l0 + ld0 * tau + 0.5 * a * tau * tau, ld0 + a * tau
        tau = (j + 1) * dt
        lc, ldc = l0 + ld0 * tau + 0.5 * a * tau * tau, ld0 + a * tau
        a3, a4, a5, a7, a9 = derivative(s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, u, u_x, ta, la,
                                        lda, a, pp, dp, do, has_drive)  # fmt: skip
        b0, b1, b2, b6 = s3 + hd * a3, s4 + hd * a4, s5 + hd * a5, s7 + hd * a7
        b8 = s9 + hd * a9
        b3, b4, b5, b7, b9 = derivative(s0 + hd * s3, s1 + hd * s4, s2 + hd * s5, b0, b1, b2,
                                        s6 + hd * s7, b6, s8 + hd * s9, b8, u, u_x, tb, lb,
                                        ldb, a, pp, dp, do, has_drive)  # fmt: skip
        c0, c1, c2, c6_ = s3 + hd * b3, s4 + hd * b4, s5 + hd * b5, s7 + hd * b7
        c8 = s9 + hd * b9
        c3, c4, c5, c7, c9 = derivative(s0 + hd * b0, s1 + hd * b1, s2 + hd * b2, c0, c1, c2,
                                        s6 + hd * b6, c6_, s8 + hd * b8, c8, u, u_x, tb, lb,
                                        ldb, a, pp, dp, do, has_drive)  # fmt: skip
        d0, d1, d2, d6 = s3 + dt * c3, s4 + dt * c4, s5 + dt * c5, s7 + dt * c7
        d8 = s9 + dt * c9
        d3, d4, d5, d7, d9 = derivative(s0 + dt * c0, s1 + dt * c1, s2 + dt * c2, d0, d1, d2,
                                        s6 + dt * c6_, d6, s8 + dt * c8, d8, u, u_x, tc, lc,
                                        ldc, a, pp, dp, do, has_drive)  # fmt: skip
        s0 = s0 + c6 * (s3 + 2.0 * b0 + 2.0 * c0 + d0)
        s1 = s1 + c6 * (s4 + 2.0 * b1 + 2.0 * c1 + d1)
        s2 = s2 + c6 * (s5 + 2.0 * b2 + 2.0 * c2 + d2)
        s6 = s6 + c6 * (s7 + 2.0 * b6 + 2.0 * c6_ + d6)
        s8 = s8 + c6 * (s9 + 2.0 * b8 + 2.0 * c8 + d8)
        s3 = s3 + c6 * (a3 + 2.0 * b3 + 2.0 * c3 + d3)
        s4 = s4 + c6 * (a4 + 2.0 * b4 + 2.0 * c4 + d4)
        s5 = s5 + c6 * (a5 + 2.0 * b5 + 2.0 * c5 + d5)
        s7 = s7 + c6 * (a7 + 2.0 * b7 + 2.0 * c7 + d7)
        s9 = s9 + c6 * (a9 + 2.0 * b9 + 2.0 * c9 + d9)
        ta = tc
    x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7] = s0, s1, s2, s3, s4, s5, s6, s7
    x[10], x[11] = s8, s9
    span = n_sub * dt
    x[8] = l0 + ld0 * span + 0.5 * a * span * span
    x[9] = ld0 + a * span


derivative = full_derivative
rk4_planar_steps = jitable(specialise(_rk4_steps, derivative=planar_derivative))
"""`_rk4_steps` with `planar_derivative`."""
rk4_full_steps = jitable(specialise(_rk4_steps, derivative=full_derivative))
"""`_rk4_steps` with `full_derivative`."""
rk4_gantry_steps = jitable(specialise(_rk4_steps, derivative=gantry_derivative))
"""`_rk4_steps` with `gantry_derivative`."""
rk4_elastic_steps = jitable(specialise(_rk4_steps, derivative=elastic_derivative))
"""`_rk4_steps` with `elastic_derivative`."""
rk4_elastic_gantry_steps = jitable(specialise(_rk4_steps,
                                              derivative=elastic_gantry_derivative))
"""`_rk4_steps` with `elastic_gantry_derivative`."""


@jitable
def rk4_period(
    x: np.ndarray, sp: np.ndarray, grid: np.ndarray, i0: int, n_sub: int, dt: float,
    u: float, u_x: float, hoist_accel: float, pp: np.ndarray, dp: np.ndarray, do: int,
    has_drive: bool, mode: int,
) -> None:  # fmt: skip
    """Advance the plant state ``x`` in place over one control period (`_rk4_steps`) with
    the model of ``mode`` (`Mode`)."""
    if mode == _PLANAR:
        rk4_planar_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do,
                         has_drive)  # fmt: skip
    elif mode == _GANTRY:
        rk4_gantry_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do,
                         has_drive)  # fmt: skip
    elif mode == _ELASTIC:
        rk4_elastic_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do,
                          has_drive)  # fmt: skip
    elif mode == _ELASTIC_GANTRY:
        rk4_elastic_gantry_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do,
                                 has_drive)  # fmt: skip
    else:
        rk4_full_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do,
                       has_drive)  # fmt: skip


@jitable
def rk4_planar_period(
    x: np.ndarray, sp: np.ndarray, grid: np.ndarray, i0: int, n_sub: int, dt: float,
    u: float, u_x: float, hoist_accel: float, pp: np.ndarray, dp: np.ndarray, do: int,
    has_drive: bool, mode: int,
) -> None:  # fmt: skip
    """`rk4_period` of a run known to be planar (a kernel specialised for it compiles only
    the planar model)."""
    rk4_planar_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do, has_drive)


@jitable
def rk4_full_period(
    x: np.ndarray, sp: np.ndarray, grid: np.ndarray, i0: int, n_sub: int, dt: float,
    u: float, u_x: float, hoist_accel: float, pp: np.ndarray, dp: np.ndarray, do: int,
    has_drive: bool, mode: int,
) -> None:  # fmt: skip
    """`rk4_period` of a run known to keep the gantry fixed."""
    rk4_full_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do, has_drive)


@jitable
def rk4_gantry_period(
    x: np.ndarray, sp: np.ndarray, grid: np.ndarray, i0: int, n_sub: int, dt: float,
    u: float, u_x: float, hoist_accel: float, pp: np.ndarray, dp: np.ndarray, do: int,
    has_drive: bool, mode: int,
) -> None:  # fmt: skip
    """`rk4_period` of a run with the gantry actuated."""
    rk4_gantry_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do, has_drive)


@jitable
def rk4_elastic_period(
    x: np.ndarray, sp: np.ndarray, grid: np.ndarray, i0: int, n_sub: int, dt: float,
    u: float, u_x: float, hoist_accel: float, pp: np.ndarray, dp: np.ndarray, do: int,
    has_drive: bool, mode: int,
) -> None:  # fmt: skip
    """`rk4_period` of a run with an elastic rope and the gantry held."""
    rk4_elastic_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do, has_drive)


@jitable
def rk4_elastic_gantry_period(
    x: np.ndarray, sp: np.ndarray, grid: np.ndarray, i0: int, n_sub: int, dt: float,
    u: float, u_x: float, hoist_accel: float, pp: np.ndarray, dp: np.ndarray, do: int,
    has_drive: bool, mode: int,
) -> None:  # fmt: skip
    """`rk4_period` of a run with an elastic rope and the gantry actuated."""
    rk4_elastic_gantry_steps(x, sp, grid, i0, n_sub, dt, u, u_x, hoist_accel, pp, dp, do,
                             has_drive)  # fmt: skip


@jitable
def planar_sample(x: np.ndarray, ship: np.ndarray, f: float, pp: np.ndarray
                  ) -> tuple[float, float, float, float, float, float, float]:  # fmt: skip
    """What the plant shows at a sample of a planar run: the payload position (X, Y, Z)
    [m] in the reference frame, the rope tension T [N] (`planar_rope_tension`, with the
    trolley acceleration ÿ under the applied force ``f`` [N]), the payload's vertical
    velocity (NaN here: a planar run has no landing deck), the trolley acceleration ÿ and
    the gantry's ẍ (0 here) [m/s²], at state ``x`` and ship ``ship`` (`ShipRow`
    values)."""
    sin_phi, cos_phi = ship[ShipRow.SIN_ROLL], ship[ShipRow.COS_ROLL]
    z_ddot = ship[ShipRow.HEAVE_DDOT]
    phi_dot, phi_ddot = ship[ShipRow.ROLL_DOT], ship[ShipRow.ROLL_DDOT]
    rope, m_p, g, h = (pp[PlantParam.ROPE_LENGTH], pp[PlantParam.PAYLOAD_MASS],
                       pp[PlantParam.GRAVITY], pp[PlantParam.CRANE_HEIGHT])
    ydd, _, _, _ = planar_accelerations(x[0], x[1], x[3], x[4], f, z_ddot, sin_phi, cos_phi,
                                        phi_dot, phi_ddot, rope, pp[PlantParam.TROLLEY_MASS],
                                        m_p, g, h)  # fmt: skip
    px, py, pz = generated_planar_payload_position(x[0], x[1], sin_phi, cos_phi,
                                                   ship[ShipRow.HEAVE], rope, h,
                                                   pp[PlantParam.GANTRY_POSITION])  # fmt: skip
    tension = generated_planar_rope_tension(x[0], x[1], x[3], x[4], ydd, z_ddot, sin_phi,
                                            cos_phi, phi_dot, phi_ddot, rope, m_p, g,
                                            h)  # fmt: skip
    a_y = ship[ShipRow.BASE_ACCEL_Y]
    if a_y != 0.0:
        ydd, _, _, _, _ = _planar_swaying(x[0], x[1], x[3], x[4], f, _ship_tuple(ship), pp)
        tension = (generated_planar_rope_tension(x[0], x[1], x[3], x[4], ydd, z_ddot, sin_phi,
                                                 cos_phi, phi_dot, phi_ddot, rope, m_p, g, h)
                   + generated_planar_base_rope_tension(x[1], a_y, m_p))  # fmt: skip
    return px, py, pz, tension, math.nan, ydd, 0.0


@jitable
def full_sample(x: np.ndarray, ship: np.ndarray, f: float, pp: np.ndarray,
                rope_ddot: float) -> tuple[float, float, float, float, float, float,
                                                 float]:  # fmt: skip
    """`planar_sample` of the full model with the gantry fixed (`rope_tension`, ÿ from
    `full_derivative`); the rope length and its rate are the state's, its acceleration the
    hoist's ``rope_ddot`` [m/s²] of the period (the l̈ the RK4 step integrates from this
    sample on): both T, through its −m_p·l̈ term, and ÿ are under it."""
    sh = _ship_tuple(ship)
    rope = x[PlantState.ROPE_LENGTH]
    ydd, _, _, _, _ = full_derivative(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], 0.0,
                                      0.0, f, 0.0, sh, rope, x[PlantState.ROPE_LENGTH_DOT],
                                      rope_ddot, pp, pp, 0, False)  # fmt: skip
    h, xg = pp[PlantParam.CRANE_HEIGHT], pp[PlantParam.GANTRY_POSITION]
    px, py, pz = generated_payload_position(x[0], x[1], x[2], sh[3], sh[6], sh[0], rope, h,
                                            xg)  # fmt: skip
    tension = generated_rope_tension(x[0], x[1], x[2], x[3], x[4], x[5], ydd, sh[2], sh[3],
                                     sh[4], sh[5], sh[6], sh[7], sh[8], rope, rope_ddot,
                                     pp[PlantParam.PAYLOAD_MASS], pp[PlantParam.GRAVITY], h,
                                     xg)  # fmt: skip
    if _base_moves(sh):
        tension += generated_base_rope_tension(xg, x[0], x[1], x[2], 0.0, x[3], x[4], x[5],
                                               sh[3], sh[4], sh[6], sh[7], rope,
                                               x[PlantState.ROPE_LENGTH_DOT], sh[11], sh[12],
                                               sh[13], sh[14], pp[PlantParam.PAYLOAD_MASS],
                                               h)  # fmt: skip
    _, _, vz = generated_payload_velocity(xg, x[0], x[1], x[2], 0.0, x[3], x[4], x[5], sh[1],
                                          sh[3], sh[4], sh[6], sh[7], rope,
                                          x[PlantState.ROPE_LENGTH_DOT], h)  # fmt: skip
    return px, py, pz, tension, vz, ydd, 0.0


@jitable
def gantry_sample(x: np.ndarray, ship: np.ndarray, f: float, f_x: float, pp: np.ndarray,
                  rope_ddot: float) -> tuple[float, float, float, float, float, float,
                                                   float]:  # fmt: skip
    """`planar_sample` of the gantry model (`gantry_rope_tension`, ÿ and ẍ from
    `gantry_derivative` under the trolley force ``f`` and the gantry force ``f_x`` [N]; T,
    ÿ and ẍ under the hoist's ``rope_ddot`` [m/s²], as in `full_sample`)."""
    sh = _ship_tuple(ship)
    rope = x[PlantState.ROPE_LENGTH]
    ydd, _, _, xdd, _ = gantry_derivative(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], 0.0,
                                          0.0, f, f_x, sh, rope,
                                          x[PlantState.ROPE_LENGTH_DOT], rope_ddot, pp, pp, 0,
                                          False)  # fmt: skip
    h = pp[PlantParam.CRANE_HEIGHT]
    px, py, pz = generated_payload_position(x[0], x[1], x[2], sh[3], sh[6], sh[0], rope, h,
                                            x[6])  # fmt: skip
    tension = generated_gantry_rope_tension(x[6], x[0], x[1], x[2], x[7], x[3], x[4], x[5],
                                            xdd, ydd, sh[2], sh[3], sh[4], sh[5], sh[6], sh[7],
                                            sh[8], rope, rope_ddot,
                                            pp[PlantParam.PAYLOAD_MASS],
                                            pp[PlantParam.GRAVITY], h)  # fmt: skip
    if _base_moves(sh):
        tension += generated_base_rope_tension(x[6], x[0], x[1], x[2], x[7], x[3], x[4], x[5],
                                               sh[3], sh[4], sh[6], sh[7], rope,
                                               x[PlantState.ROPE_LENGTH_DOT], sh[11], sh[12],
                                               sh[13], sh[14], pp[PlantParam.PAYLOAD_MASS],
                                               h)  # fmt: skip
    _, _, vz = generated_payload_velocity(x[6], x[0], x[1], x[2], x[7], x[3], x[4], x[5], sh[1],
                                          sh[3], sh[4], sh[6], sh[7], rope,
                                          x[PlantState.ROPE_LENGTH_DOT], h)  # fmt: skip
    return px, py, pz, tension, vz, ydd, xdd


@jitable
def elastic_sample(x: np.ndarray, ship: np.ndarray, f: float, f_x: float, pp: np.ndarray
                   ) -> tuple[float, float, float, float, float]:  # fmt: skip
    """`planar_sample` of a run with an elastic rope (either gantry): the payload hangs at
    the distance r = l + e from the trolley (`generated_payload_position` at r), the
    tension is the wire's, `elastic_rope_tension` (0 when slack), and the vertical velocity
    is `generated_payload_velocity` at r, ṙ = l̇ + ė. The forces do not enter."""
    sh = _ship_tuple(ship)
    rope = x[PlantState.ROPE_LENGTH]
    e, e_dot = x[PlantState.ROPE_STRETCH], x[PlantState.ROPE_STRETCH_DOT]
    r, r_dot = rope + e, x[PlantState.ROPE_LENGTH_DOT] + e_dot
    h = pp[PlantParam.CRANE_HEIGHT]
    px, py, pz = generated_payload_position(x[0], x[1], x[2], sh[3], sh[6], sh[0], r, h,
                                            x[6])  # fmt: skip
    tension = elastic_rope_tension(e, e_dot, rope, pp[PlantParam.ROPE_STIFFNESS],
                                   pp[PlantParam.ROPE_DAMPING],
                                   pp[PlantParam.PAYLOAD_MASS])  # fmt: skip
    _, _, vz = generated_payload_velocity(x[6], x[0], x[1], x[2], x[7], x[3], x[4], x[5], sh[1],
                                          sh[3], sh[4], sh[6], sh[7], r, r_dot, h)  # fmt: skip
    return px, py, pz, tension, vz


@jitable
def sample(x: np.ndarray, ship: np.ndarray, f: float, f_x: float, pp: np.ndarray,
           mode: int, rope_ddot: float) -> tuple:  # fmt: skip
    """`planar_sample`, `full_sample`, `gantry_sample` or `elastic_sample` by ``mode``
    (`Mode`): (X, Y, Z [m], T [N], Ż_p [m/s], ÿ, ẍ [m/s²]); ``rope_ddot`` [m/s²] is the
    hoist's l̈ of the period (it enters the rigid rope's T, ÿ and ẍ; the elastic wire's T
    is its constitutive law's)."""
    if mode == _PLANAR:
        return planar_sample(x, ship, f, pp)
    if mode == _GANTRY:
        return gantry_sample(x, ship, f, f_x, pp, rope_ddot)
    if mode == _ELASTIC or mode == _ELASTIC_GANTRY:
        return sample_elastic_only(x, ship, f, f_x, pp, mode, rope_ddot)
    return full_sample(x, ship, f, pp, rope_ddot)


@jitable
def sample_planar_only(x: np.ndarray, ship: np.ndarray, f: float, f_x: float, pp: np.ndarray,
                       mode: int, rope_ddot: float) -> tuple:  # fmt: skip
    """`sample` of a run known to be planar (the full model is not compiled in)."""
    return planar_sample(x, ship, f, pp)


@jitable
def sample_full_only(x: np.ndarray, ship: np.ndarray, f: float, f_x: float, pp: np.ndarray,
                     mode: int, rope_ddot: float) -> tuple:  # fmt: skip
    """`sample` of a run known to keep the gantry fixed."""
    return full_sample(x, ship, f, pp, rope_ddot)


@jitable
def sample_gantry_only(x: np.ndarray, ship: np.ndarray, f: float, f_x: float,
                       pp: np.ndarray, mode: int, rope_ddot: float) -> tuple:  # fmt: skip
    """`sample` of a run with the gantry actuated."""
    return gantry_sample(x, ship, f, f_x, pp, rope_ddot)


@jitable
def sample_elastic_only(x: np.ndarray, ship: np.ndarray, f: float, f_x: float,
                        pp: np.ndarray, mode: int, rope_ddot: float) -> tuple:  # fmt: skip
    """`sample` of a run with an elastic rope (either gantry): `elastic_sample` and the
    (ÿ, ẍ) of `accelerations_elastic_only`."""
    px, py, pz, tension, vz = elastic_sample(x, ship, f, f_x, pp)
    ydd, xdd = accelerations_elastic_only(x, ship, f, f_x, rope_ddot, pp, mode)
    return px, py, pz, tension, vz, ydd, xdd


@jitable
def accelerations(x: np.ndarray, ship: np.ndarray, f: float, f_x: float, rope_ddot: float,
                  pp: np.ndarray, mode: int) -> tuple[float, float]:  # fmt: skip
    """(ÿ, ẍ) [m/s²] at the state ``x`` and ship point ``ship`` (`ShipRow` values) under
    the trolley force ``f``, the gantry force ``f_x`` [N] and the hoist's l̈ ``rope_ddot``
    [m/s²], with the model of ``mode`` (`Mode`): what the drives' limits act on
    (`seacrane.plant.actuator.axis_limit`). Both are affine in ``f`` and ``f_x``
    (M q̈ = F, with F affine in the forces)."""
    if mode == _PLANAR:
        return accelerations_planar_only(x, ship, f, f_x, rope_ddot, pp, mode)
    if mode == _GANTRY:
        return accelerations_gantry_only(x, ship, f, f_x, rope_ddot, pp, mode)
    if mode == _ELASTIC or mode == _ELASTIC_GANTRY:
        return accelerations_elastic_only(x, ship, f, f_x, rope_ddot, pp, mode)
    return accelerations_full_only(x, ship, f, f_x, rope_ddot, pp, mode)


@jitable
def accelerations_planar_only(x: np.ndarray, ship: np.ndarray, f: float, f_x: float,
                              rope_ddot: float, pp: np.ndarray,
                              mode: int) -> tuple[float, float]:  # fmt: skip
    """`accelerations` of a planar run."""
    sh = _ship_tuple(ship)
    ydd, _, _, _, _ = planar_derivative(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], 0.0,
                                        0.0, f, 0.0, sh, 0.0, 0.0, 0.0, pp, pp, 0,
                                        False)  # fmt: skip
    return ydd, 0.0


@jitable
def accelerations_full_only(x: np.ndarray, ship: np.ndarray, f: float, f_x: float,
                            rope_ddot: float, pp: np.ndarray,
                            mode: int) -> tuple[float, float]:  # fmt: skip
    """`accelerations` of a run with the gantry fixed."""
    sh = _ship_tuple(ship)
    ydd, _, _, _, _ = full_derivative(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], 0.0,
                                      0.0, f, 0.0, sh, x[PlantState.ROPE_LENGTH],
                                      x[PlantState.ROPE_LENGTH_DOT], rope_ddot, pp, pp, 0,
                                      False)  # fmt: skip
    return ydd, 0.0


@jitable
def accelerations_gantry_only(x: np.ndarray, ship: np.ndarray, f: float, f_x: float,
                              rope_ddot: float, pp: np.ndarray,
                              mode: int) -> tuple[float, float]:  # fmt: skip
    """`accelerations` of a run with the gantry actuated."""
    sh = _ship_tuple(ship)
    ydd, _, _, xdd, _ = gantry_derivative(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7],
                                          0.0, 0.0, f, f_x, sh, x[PlantState.ROPE_LENGTH],
                                          x[PlantState.ROPE_LENGTH_DOT], rope_ddot, pp, pp, 0,
                                          False)  # fmt: skip
    return ydd, xdd


@jitable
def accelerations_elastic_only(x: np.ndarray, ship: np.ndarray, f: float, f_x: float,
                               rope_ddot: float, pp: np.ndarray,
                               mode: int) -> tuple[float, float]:  # fmt: skip
    """`accelerations` of a run with an elastic rope: (ÿ, ẍ) of `elastic_derivative` or,
    with the gantry actuated (`Mode.ELASTIC_GANTRY`), `elastic_gantry_derivative`."""
    sh = _ship_tuple(ship)
    e, e_dot = x[PlantState.ROPE_STRETCH], x[PlantState.ROPE_STRETCH_DOT]
    rope, rope_dot = x[PlantState.ROPE_LENGTH], x[PlantState.ROPE_LENGTH_DOT]
    if mode == _ELASTIC_GANTRY:
        ydd, _, _, xdd, _ = elastic_gantry_derivative(x[0], x[1], x[2], x[3], x[4], x[5], x[6],
                                                      x[7], e, e_dot, f, f_x, sh, rope,
                                                      rope_dot, rope_ddot, pp, pp, 0,
                                                      False)  # fmt: skip
        return ydd, xdd
    ydd, _, _, _, _ = elastic_derivative(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], e,
                                         e_dot, f, 0.0, sh, rope, rope_dot, rope_ddot, pp, pp,
                                         0, False)  # fmt: skip
    return ydd, 0.0
