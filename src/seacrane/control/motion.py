"""A scenario's planned motion: the transfers every built-in controller tracks and what the
compensation may ask of the drives (`MotionPlan`, docs/controllers.md "Planned transfers").

For each axis (the trolley; the gantry for the 3-D controllers):

1. the acceleration limit a_lim = min(a_max, f_max/M) of the drive (M the mass it moves;
   without either, `seacrane.control.planner.DEFAULT_ACCEL`·g for the plan only);
2. the compensation's need a_comp: the acceleration the compensating reference (eq. (4) and
   its gantry counterpart, the base's motion where the references follow it) asks over the
   run's ship motion (`compensation_need`);
3. where a_comp reaches a_lim (the drive cannot give it) the compensation is scaled back
   to `COMPENSATION_SHARE`·a_lim (``compensation_scale`` < 1, `reference_warnings` says
   so): asking more runs the loop away at the limit;
4. the plan (``[reference] kind = "planned"``) takes what is left,
   (a_lim − c·a_comp)·`ACCEL_MARGIN`, `SPEED_MARGIN`·v_max and `JERK_MARGIN`·j_max:
   the minimum-time rest-to-rest move with zero residual sway (`plan_move`, for the
   hoist's planned rope where the scenario hoists during the move; the ZVD
   shaper gets the rigid profile and shapes it itself); the trolley's and the gantry's
   moves end together (the shorter is re-planned to the longer's duration).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from seacrane.control.measurement import MotionPlan
from seacrane.control.planner import (
    ACCEL_MARGIN,
    COMPENSATION_SHARE,
    DEFAULT_ACCEL,
    JERK_MARGIN,
    SPEED_MARGIN,
    MovePlan,
    compensation_need,
    plan_move,
)
from seacrane.control.trajectory import compensated_gantry_reference, compensated_reference
from seacrane.jit import interpreted

__all__ = ["motion_for", "axis_limits", "compensation_needs", "reference_warnings",
           "rope_profile"]

NEED_SAMPLES_PER_TIME_UNIT = 20
"""The compensation's need is sampled every √(l/g)/20 [s] (the pendulum's own time unit:
the same grid, in scaled time, for a Froude-scaled crane)."""
_NEEDS: dict[int, tuple[Any, tuple[float, float]]] = {}
"""id(ship) → (ship, needs): a scenario's ship is immutable, and tune and campaigns build
many controllers for one."""


def axis_limits(sc: Any, gantry: bool) -> tuple[float, float, float, float]:
    """(a_lim [m/s²], the drive's own acceleration limit [m/s²] (inf: none), v_max [m/s],
    j_max [m/s³]) of the trolley or the gantry drive of scenario ``sc``."""
    act, crane, sim = sc.actuator, sc.nominal.crane, sc.simulation
    if gantry:
        mass = crane.gantry_mass + crane.trolley_mass + crane.payload_mass
        force = sim.gantry_force_limit
        accel, speed, jerk = act.gantry_accel_max, act.gantry_speed_max, act.gantry_jerk_max
    else:
        mass = crane.trolley_mass + crane.payload_mass
        force = sim.force_limit
        accel, speed, jerk = act.trolley_accel_max, act.trolley_speed_max, act.trolley_jerk_max
    a_lim = min(accel, math.inf if force is None else force / mass)
    return a_lim, accel, speed, jerk


def compensation_needs(sc: Any) -> tuple[float, float]:
    """(trolley, gantry): the acceleration [m/s²] the compensating references ask of each
    drive over the run's ship motion (`compensation_need` of eq. (4)'s ÿ_d and the gantry
    reference's ẍ_d at the target, plus the base's surge and sway accelerations where
    base compensation is on); 0 without compensation."""
    ship = sc.ship
    hit = _NEEDS.get(id(ship))
    if hit is not None and hit[0] is ship:
        return hit[1]
    ctl = sc.controller
    if not ctl.roll_compensation and not ctl.base_compensation:
        needs = (0.0, 0.0)
    else:
        step = math.sqrt(sc.nominal.rope_length / sc.nominal.crane.gravity) / (
            NEED_SAMPLES_PER_TIME_UNIT)
        t = np.arange(0.0, sc.simulation.duration + step / 2, step)
        k = ship.kinematics(t)

        def arr(v: Any) -> np.ndarray:
            return np.broadcast_to(np.asarray(v, dtype=float), t.shape)

        h = sc.nominal.crane.crane_height
        ay = np.zeros_like(t)
        ax = np.zeros_like(t)
        if ctl.roll_compensation:
            ref = interpreted(compensated_reference)
            gref = interpreted(compensated_gantry_reference)
            r = (arr(k.roll), arr(k.roll_dot), arr(k.roll_ddot))
            q = (arr(k.pitch), arr(k.pitch_dot), arr(k.pitch_ddot))
            x_d = float(sc.nominal.crane.gantry_position)
            for i in range(t.size):
                yd = ref(sc.target_payload_y, h, r[0][i], r[1][i], r[2][i])
                ay[i] = yd[2]
                ax[i] = gref(x_d, h, yd[0], yd[1], yd[2], r[0][i], r[1][i], r[2][i], q[0][i],
                             q[1][i], q[2][i])[2]  # fmt: skip
        base = ctl.base_compensation if ctl.base_compensation is not None else (
            ctl.roll_compensation)
        if base:
            ay = ay - arr(k.sway_ddot)
            ax = ax - arr(k.surge_ddot)
        needs = (compensation_need(ay), compensation_need(ax))
    if len(_NEEDS) > 64:
        _NEEDS.clear()
    _NEEDS[id(ship)] = (ship, needs)
    return needs


def _scale(need: float, a_lim: float) -> float:
    """The compensation's scale for a drive of ``a_lim`` [m/s²] asked for ``need``
    [m/s²]: 1 while the drive can give it (need < a_lim), else scaled back to
    `COMPENSATION_SHARE` of the limit."""
    if not math.isfinite(a_lim) or need < a_lim:
        return 1.0
    return COMPENSATION_SHARE * a_lim / need


def _axis_plan(sc: Any, distance: float, gantry: bool, rigid: bool, need: float,
               scale: float, duration: float | None) -> MovePlan:  # fmt: skip
    a_lim, _, speed, jerk = axis_limits(sc, gantry)
    g = sc.nominal.crane.gravity
    if not math.isfinite(a_lim):
        a_lim = DEFAULT_ACCEL * g
    accel = max(a_lim - scale * need, 0.05 * a_lim) * ACCEL_MARGIN
    return plan_move(float(distance), float(sc.nominal.rope_length), float(g),
                     speed * SPEED_MARGIN, accel, jerk * JERK_MARGIN, zero_sway=not rigid,
                     duration=duration, rope_profile=rope_profile(sc))  # fmt: skip


def rope_profile(sc: Any) -> tuple[tuple[float, float], ...] | None:
    """The hoist's planned rope ((t [s], l [m]) waypoints) where the scenario hoists
    (the plan is made for the pendulum whose rope changes so), None for a constant rope."""
    hoist = getattr(sc, "hoist", None)
    if hoist is None or len({length for _, length in hoist.profile}) < 2:
        return None
    return tuple((float(t), float(length)) for t, length in hoist.profile)


def _target_x(sc: Any) -> float:
    p3 = sc.controller_3d
    if p3 is not None and p3.target_payload_x is not None:
        return float(p3.target_payload_x)
    return float(sc.nominal.crane.gantry_position)


def motion_for(sc: Any, *, rigid: bool = False, gantry: bool = False) -> MotionPlan:
    """The `MotionPlan` of a built-in controller for scenario ``sc``.

    Parameters
    ----------
    sc : Scenario
        The scenario (its ``reference``, ``actuator``, ``simulation``, ``nominal``, ship).
    rigid : bool
        The rigid profile (the ZVD shapes it itself) instead of the zero-sway one.
    gantry : bool
        A 3-D controller: plan the gantry too.
    """
    a_y, limit_y, _, _ = axis_limits(sc, False)
    a_x, limit_x, _, _ = axis_limits(sc, True)
    reference = getattr(sc, "reference", None)
    planned = reference is not None and reference.planned
    if not planned and not math.isfinite(a_y) and not (gantry and math.isfinite(a_x)):
        return MotionPlan()  # the paper's loop: nothing to plan, nothing to scale
    need_y, need_x = compensation_needs(sc)
    scale_y = _scale(need_y, a_y)
    scale_x = _scale(need_x, a_x) if gantry else 1.0
    scale = min(scale_y, scale_x)
    trolley = gantry_plan = None
    if planned:
        dy = sc.target_payload_y - sc.simulation.initial_trolley_y
        trolley = _axis_plan(sc, dy, False, rigid, need_y, scale, None) if dy != 0.0 else None
        if gantry:
            dx = _target_x(sc) - sc.nominal.crane.gantry_position
            gantry_plan = _axis_plan(sc, dx, True, rigid, need_x, scale, None) if (
                dx != 0.0) else None
        if trolley is not None and gantry_plan is not None:  # both moves end together
            if trolley.duration < gantry_plan.duration:
                trolley = _axis_plan(sc, dy, False, rigid, need_y, scale, gantry_plan.duration)
            elif gantry_plan.duration < trolley.duration:
                gantry_plan = _axis_plan(sc, dx, True, rigid, need_x, scale, trolley.duration)
    return MotionPlan(trolley=trolley, gantry=gantry_plan, compensation_scale=scale,
                      accel_limit_y=limit_y, accel_limit_x=limit_x)  # fmt: skip


def reference_warnings(sc: Any, gantry: bool = False) -> list[str]:
    """One line per drive whose compensation is scaled back (`motion_for`): the channel,
    the acceleration the compensation needs, the limit and the scale."""
    need_y, need_x = compensation_needs(sc)
    lines = []
    axes = [("trolley", need_y, False)] + ([("gantry", need_x, True)] if gantry else [])
    for axis, need, is_gantry in axes:
        a_lim, _, _, _ = axis_limits(sc, is_gantry)
        scale = _scale(need, a_lim)
        if scale < 1.0:
            lines.append(
                f"{axis}: the compensation of the ship's motion needs {need:.3g} m/s^2 but "
                f"the drive gives {a_lim:.3g} m/s^2 ([actuator] {axis}_accel_max or the force "
                f"limit): it is scaled back to {scale:.0%} ({scale * need:.3g} m/s^2, "
                f"{COMPENSATION_SHARE:.0%} of the limit) so the loop does not run away at "
                f"the limit")
    return lines
