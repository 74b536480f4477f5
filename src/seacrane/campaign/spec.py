"""Campaign files: thousands of paired closed-loop runs drawn from distributions.

A campaign takes a base scenario, draws ``samples`` realisations of some of its parameters
(and of the seed), and runs every controller of the list on every realisation (paired:
each controller sees the same plant, sea and sensor noise). Each run is judged by a
success criterion on its metrics. With an ``[operability]`` section the realisations are
instead sea states drawn from the cells of a wave scatter diagram (`seacrane.campaign.operability`).

Campaign file (TOML)::

    [campaign]
    id = "robustness"                  # required: letters, digits, '-', '_'
    title = "..."
    base = "fig5"                      # required: built-in scenario id or a scenario TOML
                                       # path (relative to this file)
    seed = 2024                        # campaign seed, integer >= 0 (default 0)
    samples = 70                       # realisations, at most 10^6 (not with [operability])
    controllers = ["fsmc", "smc"]      # names of seacrane.control.dispatch.CONTROLLERS
    criterion = "payload_band_m <= 0.02"   # 'metric op number' joined by 'and'; op <, <=, >, >=
    # criteria = ["payload_band_m <= 0.02", "tension_min_N > 0"]   # or a list, all must hold
    metrics = ["payload_band_m"]       # metrics to summarise (default: the criterion's and
                                       # payload_band_m, sway_band_rad, peak_force_N, control_tv_N)
    chunk_size = 10                    # samples per result chunk (default: ceil(samples/100),
                                       # at most 50)
    bootstrap = 2000                   # bootstrap resamples of the summary
    confidence = 0.95                  # confidence level of the summary
    controller_timeout = 600           # [s] wall-clock limit of one run of a user controller

    [parameters]                       # dotted paths of the scenario schema
    "crane.rope_length" = { dist = "uniform", low = 0.5, high = 0.9 }        # [m]
    "crane.payload_mass" = { dist = "normal", mean = 1.0, std = 0.1, low = 0.7, high = 1.3 }
    "sensors.roll_noise_std" = { dist = "loguniform", low = 1e-4, high = 1e-2 }
    "ship.heading_deg" = { dist = "choice", values = [60.0, 90.0, 120.0] }   # weights = [...]
    "estimator.prediction_steps" = { dist = "integer", low = 0, high = 3 }
    "controller.nominal.rope_length" = 0.7    # a bare value = { dist = "fixed", value = 0.7 }
    seed = { dist = "seed" }           # default: a fresh scenario seed per sample

    [operability]                      # see seacrane.campaign.operability
    scatter = "iacs-north-atlantic"    # built-in table or a CSV path (relative to this file)
    occurrence = "counts"              # "counts" | "probability" | "percent"
    runs_per_cell = 4
    hs_max = 6.0                       # [m] cells above are not simulated (count as not workable)
    min_occurrence = 1e-3              # cells at or below this probability are not simulated
    coarsen = [2, 2]                   # merge H_s x period classes
    within_cell = "uniform"            # sea state drawn uniformly in the cell, or "centre"
    workable_probability = 0.9         # a cell is workable when P(success) >= this

    [operability.headings]             # optional: every cell at every heading
    values_deg = [90.0, 135.0, 180.0]  # [deg]
    rose = [0.5, 0.3, 0.2]             # wave rose (normalised) or "uniform"

    [operability.forecast]             # optional: OP_WF = alpha * OP_LIM (no built-in alpha)
    operation_hours = [12.0]           # T_POP [h], <= 72
    source = "..."                     # where the alpha table comes from
    hs_m = [1.0, 2.0, 4.0]             # OP_LIM of the columns [m]
    periods_h = [12.0]                 # T_POP bound of the rows [h]
    alpha = [[0.68, 0.76, 0.80]]
    interpolation = "step"             # or "linear"

    [operability.joint_model]          # with scatter = "joint-model": a site's DNV-RP-C205
    hs_weibull = [3.041, 1.484, 0.661] # joint model, Weibull H_s [alpha m, beta, gamma m],
    tz_mean = [0.70, 1.27, 0.131]      # E[ln T_z | h] = a0 + a1 h^a2
    tz_std = [0.1334, 0.0264, -0.1906] # std[ln T_z | h] = b0 + b1 exp(b2 h)

Distributions: ``fixed`` (value), ``uniform`` (low < high), ``normal`` (mean, std > 0,
optional low/high truncation, drawn by inversion), ``loguniform`` (0 < low < high),
``choice`` (values, optional weights >= 0, normalised), ``integer`` (low <= high,
inclusive), ``seed`` (an integer in [0, 2³¹)). A table without ``dist`` is a namespace, so
unquoted dotted keys (``crane.rope_length = {...}``) work as well. Every parameter is
validated against the scenario schema when the campaign is loaded, by building the base
scenario with the parameter at each end of its range (every value of a choice): an unknown
key or an out-of-range bound is one `SeacraneInputError` naming the parameter.

Determinism. Sample i's value of parameter ``p`` is drawn from its own generator,
``SeedSequence(campaign_seed, spawn_key=(i, crc32(p)))``: it depends on neither the other
parameters, their order, the chunking, the worker count nor the scheduler. Run ids are
``sample_id * len(controllers) + controller_index``.

Execution: `run_chunk` runs the samples of one chunk through a *runner* (the compiled
batch kernel by default; `RUNNERS`, or ``"module:function"``); `seacrane.campaign.store`
schedules chunks on local processes or Dask and stores them.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import json
import math
import re
import tomllib
import zlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.io import read_input_text
from seacrane.loop.config import Scenario
from seacrane.loop.metrics import METRICS
from seacrane.study.scenarios import parse_scenario
from seacrane.validation import shown, text_line
from seacrane.workers import DEFAULT_CONTROLLER_TIMEOUT_S, MAX_CONTROLLER_TIMEOUT_S, guarded_map

__all__ = [
    "DISTRIBUTIONS",
    "DEFAULT_REPORT_METRICS",
    "Distribution",
    "Parameter",
    "Criterion",
    "OperabilityPlan",
    "Sample",
    "Campaign",
    "RunOutcome",
    "Runner",
    "RUNNERS",
    "load_campaign",
    "parse_campaign",
    "parse_criterion",
    "combine_criteria",
    "compiled_runner",
    "interpreted_runner",
    "resolve_runner",
    "run_chunk",
]

DISTRIBUTIONS = ("fixed", "uniform", "normal", "loguniform", "choice", "integer", "seed")
DEFAULT_REPORT_METRICS = ("payload_band_m", "sway_band_rad", "peak_force_N", "control_tv_N")
STATUSES = ("ok", "diverged", "invalid", "error", "failed")
"""Run status: completed, diverged (NaN metrics), scenario invalid, unexpected exception,
user controller failed (it overran the wall-clock limit per run, ``controller_timeout``, or
its process exited without reporting)."""

_ID_RE = re.compile(r"[A-Za-z0-9][A-Za-z0-9_\-]*")
"""A campaign id (``re.fullmatch``: a trailing newline is not accepted)."""
_ID_MAX = 64
"""Longest campaign id [characters] (it names the default results folder)."""
_SECTIONS = {"campaign", "parameters", "operability"}
_CAMPAIGN_KEYS = {"id", "title", "base", "seed", "samples", "controllers", "criterion", "criteria",
                  "metrics", "chunk_size", "bootstrap", "confidence", "controller_timeout"}
_OPERABILITY_KEYS = {"scatter", "occurrence", "runs_per_cell", "hs_max", "min_occurrence",
                     "coarsen", "within_cell", "workable_probability", "headings", "forecast",
                     "joint_model"}
_HEADINGS_KEYS = {"values_deg", "rose"}
_DIST_KEYS = {
    "fixed": {"value"},
    "uniform": {"low", "high"},
    "normal": {"mean", "std", "low", "high"},
    "loguniform": {"low", "high"},
    "choice": {"values", "weights"},
    "integer": {"low", "high"},
    "seed": set(),
}
_REQUIRED = {"fixed": ("value",), "uniform": ("low", "high"), "normal": ("mean", "std"),
             "loguniform": ("low", "high"), "choice": ("values",), "integer": ("low", "high"),
             "seed": ()}
_SEED_LIMIT = 2**31
_BAND_METRICS = ("payload_band_m", "sway_band_rad", "payload_band_x_m", "payload_band_z_m",
                 "payload_band_radius_m", "payload_rms_x_m", "payload_rms_y_m",
                 "payload_rms_z_m", "payload_rms_radius_m", "delta_band_rad")
"""Metrics over t >= band_start (NaN when the run ends before it)."""
_MESSAGE_LIMIT = 300
MAX_SAMPLES = 10**6
"""Most realisations of a campaign (``samples``, or cells x runs_per_cell)."""
CPU_BUDGET_S = 24 * 3600.0
"""CPU time a campaign may be estimated to need without ``--force`` [s]: 24 CPU-hours."""
COMPILED_STEP_S = 1e-5
"""Estimated CPU time of one control period and RK4 step of a built-in (compiled) run [s]
(measured: 2 µs planar, 8 µs 3-D, on a 2-core VM; taken above both)."""
PYTHON_STEP_S = 1.5e-4
"""The same for a user controller's run (Python or a user kernel in the loop; the upper
end of the interpreted loop's cost, `seacrane.loop.simulate.interpreted_estimate_s`) [s]."""


def _unknown(where: str, key: str, allowed: set[str]) -> SeacraneInputError:
    close = difflib.get_close_matches(key, sorted(allowed), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return SeacraneInputError(
        f"{where}unknown key {key!r}{hint}; allowed: {', '.join(sorted(allowed))}"
    )


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise SeacraneInputError(f"{name}: must be a finite number, got {value!r}")
    return float(value)


def _integer(name: str, value: Any, low: int | None = None, high: int | None = None) -> int:
    ok = not isinstance(value, bool) and isinstance(value, int)
    if ok and low is not None and value < low:
        ok = False
    if ok and high is not None and value > high:
        ok = False
    if not ok:
        rng = (f" >= {low}" if high is None else f" in [{low}, {high}]") if low is not None else ""
        raise SeacraneInputError(f"{name}: must be an integer{rng}, got {value!r}")
    return int(value)


# ---------------------------------------------------------------------------------------
# Distributions


@dataclass(frozen=True)
class Distribution:
    """A distribution of one campaign parameter (see the module docstring).

    Attributes
    ----------
    kind : str
        One of `DISTRIBUTIONS`.
    value : Any
        The value of ``fixed``.
    low, high : float or int or None
        Bounds (uniform, loguniform, integer; optional truncation of normal).
    mean, std : float or None
        Normal mean and standard deviation (std > 0).
    values : tuple
        Values of ``choice``.
    weights : tuple of float or None
        Normalised probabilities of the ``choice`` values (None: equal).
    """

    kind: str
    value: Any = None
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None
    values: tuple = ()
    weights: tuple[float, ...] | None = None

    def sample(self, rng: np.random.Generator) -> Any:
        """One draw (a Python bool, int, float or str)."""
        k = self.kind
        if k == "fixed":
            return copy.deepcopy(self.value)
        if k == "uniform":
            return float(self.low + (self.high - self.low) * rng.random())
        if k == "loguniform":
            lo, hi = math.log(self.low), math.log(self.high)
            return float(math.exp(lo + (hi - lo) * rng.random()))
        if k == "normal":  # truncated to [low, high] by inversion: exact in the far tails
            from scipy.stats import truncnorm

            a = -math.inf if self.low is None else (self.low - self.mean) / self.std
            b = math.inf if self.high is None else (self.high - self.mean) / self.std
            x = float(truncnorm.ppf(rng.random(), a, b, loc=self.mean, scale=self.std))
            if self.low is not None:
                x = max(x, self.low)
            if self.high is not None:
                x = min(x, self.high)
            return x
        if k == "choice":
            i = int(rng.choice(len(self.values), p=self.weights))
            return self.values[i]
        if k == "integer":
            return int(rng.integers(int(self.low), int(self.high) + 1))
        if k == "seed":
            return int(rng.integers(0, _SEED_LIMIT))
        raise AssertionError(k)  # pragma: no cover

    def probes(self) -> list[Any]:
        """Values that are checked against the scenario schema: the ends of the range."""
        k = self.kind
        if k == "fixed":
            return [self.value]
        if k in ("uniform", "loguniform", "integer"):
            return [self.low, self.high]
        if k == "normal":
            lo = self.mean - 4.0 * self.std if self.low is None else self.low
            hi = self.mean + 4.0 * self.std if self.high is None else self.high
            return [float(lo), float(hi)]
        if k == "choice":
            return list(self.values)
        return [0, _SEED_LIMIT - 1]

    @property
    def column_type(self) -> str:
        """Arrow type of the parameter's column: float64, int64, bool or string."""
        k = self.kind
        if k in ("uniform", "loguniform", "normal"):
            return "float64"
        if k in ("integer", "seed"):
            return "int64"
        vals = [self.value] if k == "fixed" else list(self.values)
        if all(isinstance(v, bool) for v in vals):
            return "bool"
        if all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
            return "int64"
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in vals):
            return "float64"
        return "string"

    def describe(self) -> dict[str, Any]:
        """JSON-ready description (for provenance)."""
        d: dict[str, Any] = {"dist": self.kind}
        for key in sorted(_DIST_KEYS[self.kind]):
            v = getattr(self, key)
            if v is not None and v != ():
                d[key] = list(v) if isinstance(v, tuple) else v
        return d


def _parse_distribution(name: str, table: Any) -> Distribution:
    where = f"parameters.{name}"
    if not isinstance(table, dict):
        return Distribution("fixed", value=table)
    kind = table.get("dist")
    if kind not in _DIST_KEYS:
        raise SeacraneInputError(
            f"{where}.dist: must be one of {', '.join(DISTRIBUTIONS)}, got {kind!r}"
        )
    allowed = _DIST_KEYS[kind] | {"dist"}
    for key in table:
        if key not in allowed:
            raise _unknown(f"{where}: ", key, allowed)
    missing = [k for k in _REQUIRED[kind] if k not in table]
    if missing:
        raise SeacraneInputError(f"{where}: {kind} needs {', '.join(missing)}")
    if kind == "fixed":
        return Distribution("fixed", value=table["value"])
    if kind == "seed":
        return Distribution("seed")
    if kind == "integer":
        lo = _integer(f"{where}.low", table["low"])
        hi = _integer(f"{where}.high", table["high"])
        if hi < lo:
            raise SeacraneInputError(f"{where}: integer needs low <= high, got low={lo}, "
                                     f"high={hi}")
        return Distribution("integer", low=lo, high=hi)
    if kind in ("uniform", "loguniform"):
        lo = _number(f"{where}.low", table["low"])
        hi = _number(f"{where}.high", table["high"])
        if not lo < hi:
            raise SeacraneInputError(f"{where}: {kind} needs low < high, got low={lo:g}, "
                                     f"high={hi:g}")
        if kind == "loguniform" and lo <= 0.0:
            raise SeacraneInputError(f"{where}: loguniform needs 0 < low < high, got "
                                     f"low={lo:g}")
        return Distribution(kind, low=lo, high=hi)
    if kind == "normal":
        mean = _number(f"{where}.mean", table["mean"])
        std = _number(f"{where}.std", table["std"])
        if std <= 0.0:
            raise SeacraneInputError(f"{where}: normal needs std > 0, got std={std:g}")
        lo = _number(f"{where}.low", table["low"]) if "low" in table else None
        hi = _number(f"{where}.high", table["high"]) if "high" in table else None
        if lo is not None and hi is not None and not lo < hi:
            raise SeacraneInputError(f"{where}: truncated normal needs low < high, got "
                                     f"low={lo:g}, high={hi:g}")
        from scipy.special import ndtr

        a = 0.0 if lo is None else float(ndtr((lo - mean) / std))
        b = 1.0 if hi is None else float(ndtr((hi - mean) / std))
        if b - a < 1e-9:
            raise SeacraneInputError(
                f"{where}: the truncation [{lo}, {hi}] holds no probability of the normal "
                f"(mean {mean:g}, std {std:g}); put the bounds within a few std of the mean"
            )
        return Distribution("normal", mean=mean, std=std, low=lo, high=hi)
    # choice
    values = table["values"]
    if not isinstance(values, list) or not values:
        raise SeacraneInputError(f"{where}.values: must be a non-empty list, got {values!r}")
    for v in values:
        if not isinstance(v, bool | int | float | str):
            raise SeacraneInputError(f"{where}.values: must be numbers, strings or booleans, "
                                     f"got {v!r}")
    kinds = {type(v) for v in values}
    if len(kinds) > 1 and not kinds <= {int, float}:
        raise SeacraneInputError(f"{where}.values: must all be of one type, got {values!r}")
    if kinds == {int, float}:
        values = [float(v) for v in values]
    weights = None
    if "weights" in table:
        w = table["weights"]
        if not isinstance(w, list) or len(w) != len(values):
            raise SeacraneInputError(f"{where}.weights: must be a list of {len(values)} numbers "
                                     f"(one per value), got {w!r}")
        wf = [_number(f"{where}.weights[{i}]", x) for i, x in enumerate(w)]
        top = max(wf) if wf else 0.0
        if any(x < 0.0 for x in wf) or top <= 0.0:
            raise SeacraneInputError(f"{where}.weights: must be >= 0 with a positive sum, "
                                     f"got {shown(w)}")
        scaled = [x / top for x in wf]  # no overflow of the sum
        total = sum(scaled)
        weights = tuple(x / total for x in scaled)
    return Distribution("choice", values=tuple(values), weights=weights)


@dataclass(frozen=True)
class Parameter:
    """A scenario parameter that a campaign varies.

    Attributes
    ----------
    name : str
        Dotted path in the scenario schema (``crane.rope_length``, ``ship.hs``, ``seed``).
    dist : Distribution
        Its distribution.
    """

    name: str
    dist: Distribution

    @property
    def stream_key(self) -> int:
        """crc32 of the name: the last element of the parameter's spawn key."""
        return zlib.crc32(self.name.encode("utf-8"))


def _flatten(prefix: str, table: Mapping[str, Any], out: dict[str, Any]) -> None:
    for key, value in table.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        if isinstance(value, dict) and "dist" not in value:
            if not value:
                raise SeacraneInputError(f"parameters.{name}: empty table; give a value or a "
                                         f"distribution {{ dist = ..., ... }}")
            _flatten(name, value, out)
        else:
            if name in out:
                raise SeacraneInputError(f"parameters.{name}: given twice")
            out[name] = value


def _set_path(data: dict[str, Any], name: str, value: Any) -> None:
    parts = name.split(".")
    node = data
    for i, part in enumerate(parts[:-1]):
        child = node.get(part)
        if child is None:
            child = node[part] = {}
        if not isinstance(child, dict):
            raise SeacraneInputError(
                f"parameters.{name}: {'.'.join(parts[: i + 1])} is a value, not a table"
            )
        node = child
    node[parts[-1]] = value


# ---------------------------------------------------------------------------------------
# Criterion

_TERM_RE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=|<|>)\s*(\S+)\s*$")
_OPS: dict[str, Callable[[float, float], bool]] = {
    "<=": lambda a, b: a <= b, "<": lambda a, b: a < b,
    ">=": lambda a, b: a >= b, ">": lambda a, b: a > b,
}


@dataclass(frozen=True)
class Criterion:
    """Success criterion: every term ``metric op threshold`` holds (NaN fails).

    Attributes
    ----------
    text : str
        As written in the campaign file.
    terms : tuple of (str, str, float)
        (metric, operator, threshold).
    """

    text: str
    terms: tuple[tuple[str, str, float], ...]

    @property
    def metrics(self) -> list[str]:
        """Metrics the criterion reads."""
        return list(dict.fromkeys(t[0] for t in self.terms))

    def evaluate(self, metrics: Mapping[str, float]) -> bool:
        """True when every term holds; a NaN or missing metric fails."""
        for name, op, threshold in self.terms:
            v = metrics.get(name, math.nan)
            if not (isinstance(v, float | int) and math.isfinite(v)) or not _OPS[op](v, threshold):
                return False
        return True


def parse_criterion(text: Any, where: str = "campaign.criterion") -> Criterion:
    """Parse ``"payload_band_m <= 0.02 and sway_band_rad < 0.01"``.

    Raises
    ------
    SeacraneInputError
        Malformed term or a metric that is not in `seacrane.loop.metrics.METRICS`.
    """
    if not isinstance(text, str) or not text.strip():
        raise SeacraneInputError(f"{where}: must be a string like 'payload_band_m <= 0.02', "
                                 f"got {text!r}")
    terms = []
    for part in re.split(r"\s+and\s+", text.strip()):
        m = _TERM_RE.match(part)
        if not m:
            raise SeacraneInputError(
                f"{where}: cannot read {part!r}; write 'metric op number' with op one of "
                f"<, <=, >, >= (terms joined by 'and')"
            )
        name, op, num = m.groups()
        if name not in METRICS:
            close = difflib.get_close_matches(name, sorted(METRICS), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise SeacraneInputError(
                f"{where}: unknown metric {name!r}{hint}; allowed: {', '.join(METRICS)}"
            )
        try:
            threshold = float(num)
        except ValueError:
            raise SeacraneInputError(f"{where}: {num!r} is not a number in {part!r}") from None
        if not math.isfinite(threshold):
            raise SeacraneInputError(f"{where}: threshold must be finite, got {num!r}")
        terms.append((name, op, threshold))
    return Criterion(text=text.strip(), terms=tuple(terms))


def combine_criteria(criteria: Sequence[Criterion]) -> Criterion:
    """The AND of ``criteria``: one `Criterion` with every term (text joined by ' and ')."""
    if len(criteria) == 1:
        return criteria[0]
    return Criterion(text=" and ".join(c.text for c in criteria),
                     terms=tuple(t for c in criteria for t in c.terms))


def _parse_criteria(camp: Mapping[str, Any]) -> tuple[Criterion, ...]:
    """``campaign.criterion`` (one) or ``campaign.criteria`` (a list, all must hold)."""
    if "criterion" in camp and "criteria" in camp:
        raise SeacraneInputError("campaign.criteria: give campaign.criterion (one) or "
                                 "campaign.criteria (a list), not both")
    if "criteria" in camp:
        items = camp["criteria"]
        if not isinstance(items, list) or not items:
            raise SeacraneInputError("campaign.criteria: must be a non-empty list of criteria "
                                     "like 'payload_band_m <= 0.25', got " + shown(items))
        if len(items) > 20:
            raise SeacraneInputError(f"campaign.criteria: at most 20 criteria, got {len(items)}")
        out = tuple(parse_criterion(c, f"campaign.criteria[{i}]") for i, c in enumerate(items))
        texts = [c.text for c in out]
        if len(set(texts)) != len(texts):
            raise SeacraneInputError(f"campaign.criteria: a criterion is given twice in "
                                     f"{texts!r}"[:300])
        return out
    if "criterion" not in camp:
        raise SeacraneInputError("campaign.criterion: required, e.g. 'payload_band_m <= 0.02' "
                                 "(or campaign.criteria, a list that must all hold)")
    return (parse_criterion(camp["criterion"]),)


# ---------------------------------------------------------------------------------------
# Operability plan


@dataclass(frozen=True)
class OperabilityPlan:
    """The ``[operability]`` section: which sea-state cells are run, and how often.

    Attributes
    ----------
    scatter : str
        Built-in scatter name or the CSV path as written.
    scatter_text : str
        The CSV text (kept, so that results do not depend on the file later).
    scatter_source : str
        File or built-in name.
    occurrence : str
        How the CSV cells are read.
    runs_per_cell : int
        Samples per cell (each runs every controller).
    hs_max : float or None
        Upper H_s edge of the simulated cells [m].
    min_occurrence : float
        Cells with a probability <= this are not simulated [-].
    coarsen : tuple of int
        Merge factors (H_s, period).
    within_cell : str
        ``"uniform"`` or ``"centre"``.
    workable_probability : float
        Threshold of P(success) for a workable cell [-].
    spectrum : str
        The base scenario's spectrum (for T_z → T_p).
    gamma : float or None
        The base scenario's fixed γ, None for the DNV rule.
    headings_deg : tuple of float
        Wave headings every cell is run at [deg] (``[operability.headings] values_deg``);
        empty: the heading is the base scenario's or a ``[parameters]`` draw.
    rose : tuple of float
        Occurrence of each heading (the wave rose, normalised; uniform by default) [-].
    forecast : seacrane.campaign.operability.ForecastPlan or None
        ``[operability.forecast]``: operation periods and the α table of OP_WF = α·OP_LIM.
    """

    scatter: str
    scatter_text: str
    scatter_source: str
    occurrence: str = "counts"
    runs_per_cell: int = 4
    hs_max: float | None = None
    min_occurrence: float = 0.0
    coarsen: tuple[int, int] = (1, 1)
    within_cell: str = "uniform"
    workable_probability: float = 0.9
    spectrum: str = "jonswap"
    gamma: float | None = None
    headings_deg: tuple[float, ...] = ()
    rose: tuple[float, ...] = ()
    forecast: Any = None

    @property
    def n_headings(self) -> int:
        """Headings each cell is run at (1 without ``[operability.headings]``)."""
        return max(1, len(self.headings_deg))

    @property
    def samples(self) -> int:
        """cells × headings × runs_per_cell."""
        return len(self.cells) * self.n_headings * self.runs_per_cell

    def locate(self, sample_id: int) -> tuple[Any, int | None]:
        """(cell, heading index or None) of realisation ``sample_id``: cell-major, then
        heading, then run (without headings: ``sample_id // runs_per_cell``)."""
        block = self.runs_per_cell * self.n_headings
        cell = self.cells[sample_id // block]
        if not self.headings_deg:
            return cell, None
        return cell, (sample_id % block) // self.runs_per_cell

    @cached_property
    def diagram(self) -> Any:
        """The (coarsened) `seacrane.campaign.operability.ScatterDiagram`."""
        from seacrane.campaign.operability import parse_scatter_text

        d = parse_scatter_text(self.scatter_text, source=self.scatter_source,
                               occurrence=self.occurrence)
        return d.coarsen(*self.coarsen)

    @cached_property
    def cells(self) -> list[Any]:
        """The simulated cells (`seacrane.campaign.operability.ScatterCell`), in sample order."""
        from seacrane.campaign.operability import assessed_cells

        return assessed_cells(self.diagram, self.hs_max, self.min_occurrence)

    def sea_state(self, cell: Any, rng_hs: np.random.Generator,
                  rng_t: np.random.Generator) -> tuple[float, float, float]:
        """(H_s [m], scatter period [s], T_p [s]) of one sample of ``cell``."""
        from seacrane.campaign.operability import tz_to_tp

        if self.within_cell == "centre":
            hs, t = cell.hs_centre, cell.t_centre
        else:
            hs = cell.hs_low + (cell.hs_high - cell.hs_low) * rng_hs.random()
            t = cell.t_low + (cell.t_high - cell.t_low) * rng_t.random()
        hs = max(hs, 0.01)
        tp = t if self.diagram.period_kind == "tp" else tz_to_tp(hs, t, self.spectrum,
                                                                 self.gamma)
        return float(hs), float(t), float(tp)


def _parse_operability(table: Any, folder: Path | None, base: dict[str, Any],
                       scatter_text_override: str | None) -> OperabilityPlan:
    from seacrane.campaign.operability import OCCURRENCE_KINDS, assessed_cells, parse_scatter_text
    from seacrane.campaign.operability import scatter_text as read_text

    if not isinstance(table, dict):
        raise SeacraneInputError(f"operability: must be a table, got {table!r}")
    for key in table:
        if key not in _OPERABILITY_KEYS:
            raise _unknown("operability: ", key, _OPERABILITY_KEYS)
    ship = base.get("ship", {})
    if not isinstance(ship, dict) or ship.get("kind") != "sea":
        raise SeacraneInputError(
            "operability: the base scenario's [ship] must be kind = \"sea\" (an irregular sea "
            f"whose hs and tp each run sets), got kind = {ship.get('kind', 'still')!r}"
        )
    if "model_scale" in ship:
        raise SeacraneInputError(
            "operability: the base scenario replays the sea at model scale (ship.model_scale); "
            "operability is assessed at full scale: use a full-scale base scenario"
        )
    if "scatter" not in table:
        raise SeacraneInputError("operability.scatter: required (a scatter diagram CSV path or "
                                 "'iacs-north-atlantic')")
    scatter = table["scatter"]
    if not isinstance(scatter, str):
        raise SeacraneInputError(f"operability.scatter: must be a string, got {scatter!r}")
    if "joint_model" in table or scatter == "joint-model":
        if scatter != "joint-model" or "joint_model" not in table:
            raise SeacraneInputError("operability.joint_model: give scatter = \"joint-model\" "
                                     "together with an [operability.joint_model] table")
        text, source = _joint_model_text(table["joint_model"])
    elif scatter_text_override is None:
        text, source = read_text(scatter, folder)
    else:
        text, source = scatter_text_override, Path(scatter).name
    occurrence = table.get("occurrence", "counts")
    if occurrence not in OCCURRENCE_KINDS:
        raise SeacraneInputError(f"operability.occurrence: must be one of "
                                 f"{', '.join(map(repr, OCCURRENCE_KINDS))}, got {occurrence!r}")
    runs = _integer("operability.runs_per_cell", table.get("runs_per_cell", 4), 1, 100000)
    hs_max = table.get("hs_max")
    if hs_max is not None:
        hs_max = _number("operability.hs_max", hs_max)
        if hs_max <= 0.0:
            raise SeacraneInputError(f"operability.hs_max: must be > 0 m, got {hs_max:g}")
    min_occ = _number("operability.min_occurrence", table.get("min_occurrence", 0.0))
    if not 0.0 <= min_occ < 1.0:
        raise SeacraneInputError(f"operability.min_occurrence: must be in [0, 1), got {min_occ:g}")
    coarsen = table.get("coarsen", [1, 1])
    if not isinstance(coarsen, list) or len(coarsen) != 2:
        raise SeacraneInputError(f"operability.coarsen: must be [hs_factor, period_factor], got "
                                 f"{coarsen!r}")
    cf = (_integer("operability.coarsen[0]", coarsen[0], 1, 100),
          _integer("operability.coarsen[1]", coarsen[1], 1, 100))
    within = table.get("within_cell", "uniform")
    if within not in ("uniform", "centre"):
        raise SeacraneInputError(f"operability.within_cell: must be 'uniform' or 'centre', got "
                                 f"{within!r}")
    wp = _number("operability.workable_probability", table.get("workable_probability", 0.9))
    if not 0.0 < wp <= 1.0:
        raise SeacraneInputError(f"operability.workable_probability: must be in (0, 1], got "
                                 f"{wp:g}")
    diagram = parse_scatter_text(text, source=source, occurrence=occurrence).coarsen(*cf)
    if not assessed_cells(diagram, hs_max, min_occ):
        raise SeacraneInputError(
            "operability: no cell to simulate (check hs_max and min_occurrence against the "
            "scatter table)"
        )
    gamma = ship.get("gamma")
    headings, rose = _parse_headings(table.get("headings"))
    forecast = None
    if "forecast" in table:
        from seacrane.campaign.operability import parse_forecast

        forecast = parse_forecast(table["forecast"], "operability.forecast")
    return OperabilityPlan(
        scatter=scatter, scatter_text=text, scatter_source=source, occurrence=occurrence,
        runs_per_cell=runs, hs_max=hs_max, min_occurrence=min_occ, coarsen=cf,
        within_cell=within, workable_probability=wp,
        spectrum=str(ship.get("spectrum", "jonswap")),
        gamma=None if gamma is None else float(gamma),
        headings_deg=headings, rose=rose, forecast=forecast,
    )


_JOINT_KEYS = {"hs_weibull", "tz_mean", "tz_std", "hs_edges_m", "tz_edges_s", "name"}


def _joint_model_text(table: Any) -> tuple[str, str]:
    """``[operability.joint_model]``: a site's DNV-RP-C205 joint model
    (`seacrane.campaign.operability.JointModel`) → (scatter CSV text, source name).

    Keys: ``hs_weibull = [alpha, beta, gamma]`` (scale [m], shape, location [m]),
    ``tz_mean = [a0, a1, a2]``, ``tz_std = [b0, b1, b2]``, optional ``hs_edges_m`` and
    ``tz_edges_s`` (class edges; default H_s 0–17 m, T_z 3–19 s by 1) and ``name``.
    """
    from seacrane.campaign.operability import JointModel, _float_list, joint_scatter_text

    where = "operability.joint_model"
    if not isinstance(table, dict):
        raise SeacraneInputError(f"{where}: must be a table (hs_weibull, tz_mean, tz_std), "
                                 f"got {shown(table)}")
    for key in table:
        if key not in _JOINT_KEYS:
            raise _unknown(f"{where}: ", key, _JOINT_KEYS)
    for key in ("hs_weibull", "tz_mean", "tz_std"):
        if key not in table:
            raise SeacraneInputError(f"{where}.{key}: required, 3 numbers")
    w = _float_list(table["hs_weibull"], f"{where}.hs_weibull", 3)
    a = _float_list(table["tz_mean"], f"{where}.tz_mean", 3)
    b = _float_list(table["tz_std"], f"{where}.tz_std", 3)
    name = text_line(f"{where}.name", table.get("name", "joint model")) or "joint model"
    model = JointModel(alpha=w[0], beta=w[1], gamma=w[2], a0=a[0], a1=a[1], a2=a[2],
                       b0=b[0], b1=b[1], b2=b[2], name=name)
    edges = {}
    for key in ("hs_edges_m", "tz_edges_s"):
        if key in table:
            edges[key] = _float_list(table[key], f"{where}.{key}")
            e = np.asarray(edges[key])
            if len(e) > 200 or len(e) < 3 or np.any(np.diff(e) <= 0.0) \
                    or np.ptp(np.diff(e)) > 1e-9 * max(1.0, float(e[-1])):
                raise SeacraneInputError(f"{where}.{key}: must be 3 to 200 equally spaced, "
                                         f"increasing class edges (a scatter CSV's classes lie "
                                         f"midway between its centres), got {edges[key]}"[:300])
    for h in np.linspace(0.0, 30.0, 61):
        if not model.ln_tz_moments(h)[1] > 0.0:
            raise SeacraneInputError(f"{where}.tz_std: sigma(H_s) = b0 + b1 exp(b2 H_s) must be "
                                     f"> 0 for H_s in [0, 30] m (it is not at {h:g} m)")
    text = joint_scatter_text(model, edges.get("hs_edges_m"), edges.get("tz_edges_s"))
    return text, name


def _parse_headings(table: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``[operability.headings]``: ``values_deg`` (the headings every cell is run at, [deg],
    in [0, 360), distinct) and ``rose`` ("uniform" or one weight >= 0 per heading)."""
    if table is None:
        return (), ()
    where = "operability.headings"
    if not isinstance(table, dict):
        raise SeacraneInputError(f"{where}: must be a table (values_deg = [...], rose = ...), "
                                 f"got {shown(table)}")
    for key in table:
        if key not in _HEADINGS_KEYS:
            raise _unknown(f"{where}: ", key, _HEADINGS_KEYS)
    values = table.get("values_deg")
    if not isinstance(values, list) or not values or len(values) > 72:
        raise SeacraneInputError(f"{where}.values_deg: required, a list of 1 to 72 wave "
                                 f"headings [deg], got {shown(values)}")
    heads = []
    for i, v in enumerate(values):
        h = _number(f"{where}.values_deg[{i}]", v)
        if not 0.0 <= h < 360.0:
            raise SeacraneInputError(f"{where}.values_deg[{i}]: must be in [0, 360) deg, "
                                     f"got {h:g}")
        heads.append(h)
    if len(set(heads)) != len(heads):
        raise SeacraneInputError(f"{where}.values_deg: a heading is given twice in {heads}")
    rose = table.get("rose", "uniform")
    if rose == "uniform":
        weights = [1.0] * len(heads)
    else:
        if not isinstance(rose, list) or len(rose) != len(heads):
            raise SeacraneInputError(f"{where}.rose: must be 'uniform' or a list of "
                                     f"{len(heads)} weights >= 0 (one per heading), got "
                                     f"{shown(rose)}")
        weights = []
        for i, w in enumerate(rose):
            x = _number(f"{where}.rose[{i}]", w)
            if x < 0.0:
                raise SeacraneInputError(f"{where}.rose[{i}]: must be >= 0, got {x:g}")
            weights.append(x)
        if sum(weights) <= 0.0:
            raise SeacraneInputError(f"{where}.rose: the weights sum to 0; nothing to weight")
    total = sum(weights)
    return tuple(heads), tuple(w / total for w in weights)


# ---------------------------------------------------------------------------------------
# The campaign


@dataclass(frozen=True)
class Sample:
    """The inputs of one realisation.

    Attributes
    ----------
    sample_id : int
        Index of the realisation.
    seed : int
        The scenario seed of the realisation.
    values : dict
        Dotted path → value patched into the base scenario.
    extra : dict
        Row-only columns (operability: cell, class centres, sampled period).
    """

    sample_id: int
    seed: int
    values: dict[str, Any]
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Campaign:
    """A validated campaign (see the module docstring); build it with `load_campaign`.

    Attributes
    ----------
    id, title : str
        Name and description.
    seed : int
        Campaign seed.
    samples : int
        Number of realisations.
    controllers : tuple of str
        Controllers run on every realisation.
    criterion : Criterion
        Success criterion: the AND of `criteria`.
    parameters : tuple of Parameter
        Varied parameters (``seed`` included).
    report_metrics : tuple of str
        Metrics of the summary.
    chunk_size : int
        Samples per result chunk.
    bootstrap : int
        Bootstrap resamples of the summary.
    confidence : float
        Confidence level of the summary.
    base : str
        The ``base`` entry as written.
    base_text : str
        The base scenario TOML.
    base_folder : str or None
        Folder that the base scenario's relative files resolve against.
    text : str
        The campaign file's text.
    source : str
        The campaign file's name.
    folder : str or None
        The campaign file's folder (absolute).
    operability : OperabilityPlan or None
        The sea-state plan of an operability campaign.
    controller_timeout : float
        Wall-clock limit of one run of a user controller [s].
    criteria : tuple of Criterion
        The criteria as listed (``campaign.criteria``; one for ``campaign.criterion``);
        each is reported on its own by the operability report.
    """

    id: str
    title: str
    seed: int
    samples: int
    controllers: tuple[str, ...]
    criterion: Criterion
    parameters: tuple[Parameter, ...]
    report_metrics: tuple[str, ...]
    chunk_size: int
    bootstrap: int
    confidence: float
    base: str
    base_text: str
    base_folder: str | None
    text: str
    source: str
    folder: str | None
    operability: OperabilityPlan | None = None
    controller_timeout: float = DEFAULT_CONTROLLER_TIMEOUT_S
    criteria: tuple[Criterion, ...] = ()

    def __post_init__(self) -> None:
        if not self.criteria:
            object.__setattr__(self, "criteria", (self.criterion,))

    # -- identity -----------------------------------------------------------------------
    @property
    def sha256(self) -> str:
        """SHA-256 of the campaign file text."""
        return hashlib.sha256(self.text.encode("utf-8")).hexdigest()

    @property
    def base_sha256(self) -> str:
        """SHA-256 of the base scenario text."""
        return hashlib.sha256(self.base_text.encode("utf-8")).hexdigest()

    @cached_property
    def base_data(self) -> dict[str, Any]:
        """The base scenario as a TOML dict (do not modify; samples patch a deep copy)."""
        return tomllib.loads(self.base_text)

    @property
    def base_id(self) -> str:
        """The base scenario's id."""
        return str(self.base_data.get("id", ""))

    # -- layout -------------------------------------------------------------------------
    @property
    def n_runs(self) -> int:
        """samples × controllers."""
        return self.samples * len(self.controllers)

    @property
    def n_chunks(self) -> int:
        """Number of chunks of `chunk_size` samples."""
        return -(-self.samples // self.chunk_size)

    def chunk_samples(self, chunk_id: int) -> range:
        """Sample ids of chunk ``chunk_id``."""
        if not 0 <= chunk_id < self.n_chunks:
            raise SeacraneInputError(f"chunk: must be in [0, {self.n_chunks - 1}], got {chunk_id}")
        start = chunk_id * self.chunk_size
        return range(start, min(start + self.chunk_size, self.samples))

    def with_chunk_size(self, chunk_size: int) -> Campaign:
        """The same campaign stored in chunks of ``chunk_size`` samples (rows unchanged)."""
        return replace(self, chunk_size=_integer("--chunk-size", chunk_size, 1, 10**7))

    # -- sampling -----------------------------------------------------------------------
    def _rng(self, sample_id: int, key: int) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence(self.seed,
                                                            spawn_key=(sample_id, key)))

    def sample(self, sample_id: int) -> Sample:
        """The inputs of realisation ``sample_id`` (deterministic, see the module docstring)."""
        if not 0 <= sample_id < self.samples:
            raise SeacraneInputError(f"sample: must be in [0, {self.samples - 1}], got "
                                     f"{sample_id}")
        values: dict[str, Any] = {}
        for p in self.parameters:
            values[p.name] = p.dist.sample(self._rng(sample_id, p.stream_key))
        extra: dict[str, Any] = {}
        plan = self.operability
        if plan is not None:
            cell, k = plan.locate(sample_id)
            hs, t, tp = plan.sea_state(cell, self._rng(sample_id, zlib.crc32(b"ship.hs")),
                                       self._rng(sample_id, zlib.crc32(b"ship.tp")))
            values["ship.hs"], values["ship.tp"] = hs, tp
            if k is not None:
                values["ship.heading_deg"] = plan.headings_deg[k]
            extra = {"cell": cell.index, "cell_hs_m": cell.hs_centre,
                     "cell_period_s": cell.t_centre, "period_s": t}
        seed = values.pop("seed")
        return Sample(sample_id, int(seed), values, extra)

    def scenario_data(self, sample: Sample) -> dict[str, Any]:
        """The base TOML dict with the sample's values and seed patched in."""
        data = copy.deepcopy(self.base_data)
        for name, value in sample.values.items():
            _set_path(data, name, value)
        data["seed"] = sample.seed
        return data

    def scenario(self, sample: Sample | int) -> Scenario:
        """The validated scenario of a sample.

        Raises
        ------
        SeacraneInputError
            The drawn combination is not a valid scenario.
        """
        s = self.sample(sample) if isinstance(sample, int) else sample
        folder = None if self.base_folder is None else Path(self.base_folder)
        return parse_scenario(self.scenario_data(s), folder=folder)

    # -- cost -----------------------------------------------------------------------------
    def cpu_estimate_s(self) -> tuple[float, float]:
        """(estimated CPU time of the whole campaign [s], of one run on average [s]).

        Each controller's run of the first realisation costs its control periods x
        (1 + RK4 steps per period) x `COMPILED_STEP_S` (built-in controllers) or
        `PYTHON_STEP_S` (user controllers); the campaign is that times ``samples``.
        """
        per_sample = sum(self.run_cpu_s(c) for c in self.controllers)
        return per_sample * self.samples, per_sample / len(self.controllers)

    def run_cpu_s(self, controller: str) -> float:
        """Estimated CPU time of one run of ``controller`` on the first realisation [s]:
        its control periods x (1 + RK4 steps per period) x `COMPILED_STEP_S` (a built-in
        controller) or `PYTHON_STEP_S` (a user controller)."""
        try:
            sim = self.scenario(0).simulation
        except SeacraneInputError:
            sim = parse_scenario(self.base_data, folder=None if self.base_folder is None
                                 else Path(self.base_folder)).simulation  # fmt: skip
        periods = sim.duration / sim.control_period
        units = periods * (1.0 + round(sim.control_period / sim.integrator_step))
        from seacrane.control.user import is_user_spec

        return units * (PYTHON_STEP_S if is_user_spec(controller) else COMPILED_STEP_S)

    def check_budget(self, force: bool = False) -> str:
        """The line that states the CPU-time estimate; refuse (`SeacraneInputError`) a
        campaign estimated above `CPU_BUDGET_S` unless ``force``."""
        total, per_run = self.cpu_estimate_s()
        line = (f"estimated CPU time {_duration(total)} ({self.n_runs} runs of about "
                f"{per_run:.3g} s)")
        if total > CPU_BUDGET_S and not force:
            raise SeacraneInputError(
                f"campaign.samples: {self.samples} realisations x {len(self.controllers)} "
                f"controllers: {line}, above the budget of {_duration(CPU_BUDGET_S)}; make "
                f"samples smaller, or give --force to run it anyway")
        return line

    # -- results schema -----------------------------------------------------------------
    def columns(self) -> list[tuple[str, str]]:
        """(name, arrow type) of the result columns, in order."""
        cols = [("run_id", "int64"), ("sample_id", "int64"), ("controller", "string"),
                ("seed", "int64")]
        if self.operability is not None:
            cols += [("cell", "int64"), ("cell_hs_m", "float64"), ("cell_period_s", "float64"),
                     ("period_s", "float64"), ("ship.hs", "float64"), ("ship.tp", "float64")]
            if self.operability.headings_deg:
                cols += [("ship.heading_deg", "float64")]
        cols += [(p.name, p.dist.column_type) for p in self.parameters if p.name != "seed"]
        cols += [("status", "string"), ("message", "string"), ("success", "bool")]
        cols += [(m, "float64") for m in METRICS]
        return cols

    def arrow_schema(self) -> Any:
        """The `pyarrow.Schema` of the results."""
        import pyarrow as pa

        types = {"int64": pa.int64(), "float64": pa.float64(), "string": pa.string(),
                 "bool": pa.bool_()}
        return pa.schema([(n, types[t]) for n, t in self.columns()])

    def describe(self) -> dict[str, Any]:
        """JSON-ready description of the design (for provenance)."""
        d: dict[str, Any] = {
            "id": self.id, "title": self.title, "seed": self.seed, "samples": self.samples,
            "controllers": list(self.controllers), "criterion": self.criterion.text,
            "criteria": [c.text for c in self.criteria],
            "parameters": {p.name: p.dist.describe() for p in self.parameters},
            "report_metrics": list(self.report_metrics), "chunk_size": self.chunk_size,
            "controller_timeout_s": self.controller_timeout,
            "n_chunks": self.n_chunks, "runs": self.n_runs,
            "seeding": "parameter p of sample i: numpy SeedSequence(campaign seed, "
                       "spawn_key=(i, crc32(p))); run_id = sample_id * n_controllers + "
                       "controller index",
        }
        plan = self.operability
        if plan is not None:
            d["operability"] = {
                "scatter": plan.scatter_source, "occurrence": plan.occurrence,
                "runs_per_cell": plan.runs_per_cell, "hs_max": plan.hs_max,
                "min_occurrence": plan.min_occurrence, "coarsen": list(plan.coarsen),
                "within_cell": plan.within_cell,
                "workable_probability": plan.workable_probability,
                "cells": len(plan.cells), "period_kind": plan.diagram.period_kind,
                "spectrum": plan.spectrum, "gamma": plan.gamma,
            }
            if plan.headings_deg:
                d["operability"]["headings_deg"] = list(plan.headings_deg)
                d["operability"]["rose"] = list(plan.rose)
            if plan.forecast is not None:
                d["operability"]["forecast"] = plan.forecast.describe()
        return d


def _base_text(base: str, folder: Path | None) -> tuple[str, str | None, str]:
    """(text, folder of its relative files, display name) of a built-in id or a path."""
    builtin = resources.files("seacrane") / "builtin_scenarios" / f"{base}.toml"
    if not base.endswith(".toml") and builtin.is_file():
        return builtin.read_text(encoding="utf-8"), None, f"{base}.toml"
    path = Path(base)
    if not path.is_absolute() and folder is not None:
        path = folder / path
    if not path.exists():
        from seacrane.study.scenarios import builtin_ids

        raise SeacraneInputError(
            f"campaign.base: cannot read {base!r} (no such file); give a built-in "
            f"scenario id ({', '.join(builtin_ids())}) or a scenario TOML path relative to "
            f"the campaign file"
        )
    text = read_input_text(path, "campaign.base")
    return text, str(path.resolve().parent), path.name


def _duration(seconds: float) -> str:
    """``"42 s"``, ``"3.5 min"``, ``"2.1 h"``, ``"12 days"``."""
    if seconds < 90:
        return f"{seconds:.3g} s"
    if seconds < 5400:
        return f"{seconds / 60:.3g} min"
    if seconds < 3 * 86400:
        return f"{seconds / 3600:.3g} h"
    return f"{seconds / 86400:.3g} days"


def _default_chunk_size(samples: int) -> int:
    return max(1, min(50, -(-samples // 100)))


def parse_campaign(
    text: str,
    *,
    source: str = "campaign.toml",
    folder: str | Path | None = None,
    base_text: str | None = None,
    base_folder: str | None = None,
    scatter_text: str | None = None,
    chunk_size: int | None = None,
) -> Campaign:
    """Build a validated `Campaign` from the text of a campaign file.

    Parameters
    ----------
    text : str
        The campaign TOML.
    source : str
        File name for messages and provenance.
    folder : str or Path, optional
        Folder that ``base`` and ``operability.scatter`` paths resolve against.
    base_text, base_folder, scatter_text : optional
        Use these stored texts instead of reading the files (resuming a stored campaign).
    chunk_size : int, optional
        Override the file's ``chunk_size``.

    Raises
    ------
    SeacraneInputError
        Every problem, as one line starting with ``source``.
    """
    try:
        return _parse(text, source, None if folder is None else Path(folder), base_text,
                      base_folder, scatter_text, chunk_size)
    except SeacraneInputError as exc:
        raise SeacraneInputError(f"{source}: {exc}") from None


def _parse(text: str, source: str, folder: Path | None, base_text: str | None,
           base_folder: str | None, scatter_override: str | None,
           chunk_override: int | None) -> Campaign:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SeacraneInputError(f"malformed TOML: {exc}") from None
    except RecursionError:
        raise SeacraneInputError("malformed TOML: nested too deeply") from None
    for key in data:
        if key not in _SECTIONS:
            raise _unknown("", key, _SECTIONS)
    camp = data.get("campaign")
    if not isinstance(camp, dict):
        raise SeacraneInputError("campaign: required table [campaign] (id, base, controllers, "
                                 "criterion, ...)")
    for key in camp:
        if key not in _CAMPAIGN_KEYS:
            raise _unknown("campaign: ", key, _CAMPAIGN_KEYS)
    cid = camp.get("id")
    if not isinstance(cid, str) or len(cid) > _ID_MAX or not _ID_RE.fullmatch(cid):
        raise SeacraneInputError(f"campaign.id: required, 1 to {_ID_MAX} letters, digits, '-' "
                                 f"or '_' (starting with a letter or digit), got {shown(cid)}")
    title = text_line("campaign.title", camp.get("title", ""))
    if "base" not in camp or not isinstance(camp["base"], str):
        raise SeacraneInputError("campaign.base: required, a built-in scenario id or a scenario "
                                 "TOML path")
    base = camp["base"]
    if base_text is None:
        base_text, base_folder, base_name = _base_text(base, folder)
    else:
        base_name = Path(base).name
    try:
        base_data = tomllib.loads(base_text)
    except tomllib.TOMLDecodeError as exc:
        raise SeacraneInputError(f"campaign.base: {base_name}: malformed TOML: {exc}") from None
    except RecursionError:
        raise SeacraneInputError(f"campaign.base: {base_name}: malformed TOML: nested too "
                                 f"deeply") from None
    bfolder = None if base_folder is None else Path(base_folder)
    try:
        parse_scenario(base_data, folder=bfolder)
    except SeacraneInputError as exc:
        raise SeacraneInputError(f"campaign.base: {base_name}: {exc}") from None
    seed = _integer("campaign.seed", camp.get("seed", 0), 0)

    from seacrane.control.dispatch import CONTROLLERS
    from seacrane.control.user import is_user_spec, split_spec

    ctls = camp.get("controllers")
    if not isinstance(ctls, list) or not ctls:
        raise SeacraneInputError(f"campaign.controllers: required, a non-empty list of "
                                 f"{', '.join(CONTROLLERS)}")
    for i, c in enumerate(ctls):
        if not isinstance(c, str):
            raise SeacraneInputError(f"campaign.controllers[{i}]: must be a controller name "
                                     f"(a string: {', '.join(CONTROLLERS)} or 'file.py:name'), "
                                     f"got {shown(c)}")
        if is_user_spec(c):  # a user controller file, relative to the campaign file
            path, name = split_spec(c, "campaign.controllers")
            if not path.is_absolute() and folder is not None:
                path = Path(folder) / path
            if not path.is_file():
                raise SeacraneInputError(f"campaign.controllers: no such file {str(path)!r}")
            ctls[i] = f"{path.resolve()}:{name}"
        elif c not in CONTROLLERS:
            raise SeacraneInputError(f"campaign.controllers: unknown controller {c!r}; allowed: "
                                     f"{', '.join(CONTROLLERS)} or 'file.py:name'")
    if len(set(ctls)) != len(ctls):
        raise SeacraneInputError(f"campaign.controllers: a controller is named twice in {ctls!r}")
    criteria = _parse_criteria(camp)
    criterion = combine_criteria(criteria)
    report = camp.get("metrics")
    if report is None:
        report = list(dict.fromkeys([*criterion.metrics, *DEFAULT_REPORT_METRICS]))
    if not isinstance(report, list) or not report:
        raise SeacraneInputError(f"campaign.metrics: must be a non-empty list of metric names, "
                                 f"got {report!r}")
    for m in report:
        if not isinstance(m, str) or m not in METRICS:
            raise SeacraneInputError(f"campaign.metrics: unknown metric {shown(m)}; allowed: "
                                     f"{', '.join(METRICS)}")
    if len(set(report)) != len(report):
        twice = next(m for m in report if report.count(m) > 1)
        raise SeacraneInputError(f"campaign.metrics: {twice!r} is listed twice")
    n_boot = _integer("campaign.bootstrap", camp.get("bootstrap", 2000), 100, 10**6)
    timeout = _number("campaign.controller_timeout",
                      camp.get("controller_timeout", DEFAULT_CONTROLLER_TIMEOUT_S))
    if not 1.0 <= timeout <= MAX_CONTROLLER_TIMEOUT_S:
        raise SeacraneInputError(f"campaign.controller_timeout: must be in [1, "
                                 f"{MAX_CONTROLLER_TIMEOUT_S:g}] s, got {timeout:g}")
    conf = _number("campaign.confidence", camp.get("confidence", 0.95))
    if not 0.5 <= conf < 1.0:
        raise SeacraneInputError(f"campaign.confidence: must be in [0.5, 1), got {conf:g}")

    raw = data.get("parameters", {})
    if not isinstance(raw, dict):
        raise SeacraneInputError(f"parameters: must be a table, got {raw!r}")
    flat: dict[str, Any] = {}
    _flatten("", raw, flat)
    params = [Parameter(name, _parse_distribution(name, spec)) for name, spec in flat.items()]
    names = {p.name for p in params}
    if "seed" not in names:
        params.append(Parameter("seed", Distribution("seed")))
    seed_param = next(p for p in params if p.name == "seed")
    if seed_param.dist.column_type != "int64":
        raise SeacraneInputError("parameters.seed: must be integers (dist = 'seed', 'integer', "
                                 "or an integer value/choice)")

    plan = None
    if "operability" in data:
        plan = _parse_operability(data["operability"], folder, base_data, scatter_override)
        for reserved in ("ship.hs", "ship.tp") + (("ship.heading_deg",) if plan.headings_deg
                                                   else ()):
            if reserved in names:
                raise SeacraneInputError(
                    f"parameters.{reserved}: set by the scatter diagram's cells in an "
                    f"operability campaign; remove it"
                )
        if "samples" in camp:
            raise SeacraneInputError(
                "campaign.samples: not used with [operability] (samples = cells x "
                f"runs_per_cell = {len(plan.cells)} x {plan.runs_per_cell})"
            )
        samples = plan.samples
        if samples > MAX_SAMPLES:
            raise SeacraneInputError(
                f"operability.runs_per_cell: {len(plan.cells)} cells x {plan.n_headings} "
                f"headings x {plan.runs_per_cell} runs = {samples} realisations, more than the "
                f"{MAX_SAMPLES} allowed")
    else:
        if "samples" not in camp:
            raise SeacraneInputError("campaign.samples: required, the number of realisations")
        samples = _integer("campaign.samples", camp["samples"], 1, MAX_SAMPLES)
    params.sort(key=lambda p: p.name)

    # every parameter against the schema, at the ends of its range, the fixed ones applied
    band = [m for m in criterion.metrics if m in _BAND_METRICS]
    nominal = copy.deepcopy(base_data)
    for p in params:
        if p.dist.kind == "fixed":
            _set_path(nominal, p.name, p.dist.value)
    try:  # the fixed values first, each blamed for its own error
        parse_scenario(nominal, folder=bfolder)
    except SeacraneInputError as exc:
        fixed = [p for p in params if p.dist.kind == "fixed"]
        for p in fixed:
            alone = copy.deepcopy(base_data)
            _set_path(alone, p.name, p.dist.value)
            try:
                parse_scenario(alone, folder=bfolder)
            except SeacraneInputError as own:
                raise SeacraneInputError(f"parameters.{p.name} = {p.dist.value!r}: {own}"
                                         ) from None  # fmt: skip
        if fixed:
            raise SeacraneInputError(f"parameters (the fixed ones together: "
                                     f"{', '.join(p.name for p in fixed)}): {exc}") from None
    for p in params:
        for value in p.dist.probes():
            probe = copy.deepcopy(nominal)
            _set_path(probe, p.name, value)
            try:
                sc = parse_scenario(probe, folder=bfolder)
            except SeacraneInputError as exc:
                raise SeacraneInputError(f"parameters.{p.name} = {value!r}: {exc}") from None
            if band and sc.simulation.duration <= sc.band_start:
                raise SeacraneInputError(
                    f"parameters.{p.name} = {value!r}: the criterion reads {band[0]} over "
                    f"t >= band_start = {sc.band_start:g} s, but the run lasts "
                    f"{sc.simulation.duration:g} s (the metric would be NaN); make the "
                    f"duration longer than band_start"
                )
    if plan is not None:
        cells = plan.cells
        for hs, tp in ((min(c.hs_low for c in cells), min(c.t_low for c in cells)),
                       (max(c.hs_high for c in cells), max(c.t_high for c in cells))):
            probe = copy.deepcopy(nominal)
            probe["ship"]["hs"], probe["ship"]["tp"] = max(hs, 0.01), tp
            try:
                parse_scenario(probe, folder=bfolder)
            except SeacraneInputError as exc:
                raise SeacraneInputError(f"operability: sea state hs={hs:g} m, period={tp:g} s: "
                                         f"{exc}") from None
    cs = chunk_override if chunk_override is not None else camp.get("chunk_size")
    chunk_size = _default_chunk_size(samples) if cs is None else _integer(
        "campaign.chunk_size", cs, 1, 10**7)
    return Campaign(
        id=cid, title=title, seed=seed, samples=samples, controllers=tuple(ctls),
        criterion=criterion, parameters=tuple(params), report_metrics=tuple(report),
        chunk_size=chunk_size, bootstrap=n_boot, confidence=conf, base=base,
        controller_timeout=timeout,
        base_text=base_text, base_folder=base_folder, text=text, source=source,
        folder=None if folder is None else str(folder.resolve()), operability=plan,
        criteria=criteria,
    )


def load_campaign(path: str | Path, chunk_size: int | None = None) -> Campaign:
    """Load and validate a campaign file.

    Raises
    ------
    SeacraneInputError
        Unreadable file or any problem of its content (one line naming the field).
    """
    p = Path(path)
    text = read_input_text(p, "campaign")
    campaign = parse_campaign(text, source=p.name, folder=p.resolve().parent,
                              chunk_size=chunk_size)
    from seacrane.control.user import is_user_spec

    users = [c for c in campaign.controllers if is_user_spec(c)]
    if users:  # the file's own controllers load now: bad input, not rows of "invalid" runs
        base = parse_scenario(campaign.base_data, folder=None if campaign.base_folder is None
                              else Path(campaign.base_folder))  # fmt: skip
        checks = guarded_map(_build_user_controller, [(spec, base) for spec in users],
                             campaign.controller_timeout, what="controller's build")
        for spec, got in zip(users, checks, strict=True):
            problem = got.value if got.ok else f"campaign.controllers: {spec!r}: {got.reason}"
            if problem:
                raise SeacraneInputError(f"{p.name}: {problem}")
    return campaign


def _build_user_controller(item: tuple[str, Scenario]) -> str:
    """(In a guard process) build user controller ``spec`` for a scenario: the error
    message, or "" when it builds."""
    from seacrane.control.user import user_controller

    spec, scenario = item
    try:
        user_controller(spec, scenario, "campaign.controllers")
    except SeacraneInputError as exc:
        return str(exc)
    return ""


def _guarded_outcome(item: tuple[Scenario, str, str]) -> RunOutcome:
    """(In a guard process) one run of a user controller as a campaign outcome."""
    scenario, controller, engine = item
    return _outcomes([scenario], controller, engine)[0]


def guarded_runner(scenarios: Sequence[Scenario], controller: str, engine: str,
                   limit_s: float) -> list[RunOutcome]:
    """The runs of a user controller, one by one in a guard process
    (`seacrane.workers.guarded_map`): a run that overruns ``limit_s`` [s] or whose process
    exits without reporting is ``"failed"`` with the reason; the others go on."""
    got = guarded_map(_guarded_outcome, [(sc, controller, engine) for sc in scenarios],
                      limit_s)
    return [g.value if g.ok else RunOutcome("failed", _short(f"{controller}: {g.reason}"))
            for g in got]


# ---------------------------------------------------------------------------------------
# Running


@dataclass(frozen=True)
class RunOutcome:
    """What a runner reports for one run.

    Attributes
    ----------
    status : str
        One of ``"ok"``, ``"diverged"``, ``"invalid"``, ``"error"``, ``"failed"``.
    message : str
        Why a run did not complete (empty when it did).
    metrics : dict
        `seacrane.loop.metrics.METRICS` values (empty unless ``status == "ok"``).
    """

    status: str
    message: str = ""
    metrics: dict[str, float] = field(default_factory=dict)


Runner = Callable[[Sequence[Scenario], str], list[RunOutcome]]
"""Runs one controller on a batch of scenarios and returns one outcome per scenario."""


def _short(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= _MESSAGE_LIMIT else text[: _MESSAGE_LIMIT - 3] + "..."


def _outcomes(scenarios: Sequence[Scenario], controller: str, engine: str) -> list[RunOutcome]:
    """`seacrane.loop.simulate.run_batch` (metrics only) as campaign outcomes: a diverged or
    failed run gives ``"diverged"`` (no metrics). A scenario that cannot be packed for the
    loop is ``"invalid"`` (a `SeacraneInputError`) or ``"error"``, run by run, so one run
    never stops the campaign."""
    from seacrane.loop.simulate import run_batch

    try:
        with np.errstate(all="ignore"):
            summaries = run_batch(list(scenarios), controller, engine=engine)
    except Exception:  # noqa: BLE001 - find the culprit run by run
        summaries = None
    if summaries is not None:
        return [RunOutcome("ok", "", s.metrics) if s.ok  # type: ignore[union-attr]
                else RunOutcome("diverged", _short(s.message))  # type: ignore[union-attr]
                for s in summaries]  # fmt: skip
    out: list[RunOutcome] = []
    for sc in scenarios:
        try:
            with np.errstate(all="ignore"):
                s = run_batch([sc], controller, engine=engine)[0]
            out.append(RunOutcome("ok", "", s.metrics) if s.ok  # type: ignore[union-attr]
                       else RunOutcome("diverged", _short(s.message)))  # type: ignore[union-attr]
        except SeacraneInputError as exc:
            out.append(RunOutcome("invalid", _short(str(exc))))
        except (OverflowError, FloatingPointError, ZeroDivisionError) as exc:
            out.append(RunOutcome("diverged", _short(f"{type(exc).__name__}: {exc}")))
        except Exception as exc:  # noqa: BLE001 - one run must never stop a campaign
            out.append(RunOutcome("error", _short(f"{type(exc).__name__}: {exc}")))
    return out


def compiled_runner(scenarios: Sequence[Scenario], controller: str) -> list[RunOutcome]:
    """The compiled batch kernel (parallel over the chunk's runs)."""
    return _outcomes(scenarios, controller, "compiled")


def interpreted_runner(scenarios: Sequence[Scenario], controller: str) -> list[RunOutcome]:
    """The same loop run by CPython (slow; for debugging and pinning)."""
    return _outcomes(scenarios, controller, "interpreted")


RUNNERS: dict[str, Runner] = {"compiled": compiled_runner, "interpreted": interpreted_runner}
"""Named runners; `resolve_runner` also accepts ``"package.module:function"``."""


def resolve_runner(name: str | Runner) -> Runner:
    """A runner from its name in the registry (`RUNNERS`), or the callable itself (from
    Python). No other name is accepted: a campaign or results file never makes seacrane
    import code."""
    if callable(name):
        return name
    if isinstance(name, str) and name in RUNNERS:
        return RUNNERS[name]
    raise SeacraneInputError(f"runner: unknown runner {shown(name)}; allowed: "
                             f"{', '.join(RUNNERS)} (a custom runner is passed as a Python "
                             f"callable to run_campaign)")


def run_chunk(campaign: Campaign, chunk_id: int, runner: str | Runner = "compiled") -> Any:
    """Run every sample of chunk ``chunk_id`` with every controller; one row per run.

    Parameters
    ----------
    campaign : Campaign
        The campaign (small: texts and the parsed design).
    chunk_id : int
        Which chunk.
    runner : str or callable
        A `Runner` or its name (`resolve_runner`); called once per controller with the
        chunk's valid scenarios, so a batch engine can vectorise over them.

    Returns
    -------
    pyarrow.Table
        Rows sorted by run id, schema `Campaign.arrow_schema`. The rows depend only on the
        campaign and the sample ids, never on the chunking.
    """
    import pyarrow as pa

    from seacrane.control.user import is_user_spec

    run = resolve_runner(runner)
    engine = next((k for k, v in RUNNERS.items() if v is run), None)
    samples = [campaign.sample(i) for i in campaign.chunk_samples(chunk_id)]
    scenarios: list[Scenario | None] = []
    invalid: dict[int, str] = {}
    for k, s in enumerate(samples):
        try:
            scenarios.append(campaign.scenario(s))
        except SeacraneInputError as exc:
            scenarios.append(None)
            invalid[k] = _short(str(exc))
    valid = [k for k, sc in enumerate(scenarios) if sc is not None]
    outcomes: dict[tuple[int, int], RunOutcome] = {}
    for ci, ctl in enumerate(campaign.controllers):
        try:
            batch = [scenarios[k] for k in valid]
            if not valid:
                got = []
            elif engine is not None and is_user_spec(ctl):  # user code: under the watchdog
                got = guarded_runner(batch, ctl, engine,  # type: ignore[arg-type]
                                     campaign.controller_timeout)
            else:
                got = run(batch, ctl)  # type: ignore[arg-type]
            if len(got) != len(valid):
                raise RuntimeError(f"runner returned {len(got)} outcomes for {len(valid)} runs")
        except SeacraneInputError as exc:
            got = [RunOutcome("invalid", _short(str(exc)))] * len(valid)
        except Exception as exc:  # noqa: BLE001 - a failing batch marks its runs, never stops
            got = [RunOutcome("error", _short(f"{type(exc).__name__}: {exc}"))] * len(valid)
        for k, o in zip(valid, got, strict=True):
            outcomes[(k, ci)] = o
        for k, msg in invalid.items():
            outcomes[(k, ci)] = RunOutcome("invalid", msg)

    names = [n for n, _ in campaign.columns()]
    cols: dict[str, list[Any]] = {n: [] for n in names}
    n_ctl = len(campaign.controllers)
    param_cols = [p.name for p in campaign.parameters if p.name != "seed"]
    types = dict(campaign.columns())
    for k, s in enumerate(samples):
        for ci, ctl in enumerate(campaign.controllers):
            o = outcomes[(k, ci)]
            metrics = o.metrics if o.status == "ok" else {}
            cols["run_id"].append(s.sample_id * n_ctl + ci)
            cols["sample_id"].append(s.sample_id)
            cols["controller"].append(ctl)
            cols["seed"].append(s.seed)
            for key, value in s.extra.items():
                cols[key].append(value)
            if campaign.operability is not None:
                cols["ship.hs"].append(s.values["ship.hs"])
                cols["ship.tp"].append(s.values["ship.tp"])
                if campaign.operability.headings_deg:
                    cols["ship.heading_deg"].append(s.values["ship.heading_deg"])
            for name in param_cols:
                v = s.values[name]
                if types[name] == "string" and not isinstance(v, str):
                    v = json.dumps(v)
                cols[name].append(v)
            cols["status"].append(o.status)
            cols["message"].append(o.message)
            cols["success"].append(o.status == "ok" and campaign.criterion.evaluate(metrics))
            for m in METRICS:
                v = metrics.get(m, math.nan)
                cols[m].append(float(v) if v is not None else math.nan)
    return pa.table(cols, schema=campaign.arrow_schema())
