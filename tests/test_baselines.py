"""Baseline controllers (LQR, PD anti-sway, ZVD shaper): shaper maths, designs, closed loop."""

import math

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from seacrane.control.baselines import (
    Feedforward,
    LqrController,
    LqrParameters,
    PdAntiSwayController,
    PdParameters,
    ZvdShapedController,
    ZvdShaperParameters,
    linearized_crane,
    lqr_gain,
    nominal_feedforward,
    zoh_discretize,
    zvd_impulses,
)
from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.measurement import (
    Measurement,
    MeasurementProcessor,
    NominalModel,
    pack_nominal,
)
from seacrane.control.smc import (
    SlidingModeController,
    SlidingModeParameters,
    Switching,
    control_force,
)
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted
from seacrane.loop.metrics import payload_band_m, sway_band_rad, trolley_settle_time_s
from seacrane.loop.simulate import simulate
from seacrane.plant.model import CraneParameters, accelerations_scalar
from seacrane.study.scenarios import load_scenario

CRANE = CraneParameters(trolley_mass=4.5, payload_mass=1.0, crane_height=1.0)
NOMINAL = NominalModel(CRANE, 0.7)
TS = 0.01
CONTROLLERS = {
    "lqr": (LqrController, LqrParameters),
    "pd": (PdAntiSwayController, PdParameters),
    "zvd": (ZvdShapedController, ZvdShaperParameters),
}


# ---------------------------------------------------------------------------------------
# ZVD shaper


def test_zvd_textbook_values_undamped():
    w = 4.0
    t, a = zvd_impulses(w)
    np.testing.assert_allclose(a, [0.25, 0.5, 0.25], rtol=0, atol=1e-15)
    period = 2 * math.pi / w
    np.testing.assert_allclose(t, [0.0, period / 2, period], rtol=1e-14)


def test_zvd_values_at_damping_0_1():
    # K = exp(-0.1 pi / sqrt(0.99)) = 0.72925; amplitudes 1, 2K, K^2 over (1 + K)^2
    t, a = zvd_impulses(2.0, 0.1)
    np.testing.assert_allclose(a, [0.33441, 0.48774, 0.17784], atol=5e-5)
    assert a.sum() == pytest.approx(1.0, abs=1e-14)
    np.testing.assert_allclose(t, [0.0, 3.15742 / 2.0, 6.31484 / 2.0], rtol=1e-5)


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3, 0.9])
def test_zvd_amplitudes_sum_to_one_and_are_positive(zeta):
    _, a = zvd_impulses(3.0, zeta)
    assert a.sum() == pytest.approx(1.0, abs=1e-14)
    assert np.all(a > 0)


def residual_vibration(times, amplitudes, w, zeta=0.0):
    """Max |x − 1| after the last impulse of ẍ + 2ζω ẋ + ω² x = ω² u, u the shaped step.

    Exact superposition of the unit-step responses x_s(t) = 1 − e^{−ζωt}(cos ω_d t +
    ζω/ω_d sin ω_d t); evaluated over two periods, scaled back by the decay since the last
    impulse so that it compares with the unshaped step's amplitude 1.
    """
    wd = w * math.sqrt(1 - zeta * zeta)
    t = times[-1] + np.linspace(0.0, 4 * math.pi / wd, 4001)
    x = np.zeros_like(t)
    for ti, ai in zip(times, amplitudes, strict=True):
        tau = t - ti
        x += ai * (1 - np.exp(-zeta * w * tau) * (np.cos(wd * tau)
                                                   + zeta * w / wd * np.sin(wd * tau)))
    envelope = np.exp(-zeta * w * (t - times[-1]))
    return float(np.max(np.abs(x - 1.0) / envelope))


def test_unshaped_step_residual_is_one():
    assert residual_vibration(np.array([0.0]), np.array([1.0]), 4.0) == pytest.approx(1.0,
                                                                                       rel=1e-6)


def test_zvd_cancels_the_design_mode_and_is_insensitive_to_frequency_error():
    w = 4.139
    t, a = zvd_impulses(w)
    assert residual_vibration(t, a, w) < 1e-6
    for r in (0.9, 1.1):
        v = residual_vibration(t, a, r * w)
        assert v < 0.05, r
        assert v == pytest.approx(math.cos(math.pi / 2 * r) ** 2, rel=1e-3)  # ZVD = ZV²
    # zero derivative: the residual grows quadratically with the frequency error
    assert residual_vibration(t, a, 1.01 * w) < 1e-3
    # a ZV shaper (two impulses) has no such margin
    assert residual_vibration(np.array([0, math.pi / w]), np.array([0.5, 0.5]), 0.9 * w) > 0.15


def test_damped_zvd_cancels_the_damped_mode():
    w, zeta = 3.0, 0.1
    t, a = zvd_impulses(w, zeta)
    assert residual_vibration(t, a, w, zeta) < 1e-6
    t0, a0 = zvd_impulses(w)  # an undamped design does not
    assert residual_vibration(t0, a0, w, zeta) > 1e-2


@pytest.mark.parametrize(
    "args, field",
    [((0.0,), "zvd.natural_frequency"), ((float("nan"),), "zvd.natural_frequency"),
     ((3.0, 1.0), "zvd.damping_ratio"), ((3.0, -0.1), "zvd.damping_ratio")],
)
def test_zvd_bad_arguments(args, field):
    with pytest.raises(SeacraneInputError, match=field):
        zvd_impulses(*args)


def make(name, **kwargs):
    ctl_cls, par_cls = CONTROLLERS[name]
    return ctl_cls(par_cls(**kwargs), NOMINAL, 0.5, RollKalmanParameters())


def still(ctl, k, y=0.0, rel=0.0, roll=0.0):
    return ctl.step(Measurement(time=k * TS, trolley_y=y, rope_angle_rel=rel, roll=roll))


def test_zvd_digital_staircase_keeps_amplitudes_and_centroid():
    ctl = make("zvd")
    refs = [still(ctl, k, y=0.1).trolley_y_ref for k in range(300)]
    steps = np.diff(np.concatenate([[0.1], refs]))
    assert refs[0] == pytest.approx(0.1 + 0.4 * ctl.impulse_amplitudes[0])
    assert refs[-1] == pytest.approx(0.5, abs=1e-14)
    assert np.all(steps >= -1e-15)
    # every impulse is split over at most two samples, preserving its weight and time
    k = np.arange(steps.size)
    assert steps.sum() == pytest.approx(0.4)
    assert np.sum(k * TS * steps) / 0.4 == pytest.approx(
        float(ctl.impulse_amplitudes @ ctl.impulse_times), abs=1e-12)
    assert np.count_nonzero(steps > 1e-15) <= 5


def test_zvd_shaped_mode_choices():
    free = make("zvd", shaped_mode="free").shaped_mode()
    pend = make("zvd", shaped_mode="pendulum").shaped_mode()
    loop = make("zvd")
    assert free == (pytest.approx(math.sqrt(9.81 / 0.7 * (1 + 1 / 4.5))), 0.0)
    assert pend == (pytest.approx(math.sqrt(9.81 / 0.7)), 0.0)
    wn, zeta = loop.shaped_mode()
    assert wn < free[0] and abs(wn - pend[0]) < 0.1  # a stiff loop: near the pendulum's
    assert 0.0 < zeta < 0.2
    # it is an eigenvalue of the linearised trolley loop
    A, B = linearized_crane(NOMINAL)
    eig = np.linalg.eigvals(A - B @ loop.K[None, :])
    lam = complex(-zeta * wn, wn * math.sqrt(1 - zeta * zeta))
    assert np.min(np.abs(eig - lam)) < 1e-9
    over = make("zvd", natural_frequency=3.0, damping_ratio=0.05)
    assert over.shaped_mode() == (3.0, 0.05)
    np.testing.assert_allclose(over.impulse_times, zvd_impulses(3.0, 0.05)[0])


# ---------------------------------------------------------------------------------------
# linear model and LQR


def numerical_linearisation(eps=1e-6):
    def f(x, u):
        ydd, thdd, _ = accelerations_scalar(
            x[0], x[1], 0.0, x[2], x[3], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
            0.7, 0.0, 0.0, u, 4.5, 1.0, 9.81, 1.0, 0.0)
        return np.array([x[2], x[3], ydd, thdd])

    A = np.column_stack([(f(e * eps, 0.0) - f(-e * eps, 0.0)) / (2 * eps) for e in np.eye(4)])
    B = ((f(np.zeros(4), eps) - f(np.zeros(4), -eps)) / (2 * eps))[:, None]
    return A, B


def test_linearised_crane_is_the_jacobian_of_the_model():
    A, B = linearized_crane(NOMINAL)
    An, Bn = numerical_linearisation()
    np.testing.assert_allclose(A, An, atol=1e-6)
    np.testing.assert_allclose(B, Bn, atol=1e-8)


def test_zoh_discretisation_matches_scipy():
    A, B = linearized_crane(NOMINAL)
    Ad, Bd = zoh_discretize(A, B, TS)
    ref = scipy.signal.cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), TS, method="zoh")
    np.testing.assert_allclose(Ad, ref[0], atol=1e-13)
    np.testing.assert_allclose(Bd, ref[1], atol=1e-13)


def test_lqr_gain_matches_a_direct_dare_and_is_stable():
    params = LqrParameters()
    ctl = LqrController(params, NOMINAL, 0.5, RollKalmanParameters())
    A, B = numerical_linearisation()
    Ad, Bd, *_ = scipy.signal.cont2discrete((A, B, np.eye(4), np.zeros((4, 1))), TS)
    Q = np.diag([params.q_position, params.q_sway, params.q_velocity, params.q_sway_rate])
    R = np.array([[params.r_force]])
    P = scipy.linalg.solve_discrete_are(Ad, Bd, Q, R)
    K = np.linalg.inv(R + Bd.T @ P @ Bd) @ Bd.T @ P @ Ad
    np.testing.assert_allclose(ctl.K, K.ravel(), rtol=1e-6)
    eig = np.linalg.eigvals(ctl.closed_loop_matrix())
    assert np.max(np.abs(eig)) < 1.0
    np.testing.assert_allclose(np.linalg.eigvals(Ad - Bd @ K), eig, atol=1e-9)


def test_lqr_continuous_design_is_care_and_the_limit_of_the_discrete_one():
    params = LqrParameters(design="continuous")
    A, B = numerical_linearisation()
    Q, R = params.weights
    P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    kc = lqr_gain(params, NOMINAL, TS)
    np.testing.assert_allclose(kc, (np.linalg.inv(R) @ B.T @ P).ravel(), rtol=1e-6)
    ctl = LqrController(params, NOMINAL, 0.5, RollKalmanParameters())
    assert np.max(np.linalg.eigvals(ctl.closed_loop_matrix()).real) < 0.0
    kd_fast = lqr_gain(LqrParameters(), NOMINAL, 1e-5)
    np.testing.assert_allclose(kd_fast, kc, rtol=2e-3)
    # at T_s = 0.01 s the sampled design is measurably different (hold delay)
    assert not np.allclose(lqr_gain(LqrParameters(), NOMINAL, TS), kc, rtol=0.02)


def test_pd_is_state_feedback_with_total_mass_and_rejects_unstable_gains():
    ctl = make("pd", kp=6.0, kd=6.0, k_theta=12.0, k_theta_dot=1.5)
    np.testing.assert_allclose(ctl.K, 5.5 * np.array([6.0, -12.0, 6.0, -1.5]))
    out = still(ctl, 0, y=0.0)
    assert out.force == pytest.approx(5.5 * 6.0 * 0.5)  # first sample: e_y = −0.5, ẏ = 0
    assert np.max(np.abs(np.linalg.eigvals(ctl.closed_loop_matrix()))) < 1.0
    with pytest.raises(SeacraneInputError, match="pd: the gains give an unstable"):
        make("pd", k_theta_dot=-5.0)
    with pytest.raises(SeacraneInputError, match="zvd: the gains give an unstable"):
        make("zvd", kp=1e5, kd=1e3)


# ---------------------------------------------------------------------------------------
# shared measurement processing and the controller contract


def test_measurement_processor_reproduces_the_smc_processing():
    smc_params = SlidingModeParameters(velocity_filter_tau=0.03)
    smc = SlidingModeController(smc_params, NOMINAL, 0.5, RollKalmanParameters())
    proc = MeasurementProcessor(NOMINAL, 0.5, RollKalmanParameters(), roll_compensation=True,
                                velocity_filter_tau=0.03)
    rng = np.random.default_rng(1)
    for k in range(200):
        t = k * TS
        m = Measurement(time=t, trolley_y=0.3 * math.sin(t) + 1e-3 * rng.standard_normal(),
                        rope_angle_rel=0.05 * math.cos(3 * t),
                        roll=0.02 * math.sin(1.25 * t) + 3e-3 * rng.standard_normal())
        out, p = smc.step(m), proc.process(m)
        assert p.roll == out.roll_hat
        assert p.sway_theta == out.sway_theta_hat
        assert p.reference == (out.trolley_y_ref, out.trolley_y_ref_dot,
                               out.trolley_y_ref_ddot)
        yd, yd_dot, _ = p.reference
        s = (p.trolley_y_dot - yd_dot) + smc_params.k1 * (p.trolley_y - yd) \
            - smc_params.k2 * p.sway_theta
        assert s == pytest.approx(out.sliding, abs=1e-12)
        # the SMC's force from the processed estimates: checks ẏ, θ̇ and φ̂, φ̂̇, φ̂̈ too
        force = interpreted(control_force)(
            smc_params.k1, smc_params.k2, out.gain,
            smc_params.switching is Switching.SATURATION, smc_params.saturation_width,
            pack_nominal(NOMINAL), 0, *p.reference, p.trolley_y, p.trolley_y_dot,
            p.sway_theta, p.sway_theta_dot, p.roll, p.roll_dot, p.roll_ddot, 0.0)
        assert force == pytest.approx(out.force, rel=1e-12, abs=1e-9)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_drop_in_contract(name):
    ctl = make(name)
    a = still(ctl, 0)
    assert math.isnan(a.sliding) and math.isnan(a.sliding_dot) and math.isnan(a.gain)
    assert a.roll_hat == 0.0 and a.sway_theta_hat == 0.0 and math.isfinite(a.force)
    assert a.force > 0  # pushes the trolley towards the target
    for k in range(1, 20):
        still(ctl, k, y=0.01 * k, rel=-0.001 * k)
    ctl.reset()
    assert still(ctl, 0) == a
    with pytest.raises(SeacraneInputError, match="encoder values must be finite"):
        still(ctl, 1, y=float("nan"))
    out = still(ctl, 1, roll=float("nan"))  # a roll dropout coasts
    assert math.isfinite(out.force) and ctl.dropouts == 1


@pytest.mark.parametrize("name", CONTROLLERS)
def test_rolled_ship_reference_and_holding_force(name):
    # constant roll, trolley parked on the compensated reference, payload plumb: the
    # feedforward holds the trolley + payload against gravity along the tilted rail
    phi = 0.02
    yd = (0.5 + math.sin(phi)) / math.cos(phi)
    ctl = make(name)
    for k in range(400):
        out = still(ctl, k, y=yd, rel=-phi, roll=phi)
    assert out.trolley_y_ref == pytest.approx(yd, abs=1e-9)
    assert out.sway_theta_hat == pytest.approx(0.0, abs=1e-9)
    assert out.force == pytest.approx(5.5 * 9.81 * math.sin(phi), rel=1e-6)
    proc = MeasurementProcessor(NOMINAL, 0.5, RollKalmanParameters())
    assert nominal_feedforward(NOMINAL, Feedforward.NONE, proc.process(
        Measurement(time=4.0, trolley_y=yd, rope_angle_rel=-phi, roll=phi))) == 0.0


def test_state_feedforward_cancels_the_payload_reaction():
    proc = MeasurementProcessor(NOMINAL, 0.5, RollKalmanParameters())
    p = proc.process(Measurement(time=0.0, trolley_y=0.5, rope_angle_rel=0.01, roll=0.0))
    assert nominal_feedforward(NOMINAL, Feedforward.REFERENCE, p) == 0.0
    assert nominal_feedforward(NOMINAL, Feedforward.STATE, p) == pytest.approx(
        -1.0 * 9.81 * math.sin(0.01) * math.cos(0.01), rel=1e-9)


@pytest.mark.parametrize(
    "cls, kwargs, field",
    [
        (LqrParameters, {"q_position": 0.0}, "lqr.q_position: must be > 0"),
        (LqrParameters, {"q_sway": -1.0}, "lqr.q_sway: must be >= 0"),
        (LqrParameters, {"q_velocity": float("inf")}, "lqr.q_velocity"),
        (LqrParameters, {"q_sway_rate": -1.0}, "lqr.q_sway_rate"),
        (LqrParameters, {"r_force": 0.0}, "lqr.r_force: must be > 0"),
        (LqrParameters, {"design": "h-infinity"}, "lqr.design: must be one of"),
        (LqrParameters, {"feedforward": "some"}, "lqr.feedforward"),
        (LqrParameters, {"roll_compensation": "yes"}, "lqr.roll_compensation"),
        (LqrParameters, {"velocity_filter_tau": -0.1}, "lqr.velocity_filter_tau"),
        (PdParameters, {"kp": 0.0}, "pd.kp: must be > 0"),
        (PdParameters, {"kd": -1.0}, "pd.kd"),
        (PdParameters, {"k_theta": float("nan")}, "pd.k_theta"),
        (PdParameters, {"k_theta_dot": "x"}, "pd.k_theta_dot"),
        (PdParameters, {"feedforward": 1}, "pd.feedforward"),
        (ZvdShaperParameters, {"kp": -1.0}, "zvd.kp"),
        (ZvdShaperParameters, {"kd": 0.0}, "zvd.kd"),
        (ZvdShaperParameters, {"shaped_mode": "rope"}, "zvd.shaped_mode"),
        (ZvdShaperParameters, {"natural_frequency": 0.0}, "zvd.natural_frequency"),
        (ZvdShaperParameters, {"damping_ratio": 1.0}, "zvd.damping_ratio"),
    ],
)
def test_bad_parameters_name_the_field(cls, kwargs, field):
    with pytest.raises(SeacraneInputError, match=field):
        cls(**kwargs)


# ---------------------------------------------------------------------------------------
# closed loop with the real simulator


def closed_loop(monkeypatch, scenario_id, name, duration=12.0, **kwargs):
    ctl_cls, par_cls = CONTROLLERS[name]
    params = par_cls(**kwargs)
    sc = load_scenario(scenario_id).with_simulation(duration=duration)
    result = simulate(sc, ctl_cls(params, sc.nominal, sc.target_payload_y, sc.estimator))
    assert result.status == "ok"
    return result


@pytest.mark.parametrize("name", CONTROLLERS)
def test_still_ship_transfer(monkeypatch, name):
    r = closed_loop(monkeypatch, "fig4", name)
    settle = trolley_settle_time_s(r)
    assert settle <= 6.0, settle  # NaN (never settled) fails too
    assert abs(r["trolley_y"][-1] - 0.5) <= 0.01
    assert sway_band_rad(r) < 0.01
    assert np.all(np.isnan(r["sliding"]))


@pytest.mark.parametrize("name", CONTROLLERS)
def test_roll_compensation_shrinks_the_payload_band(monkeypatch, name):
    comp = payload_band_m(closed_loop(monkeypatch, "fig5", name))
    plain = payload_band_m(closed_loop(monkeypatch, "fig5", name, roll_compensation=False))
    assert comp < 0.5 * plain, (comp, plain)
