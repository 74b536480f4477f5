"""Fair, paired comparison of controllers on one scenario (``seacrane compare``).

Every controller runs the *same* scenario — same plant, same ship-motion realisation, same
sensor-noise draws (the streams come from the scenario's seed) — and sees the same
measurements processed the same way (Kalman roll filter, backward differences). Each one
uses the scenario's roll-compensation setting (eq. 4 on or off), its nominal model and its
estimator, so the only difference is the control law.

Controllers (`CONTROLLERS`):

- ``fsmc`` — fuzzy sliding mode, eq. (13), the scenario's SMC tuning;
- ``smc`` — sliding mode with constant K and the scenario's switching function;
- ``smc-sign`` — sliding mode with constant K and sgn(s), eq. (12) as printed;
- ``bl-smc`` — boundary-layer sliding mode: constant K with sat(s, λ), eq. (25);
- ``lqr``, ``pd``, ``zvd`` — the baselines of `seacrane.control.baselines` with their defaults.

All of them run compiled (`seacrane.loop.simulate`); the registry is
`seacrane.control.dispatch.CONTROLLERS`.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable
from pathlib import Path

from seacrane.control.dispatch import CONTROLLERS, make_controller, parse_controller_list
from seacrane.control.user import is_user_spec
from seacrane.errors import SeacraneInputError
from seacrane.io import atomic_write_text
from seacrane.loop.config import Scenario
from seacrane.loop.guarded import simulate_guarded
from seacrane.loop.metrics import METRICS, compute_all
from seacrane.loop.result import SimulationResult
from seacrane.loop.simulate import simulate
from seacrane.study.plots import comparison_figure, save_figure
from seacrane.validation import did_you_mean
from seacrane.workers import DEFAULT_CONTROLLER_TIMEOUT_S

__all__ = ["CONTROLLERS", "make_controller", "compare", "default_metrics",
           "parse_controller_list", "parse_metric_list"]


PLANAR_METRICS = ("payload_band_m", "sway_band_rad", "settle_time_s", "peak_sway_rad",
                  "peak_force_N", "control_tv_N")
"""The columns of the comparison table of every scenario (the band metrics its criteria
judge, settling, sway and effort)."""
THREE_D_METRICS = ("payload_band_radius_m", "delta_band_rad", "peak_gantry_force_N")
HOIST_METRICS = ("hoist_travel_m", "peak_tension_N")
LANDING_METRICS = ("touchdown_time_s", "touchdown_velocity_m_per_s", "touchdown_offset_m")


def default_metrics(scenario: Scenario, names: list[str]) -> list[str]:
    """The table's default columns: `PLANAR_METRICS`, plus the 3-D ones when the scenario
    or a controller of ``names`` is 3-D, the hoist's with a ``[hoist]`` and the touchdown's
    with a ``[landing]`` (``--metrics all`` gives every metric)."""
    chosen = list(PLANAR_METRICS)
    if scenario.own_3d is not None or any(n.endswith("-3d") for n in names):
        chosen += THREE_D_METRICS
    if scenario.hoist is not None:
        chosen += HOIST_METRICS
    if scenario.landing is not None:
        chosen += LANDING_METRICS
    return chosen


def parse_metric_list(text: str, field: str = "--metrics") -> list[str]:
    """Split ``"payload_band_m,peak_force_N"`` (or ``"all"``) into metric names of
    `METRICS`; raise `SeacraneInputError` on an empty list, an unknown (with the closest
    name) or a repeated one."""
    if text.strip() == "all":
        return list(METRICS)
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise SeacraneInputError(f"{field}: give at least one metric (or all) of "
                                 f"{', '.join(METRICS)}")
    for n in names:
        if n not in METRICS:
            raise SeacraneInputError(f"{field}: unknown metric {n!r}{did_you_mean(n, METRICS)}; "
                                     f"allowed: all, {', '.join(METRICS)}")
    if len(set(names)) != len(names):
        raise SeacraneInputError(f"{field}: a metric is named twice in {text!r}")
    return names


def _table(metrics: dict[str, dict[str, float]], shown: list[str]) -> tuple[str, str]:
    """The CSV (every metric) and the Markdown table (the ``shown`` columns)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["controller", *[f"{m} [{METRICS[m][0]}]" for m in METRICS]])
    for ctl, row in metrics.items():
        w.writerow([ctl, *[repr(row[m]) for m in METRICS]])
    names = shown
    md = ["| controller | " + " | ".join(f"{m} [{METRICS[m][0]}]" for m in names) + " |",
          "|---" * (len(names) + 1) + "|"]
    for ctl, row in metrics.items():
        cells = [("n/a" if not math.isfinite(row[m]) else f"{row[m]:.4g}") for m in names]
        md.append(f"| {ctl} | " + " | ".join(cells) + " |")
    return buf.getvalue(), "\n".join(md) + "\n"


def compare(
    scenario: Scenario,
    names: list[str],
    out: str | Path,
    progress: Callable[[str], None] | None = None,
    engine: str = "auto",
    columns: list[str] | None = None,
    controller_timeout: float = DEFAULT_CONTROLLER_TIMEOUT_S,
) -> tuple[dict[str, dict[str, float]], dict[str, SimulationResult]]:
    """Run ``names`` on ``scenario`` (paired) and write the table and the overlay figure.

    Writes ``<id>.compare.csv`` (every metric), ``<id>.compare.md`` (the columns
    ``columns``, metric names; default `default_metrics`) and ``<id>.compare.png`` into ``out``.
    ``engine`` is ``"auto"`` (default), ``"compiled"`` or ``"interpreted"``
    (`seacrane.loop.simulate.ENGINES`). A user controller (``file.py:name``) is built and
    run in a guard process under ``controller_timeout`` [s] per run
    (`seacrane.loop.guarded.simulate_guarded`: a hang or an ``os._exit`` raises
    `ControllerFailedError` before anything is written).
    """
    folder = Path(out)
    metrics: dict[str, dict[str, float]] = {}
    results: dict[str, SimulationResult] = {}
    for i, name in enumerate(names, start=1):
        result = (simulate_guarded(scenario, name, engine=engine, limit_s=controller_timeout,
                                   field="--controllers")
                  if is_user_spec(name) else simulate(scenario, name, engine=engine))
        results[name] = result
        metrics[name] = compute_all(result)
        if progress is not None:
            note = "" if result.ok else f"  DIVERGED: {result.message}"
            progress(f"[{i}/{len(names)}] {name:<9} payload band "
                     f"{metrics[name]['payload_band_m']:.4g} m{note}")
    csv_text, md_text = _table(metrics, default_metrics(scenario, names)
                               if columns is None else columns)
    header = (f"# {scenario.id}: controller comparison\n\n{scenario.title}\n\n"
              f"Paired runs: same seed ({scenario.seed}), sea and sensor noise. Roll "
              f"compensation {'on' if scenario.controller.roll_compensation else 'off'}.\n\n")
    atomic_write_text(folder / f"{scenario.id}.compare.csv", csv_text)
    atomic_write_text(folder / f"{scenario.id}.compare.md", header + md_text)
    fig = comparison_figure(list(results.values()),
                            [f"{n}: {CONTROLLERS[n][0]}" if n in CONTROLLERS else n
                             for n in names],
                            f"{scenario.id}: {' vs '.join(names)} (paired: seed "
                            f"{scenario.seed}, same ship motion and noise)")  # fmt: skip
    save_figure(fig, folder / f"{scenario.id}.compare.png")
    return metrics, results
