"""Roll Kalman filter (paper eqs. 5–8)."""

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from seacrane.control.estimation import (
    OBSERVATION,
    RollKalmanFilter,
    RollKalmanParameters,
    transition_matrix,
)
from seacrane.errors import SeacraneInputError


def test_transition_matrix_is_eq6():
    a = transition_matrix(0.01)
    np.testing.assert_array_equal(a, [[1, 0.01, 0.5e-4], [0, 1, 0.01], [0, 0, 1]])
    np.testing.assert_array_equal(OBSERVATION, [[1, 0, 0]])


def test_steady_state_covariance_equals_dare():
    kf = RollKalmanFilter(RollKalmanParameters())
    p_inf = kf.steady_state_covariance()
    # a-priori Riccati: P = A P A' - A P H'(H P H' + r)^-1 H P A' + Q  ->  DARE(A', H', Q, r)
    ref = solve_discrete_are(kf.A.T, OBSERVATION.T, kf.Q, np.array([[kf.r]]))
    np.testing.assert_allclose(p_inf, ref, rtol=1e-8)


def test_filter_recursion_converges_to_dare_gain():
    kf = RollKalmanFilter(RollKalmanParameters())
    rng = np.random.default_rng(0)
    for z in rng.standard_normal(3000) * 0.01:
        kf.update(z)
    ref = solve_discrete_are(kf.A.T, OBSERVATION.T, kf.Q, np.array([[kf.r]]))
    k_ref = ref[:, 0] / (kf.r + ref[0, 0])
    np.testing.assert_allclose(kf.gain, k_ref, rtol=1e-8)


@pytest.mark.parametrize("sigma", [0.003, 0.01])
def test_estimate_error_below_measurement_noise(sigma):
    # noisy sinusoid, a filter tuned for it: the estimate beats the raw measurement
    ts, amp, w = 0.01, 0.02, 1.25
    t = np.arange(4000) * ts
    rng = np.random.default_rng(1)
    truth = amp * np.sin(w * t)
    z = truth + sigma * rng.standard_normal(t.size)
    for params in (
        RollKalmanParameters(measurement_noise=sigma**2, process_noise=(0.0, 0.0, 1e-6)),
        RollKalmanParameters(),  # the paper's tuning
    ):
        kf = RollKalmanFilter(params)
        est = np.array([kf.update(v)[0] for v in z])
        err = np.sqrt(np.mean((est[500:] - truth[500:]) ** 2))
        raw = np.sqrt(np.mean((z[500:] - truth[500:]) ** 2))
        assert err < raw, (params, err, raw)
    # the tuned filter is much better than the measurement
    kf = RollKalmanFilter(
        RollKalmanParameters(measurement_noise=sigma**2, process_noise=(0.0, 0.0, 1e-6))
    )
    est = np.array([kf.update(v) for v in z])
    assert np.sqrt(np.mean((est[500:, 0] - truth[500:]) ** 2)) < 0.5 * sigma
    # and, at the fig6 noise level, its rate estimate tracks the true rate
    if sigma > 0.003:
        return
    rate_err = np.sqrt(np.mean((est[500:, 1] - amp * w * np.cos(w * t[500:])) ** 2))
    assert rate_err < 0.3 * amp * w


def test_prediction_is_a_power_of_a():
    kf = RollKalmanFilter(RollKalmanParameters(prediction_steps=3))
    for z in (0.0, 0.001, 0.003, 0.006):
        kf.update(z)
    a3 = np.linalg.matrix_power(kf.A, 3)
    np.testing.assert_allclose(kf.predict(), a3 @ kf.x)
    np.testing.assert_allclose(kf.predict(0), kf.x)


def test_exact_quadratic_is_tracked_without_lag():
    # a constant-acceleration roll is in the model: the estimate converges to it exactly
    kf = RollKalmanFilter(RollKalmanParameters(process_noise=(0.0, 0.0, 0.0)))
    t = np.arange(3000) * 0.01
    for tk in t:
        est = kf.update(0.001 + 0.002 * tk + 0.5 * 0.003 * tk**2)
    np.testing.assert_allclose(est, [0.001 + 0.002 * t[-1] + 0.0015 * t[-1] ** 2,
                                     0.002 + 0.003 * t[-1], 0.003], rtol=1e-3, atol=1e-6)


def test_dropout_coasts_on_prediction():
    kf = RollKalmanFilter(RollKalmanParameters())
    for z in (0.0, 0.001, 0.002):
        kf.update(z)
    predicted = kf.A @ kf.x
    est = kf.update(float("nan"))
    np.testing.assert_allclose(est, predicted)
    assert kf.dropouts == 1


def test_reset_forgets():
    kf = RollKalmanFilter(RollKalmanParameters())
    a = [kf.update(z).copy() for z in (0.01, 0.02)]
    kf.reset()
    b = [kf.update(z).copy() for z in (0.01, 0.02)]
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"sample_period": 0.0}, "estimator.sample_period"),
        ({"measurement_noise": -1.0}, "estimator.measurement_noise"),
        ({"process_noise": (0.1, 20.0)}, "estimator.process_noise"),
        ({"process_noise": (0.1, -1.0, 3.0)}, "estimator.process_noise[1]"),
        ({"prediction_steps": -1}, "estimator.prediction_steps"),
    ],
)
def test_bad_parameters_name_the_field(kwargs, field):
    with pytest.raises(SeacraneInputError, match=field.replace("[", r"\[").replace("]", r"\]")):
        RollKalmanParameters(**kwargs)
