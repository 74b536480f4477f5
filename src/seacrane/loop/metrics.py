"""Every reported number: pure functions of a `SimulationResult`.

All metrics use the series at the control instants. "Band" metrics look at the window
t ≥ ``start``: the scenario's ``band_start`` (recorded in ``result.meta``), 5 s by default
as in the paper's figures, after the transfer. A metric that
does not apply (a trolley settling time on a rolling ship, a payload that never settles)
is NaN, and is written as ``null`` in JSON.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from seacrane.loop.result import SimulationResult

__all__ = [
    "BAND_START_S",
    "METRICS",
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
"""Start of the window of the band metrics [s]."""


def _window(result: SimulationResult, start: float) -> np.ndarray:
    return result.time >= start - 1e-9


def payload_error_m(result: SimulationResult) -> np.ndarray:
    """Y_p − Y_d, the payload's horizontal error in the reference frame [m]."""
    return result["payload_y"] - result.target_payload_y


def _start(result: SimulationResult, start: float | None) -> float:
    return float(result.meta.get("band_start_s", BAND_START_S)) if start is None else start


def payload_band_m(result: SimulationResult, start: float | None = None) -> float:
    """max |Y_p − Y_d| for t ≥ ``start`` [m] (``start`` in s; default: the scenario's)."""
    w = _window(result, _start(result, start))
    return float(np.max(np.abs(payload_error_m(result)[w]))) if w.any() else math.nan


def sway_band_rad(result: SimulationResult, start: float | None = None) -> float:
    """max |θ| for t ≥ ``start`` [rad] (``start`` in s; default: the scenario's)."""
    w = _window(result, _start(result, start))
    return float(np.max(np.abs(result["sway_theta"][w]))) if w.any() else math.nan


def _settle(time: np.ndarray, error: np.ndarray, tol: float) -> float:
    outside = np.flatnonzero(np.abs(error) > tol)
    if outside.size == 0:
        return float(time[0])
    last = outside[-1]
    if last == time.size - 1:
        return math.nan
    return float(time[last + 1])


def settle_time_s(result: SimulationResult, tolerance: float = 0.02) -> float:
    """First time after which |Y_p − Y_d| ≤ ``tolerance`` [m] for the rest of the run [s].

    NaN when the payload is outside the tolerance at the last sample.
    """
    return _settle(result.time, payload_error_m(result), tolerance)


def trolley_settle_time_s(result: SimulationResult, fraction: float = 0.02) -> float:
    """First time after which the trolley stays within ±``fraction`` of its target [s].

    Defined for a still ship only (the target is then Y_d); NaN when the ship moves or the
    trolley has not settled by the end.
    """
    ship_moves = any(
        np.any(result[name] != 0.0) for name in ("ship_roll", "ship_pitch", "ship_heave")
    )
    if ship_moves or result.target_payload_y == 0.0:
        return math.nan
    target = result.target_payload_y
    return _settle(result.time, result["trolley_y"] - target, abs(fraction * target))


def peak_sway_rad(result: SimulationResult) -> float:
    """max |θ| over the whole run [rad]."""
    return float(np.max(np.abs(result["sway_theta"])))


def rms_sway_rad(result: SimulationResult) -> float:
    """Root mean square of θ over the whole run [rad]."""
    return float(np.sqrt(np.mean(np.square(result["sway_theta"]))))


def peak_force_N(result: SimulationResult) -> float:
    """max |f| of the applied trolley force [N]."""
    return float(np.max(np.abs(result["force"])))


def control_tv_N(result: SimulationResult) -> float:
    """Total variation Σ|f_{k+1} − f_k| of the force command [N] (a chattering measure)."""
    return float(np.sum(np.abs(np.diff(result["force_command"]))))


METRICS: dict[str, tuple[Callable[[SimulationResult], float], str]] = {
    "payload_band_m": (payload_band_m, "m"),
    "sway_band_rad": (sway_band_rad, "rad"),
    "settle_time_s": (settle_time_s, "s"),
    "trolley_settle_time_s": (trolley_settle_time_s, "s"),
    "peak_sway_rad": (peak_sway_rad, "rad"),
    "rms_sway_rad": (rms_sway_rad, "rad"),
    "peak_force_N": (peak_force_N, "N"),
    "control_tv_N": (control_tv_N, "N"),
}
"""Name → (function, unit) of every reported metric."""


def compute_all(result: SimulationResult) -> dict[str, float]:
    """All `METRICS` of one result."""
    return {name: fn(result) for name, (fn, _) in METRICS.items()}
