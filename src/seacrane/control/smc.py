"""Sliding mode (SMC) and fuzzy sliding mode (FSMC) trolley controllers (paper Sec. 3.3).

The controller sees only what a rig measures (`Measurement`): the trolley encoder y, the rope
encoder θ* (rope angle relative to the trolley, θ = θ* + φ, Sec. 3.3) and a roll
measurement. Each sample it

1. filters the roll with the Kalman filter of eqs. (5)–(8) and predicts it
   ``prediction_steps`` samples ahead;
2. builds the trolley reference (y_d, ẏ_d, ÿ_d) from eq. (4) with the predicted roll (or the
   constant Y_d without compensation);
3. estimates ẏ and θ̇ by backward differences of the encoder samples (θ̇ = Δθ*/T_s + φ̂̇),
   optionally low-passed;
4. forms the sliding function s = ė_y + k1·e_y − k2·θ (eq. 11), and ṡ by a backward
   difference;
5. chooses the switching gain κ (eq. 13): K outside the boundary layer |s| > ε, the fuzzy
   k̂(s, ṡ) of Table 1 inside (FSMC), or K everywhere (SMC);
6. applies u = M(q)[η − κ·σ(s)] + W(q, q̇) with η = ÿ_d − k1·ė_y + k2·θ̇ (eq. 12), where
   σ is sgn or sat(s, λ) (eq. 25) and M = m11, W = w11 (eq. 9) come from the controller's own
   nominal model (the unmeasured δ, ψ, z̈ are taken as zero).

Units: s in m/s, ṡ in m/s², κ and K in m/s², k1 in 1/s, k2 in m/(s·rad), ε and λ in m/s.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.fuzzy import FuzzyGainScheduler, table1_gain_system
from seacrane.control.measurement import Measurement, NominalModel, ProcessingController
from seacrane.errors import SeacraneInputError
from seacrane.plant.model import reduced_trolley_dynamics
from seacrane.validation import finite, non_negative, positive

__all__ = [
    "Switching",
    "switching_function",
    "sliding_function",
    "control_force",
    "SlidingModeParameters",
    "ControlOutput",
    "SlidingModeController",
]


class Switching(enum.Enum):
    """Discontinuous term σ(s) of the control law."""

    SIGN = "sign"
    """sgn(s), eq. (12)."""
    SATURATION = "sat"
    """sat(s, λ), eq. (25)."""


def switching_function(s: float, kind: Switching, width: float) -> float:
    """σ(s): sgn(s), or sat(s, λ) = s/λ for |s| ≤ λ and sgn(s) beyond (eq. 25).

    Parameters
    ----------
    s : float
        Sliding function [m/s].
    kind : Switching
        Which discontinuity.
    width : float
        λ [m/s] (ignored for `Switching.SIGN`).
    """
    if kind is Switching.SATURATION:
        r = s / width
        return 1.0 if r > 1.0 else (-1.0 if r < -1.0 else r)
    return 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)


def sliding_function(
    params: SlidingModeParameters, trolley_error: float, trolley_error_dot: float, theta: float
) -> float:
    """s = ė_y + k1·e_y − k2·θ (eq. 11) [m/s] for e_y [m], ė_y [m/s], θ [rad]."""
    return trolley_error_dot + params.k1 * trolley_error - params.k2 * theta


def control_force(
    params: SlidingModeParameters,
    nominal: NominalModel,
    kappa: float,
    reference: tuple[float, float, float],
    y: float,
    y_dot: float,
    theta: float,
    theta_dot: float,
    roll: float,
    roll_dot: float,
    roll_ddot: float,
) -> float:
    """The control law u = m11·(η − κ·σ(s)) + w11 of eq. (12) [N] (pure function).

    Parameters
    ----------
    params : SlidingModeParameters
        k1, k2, switching function and λ.
    nominal : NominalModel
        The controller's crane model for m11, w11 (δ, ψ, z̈, l̇ taken as zero).
    kappa : float
        Switching gain κ [m/s²].
    reference : tuple of float
        (y_d [m], ẏ_d [m/s], ÿ_d [m/s²]).
    y, y_dot : float
        Trolley position [m] and velocity [m/s] (estimates).
    theta, theta_dot : float
        Absolute sway [rad] and its rate [rad/s] (estimates).
    roll, roll_dot, roll_ddot : float
        Roll estimate φ̂ [rad], φ̂̇ [rad/s], φ̂̈ [rad/s²].
    """
    yd, yd_dot, yd_ddot = reference
    e, e_dot = y - yd, y_dot - yd_dot
    s = sliding_function(params, e, e_dot, theta)
    sigma = switching_function(s, params.switching, params.saturation_width)
    eta = yd_ddot - params.k1 * e_dot + params.k2 * theta_dot
    crane = nominal.crane
    m11, w11 = reduced_trolley_dynamics(
        y, theta, 0.0, y_dot, theta_dot, 0.0,
        0.0, roll, roll_dot, roll_ddot, 0.0, 0.0, 0.0,
        nominal.rope_length, 0.0, 0.0,
        crane.trolley_mass, crane.payload_mass, crane.gravity,
        crane.crane_height, crane.gantry_position,
    )  # fmt: skip
    return m11 * (eta - kappa * sigma) + w11


@dataclass(frozen=True)
class SlidingModeParameters:
    """Tuning of the (fuzzy) sliding mode controller; defaults are the paper's Sec. 4.1.

    Parameters
    ----------
    k1 : float
        Trolley-error weight of the sliding surface [1/s], > 0.
    k2 : float
        Sway weight of the sliding surface [m/(s·rad)], > 0.
    switching_gain : float
        K, the gain outside the boundary layer (and everywhere for SMC) [m/s²], > 0.
    boundary_layer : float
        ε, half-width of the layer in which the fuzzy gain acts [m/s], > 0.
    fuzzy : bool
        True: FSMC (eq. 13 with the Table-1 gain); False: SMC with constant K.
    switching : Switching
        sgn (eq. 12) or sat (eq. 25).
    saturation_width : float
        λ of sat(s, λ) [m/s], > 0.
    roll_compensation : bool
        Use eq. (4) for the trolley reference; False gives y_d = Y_d.
    velocity_filter_tau : float
        Time constant of the first-order low-pass on the differenced velocities [s], >= 0
        (0 = plain backward difference).
    sliding_rate_filter_tau : float
        Same for ṡ [s], >= 0.
    sliding_range, sliding_rate_range, fuzzy_gain_range : tuple of float
        Universes of s [m/s], ṡ [m/s²] and k̂ [m/s²] for the fuzzy sets (Sec. 3.4).
    """

    k1: float = 1.83
    k2: float = 2.5
    switching_gain: float = 45.0
    boundary_layer: float = 0.3
    fuzzy: bool = True
    switching: Switching = Switching.SATURATION
    saturation_width: float = 0.5
    roll_compensation: bool = True
    velocity_filter_tau: float = 0.0
    sliding_rate_filter_tau: float = 0.0
    sliding_range: tuple[float, float] = (-0.3, 0.3)
    sliding_rate_range: tuple[float, float] = (-2.0, 2.0)
    fuzzy_gain_range: tuple[float, float] = (10.0, 40.0)

    def __post_init__(self) -> None:
        positive("controller.k1", self.k1, "1/s")
        positive("controller.k2", self.k2, "m/(s rad)")
        positive("controller.switching_gain", self.switching_gain, "m/s^2")
        positive("controller.boundary_layer", self.boundary_layer, "m/s")
        positive("controller.saturation_width", self.saturation_width, "m/s")
        non_negative("controller.velocity_filter_tau", self.velocity_filter_tau, "s")
        non_negative("controller.sliding_rate_filter_tau", self.sliding_rate_filter_tau, "s")
        if not isinstance(self.switching, Switching):
            try:
                object.__setattr__(self, "switching", Switching(self.switching))
            except ValueError:
                raise SeacraneInputError(
                    f"controller.switching: must be one of "
                    f"{', '.join(repr(s.value) for s in Switching)}, got {self.switching!r}"
                ) from None
        for name in ("sliding_range", "sliding_rate_range", "fuzzy_gain_range"):
            lo, hi = _pair(f"controller.{name}", getattr(self, name))
            object.__setattr__(self, name, (lo, hi))


def _pair(name: str, value: object) -> tuple[float, float]:
    try:
        lo, hi = value  # type: ignore[misc]
    except (TypeError, ValueError):
        raise SeacraneInputError(f"{name}: must be a pair [low, high], got {value!r}") from None
    lo, hi = finite(f"{name}[0]", lo), finite(f"{name}[1]", hi)
    if not lo < hi:
        raise SeacraneInputError(f"{name}: low must be < high, got [{lo:g}, {hi:g}]")
    return lo, hi


@dataclass(frozen=True)
class ControlOutput:
    """The force command and the controller's internals at one sample.

    Attributes
    ----------
    force : float
        Commanded trolley force f_y [N].
    sliding, sliding_dot : float
        s [m/s] and its estimated rate ṡ [m/s²].
    gain : float
        κ [m/s²].
    trolley_y_ref, trolley_y_ref_dot, trolley_y_ref_ddot : float
        y_d [m], ẏ_d [m/s], ÿ_d [m/s²].
    roll_hat : float
        Filtered roll estimate φ̂ [rad].
    sway_theta_hat : float
        Absolute sway estimate θ* + φ̂ [rad].
    """

    force: float
    sliding: float
    sliding_dot: float
    gain: float
    trolley_y_ref: float
    trolley_y_ref_dot: float
    trolley_y_ref_ddot: float
    roll_hat: float
    sway_theta_hat: float


class SlidingModeController(ProcessingController):
    """SMC / FSMC trolley controller with Kalman roll prediction and eq. (4) compensation.

    Parameters
    ----------
    params : SlidingModeParameters
        Sliding surface, gains, switching, compensation.
    nominal : NominalModel
        The controller's model of the crane.
    target_payload_y : float
        Y_d, desired payload position in the reference frame [m].
    estimator : RollKalmanParameters
        Roll filter tuning; its ``sample_period`` is the control period.

    Examples
    --------
    >>> from seacrane.plant.model import CraneParameters
    >>> crane = CraneParameters(trolley_mass=4.5, payload_mass=1.0, crane_height=1.0)
    >>> ctl = SlidingModeController(SlidingModeParameters(), NominalModel(crane, 0.7), 0.5,
    ...                             RollKalmanParameters())
    >>> out = ctl.step(Measurement(time=0.0, trolley_y=0.0, rope_angle_rel=0.0, roll=0.0))
    >>> round(out.sliding, 3)  # s = k1 * (0 - 0.5)
    -0.915
    """

    def __init__(
        self,
        params: SlidingModeParameters,
        nominal: NominalModel,
        target_payload_y: float,
        estimator: RollKalmanParameters,
    ) -> None:
        super().__init__(params, nominal, target_payload_y, estimator)
        self.scheduler: FuzzyGainScheduler | None = (
            FuzzyGainScheduler(
                table1_gain_system(
                    params.sliding_range, params.sliding_rate_range, params.fuzzy_gain_range
                )
            )
            if params.fuzzy
            else None
        )
        self._alpha_s = self.sample_period / (self.sample_period + params.sliding_rate_filter_tau)
        self.reset()

    def reset(self) -> None:
        """Forget all past samples (estimator, differences, filters)."""
        self.processor.reset()
        self._s = math.nan
        self._s_dot = 0.0

    def gain(self, s: float, s_dot: float) -> float:
        """κ of eq. (13) [m/s²] for s [m/s] and ṡ [m/s²]."""
        if self.scheduler is None or abs(s) > self.params.boundary_layer:
            return self.params.switching_gain
        return self.scheduler(s, s_dot)

    def step(self, m: Measurement) -> ControlOutput:
        """Process one measurement and return the force to hold until the next sample."""
        p = self.params
        e = self.processor.process(m)
        yd, yd_dot, yd_ddot = e.reference
        s = sliding_function(p, e.trolley_y - yd, e.trolley_y_dot - yd_dot, e.sway_theta)
        s_dot_raw = 0.0 if math.isnan(self._s) else (s - self._s) / self.sample_period
        self._s_dot += self._alpha_s * (s_dot_raw - self._s_dot)
        self._s = s
        kappa = self.gain(s, self._s_dot)
        force = control_force(
            p, self.nominal, kappa, e.reference,
            e.trolley_y, e.trolley_y_dot, e.sway_theta, e.sway_theta_dot,
            e.roll, e.roll_dot, e.roll_ddot,
        )  # fmt: skip
        return ControlOutput(
            force=force,
            sliding=s,
            sliding_dot=self._s_dot,
            gain=kappa,
            trolley_y_ref=yd,
            trolley_y_ref_dot=yd_dot,
            trolley_y_ref_ddot=yd_ddot,
            roll_hat=e.roll,
            sway_theta_hat=e.sway_theta,
        )
