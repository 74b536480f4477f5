"""A run's verdict: each of the scenario's ``[criteria]`` against its metric.

``seacrane run``, ``compare`` and ``reproduce`` print one line per criterion after the
metrics (measured, limit, pass or fail) and ``run`` writes the verdict into
``<id>.metrics.json``; ``--require-criteria`` makes a failed criterion exit 5
(docs/inputs.md). A campaign is judged by its own ``criterion`` expression instead.

Criterion → metric (pass: measured ≤ limit; a NaN metric fails):

================== ================================ ==========================================
criterion          metric                           default (l: the controller's rope length)
================== ================================ ==========================================
payload_band       payload_band_m                   0.02 m × l/0.7 m
sway_band          sway_band_rad                    0.01 rad
delta_band         delta_band_rad                   sway_band (0.01 rad when both are absent)
radius_band        payload_band_radius_m            payload_band (0.02 m × l/0.7 m when both
                                                    are absent)
transfer_time      transfer_time_s                  1.1 × transfer_time_bound_s where it is
                                                    finite and > 0, else 4 s × √(l/0.7 m)
overshoot          payload_overshoot_m              1 % of the move |Y_d − y(0)|
touchdown_velocity |touchdown_velocity_m_per_s|     0.02 m/s × √(l/0.7 m)
================== ================================ ==========================================

The defaults are the lab crane's values (l = 0.7 m: the paper's bands ±0.02 m and
0.01 rad, a 4 s transfer, a 2 cm/s touchdown) scaled to the crane as the design scales
its gains (`seacrane.control.design`): lengths × l/0.7 m, angles unchanged, times and
speeds × √(l/0.7 m) (Froude). ``transfer_time`` and ``overshoot`` are judged only where the
payload moves (Y_d ≠ y(0)), ``touchdown_velocity`` only in a landing. ``radius_band`` and
``delta_band`` follow ``payload_band`` and ``sway_band`` when absent: those judged the
horizontal radius and δ in 3-D before the out-of-plane criteria had keys of their own, so
a file that gives only them keeps its meaning.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from seacrane.control.design import LAB_ROPE
from seacrane.loop.config import CRITERIA_KEYS, Criteria

__all__ = [
    "CRITERION_METRICS",
    "EXIT_CRITERIA",
    "LAB_CRITERIA",
    "TRANSFER_MARGIN",
    "Judgement",
    "applies",
    "default_bands",
    "length_ratio",
    "verdict",
    "verdict_json",
    "verdict_lines",
    "verdict_summary",
]

EXIT_CRITERIA = 5
"""Exit status of ``run``/``compare``/``reproduce --require-criteria`` when a criterion fails."""

CRITERION_METRICS: dict[str, tuple[str, str]] = {
    "payload_band": ("payload_band_m", "m"),
    "sway_band": ("sway_band_rad", "rad"),
    "delta_band": ("delta_band_rad", "rad"),
    "radius_band": ("payload_band_radius_m", "m"),
    "transfer_time": ("transfer_time_s", "s"),
    "overshoot": ("payload_overshoot_m", "m"),
    "touchdown_velocity": ("touchdown_velocity_m_per_s", "m/s"),
}
"""Criterion → (the metric it judges, unit); ``touchdown_velocity`` judges the metric's
magnitude."""

LAB_CRITERIA: dict[str, float] = {
    "payload_band": 0.02,  # m, the paper's band
    "sway_band": 0.01,  # rad
    "delta_band": 0.01,  # rad
    "radius_band": 0.02,  # m
    "transfer_time": 4.0,  # s, without a transfer_time_bound_s
    "overshoot": 0.01,  # fraction of the move
    "touchdown_velocity": 0.02,  # m/s
}
"""The lab crane's criteria (l = 0.7 m), before scaling (`overshoot`: a fraction of the
move)."""

TRANSFER_MARGIN = 1.1
"""Default ``transfer_time``: this × the minimum transfer time ``transfer_time_bound_s``."""


@dataclass(frozen=True)
class Judgement:
    """One criterion of a verdict.

    Parameters
    ----------
    name : str
        The ``[criteria]`` key.
    metric : str
        The metric it judges (`CRITERION_METRICS`).
    measured : float
        The metric's value (its magnitude for ``touchdown_velocity``) [unit]; NaN: none.
    limit : float
        The largest allowed value [unit].
    unit : str
        Unit of ``measured`` and ``limit``.
    passed : bool
        ``measured <= limit`` (False for NaN).
    default : bool
        ``limit`` is the default (scaled from the lab), not the scenario file's.
    """

    name: str
    metric: str
    measured: float
    limit: float
    unit: str
    passed: bool
    default: bool


def length_ratio(scenario: Any) -> float:
    """l/l_lab: the controller's (nominal) rope length over the lab's 0.7 m [-] (exactly 1
    on the lab crane), the scale of the default criteria."""
    return float(scenario.nominal.rope_length) / LAB_ROPE


def default_bands(ratio: float) -> dict[str, float]:
    """The default ``payload_band`` [m] and ``sway_band`` [rad] of a crane whose rope is
    ``ratio`` × the lab's (what the scenario parser stores in `Criteria`)."""
    return {"payload_band": LAB_CRITERIA["payload_band"] * ratio,
            "sway_band": LAB_CRITERIA["sway_band"]}  # fmt: skip


def _moves(scenario: Any) -> bool:
    return float(scenario.target_payload_y) != float(scenario.simulation.initial_trolley_y)


def _default_limit(name: str, scenario: Any, metrics: Mapping[str, float]) -> float:
    r = length_ratio(scenario)
    if name == "radius_band":  # the planar band's, as before there was a radius_band
        return float(scenario.criteria.payload_band)
    if name == "delta_band":  # likewise the in-plane sway's
        return float(scenario.criteria.sway_band)
    if name == "payload_band":
        return LAB_CRITERIA[name] * r
    if name == "sway_band":
        return LAB_CRITERIA[name]
    if name == "transfer_time":
        bound = float(metrics.get("transfer_time_bound_s", math.nan))
        if math.isfinite(bound) and bound > 0.0:
            return TRANSFER_MARGIN * bound
        return LAB_CRITERIA[name] * math.sqrt(r)
    if name == "overshoot":
        move = abs(float(scenario.target_payload_y) - float(scenario.simulation.initial_trolley_y))
        return LAB_CRITERIA[name] * move
    return LAB_CRITERIA[name] * math.sqrt(r)  # touchdown_velocity


def applies(name: str, scenario: Any) -> bool:
    """Whether criterion ``name`` judges ``scenario``'s runs: ``transfer_time`` and
    ``overshoot`` only where the payload moves (Y_d ≠ y(0)), ``touchdown_velocity`` only in
    a landing; the bands always."""
    if name in ("transfer_time", "overshoot"):
        return _moves(scenario)
    if name == "touchdown_velocity":
        return scenario.landing is not None
    return True


def verdict(scenario: Any, metrics: Mapping[str, float]) -> list[Judgement]:
    """Each applicable criterion of ``scenario.criteria`` against ``metrics`` (a run's
    `seacrane.loop.metrics.compute_all`), in `CRITERIA_KEYS` order.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario (its criteria, rope length, move and landing).
    metrics : mapping
        Metric name → value.

    Returns
    -------
    list of Judgement
        One per criterion that applies (`applies`).
    """
    crit: Criteria = scenario.criteria
    out = []
    for name in CRITERIA_KEYS:
        if not applies(name, scenario):
            continue
        metric, unit = CRITERION_METRICS[name]
        given = getattr(crit, name)
        default = given is None or name in crit.defaults
        limit = _default_limit(name, scenario, metrics) if given is None else float(given)
        measured = float(metrics.get(metric, math.nan))
        if name == "touchdown_velocity":
            measured = abs(measured)
        passed = bool(measured <= limit)  # NaN: False
        out.append(Judgement(name, metric, measured, limit, unit, passed, default))
    return out


def _shown(j: Judgement) -> str:
    if math.isfinite(j.measured):
        return f"{j.measured:.4g} {j.unit}"
    if j.name == "transfer_time":
        return "not reached"
    if j.name == "touchdown_velocity":
        return "no touchdown"
    return "NaN"


def verdict_lines(judgements: list[Judgement], indent: str = "  ") -> list[str]:
    """The verdict as text: a summary line, then one line per criterion (name, measured,
    limit with its unit, the metric, pass or FAIL, and ``(default, scaled from the lab)``
    where the limit is a default)."""
    lines = [f"verdict: {verdict_summary(judgements)}"]
    width = max((len(j.name) for j in judgements), default=0)
    for j in judgements:
        note = " (default, scaled from the lab)" if j.default else ""
        limit = f"{j.limit:.4g} {j.unit}"
        lines.append(f"{indent}{j.name:<{width}} {_shown(j):>14} <= {limit:<12} "
                     f"{'pass' if j.passed else 'FAIL'}  [{j.metric}]{note}")
    return lines


def verdict_summary(judgements: list[Judgement]) -> str:
    """``"5 of 6 criteria hold (failed: transfer_time)"``."""
    failed = [j.name for j in judgements if not j.passed]
    text = f"{len(judgements) - len(failed)} of {len(judgements)} criteria hold"
    return text + (f" (failed: {', '.join(failed)})" if failed else "")


def verdict_json(judgements: list[Judgement]) -> dict[str, Any]:
    """The verdict as the JSON object of ``<id>.metrics.json`` (``"verdict"``): ``passed``
    (all hold) and, per criterion, its metric, measured value (null: NaN), limit, unit,
    pass and whether the limit is the default."""
    return {
        "passed": all(j.passed for j in judgements),
        "criteria": {
            j.name: {"metric": j.metric,
                     "measured": j.measured if math.isfinite(j.measured) else None,
                     "limit": j.limit, "unit": j.unit, "passed": j.passed,
                     "default": j.default}
            for j in judgements
        },
    }  # fmt: skip
