"""Every reported number, accumulated sample by sample (one source for every path).

The compiled loop updates the accumulator (`metrics_update`) at every control instant and
finishes it (`metrics_finish`) at the end of the run, so a batch keeps no traces; for a
`SimulationResult` in hand, `compute_all` runs the same two functions over its series. All
metrics use the series at the control instants. "Band" metrics look at the window
t ≥ ``band_start``: the scenario's (recorded in ``result.meta``), 5 s by default as in the
paper's figures, after the transfer. A metric that does not apply (a trolley settling time
on a rolling ship, a payload that never settles, a band window the run does not reach) is
NaN, and is written as ``null`` in JSON.
"""

from __future__ import annotations

import enum
import math

import numpy as np

from seacrane.jit import NUMBA_AVAILABLE, compile_kernel, interpreted, jitable
from seacrane.loop.result import SimulationResult

__all__ = [
    "BAND_START_S",
    "METRICS",
    "MetricAcc",
    "MetricParam",
    "metric_parameters",
    "initial_metrics",
    "metrics_update",
    "metrics_finish",
    "payload_band_m",
    "sway_band_rad",
    "settle_time_s",
    "trolley_settle_time_s",
    "peak_sway_rad",
    "rms_sway_rad",
    "peak_force_N",
    "control_tv_N",
    "compute_all",
]

BAND_START_S = 5.0
"""Default start of the window of the band metrics [s]."""
TRANSFER_TOLERANCE_PER_ROPE = 1.0 / 250.0
"""The transfer's payload tolerance per metre of rope [m/m] (0.1 m on a 25 m rope)."""
TRANSFER_SWAY_BAND_RAD = 0.01
"""The transfer's sway band [rad]."""

METRICS: dict[str, tuple[str, str]] = {
    "payload_band_m": ("m", "max |Y_p − Y_d| for t ≥ band_start, Y_p the payload's horizontal "
                            "position in the reference frame (where the base surges, sways "
                            "or yaws: the crane's mean, earth-fixed frame n_c)"),
    "sway_band_rad": ("rad", "max |θ| for t ≥ band_start"),
    "settle_time_s": ("s", "first time after which |Y_p − Y_d| ≤ 0.02 m for the rest of the "
                           "run (NaN if outside at the end)"),
    "trolley_settle_time_s": ("s", "first time after which the trolley stays within ±2 % of "
                                   "Y_d (still ship only; NaN otherwise)"),
    "peak_sway_rad": ("rad", "max |θ| over the whole run"),
    "rms_sway_rad": ("rad", "root mean square of θ over the whole run"),
    "peak_force_N": ("N", "max |f| of the applied trolley force"),
    "control_tv_N": ("N", "total variation Σ|f_{k+1} − f_k| of the force command "
                          "(a chattering measure)"),
    "payload_band_x_m": ("m", "max |X_p − X_d| for t ≥ band_start (X_d: the gantry position "
                              "x, where the payload hangs on a ship at rest)"),
    "payload_band_z_m": ("m", "max |Z_p − Z_d| for t ≥ band_start, Z_d the planned payload "
                              "height: h − l_ref (the payload hanging on a ship at rest from "
                              "the planned rope, the hoist profile's or the constant one), "
                              "plus, in a landing, the deck's displacement Z_deck − Z_deck,rest "
                              "(the error of the clearance above the moving deck)"),
    "payload_band_radius_m": ("m", "max √((X_p − X_d)² + (Y_p − Y_d)²) for t ≥ band_start: "
                                   "the horizontal payload error"),
    "payload_rms_x_m": ("m", "root mean square of X_p − X_d for t ≥ band_start"),
    "payload_rms_y_m": ("m", "root mean square of Y_p − Y_d for t ≥ band_start"),
    "payload_rms_z_m": ("m", "root mean square of Z_p − Z_d for t ≥ band_start (Z_d as in "
                             "payload_band_z_m)"),
    "payload_rms_radius_m": ("m", "root mean square of the horizontal payload error for "
                                  "t ≥ band_start"),
    "delta_band_rad": ("rad", "max |δ| for t ≥ band_start (the out-of-plane sway)"),
    "peak_delta_rad": ("rad", "max |δ| over the whole run"),
    "peak_tension_N": ("N", "max rope tension T over the whole run (the tension maximum): "
                            "rigid rope, from the payload's equation of motion; elastic "
                            "([rope]), the wire's max(0, k e + c ė)"),
    "tension_daf": ("1", "dynamic amplification factor (DAF): peak tension / static tension "
                         "m_p g"),
    "peak_gantry_force_N": ("N", "max |f_x| of the applied gantry force (0: gantry fixed)"),
    "gantry_control_tv_N": ("N", "total variation Σ|f_x,k+1 − f_x,k| of the applied gantry "
                                 "force"),
    "hoist_travel_m": ("m", "rope paid out and hauled in, Σ|l̇|·T_s (0: constant rope)"),
    "touchdown_time_s": ("s", "landing: the first sample with the payload at or below the "
                              "deck (the cycle time; NaN: no touchdown)"),
    "touchdown_velocity_m_per_s": ("m/s", "landing: vertical velocity of the payload "
                                          "relative to the deck at touchdown (< 0: closing)"),
    "touchdown_offset_m": ("m", "landing: horizontal distance of the payload from the "
                                "landing spot where the spot is at touchdown (its X, Y "
                                "then, drift of the second vessel included)"),
    "tension_min_N": ("N", "min rope tension T over the whole run: an elastic wire's is 0 "
                           "while slack; a rigid rope's is < 0 where the rigid model would "
                           "need the rope to push (it cannot: use [rope])"),
    "slack_events": ("1", "taut-to-slack transitions of the rope: a sample with T > 0 "
                          "followed by one with T <= 0"),
    "slack_time_s": ("s", "time with the rope slack, T <= 0 (slack samples x T_s)"),
    "snap_load_peak_N": ("N", "max T from the first slack sample on: the snap load when the "
                              "wire catches the payload again (NaN: never slack)"),
    "peak_trolley_accel_m_per_s2": ("m/s^2", "max |ÿ| of the trolley at the samples, under "
                                             "the applied force (the model's acceleration)"),
    "peak_gantry_accel_m_per_s2": ("m/s^2", "max |ẍ| of the gantry at the samples (0: gantry "
                                            "fixed)"),
    "trolley_limit_time_s": ("s", "time during which a trolley drive limit acted (force, "
                                  "speed, acceleration, jerk or power: the trolley_limits "
                                  "signal is not 0), samples × T_s"),
    "gantry_limit_time_s": ("s", "time during which a gantry drive limit acted (the "
                                 "gantry_limits signal is not 0)"),
    "hoist_limit_time_s": ("s", "time during which a hoist limit acted (speed, acceleration, "
                                "jerk or power: the hoist_limits signal is not 0; 0: "
                                "constant rope)"),
    "transfer_time_s": ("s", "first time after which the horizontal payload error stays "
                             "within the transfer tolerance (l/250: 0.1 m on a 25 m rope) "
                             "and both sway angles within 0.01 rad for the rest of the run "
                             "(NaN if outside at the end)"),
    "transfer_time_bound_s": ("s", "the minimum time of the transfer: the rest-to-rest move "
                                   "with zero residual sway of the linearised pendulum "
                                   "within the drives' speed, acceleration and jerk limits "
                                   "(seacrane.control.planner; NaN without an acceleration "
                                   "limit; 0 without a move)"),
    "payload_overshoot_m": ("m", "max of the payload's travel past Y_d in the direction of "
                                 "the move, (Y_p − Y_d)·sgn(Y_d − y(0)), 0 if it never "
                                 "passes (NaN without a move)"),
}
"""Name → (unit, definition) of every reported metric, in the accumulator's order."""

N_METRICS = len(METRICS)


class MetricParam(enum.IntEnum):
    """Layout of the metric parameter vector (`metric_parameters`)."""

    TARGET_PAYLOAD_Y = 0
    """Y_d [m]."""
    BAND_START = 1
    """Start of the band window [s]."""
    SAMPLE_PERIOD = 2
    """Control period [s] (sample k is at k·T_s)."""
    SETTLE_TOLERANCE = 3
    """Payload settling tolerance [m]."""
    TROLLEY_FRACTION = 4
    """Trolley settling band as a fraction of Y_d [-]."""
    TARGET_PAYLOAD_X = 5
    """X_d [m]."""
    TARGET_PAYLOAD_Z = 6
    """Z_d [m]."""
    STATIC_TENSION = 7
    """m_p g [N]."""
    DECK_X = 8
    """X of the landing spot at rest [m] (the touchdown reference of a run logged without
    the ``deck_x`` signal)."""
    DECK_Y = 9
    """Y of the landing spot at rest [m] (likewise)."""
    DECK_HEIGHT = 10
    """Z of the landing spot with its vessel at rest [m] (NaN: no deck)."""
    TRANSFER_TOLERANCE = 11
    """The transfer's payload tolerance [m] (NaN: the transfer metrics are NaN)."""
    TRANSFER_SWAY_BAND = 12
    """The transfer's sway band [rad]."""
    MOVE_DIRECTION = 13
    """sgn(Y_d − y(0)) (0: no move)."""
    TRANSFER_TIME_BOUND = 14
    """The minimum transfer time [s] (`seacrane.control.planner.minimum_transfer_time`)."""


METRIC_PARAMS = len(MetricParam)


class MetricAcc(enum.IntEnum):
    """Layout of the accumulator (`initial_metrics`)."""

    PAYLOAD_BAND = 0
    SWAY_BAND = 1
    BAND_SAMPLES = 2
    PAYLOAD_LAST_OUT = 3
    TROLLEY_LAST_OUT = 4
    SHIP_MOVED = 5
    PEAK_SWAY = 6
    SWAY_SQUARES = 7
    PEAK_FORCE = 8
    CONTROL_TV = 9
    PREVIOUS_COMMAND = 10
    SAMPLES = 11
    X_BAND = 12
    Z_BAND = 13
    RADIUS_BAND = 14
    X_SQUARES = 15
    Y_SQUARES = 16
    Z_SQUARES = 17
    DELTA_BAND = 18
    PEAK_DELTA = 19
    PEAK_TENSION = 20
    PEAK_FORCE_X = 21
    GANTRY_TV = 22
    PREVIOUS_FORCE_X = 23
    HOIST_TRAVEL = 24
    TOUCHDOWN_TIME = 25
    TOUCHDOWN_VELOCITY = 26
    TOUCHDOWN_OFFSET = 27
    TENSION_MIN = 28
    SLACK_PREVIOUS = 29
    """1: the previous sample was slack, 0: taut, −1: no sample yet."""
    SLACK_EVENTS = 30
    SLACK_SAMPLES = 31
    SNAP_PEAK = 32
    """max T from the first slack sample on (NaN until then)."""
    PEAK_TROLLEY_ACCEL = 33
    PEAK_GANTRY_ACCEL = 34
    TROLLEY_LIMITED = 35
    """Samples at which a trolley limit acted."""
    GANTRY_LIMITED = 36
    HOIST_LIMITED = 37
    TRANSFER_LAST_OUT = 38
    """The last sample outside the transfer's tolerance or sway band (−1: none)."""
    OVERSHOOT = 39


METRIC_ACC = len(MetricAcc)


def metric_parameters(target_payload_y: float, band_start: float, sample_period: float,
                      settle_tolerance: float = 0.02, trolley_fraction: float = 0.02, *,
                      target_payload_x: float = 0.0, target_payload_z: float = math.nan,
                      static_tension: float = math.nan, deck_x: float = math.nan,
                      deck_y: float = math.nan, deck_height: float = math.nan,
                      transfer_tolerance: float = math.nan,
                      transfer_sway_band: float = TRANSFER_SWAY_BAND_RAD,
                      move_direction: float = 0.0,
                      transfer_time_bound: float = math.nan,
                      ) -> np.ndarray:  # fmt: skip
    """The `MetricParam` vector: Y_d [m], band start [s], T_s [s], tolerance [m], fraction
    [-], X_d [m], Z_d [m] and the static tension m_p g [N] (NaN: the Z and tension metrics
    are NaN), the landing spot's X, Y [m] and its height at rest [m] (NaN: no deck), the
    transfer's tolerance [m] and sway band [rad] (NaN tolerance: no transfer metrics), the
    move's direction sgn(Y_d − y(0)) and its minimum time [s]."""
    out = np.zeros(METRIC_PARAMS)
    out[MetricParam.TARGET_PAYLOAD_Y] = target_payload_y
    out[MetricParam.BAND_START] = band_start
    out[MetricParam.SAMPLE_PERIOD] = sample_period
    out[MetricParam.SETTLE_TOLERANCE] = settle_tolerance
    out[MetricParam.TROLLEY_FRACTION] = trolley_fraction
    out[MetricParam.TARGET_PAYLOAD_X] = target_payload_x
    out[MetricParam.TARGET_PAYLOAD_Z] = target_payload_z
    out[MetricParam.STATIC_TENSION] = static_tension
    out[MetricParam.DECK_X] = deck_x
    out[MetricParam.DECK_Y] = deck_y
    out[MetricParam.DECK_HEIGHT] = deck_height
    out[MetricParam.TRANSFER_TOLERANCE] = transfer_tolerance
    out[MetricParam.TRANSFER_SWAY_BAND] = transfer_sway_band
    out[MetricParam.MOVE_DIRECTION] = move_direction
    out[MetricParam.TRANSFER_TIME_BOUND] = transfer_time_bound
    return out


@jitable
def initial_metrics(acc: np.ndarray) -> None:
    """Reset the accumulator ``acc`` (`MetricAcc`) for a new run."""
    acc[:] = 0.0
    acc[MetricAcc.PAYLOAD_BAND] = -np.inf
    acc[MetricAcc.SWAY_BAND] = -np.inf
    acc[MetricAcc.PEAK_SWAY] = -np.inf
    acc[MetricAcc.PEAK_FORCE] = -np.inf
    acc[MetricAcc.X_BAND] = -np.inf
    acc[MetricAcc.Z_BAND] = -np.inf
    acc[MetricAcc.RADIUS_BAND] = -np.inf
    acc[MetricAcc.DELTA_BAND] = -np.inf
    acc[MetricAcc.PEAK_DELTA] = -np.inf
    acc[MetricAcc.PEAK_TENSION] = -np.inf
    acc[MetricAcc.PEAK_FORCE_X] = -np.inf
    acc[MetricAcc.PEAK_TROLLEY_ACCEL] = -np.inf
    acc[MetricAcc.PEAK_GANTRY_ACCEL] = -np.inf
    acc[MetricAcc.TOUCHDOWN_TIME] = np.nan
    acc[MetricAcc.TOUCHDOWN_VELOCITY] = np.nan
    acc[MetricAcc.TOUCHDOWN_OFFSET] = np.nan
    acc[MetricAcc.PAYLOAD_LAST_OUT] = -1.0
    acc[MetricAcc.TROLLEY_LAST_OUT] = -1.0
    acc[MetricAcc.PREVIOUS_COMMAND] = np.nan
    acc[MetricAcc.TENSION_MIN] = np.inf
    acc[MetricAcc.SLACK_PREVIOUS] = -1.0
    acc[MetricAcc.SNAP_PEAK] = np.nan
    acc[MetricAcc.TRANSFER_LAST_OUT] = -1.0


@jitable
def _max_abs(acc: np.ndarray, slot: int, value: float) -> None:
    """acc[slot] = max(acc[slot], |value|), NaN sticky (as numpy's max)."""
    v = abs(value)
    current = acc[slot]
    if current == current and not v <= current:
        acc[slot] = v


@jitable
def _tension_update(acc: np.ndarray, tension: float) -> None:
    """The slack and snap part of `metrics_update` for the rope tension ``tension`` [N]."""
    current = acc[MetricAcc.TENSION_MIN]
    if current == current and not tension >= current:  # NaN sticky, as numpy's min
        acc[MetricAcc.TENSION_MIN] = tension
    slack = tension <= 0.0
    if slack:
        acc[MetricAcc.SLACK_SAMPLES] += 1.0
        if acc[MetricAcc.SLACK_PREVIOUS] == 0.0:
            acc[MetricAcc.SLACK_EVENTS] += 1.0
        if acc[MetricAcc.SNAP_PEAK] != acc[MetricAcc.SNAP_PEAK]:
            acc[MetricAcc.SNAP_PEAK] = -np.inf
    if acc[MetricAcc.SNAP_PEAK] == acc[MetricAcc.SNAP_PEAK] and tension > acc[MetricAcc.SNAP_PEAK]:
        acc[MetricAcc.SNAP_PEAK] = tension
    acc[MetricAcc.SLACK_PREVIOUS] = 1.0 if slack else 0.0


@jitable
def metrics_update(acc: np.ndarray, mp: np.ndarray, k: int, sway_theta: float,
                   sway_delta: float, payload_x: float, payload_y: float, payload_z: float,
                   payload_z_ref: float, trolley_y: float, ship_roll: float,
                   ship_pitch: float, ship_heave: float, force: float, force_command: float,
                   tension: float, force_x: float, rope_dot: float, payload_z_dot: float,
                   deck_z: float, deck_z_dot: float, deck_x: float, deck_y: float,
                   trolley_accel: float,
                   gantry_accel: float, trolley_limits: float, gantry_limits: float,
                   hoist_limits: float) -> None:  # fmt: skip
    """Add control instant ``k`` to the accumulator: θ, δ [rad], the payload position
    X_p, Y_p, Z_p [m] and the planned height h − l_ref [m] (in a landing the Z error is
    taken against it plus the deck's displacement from rest), trolley y [m], the true ship roll,
    pitch [rad] and heave [m], the applied force and the command [N], the rope tension [N],
    the applied gantry force [N], the hoisting rate l̇ [m/s], the payload's vertical
    velocity [m/s], the landing spot's height [m] and vertical velocity [m/s] (−inf, 0:
    none) and its horizontal position X, Y [m] (the touchdown offset's reference), the
    trolley's and gantry's accelerations ÿ, ẍ [m/s²] and the `Limit` bits of the trolley,
    gantry and hoist drives (0: no limit acted)."""
    target = mp[MetricParam.TARGET_PAYLOAD_Y]
    err = payload_y - target
    if k * mp[MetricParam.SAMPLE_PERIOD] >= mp[MetricParam.BAND_START] - 1e-9:
        err_x = payload_x - mp[MetricParam.TARGET_PAYLOAD_X]
        err_z = payload_z - payload_z_ref  # the plan: with a deck, relative to it
        if deck_z > -math.inf and mp[MetricParam.DECK_HEIGHT] == mp[MetricParam.DECK_HEIGHT]:
            err_z -= deck_z - mp[MetricParam.DECK_HEIGHT]
        radius_sq = err_x * err_x + err * err
        _max_abs(acc, MetricAcc.PAYLOAD_BAND, err)
        _max_abs(acc, MetricAcc.SWAY_BAND, sway_theta)
        _max_abs(acc, MetricAcc.X_BAND, err_x)
        _max_abs(acc, MetricAcc.Z_BAND, err_z)
        _max_abs(acc, MetricAcc.RADIUS_BAND, math.sqrt(radius_sq))
        _max_abs(acc, MetricAcc.DELTA_BAND, sway_delta)
        acc[MetricAcc.X_SQUARES] += err_x * err_x
        acc[MetricAcc.Y_SQUARES] += err * err
        acc[MetricAcc.Z_SQUARES] += err_z * err_z
        acc[MetricAcc.BAND_SAMPLES] += 1.0
    if abs(err) > mp[MetricParam.SETTLE_TOLERANCE]:
        acc[MetricAcc.PAYLOAD_LAST_OUT] = k
    ex = payload_x - mp[MetricParam.TARGET_PAYLOAD_X]
    band = mp[MetricParam.TRANSFER_SWAY_BAND]
    if not (math.sqrt(ex * ex + err * err) <= mp[MetricParam.TRANSFER_TOLERANCE]
            and abs(sway_theta) <= band and abs(sway_delta) <= band):  # fmt: skip
        acc[MetricAcc.TRANSFER_LAST_OUT] = k
    past = err * mp[MetricParam.MOVE_DIRECTION]
    if past > acc[MetricAcc.OVERSHOOT]:
        acc[MetricAcc.OVERSHOOT] = past
    if abs(trolley_y - target) > abs(mp[MetricParam.TROLLEY_FRACTION] * target):
        acc[MetricAcc.TROLLEY_LAST_OUT] = k
    if ship_roll != 0.0 or ship_pitch != 0.0 or ship_heave != 0.0:
        acc[MetricAcc.SHIP_MOVED] = 1.0
    _max_abs(acc, MetricAcc.PEAK_SWAY, sway_theta)
    _max_abs(acc, MetricAcc.PEAK_DELTA, sway_delta)
    acc[MetricAcc.SWAY_SQUARES] += sway_theta * sway_theta
    _max_abs(acc, MetricAcc.PEAK_FORCE, force)
    _max_abs(acc, MetricAcc.PEAK_TENSION, tension)
    _max_abs(acc, MetricAcc.PEAK_FORCE_X, force_x)
    if k > 0:
        acc[MetricAcc.CONTROL_TV] += abs(force_command - acc[MetricAcc.PREVIOUS_COMMAND])
        acc[MetricAcc.GANTRY_TV] += abs(force_x - acc[MetricAcc.PREVIOUS_FORCE_X])
    acc[MetricAcc.PREVIOUS_COMMAND] = force_command
    acc[MetricAcc.PREVIOUS_FORCE_X] = force_x
    acc[MetricAcc.HOIST_TRAVEL] += abs(rope_dot) * mp[MetricParam.SAMPLE_PERIOD]
    _tension_update(acc, tension)
    _max_abs(acc, MetricAcc.PEAK_TROLLEY_ACCEL, trolley_accel)
    _max_abs(acc, MetricAcc.PEAK_GANTRY_ACCEL, gantry_accel)
    if trolley_limits != 0.0:
        acc[MetricAcc.TROLLEY_LIMITED] += 1.0
    if gantry_limits != 0.0:
        acc[MetricAcc.GANTRY_LIMITED] += 1.0
    if hoist_limits != 0.0:
        acc[MetricAcc.HOIST_LIMITED] += 1.0
    if payload_z <= deck_z and acc[MetricAcc.TOUCHDOWN_TIME] != acc[MetricAcc.TOUCHDOWN_TIME]:
        acc[MetricAcc.TOUCHDOWN_TIME] = k * mp[MetricParam.SAMPLE_PERIOD]
        acc[MetricAcc.TOUCHDOWN_VELOCITY] = payload_z_dot - deck_z_dot
        acc[MetricAcc.TOUCHDOWN_OFFSET] = math.sqrt(
            (payload_x - deck_x) ** 2 + (payload_y - deck_y) ** 2)
    acc[MetricAcc.SAMPLES] += 1.0


@jitable
def _settle(last_out: float, count: float, ts: float) -> float:
    if last_out < 0.0:
        return 0.0
    if last_out == count - 1.0:
        return np.nan
    return (last_out + 1.0) * ts


@jitable
def metrics_finish(acc: np.ndarray, mp: np.ndarray, out: np.ndarray) -> None:
    """Write the metrics of `METRICS` (in order) from a finished accumulator into ``out``."""
    count = acc[MetricAcc.SAMPLES]
    ts = mp[MetricParam.SAMPLE_PERIOD]
    n_band = acc[MetricAcc.BAND_SAMPLES]
    band = n_band > 0.0
    out[0] = acc[MetricAcc.PAYLOAD_BAND] if band else np.nan
    out[1] = acc[MetricAcc.SWAY_BAND] if band else np.nan
    out[2] = _settle(acc[MetricAcc.PAYLOAD_LAST_OUT], count, ts)
    if acc[MetricAcc.SHIP_MOVED] != 0.0 or mp[MetricParam.TARGET_PAYLOAD_Y] == 0.0:
        out[3] = np.nan
    else:
        out[3] = _settle(acc[MetricAcc.TROLLEY_LAST_OUT], count, ts)
    out[4] = acc[MetricAcc.PEAK_SWAY]
    out[5] = math.sqrt(acc[MetricAcc.SWAY_SQUARES] / count)
    out[6] = acc[MetricAcc.PEAK_FORCE]
    out[7] = acc[MetricAcc.CONTROL_TV]
    if band:
        out[8] = acc[MetricAcc.X_BAND]
        out[9] = acc[MetricAcc.Z_BAND]
        out[10] = acc[MetricAcc.RADIUS_BAND]
        out[11] = math.sqrt(acc[MetricAcc.X_SQUARES] / n_band)
        out[12] = math.sqrt(acc[MetricAcc.Y_SQUARES] / n_band)
        out[13] = math.sqrt(acc[MetricAcc.Z_SQUARES] / n_band)
        out[14] = math.sqrt((acc[MetricAcc.X_SQUARES] + acc[MetricAcc.Y_SQUARES]) / n_band)
        out[15] = acc[MetricAcc.DELTA_BAND]
    else:
        for i in range(8, 16):
            out[i] = np.nan
    out[16] = acc[MetricAcc.PEAK_DELTA]
    out[17] = acc[MetricAcc.PEAK_TENSION]
    out[18] = acc[MetricAcc.PEAK_TENSION] / mp[MetricParam.STATIC_TENSION]
    out[19] = acc[MetricAcc.PEAK_FORCE_X]
    out[20] = acc[MetricAcc.GANTRY_TV]
    out[21] = acc[MetricAcc.HOIST_TRAVEL]
    out[22] = acc[MetricAcc.TOUCHDOWN_TIME]
    out[23] = acc[MetricAcc.TOUCHDOWN_VELOCITY]
    out[24] = acc[MetricAcc.TOUCHDOWN_OFFSET]
    out[25] = acc[MetricAcc.TENSION_MIN]
    out[26] = acc[MetricAcc.SLACK_EVENTS]
    out[27] = acc[MetricAcc.SLACK_SAMPLES] * ts
    out[28] = acc[MetricAcc.SNAP_PEAK]
    out[29] = acc[MetricAcc.PEAK_TROLLEY_ACCEL]
    out[30] = acc[MetricAcc.PEAK_GANTRY_ACCEL]
    out[31] = acc[MetricAcc.TROLLEY_LIMITED] * ts
    out[32] = acc[MetricAcc.GANTRY_LIMITED] * ts
    out[33] = acc[MetricAcc.HOIST_LIMITED] * ts
    if mp[MetricParam.TRANSFER_TOLERANCE] == mp[MetricParam.TRANSFER_TOLERANCE]:
        out[34] = _settle(acc[MetricAcc.TRANSFER_LAST_OUT], count, ts)
    else:
        out[34] = np.nan
    out[35] = mp[MetricParam.TRANSFER_TIME_BOUND]
    out[36] = acc[MetricAcc.OVERSHOOT] if mp[MetricParam.MOVE_DIRECTION] != 0.0 else np.nan


def _series_metrics(mp: np.ndarray, theta: np.ndarray, delta: np.ndarray,
                    payload_x: np.ndarray, payload_y: np.ndarray, payload_z: np.ndarray,
                    payload_z_ref: np.ndarray, trolley_y: np.ndarray, roll: np.ndarray,
                    pitch: np.ndarray, heave: np.ndarray, force: np.ndarray, command: np.ndarray,
                    tension: np.ndarray, force_x: np.ndarray, rope_dot: np.ndarray,
                    payload_z_dot: np.ndarray, deck_z: np.ndarray, deck_z_dot: np.ndarray,
                    deck_x: np.ndarray, deck_y: np.ndarray,
                    trolley_accel: np.ndarray, gantry_accel: np.ndarray,
                    trolley_limits: np.ndarray, gantry_limits: np.ndarray,
                    hoist_limits: np.ndarray, out: np.ndarray) -> None:  # fmt: skip
    acc = np.empty(METRIC_ACC)
    initial_metrics(acc)
    for k in range(theta.shape[0]):
        metrics_update(acc, mp, k, theta[k], delta[k], payload_x[k], payload_y[k],
                       payload_z[k], payload_z_ref[k], trolley_y[k], roll[k], pitch[k],
                       heave[k], force[k], command[k], tension[k], force_x[k],
                       rope_dot[k], payload_z_dot[k], deck_z[k], deck_z_dot[k],
                       deck_x[k], deck_y[k],
                       trolley_accel[k], gantry_accel[k], trolley_limits[k],
                       gantry_limits[k], hoist_limits[k])  # fmt: skip
    metrics_finish(acc, mp, out)


_series_metrics_compiled = compile_kernel(_series_metrics) if NUMBA_AVAILABLE else None


def compute_all(result: SimulationResult, *, band_start: float | None = None,
                settle_tolerance: float = 0.02, trolley_fraction: float = 0.02,
                compiled: bool = False) -> dict[str, float]:  # fmt: skip
    """All `METRICS` of one result (the loop's accumulator over its series).

    Parameters
    ----------
    result : SimulationResult
        The run.
    band_start : float, optional
        Start of the band window [s]; default the scenario's (``result.meta``).
    settle_tolerance : float
        Payload settling tolerance [m].
    trolley_fraction : float
        Trolley settling band as a fraction of Y_d [-].
    compiled : bool
        Run the compiled accumulator, or (default) the same functions interpreted (a few
        ms for a 20 s run, no compilation).
    """
    n = len(result.time)
    if n == 0:
        return dict.fromkeys(METRICS, math.nan)
    start = float(result.meta.get("band_start_s", BAND_START_S)) if band_start is None \
        else float(band_start)
    ts = float(result.time[1] - result.time[0]) if n > 1 else 1.0
    ts = float(result.meta.get("control_period_s", ts))
    meta = result.meta
    mp = metric_parameters(float(result.target_payload_y), start, ts, settle_tolerance,
                           trolley_fraction,
                           target_payload_x=float(meta.get("target_payload_x_m", 0.0)),
                           target_payload_z=float(meta.get("target_payload_z_m", math.nan)),
                           static_tension=float(meta.get("static_tension_N", math.nan)),
                           deck_x=float(meta.get("deck_x_m", math.nan)),
                           deck_y=float(meta.get("deck_y_m", math.nan)),
                           deck_height=float(meta.get("deck_z_m", math.nan)),
                           transfer_tolerance=float(meta.get("transfer_tolerance_m",
                                                             math.nan)),
                           move_direction=float(meta.get("move_direction", 0.0)),
                           transfer_time_bound=float(meta.get("transfer_time_bound_s",
                                                              math.nan)))  # fmt: skip

    def sig(name: str, missing: float = math.nan) -> np.ndarray:
        if name not in result.signals:  # a result written before the signal existed
            return np.full(n, missing)
        return np.ascontiguousarray(result[name], dtype=float)

    out = np.empty(N_METRICS)
    fn = _series_metrics_compiled if (compiled and _series_metrics_compiled) else interpreted(
        _series_metrics)
    fn(mp, sig("sway_theta"), sig("sway_delta"), sig("payload_x"), sig("payload_y"),
       sig("payload_z"), sig("payload_z_ref", mp[MetricParam.TARGET_PAYLOAD_Z]),
       sig("trolley_y"), sig("ship_roll"), sig("ship_pitch"),
       sig("ship_heave"), sig("force"), sig("force_command"), sig("rope_tension"),
       sig("force_x", 0.0), sig("rope_length_dot", 0.0), sig("payload_z_dot"),
       sig("deck_z", -math.inf), sig("deck_z_dot", 0.0),
       sig("deck_x", mp[MetricParam.DECK_X]), sig("deck_y", mp[MetricParam.DECK_Y]),
       sig("trolley_y_ddot"),
       sig("gantry_x_ddot", 0.0), sig("trolley_limits", 0.0), sig("gantry_limits", 0.0),
       sig("hoist_limits", 0.0), out)
    return dict(zip(METRICS, (float(v) for v in out), strict=True))


def payload_band_m(result: SimulationResult, start: float | None = None) -> float:
    """max |Y_p − Y_d| for t ≥ ``start`` [m] (``start`` in s; default: the scenario's)."""
    return compute_all(result, band_start=start)["payload_band_m"]


def sway_band_rad(result: SimulationResult, start: float | None = None) -> float:
    """max |θ| for t ≥ ``start`` [rad] (``start`` in s; default: the scenario's)."""
    return compute_all(result, band_start=start)["sway_band_rad"]


def settle_time_s(result: SimulationResult, tolerance: float = 0.02) -> float:
    """First time after which |Y_p − Y_d| ≤ ``tolerance`` [m] for the rest of the run [s];
    NaN when the payload is outside the tolerance at the last sample."""
    return compute_all(result, settle_tolerance=tolerance)["settle_time_s"]


def trolley_settle_time_s(result: SimulationResult, fraction: float = 0.02) -> float:
    """First time after which the trolley stays within ±``fraction`` of its target [s].

    Defined for a still ship only (the target is then Y_d); NaN when the ship moves or the
    trolley has not settled by the end.
    """
    return compute_all(result, trolley_fraction=fraction)["trolley_settle_time_s"]


def peak_sway_rad(result: SimulationResult) -> float:
    """max |θ| over the whole run [rad]."""
    return compute_all(result)["peak_sway_rad"]


def rms_sway_rad(result: SimulationResult) -> float:
    """Root mean square of θ over the whole run [rad]."""
    return compute_all(result)["rms_sway_rad"]


def peak_force_N(result: SimulationResult) -> float:
    """max |f| of the applied trolley force [N]."""
    return compute_all(result)["peak_force_N"]


def control_tv_N(result: SimulationResult) -> float:
    """Total variation Σ|f_{k+1} − f_k| of the force command [N] (a chattering measure)."""
    return compute_all(result)["control_tv_N"]
