"""Statistics of a campaign: bootstrap intervals, paired differences, success probability.

* `bootstrap_ci`: bootstrap interval of a statistic (mean, median, a quantile) of one
  sample, seeded, by `scipy.stats.bootstrap`: BCa (bias-corrected and accelerated) by
  default for quantiles — the percentile interval of a q0.95 under-covers: 0.908 for a
  nominal 0.95 over 500 samples of 200 exponential values, against 0.934 for BCa
  (`tests/test_campaign_stats.py`) — and the percentile interval for the mean and median;
  NaN values (diverged or invalid runs) are left out and counted. BCa needs a jackknife
  (n evaluations of the statistic on n − 1 values), so above `BCA_MAX_N` values the
  percentile interval is used and the method string says so.
* `paired_difference`: the same for the mean of a − b over pairs (runs of two controllers on
  the same realisation, the campaign's pairing), resampling pairs together.
* `wilson_interval`, `clopper_pearson_interval`: confidence intervals of a success
  probability k/n (Wilson score; Clopper–Pearson exact, conservative), from
  `scipy.stats.binomtest(k, n).proportion_ci`.
* `summarise`: all of it for a campaign's runs, per controller and per controller pair.

Conventions: every reported metric is "lower is better" (bands, settling times, peak
sway, force, force variation), so "a better" means a < b. A run that did not complete
(status other than ``"ok"``) has NaN metrics: it is excluded from metric statistics (the
count is reported) and counts as a failure in the success probability.

The bootstrap draws its resamples from one `numpy.random.Generator` made from the given
seed; resampling is done in blocks of at most `BLOCK_ELEMENTS` indices, so memory stays
bounded for 10⁵ runs, and the result does not depend on the block size.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from seacrane.errors import SeacraneInputError

__all__ = [
    "BCA_MAX_N",
    "BLOCK_ELEMENTS",
    "Interval",
    "bootstrap_ci",
    "paired_difference",
    "wilson_interval",
    "clopper_pearson_interval",
    "summarise",
    "summary_markdown",
]

BLOCK_ELEMENTS = 4_000_000
"""Largest number of resample indices held at once (32 MB of int64)."""
BCA_MAX_N = 5000
"""Largest sample given a BCa interval (its jackknife costs n² values)."""


@dataclass(frozen=True)
class Interval:
    """A point estimate with a confidence interval.

    Attributes
    ----------
    estimate : float
        The statistic of the data (NaN when there is none).
    low, high : float
        Interval bounds at ``level``.
    n : int
        Number of values (or pairs) used.
    level : float
        Confidence level [-].
    method : str
        How the interval was computed.
    """

    estimate: float
    low: float
    high: float
    n: int
    level: float
    method: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (NaN → None)."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in asdict(self).items()}


def _check_level(level: float) -> float:
    if not 0.0 < level < 1.0:
        raise SeacraneInputError(f"confidence level: must be in (0, 1), got {level!r}")
    return float(level)


def _statistic(name: str | float) -> tuple[str, Callable[[np.ndarray, int], np.ndarray]]:
    if name == "mean":
        return "mean", lambda x, axis: np.mean(x, axis=axis)
    if name == "median":
        return "median", lambda x, axis: np.median(x, axis=axis)
    if isinstance(name, float | int) and not isinstance(name, bool) and 0.0 <= name <= 1.0:
        q = float(name)
        return f"q{q:g}", lambda x, axis: np.quantile(x, q, axis=axis)
    raise SeacraneInputError(
        f"statistic: must be 'mean', 'median' or a quantile in [0, 1], got {name!r}"
    )


def _rng(seed: int | np.random.Generator | None) -> np.random.Generator:
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def bootstrap_ci(
    values: Sequence[float] | np.ndarray,
    statistic: str | float = "mean",
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int | np.random.Generator | None = 0,
    method: str | None = None,
) -> Interval:
    """Bootstrap interval of ``statistic`` of ``values`` (NaN values left out), by
    `scipy.stats.bootstrap`.

    Parameters
    ----------
    values : array_like
        The sample (any unit; the interval has the same unit).
    statistic : {"mean", "median"} or float
        The statistic; a float q in [0, 1] is the q-quantile.
    n_boot : int
        Number of bootstrap resamples, >= 100.
    level : float
        Confidence level, in (0, 1).
    seed : int or Generator
        Seed of the resampling (the same seed gives the same interval).
    method : {"BCa", "percentile"}, optional
        Default: BCa for a quantile (up to `BCA_MAX_N` values), percentile otherwise.

    Returns
    -------
    Interval
        NaN estimate and bounds for an empty sample; the bounds equal the estimate for a
        single value (or values all equal).
    """
    from scipy.stats import bootstrap

    level = _check_level(level)
    if isinstance(n_boot, bool) or not isinstance(n_boot, int) or n_boot < 100:
        raise SeacraneInputError(f"bootstrap: n_boot must be an integer >= 100, got {n_boot!r}")
    if method not in (None, "BCa", "percentile"):
        raise SeacraneInputError(f"bootstrap: method must be 'BCa' or 'percentile', got "
                                 f"{method!r}")  # fmt: skip
    label, stat = _statistic(statistic)
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if method is None:
        method = "BCa" if label.startswith("q") else "percentile"
    note = ""
    if method == "BCa" and x.size > BCA_MAX_N:
        method, note = "percentile", f" (BCa above {BCA_MAX_N} values: too costly)"
    text = f"{method} bootstrap of the {label}, {n_boot} resamples{note}"
    if x.size == 0:
        return Interval(math.nan, math.nan, math.nan, 0, level, text)
    est = float(stat(x, 0))
    if x.size == 1 or np.all(x == x[0]):
        return Interval(est, est, est, int(x.size), level, text)
    rng = _rng(seed)
    batch = max(1, BLOCK_ELEMENTS // x.size)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # degenerate resamples: handled below
        res = bootstrap((x,), stat, n_resamples=n_boot, batch=batch, vectorized=True, axis=-1,
                        confidence_level=level, method=method, rng=rng)
    lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
    if method == "BCa" and not (math.isfinite(lo) and math.isfinite(hi)):
        # BCa undefined (e.g. the bootstrap distribution all on one side): percentile
        alpha = 1.0 - level
        lo, hi = (float(v) for v in np.quantile(res.bootstrap_distribution,
                                                  [alpha / 2.0, 1.0 - alpha / 2.0]))
        text = f"percentile bootstrap of the {label}, {n_boot} resamples (BCa undefined here)"
    return Interval(est, lo, hi, int(x.size), level, text)


def paired_difference(
    a: Sequence[float] | np.ndarray,
    b: Sequence[float] | np.ndarray,
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int | np.random.Generator | None = 0,
) -> tuple[Interval, float]:
    """Mean of a − b over the pairs where both are finite, with its paired bootstrap interval.

    Parameters
    ----------
    a, b : array_like
        Paired values (same realisation at the same index), same length.
    n_boot, level, seed
        As in `bootstrap_ci`.

    Returns
    -------
    (Interval, float)
        The mean difference and the share of pairs with a < b (NaN without pairs).
    """
    xa, xb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if xa.shape != xb.shape:
        raise SeacraneInputError(f"paired_difference: a and b must have the same length, got "
                                 f"{xa.size} and {xb.size}")
    both = np.isfinite(xa) & np.isfinite(xb)
    d = xa[both] - xb[both]
    iv = bootstrap_ci(d, "mean", n_boot, level, seed)
    iv = Interval(iv.estimate, iv.low, iv.high, iv.n, iv.level, f"paired {iv.method}")
    share = float(np.mean(d < 0.0)) if d.size else math.nan
    return iv, share


def _proportion_ci(k: int, n: int, level: float, method: str, name: str) -> tuple[float, float]:
    from scipy.stats import binomtest

    level = _check_level(level)
    if isinstance(k, bool) or isinstance(n, bool) or n < 0 or k < 0 or k > n:
        raise SeacraneInputError(f"{name}: need 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return 0.0, 1.0
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=level, method=method)
    return float(ci.low), float(ci.high)


def wilson_interval(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a success probability from ``k`` successes in ``n`` runs
    (`scipy.stats.binomtest`); (0, 1) for n = 0 (no information)."""
    return _proportion_ci(k, n, level, "wilson", "wilson_interval")


def clopper_pearson_interval(k: int, n: int, level: float = 0.95) -> tuple[float, float]:
    """Clopper–Pearson (exact binomial) interval of k/n (`scipy.stats.binomtest`); (0, 1)
    for n = 0."""
    return _proportion_ci(k, n, level, "exact", "clopper_pearson_interval")


def _success_interval(k: int, n: int, level: float, method: str) -> Interval:
    fn = wilson_interval if method == "wilson" else clopper_pearson_interval
    lo, hi = fn(k, n, level)
    return Interval(k / n if n else math.nan, lo, hi, n, level, method)


def summarise(
    rows: Mapping[str, np.ndarray],
    controllers: Sequence[str],
    metrics: Sequence[str],
    n_boot: int = 2000,
    level: float = 0.95,
    seed: int = 0,
    quantile: float = 0.95,
    success_method: str = "wilson",
) -> dict[str, Any]:
    """Per-controller statistics and pairwise paired differences of a campaign.

    Parameters
    ----------
    rows : mapping
        Columns, one entry per run: ``sample_id`` (int), ``controller`` (str),
        ``status`` (str), ``success`` (bool) and one float column per name in ``metrics``.
    controllers : sequence of str
        Controllers in the order to report (the first is the reference of the pairs).
    metrics : sequence of str
        Metrics to summarise.
    n_boot, level, seed
        Bootstrap settings (`bootstrap_ci`); each statistic uses its own child seed of
        ``seed``, so adding a metric does not change the others.
    quantile : float
        The upper quantile reported besides the mean, e.g. 0.95.
    success_method : {"wilson", "clopper-pearson"}
        Interval of the success probability.

    Returns
    -------
    dict
        ``{"controllers": {name: {...}}, "paired": [...]}``, JSON-ready.
    """
    if success_method not in ("wilson", "clopper-pearson"):
        raise SeacraneInputError(
            f"success_method: must be 'wilson' or 'clopper-pearson', got {success_method!r}"
        )
    ctl = np.asarray(rows["controller"]).astype(str)
    sample = np.asarray(rows["sample_id"], dtype=np.int64)
    status = np.asarray(rows["status"]).astype(str)
    success = np.asarray(rows["success"], dtype=bool)
    seeds = iter(np.random.SeedSequence(seed).spawn(4096))
    per: dict[str, Any] = {}
    by_sample: dict[str, dict[int, int]] = {}
    for name in controllers:
        m = ctl == name
        idx = np.flatnonzero(m)
        by_sample[name] = {int(s): int(i) for s, i in zip(sample[idx], idx, strict=True)}
        statuses, counts = np.unique(status[m], return_counts=True)
        entry: dict[str, Any] = {
            "runs": int(m.sum()),
            "status": {str(s): int(c) for s, c in zip(statuses, counts, strict=True)},
            "success": _success_interval(int(success[m].sum()), int(m.sum()), level,
                                         success_method).to_dict(),
            "metrics": {},
        }
        for metric in metrics:
            values = np.asarray(rows[metric], dtype=float)[m]
            entry["metrics"][metric] = {
                "mean": bootstrap_ci(values, "mean", n_boot, level,
                                     np.random.default_rng(next(seeds))).to_dict(),
                f"q{quantile:g}": bootstrap_ci(values, quantile, n_boot, level,
                                               np.random.default_rng(next(seeds))).to_dict(),
            }
        per[name] = entry
    paired = []
    for ia, a in enumerate(controllers):
        for b in controllers[ia + 1:]:
            common = sorted(set(by_sample[a]) & set(by_sample[b]))
            ia_idx = np.array([by_sample[a][s] for s in common], dtype=np.int64)
            ib_idx = np.array([by_sample[b][s] for s in common], dtype=np.int64)
            sa = success[ia_idx].astype(float) if common else np.empty(0)
            sb = success[ib_idx].astype(float) if common else np.empty(0)
            diff_success, _ = paired_difference(sa, sb, n_boot, level,
                                                np.random.default_rng(next(seeds)))
            entry = {"a": a, "b": b, "pairs": len(common),
                     "success_difference": diff_success.to_dict(), "metrics": {}}
            for metric in metrics:
                col = np.asarray(rows[metric], dtype=float)
                va = col[ia_idx] if common else np.empty(0)
                vb = col[ib_idx] if common else np.empty(0)
                iv, share = paired_difference(va, vb, n_boot, level,
                                              np.random.default_rng(next(seeds)))
                entry["metrics"][metric] = {"mean_difference": iv.to_dict(),
                                            "share_a_better": None if math.isnan(share)
                                            else share}
            paired.append(entry)
    return {"level": level, "n_boot": n_boot, "seed": seed, "quantile": quantile,
            "success_method": success_method, "controllers": per, "paired": paired}


def _fmt(iv: Mapping[str, Any], scale: float = 1.0) -> str:
    if iv["estimate"] is None:
        return "n/a"
    lo = "n/a" if iv["low"] is None else f"{iv['low'] * scale:.4g}"
    hi = "n/a" if iv["high"] is None else f"{iv['high'] * scale:.4g}"
    return f"{iv['estimate'] * scale:.4g} [{lo}, {hi}]"


def summary_markdown(summary: Mapping[str, Any], units: Mapping[str, str] | None = None,
                     criterion: str = "",
                     descriptions: Mapping[str, str] | None = None) -> str:  # fmt: skip
    """Markdown tables of a `summarise` result; each metric's heading gives its unit
    (``units``) and, after a colon, what it is (``descriptions``)."""
    units = units or {}
    descriptions = descriptions or {}
    level = 100 * summary["level"]
    q = summary["quantile"]
    ctls = summary["controllers"]
    metrics = list(next(iter(ctls.values()))["metrics"]) if ctls else []
    lines = [f"Success ({criterion or 'criterion'}): probability with its {level:g} % "
             f"{summary['success_method']} interval; metrics: mean (percentile bootstrap) "
             f"and {100 * q:g}th percentile (BCa bootstrap up to {BCA_MAX_N} runs) with "
             f"{level:g} % intervals ({summary['n_boot']} resamples, seed {summary['seed']}).",
             "",
             "| controller | runs | ok | diverged | invalid | error | P(success) |",
             "|---|---|---|---|---|---|---|"]
    for name, e in ctls.items():
        st = e["status"]
        lines.append(f"| {name} | {e['runs']} | {st.get('ok', 0)} | {st.get('diverged', 0)} | "
                     f"{st.get('invalid', 0)} | {st.get('error', 0)} | {_fmt(e['success'])} |")
    for metric in metrics:
        unit = f" [{units[metric]}]" if metric in units else ""
        what = f": {descriptions[metric]}" if metric in descriptions else ""
        lines += ["", f"**{metric}**{unit}{what}", "",
                  f"| controller | n | mean | {100 * q:g}th percentile |", "|---|---|---|---|"]
        for name, e in ctls.items():
            s = e["metrics"][metric]
            lines.append(f"| {name} | {s['mean']['n']} | {_fmt(s['mean'])} | "
                         f"{_fmt(s[f'q{q:g}'])} |")
    if summary["paired"]:
        lines += ["", "Paired differences a − b (same realisations; negative = a lower = "
                  "better):", "", "| a − b | pairs | ΔP(success) | "
                  + " | ".join(f"Δ mean {m}" for m in metrics) + " |",
                  "|---|---|---|" + "---|" * len(metrics)]
        for p in summary["paired"]:
            cells = [_fmt(p["metrics"][m]["mean_difference"]) for m in metrics]
            lines.append(f"| {p['a']} − {p['b']} | {p['pairs']} | "
                         f"{_fmt(p['success_difference'])} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
