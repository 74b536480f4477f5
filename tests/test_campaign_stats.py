"""Bootstrap intervals, paired differences and success-probability intervals."""

import math

import numpy as np
import pytest

import seacrane.campaign.stats as cs
from seacrane.campaign.stats import (
    bootstrap_ci,
    clopper_pearson_interval,
    paired_difference,
    summarise,
    summary_markdown,
    wilson_interval,
)
from seacrane.errors import SeacraneInputError


@pytest.mark.parametrize("k, n, lo, hi", [
    (5, 10, 0.2366, 0.7634),   # Wilson (1927) score interval, z = 1.96
    (0, 10, 0.0, 0.2775),
    (10, 10, 0.7225, 1.0),
    (81, 263, 0.2553, 0.3662),
])
def test_wilson_interval_reference_values(k, n, lo, hi):
    got = wilson_interval(k, n)
    assert got == pytest.approx((lo, hi), abs=1e-4)


@pytest.mark.parametrize("k, n, lo, hi", [
    (5, 10, 0.1871, 0.8129),   # Clopper & Pearson (1934), exact binomial
    (0, 10, 0.0, 0.3085),
    (10, 10, 0.6915, 1.0),
])
def test_clopper_pearson_reference_values(k, n, lo, hi):
    assert clopper_pearson_interval(k, n) == pytest.approx((lo, hi), abs=1e-4)


def test_success_intervals_edge_cases():
    assert wilson_interval(0, 0) == (0.0, 1.0)
    assert clopper_pearson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(SeacraneInputError, match="need 0 <= k <= n"):
        wilson_interval(3, 2)
    with pytest.raises(SeacraneInputError, match="confidence level"):
        wilson_interval(1, 2, level=1.5)
    # the exact interval contains the Wilson interval's estimate and is wider here
    lo_w, hi_w = wilson_interval(3, 20)
    lo_c, hi_c = clopper_pearson_interval(3, 20)
    assert lo_c < lo_w < 0.15 < hi_w < hi_c


def test_wilson_coverage_is_near_nominal():
    rng = np.random.default_rng(1)
    p, n = 0.8, 60
    k = rng.binomial(n, p, size=4000)
    cover = np.mean([lo <= p <= hi for lo, hi in (wilson_interval(int(x), n) for x in k)])
    assert 0.93 < cover < 0.97


def test_bootstrap_mean_interval_is_seeded_and_has_the_right_width():
    rng = np.random.default_rng(2)
    x = rng.normal(3.0, 2.0, size=400)
    a = bootstrap_ci(x, "mean", n_boot=2000, seed=7)
    b = bootstrap_ci(x, "mean", n_boot=2000, seed=7)
    assert a == b
    assert a.estimate == pytest.approx(np.mean(x)) and a.n == 400
    assert a.low < a.estimate < a.high
    width = 2 * 1.96 * np.std(x) / math.sqrt(400)
    assert (a.high - a.low) == pytest.approx(width, rel=0.15)
    assert bootstrap_ci(x, "mean", n_boot=2000, seed=8) != a


def test_bootstrap_does_not_depend_on_the_block_size(monkeypatch):
    x = np.random.default_rng(3).exponential(size=250)
    ref = bootstrap_ci(x, 0.95, n_boot=500, seed=11)
    monkeypatch.setattr(cs, "BLOCK_ELEMENTS", 1000)  # 4 resamples per block
    assert bootstrap_ci(x, 0.95, n_boot=500, seed=11) == ref
    assert ref.estimate == pytest.approx(np.quantile(x, 0.95))


def test_bootstrap_leaves_out_nan_and_handles_tiny_samples():
    iv = bootstrap_ci([1.0, math.nan, 3.0, math.nan], "mean", n_boot=200)
    assert iv.n == 2 and iv.estimate == 2.0 and 1.0 <= iv.low <= iv.high <= 3.0
    assert math.isnan(bootstrap_ci([math.nan], n_boot=200).estimate)
    one = bootstrap_ci([4.0], "median", n_boot=200)
    assert (one.estimate, one.low, one.high, one.n) == (4.0, 4.0, 4.0, 1)
    with pytest.raises(SeacraneInputError, match="n_boot"):
        bootstrap_ci([1.0, 2.0], n_boot=10)
    with pytest.raises(SeacraneInputError, match="statistic"):
        bootstrap_ci([1.0, 2.0], "mode")


def test_paired_difference_uses_the_pairing():
    rng = np.random.default_rng(4)
    base = rng.normal(0.0, 10.0, size=200)  # large between-realisation spread ...
    a = base + 0.1 + rng.normal(0.0, 0.01, size=200)  # ... small, consistent difference
    b = base
    iv, share = paired_difference(a, b, n_boot=1000, seed=1)
    assert iv.estimate == pytest.approx(0.1, abs=0.005)
    assert 0.09 < iv.low < iv.high < 0.11  # an unpaired comparison could not resolve this
    assert share == 0.0
    a2 = a.copy()
    a2[:10] = math.nan
    iv2, _ = paired_difference(a2, b, n_boot=1000, seed=1)
    assert iv2.n == 190
    with pytest.raises(SeacraneInputError, match="same length"):
        paired_difference([1.0], [1.0, 2.0])


def test_summarise_and_markdown():
    rng = np.random.default_rng(5)
    n = 50
    m_a = rng.uniform(0.0, 0.02, n)
    m_b = m_a + 0.005
    m_a[3] = math.nan
    rows = {
        "sample_id": np.tile(np.arange(n), 2),
        "controller": np.array(["a"] * n + ["b"] * n),
        "status": np.array(["ok"] * 3 + ["diverged"] + ["ok"] * (n - 4) + ["ok"] * n),
        "success": np.concatenate([np.nan_to_num(m_a, nan=1.0) <= 0.015, m_b <= 0.015]),
        "payload_band_m": np.concatenate([m_a, m_b]),
    }
    s = summarise(rows, ["a", "b"], ["payload_band_m"], n_boot=500, seed=3)
    a = s["controllers"]["a"]
    assert a["runs"] == 50 and a["status"] == {"diverged": 1, "ok": 49}
    assert a["metrics"]["payload_band_m"]["mean"]["n"] == 49
    assert a["success"]["estimate"] == pytest.approx(rows["success"][:n].mean())
    pair = s["paired"][0]
    assert (pair["a"], pair["b"], pair["pairs"]) == ("a", "b", 50)
    d = pair["metrics"]["payload_band_m"]
    assert d["mean_difference"]["estimate"] == pytest.approx(-0.005)
    assert d["share_a_better"] == 1.0 and d["mean_difference"]["n"] == 49
    assert summarise(rows, ["a", "b"], ["payload_band_m"], n_boot=500, seed=3) == s
    md = summary_markdown(s, {"payload_band_m": "m"}, "payload_band_m <= 0.015")
    assert "| a | 50 | 49 | 1 | 0 | 0 |" in md and "**payload_band_m** [m]" in md
    assert "| a − b | 50 |" in md


def test_bca_is_the_default_for_quantiles_and_covers_near_nominal():
    # synthetic data with a known q0.95: 500 samples of 200 exponential values; the
    # percentile interval under-covers a tail quantile, BCa (the default) is near nominal
    rng = np.random.default_rng(12)
    true = -math.log(0.05)
    cover = {"BCa": 0, "percentile": 0}
    reps = 500
    for _ in range(reps):
        x = rng.exponential(size=200)
        seed = int(rng.integers(2**31))
        for method in cover:
            iv = bootstrap_ci(x, 0.95, n_boot=1000, seed=seed,
                              method=None if method == "BCa" else method)
            cover[method] += iv.low <= true <= iv.high
    bca, pct = cover["BCa"] / reps, cover["percentile"] / reps
    assert 0.93 <= bca <= 0.97, cover
    assert pct < bca, cover
    assert bootstrap_ci(x, 0.95, n_boot=200).method.startswith("BCa")
    assert bootstrap_ci(x, "mean", n_boot=200).method.startswith("percentile")
    big = rng.exponential(size=cs.BCA_MAX_N + 1)
    assert "too costly" in bootstrap_ci(big, 0.95, n_boot=100).method


def test_truncated_normal_is_exact_far_in_the_tail():
    from scipy.stats import truncnorm

    from seacrane.campaign.spec import Distribution

    d = Distribution("normal", mean=0.0, std=1.0, low=10.0, high=12.0)
    rng = np.random.default_rng(3)
    draws = np.array([d.sample(rng) for _ in range(400)])
    # 10 to 12 sigma: the old inversion through ndtr collapsed every draw onto the bound
    assert np.all((draws > 10.0) & (draws < 12.0)) and np.unique(draws).size == 400
    mean = truncnorm.mean(10.0, 12.0)
    assert abs(draws.mean() - mean) < 4 * truncnorm.std(10.0, 12.0) / math.sqrt(400)
