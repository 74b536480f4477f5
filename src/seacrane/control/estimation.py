"""Kalman estimation and prediction of the mobile harbour's roll (paper Sec. 3.2).

The roll is modelled as a constant-acceleration process sampled at T_s,

.. math::

    \\Phi_{k+1} = A \\Phi_k + \\varpi_k, \\qquad y_k = H \\Phi_k + \\nu_k,

    A = \\begin{bmatrix} 1 & T_s & T_s^2/2 \\\\ 0 & 1 & T_s \\\\ 0 & 0 & 1 \\end{bmatrix},
    \\quad H = [1\\ 0\\ 0],

with :math:`\\Phi = (\\phi, \\dot\\phi, \\ddot\\phi)^T`, process noise covariance Q and
measurement noise variance r (eqs. 5–6). Each sample runs the prediction (eq. 7) and the
update (eq. 8); `predict` returns the k-step-ahead prediction :math:`A^k\\hat\\Phi_{k|k}`.

Example
-------
>>> kf = RollKalmanFilter(RollKalmanParameters())
>>> est = kf.update(0.01)
>>> est.shape
(3,)
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted, jitable
from seacrane.validation import finite, non_negative, positive

__all__ = [
    "RollKalmanParameters",
    "RollKalmanFilter",
    "KalmanParam",
    "KalmanState",
    "kalman_update",
    "kalman_predict",
    "pack_kalman",
    "initial_kalman_state",
    "transition_matrix",
    "OBSERVATION",
]

OBSERVATION = np.array([[1.0, 0.0, 0.0]])
"""H of eq. (6): the roll angle is observed."""


def transition_matrix(sample_period: float) -> np.ndarray:
    """A of eq. (6) for a sample period T_s [s]."""
    ts = sample_period
    return np.array([[1.0, ts, 0.5 * ts * ts], [0.0, 1.0, ts], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class RollKalmanParameters:
    """Tuning of the roll Kalman filter (defaults: the paper's Sec. 4.1).

    Parameters
    ----------
    sample_period : float
        T_s [s], > 0.
    process_noise : tuple of float
        Diagonal of Q: variances of (φ [rad²], φ̇ [rad²/s²], φ̈ [rad²/s⁴]) per sample.
    measurement_noise : float
        r, variance of the roll measurement [rad²], > 0.
    initial_covariance : tuple of float
        Diagonal of P_0 [rad², rad²/s², rad²/s⁴].
    prediction_steps : int
        k of the k-step-ahead prediction used downstream (0 = filtered estimate).
    base : RollKalmanParameters or None
        The tuning of the three filters of the base's surge [m], sway [m] and yaw [rad]
        (`seacrane.control.measurement`, base compensation; its variances in m² and the
        like); its ``sample_period`` must be this one's. None: this filter's tuning.
    """

    sample_period: float = 0.01
    process_noise: tuple[float, float, float] = (0.1, 20.0, 10000.0)
    measurement_noise: float = 1.0
    initial_covariance: tuple[float, float, float] = (1.0, 1.0, 1.0)
    prediction_steps: int = 1
    base: RollKalmanParameters | None = None

    def __post_init__(self) -> None:
        positive("estimator.sample_period", self.sample_period, "s")
        if self.base is not None:
            if not isinstance(self.base, RollKalmanParameters) or self.base.base is not None:
                raise SeacraneInputError("estimator.base: must be a filter tuning (the keys "
                                         "of [estimator], without base)")  # fmt: skip
            if self.base.sample_period != self.sample_period:
                raise SeacraneInputError(
                    f"estimator.base.sample_period: must be the control period "
                    f"{self.sample_period:g} s, got {self.base.sample_period:g} s")
        for name in ("process_noise", "initial_covariance"):
            values = tuple(getattr(self, name))
            if len(values) != 3:
                raise SeacraneInputError(
                    f"estimator.{name}: must be 3 variances (roll, rate, acceleration), "
                    f"got {len(values)}"
                )
            for i, v in enumerate(values):
                non_negative(f"estimator.{name}[{i}]", v)
            object.__setattr__(self, name, tuple(float(v) for v in values))
        positive("estimator.measurement_noise", self.measurement_noise, "rad^2")
        if (
            isinstance(self.prediction_steps, bool)
            or not isinstance(self.prediction_steps, int)
            or self.prediction_steps < 0
        ):
            raise SeacraneInputError(
                f"estimator.prediction_steps: must be an integer >= 0, got "
                f"{self.prediction_steps!r}"
            )


class KalmanParam(enum.IntEnum):
    """Layout of the filter's parameter vector (`pack_kalman`): row-major 3×3 blocks."""

    A = 0
    """Transition matrix A of eq. (6) (9 entries)."""
    Q = 9
    """Process noise covariance Q (9 entries)."""
    R = 18
    """Measurement noise variance r [rad²]."""
    A_PREDICT = 19
    """A^k of the k-step prediction (9 entries)."""
    P0 = 28
    """Initial covariance P_0 (9 entries)."""


KALMAN_SIZE = KalmanParam.P0 + 9


class KalmanState(enum.IntEnum):
    """Layout of the filter's state vector (`initial_kalman_state`)."""

    X = 0
    """Estimate (φ̂, φ̂̇, φ̂̈) (3 entries)."""
    P = 3
    """Covariance P (9 entries, row-major)."""
    STARTED = 12
    """1 once the first finite measurement initialised the state."""
    DROPOUTS = 13
    """Number of non-finite measurements (coasted samples)."""
    GAIN = 14
    """Kalman gain of the last update (3 entries)."""


KALMAN_STATE_SIZE = KalmanState.GAIN + 3


def pack_kalman(params: RollKalmanParameters) -> np.ndarray:
    """The `KalmanParam` vector of a filter tuning."""
    a = transition_matrix(params.sample_period)
    out = np.zeros(KALMAN_SIZE)
    out[KalmanParam.A : KalmanParam.A + 9] = a.ravel()
    out[KalmanParam.Q : KalmanParam.Q + 9] = np.diag(params.process_noise).ravel()
    out[KalmanParam.R] = params.measurement_noise
    out[KalmanParam.A_PREDICT : KalmanParam.A_PREDICT + 9] = np.linalg.matrix_power(
        a, params.prediction_steps).ravel()
    out[KalmanParam.P0 : KalmanParam.P0 + 9] = np.diag(params.initial_covariance).ravel()
    return out


def initial_kalman_state(kp: np.ndarray) -> np.ndarray:
    """A fresh `KalmanState` (no measurement yet; P = P_0)."""
    out = np.zeros(KALMAN_STATE_SIZE)
    out[KalmanState.P : KalmanState.P + 9] = kp[KalmanParam.P0 : KalmanParam.P0 + 9]
    return out


@jitable
def kalman_update(ks: np.ndarray, so: int, kp: np.ndarray, po: int, z: float) -> None:
    """Process one roll sample ``z`` [rad] (eqs. 7–8), updating the state in place.

    The state is ``ks[so:]`` (`KalmanState`), the parameters ``kp[po:]`` (`KalmanParam`):
    the filter lives inside a controller's vectors, addressed by offset (no slices: a
    slice costs an atomic reference count in compiled code).

    The first finite sample initialises the state to (z, 0, 0) and is then processed as an
    ordinary update. A non-finite sample (a dropout) skips the update: the filter coasts on
    its prediction (before the first finite sample it does nothing).
    """
    finite_z = math.isfinite(z)
    if ks[so + KalmanState.STARTED] == 0.0:
        if not finite_z:
            ks[so + KalmanState.DROPOUTS] += 1.0
            return
        ks[so + KalmanState.X] = z
        ks[so + KalmanState.X + 1] = 0.0
        ks[so + KalmanState.X + 2] = 0.0
        ks[so + KalmanState.STARTED] = 1.0
    a, q = po + KalmanParam.A, po + KalmanParam.Q
    p, x = so + KalmanState.P, so + KalmanState.X
    a00, a01, a02 = kp[a], kp[a + 1], kp[a + 2]
    a10, a11, a12 = kp[a + 3], kp[a + 4], kp[a + 5]
    a20, a21, a22 = kp[a + 6], kp[a + 7], kp[a + 8]
    x0, x1, x2 = ks[x], ks[x + 1], ks[x + 2]
    p00, p01, p02 = ks[p], ks[p + 1], ks[p + 2]
    p10, p11, p12 = ks[p + 3], ks[p + 4], ks[p + 5]
    p20, p21, p22 = ks[p + 6], ks[p + 7], ks[p + 8]
    # prediction, eq. (7): x⁻ = A x, P⁻ = (A P) Aᵀ + Q
    xp0 = a00 * x0 + a01 * x1 + a02 * x2
    xp1 = a10 * x0 + a11 * x1 + a12 * x2
    xp2 = a20 * x0 + a21 * x1 + a22 * x2
    b00 = a00 * p00 + a01 * p10 + a02 * p20
    b01 = a00 * p01 + a01 * p11 + a02 * p21
    b02 = a00 * p02 + a01 * p12 + a02 * p22
    b10 = a10 * p00 + a11 * p10 + a12 * p20
    b11 = a10 * p01 + a11 * p11 + a12 * p21
    b12 = a10 * p02 + a11 * p12 + a12 * p22
    b20 = a20 * p00 + a21 * p10 + a22 * p20
    b21 = a20 * p01 + a21 * p11 + a22 * p21
    b22 = a20 * p02 + a21 * p12 + a22 * p22
    q00 = (b00 * a00 + b01 * a01 + b02 * a02) + kp[q]
    q01 = (b00 * a10 + b01 * a11 + b02 * a12) + kp[q + 1]
    q02 = (b00 * a20 + b01 * a21 + b02 * a22) + kp[q + 2]
    q10 = (b10 * a00 + b11 * a01 + b12 * a02) + kp[q + 3]
    q11 = (b10 * a10 + b11 * a11 + b12 * a12) + kp[q + 4]
    q12 = (b10 * a20 + b11 * a21 + b12 * a22) + kp[q + 5]
    q20 = (b20 * a00 + b21 * a01 + b22 * a02) + kp[q + 6]
    q21 = (b20 * a10 + b21 * a11 + b22 * a12) + kp[q + 7]
    q22 = (b20 * a20 + b21 * a21 + b22 * a22) + kp[q + 8]
    if finite_z:  # update, eq. (8); H = [1 0 0], so H P⁻ Hᵀ = P⁻[0, 0]
        iv = kp[po + KalmanParam.R] + q00
        g0, g1, g2 = q00 / iv, q10 / iv, q20 / iv
        innov = z - xp0
        ks[x], ks[x + 1], ks[x + 2] = xp0 + g0 * innov, xp1 + g1 * innov, xp2 + g2 * innov
        ks[p], ks[p + 1], ks[p + 2] = q00 - g0 * q00, q01 - g0 * q01, q02 - g0 * q02
        ks[p + 3], ks[p + 4], ks[p + 5] = q10 - g1 * q00, q11 - g1 * q01, q12 - g1 * q02
        ks[p + 6], ks[p + 7], ks[p + 8] = q20 - g2 * q00, q21 - g2 * q01, q22 - g2 * q02
        gk = so + KalmanState.GAIN
        ks[gk], ks[gk + 1], ks[gk + 2] = g0, g1, g2
    else:  # dropout: coast on the prediction
        ks[so + KalmanState.DROPOUTS] += 1.0
        ks[x], ks[x + 1], ks[x + 2] = xp0, xp1, xp2
        ks[p], ks[p + 1], ks[p + 2] = q00, q01, q02
        ks[p + 3], ks[p + 4], ks[p + 5] = q10, q11, q12
        ks[p + 6], ks[p + 7], ks[p + 8] = q20, q21, q22


@jitable
def kalman_predict(ks: np.ndarray, so: int, kp: np.ndarray,
                   po: int) -> tuple[float, float, float]:  # fmt: skip
    """The k-step-ahead prediction A^k Φ̂_{k|k} = (φ, φ̇, φ̈) [rad, rad/s, rad/s²] of the
    filter at ``ks[so:]``, ``kp[po:]``."""
    a, x = po + KalmanParam.A_PREDICT, so + KalmanState.X
    return (kp[a] * ks[x] + kp[a + 1] * ks[x + 1] + kp[a + 2] * ks[x + 2],
            kp[a + 3] * ks[x] + kp[a + 4] * ks[x + 1] + kp[a + 5] * ks[x + 2],
            kp[a + 6] * ks[x] + kp[a + 7] * ks[x + 1] + kp[a + 8] * ks[x + 2])  # fmt: skip


class RollKalmanFilter:
    """Discrete Kalman filter for (φ, φ̇, φ̈) with k-step prediction (eqs. 5–8).

    A thin wrapper holding the `KalmanState` of `kalman_update` / `kalman_predict`, the
    functions the compiled loop runs.

    Parameters
    ----------
    params : RollKalmanParameters
        Filter tuning.

    Notes
    -----
    The first measurement initialises the state to (y_0, 0, 0) with covariance P_0 and is
    then processed as an ordinary update. A non-finite measurement (a sensor dropout) skips
    the update: the filter coasts on its prediction, which is the documented fallback.
    """

    def __init__(self, params: RollKalmanParameters) -> None:
        self.params = params
        self.packed = pack_kalman(params)
        self.A = transition_matrix(params.sample_period)
        self.Q = np.diag(params.process_noise)
        self.r = float(params.measurement_noise)
        self.reset()

    def reset(self) -> None:
        """Forget all measurements."""
        self.state = initial_kalman_state(self.packed)

    @property
    def x(self) -> np.ndarray:
        """Current estimate (φ̂ [rad], φ̂̇ [rad/s], φ̂̈ [rad/s²]) (a copy)."""
        return self.state[KalmanState.X : KalmanState.X + 3].copy()

    @property
    def P(self) -> np.ndarray:
        """Current covariance (3×3, a copy)."""
        return self.state[KalmanState.P : KalmanState.P + 9].reshape(3, 3).copy()

    @property
    def started(self) -> bool:
        """True once a finite measurement initialised the estimate."""
        return bool(self.state[KalmanState.STARTED])

    @property
    def gain(self) -> np.ndarray:
        """Kalman gain K of the last update (a copy; zeros before the first)."""
        return self.state[KalmanState.GAIN : KalmanState.GAIN + 3].copy()

    @property
    def dropouts(self) -> int:
        """Non-finite measurements so far."""
        return int(self.state[KalmanState.DROPOUTS])

    def update(self, measured_roll: float) -> np.ndarray:
        """Process one roll sample [rad]; return the filtered (φ̂, φ̂̇, φ̂̈)."""
        interpreted(kalman_update)(self.state, 0, self.packed, 0, float(measured_roll))
        return self.x

    def predict(self, steps: int | None = None) -> np.ndarray:
        """k-step-ahead prediction A^k Φ̂_{k|k} (default k: ``params.prediction_steps``)."""
        if steps is None:
            return np.array(interpreted(kalman_predict)(self.state, 0, self.packed, 0))
        if steps < 0:
            raise SeacraneInputError(f"estimator.prediction_steps: must be >= 0, got {steps}")
        return np.linalg.matrix_power(self.A, steps) @ self.x

    def steady_state_covariance(self, iterations: int = 20000, tol: float = 1e-13) -> np.ndarray:
        """Iterate the Riccati recursion of eqs. (7)–(8) to the a-priori steady state P_∞."""
        P = np.diag(self.params.initial_covariance)
        for _ in range(iterations):
            P_pred = self.A @ P @ self.A.T + self.Q
            K = P_pred[:, 0] / (self.r + P_pred[0, 0])
            P_new = P_pred - np.outer(K, P_pred[0, :])
            if np.max(np.abs(P_new - P)) <= tol * max(1.0, np.max(np.abs(P))):
                P = P_new
                break
            P = P_new
        finite("estimator.steady_state", float(P[0, 0]))
        return self.A @ P @ self.A.T + self.Q
