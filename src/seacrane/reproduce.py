"""Reproduce the paper: run the built-in scenarios, check the claims, write the files.

``reproduce(out)`` writes into ``out``:

- ``results.json``: ``{scenario_id: {metric: value}}`` (NaN written as null);
- ``claims.md``: each claim of the paper, the criterion it is checked by, the measured value
  and whether it holds;
- ``<scenario_id>.csv``: the series of each run;
- ``<scenario_id>.png``: the figure of each run, and ``compensation.png`` comparing the
  roll-compensated and uncompensated runs.
"""

from __future__ import annotations

import json
import math
import operator
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from seacrane import __version__
from seacrane.io import atomic_write_text
from seacrane.metrics import compute_all
from seacrane.plots import comparison_figure, save_figure, scenario_figure
from seacrane.result import SimulationResult
from seacrane.scenarios import builtin_ids, load_scenario
from seacrane.sim import simulate

__all__ = ["Claim", "CLAIMS", "evaluate_claims", "claims_markdown", "reproduce"]

Metrics = dict[str, dict[str, float]]


@dataclass(frozen=True)
class Claim:
    """One statement of the paper and the measurable criterion that checks it.

    Parameters
    ----------
    section : str
        Where the paper says it.
    text : str
        The paper's statement (paraphrased closely).
    criterion : str
        The check, in words, with units.
    measure : callable
        Metrics of all scenarios → the measured value.
    op : str
        Comparison against ``threshold`` ("<=" or ">=").
    threshold : float
        Bound of the criterion (unit as in ``unit``).
    unit : str
        Unit of the measured value.
    """

    section: str
    text: str
    criterion: str
    measure: Callable[[Metrics], float]
    op: str
    threshold: float
    unit: str

    def check(self, metrics: Metrics) -> tuple[float, bool]:
        """Measured value and whether the claim holds (NaN never holds)."""
        try:
            value = float(self.measure(metrics))
        except KeyError:
            return math.nan, False
        cmp = {"<=": operator.le, ">=": operator.ge}[self.op]
        return value, bool(math.isfinite(value) and cmp(value, self.threshold))


def _m(sid: str, metric: str) -> Callable[[Metrics], float]:
    return lambda r: r[sid][metric]


CLAIMS: tuple[Claim, ...] = (
    Claim("4.1, Fig. 4", "Still ship: the trolley reaches the goal 0.5 m in 2.5 s",
          "fig4 trolley_settle_time_s (±2 % of 0.5 m) ≤ 4 s", _m("fig4", "trolley_settle_time_s"),
          "<=", 4.0, "s"),
    Claim("4.1, Fig. 4", "Still ship: no residual sway",
          "fig4 sway_band_rad (max |θ|, t ≥ 5 s) ≤ 0.005 rad", _m("fig4", "sway_band_rad"),
          "<=", 0.005, "rad"),
    Claim("4.1, Fig. 5", "Roll 0.02 sin 1.25t: payload kept within (−0.02 m, 0.02 m)",
          "fig5 payload_band_m (t ≥ 5 s) ≤ 0.02 m", _m("fig5", "payload_band_m"),
          "<=", 0.02, "m"),
    Claim("4.1, Fig. 5", "Roll 0.02 sin 1.25t: sway kept in a band of 0.01 rad (0.6°)",
          "fig5 sway_band_rad (t ≥ 5 s) ≤ 0.01 rad", _m("fig5", "sway_band_rad"),
          "<=", 0.01, "rad"),
    Claim("4.1, Fig. 6", "15 % white noise on the roll measurement: payload within ±0.04 m",
          "fig6 payload_band_m (t ≥ 5 s) ≤ 0.04 m", _m("fig6", "payload_band_m"),
          "<=", 0.04, "m"),
    Claim("4.1, Fig. 6", "15 % white noise on the roll measurement: sway below 0.05 rad (2.9°)",
          "fig6 sway_band_rad (t ≥ 5 s) ≤ 0.05 rad", _m("fig6", "sway_band_rad"),
          "<=", 0.05, "rad"),
    Claim("4.1, Fig. 7", "Rope shortened to 0.5 m (controller keeps 0.7 m): payload insensitive",
          "fig7 payload_band_m ≤ 0.02 m", _m("fig7", "payload_band_m"), "<=", 0.02, "m"),
    Claim("4.1, Fig. 7", "Rope shortened to 0.5 m: sway insensitive",
          "fig7 sway_band_rad ≤ 0.01 rad", _m("fig7", "sway_band_rad"), "<=", 0.01, "rad"),
    Claim("4.1, Fig. 8", "Rope lengthened to 0.85 m (controller keeps 0.7 m): payload insensitive",
          "fig8 payload_band_m ≤ 0.02 m", _m("fig8", "payload_band_m"), "<=", 0.02, "m"),
    Claim("4.1, Fig. 8", "Rope lengthened to 0.85 m: sway insensitive",
          "fig8 sway_band_rad ≤ 0.01 rad", _m("fig8", "sway_band_rad"), "<=", 0.01, "rad"),
    Claim("3.1, 4.1", "The roll-compensating trajectory (eq. 4) is what keeps the payload still",
          "fig5-nocomp payload_band_m / fig5 payload_band_m ≥ 3",
          lambda r: r["fig5-nocomp"]["payload_band_m"] / r["fig5"]["payload_band_m"],
          ">=", 3.0, "×"),
)
"""The claims of the paper's simulation study (Sec. 4.1)."""


def evaluate_claims(metrics: Metrics) -> list[tuple[Claim, float, bool]]:
    """Check every claim against the metrics of the runs."""
    return [(c, *c.check(metrics)) for c in CLAIMS]


def _cell(text: str) -> str:
    """Escape a Markdown table cell."""
    return text.replace("|", "\\|")


def _fmt(value: float) -> str:
    if not math.isfinite(value):
        return "n/a"
    return f"{value:.4g}"


def claims_markdown(metrics: Metrics) -> str:
    """The claims table as Markdown."""
    rows = evaluate_claims(metrics)
    lines = [
        "# The paper's claims against what seacrane measures",
        "",
        f"seacrane {__version__}; metrics defined in `seacrane.metrics`. "
        "A claim holds when its criterion holds.",
        "",
        "| paper | claim | criterion | measured | holds |",
        "|---|---|---|---|---|",
    ]
    for claim, value, holds in rows:
        lines.append(
            f"| {claim.section} | {_cell(claim.text)} | {_cell(claim.criterion)} | "
            f"{_fmt(value)} {claim.unit} | {'yes' if holds else 'no'} |"
        )
    held = sum(h for _, _, h in rows)
    lines += ["", f"{held} of {len(rows)} claims hold.", ""]
    return "\n".join(lines)


def _json_safe(metrics: Metrics) -> dict:
    return {
        sid: {k: (v if math.isfinite(v) else None) for k, v in m.items()}
        for sid, m in metrics.items()
    }


def reproduce(
    out: str | Path,
    scenario_ids: list[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[Metrics, dict[str, SimulationResult]]:
    """Run the built-in scenarios and write results.json, claims.md, CSVs and figures.

    Parameters
    ----------
    out : path
        Output folder (created).
    scenario_ids : list of str, optional
        Subset of the built-ins (default: all).
    progress : callable, optional
        Receives one line per finished run.
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    ids = scenario_ids or builtin_ids()
    metrics: Metrics = {}
    results: dict[str, SimulationResult] = {}
    for i, sid in enumerate(ids, start=1):
        start = time.perf_counter()
        scenario = load_scenario(sid)
        result = simulate(scenario)
        results[sid] = result
        metrics[sid] = compute_all(result)
        result.to_csv(folder / f"{sid}.csv")
        save_figure(scenario_figure(result, f"{sid}: {scenario.title}"), folder / f"{sid}.png")
        if progress is not None:
            status = "" if result.ok else f"  DIVERGED: {result.message}"
            progress(f"[{i}/{len(ids)}] {sid:<14} {time.perf_counter() - start:6.2f} s{status}")
    if "fig5" in results and "fig5-nocomp" in results:
        fig = comparison_figure(
            [results["fig5-nocomp"], results["fig5"]],
            ["FSMC, no roll compensation (y_d = Y_d)", "FSMC with Kalman roll compensation"],
            "Roll 0.02 sin(1.25 t): payload error with and without eq. (4)",
        )
        save_figure(fig, folder / "compensation.png")
    atomic_write_text(folder / "results.json", json.dumps(_json_safe(metrics), indent=2) + "\n")
    atomic_write_text(folder / "claims.md", claims_markdown(metrics))
    return metrics, results
