"""Baseline trolley controllers for a fair comparison with the (F)SMC of `seacrane.control.smc`.

Every baseline is a drop-in for `seacrane.control.smc.SlidingModeController`: the same
constructor ``(params, nominal, target_payload_y, estimator)``, ``reset()`` and
``step(Measurement) -> ControlOutput``. ``sliding``, ``sliding_dot`` and ``gain`` of the
output are NaN (they belong to the SMC).

Fairness: the baselines see only the `Measurement` and process it exactly as the SMC does
(`MeasurementProcessor`):

1. the Kalman roll filter of eqs. (5)–(8) gives φ̂, φ̂̇, φ̂̈ and the ``prediction_steps``
   prediction;
2. the absolute sway is θ = θ* + φ̂ and the velocities are backward differences of the
   encoder samples, ẏ = Δy/T_s and θ̇ = Δθ*/T_s + φ̂̇ (optionally low-passed, zero at the
   first sample);
3. the trolley reference is eq. (4) with the predicted roll when ``roll_compensation`` is
   on (`seacrane.control.trajectory.compensated_reference`), the constant Y_d otherwise.

The baselines:

* `LqrController` — linear-quadratic state feedback on the linearised planar crane
  (still ship, nominal l, m_t, m_p, force input), designed in discrete time on the ZOH
  model by default (`LqrParameters`);
* `PdAntiSwayController` — the classic PD anti-sway law
  u = (m_t + m_p)·(−k_p e_y − k_d ė_y + k_θ θ + k_θ̇ θ̇) + u_ff (`PdParameters`);
* `ZvdShapedController` — a ZVD input shaper on the trolley reference and a PD trolley
  position loop without sway feedback (`ZvdShaperParameters`, `zvd_impulses`).

The boundary-layer SMC is not duplicated here: it is `SlidingModeController` with
``SlidingModeParameters(fuzzy=False, switching="sat")``.

Feedforward (`Feedforward`). All three add u_ff = m11·ÿ_d + w11, the force the controller's
nominal model (eq. 9, `seacrane.plant.model.reduced_trolley_dynamics`, δ = ψ = z̈ = 0) needs to
give the trolley the reference acceleration ÿ_d. By default (``"reference"``) m11 and w11
are evaluated on the reference state — trolley at (y_d, ẏ_d), payload plumb (θ = θ̇ = 0) —
with the estimated roll (φ̂, φ̂̇, φ̂̈). On a still ship after a step this is exactly zero, so
the closed loop is the designed linear one; on a rolling ship it supplies the force that
moves the trolley along eq. (4) and the roll-induced forces (chiefly (m_t + m_p)·g·sin φ
along the tilted rail). ``"state"`` evaluates m11, w11 at the current estimated state
(y, θ, ẏ, θ̇), as the SMC's eq. (12) does; this also cancels the payload's reaction on the
trolley, w11 ≈ −m_p·g·θ, which the linear designs already account for, so it shifts the
closed loop away from the designed one (kept for comparison). ``"none"`` drops u_ff.

State and units: e_y = y − y_d [m], θ [rad], ė_y [m/s], θ̇ [rad/s]; forces in N.
"""

from __future__ import annotations

import enum
import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.measurement import (
    EST_SIZE,
    NOMINAL_SIZE,
    PROC_PARAMS,
    PROC_STATE,
    Est,
    Meas,
    MotionPlan,
    NominalModel,
    ProcessedMeasurement,
    ProcParam,
    ProcState,
    initial_processing_state,
    nominal_trolley_dynamics,
    pack_nominal,
    pack_processing,
    process_measurement,
)
from seacrane.control.planner import PlanParam, plan_state
from seacrane.control.protocol import ControllerKind, Out, ProcessingController
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted, jitable
from seacrane.validation import finite, non_negative, positive

__all__ = [
    "Feedforward",
    "nominal_feedforward",
    "linearized_crane",
    "zoh_discretize",
    "LqrDesign",
    "LqrParameters",
    "lqr_gain",
    "LqrController",
    "PdParameters",
    "PdAntiSwayController",
    "zvd_impulses",
    "ShapedMode",
    "ZvdShaperParameters",
    "ZvdShapedController",
    "BASELINES",
]

_NAN = math.nan


class Feedforward(enum.Enum):
    """Where the nominal feedforward u_ff = m11·ÿ_d + w11 is evaluated."""

    REFERENCE = "reference"
    """On the reference state (y_d, ẏ_d, θ = θ̇ = 0) with the estimated roll (default)."""
    STATE = "state"
    """On the current estimated state (y, θ, ẏ, θ̇), like the SMC's eq. (12)."""
    NONE = "none"
    """No feedforward."""


def _enum(name: str, value: object, kind: type[enum.Enum]) -> enum.Enum:
    if isinstance(value, kind):
        return value
    try:
        return kind(value)
    except ValueError:
        raise SeacraneInputError(
            f"{name}: must be one of {', '.join(repr(v.value) for v in kind)}, got {value!r}"
        ) from None


def _flag(name: str, value: object) -> bool:
    if not isinstance(value, bool):
        raise SeacraneInputError(f"{name}: must be true or false, got {value!r}")
    return value


_FEEDFORWARD_CODE = {"reference": 0.0, "state": 1.0, "none": 2.0}


@jitable
def feedforward_force(cp: np.ndarray, no: int, kind: float, cs: np.ndarray, eo: int,
                      yd: float, yd_dot: float, yd_ddot: float) -> float:  # fmt: skip
    """u_ff = m11·ÿ_d + w11 of the nominal eq. (9) [N] (see the module docstring).

    The nominal model is ``cp[no:]`` (`NominalParam`); ``kind`` is 0
    (`Feedforward.REFERENCE`), 1 (`STATE`) or 2 (`NONE`); ``cs[eo:]`` the estimates
    (`seacrane.control.measurement.Est`); (y_d [m], ẏ_d [m/s], ÿ_d [m/s²]) the reference
    the feedforward is for (`channel_feedforward`).
    """
    return channel_feedforward(cp, no, kind, cs[eo + Est.TROLLEY_Y], cs[eo + Est.TROLLEY_Y_DOT],
                               cs[eo + Est.SWAY_THETA], cs[eo + Est.SWAY_THETA_DOT],
                               cs[eo + Est.ROLL], cs[eo + Est.ROLL_DOT], cs[eo + Est.ROLL_DDOT],
                               yd, yd_dot, yd_ddot, cs[eo + Est.BASE_ACCEL_Y],
                               cs[eo + Est.SWAY_THETA_REF],
                               cs[eo + Est.SWAY_THETA_REF_DOT])  # fmt: skip


@jitable
def channel_feedforward(nominal: np.ndarray, no: int, kind: float, y: float, y_dot: float,
                        theta: float, theta_dot: float, roll: float, roll_dot: float,
                        roll_ddot: float, yd: float, yd_dot: float, yd_ddot: float,
                        base_accel: float, theta_ref: float = 0.0,
                        theta_ref_dot: float = 0.0) -> float:  # fmt: skip
    """`feedforward_force` of one axis from explicit estimates: the axis position [m] and
    rate [m/s], its sway [rad] and rate [rad/s], the tilt in its plane [rad, rad/s,
    rad/s²], its reference, the base's acceleration along it [m/s²] (the gantry channel
    of the 3-D LQR passes x, −δ, −ψ, a_x) and the planned sway [rad] and rate [rad/s]
    (the reference state's sway: 0 for a step)."""
    if kind == 2.0:
        return 0.0
    if kind != 1.0:
        y, y_dot, theta, theta_dot = yd, yd_dot, theta_ref, theta_ref_dot
    m11, w11 = nominal_trolley_dynamics(nominal, no, y, theta, y_dot, theta_dot, roll,
                                        roll_dot, roll_ddot, base_accel)  # fmt: skip
    return m11 * yd_ddot + w11


@jitable
def state_feedback(cp: np.ndarray, k: int, e: float, theta: float, e_dot: float,
                   theta_dot: float) -> float:  # fmt: skip
    """K·(e, θ, ė, θ̇) [N] with the gains ``cp[k:k + 4]`` (`LinearParam.K`)."""
    u = 0.0 + cp[k] * e
    u = u + cp[k + 1] * theta
    u = u + cp[k + 2] * e_dot
    return u + cp[k + 3] * theta_dot


def nominal_feedforward(
    nominal: NominalModel, kind: Feedforward, p: ProcessedMeasurement,
    reference: tuple[float, float, float] | None = None,
) -> float:  # fmt: skip
    """u_ff = m11·ÿ_d + w11 of the nominal eq. (9) [N] (`feedforward_force` on Python
    values).

    Parameters
    ----------
    nominal : NominalModel
        The controller's crane model (δ, ψ, z̈, l̇ taken as zero).
    kind : Feedforward
        Evaluate on the reference state, on the estimated state, or return 0.
    p : ProcessedMeasurement
        Estimates and roll at this sample.
    reference : tuple of float, optional
        (y_d [m], ẏ_d [m/s], ÿ_d [m/s²]); default ``p.reference``.
    """
    e = np.zeros(EST_SIZE)
    e[Est.TROLLEY_Y], e[Est.TROLLEY_Y_DOT] = p.trolley_y, p.trolley_y_dot
    e[Est.SWAY_THETA], e[Est.SWAY_THETA_DOT] = p.sway_theta, p.sway_theta_dot
    e[Est.ROLL], e[Est.ROLL_DOT], e[Est.ROLL_DDOT] = p.roll, p.roll_dot, p.roll_ddot
    yd, yd_dot, yd_ddot = p.reference if reference is None else reference
    ff = interpreted(feedforward_force)
    return float(ff(pack_nominal(nominal), 0, _FEEDFORWARD_CODE[kind.value], e, 0, yd, yd_dot,
                    yd_ddot))  # fmt: skip


@jitable
def _report(out: np.ndarray, force: float, yd: float, yd_dot: float, yd_ddot: float,
            cs: np.ndarray) -> None:  # fmt: skip
    """Write a baseline's output (no s, ṡ, κ: they belong to the SMC)."""
    out[Out.FORCE] = force
    out[Out.TROLLEY_Y_REF] = yd
    out[Out.TROLLEY_Y_REF_DOT] = yd_dot
    out[Out.TROLLEY_Y_REF_DDOT] = yd_ddot
    out[Out.ROLL_HAT] = cs[ProcState.EST + Est.ROLL]
    out[Out.SWAY_THETA_HAT] = cs[ProcState.EST + Est.SWAY_THETA]


class LinearParam(enum.IntEnum):
    """Law block (from `PROC_PARAMS`) of the LQR, PD and ZVD parameter vectors."""

    NOMINAL = 0
    """The nominal model (`NominalParam`, 5 entries)."""
    FEEDFORWARD = NOMINAL_SIZE
    """0 reference, 1 state, 2 none (`Feedforward`)."""
    K = NOMINAL_SIZE + 1
    """State feedback u = −K·(e_y, θ, ė_y, θ̇) (4 entries) [N/m, N/rad, N·s/m, N·s/rad]."""
    IMPULSE_TIMES = NOMINAL_SIZE + 5
    """ZVD impulse times (3) [s]."""
    IMPULSE_AMPLITUDES = NOMINAL_SIZE + 8
    """ZVD impulse amplitudes (3)."""


LINEAR_SIZE = LinearParam.IMPULSE_AMPLITUDES + 3


class ZvdState(enum.IntEnum):
    """Law block (from `PROC_STATE`) of the ZVD state: the transfer's start."""

    START_TIME = 0
    START_Y = 1


@jitable
def _reference(cs: np.ndarray) -> tuple[float, float, float]:
    e = ProcState.EST
    return (cs[e + Est.TROLLEY_Y_REF], cs[e + Est.TROLLEY_Y_REF_DOT],
            cs[e + Est.TROLLEY_Y_REF_DDOT])  # fmt: skip


@jitable
def lqr_step(cp: np.ndarray, cs: np.ndarray, meas: np.ndarray, out: np.ndarray) -> None:
    """One sample of `LqrController`: u = u_ff − K·(e_y, θ, ė_y, θ̇)."""
    process_measurement(cp, cs, meas)
    e, p = ProcState.EST, PROC_PARAMS
    yd, yd_dot, yd_ddot = _reference(cs)
    u = state_feedback(cp, p + LinearParam.K, cs[e + Est.TROLLEY_Y] - yd,
                       cs[e + Est.SWAY_THETA] - cs[e + Est.SWAY_THETA_REF],
                       cs[e + Est.TROLLEY_Y_DOT] - yd_dot,
                       cs[e + Est.SWAY_THETA_DOT] - cs[e + Est.SWAY_THETA_REF_DOT])
    ff = feedforward_force(cp, p + LinearParam.NOMINAL, cp[p + LinearParam.FEEDFORWARD], cs, e,
                           yd, yd_dot, yd_ddot)  # fmt: skip
    _report(out, -u + ff, yd, yd_dot, yd_ddot, cs)


@jitable
def pd_step(cp: np.ndarray, cs: np.ndarray, meas: np.ndarray, out: np.ndarray) -> None:
    """One sample of `PdAntiSwayController`:
    u = (m_t + m_p)(−k_p e_y − k_d ė_y + k_θ θ + k_θ̇ θ̇) + u_ff."""
    process_measurement(cp, cs, meas)
    e, p = ProcState.EST, PROC_PARAMS
    yd, yd_dot, yd_ddot = _reference(cs)
    k = p + LinearParam.K
    total = cp[p + LinearParam.NOMINAL] + cp[p + LinearParam.NOMINAL + 1]
    err = cs[e + Est.TROLLEY_Y] - yd
    err_dot = cs[e + Est.TROLLEY_Y_DOT] - yd_dot
    acc = (-cp[k] * err - cp[k + 2] * err_dot
           + cp[k + 1] * (cs[e + Est.SWAY_THETA] - cs[e + Est.SWAY_THETA_REF])
           + cp[k + 3] * (cs[e + Est.SWAY_THETA_DOT] - cs[e + Est.SWAY_THETA_REF_DOT]))
    ff = feedforward_force(cp, p + LinearParam.NOMINAL, cp[p + LinearParam.FEEDFORWARD], cs, e,
                           yd, yd_dot, yd_ddot)  # fmt: skip
    _report(out, total * acc + ff, yd, yd_dot, yd_ddot, cs)


@jitable
def shaped_fraction(t: float, start: float, sample_period: float, cp: np.ndarray,
                    to: int, ao: int, count: int) -> float:  # fmt: skip
    """Σ A_i·clip((t − t_0 − t_i)/T_s + 1, 0, 1): the fraction of the transfer a shaped step
    has made at ``t`` [s] (impulses split linearly between samples); the ``count`` impulse
    times [s] are ``cp[to:]``, their amplitudes ``cp[ao:]``."""
    frac = 0.0
    for i in range(count):
        ramp = (t - start - cp[to + i]) / sample_period + 1.0
        frac = frac + cp[ao + i] * min(max(ramp, 0.0), 1.0)
    return frac


@jitable
def shaped_plan(cp: np.ndarray, t: float, yd: float, yd_dot: float,
                yd_ddot: float) -> tuple[float, float, float]:  # fmt: skip
    """The ZVD shaper applied to the trolley's planned rigid profile p(t) at ``t`` [s]:
    the reference (y_d [m], ẏ_d [m/s], ÿ_d [m/s²]) with p, ṗ, p̈ replaced by
    Σ A_i·p(t − t_i) and its derivatives (the impulses of `LinearParam`)."""
    p = PROC_PARAMS
    off = ProcParam.TROLLEY_PLAN
    q0, q1, q2, _, _ = plan_state(cp, off, t, t)
    s0, s1, s2 = 0.0, 0.0, 0.0
    for i in range(3):
        ti = t - cp[p + LinearParam.IMPULSE_TIMES + i]
        a_i = cp[p + LinearParam.IMPULSE_AMPLITUDES + i]
        r0, r1, r2, _, _ = plan_state(cp, off, ti, ti)
        s0 += a_i * r0
        s1 += a_i * r1
        s2 += a_i * r2
    return yd - q0 + s0, yd_dot - q1 + s1, yd_ddot - q2 + s2


@jitable
def zvd_step(cp: np.ndarray, cs: np.ndarray, meas: np.ndarray, out: np.ndarray) -> None:
    """One sample of `ZvdShapedController`: the ZVD-shaped step (plus the eq. (4) term)
    tracked by u = (m_t + m_p)(−k_p e − k_d ė) + u_ff."""
    process_measurement(cp, cs, meas)
    e, p, st = ProcState.EST, PROC_PARAMS, PROC_STATE
    t = meas[Meas.TIME]
    if math.isnan(cs[st + ZvdState.START_TIME]):
        cs[st + ZvdState.START_TIME] = t
        cs[st + ZvdState.START_Y] = meas[Meas.TROLLEY_Y]
    target = cp[ProcParam.TARGET_PAYLOAD_Y]
    yd, yd_dot, yd_ddot = _reference(cs)
    if cp[ProcParam.TROLLEY_PLAN + PlanParam.ACTIVE] != 0.0:
        # a planned (rigid) move: the shaper convolves the profile, Σ A_i·p(t − t_i),
        # in place of the profile the reference holds (its compensation part stays)
        yd, yd_dot, yd_ddot = shaped_plan(cp, t, yd, yd_dot, yd_ddot)
        err = cs[e + Est.TROLLEY_Y] - yd
        err_dot = cs[e + Est.TROLLEY_Y_DOT] - yd_dot
        ff = feedforward_force(cp, p + LinearParam.NOMINAL, cp[p + LinearParam.FEEDFORWARD],
                               cs, e, yd, yd_dot, yd_ddot)  # fmt: skip
        k = p + LinearParam.K
        total = cp[p + LinearParam.NOMINAL] + cp[p + LinearParam.NOMINAL + 1]
        _report(out, total * (-cp[k] * err - cp[k + 2] * err_dot) + ff, yd, yd_dot, yd_ddot,
                cs)  # fmt: skip
        return
    frac = shaped_fraction(t, cs[st + ZvdState.START_TIME], cp[ProcParam.SAMPLE_PERIOD], cp,
                           p + LinearParam.IMPULSE_TIMES, p + LinearParam.IMPULSE_AMPLITUDES, 3)
    y0 = cs[st + ZvdState.START_Y]
    ref = y0 + (target - y0) * frac + (yd - target)
    k = p + LinearParam.K
    total = cp[p + LinearParam.NOMINAL] + cp[p + LinearParam.NOMINAL + 1]
    err = cs[e + Est.TROLLEY_Y] - ref
    err_dot = cs[e + Est.TROLLEY_Y_DOT] - yd_dot
    ff = feedforward_force(cp, p + LinearParam.NOMINAL, cp[p + LinearParam.FEEDFORWARD], cs, e,
                           ref, yd_dot, yd_ddot)  # fmt: skip
    _report(out, total * (-cp[k] * err - cp[k + 2] * err_dot) + ff, ref, yd_dot, yd_ddot, cs)


def _pack_linear(ctl: ProcessingController, kind: ControllerKind, step: object,
                 gains: np.ndarray, times: np.ndarray | None = None,
                 amplitudes: np.ndarray | None = None, name: str = "") -> None:  # fmt: skip
    """Pack a baseline into its kernel vectors and initialise the `KernelController`."""
    q = ctl.params  # type: ignore[attr-defined]
    proc = pack_processing(ctl.nominal, ctl.target_payload_y, ctl.estimator_params,
                           q.roll_compensation, q.velocity_filter_tau,
                           q.base_compensation,
                           motion=ctl.motion)  # type: ignore[attr-defined]  # fmt: skip
    law = np.zeros(LINEAR_SIZE)
    law[: NOMINAL_SIZE] = pack_nominal(ctl.nominal)
    law[LinearParam.FEEDFORWARD] = _FEEDFORWARD_CODE[q.feedforward.value]
    law[LinearParam.K : LinearParam.K + 4] = gains
    if times is not None and amplitudes is not None:
        law[LinearParam.IMPULSE_TIMES : LinearParam.IMPULSE_TIMES + 3] = times
        law[LinearParam.IMPULSE_AMPLITUDES : LinearParam.IMPULSE_AMPLITUDES + 3] = amplitudes
    state = np.concatenate([initial_processing_state(proc), [math.nan, math.nan]])
    ProcessingController.__init__(ctl, step, np.concatenate([proc, law]), state, name=name,
                                  kind=kind)  # fmt: skip


def _common(ctl: object, params: object, nominal: NominalModel, target_payload_y: float,
            estimator: RollKalmanParameters,
            motion: MotionPlan | None = None) -> None:  # fmt: skip
    ctl.motion = motion  # type: ignore[attr-defined]
    ctl.params = params  # type: ignore[attr-defined]
    ctl.nominal = nominal  # type: ignore[attr-defined]
    ctl.estimator_params = estimator  # type: ignore[attr-defined]
    ctl.target_payload_y = finite("target.payload_y", target_payload_y, "m")  # type: ignore[attr-defined]
    ctl.sample_period = estimator.sample_period  # type: ignore[attr-defined]


# ---------------------------------------------------------------------------------------
# linear model


def linearized_crane(nominal: NominalModel) -> tuple[np.ndarray, np.ndarray]:
    """Planar crane on a still ship, linearised about θ = θ̇ = 0: ẋ = A x + B f_y.

    State x = (e_y [m], θ [rad], ė_y [m/s], θ̇ [rad/s]) (e_y = y − Y_d for a constant
    target), input the trolley force f_y [N]. From (m_t + m_p)ÿ + m_p l θ̈ = f_y and
    l θ̈ + ÿ + g θ = 0 (the model's sign convention, payload at y + l sin θ):

        ÿ = (f_y + m_p g θ)/m_t,    θ̈ = −(f_y + (m_t + m_p) g θ)/(m_t l).

    Free sway frequency: ω² = (g/l)(1 + m_p/m_t).
    """
    c = nominal.crane
    return _linear_crane(c.trolley_mass, c.payload_mass, c.gravity, nominal.rope_length)


def _linear_crane(mt: float, mp: float, g: float, rope: float) -> tuple[np.ndarray,
                                                                        np.ndarray]:
    """`linearized_crane` of m_t [kg], m_p [kg], g [m/s²] and l [m]."""
    A = np.array([
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, mp * g / mt, 0.0, 0.0],
        [0.0, -(mt + mp) * g / (mt * rope), 0.0, 0.0],
    ])  # fmt: skip
    B = np.array([[0.0], [0.0], [1.0 / mt], [-1.0 / (mt * rope)]])
    return A, B


def _state_feedforward_row(nominal: NominalModel) -> np.ndarray:
    """Linearised u_ff of `Feedforward.STATE` on a still ship: w11 ≈ −m_p g θ [N per state]."""
    c = nominal.crane
    return np.array([[0.0, -c.payload_mass * c.gravity, 0.0, 0.0]])


def zoh_discretize(A: np.ndarray, B: np.ndarray, sample_period: float) -> tuple[np.ndarray,
                                                                                np.ndarray]:
    """Exact zero-order-hold discretisation: x_{k+1} = A_d x_k + B_d u_k.

    A_d = e^{A T_s}, B_d = ∫_0^{T_s} e^{A τ} dτ B, from the exponential of the block matrix
    [[A, B], [0, 0]]·T_s.
    """
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    e = scipy.linalg.expm(block * sample_period)
    return e[:n, :n], e[:n, n:]


def _check_stable(name: str, matrix: np.ndarray, discrete: bool) -> None:
    eig = np.linalg.eigvals(matrix)
    worst = float(np.max(np.abs(eig)) if discrete else np.max(eig.real))
    if (discrete and worst >= 1.0) or (not discrete and worst >= 0.0):
        what = "spectral radius" if discrete else "largest real part"
        raise SeacraneInputError(
            f"{name}: the gains give an unstable linearised closed loop on the nominal crane "
            f"({what} of the eigenvalues {worst:.4g})"
        )


# ---------------------------------------------------------------------------------------
# LQR


class LqrDesign(enum.Enum):
    """How the LQR gain is computed."""

    DISCRETE = "discrete"
    """DARE on the ZOH-discretised model at T_s (default: the loop is sampled)."""
    CONTINUOUS = "continuous"
    """CARE on the continuous model; the gain is then applied at T_s."""


@dataclass(frozen=True)
class LqrParameters:
    """Tuning of `LqrController`.

    Cost J = Σ_k (x_kᵀ Q x_k + r u_k²) (discrete) or ∫ (xᵀ Q x + r u²) dt (continuous),
    Q = diag(q_position, q_sway, q_velocity, q_sway_rate), x = (e_y, θ, ė_y, θ̇). The
    discrete design uses the same Q, r: scaling both by T_s (the rectangle-rule sampling of
    the continuous cost) leaves the gain unchanged, and as T_s → 0 the DARE gain tends to
    the CARE gain.

    Why discrete by default: the force is computed every T_s = 0.01 s and held (ZOH), so
    the DARE on the exactly discretised model optimises the loop that actually runs,
    hold delay included; the CARE gain applied at T_s is only an approximation of it. Here
    the two differ by about 10 % (defaults: K_d ≈ [90.6, −275.8, 92.5, 6.9] against
    K_c = [100, −304.7, 101.5, 9.2] in N/m, N/rad, N·s/m, N·s/rad) because the fast
    closed-loop pair (≈ −8.2 ± 3.5j rad/s) is not ≪ 1/T_s; the sampled design asks for
    less force (peak 45 N against 50 N on ``fig4``) at the same settling time.

    Defaults (tuned on ``fig4`` in closed loop with the real simulator): the position weight
    1/m² against r = 10⁻⁴ /N² sets the position gain ≈ √(q/r) = 100 N/m, i.e. about 50 N
    at the start of a 0.5 m transfer; q_sway = 10 /rad² and q_velocity = 0.3 s²/m² damp the
    sway and the trolley. Result: trolley within ±2 % of 0.5 m after 2.3 s, peak force
    45 N, peak sway 0.094 rad, sway band (t ≥ 5 s) 1.4·10⁻⁴ rad. Without q_sway the sway is
    barely damped (band 0.25 rad); a smaller r buys force, not settling time.

    Parameters
    ----------
    q_position : float
        Weight on e_y [1/m²], > 0 (makes every mode detectable).
    q_sway : float
        Weight on θ [1/rad²], >= 0.
    q_velocity : float
        Weight on ė_y [s²/m²], >= 0.
    q_sway_rate : float
        Weight on θ̇ [s²/rad²], >= 0.
    r_force : float
        Weight on the force [1/N²], > 0.
    design : LqrDesign
        ``"discrete"`` (DARE on the ZOH model, default) or ``"continuous"`` (CARE).
    feedforward : Feedforward
        Where u_ff = m11·ÿ_d + w11 is evaluated (module docstring).
    roll_compensation : bool
        Track eq. (4) (True) or the constant Y_d.
    base_compensation : bool or None
        Follow the base's measured surge, sway and yaw (the crane on deck,
        `seacrane.control.trajectory.base_target`); None: as ``roll_compensation``.
    velocity_filter_tau : float
        Low-pass time constant on the differenced velocities [s], >= 0 (SMC default 0).
    """

    q_position: float = 1.0
    q_sway: float = 10.0
    q_velocity: float = 0.3
    q_sway_rate: float = 0.0
    r_force: float = 1.0e-4
    design: LqrDesign = LqrDesign.DISCRETE
    feedforward: Feedforward = Feedforward.REFERENCE
    roll_compensation: bool = True
    base_compensation: bool | None = None
    velocity_filter_tau: float = 0.0

    def __post_init__(self) -> None:
        positive("controller.lqr.q_position", self.q_position, "1/m^2")
        non_negative("controller.lqr.q_sway", self.q_sway, "1/rad^2")
        non_negative("controller.lqr.q_velocity", self.q_velocity, "s^2/m^2")
        non_negative("controller.lqr.q_sway_rate", self.q_sway_rate, "s^2/rad^2")
        positive("controller.lqr.r_force", self.r_force, "1/N^2")
        object.__setattr__(self, "design", _enum("controller.lqr.design", self.design, LqrDesign))
        object.__setattr__(self, "feedforward",
                           _enum("controller.lqr.feedforward", self.feedforward, Feedforward))
        _flag("controller.lqr.roll_compensation", self.roll_compensation)
        if self.base_compensation is not None:
            _flag("controller.lqr.base_compensation", self.base_compensation)
        non_negative("controller.lqr.velocity_filter_tau", self.velocity_filter_tau, "s")

    @property
    def weights(self) -> tuple[np.ndarray, np.ndarray]:
        """(Q 4×4, R 1×1)."""
        Q = np.diag([self.q_position, self.q_sway, self.q_velocity, self.q_sway_rate])
        return Q, np.array([[self.r_force]])


def lqr_gain(params: LqrParameters, nominal: NominalModel, sample_period: float) -> np.ndarray:
    """State-feedback gain K (shape (4,), u = −K·x) [N/m, N/rad, N·s/m, N·s/rad].

    Discrete: P from `scipy.linalg.solve_discrete_are` on the ZOH model (A_d, B_d), then
    K = (R + B_dᵀ P B_d)⁻¹ B_dᵀ P A_d. Continuous: P from
    `scipy.linalg.solve_continuous_are`, K = R⁻¹ Bᵀ P.
    """
    positive("lqr.sample_period", sample_period, "s")
    c = nominal.crane
    return _lqr_gain(params.q_position, params.q_sway, params.q_velocity, params.q_sway_rate,
                     params.r_force, params.design is LqrDesign.DISCRETE, c.trolley_mass,
                     c.payload_mass, c.gravity, nominal.rope_length,
                     float(sample_period)).copy()


@functools.lru_cache(maxsize=1024)
def _lqr_gain(q_position: float, q_sway: float, q_velocity: float, q_sway_rate: float,
              r_force: float, discrete: bool, trolley_mass: float, payload_mass: float,
              gravity: float, rope_length: float, sample_period: float) -> np.ndarray:
    """`lqr_gain` of the numbers it depends on, solved once per set (a Riccati solve costs
    more than a short run, and a tuner builds thousands of controllers)."""
    A, B = _linear_crane(trolley_mass, payload_mass, gravity, rope_length)
    Q = np.diag([q_position, q_sway, q_velocity, q_sway_rate])
    R = np.array([[r_force]])
    if discrete:
        Ad, Bd = zoh_discretize(A, B, sample_period)
        P = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
        K = np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)
    else:
        P = scipy.linalg.solve_continuous_are(A, B, Q, R)
        K = np.linalg.solve(R, B.T @ P)
    K = K.ravel()
    K.flags.writeable = False
    return K


class LqrController(ProcessingController):
    """LQR state feedback with nominal feedforward: u = u_ff − K·(e_y, θ, ė_y, θ̇).

    Drop-in for `seacrane.control.smc.SlidingModeController` (same constructor, ``reset``,
    ``step``). The gain is designed once on the linearised still-ship crane with the nominal
    l, m_t, m_p (`linearized_crane`, `lqr_gain`) and applied every T_s with the SMC's
    measurement processing (`MeasurementProcessor`); e_y = y − y_d, ė_y = ẏ − ẏ_d track the
    eq. (4) reference when compensation is on.

    Parameters
    ----------
    params : LqrParameters
        Weights, design, feedforward, compensation.
    nominal : NominalModel
        The controller's crane model.
    target_payload_y : float
        Y_d [m].
    estimator : RollKalmanParameters
        Roll filter; its ``sample_period`` is T_s.
    motion : MotionPlan, optional
        The planned transfer and the compensation's limits (None: a step to Y_d).
    """

    def __init__(
        self,
        params: LqrParameters,
        nominal: NominalModel,
        target_payload_y: float,
        estimator: RollKalmanParameters,
        motion: MotionPlan | None = None,
    ) -> None:
        _common(self, params, nominal, target_payload_y, estimator, motion)
        self.K = lqr_gain(params, nominal, self.sample_period)
        _pack_linear(self, ControllerKind.LQR, lqr_step, self.K, name="lqr")

    def closed_loop_matrix(self) -> np.ndarray:
        """The designed linear loop: A_d − B_d K (discrete design) or A − B K (continuous)."""
        A, B = linearized_crane(self.nominal)
        if self.params.design is LqrDesign.DISCRETE:
            A, B = zoh_discretize(A, B, self.sample_period)
        return A - B @ self.K[None, :]

# ---------------------------------------------------------------------------------------
# PD anti-sway


@dataclass(frozen=True)
class PdParameters:
    """Tuning of `PdAntiSwayController`: u = (m_t + m_p)(−k_p e_y − k_d ė_y + k_θ θ + k_θ̇ θ̇).

    The defaults place the continuous linearised still-ship loop (nominal l = 0.7 m,
    m_t = 4.5 kg, m_p = 1 kg) at −2.49 ± 2.47j and −2.49 ± 1.47j (every mode decays as
    e^{−2.5 t}); they are rounded from a pole-placement search scored in closed loop on
    ``fig4``: 0.5 m transfer settled to ±2 % in about 2 s with a peak force of 16.5 N
    (= (m_t + m_p)·k_p·0.5 m at the first sample). A positive k_θ̇ adds sway damping;
    the sway gain k_θ moves the trolley under the payload.

    Parameters
    ----------
    kp : float
        Trolley position gain [1/s²], > 0.
    kd : float
        Trolley velocity gain [1/s], > 0.
    k_theta : float
        Sway gain [m/(s²·rad)], finite.
    k_theta_dot : float
        Sway-rate gain [m/(s·rad)], finite (> 0 damps the sway).
    feedforward : Feedforward
        Where u_ff = m11·ÿ_d + w11 is evaluated (module docstring).
    roll_compensation : bool
        Track eq. (4) (True) or the constant Y_d.
    base_compensation : bool or None
        Follow the base's measured surge, sway and yaw (the crane on deck,
        `seacrane.control.trajectory.base_target`); None: as ``roll_compensation``.
    velocity_filter_tau : float
        Low-pass time constant on the differenced velocities [s], >= 0.
    """

    kp: float = 6.0
    kd: float = 6.0
    k_theta: float = 12.0
    k_theta_dot: float = 1.5
    feedforward: Feedforward = Feedforward.REFERENCE
    roll_compensation: bool = True
    base_compensation: bool | None = None
    velocity_filter_tau: float = 0.0

    def __post_init__(self) -> None:
        positive("controller.pd.kp", self.kp, "1/s^2")
        positive("controller.pd.kd", self.kd, "1/s")
        finite("controller.pd.k_theta", self.k_theta, "m/(s^2 rad)")
        finite("controller.pd.k_theta_dot", self.k_theta_dot, "m/(s rad)")
        object.__setattr__(self, "feedforward",
                           _enum("controller.pd.feedforward", self.feedforward, Feedforward))
        _flag("controller.pd.roll_compensation", self.roll_compensation)
        if self.base_compensation is not None:
            _flag("controller.pd.base_compensation", self.base_compensation)
        non_negative("controller.pd.velocity_filter_tau", self.velocity_filter_tau, "s")


class PdAntiSwayController(ProcessingController):
    """Classic PD anti-sway law with nominal feedforward (drop-in for the SMC).

    u = (m_t + m_p)·(−k_p e_y − k_d ė_y + k_θ θ + k_θ̇ θ̇) + u_ff, e_y = y − y_d, with the
    nominal masses and the SMC's measurement processing.

    Raises
    ------
    SeacraneInputError
        ``pd: the gains give an unstable linearised closed loop ...`` when the gains do not
        stabilise the sampled linearised nominal crane.
    """

    def __init__(
        self,
        params: PdParameters,
        nominal: NominalModel,
        target_payload_y: float,
        estimator: RollKalmanParameters,
        motion: MotionPlan | None = None,
    ) -> None:
        _common(self, params, nominal, target_payload_y, estimator, motion)
        c = nominal.crane
        self.total_mass = c.trolley_mass + c.payload_mass
        _check_stable("pd", self.closed_loop_matrix(), discrete=True)
        _pack_linear(self, ControllerKind.PD, pd_step,
                     np.array([params.kp, params.k_theta, params.kd, params.k_theta_dot]),
                     name="pd")  # fmt: skip

    @property
    def K(self) -> np.ndarray:
        """Equivalent state feedback u = −K·(e_y, θ, ė_y, θ̇) [N/m, N/rad, N·s/m, N·s/rad]."""
        p = self.params
        return self.total_mass * np.array([p.kp, -p.k_theta, p.kd, -p.k_theta_dot])

    def closed_loop_matrix(self) -> np.ndarray:
        """A_d − B_d K of the sampled linearised loop (incl. the linearised u_ff)."""
        A, B = linearized_crane(self.nominal)
        Ad, Bd = zoh_discretize(A, B, self.sample_period)
        F = -self.K[None, :]
        if self.params.feedforward is Feedforward.STATE:
            F = F + _state_feedforward_row(self.nominal)
        return Ad + Bd @ F

# ---------------------------------------------------------------------------------------
# ZVD input shaper


def zvd_impulses(
    natural_frequency: float, damping_ratio: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Zero-vibration-derivative (ZVD) shaper: impulse times [s] and amplitudes (Singhose).

    With K = exp(−ζπ/√(1 − ζ²)) and the damped period T_d = 2π/(ω_n√(1 − ζ²)):
    amplitudes 1/(1 + 2K + K²), 2K/(1 + 2K + K²), K²/(1 + 2K + K²) at 0, T_d/2, T_d. The
    residual vibration of the mode (ω_n, ζ) and its derivative with respect to ω_n vanish.

    Parameters
    ----------
    natural_frequency : float
        ω_n of the mode to cancel [rad/s], > 0.
    damping_ratio : float
        ζ, in [0, 1).

    Returns
    -------
    (times, amplitudes) : tuple of ndarray, shape (3,)
        Times [s] and amplitudes (summing to 1).
    """
    wn = positive("zvd.natural_frequency", natural_frequency, "rad/s")
    zeta = finite("zvd.damping_ratio", damping_ratio)
    if not 0.0 <= zeta < 1.0:
        raise SeacraneInputError(f"zvd.damping_ratio: must be in [0, 1), got {damping_ratio!r}")
    root = math.sqrt(1.0 - zeta * zeta)
    k = math.exp(-zeta * math.pi / root)
    td = 2.0 * math.pi / (wn * root)
    d = 1.0 + 2.0 * k + k * k
    return np.array([0.0, 0.5 * td, td]), np.array([1.0 / d, 2.0 * k / d, k * k / d])


class ShapedMode(enum.Enum):
    """Which sway mode the ZVD shaper cancels."""

    CLOSED_LOOP = "closed_loop"
    """The sway-dominant mode (ω_n, ζ) of the linearised crane with the PD trolley loop."""
    FREE = "free"
    """The free (uncontrolled-trolley) sway mode ω_n = √((g/l)(1 + m_p/m_t)), ζ = 0."""
    PENDULUM = "pendulum"
    """The pendulum on a position-controlled trolley, ω_n = √(g/l), ζ = 0."""


@dataclass(frozen=True)
class ZvdShaperParameters:
    """Tuning of `ZvdShapedController`.

    Parameters
    ----------
    kp : float
        Trolley position-loop gain [1/s²], > 0.
    kd : float
        Trolley velocity-loop gain [1/s], > 0.
    shaped_mode : ShapedMode
        Which mode the shaper is designed for (see `ZvdShapedController`).
    natural_frequency : float or None
        Override ω_n [rad/s] (> 0); None: from ``shaped_mode``.
    damping_ratio : float or None
        Override ζ in [0, 1); None: from ``shaped_mode``.
    feedforward : Feedforward
        Where u_ff = m11·ÿ_d + w11 of the compensation term is evaluated.
    roll_compensation : bool
        Add the eq. (4) compensation (y_d − Y_d) to the shaped step.
    base_compensation : bool or None
        Follow the base's measured surge, sway and yaw in y_d; None: as
        ``roll_compensation``.
    velocity_filter_tau : float
        Low-pass time constant on the differenced velocities [s], >= 0.
    """

    kp: float = 25.0
    kd: float = 10.0
    shaped_mode: ShapedMode = ShapedMode.CLOSED_LOOP
    natural_frequency: float | None = None
    damping_ratio: float | None = None
    feedforward: Feedforward = Feedforward.REFERENCE
    roll_compensation: bool = True
    base_compensation: bool | None = None
    velocity_filter_tau: float = 0.0

    def __post_init__(self) -> None:
        positive("controller.zvd.kp", self.kp, "1/s^2")
        positive("controller.zvd.kd", self.kd, "1/s")
        object.__setattr__(self, "shaped_mode",
                           _enum("controller.zvd.shaped_mode", self.shaped_mode, ShapedMode))
        if self.natural_frequency is not None:
            positive("controller.zvd.natural_frequency", self.natural_frequency, "rad/s")
        if self.damping_ratio is not None:
            z = finite("controller.zvd.damping_ratio", self.damping_ratio)
            if not 0.0 <= z < 1.0:
                raise SeacraneInputError(
                    f"controller.zvd.damping_ratio: must be in [0, 1), got {self.damping_ratio!r}"
                )
        object.__setattr__(self, "feedforward",
                           _enum("controller.zvd.feedforward", self.feedforward, Feedforward))
        _flag("controller.zvd.roll_compensation", self.roll_compensation)
        if self.base_compensation is not None:
            _flag("controller.zvd.base_compensation", self.base_compensation)
        non_negative("controller.zvd.velocity_filter_tau", self.velocity_filter_tau, "s")


class ZvdShapedController(ProcessingController):
    """ZVD-shaped trolley reference tracked by a PD position loop without sway feedback.

    The transfer from the first measured trolley position y_0 to Y_d is the ZVD-shaped step
    y_s(t) = y_0 + (Y_d − y_0)·Σ A_i·H(t − t_0 − t_i) (an impulse between two samples is
    split between them, `shaped_step`); with roll compensation the eq. (4) term y_d − Y_d (its
    derivatives included) is added. The loop is u = (m_t + m_p)(−k_p e − k_d ė) + u_ff with
    e = y − y_ref, ė = ẏ − ẏ_ref (ẏ_ref, ÿ_ref from the compensation term only: the
    staircase is flat between impulses, so there is no derivative kick).

    Defaults: k_p = 25 /s², k_d = 10 /s (trolley loop ω ≈ 5.5 rad/s, ζ ≈ 1.1 on the
    trolley-plus-payload mass) give, on ``fig4``, a transfer within ±2 % after 2.5 s, a peak
    force of 33 N (at the second impulse, t = T_d/2 = 0.85 s) and a sway band of
    1.6·10⁻⁴ rad. Stiffer loops settle a little faster but cost force in proportion to k_p
    and, at 0.5 m, leave more residual sway through the nonlinear (large-angle) response.

    Which frequency is shaped. A shaper cancels a mode of the system it drives, which here
    is the crane *with* its trolley loop. With a force-driven free trolley the sway
    frequency would be √((g/l)(1 + m_p/m_t)) (4.14 rad/s at l = 0.7 m); with an infinitely
    stiff position loop the trolley is a kinematic input and the sway is the pendulum's
    √(g/l) (3.74 rad/s). The default PD loop (k_p = 25 /s², k_d = 10 /s) lies in between, so
    the default ``shaped_mode="closed_loop"`` takes (ω_n, ζ) of the sway-dominant
    eigenvalue of the linearised nominal loop (3.70 rad/s, ζ = 0.031 for the defaults);
    ``"free"`` and ``"pendulum"`` give the two textbook limits, and
    ``natural_frequency``/``damping_ratio`` override all three. Measured on ``fig4``: sway
    band 1.6·10⁻⁴ rad (closed loop), 6.9·10⁻⁴ rad (pendulum), 8.4·10⁻³ rad (free: a 12 %
    frequency error, the ZVD's cos² residual of ≈ 3.5 % of the 0.26 rad that the same loop
    leaves after an unshaped step).
    """

    def __init__(
        self,
        params: ZvdShaperParameters,
        nominal: NominalModel,
        target_payload_y: float,
        estimator: RollKalmanParameters,
        motion: MotionPlan | None = None,
    ) -> None:
        _common(self, params, nominal, target_payload_y, estimator, motion)
        c = nominal.crane
        self.total_mass = c.trolley_mass + c.payload_mass
        _check_stable("zvd", self.closed_loop_matrix(), discrete=True)
        wn, zeta = self.shaped_mode()
        self.natural_frequency, self.damping_ratio = wn, zeta
        self.impulse_times, self.impulse_amplitudes = zvd_impulses(wn, zeta)
        _pack_linear(self, ControllerKind.ZVD, zvd_step, np.array([params.kp, 0.0, params.kd,
                     0.0]), self.impulse_times, self.impulse_amplitudes, name="zvd")  # fmt: skip

    @property
    def K(self) -> np.ndarray:
        """Equivalent state feedback on (e, θ, ė, θ̇): no sway terms."""
        p = self.params
        return self.total_mass * np.array([p.kp, 0.0, p.kd, 0.0])

    def _continuous_loop(self) -> np.ndarray:
        A, B = linearized_crane(self.nominal)
        F = -self.K[None, :]
        if self.params.feedforward is Feedforward.STATE:
            F = F + _state_feedforward_row(self.nominal)
        return A + B @ F

    def closed_loop_matrix(self) -> np.ndarray:
        """A_d − B_d K of the sampled linearised loop (incl. the linearised u_ff)."""
        A, B = linearized_crane(self.nominal)
        Ad, Bd = zoh_discretize(A, B, self.sample_period)
        F = -self.K[None, :]
        if self.params.feedforward is Feedforward.STATE:
            F = F + _state_feedforward_row(self.nominal)
        return Ad + Bd @ F

    def shaped_mode(self) -> tuple[float, float]:
        """(ω_n [rad/s], ζ) the shaper is designed for (class docstring)."""
        p, c, rope = self.params, self.nominal.crane, self.nominal.rope_length
        if p.shaped_mode is ShapedMode.FREE:
            wn, zeta = math.sqrt(c.gravity / rope * (1.0 + c.payload_mass / c.trolley_mass)), 0.0
        elif p.shaped_mode is ShapedMode.PENDULUM:
            wn, zeta = math.sqrt(c.gravity / rope), 0.0
        else:
            wn, zeta = _sway_mode(self._continuous_loop(), rope)
        if p.natural_frequency is not None:
            wn = float(p.natural_frequency)
        if p.damping_ratio is not None:
            zeta = float(p.damping_ratio)
        return wn, zeta

    def shaped_step(self, t: float) -> float:
        """y_s(t) [m] of the current transfer (NaN before the first sample).

        An impulse at t_0 + (n + f)·T_s (0 <= f < 1) is split between the samples n and
        n + 1 in the ratio (1 − f) : f, i.e. its step enters as (1 − f) at sample n and in
        full from sample n + 1. This linear-interpolation realisation keeps the impulses'
        centroid at the exact time, so timing on the T_s grid costs only O((ω T_s)²) of
        residual vibration instead of the O(ω T_s) of rounding each impulse to a sample.
        """
        start = self.state[PROC_STATE + ZvdState.START_TIME]
        y0 = self.state[PROC_STATE + ZvdState.START_Y]
        law = PROC_PARAMS + LinearParam.IMPULSE_TIMES
        frac = interpreted(shaped_fraction)(float(t), start, self.sample_period,
                                            self.parameter_vector, law, law + 3, 3)
        return float(y0 + (self.target_payload_y - y0) * frac)


def _sway_mode(a_cl: np.ndarray, rope: float) -> tuple[float, float]:
    """(ω_n, ζ) of the oscillatory closed-loop mode whose eigenvector is most sway."""
    eig, vec = np.linalg.eig(a_cl)
    best, score = None, -1.0
    for lam, v in zip(eig, vec.T, strict=True):
        if lam.imag <= 0.0:
            continue
        # share of the payload's displacement l·θ against the trolley's y in the mode
        s = abs(v[1]) * rope / (abs(v[0]) + abs(v[1]) * rope)
        if s > score:
            best, score = lam, s
    if best is None:
        raise SeacraneInputError("zvd: the linearised closed loop has no oscillatory sway mode")
    wn = abs(best)
    return float(wn), float(-best.real / wn)


BASELINES: dict[str, tuple[type, type]] = {
    "lqr": (LqrParameters, LqrController),
    "pd": (PdParameters, PdAntiSwayController),
    "zvd": (ZvdShaperParameters, ZvdShapedController),
}
"""Name → (parameters class, controller class) of each baseline."""
