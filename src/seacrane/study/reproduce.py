"""Reproduce the paper: run the built-in scenarios, check the claims, write the files.

``reproduce(out)`` writes into ``out``:

- ``results.json``: ``{scenario_id: {metric: value}}`` (NaN written as null);
- ``claims.md``: each claim of the paper, the criterion it is checked by, the measured value
  and whether it holds;
- ``<scenario_id>.csv``: the series of each run;
- ``<scenario_id>.png``: the figure of each run (the 3-D panels for the scenarios beyond
  the paper), ``compensation.png`` comparing the roll-compensated and uncompensated runs,
  ``oblique.png`` the planar and the 3-D FSMC in the oblique sea, and
  ``<id>-planar-vs-3d.png`` the same side by side for the other 3-D scenarios.
"""

from __future__ import annotations

import contextlib
import json
import math
import operator
import os
import statistics
import time
from collections.abc import Callable, Iterable
from concurrent.futures import Executor, Future
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from seacrane import __version__
from seacrane.control.design import DesignBasis, design_smc3d
from seacrane.io import atomic_write_text
from seacrane.jit import NUMBA_AVAILABLE
from seacrane.loop.config import Scenario
from seacrane.loop.kernel import RunParam
from seacrane.loop.metrics import compute_all
from seacrane.loop.result import SimulationResult
from seacrane.loop.simulate import prepare, simulate
from seacrane.plant.actuator import ActuatorLimits
from seacrane.plant.dynamics import Mode
from seacrane.plant.vessel import SPECTRAL_BLOCK
from seacrane.progress import ProgressBar
from seacrane.study.plots import (
    Envelope,
    Spread,
    comparison_figure,
    roll_record_figure,
    save_figure,
    scenario_figure,
    three_d_comparison_figure,
    three_d_figure,
)
from seacrane.study.report import write_reproduce_report
from seacrane.study.scaling import froude_scale
from seacrane.study.scenarios import builtin_data, builtin_ids, load_scenario, parse_scenario
from seacrane.workers import process_pool

__all__ = ["Claim", "CLAIMS", "PAPER_CLAIMS", "THREE_D_CLAIMS", "SEED_ENSEMBLES",
           "evaluate_claims", "claims_markdown", "over_seeds", "reproduce"]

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
    required : bool
        True when seacrane must reproduce it; False when it is reported as measured (the
        result may depend on a rig effect, explained in ``note``).
    note : str
        What the measurement shows, where that needs saying.
    """

    section: str
    text: str
    criterion: str
    measure: Callable[[Metrics], float]
    op: str
    threshold: float
    unit: str
    required: bool = True
    note: str = ""

    def ran(self, metrics: Metrics) -> bool:
        """Whether the runs this claim needs are in ``metrics`` (``--only`` may skip them)."""
        try:
            self.measure(metrics)
        except KeyError:
            return False
        return True

    def check(self, metrics: Metrics) -> tuple[float, bool]:
        """Measured value and whether the claim holds (NaN never holds; a claim whose runs
        are missing gives NaN and does not hold — see `ran`)."""
        try:
            value = float(self.measure(metrics))
        except KeyError:
            return math.nan, False
        cmp = {"<=": operator.le, ">=": operator.ge}[self.op]
        return value, bool(math.isfinite(value) and cmp(value, self.threshold))


def _m(sid: str, metric: str) -> Callable[[Metrics], float]:
    return lambda r: r[sid][metric]


SIMULATION_CLAIMS: tuple[Claim, ...] = (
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


def _ratio(a: str, b: str, metric: str) -> Callable[[Metrics], float]:
    return lambda r: r[a][metric] / r[b][metric]


_UNCOMP_NOTE = (
    "Without compensation the trolley holds y_d = Y_d on the rolling rail, so the payload "
    "follows the rail (≈ h·sin φ); the switching gain cannot change that kinematics, and on "
    "the simulated rig FSMC and SMC give the same band. The paper's ±0.023 m must come from "
    "an effect of its rig that is not modelled (e.g. how its SMC chattered against the "
    "belt's compliance or the motor's current limit)."
)

EXPERIMENT_CLAIMS: tuple[Claim, ...] = (
    Claim("4.2 Case 1, Fig. 10", "Still platform: both FSMC and SMC restrain the sway",
          "max(exp1, exp1-smc) sway_band_rad ≤ 0.01 rad",
          lambda r: max(r["exp1"]["sway_band_rad"], r["exp1-smc"]["sway_band_rad"]),
          "<=", 0.01, "rad"),
    Claim("4.2 Case 1, Fig. 10", "FSMC reaches the destination in about 2 s",
          "exp1 trolley_settle_time_s (±2 %) ≤ 2.5 s", _m("exp1", "trolley_settle_time_s"),
          "<=", 2.5, "s", required=False,
          note="The transfer time is set by the sliding surface (eq. 24 poles −3.49, "
          "−0.96 ± 2.54j for k1 = 1.83, k2 = 2.5, l = 0.7 m), not by κ: ±2 % settling takes "
          "3.4 s for both controllers (also in the paper's own Fig. 4, 'in 2.5 s')."),
    Claim("4.2 Case 1, Fig. 10", "FSMC outperforms SMC: it reaches the destination sooner",
          "exp1-smc trolley_settle_time_s − exp1 trolley_settle_time_s > 0 s",
          lambda r: r["exp1-smc"]["trolley_settle_time_s"] - r["exp1"]["trolley_settle_time_s"],
          ">=", 0.01, "s", required=False,
          note="Sooner by a few hundredths of a second only: both ride the same surface."),
    Claim("4.2 Case 2, Fig. 11", "SMC without compensation: payload oscillates in ±0.05 m",
          "exp2-smc payload_band_m ≤ 0.05 m", _m("exp2-smc", "payload_band_m"),
          "<=", 0.05, "m", required=False),
    Claim("4.2 Case 2, Fig. 12", "FSMC without compensation: payload within ±0.023 m",
          "exp2-fsmc payload_band_m ≤ 0.023 m", _m("exp2-fsmc", "payload_band_m"),
          "<=", 0.023, "m", required=False, note=_UNCOMP_NOTE),
    Claim("4.2 Case 2, Figs. 11–12", "Tuning the gain by fuzzy logic reduces chattering",
          "exp2-fsmc control_tv_N / exp2-smc control_tv_N < 1",
          _ratio("exp2-fsmc", "exp2-smc", "control_tv_N"), "<=", 0.999, "×", required=False,
          note="Total variation of the force command, same sea, noise and rig."),
    Claim("4.2 Case 3, Fig. 13", "FSMC with Kalman compensation: payload within ±0.02 m",
          "exp3 payload_band_m ≤ 0.02 m", _m("exp3", "payload_band_m"), "<=", 0.02, "m"),
    Claim("4.2 Case 3, Fig. 13", "Compensation improves on both uncompensated cases",
          "min(exp2-smc, exp2-fsmc) payload_band_m / exp3 payload_band_m ≥ 2",
          lambda r: min(r["exp2-smc"]["payload_band_m"], r["exp2-fsmc"]["payload_band_m"])
          / r["exp3"]["payload_band_m"], ">=", 2.0, "×"),
    Claim("4.2 Case 3, Fig. 13", "Chattering almost avoided with FSMC (still platform)",
          "exp1 control_tv_N / exp1-smc control_tv_N < 1",
          _ratio("exp1", "exp1-smc", "control_tv_N"), "<=", 0.999, "×", required=False,
          note="Encoder quantisation and IMU noise keep some chattering for both."),
    Claim("4.2 Case 4, Fig. 14", "Rope shortened to 0.5 m: payload stays in the region",
          "exp4-short payload_band_m ≤ 0.02 m", _m("exp4-short", "payload_band_m"),
          "<=", 0.02, "m"),
    Claim("4.2 Case 4, Fig. 15", "Rope lengthened to 0.85 m: payload stays in the region",
          "exp4-long payload_band_m ≤ 0.02 m", _m("exp4-long", "payload_band_m"),
          "<=", 0.02, "m"),
    Claim("4.2 Case 4, Figs. 14–15", "Sway remains within a small range for both ropes",
          "max(exp4-short, exp4-long) sway_band_rad ≤ 0.01 rad",
          lambda r: max(r["exp4-short"]["sway_band_rad"], r["exp4-long"]["sway_band_rad"]),
          "<=", 0.01, "rad", required=False),
)
"""The claims of the paper's experiments (Sec. 4.2), checked on the simulated rig."""

ENSEMBLE_SEEDS = 20
"""Seeds (0 … 19) of the sea-state ensembles of the 3-D claims: a claim about a random sea
holds for the worst of them, not for one lucky realisation."""

ENSEMBLES = {"sea-oblique": "seed", "sea-oblique-planar": "seed", "landing": "deck phase",
             "landing-nocomp": "deck phase", "fpso-deck": "seed", "fpso-deck-mru": "seed"}
"""Built-ins run over `ENSEMBLE_SEEDS` realisations — seeds (new seas and noise), or phases
of the landing deck's heave and roll (18°·k and 47°·k: touchdowns all over the deck's
cycle); their metrics are kept as ``<id>:worst``, ``<id>:best`` and ``<id>:mean_abs`` (the
max, min and mean magnitude of each metric over the realisations)."""


SEED_ENSEMBLES = ("fig6", "exp1", "exp1-smc", "exp2-fsmc", "exp2-smc", "exp3", "exp4-long",
                  "exp4-short")
"""The paper's scenarios with random inputs (the roll-sensor noise of Fig. 6; the rig's
irregular sea, IMU noise and quantisation): each is also run with seeds 0 … 19, kept as
``<id>@<seed>``, and every claim on them is reported over those seeds — median, range, and
in how many the claim holds — beside the value for the figure's own seed."""


def _seed_key(sid: str, seed: int) -> str:
    return f"{sid}@{seed}"


class _Reads(dict):
    """Metrics that record which scenarios a claim reads."""

    def __init__(self, metrics: Metrics) -> None:
        super().__init__(metrics)
        self.read: set[str] = set()

    def __getitem__(self, key: str) -> dict[str, float]:
        self.read.add(key)
        return super().__getitem__(key)


def over_seeds(claim: Claim, metrics: Metrics) -> tuple[list[float], list[bool]] | None:
    """The claim's value and verdict for each seed of `SEED_ENSEMBLES` (the other
    scenarios as they are), or None when it reads none of them or their seeds were not run."""
    probe = _Reads(metrics)
    try:
        claim.measure(probe)
    except KeyError:
        return None
    random = sorted(probe.read & set(SEED_ENSEMBLES))
    if not random or any(_seed_key(sid, 0) not in metrics for sid in random):
        return None
    values, holds = [], []
    for k in range(ENSEMBLE_SEEDS):
        value, ok = claim.check({**metrics, **{sid: metrics[_seed_key(sid, k)]
                                               for sid in random}})  # fmt: skip
        values.append(value)
        holds.append(ok)
    return values, holds


SIDE_BY_SIDE = ("harmonic-3d", "hoist-transfer", "landing")
"""3-D scenarios whose figure ``<id>-planar-vs-3d.png`` puts the paper's planar FSMC beside
the 3-D FSMC (the oblique sea has its own planar scenario and ``oblique.png``)."""

FULL_SCALE = ("sea-oblique", "landing")
"""3-D scenarios also run at full scale (`FULL_SCALE_FACTOR`, `froude_scale`) as
``<id>-full-scale``."""
FULL_SCALE_FACTOR = 25.0
"""λ of the full-scale versions: the 1:25 model of the mobile harbour."""
FULL_SCALE_LIMITS = ActuatorLimits(trolley_speed_max=4.0, trolley_accel_max=0.5,
                                   gantry_speed_max=0.75, gantry_accel_max=0.3)
"""Drive limits of the full-scale versions (ship-to-shore crane figures, `docs/model.md`,
"Actuator limits"): trolley 4 m/s (240 m/min) and 0.5 m/s², gantry 0.75 m/s (45 m/min) and
0.3 m/s²; the powers follow from the crane (`full_scale_scenario`). The lab scenarios have
none (the paper's ideal force actuator), so Froude scaling alone gives none either."""
FULL_SCALE_HOIST_SPEED = 1.5
"""The full-scale hoist's speed limit with a load [m/s] (90 m/min)."""
FULL_SCALE_POWER_MARGIN = 1.2
"""Drive power ratings over the power of the rated motion (hoist: m_p·g·v_max; trolley:
(m_t + m_p)·a_max·v_max; gantry: (m_g + m_t + m_p)·a_max·v_max)."""


def full_scale_scenario(sid: str, seed: int | None = None) -> Scenario:
    """``<sid>-full-scale``: the built-in ``sid`` Froude-scaled by `FULL_SCALE_FACTOR`
    (`froude_scale`) with the drive limits of a real crane added (`FULL_SCALE_LIMITS`, the
    hoist's speed capped at `FULL_SCALE_HOIST_SPEED`; motor powers
    `FULL_SCALE_POWER_MARGIN` × the power of the rated motion of this crane's masses);
    the 3-D FSMC's gantry channel is designed for the gantry's drive (`design_smc3d`:
    the lab's gains scaled ask it for up to 1.8 m/s² of its 0.3 m/s² and lose δ at the
    limit); ``seed`` another realisation (default: the built-in's seed)."""
    scaled = froude_scale(load_scenario(sid, seed=seed), FULL_SCALE_FACTOR,
                          f"{sid}-full-scale")  # fmt: skip
    crane, lim, k = scaled.crane, FULL_SCALE_LIMITS, FULL_SCALE_POWER_MARGIN
    moving = crane.trolley_mass + crane.payload_mass
    limits = replace(
        lim, trolley_power_max=k * moving * lim.trolley_accel_max * lim.trolley_speed_max,
        gantry_power_max=(k * (moving + crane.gantry_mass) * lim.gantry_accel_max
                          * lim.gantry_speed_max))  # fmt: skip
    hoist = scaled.hoist
    if hoist is not None:
        speed = min(hoist.speed_max, FULL_SCALE_HOIST_SPEED)
        hoist = replace(hoist, speed_max=speed,
                        power_max=k * crane.payload_mass * crane.gravity * speed)
    out = replace(scaled, actuator=limits, hoist=hoist,
                  title=f"{scaled.title}, ship-to-shore drive limits")
    if out.controller_3d is not None:  # the gantry channel designed for its drive and
        # its own move (the gantry's target; the trolley's transfer is not the gantry's)
        p3 = out.controller_3d
        target_x = (out.crane.gantry_position if p3.target_payload_x is None
                    else p3.target_payload_x)  # fmt: skip
        basis = replace(DesignBasis.of(out),
                        transfer=abs(target_x - out.crane.gantry_position))
        out = replace(out, controller_3d=replace(out.controller_3d, **design_smc3d(
            basis, out.controller)))
    return out


def _worst(sid: str, metric: str) -> Callable[[Metrics], float]:
    return lambda r: r[f"{sid}:worst"][metric]


def _best(sid: str, metric: str) -> Callable[[Metrics], float]:
    return lambda r: r[f"{sid}:best"][metric]


def _soft_landing(r: Metrics) -> float:
    """The worst touchdown of the compensated landing against 0.02 m/s and 0.02 m."""
    v = r["landing:worst"]["touchdown_velocity_m_per_s"], r["landing:best"][
        "touchdown_velocity_m_per_s"]
    return max(max(abs(v[0]), abs(v[1])) / 0.02, r["landing:worst"]["touchdown_offset_m"] / 0.02)


def _held_on_deck(sid: str) -> Callable[[Metrics], float]:
    """The crane-on-deck criterion of ``sid``'s worst sea: max(δ band / 0.01 rad, payload
    radius / 0.02 m) [×]."""
    return lambda r: max(r[f"{sid}:worst"]["delta_band_rad"] / 0.01,
                         r[f"{sid}:worst"]["payload_band_radius_m"] / 0.02)


THREE_D_CLAIMS: tuple[Claim, ...] = (
    Claim("3-D (a)", "Oblique sea: the 3-D FSMC holds the out-of-plane sway in a band of "
          "0.01 rad", f"sea-oblique delta_band_rad, worst of {ENSEMBLE_SEEDS} seas ≤ 0.01 rad",
          _worst("sea-oblique", "delta_band_rad"), "<=", 0.01, "rad"),
    Claim("3-D (a)", "Oblique sea: the 3-D FSMC holds the payload within 0.02 m of its "
          "target in the horizontal plane",
          f"sea-oblique payload_band_radius_m, worst of {ENSEMBLE_SEEDS} seas ≤ 0.02 m",
          _worst("sea-oblique", "payload_band_radius_m"), "<=", 0.02, "m"),
    Claim("3-D (a)", "Oblique sea: the paper's planar FSMC does not hold the out-of-plane "
          "sway (the reason for the gantry channel)",
          f"sea-oblique-planar delta_band_rad, best of {ENSEMBLE_SEEDS} seas ≥ 0.1 rad",
          _best("sea-oblique-planar", "delta_band_rad"), ">=", 0.1, "rad", required=False,
          note="The payload pendulum (l = 0.7 m: 3.7 rad/s) sits in the 1:25 sea's band "
          "(peak 3.1 rad/s); pitch and heave excite δ, which no planar channel sees. Its "
          "trolley channel still reports millimetres (payload_band_m)."),
    Claim("3-D (b)", "Harmonic roll, pitch and heave: the 3-D FSMC holds δ and the payload",
          "harmonic-3d max(delta_band_rad / 0.01 rad, payload_band_radius_m / 0.02 m) ≤ 1",
          lambda r: max(r["harmonic-3d"]["delta_band_rad"] / 0.01,
                        r["harmonic-3d"]["payload_band_radius_m"] / 0.02),
          "<=", 1.0, "×", required=False),
    Claim("3-D (c)", "Hoisting transfer (0.9 → 0.4 → 0.9 m) under roll and pitch: the rope "
          "change does not destabilise the sway",
          "hoist-transfer max(sway_band_rad, delta_band_rad) ≤ 0.01 rad (lowering inside "
          "the window)",
          lambda r: max(r["hoist-transfer"]["sway_band_rad"],
                        r["hoist-transfer"]["delta_band_rad"]), "<=", 0.01, "rad",
          required=False),
    Claim("3-D (c)", "Hoisting transfer: the payload reaches and holds its horizontal target",
          "hoist-transfer payload_band_radius_m ≤ 0.02 m",
          _m("hoist-transfer", "payload_band_radius_m"), "<=", 0.02, "m", required=False),
    Claim("3-D (d)", "Landing on a moving deck: heave compensation reduces the touchdown "
          "relative vertical velocity by at least 3×",
          f"mean |touchdown_velocity_m_per_s| over {ENSEMBLE_SEEDS} deck phases, "
          "landing-nocomp / landing ≥ 3",
          lambda r: r["landing-nocomp:mean_abs"]["touchdown_velocity_m_per_s"]
          / r["landing:mean_abs"]["touchdown_velocity_m_per_s"], ">=", 3.0, "×",
          note="With compensation the hoist follows the crane tip's and the deck's measured "
          "motion, so the payload meets the deck at the profile's approach speed (0.01 m/s); "
          "without it the relative speed is that of the ship and deck motions at the moment "
          "of contact."),
    Claim("3-D (d)", "Landing with compensation: soft and on the spot",
          f"landing, worst of {ENSEMBLE_SEEDS} deck phases: max(|touchdown_velocity| / "
          "0.02 m/s, touchdown_offset / 0.02 m) ≤ 1",
          _soft_landing, "<=", 1.0, "×", required=False),
    Claim("3-D (e)", "Full scale (×25, a 17.5 m rope, a 15.6 t payload, ship-to-shore drive "
          "limits), oblique sea: the 3-D FSMC holds δ and the payload",
          "sea-oblique-full-scale max(delta_band_rad / 0.01 rad, payload_band_radius_m / "
          "0.5 m) ≤ 1",
          lambda r: max(r["sea-oblique-full-scale"]["delta_band_rad"] / 0.01,
                        r["sea-oblique-full-scale"]["payload_band_radius_m"] / 0.5),
          "<=", 1.0, "×", required=False,
          note="Froude similarity is exact in seacrane (`seacrane.study.scaling`): without "
          "drive limits the full-scale run is the lab run in scaled units to ~1e-11 (lengths "
          "×25, times ×5). The full-scale versions add a real crane's drive limits "
          "(`FULL_SCALE_LIMITS`: trolley 4 m/s, 0.5 m/s²; gantry 0.75 m/s, 0.3 m/s²; hoist "
          "1.5 m/s; powers from the masses; `docs/model.md`, \"Actuator limits\"), which "
          "the lab runs do not have. The gantry channel is designed for its 0.3 m/s² "
          "(the lab's gains scaled asked it for 1.8 m/s² and lost δ at the limit); the "
          "pitch's compensation needs 0.57 m/s² and is scaled back with a warning. The "
          "drive does not allow the criterion in this sea: over 20 seeds it reads 2.0–18× "
          "(δ 0.020–0.184 rad, the free pendulum's 0.22–0.99 rad; docs/controllers.md, "
          "\"No runaway at the limits\")."),
    Claim("3-D (e)", "Full scale landing with compensation (ship-to-shore drive limits): "
          "soft touchdown",
          "landing-full-scale |touchdown_velocity_m_per_s| ≤ 0.1 m/s (0.02 m/s ×√25)",
          lambda r: abs(r["landing-full-scale"]["touchdown_velocity_m_per_s"]), "<=", 0.1,
          "m/s", required=False),
    Claim("3-D (f)", "A BEM-sourced vessel, the crane on deck: on the MSS FPSO (WAMIT RAOs, "
          "six motions) with the crane 60 m forward, 20 m to port and 25 m up (1:25), the "
          "3-D FSMC holds δ and the payload in a bow-quartering sea (Hs 4 m, Tp 10 s)",
          f"fpso-deck, worst of {ENSEMBLE_SEEDS} seas: max(delta_band_rad / 0.01 rad, "
          "payload_band_radius_m / 0.02 m) ≤ 1",
          _held_on_deck("fpso-deck"),
          "<=", 1.0, "×",
          note="The crane's motion is the rigid-body transfer of the FPSO's six motions to "
          "its deck position (`CraneOnDeck`, docs/sea.md \"The crane on deck\"): the lever "
          "arm triples the heave of the RAO reference point, and the model is driven by all "
          "six (the base's horizontal acceleration in the yaw-following frame, its yaw rate "
          "and acceleration; docs/model.md). The payload is measured in the crane's mean "
          "(earth-fixed) frame. The controller follows the base's measured surge, sway and "
          "yaw (`controller.base_compensation`, docs/controllers.md \"The crane on deck\"); "
          "without it the same ensemble measures 6.98× (eq. (4) and the 3-D channel alone "
          "compensate roll and pitch about the crane's own origin, not the base's "
          "translation)."),
    Claim("3-D (f)", "The same with a real MRU in the loop: the controller's heave, surge, "
          "sway and yaw are the MRU's high-passed, noisy outputs (20 s corner, 100 s at "
          "full scale) instead of the true motion, the base filters tuned to the MRU",
          f"fpso-deck-mru, worst of {ENSEMBLE_SEEDS} seas: max(delta_band_rad / 0.01 rad, "
          "payload_band_radius_m / 0.02 m) ≤ 1",
          _held_on_deck("fpso-deck-mru"),
          "<=", 1.0, "×", required=False,
          note="Reported, not required: it does not hold. The MRU's translation high-pass "
          "leads the wave-frequency motion (about 8° at a 10 s wave for a 100 s corner) and "
          "its noise enters the base filters, so the compensating references follow the "
          "base less exactly; the true-motion claim above is the controller's limit, this "
          "one a real sensor's. The base filters are tuned to the MRU's noise "
          "(`[estimator.base]`); with the roll filter's tuning the claim reads 1.73× and "
          "the gantry force chatters four times as much (docs/controllers.md, \"The crane "
          "on deck\")."),
)
"""Beyond the paper: the claims of 3-D operation (gantry and hoist axes, roll, pitch and
heave)."""

PAPER_CLAIMS: tuple[Claim, ...] = SIMULATION_CLAIMS + EXPERIMENT_CLAIMS
"""The paper's claims."""

CLAIMS: tuple[Claim, ...] = PAPER_CLAIMS + THREE_D_CLAIMS
"""Every claim checked by `seacrane reproduce`."""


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
    """The claims tables (simulation study, experiments on the simulated rig) as Markdown."""
    lines = [
        "# The paper's claims against what seacrane measures",
        "",
        f"seacrane {__version__}; metrics defined in `seacrane.loop.metrics`. A claim holds when "
        "its criterion holds. *Required* claims must hold; the others are reported as "
        "measured, with what the simulation shows. *Measured* is the figure's own run (its "
        "seed). Where a claim rests on random inputs (Fig. 6's sensor noise, the rig's sea "
        f"and IMU), the last column gives it over seeds 0–{ENSEMBLE_SEEDS - 1}: the median "
        "[range] and in how many seeds the claim holds; the verdict is the figure's.",
        "",
    ]
    sections = (
        ("Sec. 4.1 — simulation study", SIMULATION_CLAIMS, "", "paper"),
        ("Sec. 4.2 — experiments, on the simulated rig", EXPERIMENT_CLAIMS,
         "The rig scenarios (`exp*`) add the DC-motor/belt drive, encoder quantisation, the "
         "IMU and one sample of delay (`seacrane.plant.rig`), and replay the roll of a 1:25 model "
         "of a mobile harbour in a JONSWAP beam sea (Hs 3 m, Tp 12 s at full scale).", "paper"),
        ("Beyond the paper — 3-D", THREE_D_CLAIMS,
         "The crane with its gantry as an actuated axis (bridge 10 kg), a hoist, and the ship "
         "rolling, pitching and heaving (`docs/model.md`, `docs/controllers.md`). The 3-D "
         "FSMC adds a gantry channel of the paper's form and a roll- and pitch-compensating "
         "gantry reference. Random seas are run over "
         f"{ENSEMBLE_SEEDS} seeds and judged on the worst; landings over {ENSEMBLE_SEEDS} "
         "phases of the deck's motion; (e) runs (a) and (d) at full scale (Froude ×25, with "
         "a ship-to-shore crane's drive limits); (f) puts the crane on the deck of a vessel "
         "whose RAOs come from a BEM code (the MSS FPSO's WAMIT file, `docs/sea.md`).", "3-D"),
    )
    counts = {"paper": [0, 0, 0], "3-D": [0, 0, 0]}  # held, required, not run
    for title, claims, intro, group in sections:
        lines += [f"## {title}", ""]
        if intro:
            lines += [intro, ""]
        lines += ["| paper | claim | criterion | measured | holds | required | over seeds |",
                  "|---|---|---|---|---|---|---|"]
        notes = []
        for claim in claims:
            value, holds = claim.check(metrics)
            ran = claim.ran(metrics)
            mark = ""
            if claim.note:
                notes.append(claim.note)
                mark = f" [{len(notes)}]"
            verdict = ("yes" if holds else "no") if ran else "not run"
            seeds = over_seeds(claim, metrics) if ran else None
            spread = "—"
            if seeds is not None:
                vals = [v for v in seeds[0] if math.isfinite(v)]
                med = statistics.median(vals) if vals else math.nan
                low, high = (min(vals), max(vals)) if vals else (math.nan, math.nan)
                spread = (f"{_fmt(med)} [{_fmt(low)}, {_fmt(high)}] {claim.unit}; holds in "
                          f"{sum(seeds[1])}/{len(seeds[1])}")
            lines.append(
                f"| {claim.section} | {_cell(claim.text)} | {_cell(claim.criterion)} | "
                f"{_fmt(value) if ran else '—'} {claim.unit} | {verdict}{mark} | "
                f"{'yes' if claim.required else 'reported'} | {spread} |"
            )
            if claim.required:
                c = counts[group]
                if ran:
                    c[1] += 1
                    c[0] += holds
                else:
                    c[2] += 1
        if notes:
            lines.append("")
            lines += [f"[{i}] {_cell(n)}  " for i, n in enumerate(notes, start=1)]
        lines.append("")
    for group, (held, total, skipped) in counts.items():
        what = "of the paper" if group == "paper" else "of 3-D operation"
        tail = f" ({skipped} not run)" if skipped else ""
        lines.append(f"{held} of {total} required claims {what} hold{tail}.  ")
    lines.append("")
    return "\n".join(lines)


def _json_safe(metrics: Metrics) -> dict:
    return {
        sid: {k: (v if math.isfinite(v) else None) for k, v in m.items()}
        for sid, m in metrics.items()
    }


def _is_three_d(scenario: object) -> bool:
    """A scenario beyond the paper's planar crane (gantry, hoist, pitch or heave)."""
    return bool(getattr(scenario, "paper", "").startswith("beyond the paper: 3-D"))


def _envelope(sid: str) -> Envelope:
    """An empty `Envelope` for the realisations reproduce runs of ``sid`` (`ENSEMBLES`,
    `SEED_ENSEMBLES`), naming the one its figure draws."""
    data = builtin_data(sid)
    if ENSEMBLES.get(sid) == "deck phase":
        deck = data.get("landing", {})

        def deg(key: str) -> float:
            if f"{key}_deg" in deck:
                return float(deck[f"{key}_deg"])
            return math.degrees(float(deck.get(key, 0.0)))

        return Envelope(f"{ENSEMBLE_SEEDS} deck phases",
                        f"the scenario's deck phases (heave {deg('heave_phase'):g}°, roll "
                        f"{deg('roll_phase'):g}°)",
                        f"heave 18°·k, roll 47°·k, k = 0–{ENSEMBLE_SEEDS - 1}; the claims "
                        "judge their mean and worst")  # fmt: skip
    judged = ("the claims judge the worst" if sid in ENSEMBLES
              else "claims.md gives each claim over them")  # fmt: skip
    seed = int(data.get("seed", 0))
    own = (f"seed {seed}" if 0 <= seed < ENSEMBLE_SEEDS
           else f"seed {seed} (the scenario's own, not one of them)")  # fmt: skip
    return Envelope(f"seeds 0–{ENSEMBLE_SEEDS - 1}", own, f"new seas and noise; {judged}")


def _add(envelope: Envelope | None, run: SimulationResult, m: dict[str, float]) -> None:
    """Add ``run`` (its metrics ``m``) to ``envelope``."""
    if envelope is not None:
        envelope.add(run, (m["touchdown_time_s"], m["touchdown_velocity_m_per_s"]))


def _ensemble(sid: str, engine: str, tick: Callable[[str], None] | None = None,
              envelope: Envelope | None = None) -> Metrics:  # fmt: skip
    """``<sid>:worst``, ``<sid>:best`` and ``<sid>:mean_abs`` of every metric over the
    scenario's `ENSEMBLE_SEEDS` realisations (`ENSEMBLES`); each run is added to
    ``envelope`` (its figure's spread)."""
    data = builtin_data(sid)

    def realisation(k: int) -> dict:
        if ENSEMBLES[sid] == "seed":
            return {**data, "seed": k}
        deck = {key: v for key, v in data["landing"].items()
                if key not in ("heave_phase", "roll_phase")}  # fmt: skip
        return {**data, "landing": {**deck, "heave_phase_deg": 18.0 * k,
                                    "roll_phase_deg": 47.0 * k}}  # fmt: skip

    runs = []
    for k in range(ENSEMBLE_SEEDS):
        run = simulate(parse_scenario(realisation(k)), engine=engine)
        runs.append(compute_all(run, compiled=engine != "interpreted"))
        _add(envelope, run, runs[-1])
        if tick is not None:
            tick(f"{sid}@{k}")

    def over(pick: Callable[..., float]) -> dict[str, float]:
        # NaN anywhere (a metric a run cannot give) stays NaN: no claim passes on it
        return {k: (math.nan if any(math.isnan(r[k]) for r in runs) else pick(r[k] for r in runs))
                for k in runs[0]}  # fmt: skip

    def mean_abs(values: Iterable[float]) -> float:
        v = [abs(x) for x in values]
        return sum(v) / len(v)

    return {f"{sid}:worst": over(max), f"{sid}:best": over(min),
            f"{sid}:mean_abs": over(mean_abs)}  # fmt: skip


def reproduce(
    out: str | Path,
    scenario_ids: list[str] | None = None,
    progress: Callable[[str], None] | None = None,
    engine: str = "compiled",
    bar: bool = False,
    workers: int = 0,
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
    engine : str
        ``"compiled"`` (default: reproduce makes about 100 runs on a few kernels, so
        compiling pays at once), ``"auto"`` or ``"interpreted"``: the same loop run by
        CPython (`seacrane.loop.simulate.ENGINES`; the results are the same bit for bit).
    bar : bool
        Show a progress bar on stderr when it is a terminal (`seacrane.progress`), each
        run weighted by its cost (`run_cost`).
    workers : int
        Worker processes (`seacrane.workers.process_pool`) that compile the distinct
        kernels in parallel and then draw the figures while the runs go on; 0 (default)
        does everything in this process. ``seacrane reproduce`` uses one per core
        (`default_workers`). The results and figures are the same bytes either way. The
        workers are spawned: a script that passes ``workers`` must call reproduce under
        ``if __name__ == "__main__":``.
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    ids = scenario_ids or builtin_ids()
    metrics: Metrics = {}
    results: dict[str, SimulationResult] = {}
    plan = _plan(ids)
    runs = sum(not key.endswith(".png") for key, _ in plan)  # the counter counts runs
    meter = ProgressBar(sum(c for _, c in plan), "reproduce", "runs", items=runs,
                        enabled=None if bar else False)  # fmt: skip
    meter.shows_notes = bar  # a divergence is printed by the command, not by the API
    costs = dict(plan)

    def tick(key: str) -> None:  # the counter counts runs; a figure adds its cost only
        meter.advance(0 if key.endswith(".png") else 1, costs.get(key, 1.0), key)

    try:
        with contextlib.ExitStack() as stack:
            pool = stack.enter_context(process_pool(workers)) if workers > 0 else None
            figures = _Figures(pool, tick)

            def run_tick(key: str) -> None:  # a run done: and the figures finished since
                tick(key)
                figures.collect()

            if engine == "compiled":
                meter.status("compiling the kernels (once: numba caches them on disk)")
                _compile_kernels(ids, pool)  # before the clock: the ETA measures runs only
                meter.restart()
            _run_all(folder, ids, metrics, results, progress, engine, run_tick, meter,
                     figures)  # fmt: skip
            figures.collect(wait=True)
    finally:
        meter.close()
    claims_md = claims_markdown(metrics)
    atomic_write_text(folder / "claims.md", claims_md)
    write_reproduce_report(folder, claims_md, results)
    return metrics, results


def _compile_kernels(ids: list[str], pool: Executor | None = None) -> None:
    """Compile (or load from numba's cache) every kernel the runs of ``ids`` use, by
    running each scenario (and the planar FSMC beside a 3-D one) for two control periods
    and taking its metrics with the compiled accumulator.

    With a worker ``pool`` the distinct kernels are first compiled there in parallel, the
    largest first, each worker writing numba's on-disk cache; this process then loads
    them (where numba has no cache location it compiles them again here: correct, only
    slower)."""
    tasks = _compile_tasks(ids)
    if pool is not None and NUMBA_AVAILABLE and len(tasks) > 1:
        last = len(tasks) - 1  # the metric accumulator with the shortest kernel
        for fut in [pool.submit(_compile_one, sid, name, i == last)
                    for i, (sid, name) in enumerate(tasks)]:  # fmt: skip
            fut.result()
    for sid in ids:
        _compile_one(sid, None, True)
        if sid in SIDE_BY_SIDE:
            _compile_one(sid, "fsmc", False)


def _short(sid: str) -> Any:
    """``sid`` cut to two control periods, or to the `SPECTRAL_BLOCK` RK4 steps that an
    irregular sea needs to be sampled on the compiled path (`grid_kinematics`)."""
    sc = load_scenario(sid)
    sim = sc.simulation
    periods = max(2, math.ceil(SPECTRAL_BLOCK * sim.integrator_step / sim.control_period))
    return sc.with_simulation(duration=periods * sim.control_period)


def _compile_tasks(ids: list[str]) -> list[tuple[str, str | None]]:
    """One (scenario, controller) per distinct run kernel (control law and plant model)
    the runs of ``ids`` use, 3-D kernels first (they compile longest)."""
    seen: dict[tuple[int, int], tuple[str, str | None]] = {}
    for sid in ids:
        for name in (None, "fsmc") if sid in SIDE_BY_SIDE else (None,):
            p = prepare(_short(sid), name)
            seen.setdefault((int(p.kind), int(p.rp[RunParam.MODE])), (sid, name))
    return [seen[key] for key in sorted(seen, key=lambda k: (k[1] == int(Mode.PLANAR), k))]


def _compile_one(sid: str, controller: str | None, metrics: bool) -> None:
    """Compile the kernels of a short run of ``sid`` with ``controller`` (None: the
    scenario's own), and with ``metrics`` the compiled metric accumulator."""
    result = simulate(_short(sid), controller, engine="compiled")
    if metrics:
        compute_all(result, compiled=True)


SEA_COST = 4e5
"""Cost of synthesising an irregular sea, in planar RK4 steps (about 0.23 s)."""
FIGURE_COST = 1.3e6
"""Cost of drawing and writing a figure, in planar RK4 steps (about 0.8 s)."""


def run_cost(sid: str) -> float:
    """A built-in's relative cost for the progress bar: its RK4 steps (×2.5 for a 3-D
    model), plus the irregular sea's synthesis (`SEA_COST`)."""
    sc = load_scenario(sid)
    steps = sc.simulation.samples * sc.simulation.substeps
    sea = SEA_COST if type(sc.ship).__name__ in ("WaveInducedMotion", "ScaledMotion",
                                                 "CraneOnDeck") else 0.0  # fmt: skip
    return steps * (2.5 if _is_three_d(sc) else 1.0) + sea


def _plan(ids: list[str]) -> list[tuple[str, float]]:
    """Every run and figure reproduce makes for ``ids``, with its cost, in order (keys as
    `tick`; a figure's key is its file name)."""
    cost = {sid: run_cost(sid) for sid in ids}
    plan = [(sid, cost[sid]) for sid in ids] + [(f"{sid}.png", FIGURE_COST) for sid in ids]
    plan += [(f"{sid}@{k}", cost[sid]) for sid in ENSEMBLES if sid in cost
             for k in range(ENSEMBLE_SEEDS)]  # fmt: skip
    plan += [(f"{sid}#{k}", cost[sid]) for sid in SEED_ENSEMBLES if sid in cost
             for k in range(ENSEMBLE_SEEDS)]  # fmt: skip
    plan += [(key, c) for sid in FULL_SCALE if sid in cost
             for key, c in ((f"{sid}-full-scale", cost[sid]),
                            (f"{sid}-full-scale.png", FIGURE_COST))]  # fmt: skip
    plan += [(key, c) for sid in SIDE_BY_SIDE if sid in cost
             for key, c in ((f"{sid}:planar", cost[sid]),
                            (f"{sid}-planar-vs-3d.png", FIGURE_COST))]  # fmt: skip
    pairs = {"compensation.png": ("fig5", "fig5-nocomp"),
             "oblique.png": ("sea-oblique", "sea-oblique-planar"), "roll_record.png": ("exp3",)}
    plan += [(name, FIGURE_COST) for name, need in pairs.items()
             if all(sid in cost for sid in need)]  # fmt: skip
    return plan


MAX_WORKERS = 8
"""At most this many reproduce workers (each holds numba, matplotlib and a few results)."""


def default_workers() -> int:
    """The worker processes of ``seacrane reproduce``: one per core this process may use
    (its CPU affinity), at most `MAX_WORKERS`, where there are two or more (drawing a
    figure costs more than most runs); none on one core (everything then runs in the main
    process)."""
    try:
        cores = len(os.sched_getaffinity(0))  # the cores this process may run on
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return min(cores, MAX_WORKERS) if cores > 1 else 0


def _draw(figure: Callable[..., Any], args: tuple, path: Path) -> Path:
    """Draw ``figure(*args)`` (a `seacrane.study.plots` function) and write the PNG."""
    return save_figure(figure(*args), path)


class _Figures:
    """The figures of a reproduce: drawn in the worker ``pool`` while the runs go on
    (each result is sent to a worker; the PNG is written there, atomically), or here when
    there is no pool. ``tick(name)`` is called in this process for each finished figure."""

    def __init__(self, pool: Executor | None, tick: Callable[[str], None]) -> None:
        self.pool = pool
        self.tick = tick
        self.pending: dict[Future, str] = {}

    def add(self, figure: Callable[..., Any], args: tuple, path: Path) -> None:
        """Draw ``figure(*args)`` into ``path`` (now, or in a worker)."""
        if self.pool is None:
            _draw(figure, args, path)
            self.tick(path.name)
            return
        self.pending[self.pool.submit(_draw, figure, args, path)] = path.name
        self.collect()

    def collect(self, wait: bool = False) -> None:
        """Count the finished figures (all of them with ``wait``); a figure that failed
        raises its error here."""
        for fut in list(self.pending):
            if wait or fut.done():
                fut.result()
                self.tick(self.pending.pop(fut))


def _run_all(folder: Path, ids: list[str], metrics: Metrics,
             results: dict[str, SimulationResult], progress: Callable[[str], None] | None,
             engine: str, tick: Callable[[str], None], meter: ProgressBar,
             figures: _Figures) -> None:  # fmt: skip
    """The runs and figures of `reproduce`, into ``metrics``, ``results`` and ``folder``
    (the figures through ``figures``: drawn beside the runs)."""
    fast = engine != "interpreted"  # the metrics by the compiled accumulator
    later: dict[str, tuple[Callable[..., Any], tuple, Path]] = {}  # drawn with their spread
    spreads: dict[str, Spread] = {}
    for i, sid in enumerate(ids, start=1):
        start = time.perf_counter()
        scenario = load_scenario(sid)
        result = simulate(scenario, engine=engine)
        results[sid] = result
        metrics[sid] = compute_all(result, compiled=fast)
        result.to_csv(folder / f"{sid}.csv")
        figure = three_d_figure if _is_three_d(scenario) else scenario_figure
        if sid in ENSEMBLES or sid in SEED_ENSEMBLES:  # once its realisations have run
            later[sid] = (figure, (result, f"{sid}: {scenario.title}"), folder / f"{sid}.png")
        else:
            figures.add(figure, (result, f"{sid}: {scenario.title}"), folder / f"{sid}.png")
        if not result.ok and meter.shows_notes:
            meter.write(f"{sid}: DIVERGED: {result.message}")
        if progress is not None:
            status = "" if result.ok else f"  DIVERGED: {result.message}"
            progress(f"[{i}/{len(ids)}] {sid:<14} {time.perf_counter() - start:6.2f} s{status}")
        tick(sid)

    def spread_figure(sid: str, envelope: Envelope) -> None:
        spreads[sid] = envelope.spread()
        figure, args, path = later.pop(sid)
        figures.add(figure, (*args, spreads[sid]) if figure is scenario_figure
                    else (*args, None, None, spreads[sid]), path)  # fmt: skip

    for sid in ENSEMBLES:
        if sid in results:
            envelope = _envelope(sid)
            metrics.update(_ensemble(sid, engine, tick, envelope))
            spread_figure(sid, envelope)
    for sid in SEED_ENSEMBLES:  # the paper's random scenarios over seeds 0 … 19
        if sid in results:
            data = builtin_data(sid)
            envelope = _envelope(sid)
            for k in range(ENSEMBLE_SEEDS):
                run = simulate(parse_scenario({**data, "seed": k}), engine=engine)
                metrics[_seed_key(sid, k)] = compute_all(run, compiled=fast)
                _add(envelope, run, metrics[_seed_key(sid, k)])
                tick(f"{sid}#{k}")
            spread_figure(sid, envelope)
    for sid in FULL_SCALE:  # (e): the Froude-scaled full-scale versions
        if sid in results:
            scaled = full_scale_scenario(sid)
            result = simulate(scaled, engine=engine)
            results[scaled.id] = result
            metrics[scaled.id] = compute_all(result, compiled=fast)
            result.to_csv(folder / f"{scaled.id}.csv")
            figures.add(three_d_figure, (result, f"{scaled.id}: {scaled.title}"),
                        folder / f"{scaled.id}.png")  # bands: the scaled criteria
            tick(f"{sid}-full-scale")
    if "fig5" in results and "fig5-nocomp" in results:
        figures.add(comparison_figure, (
            [results["fig5-nocomp"], results["fig5"]],
            ["FSMC, no roll compensation (y_d = Y_d)", "FSMC with Kalman roll compensation"],
            "Roll 0.02 sin(1.25 t): payload error with and without eq. (4)",
        ), folder / "compensation.png")
    for sid in SIDE_BY_SIDE:  # the 3-D scenarios with the paper's planar FSMC beside them
        if sid in results:
            planar = simulate(load_scenario(sid), "fsmc", engine=engine)
            figures.add(three_d_comparison_figure, (
                [planar, results[sid]],
                ["the paper's planar FSMC (gantry held)", "3-D FSMC"],
                f"{sid}: planar and 3-D FSMC side by side", None, None,
                [None, spreads.get(sid)]),
                folder / f"{sid}-planar-vs-3d.png")  # fmt: skip
            tick(f"{sid}:planar")
    if "sea-oblique" in results and "sea-oblique-planar" in results:
        figures.add(three_d_comparison_figure, (
            [results["sea-oblique-planar"], results["sea-oblique"]],
            ["the paper's planar FSMC (gantry held)", "3-D FSMC (trolley and gantry channels)"],
            "Oblique sea (Hs 4 m, Tp 10 s, heading 135°, 1:25): planar and 3-D FSMC",
            None, None, [spreads.get("sea-oblique-planar"), spreads.get("sea-oblique")],
        ), folder / "oblique.png")
    if "exp3" in results:
        figures.add(roll_record_figure, (results["exp3"],), folder / "roll_record.png")
    atomic_write_text(folder / "results.json", json.dumps(_json_safe(metrics), indent=2) + "\n")
