"""Operability over a wave scatter diagram: which share of the sea states is workable.

A *scatter diagram* is an occurrence table of sea states in classes of significant wave
height H_s × a wave period (T_p or T_z). An operability campaign (``seacrane.campaign.spec``
with an ``[operability]`` section) runs the closed loop on sea states drawn from each
assessed cell; this module turns the runs into

* the success probability p̂ of each cell (successes / runs, Wilson 95 % interval),
* the *workable* cells: p̂ >= ``workable_probability``,
* the limiting H_s of each period class: the upper edge of the highest H_s class that is
  workable together with every assessed class below it (cells not assessed are skipped),
* the operability: the occurrence-weighted share of workable cells, and the expected
  success share Σ occurrence · p̂ (both over the *whole* table: cells that were not assessed
  count as not workable, so both are lower bounds when cells are left out).

Scatter CSV format (``read_scatter``)::

    # comment lines start with '#'; blank lines are ignored
    hs\\tz,1.5,2.5,3.5,...       <- header: 'hs\\tz' or 'hs\\tp' ('/' also accepted), then
                                   the period class centres [s], strictly increasing
    0.5,0.0,1.3,133.7,...       <- one row per H_s class: class centre [m], occurrences

Class edges lie midway between class centres; the outer edges are half a class width
beyond the first and last centre (the H_s edges must start at >= 0 m). Occurrences are
finite and >= 0. ``occurrence = "counts"`` (default) normalises any positive total;
``"probability"`` requires the total to be 1 within `PROBABILITY_TOLERANCE` (1e-3, absolute
= relative), ``"percent"`` 100 within 0.1. Every violation is one `SeacraneInputError`
naming the file, line and column.

The shipped table `NORTH_ATLANTIC` (``data/scatter_iacs_north_atlantic.csv``) is the
North Atlantic scatter diagram of IACS Recommendation No. 34 (H_s × T_z, occurrences per
100 000 sea states), also printed as Table C-2 of DNV-RP-C205; see the file's header for
the exact source and the caveats of its transcription.

A T_z table is converted to the T_p of the simulated spectrum by `tz_to_tp` (JONSWAP with
the DNV γ(H_s, T_p) or a fixed γ, or Pierson–Moskowitz), from the spectral moments
T_z = 2π √(m0/m2).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.io import read_input_text

__all__ = [
    "BUILTIN_SCATTERS",
    "NORTH_ATLANTIC",
    "OCCURRENCE_KINDS",
    "PROBABILITY_TOLERANCE",
    "ScatterDiagram",
    "ScatterCell",
    "ControllerOperability",
    "OperabilityResult",
    "read_scatter",
    "parse_scatter_text",
    "scatter_text",
    "assessed_cells",
    "tz_over_tp",
    "tz_to_tp",
    "compute_operability",
    "operability_markdown",
    "operability_heatmap",
    "operability_bars",
]

PROBABILITY_TOLERANCE = 1e-3
"""|Σ p − 1| allowed for ``occurrence = "probability"`` (and |Σ − 100| <= 0.1 for percent)."""

OCCURRENCE_KINDS = ("counts", "probability", "percent")

NORTH_ATLANTIC = "iacs-north-atlantic"
BUILTIN_SCATTERS = {NORTH_ATLANTIC: "scatter_iacs_north_atlantic.csv"}
"""Built-in scatter diagrams: name → file in ``seacrane/data``."""


# ---------------------------------------------------------------------------------------
# The table


def _edges(centres: np.ndarray) -> np.ndarray:
    mid = 0.5 * (centres[1:] + centres[:-1])
    first = centres[0] - (mid[0] - centres[0])
    last = centres[-1] + (centres[-1] - mid[-1])
    return np.concatenate([[first], mid, [last]])


@dataclass(frozen=True)
class ScatterDiagram:
    """An H_s × period occurrence table, normalised to probabilities.

    Attributes
    ----------
    hs : numpy.ndarray
        H_s class centres [m], strictly increasing, shape (n_hs,).
    period : numpy.ndarray
        Period class centres [s], strictly increasing, shape (n_t,).
    period_kind : str
        ``"tz"`` (zero up-crossing period) or ``"tp"`` (spectral peak period).
    probability : numpy.ndarray
        Occurrence probability of each cell [-], shape (n_hs, n_t), sums to 1.
    hs_edges, period_edges : numpy.ndarray
        Class edges [m], [s], shapes (n_hs + 1,), (n_t + 1,).
    source : str
        Where the table came from (file name or built-in name).
    """

    hs: np.ndarray
    period: np.ndarray
    period_kind: str
    probability: np.ndarray
    hs_edges: np.ndarray = field(default=None)  # type: ignore[assignment]
    period_edges: np.ndarray = field(default=None)  # type: ignore[assignment]
    source: str = ""

    def __post_init__(self) -> None:
        if self.hs_edges is None:
            object.__setattr__(self, "hs_edges", _edges(np.asarray(self.hs, float)))
        if self.period_edges is None:
            object.__setattr__(self, "period_edges", _edges(np.asarray(self.period, float)))

    @property
    def shape(self) -> tuple[int, int]:
        """(n_hs, n_t)."""
        return self.probability.shape  # type: ignore[return-value]

    def coarsen(self, hs_factor: int = 1, period_factor: int = 1) -> ScatterDiagram:
        """Merge groups of ``hs_factor`` × ``period_factor`` neighbouring classes.

        Occurrences add up; the last group along an axis may be smaller. Class centres
        become the middle of the merged edges.
        """
        for name, f in (("hs_factor", hs_factor), ("period_factor", period_factor)):
            if isinstance(f, bool) or not isinstance(f, int) or f < 1:
                raise SeacraneInputError(f"operability.coarsen: {name} must be an integer >= 1, "
                                         f"got {f!r}")
        if hs_factor == 1 and period_factor == 1:
            return self

        def groups(n: int, f: int) -> list[tuple[int, int]]:
            return [(i, min(i + f, n)) for i in range(0, n, f)]

        gh, gt = groups(self.shape[0], hs_factor), groups(self.shape[1], period_factor)
        prob = np.array([[self.probability[a:b, c:d].sum() for c, d in gt] for a, b in gh])
        hs_edges = np.array([self.hs_edges[a] for a, _ in gh] + [self.hs_edges[gh[-1][1]]])
        t_edges = np.array([self.period_edges[c] for c, _ in gt] + [self.period_edges[gt[-1][1]]])
        return ScatterDiagram(
            hs=0.5 * (hs_edges[1:] + hs_edges[:-1]),
            period=0.5 * (t_edges[1:] + t_edges[:-1]),
            period_kind=self.period_kind,
            probability=prob,
            hs_edges=hs_edges,
            period_edges=t_edges,
            source=f"{self.source} (coarsened {hs_factor}x{period_factor})",
        )


def _scatter_file(name: str) -> Any:
    return resources.files("seacrane") / "data" / BUILTIN_SCATTERS[name]


def scatter_text(name_or_path: str | Path, folder: Path | None = None) -> tuple[str, str]:
    """The CSV text of a built-in scatter diagram name or a file path, and its source name.

    Relative paths are resolved against ``folder``.
    """
    key = str(name_or_path)
    if key in BUILTIN_SCATTERS:
        return _scatter_file(key).read_text(encoding="utf-8"), key
    path = Path(key)
    if not path.is_absolute() and folder is not None:
        path = folder / path
    if not path.exists():
        raise SeacraneInputError(
            f"operability.scatter: cannot read {key!r}: no such file; give a CSV path "
            f"or a built-in table ({', '.join(BUILTIN_SCATTERS)})"
        )
    return read_input_text(path, "operability.scatter"), path.name


def read_scatter(
    name_or_path: str | Path,
    occurrence: str = "counts",
    tolerance: float = PROBABILITY_TOLERANCE,
    folder: Path | None = None,
) -> ScatterDiagram:
    """Read a scatter diagram CSV (format in the module docstring) or a built-in by name.

    Parameters
    ----------
    name_or_path : str or Path
        A name of `BUILTIN_SCATTERS` or a CSV path.
    occurrence : {"counts", "probability", "percent"}
        How to read the cells (see the module docstring).
    tolerance : float
        Allowed |Σ p − 1| for ``"probability"`` [-] (percent: 100 × tolerance).
    folder : Path, optional
        Folder that a relative path is resolved against.
    """
    text, source = scatter_text(name_or_path, folder)
    return parse_scatter_text(text, source=source, occurrence=occurrence, tolerance=tolerance)


def parse_scatter_text(
    text: str,
    source: str = "scatter.csv",
    occurrence: str = "counts",
    tolerance: float = PROBABILITY_TOLERANCE,
) -> ScatterDiagram:
    """Parse the text of a scatter diagram CSV; see `read_scatter`."""
    if occurrence not in OCCURRENCE_KINDS:
        raise SeacraneInputError(
            f"operability.occurrence: must be one of {', '.join(map(repr, OCCURRENCE_KINDS))}, "
            f"got {occurrence!r}"
        )
    rows: list[tuple[int, list[str]]] = []
    for lineno, cells in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not cells or all(not c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
            continue
        rows.append((lineno, [c.strip() for c in cells]))
    if not rows:
        raise SeacraneInputError(f"{source}: empty scatter table (no header, no rows)")
    head_line, header = rows[0]
    corner = header[0].lower().replace(" ", "").replace("/", "\\")
    kinds = {"hs\\tz": "tz", "hs\\tp": "tp"}
    if corner not in kinds:
        raise SeacraneInputError(
            f"{source}: line {head_line}: the first header cell must be 'hs\\tz' or 'hs\\tp' "
            f"(H_s rows x period columns), got {header[0]!r}"
        )

    def number(lineno: int, col: int, cell: str, what: str) -> float:
        try:
            v = float(cell)
        except ValueError:
            raise SeacraneInputError(
                f"{source}: line {lineno}: column {col}: {what} must be a number, got {cell!r}"
            ) from None
        if not math.isfinite(v):
            raise SeacraneInputError(
                f"{source}: line {lineno}: column {col}: {what} must be finite, got {cell!r}"
            )
        return v

    periods = [number(head_line, j + 2, c, "period class centre [s]")
               for j, c in enumerate(header[1:])]
    if any(not 0.0 < t <= 100.0 for t in periods):
        raise SeacraneInputError(f"{source}: line {head_line}: period class centres must be in "
                                 f"(0, 100] s, got {periods}"[:300])
    if len(periods) < 2:
        raise SeacraneInputError(
            f"{source}: line {head_line}: needs at least two period classes, got {len(periods)}"
        )
    data = rows[1:]
    if not data:
        raise SeacraneInputError(f"{source}: empty scatter table (a header but no H_s rows)")
    if len(data) < 2:
        raise SeacraneInputError(f"{source}: needs at least two H_s rows, got {len(data)}")
    hs: list[float] = []
    table: list[list[float]] = []
    for lineno, cells in data:
        if len(cells) != len(periods) + 1:
            raise SeacraneInputError(
                f"{source}: line {lineno}: expected {len(periods) + 1} cells (H_s and "
                f"{len(periods)} occurrences), got {len(cells)}"
            )
        hs.append(number(lineno, 1, cells[0], "H_s class centre [m]"))
        if not 0.0 <= hs[-1] <= 30.0:
            raise SeacraneInputError(f"{source}: line {lineno}: column 1: H_s class centre "
                                     f"must be in [0, 30] m, got {cells[0]!r}")
        row = []
        for j, c in enumerate(cells[1:], start=2):
            v = number(lineno, j, c, "occurrence")
            if not 0.0 <= v <= 1e9:
                raise SeacraneInputError(
                    f"{source}: line {lineno}: column {j}: occurrence must be in [0, 1e9] "
                    f"(counts or parts per thousand), got {c!r}"
                )
            row.append(v)
        table.append(row)
    for name, centres, line in (("period", periods, head_line), ("H_s", hs, None)):
        diffs = np.diff(np.asarray(centres))
        if np.any(diffs <= 0.0):
            k = int(np.flatnonzero(diffs <= 0.0)[0])
            where = f"line {line}" if line is not None else f"line {data[k + 1][0]}"
            raise SeacraneInputError(
                f"{source}: {where}: {name} class centres must be strictly increasing, got "
                f"{centres[k]:g} then {centres[k + 1]:g}"
            )
    hs_arr, t_arr = np.asarray(hs), np.asarray(periods)
    hs_edges, t_edges = _edges(hs_arr), _edges(t_arr)
    if hs_edges[0] < -1e-12:
        raise SeacraneInputError(
            f"{source}: the lowest H_s class reaches below 0 m (edge {hs_edges[0]:g} m); "
            f"class edges lie midway between centres"
        )
    if t_edges[0] <= 0.0:
        raise SeacraneInputError(
            f"{source}: the shortest period class reaches 0 s or below (edge {t_edges[0]:g} s)"
        )
    counts = np.asarray(table)
    total = float(counts.sum())
    if total <= 0.0:
        raise SeacraneInputError(f"{source}: all occurrences are 0; nothing to weight")
    if occurrence == "probability" and abs(total - 1.0) > tolerance:
        raise SeacraneInputError(
            f"{source}: occurrence probabilities sum to {total:.6g}, must be 1 within "
            f"{tolerance:g} (use occurrence = 'counts' to normalise counts)"
        )
    if occurrence == "percent" and abs(total - 100.0) > 100.0 * tolerance:
        raise SeacraneInputError(
            f"{source}: occurrence percentages sum to {total:.6g}, must be 100 within "
            f"{100.0 * tolerance:g} (use occurrence = 'counts' to normalise counts)"
        )
    return ScatterDiagram(
        hs=hs_arr, period=t_arr, period_kind=kinds[corner], probability=counts / total,
        hs_edges=np.maximum(hs_edges, 0.0), period_edges=t_edges, source=source,
    )


# ---------------------------------------------------------------------------------------
# Cells that a campaign assesses


@dataclass(frozen=True)
class ScatterCell:
    """One assessed cell of a scatter diagram.

    Attributes
    ----------
    index : int
        Position in the campaign's cell list (the ``cell`` column of the results).
    i_hs, i_t : int
        Row and column in the diagram.
    hs_low, hs_high : float
        H_s class edges [m].
    t_low, t_high : float
        Period class edges [s] (T_z or T_p, as the diagram).
    probability : float
        Occurrence probability of the cell [-].
    """

    index: int
    i_hs: int
    i_t: int
    hs_low: float
    hs_high: float
    t_low: float
    t_high: float
    probability: float

    @property
    def hs_centre(self) -> float:
        """Class centre of H_s [m]."""
        return 0.5 * (self.hs_low + self.hs_high)

    @property
    def t_centre(self) -> float:
        """Class centre of the period [s]."""
        return 0.5 * (self.t_low + self.t_high)


def assessed_cells(
    diagram: ScatterDiagram, hs_max: float | None = None, min_probability: float = 0.0
) -> list[ScatterCell]:
    """Cells to simulate: occurrence > ``min_probability`` and upper H_s edge <= ``hs_max``.

    Cells are ordered by H_s class, then period class.
    """
    cells: list[ScatterCell] = []
    n_hs, n_t = diagram.shape
    for i in range(n_hs):
        if hs_max is not None and diagram.hs_edges[i + 1] > hs_max + 1e-9:
            continue
        for j in range(n_t):
            p = float(diagram.probability[i, j])
            if p <= min_probability:
                continue
            cells.append(ScatterCell(
                index=len(cells), i_hs=i, i_t=j,
                hs_low=float(diagram.hs_edges[i]), hs_high=float(diagram.hs_edges[i + 1]),
                t_low=float(diagram.period_edges[j]), t_high=float(diagram.period_edges[j + 1]),
                probability=p,
            ))
    return cells


# ---------------------------------------------------------------------------------------
# T_z -> T_p

_LNX = np.linspace(math.log(0.25), math.log(200.0), 8001)  # ln(ω/ω_p), x = 1 is not a node
_X = np.exp(_LNX)


def _simpson(y: np.ndarray, h: float) -> float:
    return float(h / 3.0 * (y[0] + y[-1] + 4.0 * y[1:-1:2].sum() + 2.0 * y[2:-1:2].sum()))


def tz_over_tp(gamma: float = 1.0, sigma_a: float = 0.07, sigma_b: float = 0.09) -> float:
    """T_z/T_p of the JONSWAP shape with peak enhancement γ (γ = 1: Pierson–Moskowitz).

    T_z = 2π√(m0/m2); the ratio depends on the spectral shape only. Computed by Simpson's
    rule in ln(ω/ω_p) over [0.25, 200] ω_p with the ω⁻⁵ tail beyond added analytically
    (relative accuracy ~1e-7; γ = 1 gives (5π/4)^(-1/4) = 0.7104).
    """
    if gamma == 1.0:
        return (1.25 * math.pi) ** -0.25
    x = _X
    sigma = np.where(x <= 1.0, sigma_a, sigma_b)
    shape = np.exp(-1.25 * x**-4) * np.power(gamma, np.exp(-0.5 * ((x - 1.0) / (sigma)) ** 2))
    h = float(_LNX[1] - _LNX[0])
    xmax = float(x[-1])
    # ∫ x^(n-5) shape dx = ∫ x^(n-4) shape d(ln x); tail: shape → 1 beyond xmax
    m0 = _simpson(x**-4 * shape, h) + xmax**-4 / 4.0
    m2 = _simpson(x**-2 * shape, h) + xmax**-2 / 2.0
    return math.sqrt(m0 / m2)


def tz_to_tp(hs: float, tz: float, spectrum: str = "jonswap", gamma: float | None = None) -> float:
    """The peak period T_p [s] of the spectrum whose zero up-crossing period is ``tz`` [s].

    Parameters
    ----------
    hs : float
        Significant wave height [m], > 0 (enters through the DNV γ(H_s, T_p)).
    tz : float
        Zero up-crossing period T_z [s], > 0.
    spectrum : {"jonswap", "pierson-moskowitz"}
        The spectrum the scenario simulates.
    gamma : float, optional
        Fixed JONSWAP γ; None applies the DNV rule, solved together with T_p (bisection;
        T_z(T_p) is monotone).
    """
    from scipy.optimize import brentq

    from seacrane.plant.sea import dnv_peak_enhancement

    if not (hs > 0.0 and tz > 0.0):
        raise SeacraneInputError(f"sea: tz_to_tp needs hs > 0 m and tz > 0 s, got {hs}, {tz}")
    if spectrum == "pierson-moskowitz":
        return tz / tz_over_tp(1.0)
    if spectrum != "jonswap":
        raise SeacraneInputError(
            f"ship.spectrum: must be 'jonswap' or 'pierson-moskowitz', got {spectrum!r}"
        )
    if gamma is not None:
        return tz / tz_over_tp(float(gamma))

    def f(tp: float) -> float:
        return tp * tz_over_tp(dnv_peak_enhancement(hs, tp)) - tz

    lo, hi = tz / 0.86, tz / 0.70
    return float(brentq(f, lo, hi, xtol=1e-12, rtol=1e-12))


# ---------------------------------------------------------------------------------------
# Operability from campaign runs


@dataclass(frozen=True)
class ControllerOperability:
    """Operability of one controller over a scatter diagram.

    Attributes
    ----------
    controller : str
        Controller name.
    runs, successes : numpy.ndarray
        Runs and successful runs per cell, shape (n_hs, n_t); 0 where not assessed.
    success : numpy.ndarray
        p̂ = successes / runs [-]; NaN where not assessed.
    ci_low, ci_high : numpy.ndarray
        Wilson interval of p̂ at the result's level [-]; NaN where not assessed.
    workable : numpy.ndarray
        p̂ >= the workable probability (bool; False where not assessed).
    limiting_hs : numpy.ndarray
        Limiting H_s per period class [m], shape (n_t,): going up the column, the upper
        edge of the last workable cell before the first assessed non-workable one; cells
        that were not assessed neither extend nor stop it (so it is capped by ``hs_max``);
        0 if the lowest assessed cell fails, NaN if the column has no assessed cell.
    operability : float
        Σ occurrence over workable cells [-] (whole table).
    expected_success : float
        Σ occurrence · p̂ over assessed cells [-] (whole table).
    """

    controller: str
    runs: np.ndarray
    successes: np.ndarray
    success: np.ndarray
    ci_low: np.ndarray
    ci_high: np.ndarray
    workable: np.ndarray
    limiting_hs: np.ndarray
    operability: float
    expected_success: float


@dataclass(frozen=True)
class OperabilityResult:
    """Operability of every controller of a campaign.

    Attributes
    ----------
    diagram : ScatterDiagram
        The (possibly coarsened) table the cells come from.
    assessed : numpy.ndarray
        Cells that were simulated (bool, shape (n_hs, n_t)).
    assessed_probability : float
        Occurrence share of the assessed cells [-].
    workable_probability : float
        Threshold on p̂ for a workable cell [-].
    criterion : str
        The success criterion of the runs.
    level : float
        Confidence level of the cell intervals [-].
    controllers : dict
        Controller name → `ControllerOperability`.
    """

    diagram: ScatterDiagram
    assessed: np.ndarray
    assessed_probability: float
    workable_probability: float
    criterion: str
    level: float
    controllers: dict[str, ControllerOperability]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (NaN → None)."""

        def clean(a: np.ndarray) -> list:
            return [[None if not np.isfinite(v) else float(v) for v in row] for row in a] \
                if a.ndim == 2 else [None if not np.isfinite(v) else float(v) for v in a]

        d = self.diagram
        return {
            "scatter": d.source,
            "period_kind": d.period_kind,
            "hs_edges_m": [float(v) for v in d.hs_edges],
            "period_edges_s": [float(v) for v in d.period_edges],
            "occurrence": clean(d.probability),
            "assessed_probability": self.assessed_probability,
            "workable_probability": self.workable_probability,
            "criterion": self.criterion,
            "level": self.level,
            "controllers": {
                name: {
                    "operability": c.operability,
                    "expected_success": c.expected_success,
                    "limiting_hs_m": clean(c.limiting_hs),
                    "success": clean(c.success),
                    "ci_low": clean(c.ci_low),
                    "ci_high": clean(c.ci_high),
                    "runs": c.runs.astype(int).tolist(),
                } for name, c in self.controllers.items()
            },
        }


def _limiting_hs(diagram: ScatterDiagram, assessed: np.ndarray, workable: np.ndarray) -> np.ndarray:
    n_hs, n_t = diagram.shape
    out = np.full(n_t, np.nan)
    for j in range(n_t):
        if not assessed[:, j].any():
            continue
        limit = 0.0
        for i in range(n_hs):
            if not assessed[i, j]:
                continue  # negligible occurrence or above hs_max: neither extends nor stops
            if not workable[i, j]:
                break
            limit = float(diagram.hs_edges[i + 1])
        out[j] = limit
    return out


def compute_operability(
    diagram: ScatterDiagram,
    cells: Sequence[ScatterCell],
    rows: Mapping[str, np.ndarray],
    controllers: Sequence[str],
    workable_probability: float = 0.9,
    criterion: str = "",
    level: float = 0.95,
) -> OperabilityResult:
    """Per-cell success probability, workable cells, limiting H_s and operability.

    Parameters
    ----------
    diagram : ScatterDiagram
        The table the cells were taken from.
    cells : sequence of ScatterCell
        The assessed cells (``cell`` column values index into it).
    rows : mapping
        Columns of the campaign results: ``cell`` (int), ``controller`` (str), ``success``
        (bool), one entry per run.
    controllers : sequence of str
        Controllers to evaluate.
    workable_probability : float
        A cell is workable when p̂ >= this [-], in (0, 1].
    criterion : str
        The success criterion (for the record).
    level : float
        Confidence level of the Wilson intervals [-].
    """
    from seacrane.campaign.stats import wilson_interval

    if not 0.0 < workable_probability <= 1.0:
        raise SeacraneInputError(
            f"operability.workable_probability: must be in (0, 1], got {workable_probability!r}"
        )
    shape = diagram.shape
    assessed = np.zeros(shape, dtype=bool)
    for c in cells:
        assessed[c.i_hs, c.i_t] = True
    cell_col = np.asarray(rows["cell"], dtype=np.int64)
    ctl_col = np.asarray(rows["controller"]).astype(str)
    ok_col = np.asarray(rows["success"], dtype=bool)
    result: dict[str, ControllerOperability] = {}
    for name in controllers:
        mask = ctl_col == name
        n_cell = np.bincount(cell_col[mask], minlength=len(cells)).astype(float)
        k_cell = np.bincount(cell_col[mask], weights=ok_col[mask].astype(float),
                             minlength=len(cells))
        runs = np.zeros(shape)
        succ = np.zeros(shape)
        p = np.full(shape, np.nan)
        lo = np.full(shape, np.nan)
        hi = np.full(shape, np.nan)
        for c in cells:
            n, k = n_cell[c.index], k_cell[c.index]
            runs[c.i_hs, c.i_t], succ[c.i_hs, c.i_t] = n, k
            if n > 0:
                p[c.i_hs, c.i_t] = k / n
                lo[c.i_hs, c.i_t], hi[c.i_hs, c.i_t] = wilson_interval(int(k), int(n), level)
        workable = assessed & (np.nan_to_num(p, nan=-1.0) >= workable_probability - 1e-12)
        result[name] = ControllerOperability(
            controller=name, runs=runs, successes=succ, success=p, ci_low=lo, ci_high=hi,
            workable=workable,
            limiting_hs=_limiting_hs(diagram, assessed, workable),
            operability=float(diagram.probability[workable].sum()),
            expected_success=float(np.nansum(diagram.probability * np.nan_to_num(p, nan=0.0))),
        )
    return OperabilityResult(
        diagram=diagram, assessed=assessed,
        assessed_probability=float(diagram.probability[assessed].sum()),
        workable_probability=workable_probability, criterion=criterion, level=level,
        controllers=result,
    )


def operability_markdown(result: OperabilityResult) -> str:
    """Markdown tables: operability per controller and limiting H_s per period class."""
    d = result.diagram
    tname = "T_z" if d.period_kind == "tz" else "T_p"
    lines = [
        f"Scatter diagram: {d.source}; {d.shape[0]} H_s x {d.shape[1]} {tname} classes; "
        f"assessed cells hold {100 * result.assessed_probability:.2f} % of the occurrence "
        f"(the rest counts as not workable).",
        f"Success: {result.criterion}; a cell is workable when its success probability is "
        f">= {result.workable_probability:g}.",
        "",
        "| controller | operability [%] | expected success [%] |",
        "|---|---|---|",
    ]
    for name, c in result.controllers.items():
        lines.append(f"| {name} | {100 * c.operability:.2f} | {100 * c.expected_success:.2f} |")
    cols = [j for j in range(d.shape[1]) if result.assessed[:, j].any()]
    lines += ["", f"Limiting H_s [m] per {tname} class [s]:", "",
              "| controller | " + " | ".join(
                  f"{d.period_edges[j]:g}-{d.period_edges[j + 1]:g}" for j in cols) + " |",
              "|---" * (len(cols) + 1) + "|"]
    for name, c in result.controllers.items():
        cells = ["n/a" if not np.isfinite(c.limiting_hs[j]) else f"{c.limiting_hs[j]:g}"
                 for j in cols]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------
# Figures


def operability_heatmap(result: OperabilityResult, controller: str) -> Any:
    """Heat map of the success probability per cell with the workable boundary.

    Cells that were not assessed are hatched; the black step line is the limiting H_s per
    period class; each assessed cell shows p̂ and its occurrence in per mille. The colour
    map is viridis (colour-blind safe and readable in grey).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    c = result.controllers[controller]
    d = result.diagram
    tname = "$T_z$" if d.period_kind == "tz" else "$T_p$"
    cols = np.flatnonzero(d.probability.sum(axis=0) > 1e-4)
    rows_any = np.flatnonzero(result.assessed.any(axis=1))
    top = min(d.shape[0], (rows_any.max() + 3) if rows_any.size else d.shape[0])
    j0, j1 = (int(cols.min()), int(cols.max()) + 1) if cols.size else (0, d.shape[1])
    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    ax.add_patch(plt.Rectangle((d.period_edges[j0], 0.0),
                               d.period_edges[j1] - d.period_edges[j0], d.hs_edges[top],
                               facecolor="0.92", hatch="//", edgecolor="0.75", lw=0.0,
                               zorder=0, label="not assessed (not workable)"))
    mesh = ax.pcolormesh(d.period_edges, d.hs_edges, np.ma.masked_invalid(c.success),
                         cmap="viridis", norm=Normalize(0.0, 1.0), edgecolors="white",
                         linewidth=0.5, zorder=1)
    for i in range(top):
        for j in range(j0, j1):
            if result.assessed[i, j]:
                p = c.success[i, j]
                ax.text(d.period[j], d.hs[i], f"{p:.2f}\n"
                        f"{1000 * d.probability[i, j]:.1f}‰", ha="center", va="center",
                        fontsize=6.5, zorder=3, color="black" if p > 0.55 else "white")
    lim = np.nan_to_num(c.limiting_hs, nan=0.0)
    xs = np.repeat(d.period_edges, 2)[1:-1]
    ys = np.repeat(lim, 2)
    ax.plot(xs, ys, color="black", lw=2.0, zorder=4,
            label=f"limiting $H_s$ (p̂ ≥ {result.workable_probability:g})")
    ax.set_xlim(d.period_edges[j0], d.period_edges[j1])
    ax.set_ylim(0.0, d.hs_edges[top])
    ax.set_xlabel(f"{tname} [s]")
    ax.set_ylabel("$H_s$ [m]")
    ax.set_title(f"{controller}: success probability per sea state; operability "
                 f"{100 * c.operability:.1f} %\n({result.criterion}; {d.source})", fontsize=9)
    fig.colorbar(mesh, ax=ax, label="P(success)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7,
              frameon=False)  # below the axes: never on a cell
    fig.tight_layout()
    return fig


def operability_bars(result: OperabilityResult) -> Any:
    """Bar chart: operability per controller, with the expected success share as a marker."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(result.controllers)
    ops = [100 * result.controllers[n].operability for n in names]
    exp = [100 * result.controllers[n].expected_success for n in names]
    fig, ax = plt.subplots(figsize=(max(4.0, 1.4 * len(names) + 2.0), 4.0))
    x = np.arange(len(names))
    bars = ax.bar(x, ops, color="tab:blue", width=0.6, label="operability (workable cells)")
    ax.plot(x, exp, "D", color="tab:orange", label="expected success share Σ occ·p̂")
    for b, v in zip(bars, ops, strict=True):
        ax.text(b.get_x() + b.get_width() / 2, v + 1.0, f"{v:.1f} %", ha="center", fontsize=8)
    ax.axhline(100 * result.assessed_probability, color="0.4", ls="--", lw=1.0,
               label="assessed share of the table")
    ax.set_xticks(x, names)
    ax.set_ylim(0.0, 105.0)
    ax.set_ylabel("share of the sea states [%]")
    ax.set_title(f"Operability over {result.diagram.source}\n({result.criterion}, "
                 f"workable at p̂ ≥ {result.workable_probability:g})", fontsize=9)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2,
              frameon=False)
    fig.tight_layout()
    return fig
