"""Wave spectra for realistic sea states: JONSWAP and Pierson–Moskowitz (Bretschneider).

Every spectrum is a small frozen dataclass with a one-sided density
``density(omega)`` in m²·s over the angular frequency ω [rad/s], and the properties ``hs``
(significant wave height H_s [m]), ``tp`` (peak period T_p [s]) and ``peak_frequency``
(ω_p = 2π/T_p [rad/s]). Its zeroth moment is m0 = ∫ S dω = H_s²/16 (H_s = H_m0 = 4√m0).

Sources
-------
* DNV-RP-C205, *Environmental Conditions and Environmental Loads* (2010), sec. 3.5.5
  (Pierson–Moskowitz and JONSWAP spectra, the γ(H_s, T_p) rule and A_γ); also given
  in DNV-RP-H103 (2011).
* T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion Control*, Wiley 2011,
  ch. 8 (the modified PM / ITTC and JONSWAP spectra).
* ITTC, *Proceedings of the 15th International Towing Tank Conference*, 1978: the
  two-parameter (H_s, T_1) spectrum; T_1 = 0.772 T_p, T_z = 0.710 T_p.

See ``docs/sea.md`` for the formulas and the normalisation choice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np
from scipy.integrate import quad

from seacrane.errors import SeacraneInputError
from seacrane.validation import finite, positive

__all__ = [
    "WaveSpectrum",
    "PiersonMoskowitzSpectrum",
    "JonswapSpectrum",
    "dnv_peak_enhancement",
    "spectral_moment",
    "PM_T1_OVER_TP",
    "PM_TZ_OVER_TP",
]

PM_T1_OVER_TP = 1.0 / (1.25**0.25 * math.gamma(0.75))
"""Mean period over peak period of the PM spectrum, T_1/T_p = 1/(1.25^{1/4} Γ(3/4)) ≈ 0.7718
(exact for the spectral shape; ITTC 1978 and DNV-RP-C205 quote 0.772 / 0.7718)."""

PM_TZ_OVER_TP = 1.0 / (1.25 * math.pi) ** 0.25
"""Zero-crossing over peak period of the PM spectrum, T_z/T_p = (1.25 π)^{-1/4} ≈ 0.7104
(exact for the spectral shape; ITTC 1978 and DNV-RP-C205 quote 0.710 / 0.7104)."""


@runtime_checkable
class WaveSpectrum(Protocol):
    """A one-sided wave spectrum S(ω) [m²·s] over angular frequency ω [rad/s]."""

    @property
    def hs(self) -> float:
        """Significant wave height H_s = 4√m0 [m]."""
        ...

    @property
    def tp(self) -> float:
        """Peak period T_p [s]."""
        ...

    @property
    def peak_frequency(self) -> float:
        """Peak angular frequency ω_p = 2π/T_p [rad/s]."""
        ...

    def density(self, omega: float | np.ndarray) -> float | np.ndarray:
        """Spectral density S(ω) [m²·s] at ``omega`` [rad/s]."""
        ...


def _pm_shape(omega: float | np.ndarray, hs: float, wp: float) -> np.ndarray:
    """Modified PM density (5/16) H_s² ω_p⁴ ω⁻⁵ exp(−1.25 (ω_p/ω)⁴) [m²·s]; 0 for ω <= 0."""
    w = np.asarray(omega, dtype=float)
    if not np.all(np.isfinite(w)):
        raise SeacraneInputError("sea.omega: must be finite rad/s, got a non-finite frequency")
    out = np.zeros_like(w)
    pos = w > 0.0
    # below 0.05 ω_p the density is < exp(-1.25·1.6e5) = 0 in double precision
    ok = pos & (w > 0.05 * wp)
    x = w[ok] / wp
    out[ok] = (5.0 / 16.0) * hs * hs / wp * x**-5 * np.exp(-1.25 * x**-4)
    return out


def _scalar_or_array(omega: float | np.ndarray, values: np.ndarray) -> float | np.ndarray:
    return float(values) if np.ndim(omega) == 0 else values


@dataclass(frozen=True)
class PiersonMoskowitzSpectrum:
    """Modified Pierson–Moskowitz spectrum (Bretschneider / modified ITTC) in H_s, T_p.

    S(ω) = (5/16) H_s² ω_p⁴ ω⁻⁵ exp(−(5/4)(ω/ω_p)⁻⁴),  ω_p = 2π/T_p
    (DNV-RP-C205 2010, sec. 3.5.5; Fossen 2011, ch. 8). Its zeroth moment is exactly
    H_s²/16. The ITTC 1978 form in (H_s, T_1) and the form in (H_s, T_z) are the same
    spectrum: build them with `from_t1` and `from_tz`.

    Parameters
    ----------
    hs : float
        Significant wave height H_s [m], > 0.
    tp : float
        Peak period T_p [s], > 0.
    """

    hs: float
    tp: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "hs", positive("sea.hs", self.hs, "m"))
        object.__setattr__(self, "tp", positive("sea.tp", self.tp, "s"))

    @classmethod
    def from_t1(cls, hs: float, t1: float) -> PiersonMoskowitzSpectrum:
        """Build from H_s [m] and the mean period T_1 = 2π m0/m1 [s] (ITTC 1978).

        T_p = T_1 / 0.7718 (`PM_T1_OVER_TP`).
        """
        return cls(hs=hs, tp=positive("sea.t1", t1, "s") / PM_T1_OVER_TP)

    @classmethod
    def from_tz(cls, hs: float, tz: float) -> PiersonMoskowitzSpectrum:
        """Build from H_s [m] and the zero-crossing period T_z = 2π√(m0/m2) [s].

        T_p = T_z / 0.7104 (`PM_TZ_OVER_TP`).
        """
        return cls(hs=hs, tp=positive("sea.tz", tz, "s") / PM_TZ_OVER_TP)

    @property
    def peak_frequency(self) -> float:
        """Peak angular frequency ω_p = 2π/T_p [rad/s]."""
        return 2.0 * math.pi / self.tp

    @property
    def t1(self) -> float:
        """Mean period T_1 = 2π m0/m1 [s]."""
        return PM_T1_OVER_TP * self.tp

    @property
    def tz(self) -> float:
        """Mean zero-crossing period T_z = 2π√(m0/m2) [s]."""
        return PM_TZ_OVER_TP * self.tp

    def density(self, omega: float | np.ndarray) -> float | np.ndarray:
        """Spectral density S(ω) [m²·s] at ``omega`` [rad/s] (0 for ω <= 0)."""
        return _scalar_or_array(omega, _pm_shape(omega, self.hs, self.peak_frequency))


def dnv_peak_enhancement(hs: float, tp: float) -> float:
    """Peak-enhancement factor γ(H_s, T_p) of DNV-RP-C205 (2010), sec. 3.5.5.

    With φ = T_p/√H_s (T_p in s, H_s in m):
    γ = 5 for φ <= 3.6, γ = exp(5.75 − 1.15 φ) for 3.6 < φ < 5, γ = 1 for φ >= 5.

    Parameters
    ----------
    hs : float
        Significant wave height [m], > 0.
    tp : float
        Peak period [s], > 0.

    Returns
    -------
    float
        γ [-], in [1, 5].
    """
    phi = positive("sea.tp", tp, "s") / math.sqrt(positive("sea.hs", hs, "m"))
    if phi <= 3.6:
        return 5.0
    if phi < 5.0:
        return math.exp(5.75 - 1.15 * phi)
    return 1.0


_NORMALISATIONS = ("numeric", "dnv")


@dataclass(frozen=True)
class JonswapSpectrum:
    """JONSWAP spectrum in H_s, T_p (DNV-RP-C205 2010, sec. 3.5.5; Fossen 2011, ch. 8).

    S(ω) = A · S_PM(ω) · γ^{exp(−(ω − ω_p)² / (2 σ² ω_p²))},
    σ = σ_a = 0.07 for ω <= ω_p and σ = σ_b = 0.09 for ω > ω_p, S_PM the modified PM
    spectrum with the same H_s, T_p.

    Normalisation ``A``:

    * ``"numeric"`` (default): A = 1/I(γ, σ_a, σ_b) with
      I = ∫ S_PM γ^r dω / (H_s²/16) computed by adaptive quadrature, so that
      ∫ S dω = H_s²/16 holds to quadrature accuracy (~1e-10) for every γ. γ = 1 gives A = 1
      exactly, i.e. the PM spectrum bit for bit.
    * ``"dnv"``: A_γ = 1 − 0.287 ln γ (DNV-RP-C205), the published approximation;
      its m0 deviates from H_s²/16 by up to about 1–2 % (see ``docs/sea.md``).

    Parameters
    ----------
    hs : float
        Significant wave height H_s [m], > 0.
    tp : float
        Peak period T_p [s], > 0.
    gamma : float or None
        Peak-enhancement factor γ [-], >= 1; None applies the DNV rule
        `dnv_peak_enhancement` (γ from T_p/√H_s); the attribute then holds that value.
    sigma_a, sigma_b : float
        Spectral width parameters below / above the peak [-], > 0.
    normalisation : {"numeric", "dnv"}
        How A is chosen (see above).
    """

    hs: float
    tp: float
    gamma: float | None = None
    sigma_a: float = 0.07
    sigma_b: float = 0.09
    normalisation: str = "numeric"
    _scale: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "hs", positive("sea.hs", self.hs, "m"))
        object.__setattr__(self, "tp", positive("sea.tp", self.tp, "s"))
        if self.gamma is None:
            gamma = dnv_peak_enhancement(self.hs, self.tp)
        else:
            gamma = finite("sea.gamma", self.gamma)
            if gamma < 1.0:
                raise SeacraneInputError(f"sea.gamma: must be >= 1, got {self.gamma!r}")
        object.__setattr__(self, "gamma", gamma)
        object.__setattr__(self, "sigma_a", positive("sea.sigma_a", self.sigma_a))
        object.__setattr__(self, "sigma_b", positive("sea.sigma_b", self.sigma_b))
        if self.normalisation not in _NORMALISATIONS:
            raise SeacraneInputError(
                f"sea.normalisation: must be one of {', '.join(_NORMALISATIONS)}, "
                f"got {self.normalisation!r}"
            )
        if gamma == 1.0:
            scale = 1.0
        elif self.normalisation == "dnv":
            scale = 1.0 - 0.287 * math.log(gamma)
        else:
            scale = 1.0 / _enhancement_integral(gamma, self.sigma_a, self.sigma_b)
        object.__setattr__(self, "_scale", scale)

    @property
    def peak_frequency(self) -> float:
        """Peak angular frequency ω_p = 2π/T_p [rad/s]."""
        return 2.0 * math.pi / self.tp

    @property
    def normalisation_factor(self) -> float:
        """The factor A applied to S_PM·γ^r [-]."""
        return self._scale

    def density(self, omega: float | np.ndarray) -> float | np.ndarray:
        """Spectral density S(ω) [m²·s] at ``omega`` [rad/s] (0 for ω <= 0)."""
        wp = self.peak_frequency
        w = np.asarray(omega, dtype=float)
        s_pm = _pm_shape(w, self.hs, wp)
        sigma = np.where(w <= wp, self.sigma_a, self.sigma_b)
        r = np.exp(-0.5 * ((w - wp) / (sigma * wp)) ** 2)
        values = self._scale * s_pm * np.power(self.gamma, r)
        return _scalar_or_array(omega, values)


def _enhancement_integral(gamma: float, sigma_a: float, sigma_b: float) -> float:
    """I(γ) = ∫ S_PM γ^r dω / m0_PM, evaluated in the PM probability variable.

    S_PM dω / m0 = dF with F(x) = exp(−1.25 x⁻⁴), x = ω/ω_p, so I = ∫_0^1 γ^{r(x(p))} dp with
    x(p) = (1.25 / ln(1/p))^{1/4}: a bounded integrand on a finite interval, with its kink
    (σ_a → σ_b) at p = exp(−1.25).
    """

    def integrand(p: float) -> float:
        if p <= 0.0:
            return 1.0
        if p >= 1.0:
            return 1.0
        x = (1.25 / -math.log(p)) ** 0.25
        sigma = sigma_a if x <= 1.0 else sigma_b
        return gamma ** math.exp(-0.5 * ((x - 1.0) / sigma) ** 2)

    p_peak = math.exp(-1.25)
    lo, _ = quad(integrand, 0.0, p_peak, epsabs=0.0, epsrel=1e-12, limit=200)
    hi, _ = quad(integrand, p_peak, 1.0, epsabs=0.0, epsrel=1e-12, limit=200)
    return lo + hi


def spectral_moment(
    spectrum: WaveSpectrum,
    order: int = 0,
    omega_min: float = 0.0,
    omega_max: float | None = None,
) -> float:
    """Spectral moment m_n = ∫ ω^n S(ω) dω over [``omega_min``, ``omega_max``] [m²·s^-n].

    Parameters
    ----------
    spectrum : WaveSpectrum
        The spectrum.
    order : int
        Moment order n, 0 <= n <= 3 (the PM tail ω⁻⁵ makes m_4 diverge).
    omega_min, omega_max : float
        Integration bounds [rad/s]; ``omega_max=None`` integrates to 60 ω_p (the PM tail
        beyond holds < 1e-7 of m0).

    Returns
    -------
    float
        m_n by adaptive quadrature (breakpoint at ω_p).
    """
    if order not in (0, 1, 2, 3):
        raise SeacraneInputError(f"sea.order: must be 0, 1, 2 or 3, got {order!r}")
    wp = spectrum.peak_frequency
    hi = 60.0 * wp if omega_max is None else finite("sea.omega_max", omega_max, "rad/s")
    lo = max(finite("sea.omega_min", omega_min, "rad/s"), 0.0)
    if hi <= lo:
        return 0.0

    def f(w: float) -> float:
        return w**order * float(spectrum.density(w))

    pts = [p for p in (0.5 * wp, wp, 2.0 * wp) if lo < p < hi]
    value, _ = quad(f, lo, hi, points=pts or None, limit=400, epsabs=0.0, epsrel=1e-10)
    return value
