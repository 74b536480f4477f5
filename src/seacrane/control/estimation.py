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

from dataclasses import dataclass

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.validation import finite, non_negative, positive

__all__ = ["RollKalmanParameters", "RollKalmanFilter", "transition_matrix", "OBSERVATION"]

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
    """

    sample_period: float = 0.01
    process_noise: tuple[float, float, float] = (0.1, 20.0, 10000.0)
    measurement_noise: float = 1.0
    initial_covariance: tuple[float, float, float] = (1.0, 1.0, 1.0)
    prediction_steps: int = 1

    def __post_init__(self) -> None:
        positive("estimator.sample_period", self.sample_period, "s")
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


class RollKalmanFilter:
    """Discrete Kalman filter for (φ, φ̇, φ̈) with k-step prediction (eqs. 5–8).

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
        self.A = transition_matrix(params.sample_period)
        self.Q = np.diag(params.process_noise)
        self.r = float(params.measurement_noise)
        self._a_pred = np.linalg.matrix_power(self.A, params.prediction_steps)
        self.reset()

    def reset(self) -> None:
        """Forget all measurements."""
        self.x = np.zeros(3)
        self.P = np.diag(self.params.initial_covariance)
        self.gain = np.zeros(3)
        self.started = False
        self.dropouts = 0

    def update(self, measured_roll: float) -> np.ndarray:
        """Process one roll sample [rad]; return the filtered (φ̂, φ̂̇, φ̂̈)."""
        z = float(measured_roll)
        if not self.started:
            if not np.isfinite(z):
                self.dropouts += 1
                return self.x.copy()
            self.x = np.array([z, 0.0, 0.0])
            self.started = True
        # prediction, eq. (7)
        x_pred = self.A @ self.x
        P_pred = self.A @ self.P @ self.A.T + self.Q
        if not np.isfinite(z):
            self.dropouts += 1
            self.x, self.P = x_pred, P_pred
            return self.x.copy()
        # update, eq. (8); H = [1 0 0] so H P H^T = P[0, 0]
        innovation_var = self.r + P_pred[0, 0]
        K = P_pred[:, 0] / innovation_var
        self.x = x_pred + K * (z - x_pred[0])
        self.P = P_pred - np.outer(K, P_pred[0, :])
        self.gain = K
        return self.x.copy()

    def predict(self, steps: int | None = None) -> np.ndarray:
        """k-step-ahead prediction A^k Φ̂_{k|k} (default k: ``params.prediction_steps``)."""
        if steps is None:
            return self._a_pred @ self.x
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
