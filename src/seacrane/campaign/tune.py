"""``seacrane tune``: a controller's gains optimised over a campaign's realisations.

What is tuned
    A controller (a `seacrane.control.dispatch.CONTROLLERS` name, or a user factory
    ``file.py:name`` that declares ``TUNABLE``) and some of its gains, each a *tunable*:
    a dotted scenario path (``controller.k1``, ``controller.lqr.q_sway``,
    ``controller_3d.k2``) or a user factory's keyword, with bounds and a scale (``log``
    or ``lin``). `registry` lists the built-ins' tunables; default bounds are the
    scenario's own value ×/÷ 10 on a log scale (where that value is 0: the range of the
    registry entry, on a linear scale), clipped to the schema's plausibility bounds
    (`seacrane.study.scenarios.BOUNDS`); ``bounds`` overrides them.

Over what
    *Realisations* drawn with the campaign machinery (`seacrane.campaign.spec`): FILE is a
    campaign TOML (its base scenario, ``[parameters]`` spreads and ``criterion``; its
    ``samples`` is replaced) or a scenario (built-in id or TOML), which gets the default
    spreads of `default_campaign_text` (trolley mass ±10 %, payload mass ±20 %, rope
    length ±15 % (up to the crane height; not with a hoist), a fresh seed per realisation
    — the sea's phases and the sensor noise — with the controller's nominal model held at
    the scenario's) and the scenario's ``[criteria]`` as criterion. Realisations
    0 … R−1 are the *tuning set*, R … R+H−1 the *held-out set*: each sample's values and
    seed come from its own random stream (`seacrane.campaign.spec`), so the two sets are
    independent draws; the final result is reported on the held-out set only. Every
    candidate runs on the same tuning realisations (common random numbers).

The objective (minimised)
    ``success`` (default): lexicographic, made one number for the optimiser. First the
    Wilson lower bound W(k, n) of P(success) of the criterion over the n tuning runs (k
    successes; a diverged run is a failure); then the position (`position_key`): where
    the scenario transfers (a realisation's target differs from the trolley's start) the
    runs without a transfer (diverged, or NaN ``transfer_time_s``: the worst) and the mean
    transfer time of the others, else the diverged runs and the mean
    ``payload_rms_radius_m`` (the horizontal payload error after band_start), the mean in
    steps of `POSITION_TOLERANCE` (1 %, `position_step`); then the force's total
    variation::

        J = 1 − W(k) + 0.999 · (W(k) − W(k−1)) · t,
        t = (u · S + (p + P) + mean_r τ_r) / ((n + 1) · S) ∈ [0, 1],
        τ_r = TV_r / (TV_r + TV_ref)  (1 for a run that diverged),

    with u the runs without a position value, p ∈ [−P, P + 1] the mean's step (P + 1: no
    value), S = 2P + 2, W(−1) := W(0) − 1, TV_r = control_tv_N + gantry_control_tv_N [N]
    of run r and TV_ref the mean TV of the start on the tuning set. W is strictly
    increasing in k and t in (u, p, τ), so J orders candidates by k first, by position
    among equal k and by TV only among equal positions: no force saving ever buys a
    failure or a slower transfer (`Score.rank` holds the same keys exactly, and breaks
    the ties of J's rounding). ``cvar``: CVaR_α of the payload band (the mean of the
    worst ⌈(1−α)n⌉ values of ``payload_band_m``, in 3-D ``payload_band_radius_m``) [m];
    a diverged run counts as `CVAR_PENALTY` × the criterion's band.

The start
    The scenario's own gains (a user factory's keyword defaults) are always evaluated
    and always a candidate, for every method: inside the bounds the first member of DE's
    initial population and the centre of CMA-ES's first search distribution, outside
    them (``--bounds`` that exclude it) evaluated as they are, not clipped; the result
    is the start unless a candidate ranks strictly better. On the held-out set the tuned
    file is written only when the tuned gains are not worse than the start
    (`acceptance`): otherwise the start is kept and ``tune.md`` says by which rule.

The optimiser
    scipy's differential evolution (``method="de"``: seeded, a Latin-hypercube initial
    population of exactly ``population`` members whose first member is the scenario's
    own gains where they lie inside the bounds, ``updating="deferred"``, every
    generation evaluated as one compiled batch of population × R runs, ``generations``
    generations, no polishing, no early stop but an all-equal population), or CMA-ES
    (``method="cmaes"``, the ``cma`` package of the optional extra ``tune``, started at
    the scenario's gains (the bounds' centre when they lie outside) with σ0 = 0.3 of the
    range). Both work in the unit cube over the (log-)scaled bounds.

Checkpoint and resume
    After every generation the spec and every evaluated candidate (its coordinates, exact
    as JSON floats, and its objective) are written atomically to ``tune-checkpoint.json``.
    ``resume`` re-runs the seeded optimiser from the start and serves the recorded
    candidates from that record instead of simulating them, so a resumed tune equals an
    uninterrupted one bit for bit (tested). The baselines may change on a resume (they are
    only run on the held-out set): a finished tune resumed with ``--baselines`` compares
    itself with others without simulating a candidate again.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import inspect
import json
import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from seacrane.campaign.spec import Campaign, Criterion, parse_campaign
from seacrane.errors import SeacraneInputError
from seacrane.io import atomic_write_text
from seacrane.loop.config import Scenario
from seacrane.workers import DEFAULT_CONTROLLER_TIMEOUT_S, GuardWorker

__all__ = ["METHODS", "OBJECTIVES", "CVAR_PENALTY", "Tunable", "TuneSpec", "Problem",
           "registry", "default_tunables", "parse_bounds", "parse_gains", "load_problem",
           "apply_values", "current_value", "default_campaign_text", "objective_value",
           "tune", "TuneResult", "TuneStoppedError", "held_out_comparison", "CHECKPOINT",
           "ControllerGuard", "check_budget", "failure_text", "acceptance", "position_key",
           "position_step", "POSITION_TOLERANCE", "TRANSFER_METRIC", "RADIUS_METRIC"]

METHODS = ("de", "cmaes")
OBJECTIVES = ("success", "cvar")
CVAR_PENALTY = 100.0
"""A diverged run's payload band in the CVaR objective, in multiples of the criterion's
payload band (or the scenario's ``criteria.payload_band``)."""
CHECKPOINT = "tune-checkpoint.json"
_TIE = 0.999
TRANSFER_METRIC = "transfer_time_s"
RADIUS_METRIC = "payload_rms_radius_m"
POSITION_TOLERANCE = 0.01
"""Relative difference of the objective's second key (`position_key`) within which two
controllers count as equally good in position, so that the force's TV decides [-]: the
optimiser compares the key in steps of 1 % (`position_step`), the held-out acceptance
within 1 % of the start's value (`acceptance`)."""
_STEPS = 2100
"""Steps of `position_step` on either side of 1 (1.01^±2100: 1e-9 … 1e9, in m or s)."""


# ---------------------------------------------------------------------------------------
# Tunables


@dataclass(frozen=True)
class Tunable:
    """One gain the optimiser varies.

    Attributes
    ----------
    path : str
        Dotted scenario path (``controller.k1``) or a user factory's keyword (``kp``).
    low, high : float
        Bounds, in the gain's unit; low > 0 on a log scale.
    scale : str
        ``"log"`` (the optimiser moves log10 of the gain) or ``"lin"``.
    unit : str
        The gain's unit (for the reports).
    """

    path: str
    low: float
    high: float
    scale: str = "log"
    unit: str = ""

    def to_unit(self, value: float) -> float:
        """The gain as the optimiser's coordinate in [0, 1]."""
        a, b, v = ((math.log10(self.low), math.log10(self.high), math.log10(value))
                   if self.scale == "log" else (self.low, self.high, value))
        return (v - a) / (b - a)

    def from_unit(self, z: float) -> float:
        """The gain at the optimiser's coordinate ``z`` in [0, 1]."""
        z = min(max(float(z), 0.0), 1.0)
        if self.scale == "log":
            a, b = math.log10(self.low), math.log10(self.high)
            return float(10.0 ** (a + z * (b - a)))
        return float(self.low + z * (self.high - self.low))


_SMC = {"k1": "1/s", "k2": "m/(s rad)", "switching_gain": "m/s^2",
        "boundary_layer": "m/s", "saturation_width": "m/s"}
_LQR = {"q_position": "1/m^2", "q_sway": "1/rad^2", "q_velocity": "s^2/m^2",
        "q_sway_rate": "s^2/rad^2"}
_ZERO_RANGE = {"controller.lqr.q_sway_rate": (0.0, 10.0),
               "controller.lqr.q_sway": (0.0, 1000.0),
               "controller.lqr.q_velocity": (0.0, 100.0)}
"""Default linear ranges of gains whose scenario value is 0 (no ×/÷ 10 around it)."""


def registry(controller: str) -> list[tuple[str, str]]:
    """(path, unit) of the tunables of built-in ``controller``.

    SMC family: the sliding surface k1, k2, the switching gain K and the layer widths
    that the law uses (ε where the fuzzy gain acts, λ where sat(s, λ) is used); the 3-D
    FSMC adds its gantry channel's (``controller_3d.*``). LQR (and ``lqr-3d``, which
    takes the same weights): the four state weights; ``r_force`` stays, since the gain
    depends only on Q/r. PD: its four gains; ZVD: its trolley loop (the shaper follows
    the plant's mode).
    """
    smc = [f"controller.{k}" for k in ("k1", "k2", "switching_gain")]
    table: dict[str, list[str]] = {
        "fsmc": [*smc, "controller.boundary_layer", "controller.saturation_width"],
        "smc": [*smc, "controller.saturation_width"],
        "bl-smc": [*smc, "controller.saturation_width"],
        "smc-sign": smc,
        "fsmc-3d": [*smc, "controller.boundary_layer", "controller.saturation_width",
                    *(f"controller_3d.{k}" for k in _SMC)],
        "lqr": [f"controller.lqr.{k}" for k in _LQR],
        "lqr-3d": [f"controller.lqr.{k}" for k in _LQR],
        "pd": [f"controller.pd.{k}" for k in ("kp", "kd", "k_theta", "k_theta_dot")],
        "zvd": ["controller.zvd.kp", "controller.zvd.kd"],
    }
    if controller not in table:
        from seacrane.control.dispatch import CONTROLLERS

        if controller in CONTROLLERS:  # a new built-in without tunables is a bug here
            raise AssertionError(f"tune.registry: no tunables for {controller!r}")
        raise SeacraneInputError(f"--controller: unknown controller {controller!r}; allowed: "
                                 f"{', '.join(table)} or path/to/file.py:name with TUNABLE")
    units = {**{f"controller.{k}": u for k, u in _SMC.items()},
             **{f"controller_3d.{k}": u for k, u in _SMC.items()},
             **{f"controller.lqr.{k}": u for k, u in _LQR.items()},
             "controller.pd.kp": "1/s^2", "controller.pd.kd": "1/s",
             "controller.pd.k_theta": "m/(s^2 rad)", "controller.pd.k_theta_dot": "m/(s rad)",
             "controller.zvd.kp": "1/s^2", "controller.zvd.kd": "1/s"}
    return [(p, units[p]) for p in table[controller]]


_SECTIONS = {"controller.lqr.": "lqr", "controller.pd.": "pd", "controller.zvd.": "zvd",
             "controller_3d.": "controller_3d", "controller.": "controller"}


def _split(path: str) -> tuple[str, str]:
    for prefix, section in _SECTIONS.items():
        if path.startswith(prefix):
            return section, path[len(prefix):]
    raise SeacraneInputError(f"tune: {path!r} is not a controller gain path")


def current_value(scenario: Scenario, path: str) -> float:
    """The scenario's value of gain ``path`` (``controller_3d.*`` left unset: the trolley
    channel's)."""
    section, name = _split(path)
    if section == "controller_3d":
        own = None if scenario.controller_3d is None else getattr(scenario.controller_3d, name)
        return float(getattr(scenario.controller, name) if own is None else own)
    return float(getattr(getattr(scenario, section), name))


def apply_values(scenario: Scenario, values: dict[str, float]) -> Scenario:
    """``scenario`` with the gains ``values`` (path → value) set, by `dataclasses.replace`
    of the parsed sections (each section once; validated as on loading)."""
    from seacrane.control.smc3d import Smc3dParameters

    by_section: dict[str, dict[str, float]] = {}
    for path, v in values.items():
        section, name = _split(path)
        by_section.setdefault(section, {})[name] = float(v)
    changes: dict[str, Any] = {}
    for section, fields_ in by_section.items():
        old = getattr(scenario, section)
        if old is None:  # controller_3d
            old = Smc3dParameters()
        changes[section] = replace(old, **fields_)
    return replace(scenario, **changes)


def _clip_to_schema(path: str, lo: float, hi: float) -> tuple[float, float]:
    from seacrane.study.scenarios import BOUNDS

    if path in BOUNDS:
        blo, bhi, _ = BOUNDS[path]
        lo, hi = max(lo, blo), min(hi, bhi)
    return lo, hi


def default_tunables(controller: str, scenario: Scenario,
                     guard: ControllerGuard | None = None) -> list[Tunable]:
    """The tunables of ``controller`` with their default bounds for ``scenario`` (module
    docstring); a user factory's are its ``TUNABLE`` (read in the guard process
    ``guard``, or a new one: the user's file is not imported here)."""
    from seacrane.control.user import is_user_spec

    if is_user_spec(controller):
        with _guarded(controller, guard) as g:
            assert g is not None
            table = g.declaration(controller)[0]
        if not table:
            raise SeacraneInputError(
                f"--controller: {controller!r} declares no TUNABLE; give the factory an "
                f"attribute TUNABLE = {{'kp': (lower, upper, 'log'), ...}} and keyword "
                f"arguments of those names (docs/controllers.md)")
        return [Tunable(k, lo, hi, sc) for k, (lo, hi, sc) in table.items()]
    out = []
    for path, unit in registry(controller):
        v = current_value(scenario, path)
        if v > 0.0:
            lo, hi = _clip_to_schema(path, v / 10.0, v * 10.0)
            out.append(Tunable(path, lo, hi, "log", unit))
        elif v < 0.0:
            lo, hi = _clip_to_schema(path, v * 10.0, -v * 10.0)
            out.append(Tunable(path, lo, hi, "lin", unit))
        else:
            lo, hi = _ZERO_RANGE.get(path, (0.0, 1.0))
            out.append(Tunable(path, lo, hi, "lin", unit))
    return out


def parse_gains(text: str | None, tunables: list[Tunable]) -> list[Tunable]:
    """The subset ``--gains "controller.k1,controller.k2"`` of ``tunables`` (all when
    None)."""
    if text is None:
        return tunables
    names = [n.strip() for n in text.split(",") if n.strip()]
    known = {t.path: t for t in tunables}
    if not names:
        raise SeacraneInputError(f"--gains: give at least one of {', '.join(known)}")
    for n in names:
        if n not in known:
            from seacrane.validation import did_you_mean

            raise SeacraneInputError(f"--gains: {n!r} is not a tunable of this controller"
                                     f"{did_you_mean(n, list(known))}; allowed: "
                                     f"{', '.join(known)}")
    if len(set(names)) != len(names):
        raise SeacraneInputError(f"--gains: a gain is named twice in {text!r}")
    return [known[n] for n in names]


def parse_bounds(text: str | None, tunables: list[Tunable]) -> list[Tunable]:
    """``tunables`` with the bounds of ``--bounds "controller.k1=0.5:5,controller.k2=1:20:lin"``
    (``path=lower:upper[:log|lin]``; the scale defaults to the tunable's).

    Raises
    ------
    SeacraneInputError
        One line naming ``--bounds``: syntax, an unknown gain, lower >= upper, a
        non-positive log bound or a bound outside the schema's plausibility range.
    """
    if text is None:
        return tunables
    from seacrane.study.scenarios import BOUNDS

    known = {t.path: t for t in tunables}
    seen: set[str] = set()
    for item in (i.strip() for i in text.split(",")):
        if not item:
            continue
        name, sep, rng = item.partition("=")
        name = name.strip()
        parts = rng.split(":")
        if not sep or len(parts) not in (2, 3):
            raise SeacraneInputError(f"--bounds: cannot read {item!r}; write "
                                     f"path=lower:upper or path=lower:upper:log|lin, "
                                     f"e.g. controller.k1=0.5:5")
        if name not in known:
            from seacrane.validation import did_you_mean

            raise SeacraneInputError(f"--bounds: {name!r} is not a tuned gain"
                                     f"{did_you_mean(name, list(known))}; tuned: "
                                     f"{', '.join(known)}")
        if name in seen:
            raise SeacraneInputError(f"--bounds: {name!r} is given twice")
        seen.add(name)
        try:
            lo, hi = float(parts[0]), float(parts[1])
        except ValueError:
            raise SeacraneInputError(f"--bounds: {name}: {parts[0]!r}:{parts[1]!r} are not "
                                     f"numbers") from None
        scale = parts[2].strip() if len(parts) == 3 else known[name].scale
        if scale not in ("log", "lin"):
            raise SeacraneInputError(f"--bounds: {name}: scale must be 'log' or 'lin', got "
                                     f"{scale!r}")
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise SeacraneInputError(f"--bounds: {name}: need finite lower < upper, got "
                                     f"{lo:g}:{hi:g}")
        if scale == "log" and lo <= 0.0:
            raise SeacraneInputError(f"--bounds: {name}: a log scale needs lower > 0, got "
                                     f"{lo:g} (use :lin)")
        if name in BOUNDS:
            blo, bhi, unit = BOUNDS[name]
            if lo < blo or hi > bhi:
                raise SeacraneInputError(f"--bounds: {name}: must lie in [{blo:g}, {bhi:g}] "
                                         f"{unit} (the schema's bound), got {lo:g}:{hi:g}")
        known[name] = replace(known[name], low=lo, high=hi, scale=scale)
    return [known[t.path] for t in tunables]


# ---------------------------------------------------------------------------------------
# The problem: realisations, criterion, controller


@dataclass(frozen=True)
class TuneSpec:
    """Everything that fixes a tune (its checkpoint is valid only for an equal spec).

    Attributes
    ----------
    source : str
        FILE as given (campaign TOML, scenario TOML or built-in id).
    controller : str
        The controller tuned.
    gains : tuple of Tunable
        What is tuned, with bounds.
    method : str
        ``"de"`` or ``"cmaes"``.
    objective : str
        ``"success"`` or ``"cvar"``.
    alpha : float
        CVaR level [-].
    seed : int
        Optimiser seed (and the realisations' seed when FILE is a scenario).
    population, generations : int
        Candidates per generation; generations after the initial population.
    realisations, held_out : int
        R tuning and H held-out realisations.
    level : float
        Confidence level of the Wilson bound and the intervals [-].
    baselines : tuple of str
        Compared on the held-out set.
    source_sha256 : str
        SHA-256 of the campaign or scenario text (and of the base scenario's).
    """

    source: str
    controller: str
    gains: tuple[Tunable, ...]
    method: str = "de"
    objective: str = "success"
    alpha: float = 0.9
    seed: int = 0
    population: int = 20
    generations: int = 10
    realisations: int = 100
    held_out: int = 200
    level: float = 0.95
    baselines: tuple[str, ...] = ()
    source_sha256: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        d = dataclasses.asdict(self)
        d["gains"] = [dataclasses.asdict(g) for g in self.gains]
        d["baselines"] = list(self.baselines)
        return d


@dataclass
class Problem:
    """A loaded tune problem (`load_problem`).

    Attributes
    ----------
    campaign : Campaign
        The campaign that draws the realisations (R + H samples).
    criterion : Criterion
        Success criterion.
    tuning, held_out : list of Scenario
        Realisations 0 … R−1 and R … R+H−1.
    base_document : dict
        The base scenario's TOML document (the tuned file is written from it).
    base_id : str
        Its id.
    three_d : bool
        Whether the tuned controller drives the gantry (3-D metrics).
    band_metric : str
        The payload band of the CVaR objective.
    band_threshold : float
        Its threshold in the criterion (or the scenario's band) [m].
    source_kind : str
        ``"campaign"`` (FILE is one) or ``"scenario"`` (the default spreads).
    position_metric : str
        The objective's second key per run: ``transfer_time_s`` where a realisation
        transfers (its target differs from the trolley's start), else
        ``payload_rms_radius_m`` (`position_key`).
    """

    campaign: Campaign
    criterion: Criterion
    tuning: list[Scenario]
    held_out: list[Scenario]
    base_document: dict[str, Any]
    base_id: str
    three_d: bool
    band_metric: str
    band_threshold: float
    source_kind: str = "scenario"
    position_metric: str = "payload_rms_radius_m"


def _is_campaign_file(source: str) -> bool:
    p = Path(source)
    if p.suffix != ".toml" or not p.is_file():
        return False
    import tomllib

    from seacrane.io import read_input_text

    try:
        return "campaign" in tomllib.loads(read_input_text(p, "FILE"))
    except tomllib.TOMLDecodeError:
        return False


def _toml_number(x: float) -> str:
    return repr(float(x))


def default_campaign_text(source: str, controller: str, scenario: Scenario, samples: int,
                          seed: int, three_d: bool) -> str:
    """The campaign of a scenario given to ``tune`` (module docstring: default spreads).

    Parameters
    ----------
    source : str
        The scenario as given (built-in id or TOML path).
    controller : str
        Named in the campaign (a built-in name; user controllers run through `tune`).
    scenario : Scenario
        The parsed scenario (its crane and nominal model fix the spreads).
    samples : int
        R + H.
    seed : int
        The campaign seed.
    three_d : bool
        Judge the horizontal radius and both sways (3-D controllers).
    """
    c, nom = scenario.crane, scenario.nominal
    pb, sb = scenario.criteria.payload_band, scenario.criteria.sway_band
    crit = (f"payload_band_radius_m <= {pb!r} and sway_band_rad <= {sb!r} and "
            f"delta_band_rad <= {sb!r}" if three_d
            else f"payload_band_m <= {pb!r} and sway_band_rad <= {sb!r}")
    base = json.dumps(str(Path(source).resolve()) if source.endswith(".toml") else source)
    lines = [
        "[campaign]", f'id = "tune-{scenario.id}"', f"base = {base}", f"seed = {int(seed)}",
        f"samples = {int(samples)}", f'controllers = ["{controller}"]',
        f'criterion = "{crit}"', "", "[parameters]",
        f'"crane.trolley_mass" = {{ dist = "uniform", low = {_toml_number(0.9 * c.trolley_mass)}, '
        f"high = {_toml_number(1.1 * c.trolley_mass)} }}",
        f'"crane.payload_mass" = {{ dist = "uniform", low = {_toml_number(0.8 * c.payload_mass)}, '
        f"high = {_toml_number(1.2 * c.payload_mass)} }}",
    ]
    if scenario.hoist is None:
        hi = min(1.15 * scenario.rope_length, c.crane_height)
        lines.append(f'"crane.rope_length" = {{ dist = "uniform", low = '
                     f"{_toml_number(0.85 * scenario.rope_length)}, high = {_toml_number(hi)} }}")
    lines += [
        f'"controller.nominal.trolley_mass" = {_toml_number(nom.crane.trolley_mass)}',
        f'"controller.nominal.payload_mass" = {_toml_number(nom.crane.payload_mass)}',
        f'"controller.nominal.rope_length" = {_toml_number(nom.rope_length)}',
        f'"controller.nominal.crane_height" = {_toml_number(nom.crane.crane_height)}',
        f'"controller.nominal.gantry_mass" = {_toml_number(nom.crane.gantry_mass)}',
        'seed = { dist = "seed" }', "",
    ]
    return "\n".join(lines)


_THREE_D = {"fsmc-3d", "lqr-3d"}


def _criterion_band(criterion: Criterion, metric: str, fallback: float) -> float:
    for name, op, threshold in criterion.terms:
        if name == metric and op in ("<", "<="):
            return float(threshold)
    return float(fallback)


def load_problem(source: str, controller: str, realisations: int, held_out: int,
                 seed: int, before_draw: Callable[[Campaign, str], Any] | None = None
                 ) -> tuple[Problem, str]:  # fmt: skip
    """The realisations of a tune and the SHA-256 of its inputs' texts.

    ``before_draw`` is called with the campaign and its kind (``"campaign"``: FILE is
    one, ``"scenario"``: the default spreads) before the realisations are drawn (the
    command's CPU budget check, `check_budget`: refused before any work).

    Raises
    ------
    SeacraneInputError
        A bad FILE (one line naming the field), an operability campaign, or counts out of
        range.
    """
    from seacrane.campaign.spec import MAX_SAMPLES, load_campaign
    from seacrane.study.scenarios import load_scenario, scenario_source

    for name, n, lo in (("--realisations", realisations, 1), ("--held-out", held_out, 1)):
        if not lo <= n <= MAX_SAMPLES // 2:
            raise SeacraneInputError(f"{name}: must be an integer in [{lo}, "
                                     f"{MAX_SAMPLES // 2}], got {n}")
    samples = realisations + held_out
    if _is_campaign_file(source):
        camp = load_campaign(source)
        if camp.operability is not None:
            raise SeacraneInputError(f"{source}: an operability campaign's realisations are "
                                     f"its cells; tune on a campaign with samples")
        camp = replace(camp, samples=samples)
        kind = "campaign"
    else:
        sc = load_scenario(source)
        _, folder = scenario_source(source)
        text = default_campaign_text(source, "fsmc", sc, samples, seed,
                                     _three_d(controller, sc))
        camp = parse_campaign(text, source=f"{Path(source).name} (default spreads)",
                              folder=None if folder is None else folder)
        kind = "scenario"
    if before_draw is not None:
        before_draw(camp, kind)
    base_data = camp.base_data
    sha = hashlib.sha256((camp.text + "\0" + camp.base_text).encode()).hexdigest()
    tuning = [camp.scenario(i) for i in range(realisations)]
    held = [camp.scenario(i) for i in range(realisations, samples)]
    three_d = _three_d(controller, tuning[0])
    band_metric = "payload_band_radius_m" if three_d else "payload_band_m"
    threshold = _criterion_band(camp.criterion, band_metric, tuning[0].criteria.payload_band)
    transfers = any(sc.target_payload_y != sc.simulation.initial_trolley_y for sc in tuning)
    return Problem(campaign=camp, criterion=camp.criterion, tuning=tuning, held_out=held,
                   base_document=base_data, base_id=str(base_data.get("id", "scenario")),
                   three_d=three_d, band_metric=band_metric, band_threshold=threshold,
                   source_kind=kind,
                   position_metric=TRANSFER_METRIC if transfers else RADIUS_METRIC), sha


def _three_d(controller: str, scenario: Scenario) -> bool:
    """Whether ``controller`` is judged in 3-D: a 3-D built-in, or a user controller on a
    scenario with a ``[controller_3d]``."""
    from seacrane.control.user import is_user_spec

    return controller in _THREE_D or (is_user_spec(controller)
                                      and scenario.controller_3d is not None)


# ---------------------------------------------------------------------------------------
# Running candidates


def check_budget(campaign: Campaign, controller: str, *, realisations: int, held_out: int,
                 population: int, generations: int, baselines: Sequence[str] = (),
                 force: bool = False) -> str:
    """The line that states a tune's CPU-time estimate; refuse (`SeacraneInputError`) a
    tune estimated above the campaigns' budget (`seacrane.campaign.spec.CPU_BUDGET_S`)
    unless ``force``.

    The runs: the start and (generations + 1) x population candidates on the R tuning
    realisations, before and tuned and every baseline on the H held-out ones; each costs
    what a campaign's run of its controller on the first realisation is estimated at
    (`seacrane.campaign.spec.Campaign.run_cpu_s`; a ``tune.json`` baseline: as the tuned
    controller).
    """
    from seacrane.campaign.spec import CPU_BUDGET_S, _duration

    per_run = campaign.run_cpu_s(controller)
    tuning_runs = realisations * (1 + (generations + 1) * population)
    total = per_run * (tuning_runs + 2 * held_out)
    for b in baselines:
        total += held_out * (per_run if b.endswith(".json") else campaign.run_cpu_s(b))
    runs = tuning_runs + (2 + len(baselines)) * held_out
    line = f"estimated CPU time {_duration(total)} ({runs} runs of about {per_run:.3g} s)"
    if total > CPU_BUDGET_S and not force:
        raise SeacraneInputError(
            f"--population/--generations/--realisations: population {population} x "
            f"{generations + 1} generations x {realisations} realisations (and "
            f"{2 + len(baselines)} x {held_out} held-out runs): {line}, above the budget of "
            f"{_duration(CPU_BUDGET_S)}; make them smaller, or give --force to run it anyway")
    return line


class _FailureLog:
    """The failed runs of a tune's user controller (it raised, overran its limit or its
    process exited) since `begin`: how many, and the first (where and why, one line)."""

    def __init__(self) -> None:
        self.first = ""
        self.count = 0

    def begin(self) -> None:
        """Count from here (the optimisation, then the held-out comparison)."""
        self.first, self.count = "", 0

    def record(self, where: str, message: str) -> None:
        """Log a failed run: ``where`` it ran and its ``message``."""
        self.count += 1
        if not self.first:
            self.first = " ".join(f"{where}: {message}".split())[:500]


class ControllerGuard:
    """The guard process of a tune's user controller: one long-lived process
    (`seacrane.workers.GuardWorker`) for every run of the tune, so a user kernel compiles
    once; each run has the wall-clock limit ``limit_s`` [s]. A run over the limit, or whose
    process exits without reporting, is a failed run with its reason (the next run starts
    a fresh process). Built-in controllers do not use it (they run compiled in-process).

    Attributes
    ----------
    limit_s : float
        Wall-clock limit of one run (and of reading the factory's ``TUNABLE``) [s].
    failures : _FailureLog
        The first failed run and the count.
    """

    def __init__(self, limit_s: float = DEFAULT_CONTROLLER_TIMEOUT_S) -> None:
        self.limit_s = float(limit_s)
        self.worker = GuardWorker("run")
        self.failures = _FailureLog()
        self._declarations: dict[str, tuple[dict[str, Any], dict[str, float]]] = {}

    def __enter__(self) -> ControllerGuard:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """End the guard process."""
        self.worker.close()

    def declaration(self, spec: str) -> tuple[dict[str, tuple[float, float, str]],
                                              dict[str, float]]:  # fmt: skip
        """(``TUNABLE``, the factory's numeric keyword defaults) of user factory ``spec``,
        read in the guard process (`SeacraneInputError` naming ``--controller``)."""
        if spec not in self._declarations:
            got = self.worker.call(_guard_declaration, spec, self.limit_s,
                                   what="controller's import")
            if not got.ok:
                raise SeacraneInputError(f"--controller: {spec!r}: {got.reason}")
            if isinstance(got.value, str):
                raise SeacraneInputError(got.value)
            self._declarations[spec] = got.value
        table, defaults = self._declarations[spec]
        return table, defaults

    def run(self, spec: str, scenario: Scenario, values: dict[str, float],
            engine: str) -> Any:
        """The `RunSummary` of one run of ``spec`` with gains ``values`` (a failed one
        with the reason when it overran the limit or its process exited)."""
        from seacrane.loop.metrics import METRICS
        from seacrane.loop.simulate import RunSummary

        got = self.worker.call(_guard_run, (spec, scenario, values, engine), self.limit_s)
        if not got.ok:
            return RunSummary("failed", f"controller {spec!r} failed: {got.reason}",
                              dict.fromkeys(METRICS, math.nan))
        if isinstance(got.value, str):  # the factory refused the gains: bad input
            raise SeacraneInputError(got.value)
        return got.value


def _guard_declaration(spec: str) -> tuple[dict[str, Any], dict[str, float]] | str:
    """(In the guard process) `ControllerGuard.declaration`, or the input error's text."""
    from seacrane.control.user import _user_object, user_tunables

    try:
        table = user_tunables(spec)
        obj = _user_object(spec, "--controller")
    except SeacraneInputError as exc:
        return str(exc)
    defaults: dict[str, float] = {}
    try:
        params = inspect.signature(obj).parameters
    except (TypeError, ValueError):
        return table, defaults
    for name in table:
        p = params.get(name)
        d = None if p is None else p.default
        if isinstance(d, int | float) and not isinstance(d, bool) and math.isfinite(d):
            defaults[name] = float(d)
    return table, defaults


def _guard_run(item: tuple[str, Scenario, dict[str, float], str]) -> Any:
    """(In the guard process) one run of a user factory with the candidate's gains: its
    `RunSummary`, or the text of the input error that stopped its build."""
    from seacrane.control.user import user_controller
    from seacrane.loop.simulate import run_batch

    spec, scenario, values, engine = item
    try:
        ctl = user_controller(spec, scenario, "--controller", gains=values)
    except SeacraneInputError as exc:
        return str(exc)
    with np.errstate(all="ignore"):
        return run_batch([scenario], [ctl], engine=engine)[0]


@contextlib.contextmanager
def _guarded(controller: str, guard: ControllerGuard | None
             ) -> Iterator[ControllerGuard | None]:  # fmt: skip
    """``guard``; for a user controller without one, a new guard for the block."""
    from seacrane.control.user import is_user_spec

    if guard is not None or not is_user_spec(controller):
        yield guard
        return
    with ControllerGuard() as fresh:
        yield fresh


class _Builder:
    """Controllers for (candidate, realisation) pairs, each distinct one built once.

    A built-in's factory reads only the scenario's ``controller``, ``lqr``, ``pd``,
    ``zvd``, ``controller_3d``, ``nominal``, ``target_payload_y`` and ``estimator``
    (`seacrane.control.dispatch.CONTROLLERS`), so those are the cache key; a user
    factory is built and run per run in the guard process ``guard`` (`ControllerGuard`)
    with the candidate's keyword gains.
    """

    def __init__(self, controller: str, guard: ControllerGuard | None = None) -> None:
        from seacrane.control.user import is_user_spec

        self.controller = controller
        self.user = is_user_spec(controller)
        self.guard = guard
        self.cache: dict[Any, Any] = {}
        if self.user and guard is None:
            raise ValueError("_Builder: a user controller runs in a ControllerGuard")

    def scenario_and_controller(self, sc: Scenario, values: dict[str, float]
                                ) -> tuple[Scenario, Any]:  # fmt: skip
        from seacrane.control.dispatch import make_controller

        sc2 = apply_values(sc, values) if values else sc
        key = (sc2.controller, sc2.lqr, sc2.pd, sc2.zvd, sc2.controller_3d, sc2.nominal,
               sc2.target_payload_y, sc2.estimator)
        ctl = self.cache.get(key)
        if ctl is None:
            if len(self.cache) > 4096:
                self.cache.clear()
            ctl = self.cache[key] = make_controller(self.controller, sc2)
        return sc2, ctl


def run_candidates(builder: _Builder, scenarios: Sequence[Scenario],
                   candidates: Sequence[dict[str, float]],
                   engine: str = "compiled", where: str = "") -> list[list[Any]]:
    """Every candidate on every scenario, all in one compiled batch (the runs of a
    generation are independent): ``out[c][r]`` is the `RunSummary` of candidate c on
    scenario r. ``engine="interpreted"`` gives the same bits slower (tests of user
    kernels, which would otherwise compile for a minute). A user controller's runs go one
    by one through its guard process, in the same order; its failed runs are logged
    (``where`` names the batch: "generation 2")."""
    from seacrane.loop.simulate import run_batch

    m = len(candidates)
    if builder.user:
        guard = builder.guard
        assert guard is not None
        flat = []
        for r, sc in enumerate(scenarios):
            for c, values in enumerate(candidates):
                s = guard.run(builder.controller, sc, values, engine)
                if s.status == "failed":
                    guard.failures.record(f"{where or 'run'}, candidate {c}, realisation {r} "
                                          f"(seed {sc.seed})", s.message)
                flat.append(s)
        return [flat[c::m] for c in range(m)]
    runs, ctls = [], []
    for sc in scenarios:  # realisation-major: a realisation's runs share its sensor draws
        for values in candidates:
            s2, ctl = builder.scenario_and_controller(sc, values)
            runs.append(s2)
            ctls.append(ctl)
    with np.errstate(all="ignore"):
        out = run_batch(runs, ctls, engine=engine) if runs else []
    return [list(out[c::m]) for c in range(m)]


def _tv(m: dict[str, float]) -> float:
    tv = m.get("control_tv_N", math.nan)
    g = m.get("gantry_control_tv_N", 0.0)
    return float(tv + (g if math.isfinite(g) else 0.0))


@dataclass(frozen=True)
class Score:
    """A candidate's score on a set of runs.

    Attributes
    ----------
    objective : float
        J (module docstring).
    successes, runs, diverged : int
        k, n and the runs that did not complete.
    wilson_low : float
        W(k, n) [-].
    mean_tv : float
        Mean force total variation of the completed runs [N].
    cvar : float
        CVaR_α of the payload band [m].
    unsettled : int
        Runs without a value of the second key (`position_key`): diverged, or (transfer
        time) the payload never settled.
    position : float
        The second key's mean over the other runs [s or m] (NaN: none).
    """

    objective: float
    successes: int
    runs: int
    diverged: int
    wilson_low: float
    mean_tv: float
    cvar: float
    unsettled: int = 0
    position: float = math.nan

    def rank(self, objective: str) -> tuple[float, ...]:
        """The lexicographic keys of ``objective`` (smaller is better): ``success``: more
        successes, then fewer unsettled runs, then the position in steps of
        `POSITION_TOLERANCE`, then J (the force's TV within those); ``cvar``: J."""
        if objective == "success":
            return (-self.successes, self.unsettled, position_step(self.position),
                    self.objective)
        return (self.objective,)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (NaN → None)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in dataclasses.asdict(self).items()}


def position_step(position: float) -> int:
    """The objective's second key in steps of `POSITION_TOLERANCE`: ⌊ln x / ln 1.01⌋ of
    the position x [s or m], clipped to ±`_STEPS`; NaN (no value) the worst step."""
    if not math.isfinite(position):
        return _STEPS + 1
    if position <= 0.0:
        return -_STEPS
    step = math.floor(math.log(position) / math.log1p(POSITION_TOLERANCE))
    return int(min(max(step, -_STEPS), _STEPS))


def position_key(summaries: Sequence[Any], problem: Problem) -> tuple[int, float]:
    """The objective's second key of a candidate's runs: (unsettled, position).

    Where the scenario transfers (``problem.position_metric`` is ``transfer_time_s``):
    the runs whose payload never settled (NaN transfer time) or that diverged, and the
    mean transfer time of the others [s]; when none settled, the mean of
    ``payload_rms_radius_m`` (the horizontal payload error after band_start) of the
    completed runs [m] (comparable only with another candidate of which none settled,
    which the count orders first). Otherwise: the diverged runs and the mean of
    ``payload_rms_radius_m`` of the others [m]. NaN: no value.
    """
    def values(metric: str) -> list[float]:
        out = [float(s.metrics.get(metric, math.nan)) for s in summaries if s.ok]
        return [v for v in out if math.isfinite(v)]

    got = values(problem.position_metric)
    unsettled = len(summaries) - len(got)
    if not got and problem.position_metric != RADIUS_METRIC:
        got = values(RADIUS_METRIC)
    return unsettled, (float(np.mean(got)) if got else math.nan)


def objective_value(summaries: Sequence[Any], problem: Problem, objective: str,
                    tv_ref: float, alpha: float = 0.9, level: float = 0.95) -> Score:
    """The score of one candidate's runs (module docstring)."""
    from seacrane.campaign.stats import wilson_interval

    n = len(summaries)
    ok = [s.ok for s in summaries]
    succ = [o and problem.criterion.evaluate(s.metrics) for o, s in zip(ok, summaries,
                                                                          strict=True)]
    k = int(sum(succ))
    w = wilson_interval(k, n, level)[0]
    w_prev = wilson_interval(k - 1, n, level)[0] if k > 0 else w - 1.0
    tvs = np.array([_tv(s.metrics) if o else math.nan for o, s in zip(ok, summaries,
                                                                       strict=True)])
    ref = tv_ref if (math.isfinite(tv_ref) and tv_ref > 0.0) else 1.0
    tau = np.where(np.isfinite(tvs), tvs / (np.abs(tvs) + ref), 1.0)
    unsettled, position = position_key(summaries, problem)
    # t orders by (unsettled, position step, TV): the TV share lies within one step
    steps = 2 * _STEPS + 2
    level_index = unsettled * steps + position_step(position) + _STEPS
    t = (level_index + (float(np.mean(tau)) if n else 1.0)) / ((n + 1) * steps)
    penalty = CVAR_PENALTY * problem.band_threshold
    bands = np.array([s.metrics.get(problem.band_metric, math.nan) if o else math.nan
                      for o, s in zip(ok, summaries, strict=True)], dtype=float)
    bands = np.where(np.isfinite(bands), bands, penalty)
    worst = max(1, math.ceil((1.0 - alpha) * n - 1e-9))
    cvar = float(np.mean(np.sort(bands)[-worst:])) if n else math.nan
    j = (1.0 - w + _TIE * (w - w_prev) * t) if objective == "success" else cvar
    finite_tv = tvs[np.isfinite(tvs)]
    return Score(objective=float(j), successes=k, runs=n, diverged=n - int(sum(ok)),
                 wilson_low=float(w),
                 mean_tv=float(np.mean(finite_tv)) if finite_tv.size else math.nan,
                 cvar=cvar, unsettled=unsettled, position=position)


# ---------------------------------------------------------------------------------------
# The optimisation


@dataclass
class Evaluation:
    """One evaluated candidate (a checkpoint record)."""

    z: tuple[float, ...]
    generation: int
    score: Score

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {"z": list(self.z), "generation": self.generation, **self.score.to_dict()}

    @classmethod
    def from_dict(cls, d: Any, where: str = "evaluation", dims: int | None = None
                  ) -> Evaluation:  # fmt: skip
        """Inverse of `to_dict`, checked: `SeacraneInputError` naming the field (``where``
        and its key) of a record of the wrong shape or type; ``dims``: the length of
        ``z``."""
        if not isinstance(d, dict):
            raise SeacraneInputError(f"{where}: must be an object (a JSON table), got "
                                     f"{_kind(d)}")
        z = d.get("z")
        if (not isinstance(z, list) or (dims is not None and len(z) != dims)
                or not all(_is_number(x) for x in z)):
            n = "" if dims is None else f"{dims} "
            raise SeacraneInputError(f"{where}.z: must be a list of {n}finite numbers (the "
                                     f"candidate's coordinates), got {_kind(z)}")
        vals: dict[str, Any] = {}
        for k in ("generation", "successes", "runs", "diverged", "unsettled"):
            v = d.get(k)
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                raise SeacraneInputError(f"{where}.{k}: must be an integer >= 0, got "
                                         f"{_kind(v)}")
            vals[k] = v
        for k in ("successes", "diverged", "unsettled"):
            if vals[k] > vals["runs"]:
                raise SeacraneInputError(f"{where}.{k}: must be at most runs ({vals['runs']}), "
                                         f"got {vals[k]}")
        for k in ("objective", "wilson_low", "mean_tv", "cvar", "position"):
            v = d.get(k)
            if v is None and k != "objective":
                vals[k] = math.nan
            elif _is_number(v):
                vals[k] = float(v)
            else:
                raise SeacraneInputError(f"{where}.{k}: must be a finite number"
                                         f"{'' if k == 'objective' else ' or null'}, got "
                                         f"{_kind(v)}")
        generation = vals.pop("generation")
        return cls(tuple(float(x) for x in z), generation, Score(**vals))


def _is_number(v: Any) -> bool:
    return not isinstance(v, bool) and isinstance(v, int | float) and math.isfinite(v)


def _kind(v: Any) -> str:
    """A short description of a JSON value (for messages)."""
    if v is None:
        return "null"
    if isinstance(v, bool | int | float):
        return repr(v)
    if isinstance(v, str):
        return f"text {v[:40]!r}"
    if isinstance(v, list):
        return f"a list of {len(v)}"
    if isinstance(v, dict):
        return "an object"
    return type(v).__name__


@dataclass
class TuneResult:
    """What `tune` found.

    Attributes
    ----------
    spec : TuneSpec
        The spec.
    before, tuned : dict
        path → value of the scenario's own gains and of the best candidate.
    before_score, tuned_score : Score
        Their scores on the tuning set.
    evaluations : list of Evaluation
        Every candidate evaluated, in order.
    best_per_generation : list of float
        Best objective so far after each generation (generation 0: the initial population).
    simulated : int
        Candidates simulated in this process (the others came from the checkpoint).
    wall_s : float
        Wall time of the optimisation [s].
    failed_runs : int
        Runs of a user controller that failed in this process (it raised, overran
        ``--controller-timeout`` or its process exited).
    first_failure : str
        The first of them: where and why (one line), "" when none failed.
    has_start : bool
        Whether the controller has start gains (the scenario's, or a user factory's
        keyword defaults); without, ``before`` is the bounds' centre, not a candidate.
    start_inside : bool
        Whether the start lies inside the bounds (then it is also a coordinate the
        optimiser may meet; outside it competes as it is).
    start_wins : bool
        Whether no candidate ranked better than the start on the tuning set (then
        ``tuned`` is ``before``, and the tuned file is not written).
    """

    spec: TuneSpec
    before: dict[str, float]
    tuned: dict[str, float]
    before_score: Score
    tuned_score: Score
    evaluations: list[Evaluation]
    best_per_generation: list[float]
    simulated: int
    wall_s: float
    problem: Problem | None = field(default=None, repr=False)
    failed_runs: int = 0
    first_failure: str = ""
    has_start: bool = True
    start_inside: bool = True
    start_wins: bool = False


def _lhs(n: int, d: int, rng: np.random.Generator) -> np.ndarray:
    """A Latin hypercube of ``n`` points in [0, 1]^d."""
    out = np.empty((n, d))
    for j in range(d):
        out[:, j] = (rng.permutation(n) + rng.random(n)) / n
    return out


def _before_values(spec: TuneSpec, scenario: Scenario,
                   guard: ControllerGuard | None) -> dict[str, float] | None:
    """The scenario's own gains (a user factory's keyword defaults, read in its guard
    process), None where one is missing."""
    from seacrane.control.user import is_user_spec

    if not is_user_spec(spec.controller):
        return {g.path: current_value(scenario, g.path) for g in spec.gains}
    assert guard is not None
    defaults = guard.declaration(spec.controller)[1]
    if any(g.path not in defaults for g in spec.gains):
        return None
    return {g.path: defaults[g.path] for g in spec.gains}


class TuneStoppedError(Exception):
    """Raised by the test hook after a given number of generations."""


def _checkpoint_doc(spec: TuneSpec, evals: list[Evaluation], tv_ref: float,
                    finished: bool) -> dict[str, Any]:
    return {"format": "seacrane-tune-checkpoint", "spec": spec.to_dict(),
            "tv_ref": tv_ref, "finished": finished,
            "evaluations": [e.to_dict() for e in evals]}


@dataclass
class _Recorded:
    """What a checkpoint holds: its candidates (coordinates → score, and the index of each
    record), its TV reference and its path (for the messages)."""

    scores: dict[tuple[float, ...], Score]
    index: dict[tuple[float, ...], int]
    tv_ref: float | None
    path: Path


def read_checkpoint(path: Path, spec: TuneSpec) -> _Recorded:
    """The recorded candidates of checkpoint ``path``; refuse (`SeacraneInputError` naming
    ``--resume``, the file and the field) one of another spec, or one whose fields are of
    the wrong type or shape."""
    from seacrane.io import MAX_INPUT_BYTES, read_input_text

    # a record is at most a few hundred bytes: the limit follows the spec's size
    limit = max(MAX_INPUT_BYTES, (spec.population * (spec.generations + 1) + 1)
                * (400 + 30 * len(spec.gains)))  # fmt: skip
    name = str(path)
    text = read_input_text(path, "--resume", limit)
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise SeacraneInputError(f"--resume: cannot read {name!r}: {exc}") from None
    except RecursionError:
        raise SeacraneInputError(f"--resume: {name!r}: nested too deeply") from None
    if not isinstance(doc, dict) or doc.get("format") != "seacrane-tune-checkpoint":
        raise SeacraneInputError(f"--resume: {name!r} is not a tune checkpoint")
    where = f"--resume: {name}"
    got_spec = doc.get("spec")
    if not isinstance(got_spec, dict):
        raise SeacraneInputError(f"{where}: spec: must be an object, got {_kind(got_spec)}")
    # the baselines are only compared on the held-out set: a resume may change them
    want = {k: v for k, v in json.loads(json.dumps(spec.to_dict())).items()
            if k != "baselines"}
    got = {k: v for k, v in got_spec.items() if k != "baselines"}
    if got != want:
        diff = sorted(k for k in set(want) | set(got) if want.get(k) != got.get(k))
        raise SeacraneInputError(
            f"--resume: the checkpoint in {str(path.parent)!r} is of another tune (it "
            f"differs in {', '.join(diff)}); give the same FILE and options, or another --out")
    tv_ref = doc.get("tv_ref")
    if tv_ref is not None and not (_is_number(tv_ref) and tv_ref > 0.0):
        raise SeacraneInputError(f"{where}: tv_ref: must be a number > 0 or null, got "
                                 f"{_kind(tv_ref)}")
    records = doc.get("evaluations")
    if not isinstance(records, list):
        raise SeacraneInputError(f"{where}: evaluations: must be a list, got "
                                 f"{_kind(records)}")
    if records and isinstance(records[0], dict) and "unsettled" not in records[0]:
        raise SeacraneInputError(
            f"{where}: evaluations[0].unsettled: missing: the checkpoint was written by an "
            f"earlier seacrane whose objective had no position key; run the tune again into "
            f"another --out")
    scores: dict[tuple[float, ...], Score] = {}
    index: dict[tuple[float, ...], int] = {}
    for i, record in enumerate(records):
        e = Evaluation.from_dict(record, f"{where}: evaluations[{i}]", len(spec.gains))
        if e.score.runs != spec.realisations:
            raise SeacraneInputError(f"{where}: evaluations[{i}].runs: must be "
                                     f"{spec.realisations} (--realisations), got "
                                     f"{e.score.runs}")
        if e.z in scores and scores[e.z] != e.score:
            raise SeacraneInputError(f"{where}: evaluations[{i}]: the candidate of "
                                     f"evaluations[{index[e.z]}] with another score")
        scores.setdefault(e.z, e.score)
        index.setdefault(e.z, i)
    return _Recorded(scores, index, None if tv_ref is None else float(tv_ref), path)


_SCORE_TOLERANCE = 1e-9
"""Relative difference of a recorded and a re-simulated score's numbers that is taken as
equal (the same build gives the same bits; another machine's libraries may not)."""


def _differs(recorded: Score, simulated: Score) -> str | None:
    """The first field in which a recorded score differs from a re-simulated one."""
    for f in dataclasses.fields(Score):
        a, b = getattr(recorded, f.name), getattr(simulated, f.name)
        if isinstance(a, int) and isinstance(b, int):
            if a != b:
                return f.name
        elif math.isnan(a) or math.isnan(b):
            if not (math.isnan(a) and math.isnan(b)):
                return f.name
        elif not math.isclose(a, b, rel_tol=_SCORE_TOLERANCE, abs_tol=1e-300):
            return f.name
    return None


def _forged(recorded: _Recorded, what: str, field_: str, got: Any, want: Any) -> None:
    raise SeacraneInputError(
        f"--resume: {str(recorded.path)}: {field_}: the recorded {what} is {got!r} but its "
        f"re-simulation on the tuning set gives {want!r}: the checkpoint was edited or "
        f"damaged, and is not used; run the tune again into another --out")


def tune(spec: TuneSpec, problem: Problem, *, checkpoint: Path | None = None,
         resume_from: Path | None = None, bar: Any = None,
         stop_after_generations: int | None = None, engine: str = "compiled",
         guard: ControllerGuard | None = None) -> TuneResult:
    """Optimise ``spec.gains`` of ``spec.controller`` on ``problem.tuning``.

    A resumed tune re-simulates the start and the best candidate when their scores come
    from the checkpoint, before it returns: a recorded score (or TV reference) that
    differs from its re-simulation is refused (`SeacraneInputError` naming ``--resume``,
    the checkpoint and the field), so an edited checkpoint cannot make the result.

    Parameters
    ----------
    spec : TuneSpec
        What and how.
    problem : Problem
        Realisations and criterion (`load_problem`).
    checkpoint : Path, optional
        Written atomically after every generation.
    resume_from : Path, optional
        A checkpoint of the same spec whose candidates are served instead of simulated.
    bar : seacrane.progress.ProgressBar, optional
        Advanced by the runs of every generation.
    stop_after_generations : int, optional
        (Tests) stop with `TuneStoppedError` after this many generations were checkpointed.
    engine : str
        ``"compiled"`` or ``"interpreted"`` (`run_candidates`).
    guard : ControllerGuard, optional
        The guard process of a user controller (default: a new one for this call).
    """
    with _guarded(spec.controller, guard) as g:
        return _tune(spec, problem, checkpoint, resume_from, bar, stop_after_generations,
                     engine, g)


def _tune(spec: TuneSpec, problem: Problem, checkpoint: Path | None,
          resume_from: Path | None, bar: Any, stop_after_generations: int | None,
          engine: str, guard: ControllerGuard | None) -> TuneResult:
    start = time.perf_counter()
    builder = _Builder(spec.controller, guard)
    if guard is not None:
        guard.failures.begin()
    gains = list(spec.gains)
    d = len(gains)
    cache: dict[tuple[float, ...], Score] = {}
    tv_ref: float | None = None
    recorded: _Recorded | None = None
    if resume_from is not None:
        recorded = read_checkpoint(resume_from, spec)
        cache, tv_ref = dict(recorded.scores), recorded.tv_ref
    before = _before_values(spec, problem.tuning[0], guard)
    has_start = before is not None
    inside = has_start and all(g.low <= before[g.path] <= g.high for g in gains)
    z0 = None
    if inside:
        z0 = np.array([g.to_unit(before[g.path]) for g in gains])
    evals: list[Evaluation] = []
    best_hist: list[float] = []
    counters = {"generation": 0, "simulated": 0}

    def values_of(z: Sequence[float]) -> dict[str, float]:
        # the scenario's own coordinate gives its own value exactly (no log round trip)
        return {g.path: (before[g.path] if before is not None and z0 is not None
                         and abs(zi - z0[i]) <= 1e-12 else g.from_unit(zi))
                for i, (g, zi) in enumerate(zip(gains, z, strict=True))}

    # the start: the scenario's own gains, always evaluated and always a candidate; outside
    # the bounds it competes as it is (not clipped) and has no coordinate (ref_z None).
    # Without them (a user factory without a default) the bounds' centre is the "before".
    centre = tuple(0.5 for _ in range(d))
    ref_z = tuple(float(x) for x in z0) if z0 is not None else (None if has_start else centre)
    ref_values = dict(before) if before is not None else values_of(centre)

    def reference(runs: list[Any]) -> float:
        tvs = [_tv(s.metrics) for s in runs if s.ok]
        return float(np.mean([t for t in tvs if math.isfinite(t)])) if any(
            math.isfinite(t) for t in tvs) else 1.0

    ref_simulated = tv_ref is None or ref_z is None or ref_z not in cache
    if ref_simulated:
        ref_runs = run_candidates(builder, problem.tuning, [ref_values], engine,
                                  "the start")[0]
        fresh = reference(ref_runs)
        if tv_ref is not None and recorded is not None and not math.isclose(
                tv_ref, fresh, rel_tol=_SCORE_TOLERANCE):
            _forged(recorded, "TV reference of the start", "tv_ref", tv_ref, fresh)
        tv_ref = fresh if tv_ref is None else tv_ref
        start_score = objective_value(ref_runs, problem, spec.objective, tv_ref, spec.alpha,
                                      spec.level)
        if ref_z is not None:
            cache[ref_z] = start_score
        counters["simulated"] += 1
    else:
        assert ref_z is not None
        start_score = cache[ref_z]  # the checkpoint's: re-simulated before the result
    # the candidates whose scores are the checkpoint's, not simulated here
    served = set() if recorded is None else set(recorded.scores) - (
        {ref_z} if ref_simulated else set())

    def evaluate(zs: np.ndarray) -> np.ndarray:
        keys = [tuple(float(x) for x in z) for z in zs]
        todo = [k for k in dict.fromkeys(keys) if k not in cache]
        if todo:
            runs = run_candidates(builder, problem.tuning, [values_of(k) for k in todo],
                                  engine, f"generation {counters['generation']}")
            for k, r in zip(todo, runs, strict=True):
                cache[k] = objective_value(r, problem, spec.objective, tv_ref, spec.alpha,
                                           spec.level)
            counters["simulated"] += len(todo)
        g = counters["generation"]
        for k in keys:
            evals.append(Evaluation(k, g, cache[k]))
        best_hist.append(min([e.score.objective for e in evals]
                             + ([start_score.objective] if has_start else [])))
        if checkpoint is not None:
            atomic_write_text(checkpoint, json.dumps(_checkpoint_doc(spec, evals, tv_ref,
                                                                      False)))
        if bar is not None:
            bar.advance(len(keys) * len(problem.tuning), note=f"generation {g}, best "
                        f"{best_hist[-1]:.4g}")
        counters["generation"] += 1
        if stop_after_generations is not None and counters["generation"] >= \
                stop_after_generations:
            raise TuneStoppedError(f"stopped after {counters['generation']} generations")
        return np.array([cache[k].objective for k in keys])

    rng = np.random.default_rng(np.random.SeedSequence(spec.seed))
    if spec.method == "de":
        from scipy.optimize import differential_evolution

        init = _lhs(spec.population, d, rng)
        if z0 is not None:
            init[0] = z0
        differential_evolution(
            lambda x: evaluate(np.atleast_2d(x.T)), bounds=[(0.0, 1.0)] * d,
            maxiter=spec.generations, init=init, rng=rng, polish=False, tol=0.0,
            atol=0.0, updating="deferred", vectorized=True)
    else:
        try:
            import cma
        except ImportError:
            raise SeacraneInputError("--method cmaes: needs the 'cma' package (pip install "
                                     "'seacrane[tune]'); or use --method de") from None
        x0 = z0 if z0 is not None else np.full(d, 0.5)
        opts = {"bounds": [0.0, 1.0], "popsize": spec.population,
                "maxiter": spec.generations + 1, "seed": spec.seed + 1, "verbose": -9,
                "tolfun": 0.0, "tolx": 0.0, "tolfunhist": 0.0, "tolflatfitness": 10**9,
                "tolstagnation": 10**9}
        es = cma.CMAEvolutionStrategy(list(map(float, x0)), 0.3, opts)
        while not es.stop():
            xs = es.ask()
            es.tell(xs, list(evaluate(np.array(xs))))
    def order(score: Score) -> tuple[float, ...]:
        # J orders as the keys do (every step of it is monotone), up to the ties of its
        # rounding, which the keys break; J first: the result is what the optimiser saw
        return (score.objective, *score.rank(spec.objective))

    best = min(evals, key=lambda e: order(e.score))  # the first of equals
    # the start competes with every candidate (and wins a tie)
    start_wins = has_start and order(start_score) <= order(best.score)
    if recorded is not None:  # the result may not rest on a recorded score: re-simulate
        keys = [ref_z] + ([] if start_wins else [best.z])
        check = [k for k in dict.fromkeys(keys) if k is not None and k in served]
        if check:
            runs = run_candidates(builder, problem.tuning, [values_of(k) for k in check],
                                  engine, "the re-simulation of the checkpoint")
            for k, r in zip(check, runs, strict=True):
                i = recorded.index.get(k, -1)
                what = "start's score" if k == ref_z else "tuned candidate's score"
                if k == ref_z and not math.isclose(tv_ref, reference(r),
                                                   rel_tol=_SCORE_TOLERANCE):
                    _forged(recorded, "TV reference of the start", "tv_ref", tv_ref,
                            reference(r))
                again = objective_value(r, problem, spec.objective, tv_ref, spec.alpha,
                                        spec.level)
                bad = _differs(cache[k], again)
                if bad is not None:
                    _forged(recorded, what, f"evaluations[{i}].{bad}",
                            getattr(cache[k], bad), getattr(again, bad))
    if checkpoint is not None:
        atomic_write_text(checkpoint, json.dumps(_checkpoint_doc(spec, evals, tv_ref, True)))
    failures = None if guard is None else guard.failures
    return TuneResult(spec=spec, before=dict(ref_values),
                      tuned=dict(ref_values) if start_wins else values_of(best.z),
                      before_score=start_score,
                      tuned_score=start_score if start_wins else best.score,
                      evaluations=evals, best_per_generation=best_hist,
                      simulated=counters["simulated"],
                      wall_s=time.perf_counter() - start, problem=problem,
                      failed_runs=0 if failures is None else failures.count,
                      first_failure="" if failures is None else failures.first,
                      has_start=has_start, start_inside=inside, start_wins=start_wins)


# ---------------------------------------------------------------------------------------
# The held-out comparison


def _baseline_runs(problem: Problem, name: str, engine: str = "compiled",
                   guard: ControllerGuard | None = None, controller: str = ""
                   ) -> tuple[str, list[Any]]:  # fmt: skip
    """(label, runs) of a baseline on the held-out set: a built-in name (the scenario's own
    tuning), or a ``tune.json`` of an earlier tune on the same realisations (its tuned
    gains)."""
    from seacrane.control.dispatch import CONTROLLERS

    if name.endswith(".json"):
        p = Path(name)
        try:
            from seacrane.io import read_input_text

            doc = json.loads(read_input_text(p, "--baselines"))
        except (ValueError, RecursionError) as exc:
            raise SeacraneInputError(f"--baselines: cannot read {name!r}: {exc}") from None
        if not isinstance(doc, dict) or doc.get("format") != "seacrane-tune":
            raise SeacraneInputError(f"--baselines: {name!r} is not a tune.json of seacrane "
                                     f"tune")
        seeds = [sc.seed for sc in problem.held_out]
        if doc.get("held_out_seeds_sha256") != _seeds_sha(seeds):
            raise SeacraneInputError(f"--baselines: {name!r} was tuned on other realisations "
                                     f"(its held-out set differs): give the same FILE, "
                                     f"--realisations, --held-out (and --seed for a scenario)")
        ctl, tuned = doc.get("controller"), doc.get("tuned")
        from seacrane.control.user import is_user_spec

        if not (isinstance(ctl, str) and (ctl in CONTROLLERS or is_user_spec(ctl))):
            raise SeacraneInputError(f"--baselines: {name!r}: controller: must be a "
                                     f"controller name, got {_kind(ctl)}")
        if not (isinstance(tuned, dict) and all(_is_number(v) for v in tuned.values())):
            raise SeacraneInputError(f"--baselines: {name!r}: tuned: must be an object of "
                                     f"finite numbers, got {_kind(tuned)}")
        values = {str(k): float(v) for k, v in tuned.items()}
        label = f"{ctl} (tuned, {p.parent.name}/{p.name})"
        if is_user_spec(ctl) and ctl != controller:
            # code named in a results file is not run: only the controller of this tune
            raise SeacraneInputError(
                f"--baselines: {name!r} tuned the user controller {ctl!r}; seacrane does "
                f"not run code named in a results file: compare it in a tune of "
                f"--controller {ctl}")
        with _guarded(ctl, guard) as g:
            return label, run_candidates(_Builder(ctl, g), problem.held_out, [values],
                                         engine, f"held-out, {label}")[0]
    if name not in CONTROLLERS:
        raise SeacraneInputError(f"--baselines: unknown controller {name!r}; allowed: "
                                 f"{', '.join(CONTROLLERS)} or a tune.json")
    return name, run_candidates(_Builder(name), problem.held_out, [{}], engine)[0]


def _seeds_sha(seeds: Sequence[int]) -> str:
    return hashlib.sha256(json.dumps(list(map(int, seeds))).encode()).hexdigest()


def _metric_array(runs: Sequence[Any], name: str) -> np.ndarray:
    return np.array([s.metrics.get(name, math.nan) if s.ok else math.nan for s in runs])


def held_out_comparison(result: TuneResult, n_boot: int = 2000,
                        engine: str = "compiled",
                        guard: ControllerGuard | None = None) -> dict[str, Any]:
    """Before, tuned and every baseline on the held-out set: P(success) with its Wilson
    interval, the payload band, peak force and force TV with bootstrap intervals, and the
    paired differences tuned − other (`seacrane.campaign.stats`); a user controller runs
    in ``guard`` (default: a new guard process for this call), and the first of its
    runs that failed here is ``"first_failure"`` ("" when none did)."""
    with _guarded(result.spec.controller, guard) as g:
        return _held_out(result, n_boot, engine, g)


def _held_out(result: TuneResult, n_boot: int, engine: str,
              guard: ControllerGuard | None) -> dict[str, Any]:
    from seacrane.campaign.stats import bootstrap_ci, paired_difference, wilson_interval

    problem = result.problem
    assert problem is not None
    spec = result.spec
    if guard is not None:
        guard.failures.begin()
    builder = _Builder(spec.controller, guard)
    runs_before, runs_tuned = run_candidates(builder, problem.held_out,
                                             [result.before, result.tuned], engine,
                                             "held-out (candidate 0: before, 1: tuned)")
    groups: list[tuple[str, list[Any]]] = [(f"{spec.controller} (before)", runs_before),
                                           (f"{spec.controller} (tuned)", runs_tuned)]
    for b in spec.baselines:
        groups.append(_baseline_runs(problem, b, engine, guard, spec.controller))
    metrics = [problem.band_metric, "sway_band_rad", "peak_force_N", "control_tv_N"]
    if problem.three_d:
        metrics += ["delta_band_rad", "peak_gantry_force_N"]
    seeds = iter(np.random.SeedSequence(spec.seed).spawn(1024))
    per: dict[str, Any] = {}
    success: dict[str, np.ndarray] = {}
    for label, runs in groups:
        s = np.array([r.ok and problem.criterion.evaluate(r.metrics) for r in runs], float)
        success[label] = s
        k, n = int(s.sum()), len(runs)
        lo, hi = wilson_interval(k, n, spec.level)
        per[label] = {
            "success": {"estimate": k / n, "low": lo, "high": hi, "k": k, "n": n},
            "diverged": int(sum(not r.ok for r in runs)),
            "metrics": {m: bootstrap_ci(_metric_array(runs, m), "mean", n_boot, spec.level,
                                        np.random.default_rng(next(seeds))).to_dict()
                        for m in metrics}}
    tuned_label = groups[1][0]
    paired = []
    for label, runs in groups:
        if label == tuned_label:
            continue
        ds, _ = paired_difference(success[tuned_label], success[label], n_boot, spec.level,
                                  np.random.default_rng(next(seeds)))
        entry = {"other": label, "success_difference": ds.to_dict(), "metrics": {}}
        for m in metrics:
            iv, share = paired_difference(_metric_array(runs_tuned, m), _metric_array(runs, m),
                                          n_boot, spec.level,
                                          np.random.default_rng(next(seeds)))
            entry["metrics"][m] = {"mean_difference": iv.to_dict(),
                                   "share_tuned_better": None if math.isnan(share) else share}
        paired.append(entry)
    failures: dict[str, Any] = {}
    if guard is not None and guard.failures.count:
        failures = {"failed_runs": guard.failures.count,
                    "first_failure": guard.failures.first}
    return {"metrics": metrics, "controllers": per, "paired": paired,
            "held_out_seeds_sha256": _seeds_sha([sc.seed for sc in problem.held_out]),
            "acceptance": acceptance(result, runs_before, runs_tuned), **failures}


_KEY_TEXT = {TRANSFER_METRIC: ("mean transfer time", "s", 1.0, "without a transfer"),
             RADIUS_METRIC: ("mean payload rms radius", "mm", 1e3, "diverged")}


def _held_key(runs: Sequence[Any], problem: Problem) -> dict[str, Any]:
    """Passes, the second key and the mean force TV of runs on the held-out set."""
    unsettled, position = position_key(runs, problem)
    tvs = [_tv(r.metrics) for r in runs if r.ok]
    tvs = [t for t in tvs if math.isfinite(t)]
    return {"passes": int(sum(bool(r.ok and problem.criterion.evaluate(r.metrics))
                              for r in runs)),
            "runs": len(runs), "unsettled": unsettled, "position": position,
            "mean_tv": float(np.mean(tvs)) if tvs else math.nan}


def acceptance(result: TuneResult, runs_before: Sequence[Any], runs_tuned: Sequence[Any]
               ) -> dict[str, Any]:  # fmt: skip
    """Whether the tuned file is written, and by which rule: the tuned gains against the
    start on the same held-out seeds (paired point estimates), key by key.

    Kept (not written): the start ranked best on the tuning set; or the tuned gains pass
    fewer held-out runs; or as many, with a worse second key (more runs without a value,
    or as many and a mean more than `POSITION_TOLERANCE` above the start's); or as many
    and a second key within `POSITION_TOLERANCE` but a larger mean force TV. Written
    otherwise (and always when there is no start to keep: a user factory without
    defaults).

    Returns
    -------
    dict
        ``write`` (bool), ``rule`` (one line: why), ``key`` (the second key's metric),
        ``before`` and ``tuned`` (`_held_key`: passes, runs, unsettled, position [s or
        m], mean_tv [N]).
    """
    problem = result.problem
    assert problem is not None
    b, t = _held_key(runs_before, problem), _held_key(runs_tuned, problem)
    name, unit, scale, lacking = _KEY_TEXT[problem.position_metric]
    n = t["runs"]

    def pos(d: dict[str, Any]) -> str:
        if not math.isfinite(d["position"]):
            return "none"
        return f"{d['position'] * scale:.4g} {unit}"

    def nan_inf(x: float) -> float:
        return x if math.isfinite(x) else math.inf

    passes = f"{t['passes']}/{n} held-out passes against the start's {b['passes']}/{n}"
    second = (f"{name} {pos(t)} against {pos(b)} ({t['unsettled']} against "
              f"{b['unsettled']} {lacking})")
    tol = f"{POSITION_TOLERANCE:.0%}"
    if not result.has_start:
        write, rule = True, ("written: the controller has no start gains to keep (the "
                             "'before' is the bounds' centre)")
    elif result.start_wins:
        write, rule = False, ("kept the start: no candidate ranked better than the start on "
                              "the tuning set")
    elif t["passes"] < b["passes"]:
        write, rule = False, f"kept the start: the tuned gains have fewer passes ({passes})"
    elif t["passes"] > b["passes"]:
        write, rule = True, f"written: more passes ({passes})"
    elif t["unsettled"] > b["unsettled"] or (
            t["unsettled"] == b["unsettled"]
            and nan_inf(t["position"]) > nan_inf(b["position"]) * (1.0 + POSITION_TOLERANCE)):
        write, rule = False, (f"kept the start: as many passes ({passes}) and a worse "
                              f"{second}")
    elif t["unsettled"] < b["unsettled"] or (
            nan_inf(t["position"]) < nan_inf(b["position"]) * (1.0 - POSITION_TOLERANCE)):
        write, rule = True, f"written: as many passes ({passes}) and a better {second}"
    elif nan_inf(t["mean_tv"]) > nan_inf(b["mean_tv"]):
        write, rule = False, (f"kept the start: as many passes ({passes}), the {name} "
                              f"within {tol} ({pos(t)} against {pos(b)}) and more force "
                              f"variation (mean TV {t['mean_tv']:.4g} against "
                              f"{b['mean_tv']:.4g} N)")
    else:
        write, rule = True, (f"written: as many passes ({passes}), the {name} within {tol} "
                             f"({pos(t)} against {pos(b)}) and no more force variation "
                             f"(mean TV {t['mean_tv']:.4g} against {b['mean_tv']:.4g} N)")
    return {"write": write, "rule": rule, "key": problem.position_metric, "before": b,
            "tuned": t}


# ---------------------------------------------------------------------------------------
# Outputs


def tuned_document(result: TuneResult) -> dict[str, Any]:
    """The base scenario's document with the tuned gains written into their paths (a user
    controller's gains are not scenario fields: the document is unchanged)."""
    import copy

    assert result.problem is not None
    doc = copy.deepcopy(result.problem.base_document)
    from seacrane.control.user import is_user_spec

    if is_user_spec(result.spec.controller):
        return doc
    values: dict[str, Any] = {path: float(v) for path, v in result.tuned.items()}
    # every gain of a tuned section is written out, not only the tuned ones: with
    # [controller] design = "auto" a gain the file leaves out is designed and may follow a
    # given one (λ and the fuzzy universes follow K), so the file must pin the values the
    # candidate was evaluated with (`apply_values` changes only the tuned fields)
    evaluated = apply_values(result.problem.tuning[0], result.tuned)
    prefixes = {section: prefix for prefix, section in _SECTIONS.items()}
    for section in {_split(path)[0] for path in result.tuned}:
        params = getattr(evaluated, section)
        for name in _WRITTEN_GAINS[section]:
            value = getattr(params, name)
            if value is None:
                continue
            path = prefixes[section] + name
            values.setdefault(path, [float(v) for v in value] if isinstance(value, tuple)
                              else float(value))  # fmt: skip
    for path, value in values.items():
        node = doc
        parts = path.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
    return doc


_WRITTEN_GAINS = {
    "controller": ("k1", "k2", "switching_gain", "boundary_layer", "saturation_width",
                   "sliding_range", "sliding_rate_range", "fuzzy_gain_range"),
    "controller_3d": ("k1", "k2", "switching_gain", "boundary_layer", "saturation_width"),
    "lqr": ("q_position", "q_sway", "q_velocity", "q_sway_rate", "r_force"),
    "pd": ("kp", "kd", "k_theta", "k_theta_dot"),
    "zvd": ("kp", "kd"),
}
"""The gains `tuned_document` writes out for each tuned section."""


def _fmt_iv(d: dict[str, Any], scale: float = 1.0, digits: int = 4) -> str:
    if d.get("estimate") is None:
        return "n/a"
    lo = "n/a" if d.get("low") is None else f"{d['low'] * scale:.{digits}g}"
    hi = "n/a" if d.get("high") is None else f"{d['high'] * scale:.{digits}g}"
    return f"{d['estimate'] * scale:.{digits}g} [{lo}, {hi}]"


_UNITS = {"payload_band_m": ("mm", 1e3), "payload_band_radius_m": ("mm", 1e3),
          "sway_band_rad": ("mrad", 1e3), "delta_band_rad": ("mrad", 1e3),
          "peak_force_N": ("N", 1.0), "control_tv_N": ("N", 1.0),
          "peak_gantry_force_N": ("N", 1.0)}


_METHOD_TEXT = {"de": "differential evolution (scipy)", "cmaes": "CMA-ES (cma)"}


def tune_markdown(result: TuneResult, held: dict[str, Any], command: str) -> str:
    """``tune.md``."""
    spec, problem = result.spec, result.problem
    assert problem is not None
    lvl = f"{spec.level:.0%}"
    obj = (f"P(success): Wilson lower bound, then `{problem.position_metric}` (mean; in "
           f"steps of {POSITION_TOLERANCE:.0%}), then force TV" if spec.objective == "success"
           else f"CVaR_{spec.alpha:g} of {problem.band_metric}")
    decision = held.get("acceptance")
    tuned_head = "tuned" if decision is None or decision["write"] else "tuned (not written)"
    if decision is None:
        result_lines: list[str] = []
    else:
        start = ("the scenario's own gains" if result.start_inside else
                 "the scenario's own gains, outside the bounds: it competed as it is")
        if not result.has_start:
            start = "none (the bounds' centre is the 'before')"
        tuned_file = f"`{problem.base_id}-tuned.toml`"
        result_lines = [
            "## Result", "",
            (f"**{tuned_file} written.** " if decision["write"] else
             f"**Kept the start; no {tuned_file} written.** ")
            + f"Rule: {decision['rule']}.", "",
            f"The start: {start}; it is always evaluated and a candidate. The tuned file is "
            f"written unless, on the held-out set (the same seeds, point estimates), the "
            f"tuned gains pass fewer runs than the start, or as many with a worse "
            f"`{decision['key']}` (more runs without it, or a mean more than "
            f"{POSITION_TOLERANCE:.0%} above the start's), or as many with it within "
            f"{POSITION_TOLERANCE:.0%} and a larger mean force TV (docs/controllers.md, "
            f"'seacrane tune').", ""]
    lines = [f"# seacrane tune: {spec.controller} on {spec.source}", "",
             f"Command: `{command}`", "",
             "| | |", "|---|---|",
             f"| realisations | {problem.campaign.source}: tuning set = samples 0–"
             f"{spec.realisations - 1}, held-out set = samples {spec.realisations}–"
             f"{spec.realisations + spec.held_out - 1} (independent draws) |",
             f"| criterion | `{problem.criterion.text}` |",
             f"| objective | {obj} (docs/controllers.md, 'seacrane tune') |",
             f"| optimiser | {_METHOD_TEXT[spec.method]}, "
             f"seed {spec.seed}, population {spec.population}, {spec.generations} generations |",
             f"| candidates | {len(result.evaluations)} evaluated ({result.simulated} simulated "
             f"in this process), {len(result.evaluations) * spec.realisations} runs |",
             f"| wall time | {result.wall_s:.1f} s in this process"
             + (f" (resumed: {len(result.evaluations) - result.simulated} candidates "
                "served from the checkpoint)" if result.simulated < len(result.evaluations)
                else "") + " |", "",
             *result_lines,
             *_failure_lines(result, held),
             "## Gains", "",
             f"| gain | unit | before | {tuned_head} | lower | upper | scale |",
             "|---|---|---|---|---|---|---|"]
    for g in spec.gains:
        lines.append(f"| `{g.path}` | {g.unit} | {result.before[g.path]:.5g} | "
                     f"{result.tuned[g.path]:.5g} | {g.low:.4g} | {g.high:.4g} | {g.scale} |")
    b, t = result.before_score, result.tuned_score
    name, unit, scale, lacking = _KEY_TEXT[problem.position_metric]
    lines += ["", f"## On the tuning set ({spec.realisations} realisations)", "",
              "| | objective J | successes | Wilson lower bound | "
              f"{name} [{unit}] ({lacking}) | mean force TV [N] | "
              f"CVaR_{spec.alpha:g} band [mm] | diverged |", "|---|---|---|---|---|---|---|---|"]
    for label, s in (("before", b), ("tuned", t)):
        lines.append(f"| {label} | {s.objective:.6g} | {s.successes}/{s.runs} | "
                     f"{s.wilson_low:.4f} | {s.position * scale:.4g} ({s.unsettled}) | "
                     f"{s.mean_tv:.4g} | {s.cvar * 1e3:.4g} | {s.diverged} |")
    metrics = held["metrics"]
    head = " | ".join(f"{m} [{_UNITS.get(m, ('', 1.0))[0]}], mean [{lvl}]" for m in metrics)
    lines += ["", f"## On the held-out set ({spec.held_out} realisations, never seen by the "
              "optimiser)", "", f"| controller | P(success) [{lvl} Wilson] | diverged | {head} |",
              "|---|---|---|" + "---|" * len(metrics)]
    for label, e in held["controllers"].items():
        cells = [_fmt_iv(e["metrics"][m], _UNITS.get(m, ("", 1.0))[1]) for m in metrics]
        s = e["success"]
        lines.append(f"| {label} | {s['estimate']:.3f} [{s['low']:.3f}, {s['high']:.3f}] "
                     f"({s['k']}/{s['n']}) | {e['diverged']} | {' | '.join(cells)} |")
    lines += ["", f"## Paired differences on the held-out set: tuned − other (mean, {lvl} "
              "paired bootstrap; negative metrics favour the tuned controller)", "",
              "| other | Δ P(success) | " + " | ".join(
                  f"Δ {m} [{_UNITS.get(m, ('', 1.0))[0]}] (tuned better in)" for m in metrics)
              + " |", "|---|---|" + "---|" * len(metrics)]
    for p in held["paired"]:
        cells = []
        for m in metrics:
            e = p["metrics"][m]
            share = e["share_tuned_better"]
            cells.append(f"{_fmt_iv(e['mean_difference'], _UNITS.get(m, ('', 1.0))[1])} "
                         f"({'n/a' if share is None else f'{share:.0%}'})")
        lines.append(f"| {p['other']} | {_fmt_iv(p['success_difference'], 1.0, 3)} | "
                     f"{' | '.join(cells)} |")
    lines.append("")
    return "\n".join(lines)


def failure_text(where: str, count: int, first: str) -> str:
    """The line that reports ``count`` failed runs of the user controller ``where`` ("on
    the tuning set") and the first of them ("" when none failed)."""
    if not count:
        return ""
    return (f"{count} run{'s' if count > 1 else ''} of the controller failed {where} in this "
            f"process (counted as diverged); the first: {first}")


def _failure_lines(result: TuneResult, held: dict[str, Any]) -> list[str]:
    texts = [t for t in (failure_text("on the tuning set", result.failed_runs,
                                      result.first_failure),
                         failure_text("on the held-out set", held.get("failed_runs", 0),
                                      held.get("first_failure", ""))) if t]
    if not texts:
        return []
    return ["## Failed runs", "", *(f"- {t}" for t in texts), ""]


def convergence_figure(result: TuneResult, path: Path) -> Path:
    """``convergence.png``: every candidate's objective by generation and the best so far."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from seacrane.study.plots import save_figure

    fig, ax = plt.subplots(figsize=(7.0, 4.0))
    gens = np.array([e.generation for e in result.evaluations])
    objs = np.array([e.score.objective for e in result.evaluations])
    ax.plot(gens, objs, "o", ms=3, color="#999999", alpha=0.6, label="candidates")
    ax.plot(np.arange(len(result.best_per_generation)), result.best_per_generation, "-",
            color="#0072B2", lw=2, marker="s", ms=4, label="best so far")
    ax.axhline(result.before_score.objective, color="#D55E00", ls="--", lw=1.5,
               label="before (the scenario's gains)")
    finite = objs[np.isfinite(objs) & (objs > 0.0)]
    if finite.size and finite.min() > 0.0:
        ax.set_yscale("log")  # J > 0: small steps of the best stay visible
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("generation (0: initial population)")
    ax.set_ylabel("objective J (lower is better)" if result.spec.objective == "success"
                  else f"CVaR_{result.spec.alpha:g} payload band [m]")
    ax.set_title(f"seacrane tune: {result.spec.controller}, {result.spec.method}, "
                 f"{result.spec.realisations} realisations")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return save_figure(fig, path)


def output_names(base_id: str) -> list[str]:
    """The files `write_outputs` writes (and `CHECKPOINT`)."""
    return [f"{base_id}-tuned.toml", "tune.md", "tune.json", "convergence.png", "report.html",
            CHECKPOINT]


def write_outputs(result: TuneResult, held: dict[str, Any], out: Path, command: str
                  ) -> list[Path]:  # fmt: skip
    """Write the tuned scenario (unless ``held["acceptance"]`` kept the start: then a
    tuned file seacrane wrote there earlier is removed), ``tune.md``, ``tune.json``,
    ``convergence.png`` and ``report.html`` into ``out`` (atomically)."""
    from seacrane.io import SEACRANE_TOML_MARK, toml_text
    from seacrane.study.report import figures_section, markdown_html, page

    problem = result.problem
    assert problem is not None
    spec = result.spec
    names = output_names(problem.base_id)
    written = []
    gains = ", ".join(f"{k} = {v:.6g}" for k, v in result.tuned.items())
    header = (f"{SEACRANE_TOML_MARK[2:]} tune: {spec.controller} tuned on {spec.source}\n"
              f"command: {command}\n"
              f"tuned: {gains}\n"
              "(comments of the original file are not kept; see tune.md for the results)")
    decision = held.get("acceptance", {"write": True})
    if decision["write"]:
        written.append(atomic_write_text(out / names[0], toml_text(tuned_document(result),
                                                                   header)))
    else:  # kept the start: a tuned file of an earlier tune into this folder would lie
        from seacrane.io import written_by_seacrane

        stale = out / names[0]
        if stale.is_file() and not stale.is_symlink() and written_by_seacrane(stale):
            stale.unlink()
    md = tune_markdown(result, held, command)
    written.append(atomic_write_text(out / "tune.md", md))
    doc = {"format": "seacrane-tune", "controller": spec.controller, "spec": spec.to_dict(),
           "command": command, "before": result.before, "tuned": result.tuned,
           "tuning": {"before": result.before_score.to_dict(),
                      "tuned": result.tuned_score.to_dict()},
           "best_per_generation": result.best_per_generation,
           "held_out": held, "held_out_seeds_sha256": held["held_out_seeds_sha256"],
           "tuned_file_written": bool(decision["write"]), "start_wins": result.start_wins,
           "start_inside_bounds": result.start_inside,
           "failed_runs": result.failed_runs, "first_failure": result.first_failure,
           "tuning_seeds": [sc.seed for sc in problem.tuning],
           "held_out_seeds": [sc.seed for sc in problem.held_out],
           "wall_s": result.wall_s}
    written.append(atomic_write_text(out / "tune.json", json.dumps(_clean(doc), indent=1)))
    png = convergence_figure(result, out / "convergence.png")
    written.append(png)
    written.append(atomic_write_text(out / "report.html", page(
        f"seacrane tune: {spec.controller} on {spec.source}",
        [f'<section id="summary">{markdown_html(md)}</section>',
         figures_section([png], "Convergence")])))
    return written


def _clean(obj: Any) -> Any:
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    return obj


def build_spec(source: str, controller: str, problem: Problem, *, gains: str | None = None,
               bounds: str | None = None, method: str = "de", objective: str = "success",
               alpha: float = 0.9, seed: int = 0, population: int = 20, generations: int = 10,
               realisations: int = 100, held_out: int = 200, level: float = 0.95,
               baselines: Sequence[str] = (), source_sha256: str = "",
               guard: ControllerGuard | None = None) -> TuneSpec:
    """A validated `TuneSpec` (every problem one `SeacraneInputError` naming the option;
    a user factory's ``TUNABLE`` is read in ``guard``, `default_tunables`)."""
    if method not in METHODS:
        raise SeacraneInputError(f"--method: must be one of {', '.join(METHODS)}, got "
                                 f"{method!r}")
    if objective not in OBJECTIVES:
        raise SeacraneInputError(f"--objective: must be one of {', '.join(OBJECTIVES)}, got "
                                 f"{objective!r}")
    if not (math.isfinite(alpha) and 0.0 < alpha < 1.0):
        raise SeacraneInputError(f"--alpha: must be in (0, 1), got {alpha:g}")
    if not 0 <= seed < 2**32 - 1:
        raise SeacraneInputError(f"--seed: must be an integer in [0, 2^32 - 2], got {seed}")
    if not 5 <= population <= 10000:
        raise SeacraneInputError(f"--population: must be an integer in [5, 10000] "
                                 f"(differential evolution needs at least 5), got {population}")
    if not 0 <= generations <= 100000:
        raise SeacraneInputError(f"--generations: must be an integer in [0, 100000], got "
                                 f"{generations}")
    tunables = parse_bounds(bounds, parse_gains(gains, default_tunables(
        controller, problem.tuning[0], guard)))
    if method == "cmaes" and len(tunables) < 2:
        raise SeacraneInputError("--method cmaes: needs at least 2 gains (use --method de for "
                                 "one)")
    # every bound against the schema: the first realisation at both ends of every range
    from seacrane.control.user import is_user_spec

    if not is_user_spec(controller):
        for t in tunables:
            for v in (t.low, t.high):
                try:
                    apply_values(problem.tuning[0], {t.path: v})
                except SeacraneInputError as exc:
                    raise SeacraneInputError(f"--bounds: {t.path} = {v:g}: {exc}") from None
    return TuneSpec(source=source, controller=controller, gains=tuple(tunables),
                    method=method, objective=objective, alpha=float(alpha), seed=int(seed),
                    population=int(population), generations=int(generations),
                    realisations=int(realisations), held_out=int(held_out),
                    level=float(level), baselines=tuple(baselines),
                    source_sha256=source_sha256)

