"""Planned transfers: the minimum-time rest-to-rest move with zero residual sway.

An operator's move is a rest-to-rest transfer of the suspension point over a distance D
within the drive's speed, acceleration and jerk limits, after which the payload hangs
still. For the linearised pendulum under a prescribed suspension-point acceleration a(t)
(the drive tracks its reference, so the acceleration is the input),

.. math::

    \\ddot\\vartheta + \\omega^2 \\vartheta = c\\, a(t), \\qquad \\omega^2 = g/l,

with c = −1/l for the trolley's θ (Y_p = y + l sin θ) and for the gantry channel's −δ
(X_p = x − l sin δ), the move leaves no residual sway when ϑ(T) = ϑ̇(T) = 0.

**The profile.** a(t) is piecewise linear on N equal intervals of h = T/N (a first-order
hold: the jerk is constant on each interval), a(0) = a(T) = 0. Position, velocity and
sway at the knots are linear in the knot accelerations a_0 … a_N (`_knot_maps`, the exact
solution of each interval), so for a fixed T the conditions

* p(T) = D, v(T) = 0, ϑ(T) = ϑ̇(T) = 0 (rest to rest, zero residual sway),
* |a_k| ≤ a_max, |a_{k+1} − a_k| ≤ j_max·h, 0 ≤ sgn(D)·v_k ≤ v_max (no reversal),

are a linear programme (scipy's HiGHS). The minimum time is the least T for which it is
feasible: found by bisection (the feasible set only grows with T); among the feasible
profiles of that T the one of least Σ|a_k| is taken. Without the sway conditions
(``zero_sway=False``) the same programme gives the rigid minimum-time (jerk-limited
bang-bang) profile that an input shaper (`ZvdShapedController`) then shapes itself.

This is the time-optimal rest-to-rest problem of the input-shaping literature (Singer &
Seering, "Preshaping command inputs to reduce system vibration", J. Dyn. Sys. Meas.
Control 112, 1990; Singhose, Seering & Singer, "Residual vibration reduction using vector
diagrams to generate shaped inputs", J. Mech. Des. 116, 1994): its solution under an
acceleration limit is a bang-bang acceleration with extra switches that cancel the
residual vibration, shorter than a ZV-shaped bang-bang by up to half a pendulum period.
Here it is solved numerically, so the speed and jerk limits enter as they are.

Everything the compiled loop needs is packed into a fixed-size block (`PlanParam`,
`pack_plan`) and evaluated at any time by `plan_state` (exact between the knots).
"""

from __future__ import annotations

import enum
import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.jit import jitable

__all__ = ["PLAN_INTERVALS", "PlanParam", "PLAN_SIZE", "MovePlan", "plan_move",
           "minimum_transfer_time", "pack_plan", "no_plan", "plan_state",
           "residual_sway"]  # fmt: skip

PLAN_INTERVALS = 96
"""N, the intervals of a packed plan (the block has a fixed size for the compiled loop)."""
BOUND_INTERVALS = 192
"""N of the reported minimum time `minimum_transfer_time` (finer: closer to the
continuous optimum)."""
_TIME_TOLERANCE = 2e-3
"""Relative bisection tolerance on the minimum time [-]."""


class PlanParam(enum.IntEnum):
    """Layout of a packed plan (`pack_plan`); the knot arrays have N + 1 entries each."""

    ACTIVE = 0
    """1: a planned move; 0: none (the target is held as it is)."""
    START = 1
    """Start position of the move p_0 [m]."""
    DISTANCE = 2
    """D [m]."""
    DURATION = 3
    """T [s] (the move starts at t = 0)."""
    STEP = 4
    """h = T/N [s]."""
    OMEGA = 5
    """ω = √(g/l) of the nominal pendulum at the start [rad/s]."""
    SWAY_GAIN = 6
    """c of ϑ̈ + ω²ϑ = c·a [1/m] at the start (−1/l; 0 for a rigid plan: no sway
    reference)."""
    ACCEL = 7
    """Knot accelerations a_k [m/s²]."""
    POSITION = 7 + (PLAN_INTERVALS + 1)
    """Knot positions p_k − p_0 [m]."""
    VELOCITY = 7 + 2 * (PLAN_INTERVALS + 1)
    """Knot velocities [m/s]."""
    SWAY = 7 + 3 * (PLAN_INTERVALS + 1)
    """Knot sway ϑ_k [rad]."""
    SWAY_RATE = 7 + 4 * (PLAN_INTERVALS + 1)
    """Knot sway rates ϑ̇_k [rad/s]."""
    INTERVAL_OMEGA = 7 + 5 * (PLAN_INTERVALS + 1)
    """ω_k of each interval [rad/s] (the rope at its middle; N + 1 entries, the last
    repeats)."""
    INTERVAL_GAIN = 7 + 6 * (PLAN_INTERVALS + 1)
    """c_k = −1/l_k of each interval [1/m] (0: a rigid plan)."""


PLAN_SIZE = PlanParam.INTERVAL_GAIN + PLAN_INTERVALS + 1
"""Length of a packed plan."""


@dataclass(frozen=True)
class MovePlan:
    """A planned rest-to-rest move of the suspension point.

    Attributes
    ----------
    distance : float
        D [m] (signed).
    duration : float
        T [s].
    accelerations : tuple of float
        a_k at the N + 1 knots t_k = k·T/N [m/s²] (piecewise linear between them).
    rope_length : float
        l of the nominal pendulum [m].
    gravity : float
        g [m/s²].
    zero_sway : bool
        True: planned for zero residual sway (the sway reference is the pendulum's
        response); False: a rigid profile (no sway reference).
    rope_profile : tuple of (float, float) or None
        The hoist's planned rope (t [s], l [m]) waypoints where the rope changes during
        the move (`interval_ropes`); None: the constant ``rope_length``.
    """

    distance: float
    duration: float
    accelerations: tuple[float, ...]
    rope_length: float
    gravity: float
    zero_sway: bool
    rope_profile: tuple[tuple[float, float], ...] | None = None

    def __post_init__(self) -> None:  # a tuple: the plan is hashable (a cache key)
        object.__setattr__(self, "accelerations",
                           tuple(float(a) for a in np.asarray(self.accelerations).ravel()))

    @property
    def intervals(self) -> int:
        """N."""
        return len(self.accelerations) - 1

    @property
    def omega(self) -> float:
        """ω = √(g/l) [rad/s]."""
        return math.sqrt(self.gravity / self.rope_length)

    def ropes(self) -> tuple[np.ndarray, np.ndarray]:
        """(l_k [m], l̇_k [m/s]) of each interval (`interval_ropes`)."""
        return interval_ropes(self.intervals, self.duration, self.rope_length,
                              self.rope_profile)  # fmt: skip

    def knots(self) -> np.ndarray:
        """(N + 1, 4): position from the start [m], velocity [m/s], sway ϑ [rad] and its
        rate [rad/s] at the knots (the sway of the nominal pendulum, c = −1/l)."""
        ropes, rates = self.ropes()
        maps = _knot_maps(self.intervals, self.duration, self.gravity, ropes, rates)
        return np.einsum("kij,j->ki", maps, np.asarray(self.accelerations))

    def peak_speed(self) -> float:
        """max |v| at the knots [m/s]."""
        return float(np.max(np.abs(self.knots()[:, 1])))


def _interval_maps(h: float, omega: float, c: float) -> tuple[np.ndarray, np.ndarray,
                                                              np.ndarray]:  # fmt: skip
    """The exact map of one interval: z_{k+1} = Φ z_k + G0 a_k + G1 a_{k+1} for
    z = (p, v, ϑ, ϑ̇) under the linear a(s) = a_k + (a_{k+1} − a_k) s/h."""
    cw, sw = math.cos(omega * h), math.sin(omega * h)
    w2 = omega * omega
    phi = np.array([[1.0, h, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0],
                    [0.0, 0.0, cw, sw / omega], [0.0, 0.0, -omega * sw, cw]])  # fmt: skip
    # ϑ(s) = c a(s)/ω² + A cos ωs + B sin ωs, A = ϑ_k − c a_k/ω², B = (ϑ̇_k − c σ/ω²)/ω,
    # σ = (a_{k+1} − a_k)/h: the a_k and a_{k+1} parts of ϑ_{k+1}, ϑ̇_{k+1}
    g0 = np.array([h * h / 3.0, h / 2.0,
                   c / w2 * (-cw + sw / (omega * h)),
                   c / w2 * (-1.0 / h + omega * sw + cw / h)])  # fmt: skip
    g1 = np.array([h * h / 6.0, h / 2.0,
                   c / w2 * (1.0 - sw / (omega * h)),
                   c / w2 * (1.0 / h - cw / h)])  # fmt: skip
    return phi, g0, g1


def _hoisting_maps(h: float, gravity: float, rope: float,
                   rate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """`_interval_maps` of a rope paid out at l̇ = ``rate`` [m/s] about l = ``rope`` [m]:
    the linearised l ϑ̈ + 2 l̇ ϑ̇ + g ϑ = −a with l, l̇ frozen at the interval's middle,
    solved by the matrix exponential of (ϑ, ϑ̇, a_k, σ·s, σ)."""
    from scipy.linalg import expm

    a = np.zeros((5, 5))
    a[0, 1] = 1.0
    a[1, 0], a[1, 1] = -gravity / rope, -2.0 * rate / rope
    a[1, 2] = a[1, 3] = -1.0 / rope
    a[3, 4] = 1.0
    e = expm(a * h)
    phi = np.array([[1.0, h, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0],
                    [0.0, 0.0, e[0, 0], e[0, 1]], [0.0, 0.0, e[1, 0], e[1, 1]]])  # fmt: skip
    # a_k enters as itself and through σ = (a_{k+1} − a_k)/h
    g0 = np.array([h * h / 3.0, h / 2.0, e[0, 2] - e[0, 4] / h, e[1, 2] - e[1, 4] / h])
    g1 = np.array([h * h / 6.0, h / 2.0, e[0, 4] / h, e[1, 4] / h])
    return phi, g0, g1


def interval_ropes(n: int, duration: float, rope_length: float,
                   profile: tuple[tuple[float, float], ...] | None,
                   ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """(l_k [m], l̇_k [m/s]) at the middle of each of the ``n`` intervals of a move of
    ``duration`` [s]: the hoist's planned rope (``profile``, (t [s], l [m]) waypoints,
    linear between them, held outside) or the constant ``rope_length`` [m]."""
    if profile is None or duration == 0.0:
        return np.full(n, float(rope_length)), np.zeros(n)
    times = np.array([p[0] for p in profile])
    lengths = np.array([p[1] for p in profile])
    mid = (np.arange(n) + 0.5) * (duration / n)
    ropes = np.interp(mid, times, lengths)
    if len(times) < 2:
        return ropes, np.zeros(n)
    seg = np.clip(np.searchsorted(times, mid, side="right") - 1, 0, len(times) - 2)
    slopes = np.diff(lengths) / np.diff(times)
    inside = (mid >= times[0]) & (mid < times[-1])
    return ropes, np.where(inside, slopes[seg], 0.0)


def _knot_maps(n: int, duration: float, gravity: float, ropes: np.ndarray,
               rates: np.ndarray) -> np.ndarray:  # fmt: skip
    """(N + 1, 4, N + 1): the knot states z_k = M_k a as linear maps of the knot
    accelerations (z_0 = 0), the rope of interval k ``ropes[k]`` [m] paid out at
    ``rates[k]`` [m/s]."""
    h = duration / n
    maps = np.zeros((n + 1, 4, n + 1))
    cache: dict[tuple[float, float], tuple] = {}
    for k in range(n):
        key = (float(ropes[k]), float(rates[k]))
        if key not in cache:
            cache[key] = (_interval_maps(h, math.sqrt(gravity / key[0]), -1.0 / key[0])
                          if key[1] == 0.0 else _hoisting_maps(h, gravity, *key))
        phi, g0, g1 = cache[key]
        maps[k + 1] = phi @ maps[k]
        maps[k + 1][:, k] += g0
        maps[k + 1][:, k + 1] += g1
    return maps


def _solve(n: int, duration: float, distance: float, gravity: float, rope_length: float,
           profile: tuple[tuple[float, float], ...] | None, speed_max: float,
           accel_max: float, jerk_max: float, zero_sway: bool) -> np.ndarray | None:  # fmt: skip
    """The knot accelerations of least Σ|a_k| that move ``distance`` in ``duration``
    within the limits (None: infeasible)."""
    from scipy.optimize import linprog

    ropes, rates = interval_ropes(n, duration, rope_length, profile)
    maps = _knot_maps(n, duration, gravity, ropes, rates)
    omega = math.sqrt(gravity / float(ropes[-1]))
    c = -1.0 / float(ropes[-1])
    h = duration / n
    m = n + 1
    # variables: a (m), u (m) with u >= |a|; minimise Σ u
    cost = np.concatenate([np.zeros(m), np.ones(m)])
    eye = np.eye(m)
    rows = [np.hstack([eye, -eye]), np.hstack([-eye, -eye])]
    rhs = [np.zeros(m), np.zeros(m)]
    if math.isfinite(jerk_max):
        diff = np.zeros((n, m))
        diff[np.arange(n), np.arange(n)] = -1.0
        diff[np.arange(n), np.arange(1, m)] = 1.0
        rows += [np.hstack([diff, np.zeros((n, m))]), np.hstack([-diff, np.zeros((n, m))])]
        rhs += [np.full(n, jerk_max * h), np.full(n, jerk_max * h)]
    sign = 1.0 if distance >= 0.0 else -1.0
    vel = sign * maps[:, 1, :]
    rows.append(np.hstack([-vel, np.zeros((m, m))]))  # no reversal
    rhs.append(np.zeros(m))
    if math.isfinite(speed_max):
        rows.append(np.hstack([vel, np.zeros((m, m))]))
        rhs.append(np.full(m, speed_max))
    eq_rows = [maps[n, 0], maps[n, 1]]
    eq_rhs = [distance, 0.0]
    if zero_sway:
        eq_rows += [maps[n, 2] * omega / abs(c), maps[n, 3] / abs(c)]  # scaled to metres
        eq_rhs += [0.0, 0.0]
    ends = np.zeros((2, m))
    ends[0, 0] = ends[1, n] = 1.0
    a_eq = np.vstack([np.hstack([np.array(eq_rows), np.zeros((len(eq_rows), m))]),
                      np.hstack([ends, np.zeros((2, m))])])  # fmt: skip
    b_eq = np.concatenate([eq_rhs, [0.0, 0.0]])
    bounds = [(-accel_max, accel_max)] * m + [(0.0, None)] * m
    res = linprog(cost, A_ub=np.vstack(rows), b_ub=np.concatenate(rhs), A_eq=a_eq, b_eq=b_eq,
                  bounds=bounds, method="highs")  # fmt: skip
    if res.status != 0:
        return None
    return np.asarray(res.x[:m], dtype=float)


def _lower_bound(distance: float, speed_max: float, accel_max: float) -> float:
    """The rigid bang-bang time [s] (no jerk limit, no sway): a lower bound of T."""
    d = abs(distance)
    t_accel = math.sqrt(d / accel_max)
    if math.isfinite(speed_max) and accel_max * t_accel > speed_max:
        return d / speed_max + speed_max / accel_max
    return 2.0 * t_accel


def _check_limits(speed_max: float, accel_max: float, jerk_max: float) -> None:
    for name, value in (("speed_max", speed_max), ("accel_max", accel_max),
                        ("jerk_max", jerk_max)):  # fmt: skip
        if not value > 0.0:
            raise SeacraneInputError(f"reference: the plan needs {name} > 0, got {value!r}")
    if not math.isfinite(accel_max):
        raise SeacraneInputError("reference: a planned move needs a finite acceleration limit")


@functools.lru_cache(maxsize=256)
def plan_move(distance: float, rope_length: float, gravity: float, speed_max: float,
              accel_max: float, jerk_max: float = math.inf, *, zero_sway: bool = True,
              duration: float | None = None, intervals: int = PLAN_INTERVALS,
              rope_profile: tuple[tuple[float, float], ...] | None = None,
              ) -> MovePlan:  # fmt: skip
    """The minimum-time rest-to-rest move (or, with ``duration``, the move of that
    duration of least Σ|a_k|).

    Parameters
    ----------
    distance : float
        D [m], signed.
    rope_length, gravity : float
        l [m] and g [m/s²] of the nominal pendulum.
    speed_max, accel_max, jerk_max : float
        v_max [m/s] (inf: none), a_max [m/s²] (finite), j_max [m/s³] (inf: none).
    zero_sway : bool
        True: zero residual sway of the linearised pendulum; False: the rigid profile.
    duration : float, optional
        T [s]: plan a move of exactly this duration (at least the minimum time; used to
        make the trolley and the gantry end together).
    intervals : int
        N.
    rope_profile : tuple of (float, float), optional
        The hoist's planned rope, (t [s], l [m]) waypoints: the move is planned for the
        pendulum whose rope changes so (re-planned as the rope changes while hoisting);
        ``rope_length`` is then its length at the start.

    Returns
    -------
    MovePlan
    """
    _check_limits(speed_max, accel_max, jerk_max)
    # solved in the pendulum's own units (length l, time √(l/g), acceleration g): a
    # Froude-scaled crane solves the same programme, so its plan is the scaled plan
    length, tau = float(rope_length), math.sqrt(rope_length / gravity)
    profile = rope_profile if zero_sway else None
    unit_profile = None if profile is None else tuple(
        (float(t) / tau, float(rope) / length) for t, rope in profile)  # fmt: skip
    t_n, a_n = _unit_plan(_unit(distance / length), _unit(speed_max * tau / length),
                          _unit(accel_max / gravity), _unit(jerk_max * tau / gravity),
                          zero_sway, None if duration is None else _unit(duration / tau),
                          intervals, None if unit_profile is None else tuple(
                              (_unit(t), _unit(rope)) for t, rope in unit_profile))  # fmt: skip
    return MovePlan(distance, duration if duration is not None else t_n * tau,
                    np.asarray(a_n) * gravity, rope_length, gravity, zero_sway, profile)


def _unit(value: float) -> float:
    """A dimensionless argument rounded to 12 significant digits: the same crane at
    another Froude scale (its lengths' and times' last bits rounded differently) solves the
    very same programme."""
    return float(f"{value:.12g}") if math.isfinite(value) else value


@functools.lru_cache(maxsize=256)
def _unit_plan(distance: float, speed_max: float, accel_max: float, jerk_max: float,
               zero_sway: bool, duration: float | None, intervals: int,
               profile: tuple[tuple[float, float], ...] | None,
               ) -> tuple[float, tuple[float, ...]]:  # fmt: skip
    """`plan_move` on the pendulum of unit length under unit gravity (every argument in
    those units): (T, knot accelerations)."""
    rope_length, gravity = 1.0, 1.0
    omega = math.sqrt(gravity / max([rope_length] + [p[1] for p in (profile or ())]))

    def solve(t: float) -> np.ndarray | None:
        return _solve(intervals, t, distance, gravity, rope_length, profile, speed_max,
                      accel_max, jerk_max, zero_sway)  # fmt: skip

    def made(t: float, a: Any) -> tuple[float, tuple[float, ...]]:
        return float(t), tuple(float(x) for x in np.asarray(a))

    if distance == 0.0:
        return made(0.0, np.zeros(intervals + 1))
    if duration is not None:
        a = solve(duration)
        if a is None:
            raise SeacraneInputError(f"reference: no move of {distance:g} rope lengths in "
                                     f"{duration:g} pendulum time units within the "
                                     f"limits")  # fmt: skip
        return made(duration, a)
    lo = _lower_bound(distance, speed_max, accel_max)
    period = 2.0 * math.pi / omega
    hi = lo + (0.5 * period if zero_sway else 0.0)  # a ZV-shaped bang-bang is feasible
    if math.isfinite(jerk_max):
        hi += 2.0 * accel_max / jerk_max
    hi *= 1.05
    a_hi = solve(hi)
    for _ in range(12):
        if a_hi is not None:
            break
        lo, hi = hi, hi * 1.5
        a_hi = solve(hi)
    if a_hi is None:
        raise SeacraneInputError("reference: found no move within the limits")
    while hi - lo > _TIME_TOLERANCE * hi:
        mid = 0.5 * (lo + hi)
        a_mid = solve(mid)
        if a_mid is None:
            lo = mid
        else:
            hi, a_hi = mid, a_mid
    return made(hi, a_hi)


def minimum_transfer_time(distance: float, rope_length: float, gravity: float,
                          speed_max: float, accel_max: float, jerk_max: float = math.inf,
                          rope_profile: tuple[tuple[float, float], ...] | None = None,
                          ) -> float:  # fmt: skip
    """The minimum time [s] of a rest-to-rest move of ``distance`` [m] with zero residual
    sway of the linearised pendulum of length ``rope_length`` [m] (or the hoist's
    ``rope_profile``; g [m/s²]) within v_max [m/s], a_max [m/s²] and j_max [m/s³], on the
    fine grid `BOUND_INTERVALS`: the reported ``transfer_time_bound_s``."""
    if distance == 0.0:
        return 0.0
    return plan_move(distance, rope_length, gravity, speed_max, accel_max, jerk_max,
                     intervals=BOUND_INTERVALS, rope_profile=rope_profile).duration  # fmt: skip


def residual_sway(plan: MovePlan, rope_length: float) -> float:
    """The residual sway amplitude [rad] after ``plan`` of a pendulum of length
    ``rope_length`` [m] (another rope than the plan's: its robustness), √(ϑ² + (ϑ̇/ω)²)
    at the end."""
    omega = math.sqrt(plan.gravity / rope_length)
    if plan.duration == 0.0:
        return 0.0
    n = plan.intervals
    maps = _knot_maps(n, plan.duration, plan.gravity, np.full(n, float(rope_length)),
                      np.zeros(n))  # fmt: skip
    z = maps[-1] @ np.asarray(plan.accelerations)
    return float(math.hypot(z[2], z[3] / omega))


def no_plan() -> np.ndarray:
    """The block of no planned move (`PlanParam.ACTIVE` = 0)."""
    return np.zeros(PLAN_SIZE)


def pack_plan(plan: MovePlan | None, start: float) -> np.ndarray:
    """The `PlanParam` block of ``plan`` starting at ``start`` [m] (None: `no_plan`)."""
    if plan is None:
        return no_plan()
    return _packed(plan, float(start)).copy()


@functools.lru_cache(maxsize=256)
def _packed(plan: MovePlan, start: float) -> np.ndarray:
    """`pack_plan`, built once per plan (its knots cost a few ms; tune and campaigns
    build many controllers of one plan)."""
    out = no_plan()
    if plan.intervals != PLAN_INTERVALS:
        raise ValueError(f"a packed plan has {PLAN_INTERVALS} intervals, got {plan.intervals}")
    knots = plan.knots()
    n1 = PLAN_INTERVALS + 1
    out[PlanParam.ACTIVE] = 1.0
    out[PlanParam.START] = start
    out[PlanParam.DISTANCE] = plan.distance
    out[PlanParam.DURATION] = plan.duration
    out[PlanParam.STEP] = plan.duration / PLAN_INTERVALS
    out[PlanParam.OMEGA] = plan.omega
    out[PlanParam.SWAY_GAIN] = -1.0 / plan.rope_length if plan.zero_sway else 0.0
    ropes, _ = plan.ropes()
    ropes = np.append(ropes, ropes[-1])
    out[PlanParam.INTERVAL_OMEGA : PlanParam.INTERVAL_OMEGA + n1] = np.sqrt(plan.gravity
                                                                            / ropes)
    if plan.zero_sway:
        out[PlanParam.INTERVAL_GAIN : PlanParam.INTERVAL_GAIN + n1] = -1.0 / ropes
    out[PlanParam.ACCEL : PlanParam.ACCEL + n1] = plan.accelerations
    out[PlanParam.POSITION : PlanParam.POSITION + n1] = knots[:, 0]
    out[PlanParam.VELOCITY : PlanParam.VELOCITY + n1] = knots[:, 1]
    if plan.zero_sway:
        out[PlanParam.SWAY : PlanParam.SWAY + n1] = knots[:, 2]
        out[PlanParam.SWAY_RATE : PlanParam.SWAY_RATE + n1] = knots[:, 3]
    return out


@jitable
def plan_state(cp: np.ndarray, off: int, t: float, clock: float) -> tuple:
    """The plan at ``cp[off:]`` (`PlanParam`) at plan time ``clock`` [s] (the sample
    time ``t`` [s] is not used by the profile itself: the plan's clock may run slower than
    time, `plan_clock`): (p [m], v [m/s], a [m/s²], ϑ [rad], ϑ̇ [rad/s]), the position
    absolute (start + distance at the end), the sway that of the nominal pendulum."""
    start = cp[off + PlanParam.START]
    duration = cp[off + PlanParam.DURATION]
    if clock <= 0.0:
        return start, 0.0, 0.0, 0.0, 0.0
    if clock >= duration:
        return start + cp[off + PlanParam.DISTANCE], 0.0, 0.0, 0.0, 0.0
    h = cp[off + PlanParam.STEP]
    k = int(clock / h)
    if k > PLAN_INTERVALS - 1:
        k = PLAN_INTERVALS - 1
    s = clock - k * h
    a0 = cp[off + PlanParam.ACCEL + k]
    slope = (cp[off + PlanParam.ACCEL + k + 1] - a0) / h
    p0 = cp[off + PlanParam.POSITION + k]
    v0 = cp[off + PlanParam.VELOCITY + k]
    a = a0 + slope * s
    v = v0 + a0 * s + 0.5 * slope * s * s
    p = p0 + v0 * s + 0.5 * a0 * s * s + slope * s * s * s / 6.0
    c = cp[off + PlanParam.INTERVAL_GAIN + k]
    if c == 0.0:
        return start + p, v, a, 0.0, 0.0
    w = cp[off + PlanParam.INTERVAL_OMEGA + k]
    w2 = w * w
    big_a = cp[off + PlanParam.SWAY + k] - c * a0 / w2
    big_b = (cp[off + PlanParam.SWAY_RATE + k] - c * slope / w2) / w
    cw, sw = math.cos(w * s), math.sin(w * s)
    th = c * a / w2 + big_a * cw + big_b * sw
    thd = c * slope / w2 - big_a * w * sw + big_b * w * cw
    return start + p, v, a, th, thd


# ---------------------------------------------------------------------------------------
# The scenario's reference: which kind, and what the plan leaves the compensation

REFERENCE_KINDS = ("step", "planned")
"""``[reference] kind``: the paper's step to Y_d, or the planned transfer."""
ACCEL_MARGIN = 0.9
"""The plan uses this fraction of the acceleration the compensation leaves (the rest is
the feedback's)."""
SPEED_MARGIN = 0.95
"""The fraction of the speed limit the plan uses."""
JERK_MARGIN = 0.8
"""The fraction of the jerk limit the plan uses."""
COMPENSATION_SHARE = 0.5
"""Compensation that needs the drive's whole acceleration limit or more is scaled back to
this share of it (`MotionPlan.compensation_scale`), with a warning."""
PEAK_FACTOR = 3.0
"""The compensation's need is min(its peak, this × its RMS) over the run's ship motion
(a harmonic's peak; 3σ of an irregular sea's)."""
DEFAULT_ACCEL = 0.1
"""Without a finite acceleration limit the plan takes this fraction of g [-]."""


@dataclass(frozen=True)
class ReferenceSettings:
    """``[reference]``: how the payload is moved to its target.

    Parameters
    ----------
    kind : str
        ``"planned"`` (the files' default): the minimum-time rest-to-rest move with zero
        residual sway within the drives' limits (`plan_move`), which every built-in
        controller tracks; ``"step"``: the paper's step to Y_d (every paper scenario).
    """

    kind: str = "step"

    def __post_init__(self) -> None:
        if self.kind not in REFERENCE_KINDS:
            raise SeacraneInputError(
                f"reference.kind: must be one of {', '.join(map(repr, REFERENCE_KINDS))} "
                f"(\"planned\": a minimum-time move within the drive's limits; \"step\": the "
                f"paper's step to the target), got {self.kind!r}")

    @property
    def planned(self) -> bool:
        """True for a planned transfer."""
        return self.kind == "planned"


def compensation_need(values: np.ndarray) -> float:
    """The acceleration [m/s²] the compensating reference asks of a drive over a run, from
    its samples ``values`` [m/s²]: min(max |a|, `PEAK_FACTOR`·RMS) (0 for none)."""
    v = np.asarray(values, dtype=float)
    if v.size == 0 or not np.all(np.isfinite(v)):
        return 0.0
    return float(min(np.max(np.abs(v)), PEAK_FACTOR * math.sqrt(float(np.mean(v * v)))))
