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
import functools
import math
from dataclasses import dataclass

import numpy as np

from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.fuzzy import FUZZY_SCRATCH, FuzzyGainScheduler, fuzzy_gain, table1_gain_system
from seacrane.control.measurement import (
    NOMINAL_SIZE,
    PROC_PARAMS,
    PROC_STATE,
    Est,
    MotionPlan,
    NominalModel,
    ProcParam,
    ProcState,
    initial_processing_state,
    nominal_trolley_dynamics,
    pack_nominal,
    pack_processing,
    process_measurement,
)
from seacrane.control.protocol import ControllerKind, ControlOutput, Out, ProcessingController
from seacrane.errors import SeacraneInputError
from seacrane.jit import jitable
from seacrane.validation import finite, non_negative, positive

__all__ = [
    "Switching",
    "switching_function",
    "sliding_function",
    "control_force",
    "SmcParam",
    "SmcState",
    "smc_step",
    "smc_channel",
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


@jitable
def switching_function(s: float, saturation: bool, width: float) -> float:
    """σ(s): sgn(s), or sat(s, λ) = s/λ for |s| ≤ λ and sgn(s) beyond (eq. 25).

    Parameters
    ----------
    s : float
        Sliding function [m/s].
    saturation : bool
        True: sat(s, λ); False: sgn(s).
    width : float
        λ [m/s] (ignored for sgn).
    """
    if saturation:
        r = s / width
        return 1.0 if r > 1.0 else (-1.0 if r < -1.0 else r)
    return 1.0 if s > 0.0 else (-1.0 if s < 0.0 else 0.0)


@jitable
def sliding_function(k1: float, k2: float, trolley_error: float, trolley_error_dot: float,
                     theta: float) -> float:  # fmt: skip
    """s = ė_y + k1·e_y − k2·θ (eq. 11) [m/s] for e_y [m], ė_y [m/s], θ [rad]; k1 [1/s],
    k2 [m/(s·rad)]."""
    return trolley_error_dot + k1 * trolley_error - k2 * theta


@jitable
def control_force(
    k1: float, k2: float, kappa: float, saturation: bool, width: float, cp: np.ndarray,
    no: int, yd: float, yd_dot: float, yd_ddot: float, y: float, y_dot: float, theta: float,
    theta_dot: float, roll: float, roll_dot: float, roll_ddot: float, base_accel: float,
    theta_ref: float = 0.0, theta_ref_dot: float = 0.0,
) -> float:  # fmt: skip
    """The control law u = m11·(η − κ·σ(s)) + w11 of eq. (12) [N].

    Parameters
    ----------
    k1, k2 : float
        Sliding-surface weights [1/s], [m/(s·rad)].
    kappa : float
        Switching gain κ [m/s²].
    saturation, width : bool, float
        sat(s, λ) (True) or sgn(s); λ [m/s].
    cp, no : ndarray, int
        The nominal model at ``cp[no:]`` (`seacrane.control.measurement.NominalParam`) for
        m11, w11 (δ, ψ, z̈ taken as zero).
    yd, yd_dot, yd_ddot : float
        Trolley reference y_d [m], ẏ_d [m/s], ÿ_d [m/s²].
    y, y_dot, theta, theta_dot : float
        Estimates y [m], ẏ [m/s], θ [rad], θ̇ [rad/s].
    roll, roll_dot, roll_ddot : float
        Roll estimate φ̂ [rad], φ̂̇ [rad/s], φ̂̈ [rad/s²].
    base_accel : float
        The base's estimated acceleration along the axis [m/s²] (0 without base
        compensation): the nominal model's feedforward of it.
    theta_ref, theta_ref_dot : float
        The planned move's sway ϑ_ref [rad] and its rate [rad/s]
        (`seacrane.control.planner`; 0 for a step): s and η take the sway relative to
        it, s = ė_y + k1·e_y − k2·(θ − ϑ_ref), η = ÿ_d − k1·ė_y + k2·(θ̇ − ϑ̇_ref).
    """
    e_dot = y_dot - yd_dot
    s = sliding_function(k1, k2, y - yd, e_dot, theta - theta_ref)
    sigma = switching_function(s, saturation, width)
    eta = yd_ddot - k1 * e_dot + k2 * (theta_dot - theta_ref_dot)
    m11, w11 = nominal_trolley_dynamics(cp, no, y, theta, y_dot, theta_dot, roll, roll_dot,
                                        roll_ddot, base_accel)  # fmt: skip
    return m11 * (eta - kappa * sigma) + w11


class SmcParam(enum.IntEnum):
    """Layout of the law block (from `PROC_PARAMS`) of the SMC parameter vector."""

    NOMINAL = 0
    """The nominal model (`seacrane.control.measurement.NominalParam`, 5 entries)."""
    K1 = NOMINAL_SIZE
    K2 = NOMINAL_SIZE + 1
    SWITCHING_GAIN = NOMINAL_SIZE + 2
    BOUNDARY_LAYER = NOMINAL_SIZE + 3
    SATURATION_WIDTH = NOMINAL_SIZE + 4
    FUZZY = NOMINAL_SIZE + 5
    SATURATION = NOMINAL_SIZE + 6
    SLIDING_RATE_ALPHA = NOMINAL_SIZE + 7
    FUZZY_TABLE = NOMINAL_SIZE + 8
    """The scheduler's tables (`seacrane.control.fuzzy.fuzzy_gain`), to the end."""


class SmcState(enum.IntEnum):
    """Layout of the law block (from `PROC_STATE`) of the SMC state vector."""

    SLIDING_PREV = 0
    SLIDING_DOT = 1
    SCRATCH = 2
    """Scratch of the fuzzy scheduler (`FUZZY_SCRATCH` entries)."""


@jitable
def smc_channel(
    cp: np.ndarray, p: int, fo: int, cs: np.ndarray, st: int, wo: int, ts: float,
    nominal: np.ndarray, no: int, y: float, y_dot: float, yd: float, yd_dot: float,
    yd_ddot: float, theta: float, theta_dot: float, roll: float, roll_dot: float,
    roll_ddot: float, base_accel: float, theta_ref: float = 0.0, theta_ref_dot: float = 0.0,
) -> tuple[float, float, float, float]:  # fmt: skip
    """One sliding-mode channel (an axis and its sway): s, ṡ (eq. 11), κ (eq. 13) and
    u = m11·(η − κ·σ(s)) + w11 (eq. 12). Returns (u [N], s [m/s], ṡ [m/s²], κ [m/s²]).

    ``cp[p:]`` is the law block (`SmcParam`, its table at ``cp[fo:]``), ``cs[st:]`` its
    state (`SmcState`, the scheduler's scratch at ``cs[wo:]``), ``nominal[no:]`` the
    nominal model (`seacrane.control.measurement.NominalParam`), ``ts`` the sample period
    [s]; the estimates, references and the base's acceleration along the axis
    ``base_accel`` and the planned sway ``theta_ref``, ``theta_ref_dot`` in the units of
    `control_force`. The paper's
    trolley channel is `smc_step`; the 3-D FSMC runs a second channel for the gantry.
    """
    k1 = cp[p + SmcParam.K1]
    k2 = cp[p + SmcParam.K2]
    s = sliding_function(k1, k2, y - yd, y_dot - yd_dot, theta - theta_ref)
    s_prev = cs[st + SmcState.SLIDING_PREV]
    s_dot_raw = 0.0 if math.isnan(s_prev) else (s - s_prev) / ts
    s_dot = cs[st + SmcState.SLIDING_DOT] + cp[p + SmcParam.SLIDING_RATE_ALPHA] * (
        s_dot_raw - cs[st + SmcState.SLIDING_DOT])
    cs[st + SmcState.SLIDING_DOT] = s_dot
    cs[st + SmcState.SLIDING_PREV] = s
    if cp[p + SmcParam.FUZZY] == 0.0 or abs(s) > cp[p + SmcParam.BOUNDARY_LAYER]:
        kappa = cp[p + SmcParam.SWITCHING_GAIN]
    else:
        kappa = fuzzy_gain(s, s_dot, cp, fo, cs, wo)
    force = control_force(
        k1, k2, kappa, cp[p + SmcParam.SATURATION] != 0.0, cp[p + SmcParam.SATURATION_WIDTH],
        nominal, no, yd, yd_dot, yd_ddot, y, y_dot, theta, theta_dot, roll, roll_dot,
        roll_ddot, base_accel, theta_ref, theta_ref_dot,
    )  # fmt: skip
    return force, s, s_dot, kappa


@jitable
def smc_step(cp: np.ndarray, cs: np.ndarray, meas: np.ndarray, out: np.ndarray) -> None:
    """One sample of the SMC/FSMC: measurement processing, s and ṡ (eq. 11), κ (eq. 13),
    u = m11·(η − κ·σ(s)) + w11 with η = ÿ_d − k1·ė_y + k2·θ̇ (eq. 12) (`smc_channel`)."""
    process_measurement(cp, cs, meas)
    e = ProcState.EST
    p = PROC_PARAMS
    st = PROC_STATE
    y, y_dot = cs[e + Est.TROLLEY_Y], cs[e + Est.TROLLEY_Y_DOT]
    yd, yd_dot = cs[e + Est.TROLLEY_Y_REF], cs[e + Est.TROLLEY_Y_REF_DOT]
    theta = cs[e + Est.SWAY_THETA]
    force, s, s_dot, kappa = smc_channel(
        cp, p, p + SmcParam.FUZZY_TABLE, cs, st, st + SmcState.SCRATCH,
        cp[ProcParam.SAMPLE_PERIOD], cp, p + SmcParam.NOMINAL, y, y_dot, yd, yd_dot,
        cs[e + Est.TROLLEY_Y_REF_DDOT], theta, cs[e + Est.SWAY_THETA_DOT], cs[e + Est.ROLL],
        cs[e + Est.ROLL_DOT], cs[e + Est.ROLL_DDOT], cs[e + Est.BASE_ACCEL_Y],
        cs[e + Est.SWAY_THETA_REF], cs[e + Est.SWAY_THETA_REF_DOT],
    )  # fmt: skip
    out[Out.FORCE] = force
    out[Out.SLIDING] = s
    out[Out.SLIDING_DOT] = s_dot
    out[Out.GAIN] = kappa
    out[Out.TROLLEY_Y_REF] = yd
    out[Out.TROLLEY_Y_REF_DOT] = yd_dot
    out[Out.TROLLEY_Y_REF_DDOT] = cs[e + Est.TROLLEY_Y_REF_DDOT]
    out[Out.ROLL_HAT] = cs[e + Est.ROLL]
    out[Out.SWAY_THETA_HAT] = theta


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
    base_compensation : bool or None
        Follow the base's measured surge, sway and yaw (the crane on deck: the target held
        in the crane's mean frame, `seacrane.control.trajectory.base_target`, and the
        base's predicted acceleration in the nominal model); None: as
        ``roll_compensation``. Every baseline follows this switch.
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
    base_compensation: bool | None = None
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
        if self.base_compensation is not None and not isinstance(self.base_compensation, bool):
            raise SeacraneInputError(f"controller.base_compensation: must be true or false, "
                                     f"got {self.base_compensation!r}")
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


@functools.lru_cache(maxsize=64)
def table1_scheduler(s_range: tuple[float, float], s_dot_range: tuple[float, float],
                     gain_range: tuple[float, float]) -> FuzzyGainScheduler:
    """The Table-1 `FuzzyGainScheduler` of the universes s [m/s], ṡ [m/s²], k̂ [m/s²],
    built once per universes (it is immutable; building it costs more than a short run,
    and a tuner builds thousands of controllers)."""
    return FuzzyGainScheduler(table1_gain_system(s_range, s_dot_range, gain_range))


class SlidingModeController(ProcessingController):
    """SMC / FSMC trolley controller with Kalman roll prediction and eq. (4) compensation.

    A thin wrapper around `smc_step` (the function the compiled loop runs): it packs the
    parameters and holds the state; ``step`` runs `smc_step` interpreted.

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
    motion : MotionPlan, optional
        The planned transfer and the compensation's limits (None: a step to Y_d, the
        paper's reference).

    Examples
    --------
    >>> from seacrane.control.measurement import Measurement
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
        motion: MotionPlan | None = None,
    ) -> None:
        self.params = params
        self.nominal = nominal
        self.estimator = estimator
        self.motion = motion
        self.target_payload_y = finite("target.payload_y", target_payload_y, "m")
        self.sample_period = estimator.sample_period
        self.scheduler: FuzzyGainScheduler | None = (
            table1_scheduler(params.sliding_range, params.sliding_rate_range,
                             params.fuzzy_gain_range)
            if params.fuzzy
            else None
        )
        ts = self.sample_period
        law = np.zeros(SmcParam.FUZZY_TABLE)
        law[SmcParam.NOMINAL : SmcParam.NOMINAL + NOMINAL_SIZE] = pack_nominal(nominal)
        law[SmcParam.K1] = params.k1
        law[SmcParam.K2] = params.k2
        law[SmcParam.SWITCHING_GAIN] = params.switching_gain
        law[SmcParam.BOUNDARY_LAYER] = params.boundary_layer
        law[SmcParam.SATURATION_WIDTH] = params.saturation_width
        law[SmcParam.FUZZY] = 1.0 if params.fuzzy else 0.0
        law[SmcParam.SATURATION] = 1.0 if params.switching is Switching.SATURATION else 0.0
        law[SmcParam.SLIDING_RATE_ALPHA] = ts / (ts + params.sliding_rate_filter_tau)
        table = self.scheduler.packed if self.scheduler is not None else np.zeros(0)
        proc = pack_processing(nominal, self.target_payload_y, estimator,
                               params.roll_compensation, params.velocity_filter_tau,
                               params.base_compensation, motion=motion)  # fmt: skip
        state = np.concatenate([initial_processing_state(proc),
                                [math.nan, 0.0], np.zeros(FUZZY_SCRATCH)])  # fmt: skip
        super().__init__(smc_step, np.concatenate([proc, law, table]), state,
                         name="fsmc" if params.fuzzy else "smc",
                         kind=ControllerKind.SLIDING_MODE)  # fmt: skip

    def gain(self, s: float, s_dot: float) -> float:
        """κ of eq. (13) [m/s²] for s [m/s] and ṡ [m/s²]."""
        if self.scheduler is None or abs(s) > self.params.boundary_layer:
            return self.params.switching_gain
        return self.scheduler(s, s_dot)
