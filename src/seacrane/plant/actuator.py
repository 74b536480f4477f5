"""From a force command to what the trolley feels: limit, delay line and drive; the gantry
force and the hoist drive of the 3-D crane.

A component of the compiled loop (`seacrane.jit.jitable`). Each control period the command
is clipped to the symmetric ``force_limit``, passes the computation delay line (the command
of ``delay_samples`` periods ago comes out) and is held: as the force itself with the ideal
actuator of the paper's simulation study, or, on the rig, as the terminal voltage that the
inverted motor model gives at the velocity estimated from the trolley encoder
(`seacrane.plant.rig.drive_voltage`).

The gantry axis (3-D operation) takes its force command through a symmetric limit, with
no delay and no drive model. The hoist is a speed-servoed winch: it follows a rope-length
profile l_ref(t) (piecewise linear waypoints) with the servo law
v = l̇_ref + sat_b(k·e) + Δl̇, e = l_ref + Δl − l, where a controller may add an offset Δl
(heave compensation) and the position loop is capped on the braking curve √(2·a_max·|e|)
(the rope stops at its target rather than overshooting it); |v| ≤ v_max; the rope
accelerates toward v at most at a_max, with the acceleration held over the control period
(so l(t) is an exact quadratic in each period).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.jit import jitable
from seacrane.plant.rig import DRIVE_SIZE, drive_force, drive_voltage
from seacrane.validation import finite, in_range, positive

__all__ = ["ActuatorLimits", "ActuatorParam", "ActuatorState", "AxisLimit", "Limit",
           "MAX_DELAY", "MAX_HOIST_POINTS", "HoistParameters", "actuate", "axis_limit",
           "gantry_force", "gantry_drive", "hoist_reference", "hoist_acceleration",
           "hoist_law", "hoist_drive", "planned_rope", "pack_actuator",
           "initial_actuator_state"]  # fmt: skip

MAX_HOIST_POINTS = 32
"""Most waypoints of a hoist profile."""

MAX_DELAY = 10
"""Longest delay line [samples]."""


class ActuatorParam(enum.IntEnum):
    """Layout of the actuator vector; the drive (`seacrane.plant.rig.DriveParam`) follows
    from `DRIVE`."""

    FORCE_LIMIT = 0
    """Symmetric force limit [N] (inf: none)."""
    DELAY_SAMPLES = 1
    """Computation delay [samples]."""
    HAS_DRIVE = 2
    """1: the rig's DC drive, 0: the ideal force actuator."""
    SAMPLE_PERIOD = 3
    """T_s of the encoder velocity estimate [s]."""
    DRIVE = 4
    """The trolley drive (`seacrane.plant.rig.DriveParam`, ``DRIVE_SIZE`` entries)."""
    GANTRY_FORCE_LIMIT = 4 + DRIVE_SIZE
    """Symmetric gantry force limit [N] (inf: none)."""
    HAS_HOIST = 5 + DRIVE_SIZE
    """1: the hoist follows its profile, 0: constant rope length."""
    HOIST_SPEED_MAX = 6 + DRIVE_SIZE
    """v_max [m/s]."""
    HOIST_ACCEL_MAX = 7 + DRIVE_SIZE
    """a_max [m/s²]."""
    HOIST_GAIN = 8 + DRIVE_SIZE
    """k, the servo's position gain [1/s]."""
    HOIST_POINTS = 9 + DRIVE_SIZE
    """Waypoints of the profile."""
    HOIST_TIME_CONSTANT = 10 + DRIVE_SIZE
    """τ of the winch motor's speed loop [s] (0: ideal)."""
    HOIST_PROFILE = 11 + DRIVE_SIZE
    """``MAX_HOIST_POINTS`` times [s], then ``MAX_HOIST_POINTS`` rope lengths [m]."""
    HAS_LIMITS = 11 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """1: a trolley or gantry speed, acceleration, jerk or power limit is finite (the drive
    evaluates the model's response at each sample), 0: none (the force passes as before)."""
    TROLLEY_SPEED_MAX = 12 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|ẏ| limit [m/s] (inf: none); the trolley's four limits follow in `AxisLimit` order."""
    TROLLEY_ACCEL_MAX = 13 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|ÿ| limit [m/s²]."""
    TROLLEY_JERK_MAX = 14 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|d³y/dt³| limit [m/s³]."""
    TROLLEY_POWER_MAX = 15 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|f·ẏ| limit [W]."""
    GANTRY_SPEED_MAX = 16 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|ẋ| limit [m/s]; the gantry's four limits follow in `AxisLimit` order."""
    GANTRY_ACCEL_MAX = 17 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|ẍ| limit [m/s²]."""
    GANTRY_JERK_MAX = 18 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|d³x/dt³| limit [m/s³]."""
    GANTRY_POWER_MAX = 19 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|f_x·ẋ| limit [W]."""
    HOIST_JERK_MAX = 20 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|d³l/dt³| limit of the hoist [m/s³] (inf: none)."""
    HOIST_POWER_MAX = 21 + DRIVE_SIZE + 2 * MAX_HOIST_POINTS
    """|T·l̇| limit of the hoist [W] (inf: none)."""


ACTUATOR_SIZE = ActuatorParam.HOIST_POWER_MAX + 1


class AxisLimit(enum.IntEnum):
    """Offsets of an axis's limits from its first entry (`ActuatorParam.TROLLEY_SPEED_MAX`,
    `ActuatorParam.GANTRY_SPEED_MAX`)."""

    SPEED = 0
    ACCEL = 1
    JERK = 2
    POWER = 3


class Limit(enum.IntFlag):
    """Which limits acted on a drive at a sample (the ``*_limits`` signals hold the sum)."""

    FORCE = 1
    """The force limit (``simulation.force_limit``, ``simulation.gantry_force_limit``)."""
    SPEED = 2
    ACCEL = 4
    JERK = 8
    POWER = 16


_FORCE_BIT = float(Limit.FORCE)
_SPEED_BIT = float(Limit.SPEED)
_ACCEL_BIT = float(Limit.ACCEL)
_JERK_BIT = float(Limit.JERK)
_POWER_BIT = float(Limit.POWER)


@dataclass(frozen=True)
class ActuatorLimits:
    """Speed, acceleration, jerk and power limits of the trolley and gantry drives
    (scenario section ``[actuator]``; the force limits stay ``simulation.force_limit`` and
    ``simulation.gantry_force_limit``).

    Every limit is symmetric and ``inf`` means none, so the default (all ``inf``) is the
    paper's ideal force actuator. The plant's drive applies them to the commanded force
    (`docs/model.md`, "Actuator limits").

    Parameters
    ----------
    trolley_speed_max : float
        |ẏ| limit [m/s], > 0.
    trolley_accel_max : float
        |ÿ| limit [m/s²], > 0.
    trolley_jerk_max : float
        |d³y/dt³| limit [m/s³], > 0.
    trolley_power_max : float
        |f_y·ẏ| limit of the trolley motor [W], > 0.
    gantry_speed_max : float
        |ẋ| limit [m/s], > 0.
    gantry_accel_max : float
        |ẍ| limit [m/s²], > 0.
    gantry_jerk_max : float
        |d³x/dt³| limit [m/s³], > 0.
    gantry_power_max : float
        |f_x·ẋ| limit of the gantry motors [W], > 0.
    """

    trolley_speed_max: float = math.inf
    trolley_accel_max: float = math.inf
    trolley_jerk_max: float = math.inf
    trolley_power_max: float = math.inf
    gantry_speed_max: float = math.inf
    gantry_accel_max: float = math.inf
    gantry_jerk_max: float = math.inf
    gantry_power_max: float = math.inf

    def __post_init__(self) -> None:
        units = {"speed": "m/s", "accel": "m/s^2", "jerk": "m/s^3", "power": "W"}
        for name in self.__dataclass_fields__:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or math.isnan(
                    value) or value <= 0.0:  # fmt: skip
                raise SeacraneInputError(
                    f"actuator.{name}: must be a number > 0 [{units[name.split('_')[1]]}] "
                    f"(omit it for no limit), got {value!r}")
            object.__setattr__(self, name, float(value))

    @property
    def any(self) -> bool:
        """True when at least one limit is finite."""
        return any(math.isfinite(getattr(self, n)) for n in self.__dataclass_fields__)


@dataclass(frozen=True)
class HoistParameters:
    """The hoist: a speed-servoed winch following a rope-length profile.

    Parameters
    ----------
    profile : tuple of (float, float)
        Waypoints (t [s], l [m]) of the planned rope length, times strictly increasing from
        t >= 0; l_ref is linear between them and held before the first and after the last.
        At most `MAX_HOIST_POINTS`.
    speed_max : float
        v_max [m/s], > 0.
    accel_max : float
        a_max [m/s²], > 0.
    gain : float
        k [1/s], > 0: position gain of the servo.
    min_length : float
        Shortest rope the hoist may be asked for [m], > 0 (the head block under the trolley).
    time_constant : float
        τ [s], >= 0: the winch motor's speed loop as a first-order lag, l̈ = (v − l̇)/τ
        (within ±a_max); 0 (or anything below the control period) reaches v within one
        period. A DC hoist motor of inertia J, resistance R and torque/EMF constants k_t, k_e
        has τ ≈ J R/(k_t k_e) (its speed loop closed by the drive).
    jerk_max : float
        |d³l/dt³| limit [m/s³], > 0 (inf: none): l̈ changes by at most jerk_max·T_s from
        one period to the next, and the speed is approached on the jerk's braking curve.
    power_max : float
        |T·l̇| limit of the winch motor [W], > 0 (inf: none): the servo speed is capped at
        power_max / T, T the rope tension at the previous sample.
    """

    profile: tuple[tuple[float, float], ...]
    speed_max: float = 0.5
    accel_max: float = 1.0
    gain: float = 5.0
    min_length: float = 0.1
    time_constant: float = 0.0
    jerk_max: float = math.inf
    power_max: float = math.inf

    def __post_init__(self) -> None:
        positive("hoist.speed_max", self.speed_max, "m/s")
        positive("hoist.accel_max", self.accel_max, "m/s^2")
        for name, unit in (("jerk_max", "m/s^3"), ("power_max", "W")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or math.isnan(
                    value) or value <= 0.0:  # fmt: skip
                raise SeacraneInputError(
                    f"hoist.{name}: must be a number > 0 [{unit}] (omit it for no limit), "
                    f"got {value!r}")
            object.__setattr__(self, name, float(value))
        positive("hoist.gain", self.gain, "1/s")
        positive("hoist.min_length", self.min_length, "m")
        in_range("hoist.time_constant", self.time_constant, 0.0, 10.0, "s")
        points = self.profile
        if not isinstance(points, (list, tuple)) or not 1 <= len(points) <= MAX_HOIST_POINTS:
            raise SeacraneInputError(
                f"hoist.profile: must be a list of 1 to {MAX_HOIST_POINTS} [time, length] "
                f"pairs, got {points!r}"[:300])
        clean = []
        for i, pt in enumerate(points):
            if not isinstance(pt, (list, tuple)) or len(pt) != 2:
                raise SeacraneInputError(
                    f"hoist.profile[{i}]: must be a [time, length] pair, got {pt!r}"[:300])
            t = finite(f"hoist.profile[{i}][0]", pt[0], "s")
            length = finite(f"hoist.profile[{i}][1]", pt[1], "m")
            if t < 0.0 or (clean and t <= clean[-1][0]):
                raise SeacraneInputError(
                    f"hoist.profile[{i}][0]: times must be >= 0 and strictly increasing, "
                    f"got {t!r} s" + (f" after {clean[-1][0]!r} s" if clean else ""))
            if length < self.min_length:
                raise SeacraneInputError(
                    f"hoist.profile[{i}][1]: rope length must be >= hoist.min_length "
                    f"({self.min_length:g} m), got {length!r} m")
            clean.append((t, length))
        object.__setattr__(self, "profile", tuple(clean))

    @property
    def initial_length(self) -> float:
        """l_ref at t = 0 [m]."""
        return self.profile[0][1]

    @property
    def longest(self) -> float:
        """The longest rope of the profile [m]."""
        return max(length for _, length in self.profile)


class ActuatorState(enum.IntEnum):
    """Layout of the actuator state: previous trolley encoder sample, the delay line's
    head and its ``MAX_DELAY`` slots."""

    PREVIOUS_TROLLEY_Y = 0
    HEAD = 1
    LINE = 2
    TROLLEY_ACCEL = 2 + MAX_DELAY
    """ÿ the trolley drive applied at the previous sample [m/s²] (its jerk limit)."""
    GANTRY_ACCEL = 3 + MAX_DELAY
    """ẍ the gantry drive applied at the previous sample [m/s²]."""
    HOIST_ACCEL = 4 + MAX_DELAY
    """l̈ of the previous period [m/s²]."""
    ROPE_TENSION = 5 + MAX_DELAY
    """The rope tension at the previous sample [N] (NaN before the first): the hoist's
    power limit."""


ACTUATOR_STATE_SIZE = ActuatorState.ROPE_TENSION + 1


def pack_actuator(force_limit: float | None, delay_samples: int, drive: object | None,
                  sample_period: float, *, gantry_force_limit: float | None = None,
                  hoist: HoistParameters | None = None,
                  limits: ActuatorLimits | None = None) -> np.ndarray:  # fmt: skip
    """The `ActuatorParam` vector (``drive``: a `seacrane.plant.rig.DriveParameters`;
    ``hoist``: the hoist, None for a constant rope; ``limits``: the drives' speed,
    acceleration, jerk and power limits, None for none)."""
    out = np.zeros(ACTUATOR_SIZE)
    lim = ActuatorLimits() if limits is None else limits
    for axis in ("trolley", "gantry"):
        base = ActuatorParam[f"{axis.upper()}_SPEED_MAX"]
        for entry in AxisLimit:
            out[base + entry] = getattr(lim, f"{axis}_{entry.name.lower()}_max")
    out[ActuatorParam.HAS_LIMITS] = 1.0 if lim.any else 0.0
    out[ActuatorParam.HOIST_JERK_MAX] = math.inf
    out[ActuatorParam.HOIST_POWER_MAX] = math.inf
    out[ActuatorParam.FORCE_LIMIT] = math.inf if force_limit is None else force_limit
    out[ActuatorParam.DELAY_SAMPLES] = delay_samples
    out[ActuatorParam.SAMPLE_PERIOD] = sample_period
    if drive is not None:
        out[ActuatorParam.HAS_DRIVE] = 1.0
        out[ActuatorParam.DRIVE : ActuatorParam.DRIVE + DRIVE_SIZE] = drive.pack()  # type: ignore[attr-defined]
    out[ActuatorParam.GANTRY_FORCE_LIMIT] = (math.inf if gantry_force_limit is None
                                             else gantry_force_limit)  # fmt: skip
    if hoist is not None:
        out[ActuatorParam.HAS_HOIST] = 1.0
        out[ActuatorParam.HOIST_SPEED_MAX] = hoist.speed_max
        out[ActuatorParam.HOIST_ACCEL_MAX] = hoist.accel_max
        out[ActuatorParam.HOIST_GAIN] = hoist.gain
        out[ActuatorParam.HOIST_TIME_CONSTANT] = hoist.time_constant
        out[ActuatorParam.HOIST_JERK_MAX] = hoist.jerk_max
        out[ActuatorParam.HOIST_POWER_MAX] = hoist.power_max
        n = len(hoist.profile)
        out[ActuatorParam.HOIST_POINTS] = n
        t0 = ActuatorParam.HOIST_PROFILE
        for i, (t, length) in enumerate(hoist.profile):
            out[t0 + i] = t
            out[t0 + MAX_HOIST_POINTS + i] = length
    return out


def initial_actuator_state() -> np.ndarray:
    """A fresh actuator state: no previous sample, an empty (zero) delay line."""
    out = np.zeros(ACTUATOR_STATE_SIZE)
    out[ActuatorState.PREVIOUS_TROLLEY_Y] = math.nan
    out[ActuatorState.ROPE_TENSION] = math.nan
    return out


BIT_MARGIN = 1e-9
"""A limit counts as acting (its `Limit` bit is set) when the value it clipped was beyond it
by more than this fraction of their sizes: a value on the limit to round-off (a speed at
v_max, an acceleration at a_max held over many samples) is not counted, so that the
time-at-limit metrics do not flip with the last bit (clipping itself is exact)."""


@jitable
def _bit(value: float, limit: float, bit: float) -> float:
    """``bit`` when ``value`` is beyond ``limit`` by more than `BIT_MARGIN`, else 0."""
    if abs(value - limit) > BIT_MARGIN * (abs(value) + abs(limit)):
        return bit
    return 0.0


@jitable
def axis_limit(force: float, accel_free: float, gain: float, velocity: float,
               accel_previous: float, force_limit: float, ap: np.ndarray, base: int
               ) -> tuple[float, float, float]:  # fmt: skip
    """(force [N], acceleration [m/s²], `Limit` bits) of a drive whose axis responds to its
    force f as ẍ = ``accel_free`` + ``gain``·f at this sample (the model's response, a0
    [m/s²] and b [1/kg]) at ``velocity`` [m/s], asked for ``force`` [N].

    The drive is a speed/torque-controlled motor with an ideal inner loop: it delivers the
    acceleration a = a0 + b·f asked for, clipped in turn to

    1. the speed window: v + a·T_s within ±v_max, and a no larger than √(2·j_max·(v_max − |v|))
       toward the limit (the jerk's braking curve: the acceleration can ramp down to 0 by
       the time the speed reaches v_max);
    2. the jerk window: |a − a_prev| ≤ j_max·T_s (``accel_previous``: the acceleration it
       applied at the previous sample);
    3. the acceleration limit ±a_max;

    (a later clip wins over an earlier one), then the force f = (a − a0)/b is clipped to
    the power limit |f·v| ≤ P_max and to the force limit ``force_limit`` [N]. When those
    leave v + a·T_s outside ±v_max (a base motion or a rope pulling harder than the drive
    can), the speed window wins last: the axis is braked to reach ±v_max, with the force
    that takes (beyond the force limit then; the speed bit is set). The limits are the
    `AxisLimit` entries of ``ap`` from ``base``. A force no limit touches is passed as it
    is (no round trip through a)."""
    ts = ap[ActuatorParam.SAMPLE_PERIOD]
    vmax = ap[base + AxisLimit.SPEED]
    amax = ap[base + AxisLimit.ACCEL]
    jmax = ap[base + AxisLimit.JERK]
    pmax = ap[base + AxisLimit.POWER]
    bits = 0.0
    accel = accel_free + gain * force
    target = accel
    if vmax < math.inf:
        room_up = vmax - velocity
        hi = room_up / ts
        room_down = vmax + velocity
        lo = -room_down / ts
        if jmax < math.inf:
            if room_up > 0.0:
                hi = min(hi, math.sqrt(2.0 * jmax * room_up))
            if room_down > 0.0:
                lo = max(lo, -math.sqrt(2.0 * jmax * room_down))
        if target > hi:
            bits += _bit(target, hi, _SPEED_BIT)
            target = hi
        elif target < lo:
            bits += _bit(target, lo, _SPEED_BIT)
            target = lo
    if jmax < math.inf:
        step = jmax * ts
        if target > accel_previous + step:
            bits += _bit(target, accel_previous + step, _JERK_BIT)
            target = accel_previous + step
        elif target < accel_previous - step:
            bits += _bit(target, accel_previous - step, _JERK_BIT)
            target = accel_previous - step
    if target > amax:
        bits += _bit(target, amax, _ACCEL_BIT)
        target = amax
    elif target < -amax:
        bits += _bit(target, -amax, _ACCEL_BIT)
        target = -amax
    if target != accel:
        force = (target - accel_free) / gain
    if pmax < math.inf and abs(force * velocity) > pmax:
        cap = pmax / abs(velocity)
        bits += _bit(abs(force), cap, _POWER_BIT)
        force = cap if force > 0.0 else -cap
    if abs(force) > force_limit:
        bits += _bit(abs(force), force_limit, _FORCE_BIT)
        force = force_limit if force > 0.0 else -force_limit
    if vmax < math.inf:  # the speed holds whatever the base does: a brake, past the others
        applied = accel_free + gain * force
        hi = (vmax - velocity) / ts
        lo = -(vmax + velocity) / ts
        edge = hi if applied > hi else (lo if applied < lo else applied)
        if _bit(applied, edge, _SPEED_BIT) != 0.0:  # beyond round-off: brake to the edge
            bits = float(int(bits) | int(_SPEED_BIT))
            force = (edge - accel_free) / gain
    return force, accel_free + gain * force, bits


@jitable
def actuate(command: float, trolley_y_measured: float, trolley_y_dot: float,
            accel_free: float, gain: float, ap: np.ndarray,
            st: np.ndarray) -> tuple[float, float, float]:  # fmt: skip
    """(held input, trolley force [N], `Limit` bits) for the force ``command`` [N] of this
    sample.

    The command is clipped to the force limit, passes the delay line and, with drive limits
    (`ActuatorParam.HAS_LIMITS`), `axis_limit` with the trolley's response
    ÿ = ``accel_free`` + ``gain``·f [m/s², 1/kg] at this sample. The held input is the
    force [N] with the ideal actuator, the terminal voltage [V] with the rig's drive (the
    force is then the drive's at the true trolley velocity ``trolley_y_dot`` [m/s]).
    ``trolley_y_measured`` [m] is this sample's encoder value; ``st`` (the
    `ActuatorState`) is updated. The force-limit bit refers to this sample's command.
    """
    limit = ap[ActuatorParam.FORCE_LIMIT]
    force = min(max(command, -limit), limit)
    bits = _FORCE_BIT if abs(command) > limit else 0.0
    delay = int(ap[ActuatorParam.DELAY_SAMPLES])
    if delay > 0:
        head = int(st[ActuatorState.HEAD])
        slot = ActuatorState.LINE + head
        out = st[slot]
        st[slot] = force
        head += 1
        st[ActuatorState.HEAD] = 0.0 if head == delay else float(head)
        force = out
    if ap[ActuatorParam.HAS_LIMITS] != 0.0:
        force, accel, more = axis_limit(force, accel_free, gain, trolley_y_dot,
                                        st[ActuatorState.TROLLEY_ACCEL], limit, ap,
                                        ActuatorParam.TROLLEY_SPEED_MAX)  # fmt: skip
        st[ActuatorState.TROLLEY_ACCEL] = accel
        bits = float(int(bits) | int(more))
    held = force
    if ap[ActuatorParam.HAS_DRIVE] != 0.0:
        prev = st[ActuatorState.PREVIOUS_TROLLEY_Y]
        v_hat = 0.0 if math.isnan(prev) else (trolley_y_measured - prev) / ap[
            ActuatorParam.SAMPLE_PERIOD]
        held = drive_voltage(force, v_hat, ap, ActuatorParam.DRIVE)
        force = drive_force(held, trolley_y_dot, ap, ActuatorParam.DRIVE)
    st[ActuatorState.PREVIOUS_TROLLEY_Y] = trolley_y_measured
    return held, force, bits


@jitable
def gantry_force(command: float, ap: np.ndarray) -> float:
    """The gantry force [N] of the command ``command`` [N]: clipped to its limit."""
    limit = ap[ActuatorParam.GANTRY_FORCE_LIMIT]
    return min(max(command, -limit), limit)


@jitable
def gantry_drive(command: float, gantry_x_dot: float, accel_free: float, gain: float,
                 ap: np.ndarray, st: np.ndarray) -> tuple[float, float]:  # fmt: skip
    """(gantry force [N], `Limit` bits) of the command ``command`` [N]: clipped to its
    limit (`gantry_force`) and, with drive limits, `axis_limit` with the gantry's response
    ẍ = ``accel_free`` + ``gain``·f_x [m/s², 1/kg] at the velocity ``gantry_x_dot``
    [m/s]; ``st`` (the `ActuatorState`) is updated."""
    limit = ap[ActuatorParam.GANTRY_FORCE_LIMIT]
    force = gantry_force(command, ap)
    bits = _FORCE_BIT if abs(command) > limit else 0.0
    if ap[ActuatorParam.HAS_LIMITS] != 0.0:
        force, accel, more = axis_limit(force, accel_free, gain, gantry_x_dot,
                                        st[ActuatorState.GANTRY_ACCEL], limit, ap,
                                        ActuatorParam.GANTRY_SPEED_MAX)  # fmt: skip
        st[ActuatorState.GANTRY_ACCEL] = accel
        bits = float(int(bits) | int(more))
    return force, bits


@jitable
def _hoist_segment(t: float, ap: np.ndarray) -> tuple[float, float, float, float]:
    """(l_ref [m], l̇_ref [m/s], the length at the end of the current segment [m], the
    slope of the next segment [m/s]) of the hoist profile at ``t`` [s]."""
    n = int(ap[ActuatorParam.HOIST_POINTS])
    t0 = ActuatorParam.HOIST_PROFILE
    l0 = t0 + MAX_HOIST_POINTS
    if t < ap[t0]:
        nxt = (ap[l0 + 1] - ap[l0]) / (ap[t0 + 1] - ap[t0]) if n > 1 else 0.0
        return ap[l0], 0.0, ap[l0], nxt
    for i in range(1, n):
        ta, tb = ap[t0 + i - 1], ap[t0 + i]
        if t < tb:
            slope = (ap[l0 + i] - ap[l0 + i - 1]) / (tb - ta)
            nxt = 0.0
            if i + 1 < n:
                nxt = (ap[l0 + i + 1] - ap[l0 + i]) / (ap[t0 + i + 1] - tb)
            return ap[l0 + i - 1] + slope * (t - ta), slope, ap[l0 + i], nxt
    return ap[l0 + n - 1], 0.0, ap[l0 + n - 1], 0.0


@jitable
def hoist_reference(t: float, ap: np.ndarray) -> tuple[float, float]:
    """(l_ref [m], l̇_ref [m/s]) of the hoist profile at time ``t`` [s]."""
    ref, ref_dot, _, _ = _hoist_segment(t, ap)
    return ref, ref_dot


@jitable
def hoist_acceleration(t: float, length: float, length_dot: float, offset: float,
                       offset_rate: float, ap: np.ndarray) -> float:  # fmt: skip
    """l̈ [m/s²] held over the period starting at ``t`` [s] from the rope ``length`` [m]
    and ``length_dot`` [m/s]: the servo speed v = l̇_ref + k·e + Δl̇, e = l_ref + Δl − l
    (``offset`` Δl [m], ``offset_rate`` Δl̇ [m/s]; NaN: none), with the position loop
    capped on the braking curve √(2·a_max·|e|) and the speed capped so that the rope can
    slow to the next segment's speed by the segment's end (no overshoot at a waypoint);
    |v| ≤ v_max, approached with the motor's lag τ (reached within the period when τ is
    below it) if |l̈| ≤ a_max allows. 0 without a hoist. (`hoist_drive` adds the jerk and
    power limits.)"""
    a, _, _ = hoist_law(t, length, length_dot, offset, offset_rate, math.inf, ap)
    return a


@jitable
def hoist_law(t: float, length: float, length_dot: float, offset: float,
              offset_rate: float, speed_cap: float,
              ap: np.ndarray) -> tuple[float, float, float]:  # fmt: skip
    """(l̈ [m/s²], `Limit` bits, the servo speed v [m/s]) of `hoist_acceleration` with the
    servo speed also capped at ±``speed_cap`` [m/s] (the power limit; inf: none): the speed
    bit when v_max clipped the servo speed, the power bit when the cap did, the
    acceleration bit when a_max clipped l̈."""
    if ap[ActuatorParam.HAS_HOIST] == 0.0:
        return 0.0, 0.0, 0.0
    ref, ref_dot, end, nxt = _hoist_segment(t, ap)
    if offset != offset:
        offset = 0.0
    if offset_rate != offset_rate:
        offset_rate = 0.0
    vmax = ap[ActuatorParam.HOIST_SPEED_MAX]
    amax = ap[ActuatorParam.HOIST_ACCEL_MAX]
    err = ref + offset - length
    fb = min(ap[ActuatorParam.HOIST_GAIN] * abs(err), math.sqrt(2.0 * amax * abs(err)))
    v = ref_dot + (fb if err >= 0.0 else -fb) + offset_rate
    if ref_dot != 0.0:  # moving along a segment: brake in time for the next one
        direction = 1.0 if ref_dot > 0.0 else -1.0
        remaining = max((end + offset - length) * direction, 0.0)
        cap = max(nxt * direction, 0.0) + math.sqrt(2.0 * amax * remaining)
        if v * direction > cap:
            v = cap * direction
    bits = _bit(abs(v), vmax, _SPEED_BIT) if abs(v) > vmax else 0.0
    v = min(max(v, -vmax), vmax)
    if abs(v) > speed_cap:
        bits += _bit(abs(v), speed_cap, _POWER_BIT)
        v = speed_cap if v > 0.0 else -speed_cap
    lag = max(ap[ActuatorParam.HOIST_TIME_CONSTANT], ap[ActuatorParam.SAMPLE_PERIOD])
    a = (v - length_dot) / lag
    if abs(a) > amax:
        bits += _bit(abs(a), amax, _ACCEL_BIT)
    return min(max(a, -amax), amax), bits, v


@jitable
def hoist_drive(t: float, length: float, length_dot: float, offset: float,
                offset_rate: float, ap: np.ndarray,
                st: np.ndarray) -> tuple[float, float]:  # fmt: skip
    """(l̈ [m/s²] of the period starting at ``t`` [s], `Limit` bits): `hoist_law` with the
    hoist's power limit (the servo speed capped at P_max/T, T the rope tension at the
    previous sample in ``st``) and jerk limit (|l̈ − l̈_prev| ≤ j_max·T_s, and |l̈| no
    larger than √(2·j_max·|v − l̇|), the braking curve of the acceleration toward the
    servo speed v); ``st`` (the `ActuatorState`) is updated. Without either limit it is
    `hoist_acceleration`."""
    pmax = ap[ActuatorParam.HOIST_POWER_MAX]
    jmax = ap[ActuatorParam.HOIST_JERK_MAX]
    cap = math.inf
    tension = st[ActuatorState.ROPE_TENSION]
    if pmax < math.inf and tension > 0.0:
        cap = pmax / tension
    a, bits, v = hoist_law(t, length, length_dot, offset, offset_rate, cap, ap)
    if jmax < math.inf and ap[ActuatorParam.HAS_HOIST] != 0.0:
        ts = ap[ActuatorParam.SAMPLE_PERIOD]
        ramp = math.sqrt(2.0 * jmax * abs(v - length_dot))
        target = a
        if abs(target) > ramp:
            target = ramp if target > 0.0 else -ramp
        prev = st[ActuatorState.HOIST_ACCEL]
        step = jmax * ts
        if target > prev + step:
            target = prev + step
        elif target < prev - step:
            target = prev - step
        if target != a:
            bits += _bit(target, a, _JERK_BIT)
        a = target
    st[ActuatorState.HOIST_ACCEL] = a
    return a, bits


@jitable
def planned_rope(t: float, ap: np.ndarray, rope: float) -> float:
    """The planned rope length at ``t`` [s] [m]: the hoist profile's l_ref, or the constant
    ``rope`` [m] without a hoist."""
    if ap[ActuatorParam.HAS_HOIST] == 0.0:
        return rope
    return hoist_reference(t, ap)[0]
