"""Exact Mamdani fuzzy inference and the paper's Table-1 gain scheduler (Sec. 3.4).

The engine uses triangular membership functions, ``min`` for AND, ``min`` implication
(clipping), ``max`` aggregation and centroid defuzzification. The aggregated output
membership is piecewise linear, so its centroid is computed **exactly**: the support is
split at every breakpoint of every clipped triangle and at every pairwise intersection of
the clipped pieces, and ``∫μ dx`` and ``∫xμ dx`` are integrated in closed form on each
linear segment. No sampled grid is involved.

Two evaluators are provided:

* `MamdaniSystem.evaluate` -- the general, readable reference (any number of inputs, any
  triangular sets, incomplete rule bases).
* `FuzzyGainScheduler` -- a fast two-input evaluator for the controller loop. It uses pure
  Python floats and precomputed rule tables; when the variables are *strong partitions*
  (neighbouring triangles meeting at each other's centres, as `FuzzyVariable.evenly_spaced`
  builds them) it integrates the aggregate with a closed form per pair of neighbouring
  output sets. Otherwise it falls back to the reference algorithm (still pure Python).

Units used by the Table-1 system: sliding function ``s`` in m/s, its rate ``s_dot`` in
m/s², gain ``k̂`` in m/s².
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import NoReturn

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted, jitable
from seacrane.validation import finite

__all__ = [
    "TABLE1_S_LABELS",
    "TABLE1_S_DOT_LABELS",
    "TABLE1_GAIN_LABELS",
    "TABLE1_ROWS",
    "TriangularSet",
    "FuzzyVariable",
    "MamdaniSystem",
    "FuzzyGainScheduler",
    "fuzzy_gain",
    "FUZZY_SCRATCH",
    "clipped_centroid",
    "table1_rules",
    "table1_gain_system",
]

# --------------------------------------------------------------------------------------
# Table 1 of the paper
# --------------------------------------------------------------------------------------

TABLE1_S_LABELS: tuple[str, ...] = ("NB", "NM", "ZE", "PM", "PB")
"""Labels of the sliding function ``s`` (Table 1 columns)."""

TABLE1_S_DOT_LABELS: tuple[str, ...] = ("NB", "NM", "ZE", "PM", "PB")
"""Labels of the sliding-function rate ``s_dot`` (Table 1 rows)."""

TABLE1_GAIN_LABELS: tuple[str, ...] = ("PVS", "PS", "PM", "PB", "PVB")
"""Labels of the gain ``k̂`` (rule consequents)."""

TABLE1_ROWS: tuple[tuple[str, tuple[str, ...]], ...] = (
    # row: s_dot label     columns: s = NB,   NM,    ZE,    PM,    PB
    ("NB", ("PVB", "PB", "PB", "PS", "PVS")),
    ("NM", ("PB", "PM", "PM", "PVS", "PS")),
    ("ZE", ("PB", "PM", "PVS", "PM", "PB")),
    ("PM", ("PS", "PVS", "PM", "PM", "PB")),
    ("PB", ("PVS", "PS", "PB", "PB", "PVB")),
)
"""Table 1 as printed: rows are ``s_dot`` (derivative of the sliding function), columns
are ``s`` (the sliding function) in the order of `TABLE1_S_LABELS`."""


# --------------------------------------------------------------------------------------
# Membership functions and variables
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TriangularSet:
    """Triangular fuzzy set with feet ``a``, ``c`` and peak ``b`` (``a <= b <= c``, ``a < c``).

    ``a == b`` gives a left shoulder (membership 1 at ``x == a``, falling to 0 at ``c``);
    ``b == c`` a right shoulder. Outside ``[a, c]`` the membership is 0.

    Parameters
    ----------
    label : str
        Linguistic label, e.g. ``"NB"``.
    a, b, c : float
        Left foot, peak and right foot, in the unit of the variable the set belongs to.
    """

    label: str
    a: float
    b: float
    c: float

    def __post_init__(self) -> None:
        if not isinstance(self.label, str) or not self.label:
            raise SeacraneInputError(f"label: must be a non-empty string, got {self.label!r}")
        a = finite(f"{self.label}.a", self.a)
        b = finite(f"{self.label}.b", self.b)
        c = finite(f"{self.label}.c", self.c)
        if not (a <= b <= c) or not a < c:
            raise SeacraneInputError(
                f"{self.label}: must satisfy a <= b <= c and a < c, got "
                f"(a, b, c) = ({self.a!r}, {self.b!r}, {self.c!r})"
            )
        object.__setattr__(self, "a", a)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "c", c)

    def membership(self, x: float) -> float:
        """Degree of membership of ``x`` in the set, in ``[0, 1]``.

        Parameters
        ----------
        x : float
            Crisp value (unit of the variable).

        Returns
        -------
        float
            ``(x - a) / (b - a)`` on the rising side, ``(c - x) / (c - b)`` on the falling
            side, 1 at the peak (and on the vertical side of a shoulder), 0 outside.
        """
        a, b, c = self.a, self.b, self.c
        if x < a or x > c:
            return 0.0
        if x <= b:
            return 1.0 if b == a else (x - a) / (b - a)
        return (c - x) / (c - b)


@dataclass(frozen=True)
class FuzzyVariable:
    """A linguistic variable: a name and its triangular sets.

    The universe is ``[lo, hi]`` with ``lo = min(a)`` and ``hi = max(c)`` over the sets;
    crisp inputs outside it are clipped to it (saturation) before fuzzification.

    Parameters
    ----------
    name : str
        Variable name, used in error messages (e.g. ``"s"``).
    sets : sequence of TriangularSet
        At least one set; labels must be unique.
    """

    name: str
    sets: tuple[TriangularSet, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise SeacraneInputError(f"name: must be a non-empty string, got {self.name!r}")
        sets = tuple(self.sets)
        if not sets:
            raise SeacraneInputError(f"{self.name}.sets: must hold at least one set, got none")
        for st in sets:
            if not isinstance(st, TriangularSet):
                raise SeacraneInputError(
                    f"{self.name}.sets: must be TriangularSet instances, got {st!r}"
                )
        labels = [st.label for st in sets]
        dup = sorted({lab for lab in labels if labels.count(lab) > 1})
        if dup:
            raise SeacraneInputError(f"{self.name}.sets: labels must be unique, repeated {dup}")
        object.__setattr__(self, "sets", sets)

    @classmethod
    def evenly_spaced(cls, name: str, lo: float, hi: float, labels: Sequence[str]) -> FuzzyVariable:
        """Evenly spaced triangles over ``[lo, hi]`` forming a strong partition.

        Centres ``c_k = lo + k (hi - lo) / (n - 1)``. Set ``k`` rises from ``c_{k-1}`` to
        ``c_k`` and falls to ``c_{k+1}``; the first set is a left shoulder ``(lo, lo, c_1)``
        and the last a right shoulder ``(c_{n-2}, hi, hi)``. Memberships sum to 1 on
        ``[lo, hi]``.

        Parameters
        ----------
        name : str
            Variable name.
        lo, hi : float
            Universe, ``lo < hi`` (unit of the variable).
        labels : sequence of str
            At least two labels, from ``lo`` to ``hi``.

        Returns
        -------
        FuzzyVariable
        """
        lo_f = finite(f"{name}.lo", lo)
        hi_f = finite(f"{name}.hi", hi)
        if not lo_f < hi_f:
            raise SeacraneInputError(f"{name}: range must satisfy lo < hi, got ({lo!r}, {hi!r})")
        labels = tuple(labels)
        n = len(labels)
        if n < 2:
            raise SeacraneInputError(f"{name}.labels: must hold at least 2 labels, got {n}")
        span = hi_f - lo_f
        centres = [lo_f + span * k / (n - 1) for k in range(n)]
        centres[-1] = hi_f
        sets = []
        for k, lab in enumerate(labels):
            a = centres[max(k - 1, 0)]
            c = centres[min(k + 1, n - 1)]
            sets.append(TriangularSet(lab, a, centres[k], c))
        return cls(name, tuple(sets))

    @property
    def labels(self) -> tuple[str, ...]:
        """Labels of the sets, in order."""
        return tuple(st.label for st in self.sets)

    @property
    def lo(self) -> float:
        """Lower end of the universe (smallest left foot)."""
        return min(st.a for st in self.sets)

    @property
    def hi(self) -> float:
        """Upper end of the universe (largest right foot)."""
        return max(st.c for st in self.sets)

    def term(self, label: str) -> TriangularSet:
        """The set called ``label``; `SeacraneInputError` if there is none."""
        for st in self.sets:
            if st.label == label:
                return st
        raise SeacraneInputError(
            f"{self.name}: unknown label {label!r}, known labels {list(self.labels)}"
        )

    def clip(self, x: float) -> float:
        """``x`` validated as finite and clipped to ``[lo, hi]``."""
        v = finite(self.name, x)
        return min(max(v, self.lo), self.hi)

    def memberships(self, x: float) -> dict[str, float]:
        """Membership of the clipped ``x`` in every set, by label."""
        v = self.clip(x)
        return {st.label: st.membership(v) for st in self.sets}


# --------------------------------------------------------------------------------------
# Exact centroid of the max of clipped triangles
# --------------------------------------------------------------------------------------

# A linear piece (x0, x1, y0, y1) with x0 < x1: y goes linearly from y0 to y1.
_Piece = tuple[float, float, float, float]


def _clipped_pieces(a: float, b: float, c: float, level: float) -> list[_Piece]:
    """Linear pieces of ``min(level, T(x))`` on ``[a, c]`` for the triangle ``(a, b, c)``."""
    x1 = a + level * (b - a)  # where the rising side reaches the clip level
    x2 = c - level * (c - b)  # where the falling side leaves it
    pieces: list[_Piece] = []
    if x1 > a:
        pieces.append((a, x1, 0.0, level))
    if x2 > x1:
        pieces.append((x1, x2, level, level))
    if c > x2:
        pieces.append((x2, c, level, 0.0))
    return pieces


def _on_interval(pieces: list[_Piece], u: float, v: float) -> tuple[float, float]:
    """One-sided values at ``u`` and ``v`` of the piece covering ``[u, v]`` (0 if none)."""
    m = 0.5 * (u + v)
    for x0, x1, y0, y1 in pieces:
        if x0 <= m <= x1:
            slope = (y1 - y0) / (x1 - x0)
            return y0 + slope * (u - x0), y0 + slope * (v - x0)
    return 0.0, 0.0


def _segment_moments(x0: float, x1: float, y0: float, y1: float) -> tuple[float, float]:
    """``∫μ dx`` and ``∫xμ dx`` over ``[x0, x1]`` for μ linear from ``y0`` to ``y1``."""
    h = x1 - x0
    area = 0.5 * h * (y0 + y1)
    moment = h * (x0 * (2.0 * y0 + y1) + x1 * (y0 + 2.0 * y1)) / 6.0
    return area, moment


def _clipped_moments(clipped: Iterable[tuple[float, float, float, float]]) -> tuple[float, float]:
    """Exact ``∫μ`` and ``∫xμ`` of ``μ(x) = max_k min(w_k, T_k(x))``.

    ``clipped`` holds ``(a, b, c, w)`` tuples with ``w > 0``.
    """
    funcs = [_clipped_pieces(a, b, c, w) for a, b, c, w in clipped if w > 0.0]
    funcs = [f for f in funcs if f]
    if not funcs:
        return 0.0, 0.0
    breaks = sorted({x for f in funcs for p in f for x in (p[0], p[1])})
    area = moment = 0.0
    for u, v in zip(breaks[:-1], breaks[1:], strict=True):
        ends = [_on_interval(f, u, v) for f in funcs]
        # Pairwise intersections strictly inside (u, v): the max is one line between them.
        cuts = [u, v]
        for i in range(len(ends)):
            for j in range(i + 1, len(ends)):
                du = ends[i][0] - ends[j][0]
                dv = ends[i][1] - ends[j][1]
                if du * dv < 0.0:
                    cuts.append(u + (v - u) * du / (du - dv))
        cuts.sort()
        for p, q in zip(cuts[:-1], cuts[1:], strict=True):
            if q <= p:
                continue
            fp = fq = 0.0
            for yu, yv in ends:
                slope = (yv - yu) / (v - u)
                fp = max(fp, yu + slope * (p - u))
                fq = max(fq, yu + slope * (q - u))
            da, dm = _segment_moments(p, q, fp, fq)
            area += da
            moment += dm
    return area, moment


def clipped_centroid(clipped: Iterable[tuple[TriangularSet, float]]) -> float:
    """Exact centroid of ``max_k min(w_k, μ_k(x))`` (min implication, max aggregation).

    Parameters
    ----------
    clipped : iterable of (TriangularSet, float)
        Output sets and their clip levels ``w_k`` in ``[0, 1]``; sets with ``w_k == 0``
        contribute nothing.

    Returns
    -------
    float
        ``∫xμ dx / ∫μ dx``, in the unit of the sets.

    Raises
    ------
    SeacraneInputError
        If the aggregate is identically zero (no set has a positive level).
    """
    area, moment = _clipped_moments((st.a, st.b, st.c, float(w)) for st, w in clipped)
    if area <= 0.0:
        raise SeacraneInputError("rules: no rule fires, the output fuzzy set is empty")
    return moment / area


# --------------------------------------------------------------------------------------
# Mamdani system (reference evaluator)
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MamdaniSystem:
    """Mamdani fuzzy system: min-AND, min implication, max aggregation, exact centroid.

    Parameters
    ----------
    inputs : sequence of FuzzyVariable
        Input variables, in the order `evaluate` takes them.
    output : FuzzyVariable
        Output variable.
    rules : mapping of tuple of str to str
        ``(label of input 0, label of input 1, ...) -> output label``. Input combinations
        without a rule do not fire.
    """

    inputs: tuple[FuzzyVariable, ...]
    output: FuzzyVariable
    rules: Mapping[tuple[str, ...], str]

    def __post_init__(self) -> None:
        inputs = tuple(self.inputs)
        if not inputs:
            raise SeacraneInputError("inputs: must hold at least one FuzzyVariable, got none")
        for var in (*inputs, self.output):
            if not isinstance(var, FuzzyVariable):
                raise SeacraneInputError(f"inputs/output: must be FuzzyVariable, got {var!r}")
        names = [v.name for v in inputs]
        if len(set(names)) != len(names):
            raise SeacraneInputError(f"inputs: variable names must be unique, got {names}")
        if not isinstance(self.rules, Mapping) or not self.rules:
            raise SeacraneInputError(
                f"rules: must be a non-empty mapping of label tuples to labels, got {self.rules!r}"
            )
        rules: dict[tuple[str, ...], str] = {}
        out_labels = set(self.output.labels)
        for key, cons in self.rules.items():
            k = (key,) if isinstance(key, str) else tuple(key)
            if len(k) != len(inputs):
                raise SeacraneInputError(
                    f"rules[{key!r}]: must name one label per input ({len(inputs)}), got {len(k)}"
                )
            for lab, var in zip(k, inputs, strict=True):
                if lab not in var.labels:
                    raise SeacraneInputError(
                        f"rules[{key!r}]: unknown label {lab!r} for input {var.name!r}, "
                        f"known labels {list(var.labels)}"
                    )
            if cons not in out_labels:
                raise SeacraneInputError(
                    f"rules[{key!r}]: unknown output label {cons!r} for {self.output.name!r}, "
                    f"known labels {list(self.output.labels)}"
                )
            rules[k] = cons
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "rules", MappingProxyType(rules))

    def __hash__(self) -> int:
        return hash((self.inputs, self.output, frozenset(self.rules.items())))

    def output_levels(self, *inputs: float) -> dict[str, float]:
        """Clip level of every output set: the max over its rules of the min-AND strength.

        Parameters
        ----------
        *inputs : float
            One crisp value per input variable (clipped to each universe).

        Returns
        -------
        dict of str to float
            Output label -> level in ``[0, 1]`` (0 for sets no rule fires).
        """
        if len(inputs) != len(self.inputs):
            raise SeacraneInputError(
                f"inputs: expected {len(self.inputs)} values "
                f"({', '.join(v.name for v in self.inputs)}), got {len(inputs)}"
            )
        mus = [var.memberships(x) for var, x in zip(self.inputs, inputs, strict=True)]
        levels = {lab: 0.0 for lab in self.output.labels}
        for key, cons in self.rules.items():
            strength = min(mu[lab] for mu, lab in zip(mus, key, strict=True))
            if strength > levels[cons]:
                levels[cons] = strength
        return levels

    def evaluate(self, *inputs: float) -> float:
        """Crisp output: exact centroid of the aggregated, clipped output sets.

        Parameters
        ----------
        *inputs : float
            One crisp value per input variable (for Table 1: ``s`` in m/s, ``s_dot`` in
            m/s²); values outside a universe are clipped to it, non-finite values raise.

        Returns
        -------
        float
            Defuzzified output (for Table 1: gain ``k̂`` in m/s²).
        """
        levels = self.output_levels(*inputs)
        return clipped_centroid((self.output.term(lab), w) for lab, w in levels.items())


# --------------------------------------------------------------------------------------
# Table-1 system
# --------------------------------------------------------------------------------------


def table1_rules() -> dict[tuple[str, str], str]:
    """The 25 rules of Table 1 keyed ``(s label, s_dot label) -> k̂ label``.

    Table 1 prints ``s_dot`` as rows and ``s`` as columns; the keys here follow the input
    order of `table1_gain_system`, i.e. ``s`` first.
    """
    return {
        (s_lab, sd_lab): cons
        for sd_lab, row in TABLE1_ROWS
        for s_lab, cons in zip(TABLE1_S_LABELS, row, strict=True)
    }


def _range(name: str, value: tuple[float, float], unit: str) -> tuple[float, float]:
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise SeacraneInputError(
            f"{name}: must be a pair (lo, hi) in {unit}, got {value!r}"
        ) from None
    lo_f = finite(f"{name}[0]", lo, unit)
    hi_f = finite(f"{name}[1]", hi, unit)
    if not lo_f < hi_f:
        raise SeacraneInputError(f"{name}: must satisfy lo < hi ({unit}), got {value!r}")
    return lo_f, hi_f


def table1_gain_system(
    s_range: tuple[float, float] = (-0.3, 0.3),
    s_dot_range: tuple[float, float] = (-2.0, 2.0),
    gain_range: tuple[float, float] = (10.0, 40.0),
) -> MamdaniSystem:
    """The paper's fuzzy gain tuner (Sec. 3.4, Fig. 3, Table 1).

    Five evenly spaced triangles (shoulders at the ends) for each variable.

    Parameters
    ----------
    s_range : (float, float)
        Universe of the sliding function ``s``, m/s. Labels NB NM ZE PM PB.
    s_dot_range : (float, float)
        Universe of ``s_dot``, m/s². Labels NB NM ZE PM PB.
    gain_range : (float, float)
        Universe of the gain ``k̂``, m/s². Labels PVS PS PM PB PVB.

    Returns
    -------
    MamdaniSystem
        Inputs ``(s, s_dot)``, output ``gain``, the 25 rules of Table 1.
    """
    s_lo, s_hi = _range("s_range", s_range, "m/s")
    sd_lo, sd_hi = _range("s_dot_range", s_dot_range, "m/s^2")
    g_lo, g_hi = _range("gain_range", gain_range, "m/s^2")
    s_var = FuzzyVariable.evenly_spaced("s", s_lo, s_hi, TABLE1_S_LABELS)
    sd_var = FuzzyVariable.evenly_spaced("s_dot", sd_lo, sd_hi, TABLE1_S_DOT_LABELS)
    g_var = FuzzyVariable.evenly_spaced("gain", g_lo, g_hi, TABLE1_GAIN_LABELS)
    return MamdaniSystem((s_var, sd_var), g_var, table1_rules())


# --------------------------------------------------------------------------------------
# Fast two-input scheduler
# --------------------------------------------------------------------------------------


def _partition(var: FuzzyVariable) -> tuple[tuple[float, ...], tuple[int, ...]] | None:
    """Centres and label order if ``var`` is a strong triangular partition, else None.

    A strong partition has strictly increasing centres ``c_0 < ... < c_{n-1}``; set ``k``
    is ``(c_{k-1}, c_k, c_{k+1})`` with shoulders ``(c_0, c_0, c_1)`` and
    ``(c_{n-2}, c_{n-1}, c_{n-1})`` at the ends.
    """
    n = len(var.sets)
    if n < 2:
        return None
    order = tuple(sorted(range(n), key=lambda k: var.sets[k].b))
    sets = [var.sets[k] for k in order]
    centres = tuple(st.b for st in sets)
    if any(c1 >= c2 for c1, c2 in zip(centres[:-1], centres[1:], strict=True)):
        return None
    for k, st in enumerate(sets):
        if st.a != centres[max(k - 1, 0)] or st.c != centres[min(k + 1, n - 1)]:
            return None
    return centres, order


FUZZY_SCRATCH = 16
"""Length of the scratch vector `fuzzy_gain` needs (at most 15 output sets)."""


@jitable
def _fuzzify(x: float, fz: np.ndarray, o: int, n: int) -> tuple[int, float]:
    """(i, μ) for a strong partition with centres ``fz[o:o + n]`` and widths
    ``fz[o + n:o + 2n − 1]``: x (clipped to the universe) lies between centres i and i + 1,
    with membership μ in set i + 1 and 1 − μ in set i."""
    if x <= fz[o]:
        return 0, 0.0
    if x >= fz[o + n - 1]:
        return n - 2, 1.0
    i = -1
    for q in range(n):
        if fz[o + q] <= x:
            i += 1
    return i, (x - fz[o + i]) / fz[o + n + i]


@jitable
def fuzzy_gain(s: float, s_dot: float, fz: np.ndarray, fo: int, w: np.ndarray,
               wo: int) -> float:  # fmt: skip
    """Exact Mamdani gain k̂(s, ṡ) of a strong-partition two-input system [output unit].

    ``fz[fo:]`` packs the system (`FuzzyGainScheduler.packed`): the set counts n0, n1, n_out,
    the input centres and widths, the output centres and widths, and the rule table (one
    output index per (i, j); index n_out is a sink for missing rules). ``w[wo:]``
    (>= n_out + 1 entries) is scratch. Inputs are clipped to their universes; at most
    four rules fire (min), the aggregate is max, and the centroid is integrated in closed
    form per pair of neighbouring output sets. NaN when an input is not finite or no rule fires.
    """
    if not (math.isfinite(s) and math.isfinite(s_dot)):
        return np.nan
    n0 = int(fz[fo + 0])
    n1 = int(fz[fo + 1])
    n_out = int(fz[fo + 2])
    o0 = 3
    o1 = o0 + 2 * n0 - 1
    od = o1 + 2 * n1 - 1
    ot = od + 2 * n_out - 1
    i, u1 = _fuzzify(s, fz, fo + o0, n0)
    u0 = 1.0 - u1
    j, v1 = _fuzzify(s_dot, fz, fo + o1, n1)
    v0 = 1.0 - v1
    # rule firing (min) and aggregation per output set (max)
    for q in range(n_out + 1):
        w[wo + q] = 0.0
    r = i * n1 + j
    k = int(fz[fo + ot + r])
    x = u0 if u0 < v0 else v0
    if x > w[wo + k]:
        w[wo + k] = x
    k = int(fz[fo + ot + r + 1])
    x = u0 if u0 < v1 else v1
    if x > w[wo + k]:
        w[wo + k] = x
    r += n1
    k = int(fz[fo + ot + r])
    x = u1 if u1 < v0 else v0
    if x > w[wo + k]:
        w[wo + k] = x
    k = int(fz[fo + ot + r + 1])
    x = u1 if u1 < v1 else v1
    if x > w[wo + k]:
        w[wo + k] = x
    # Exact centroid. On [d_k, d_k+1] only sets k (falling, 1 - t) and k+1 (rising, t) are
    # non-zero, t = (x - d_k)/h. f(t) = max(min(wl, 1-t), min(wr, t)); the first term is
    # non-increasing and the second non-decreasing, so they cross once, at t*.
    area = 0.0
    moment = 0.0
    for k in range(n_out - 1):
        wl = w[wo + k]
        wr = w[wo + k + 1]
        if wl <= 0.0 and wr <= 0.0:
            continue
        if wl >= 0.5 and wr >= 0.5:
            ts = 0.5
        elif wl <= wr:
            ts = wl
        else:
            ts = 1.0 - wr
        # ∫_0^t* min(wl, 1-t) dt and ∫_0^t* t min(wl, 1-t) dt
        b = 1.0 - wl
        if ts <= b:
            a0 = wl * ts
            a1 = 0.5 * wl * ts * ts
        else:
            q = 1.0 - ts
            a0 = wl * b + 0.5 * (wl * wl - q * q)
            a1 = 0.5 * wl * b * b + ts * ts * (0.5 - ts / 3.0) - b * b * (0.5 - b / 3.0)
        # ∫_t*^1 min(wr, t) dt etc., with u = 1 - t on [0, tau]
        tau = 1.0 - ts
        b = 1.0 - wr
        if tau <= b:
            b0 = wr * tau
            b1 = 0.5 * wr * tau * tau
        else:
            b0 = wr * b + 0.5 * (wr * wr - ts * ts)
            b1 = 0.5 * wr * b * b + tau * tau * (0.5 - tau / 3.0) - b * b * (0.5 - b / 3.0)
        i0 = a0 + b0  # ∫ f dt
        i1 = a1 + b0 - b1  # ∫ t f dt
        h = fz[fo + od + n_out + k]
        area += h * i0
        moment += h * (fz[fo + od + k] * i0 + h * i1)
    if area <= 0.0:
        return np.nan
    return moment / area


class FuzzyGainScheduler:
    """Fast evaluator of a two-input `MamdaniSystem`, by default the Table-1 gain tuner.

    Gives the same numbers as `MamdaniSystem.evaluate` (to rounding) but works on plain
    Python floats with precomputed tables. For strong-partition variables (the Table-1
    case) fuzzification is one `bisect` per input, at most four rules fire, and the
    centroid is a closed-form integral per pair of neighbouring output sets.

    Parameters
    ----------
    system : MamdaniSystem, optional
        A system with exactly two inputs ``(s, s_dot)``. Defaults to
        ``table1_gain_system()``.
    """

    __slots__ = (
        "_system",
        "_fast",
        "_n2",
        "_in",
        "_table",
        "_n_out",
        "_d",
        "_dh",
        "_out_sets",
        "_names",
        "_w",
        "_packed",
    )

    def __init__(self, system: MamdaniSystem | None = None) -> None:
        if system is None:
            system = table1_gain_system()
        if not isinstance(system, MamdaniSystem):
            raise SeacraneInputError(f"system: must be a MamdaniSystem, got {system!r}")
        if len(system.inputs) != 2:
            raise SeacraneInputError(
                f"system.inputs: FuzzyGainScheduler needs exactly 2 inputs, "
                f"got {len(system.inputs)}"
            )
        self._system = system
        self._names = tuple(v.name for v in system.inputs)
        parts_in = [_partition(v) for v in system.inputs]
        part_out = _partition(system.output)
        self._fast = (all(p is not None for p in parts_in) and part_out is not None
                      and len(system.output.sets) < FUZZY_SCRATCH)  # fmt: skip

        # Per input: (lo, hi, centres, widths) for partitions, else (lo, hi, sets-as-tuples).
        # Set indices below follow `orders[i]` (sorted by peak) for partitions.
        orders: list[tuple[int, ...]] = []
        self._in = []
        for var, part in zip(system.inputs, parts_in, strict=True):
            if self._fast:
                assert part is not None
                centres, order = part
                widths = tuple(c2 - c1 for c1, c2 in zip(centres[:-1], centres[1:], strict=True))
                self._in.append((centres[0], centres[-1], centres, widths))
            else:
                order = tuple(range(len(var.sets)))
                abc = tuple((st.a, st.b, st.c) for st in var.sets)
                self._in.append((var.lo, var.hi, abc, None))
            orders.append(order)

        if self._fast:
            assert part_out is not None
            out_centres, out_order = part_out
        else:
            out_order = tuple(range(len(system.output.sets)))
            out_centres = ()
        out_index = {system.output.sets[k].label: pos for pos, k in enumerate(out_order)}
        n_out = len(out_order)
        self._n_out = n_out
        self._d = out_centres
        self._dh = tuple(c2 - c1 for c1, c2 in zip(out_centres[:-1], out_centres[1:], strict=True))
        self._out_sets = tuple(
            (st.a, st.b, st.c) for st in (system.output.sets[k] for k in out_order)
        )

        # Rule table: flat list over (i, j); missing rules point to a dummy slot n_out.
        labels0 = [system.inputs[0].sets[k].label for k in orders[0]]
        labels1 = [system.inputs[1].sets[k].label for k in orders[1]]
        n2 = len(labels1)
        self._n2 = n2
        table = [n_out] * (len(labels0) * n2)
        for i, l0 in enumerate(labels0):
            for j, l1 in enumerate(labels1):
                cons = system.rules.get((l0, l1))
                if cons is not None:
                    table[i * n2 + j] = out_index[cons]
        self._table = tuple(table)
        self._w = np.zeros(FUZZY_SCRATCH)
        self._packed = self._pack() if self._fast else None

    @classmethod
    def from_table1(
        cls,
        s_range: tuple[float, float] = (-0.3, 0.3),
        s_dot_range: tuple[float, float] = (-2.0, 2.0),
        gain_range: tuple[float, float] = (10.0, 40.0),
    ) -> FuzzyGainScheduler:
        """Scheduler for `table1_gain_system` with the given universes (m/s, m/s², m/s²)."""
        return cls(table1_gain_system(s_range, s_dot_range, gain_range))

    def _pack(self) -> np.ndarray:
        _, _, cs0, hs0 = self._in[0]
        _, _, cs1, hs1 = self._in[1]
        n0, n1, n_out = len(cs0), len(cs1), self._n_out
        return np.array([n0, n1, n_out, *cs0, *hs0, *cs1, *hs1, *self._d, *self._dh,
                         *self._table], dtype=float)  # fmt: skip

    @property
    def packed(self) -> np.ndarray:
        """The tables of `fuzzy_gain` (a strong-partition system only)."""
        if self._packed is None:
            raise SeacraneInputError(
                "fuzzy: the compiled scheduler needs strong partitions with 2 to 15 output sets"
            )
        return self._packed

    @property
    def system(self) -> MamdaniSystem:
        """The `MamdaniSystem` this scheduler evaluates."""
        return self._system

    @property
    def is_fast(self) -> bool:
        """True when the closed-form strong-partition path is used."""
        return self._fast

    def __repr__(self) -> str:
        return f"FuzzyGainScheduler(inputs={self._names}, fast={self._fast})"

    def __call__(self, s: float, s_dot: float) -> float:
        """Gain ``k̂(s, s_dot)``.

        Parameters
        ----------
        s : float
            Sliding function, m/s (clipped to its universe).
        s_dot : float
            Rate of the sliding function, m/s² (clipped to its universe).

        Returns
        -------
        float
            Gain ``k̂`` in m/s² (exact centroid).
        """
        if not self._fast:
            return self._call_general(s, s_dot)
        try:
            s = float(s)
            s_dot = float(s_dot)
        except (TypeError, ValueError):
            self._reject(s, s_dot)
        if not (math.isfinite(s) and math.isfinite(s_dot)):
            self._reject(s, s_dot)

        k_hat = interpreted(fuzzy_gain)(s, s_dot, self._packed, 0, self._w, 0)
        if math.isnan(k_hat):
            raise SeacraneInputError("rules: no rule fires, the output fuzzy set is empty")
        return float(k_hat)

    def _reject(self, s: object, s_dot: object) -> NoReturn:
        for name, v in zip(self._names, (s, s_dot), strict=True):
            finite(name, v)  # type: ignore[arg-type]
        raise SeacraneInputError(f"{self._names}: must be finite numbers, got {(s, s_dot)!r}")

    def _call_general(self, s: float, s_dot: float) -> float:
        """Pure-Python path for variables that are not strong partitions."""
        try:
            s = float(s)
            s_dot = float(s_dot)
        except (TypeError, ValueError):
            self._reject(s, s_dot)
        if not (math.isfinite(s) and math.isfinite(s_dot)):
            self._reject(s, s_dot)
        mus = []
        for x, (lo, hi, abc, _) in zip((s, s_dot), self._in, strict=True):
            x = lo if x < lo else hi if x > hi else x
            mu = []
            for a, b, c in abc:
                if x < a or x > c:
                    mu.append(0.0)
                elif x <= b:
                    mu.append(1.0 if b == a else (x - a) / (b - a))
                else:
                    mu.append((c - x) / (c - b))
            mus.append(mu)
        W = [0.0] * (self._n_out + 1)
        n2 = self._n2
        t = self._table
        for i, ui in enumerate(mus[0]):
            if ui <= 0.0:
                continue
            for j, vj in enumerate(mus[1]):
                if vj <= 0.0:
                    continue
                k = t[i * n2 + j]
                w = ui if ui < vj else vj
                if w > W[k]:
                    W[k] = w
        area, moment = _clipped_moments(
            (a, b, c, W[k]) for k, (a, b, c) in enumerate(self._out_sets)
        )
        if area <= 0.0:
            raise SeacraneInputError("rules: no rule fires, the output fuzzy set is empty")
        return moment / area
