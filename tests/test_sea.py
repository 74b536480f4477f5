"""Wave spectra: normalisation, peak, PM/JONSWAP identity, DNV γ rule, validation."""

import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

from seacrane.errors import SeacraneInputError
from seacrane.plant.sea import (
    PM_T1_OVER_TP,
    PM_TZ_OVER_TP,
    JonswapSpectrum,
    PiersonMoskowitzSpectrum,
    WaveSpectrum,
    dnv_peak_enhancement,
    spectral_moment,
)


def _m0_on_grid(spectrum, n=400_001):
    """∫ S dω by the trapezoid rule on a fine grid to 80 ω_p (independent of `quad`)."""
    wp = spectrum.peak_frequency
    w = np.linspace(1e-6, 80.0 * wp, n)
    return trapezoid(spectrum.density(w), w)


SPECTRA = [
    PiersonMoskowitzSpectrum(hs=2.0, tp=8.0),
    PiersonMoskowitzSpectrum(hs=6.5, tp=13.0),
    JonswapSpectrum(hs=2.0, tp=8.0, gamma=1.0),
    JonswapSpectrum(hs=2.0, tp=8.0, gamma=2.0),
    JonswapSpectrum(hs=3.0, tp=10.0, gamma=3.3),
    JonswapSpectrum(hs=4.0, tp=7.0, gamma=5.0),
    JonswapSpectrum(hs=1.0, tp=4.0, gamma=7.0),
    JonswapSpectrum(hs=4.0, tp=9.0),  # DNV γ(Hs, Tp) = 1.78
]


@pytest.mark.parametrize("spectrum", SPECTRA, ids=repr)
def test_zeroth_moment_is_hs_squared_over_16(spectrum):
    ratio = _m0_on_grid(spectrum) / (spectrum.hs**2 / 16.0)
    assert abs(ratio - 1.0) < 0.01
    # and the adaptive-quadrature moment agrees much more tightly
    assert spectral_moment(spectrum) / (spectrum.hs**2 / 16.0) == pytest.approx(1.0, abs=1e-5)


@pytest.mark.parametrize("gamma", [1.5, 2.0, 3.3, 5.0])
def test_dnv_normalisation_is_the_published_approximation(gamma):
    spectrum = JonswapSpectrum(hs=2.0, tp=8.0, gamma=gamma, normalisation="dnv")
    assert spectrum.normalisation_factor == pytest.approx(1.0 - 0.287 * math.log(gamma))
    # A_γ = 1 − 0.287 ln γ keeps m0 within 1 % of Hs²/16 for 1 <= γ <= 5
    assert abs(_m0_on_grid(spectrum) / 0.25 - 1.0) < 0.01


@pytest.mark.parametrize("spectrum", SPECTRA, ids=repr)
def test_peak_is_at_two_pi_over_tp(spectrum):
    wp = 2.0 * math.pi / spectrum.tp
    assert spectrum.peak_frequency == pytest.approx(wp)
    w = np.linspace(0.5 * wp, 2.0 * wp, 150_001)
    step = w[1] - w[0]
    assert abs(w[np.argmax(spectrum.density(w))] - wp) <= step


def test_jonswap_with_gamma_one_is_pierson_moskowitz():
    w = np.linspace(0.01, 6.0, 5001)
    for hs, tp in [(2.0, 8.0), (0.3, 3.0), (12.0, 17.0)]:
        pm = PiersonMoskowitzSpectrum(hs, tp).density(w)
        js = JonswapSpectrum(hs, tp, gamma=1.0).density(w)
        np.testing.assert_allclose(js, pm, rtol=1e-12, atol=0.0)


def test_jonswap_peak_is_gamma_times_pm_peak_over_normalisation():
    pm = PiersonMoskowitzSpectrum(3.0, 10.0)
    js = JonswapSpectrum(3.0, 10.0, gamma=3.3)
    wp = pm.peak_frequency
    assert js.density(wp) == pytest.approx(3.3 * js.normalisation_factor * pm.density(wp))
    assert js.density(wp) > 2.0 * pm.density(wp)


@pytest.mark.parametrize(
    ("hs", "tp", "expected"),
    [
        (4.0, 6.0, 5.0),  # Tp/√Hs = 3.0
        (4.0, 7.2, 5.0),  # = 3.6, boundary of the first branch
        (4.0, 8.4, math.exp(5.75 - 1.15 * 4.2)),  # = 4.2
        (1.0, 4.9, math.exp(5.75 - 1.15 * 4.9)),
        (4.0, 10.0, 1.0),  # = 5.0
        (1.0, 12.0, 1.0),  # = 12
    ],
)
def test_dnv_gamma_branches(hs, tp, expected):
    assert dnv_peak_enhancement(hs, tp) == pytest.approx(expected, rel=1e-12)
    assert JonswapSpectrum(hs, tp).gamma == pytest.approx(expected, rel=1e-12)


def test_dnv_gamma_is_continuous_at_the_branch_limits():
    for phi in (3.6, 5.0):
        lo = dnv_peak_enhancement(1.0, phi - 1e-9)
        hi = dnv_peak_enhancement(1.0, phi + 1e-9)
        assert lo == pytest.approx(hi, rel=1e-3)


def test_pm_period_ratios_and_ittc_forms():
    assert PM_T1_OVER_TP == pytest.approx(0.7718, abs=1e-4)
    assert PM_TZ_OVER_TP == pytest.approx(0.7104, abs=1e-4)
    s = PiersonMoskowitzSpectrum.from_t1(hs=3.0, t1=7.0)
    assert s.t1 == pytest.approx(7.0)
    m0, m1 = spectral_moment(s, 0), spectral_moment(s, 1, omega_max=2000 * s.peak_frequency)
    assert 2 * math.pi * m0 / m1 == pytest.approx(7.0, rel=1e-4)
    # ITTC 1978: S = 173 Hs² T1⁻⁴ ω⁻⁵ exp(−691 T1⁻⁴ ω⁻⁴); the published constants are the
    # exact 172.79 and 691.17 rounded, so compare to the rounding at and above the peak
    w = np.linspace(0.8 * s.peak_frequency, 3.0, 50)
    ittc = 173.0 * 9.0 / 7.0**4 / w**5 * np.exp(-691.0 / 7.0**4 / w**4)
    np.testing.assert_allclose(s.density(w), ittc, rtol=2e-3)
    z = PiersonMoskowitzSpectrum.from_tz(hs=3.0, tz=6.0)
    m2 = spectral_moment(z, 2, omega_max=4000 * z.peak_frequency)
    assert 2 * math.pi * math.sqrt(spectral_moment(z, 0) / m2) == pytest.approx(6.0, rel=1e-3)
    # ITTC in Tz (Fossen 2011, ch. 8): S = 4π³Hs²/(Tz⁴ω⁵) exp(−16π³/(Tz⁴ω⁴))
    fossen = 4 * math.pi**3 * 9.0 / (6.0**4 * w**5) * np.exp(-16 * math.pi**3 / (6.0**4 * w**4))
    np.testing.assert_allclose(z.density(w), fossen, rtol=1e-12)


def test_density_shapes_and_non_positive_frequencies():
    s = JonswapSpectrum(2.0, 8.0, gamma=3.3)
    assert isinstance(s, WaveSpectrum)
    assert isinstance(s.density(0.8), float)
    assert s.density(np.zeros((2, 3))).shape == (2, 3)
    assert s.density(0.0) == 0.0 and s.density(-1.0) == 0.0
    assert np.all(np.isfinite(s.density(np.array([1e-300, 1e-3, 1e3]))))


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: JonswapSpectrum(hs=-1.0, tp=8.0), "sea.hs"),
        (lambda: JonswapSpectrum(hs=0.0, tp=8.0), "sea.hs"),
        (lambda: JonswapSpectrum(hs=2.0, tp=0.0), "sea.tp"),
        (lambda: JonswapSpectrum(hs=2.0, tp=-3.0), "sea.tp"),
        (lambda: JonswapSpectrum(hs=2.0, tp=8.0, gamma=0.9), "sea.gamma"),
        (lambda: JonswapSpectrum(hs=2.0, tp=8.0, gamma=float("nan")), "sea.gamma"),
        (lambda: JonswapSpectrum(hs=2.0, tp=8.0, normalisation="x"), "sea.normalisation"),
        (lambda: PiersonMoskowitzSpectrum(hs=float("nan"), tp=8.0), "sea.hs"),
        (lambda: PiersonMoskowitzSpectrum(hs=2.0, tp=-8.0), "sea.tp"),
        (lambda: PiersonMoskowitzSpectrum.from_t1(hs=2.0, t1=0.0), "sea.t1"),
        (lambda: PiersonMoskowitzSpectrum.from_tz(hs=2.0, tz=-1.0), "sea.tz"),
    ],
)
def test_bad_parameters_name_the_field(build, field):
    with pytest.raises(SeacraneInputError) as info:
        build()
    message = str(info.value)
    assert message.startswith(f"{field}: must be")
    assert "got" in message and "\n" not in message


def test_error_message_names_range_and_unit():
    with pytest.raises(SeacraneInputError, match=r"^sea\.hs: must be > 0 m, got -1\.0$"):
        PiersonMoskowitzSpectrum(hs=-1.0, tp=8.0)
    with pytest.raises(SeacraneInputError, match=r"^sea\.gamma: must be >= 1, got 0\.5$"):
        JonswapSpectrum(hs=1.0, tp=8.0, gamma=0.5)


def test_docs_dnv_normalisation_figures():
    """docs/sea.md lists m0 of the DNV-normalised JONSWAP over H_s²/16 per γ; recomputed."""
    from pathlib import Path

    doc = " ".join((Path(__file__).resolve().parents[1] / "docs" / "sea.md").read_text(
        encoding="utf-8").split())  # fmt: skip
    ratio = {g: spectral_moment(JonswapSpectrum(hs=2.0, tp=8.0, gamma=g, normalisation="dnv"))
             / 0.25 for g in (1.5, 2.0, 3.3, 5.0, 7.0, 10.0)}  # fmt: skip
    expected = (f"{ratio[1.5]:.4f} (γ = 1.5), {ratio[2.0]:.4f} (2), {ratio[3.3]:.4f} (3.3), "
                f"{ratio[5.0]:.4f} (5), {ratio[7.0]:.4f} (7), {ratio[10.0]:.3f} (10)")
    assert expected in doc, expected
