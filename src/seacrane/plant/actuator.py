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

__all__ = ["ActuatorLimits", "ActuatorParam", "ActuatorState", "MAX_DELAY", "MAX_HOIST_POINTS",
           "HoistParameters", "actuate", "gantry_force", "hoist_reference",
           "hoist_acceleration", "planned_rope", "pack_actuator",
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


ACTUATOR_SIZE = ActuatorParam.HOIST_PROFILE + 2 * MAX_HOIST_POINTS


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
    """

    profile: tuple[tuple[float, float], ...]
    speed_max: float = 0.5
    accel_max: float = 1.0
    gain: float = 5.0
    min_length: float = 0.1
    time_constant: float = 0.0

    def __post_init__(self) -> None:
        positive("hoist.speed_max", self.speed_max, "m/s")
        positive("hoist.accel_max", self.accel_max, "m/s^2")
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


ACTUATOR_STATE_SIZE = ActuatorState.LINE + MAX_DELAY


def pack_actuator(force_limit: float | None, delay_samples: int, drive: object | None,
                  sample_period: float, *, gantry_force_limit: float | None = None,
                  hoist: HoistParameters | None = None) -> np.ndarray:  # fmt: skip
    """The `ActuatorParam` vector (``drive``: a `seacrane.plant.rig.DriveParameters`;
    ``hoist``: the hoist, None for a constant rope)."""
    out = np.zeros(ACTUATOR_SIZE)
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
    return out


@jitable
def actuate(command: float, trolley_y_measured: float, trolley_y_dot: float,
            ap: np.ndarray, st: np.ndarray) -> tuple[float, float]:  # fmt: skip
    """(held input, trolley force [N]) for the force ``command`` [N] of this sample.

    The held input is the force [N] with the ideal actuator, the terminal voltage [V] with
    the drive (the force is then the drive's at the true trolley velocity ``trolley_y_dot``
    [m/s]). ``trolley_y_measured`` [m] is this sample's encoder value; ``st`` (the
    `ActuatorState`) is updated.
    """
    limit = ap[ActuatorParam.FORCE_LIMIT]
    force = min(max(command, -limit), limit)
    delay = int(ap[ActuatorParam.DELAY_SAMPLES])
    if delay > 0:
        head = int(st[ActuatorState.HEAD])
        slot = ActuatorState.LINE + head
        out = st[slot]
        st[slot] = force
        head += 1
        st[ActuatorState.HEAD] = 0.0 if head == delay else float(head)
        force = out
    held = force
    if ap[ActuatorParam.HAS_DRIVE] != 0.0:
        prev = st[ActuatorState.PREVIOUS_TROLLEY_Y]
        v_hat = 0.0 if math.isnan(prev) else (trolley_y_measured - prev) / ap[
            ActuatorParam.SAMPLE_PERIOD]
        held = drive_voltage(force, v_hat, ap, ActuatorParam.DRIVE)
        force = drive_force(held, trolley_y_dot, ap, ActuatorParam.DRIVE)
    st[ActuatorState.PREVIOUS_TROLLEY_Y] = trolley_y_measured
    return held, force


@jitable
def gantry_force(command: float, ap: np.ndarray) -> float:
    """The gantry force [N] of the command ``command`` [N]: clipped to its limit."""
    limit = ap[ActuatorParam.GANTRY_FORCE_LIMIT]
    return min(max(command, -limit), limit)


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
    below it) if |l̈| ≤ a_max allows. 0 without a hoist."""
    if ap[ActuatorParam.HAS_HOIST] == 0.0:
        return 0.0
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
    v = min(max(v, -vmax), vmax)
    lag = max(ap[ActuatorParam.HOIST_TIME_CONSTANT], ap[ActuatorParam.SAMPLE_PERIOD])
    a = (v - length_dot) / lag
    return min(max(a, -amax), amax)


@jitable
def planned_rope(t: float, ap: np.ndarray, rope: float) -> float:
    """The planned rope length at ``t`` [s] [m]: the hoist profile's l_ref, or the constant
    ``rope`` [m] without a hoist."""
    if ap[ActuatorParam.HAS_HOIST] == 0.0:
        return rope
    return hoist_reference(t, ap)[0]
