"""SMC / FSMC controller: the control law, the surface dynamics of eq. (24), measurements."""

import math

import numpy as np
import pytest

from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.measurement import Measurement, NominalModel, pack_nominal
from seacrane.control.smc import (
    SlidingModeController,
    SlidingModeParameters,
    Switching,
    control_force,
    sliding_function,
    switching_function,
)
from seacrane.errors import SeacraneInputError
from seacrane.plant.model import CraneParameters, accelerations_scalar

CRANE = CraneParameters(trolley_mass=4.5, payload_mass=1.0, crane_height=1.0)


def test_switching_functions():
    assert switching_function(0.3, False, 0.5) == 1.0
    assert switching_function(-1e-9, False, 0.5) == -1.0
    assert switching_function(0.0, False, 0.5) == 0.0
    assert switching_function(0.25, True, 0.5) == 0.5
    assert switching_function(-0.7, True, 0.5) == -1.0


def closed_loop_jacobian(params, rope, kappa, y_target=0.5, eps=1e-6):
    """Numerical Jacobian of the continuous closed loop (exact states, still ship)."""
    nominal = NominalModel(CRANE, rope)

    def f(x):
        y, th, yd, thd = x
        u = control_force(params.k1, params.k2, kappa,
                          params.switching is Switching.SATURATION, params.saturation_width,
                          pack_nominal(nominal), 0, y_target, 0.0, 0.0, y, yd, th, thd,
                          0.0, 0.0, 0.0, 0.0)
        ydd, thdd, _ = accelerations_scalar(y, th, 0.0, yd, thd, 0.0, 0.0, 0.0, 0.0, 0.0,
                                            0.0, 0.0, 0.0, rope, 0.0, 0.0, u, 4.5, 1.0, 9.81,
                                            1.0, 0.0)
        return np.array([yd, thd, ydd, thdd])

    x0 = np.array([y_target, 0.0, 0.0, 0.0])
    assert np.allclose(f(x0), 0.0, atol=1e-12)  # the target is an equilibrium
    jac = np.empty((4, 4))
    for j in range(4):
        dx = np.zeros(4)
        dx[j] = eps
        jac[:, j] = (f(x0 + dx) - f(x0 - dx)) / (2 * eps)
    return jac


@pytest.mark.parametrize("rope", [0.5, 0.7, 0.85])
@pytest.mark.parametrize("k1, k2", [(1.83, 2.5), (0.7, 1.1)])
def test_linearised_loop_on_the_surface_has_the_polynomial_of_eq24(rope, k1, k2):
    # with sat(s, λ) and constant κ, s obeys ṡ = −(κ/λ)s near the target; the remaining
    # three poles are the sliding-surface dynamics, whose characteristic polynomial is
    # p³ + (k2/l + k1)p² + (g/l)p + g·k1/l (eq. 24)
    params = SlidingModeParameters(k1=k1, k2=k2, fuzzy=False, saturation_width=0.5)
    kappa = 45.0
    eig = np.sort_complex(np.linalg.eigvals(closed_loop_jacobian(params, rope, kappa)))
    g = 9.81
    expected = np.sort_complex(np.concatenate([
        np.roots([1.0, k2 / rope + k1, g / rope, g * k1 / rope]), [-kappa / 0.5]
    ]))
    np.testing.assert_allclose(eig, expected, rtol=1e-6, atol=1e-6)
    assert np.all(eig.real < 0)


def test_sliding_function_is_eq11():
    p = SlidingModeParameters()
    s = sliding_function(p.k1, p.k2, -0.5, 0.1, 0.02)
    assert s == pytest.approx(0.1 + 1.83 * -0.5 - 2.5 * 0.02)


def make_controller(**kwargs):
    return SlidingModeController(SlidingModeParameters(**kwargs), NominalModel(CRANE, 0.7), 0.5,
                                 RollKalmanParameters())


def test_fsmc_gain_is_K_outside_the_layer_and_fuzzy_inside():
    ctl = make_controller()
    assert ctl.gain(0.31, 0.0) == 45.0
    assert ctl.gain(-0.5, 1.0) == 45.0
    assert ctl.gain(0.0, 0.0) == pytest.approx(12.5)
    assert ctl.gain(0.1, 0.5) == pytest.approx(2420 / 111)
    smc = make_controller(fuzzy=False)
    assert smc.gain(0.0, 0.0) == 45.0


def test_controller_uses_the_rope_encoder_plus_the_roll_estimate():
    # ship rolled by a constant 0.01 rad, payload hanging plumb (θ = 0): the encoder sees
    # θ* = −0.01 and the controller's absolute sway estimate must be ≈ 0 once the filter
    # has converged
    ctl = make_controller()
    for k in range(300):
        out = ctl.step(Measurement(time=k * 0.01, trolley_y=0.5, rope_angle_rel=-0.01,
                                   roll=0.01))
    assert out.sway_theta_hat == pytest.approx(0.0, abs=1e-6)
    assert out.roll_hat == pytest.approx(0.01, abs=1e-6)
    # compensated reference: (Y_d + h sin φ) / cos φ
    assert out.trolley_y_ref == pytest.approx((0.5 + math.sin(0.01)) / math.cos(0.01), abs=1e-6)


def test_first_sample_and_reset():
    ctl = make_controller()
    m = Measurement(time=0.0, trolley_y=0.0, rope_angle_rel=0.0, roll=0.0)
    a = ctl.step(m)
    assert a.sliding == pytest.approx(-1.83 * 0.5)
    assert a.gain == 45.0 and a.sliding_dot == 0.0
    ctl.step(Measurement(time=0.01, trolley_y=0.01, rope_angle_rel=0.0, roll=0.0))
    ctl.reset()
    assert ctl.step(m) == a


def test_nan_encoder_is_rejected_and_nan_roll_coasts():
    ctl = make_controller()
    with pytest.raises(SeacraneInputError, match="encoder values must be finite"):
        ctl.step(Measurement(time=0.0, trolley_y=float("nan"), rope_angle_rel=0.0, roll=0.0))
    ctl.step(Measurement(time=0.0, trolley_y=0.0, rope_angle_rel=0.0, roll=0.0))
    out = ctl.step(Measurement(time=0.01, trolley_y=0.0, rope_angle_rel=0.0,
                               roll=float("nan")))
    assert math.isfinite(out.force)
    assert ctl.dropouts == 1


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"k1": 0.0}, "controller.k1"),
        ({"k2": -1.0}, "controller.k2"),
        ({"switching_gain": float("nan")}, "controller.switching_gain"),
        ({"boundary_layer": 0.0}, "controller.boundary_layer"),
        ({"switching": "tanh"}, "controller.switching"),
        ({"sliding_range": (0.3, -0.3)}, "controller.sliding_range"),
        ({"velocity_filter_tau": -0.1}, "controller.velocity_filter_tau"),
    ],
)
def test_bad_controller_parameters(kwargs, field):
    with pytest.raises(SeacraneInputError, match=field):
        SlidingModeParameters(**kwargs)
