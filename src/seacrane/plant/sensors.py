"""What the rig measures: encoders and the roll sensor (components of the compiled loop).

In the paper's simulation study (Sec. 4.1) the encoders are ideal and the roll measurement
carries white noise ("15 % white noise", Fig. 6). seacrane models that noise as zero-mean
Gaussian white noise, independent from sample to sample, with standard deviation
``roll_noise_std`` [rad]; the built-in ``fig6`` scenario uses 15 % of the 0.02 rad roll
amplitude, σ = 0.003 rad. On the rig (`seacrane.plant.rig`) the encoders quantise and the
IMU adds a bias, white noise of a given density and quantisation.

Both are one measurement model, `roll_measurement`: quantise(φ + bias + σ·ν, q) with ν a
standard normal draw; the ideal sensor has bias = q = 0. The draws come from the sensor's
own random stream (`sensor_draws`), one per sample, so the sea and the noise never share
random numbers and the compiled and interpreted loops see the same draws.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from seacrane.jit import interpreted, jitable
from seacrane.validation import non_negative, positive

__all__ = [
    "SensorParameters",
    "SensorParam",
    "quantise",
    "roll_measurement",
    "encoder_position",
    "rope_encoder",
    "encoder_readings",
    "RollSensor",
    "ImuRollSensor",
]


@dataclass(frozen=True)
class SensorParameters:
    """Measurement model of the paper's simulation study.

    Parameters
    ----------
    roll_noise_std : float
        Standard deviation of the white noise added to each roll sample [rad], >= 0.
    """

    roll_noise_std: float = 0.0

    def __post_init__(self) -> None:
        non_negative("sensors.roll_noise_std", self.roll_noise_std, "rad")


class SensorParam(enum.IntEnum):
    """Layout of the sensor vector."""

    TROLLEY_RESOLUTION = 0
    """Trolley encoder count [m] (0: ideal)."""
    ROPE_ANGLE_RESOLUTION = 1
    """Rope-angle encoder count [rad] (0: ideal)."""
    ROLL_BIAS = 2
    """Roll sensor bias [rad]."""
    ROLL_NOISE_STD = 3
    """Per-sample standard deviation of the roll noise [rad]."""
    ROLL_QUANTISATION = 4
    """Roll sensor resolution [rad] (0: none)."""


SENSOR_SIZE = len(SensorParam)


@jitable
def quantise(value: float, resolution: float) -> float:
    """``value`` rounded to the nearest multiple of ``resolution`` (half to even, as
    Python's ``round``); unchanged when ``resolution`` is 0."""
    if resolution == 0.0:
        return value
    return float(np.rint(value / resolution)) * resolution


@jitable
def roll_measurement(roll: float, draw: float, sp: np.ndarray) -> float:
    """One roll sample [rad]: quantise(φ + bias + σ·draw, q) for the true roll ``roll``
    [rad] and a standard normal ``draw``."""
    noisy = roll + sp[SensorParam.ROLL_BIAS] + sp[SensorParam.ROLL_NOISE_STD] * draw
    return quantise(noisy, sp[SensorParam.ROLL_QUANTISATION])


@jitable
def encoder_readings(trolley_y: float, sway_theta: float, roll: float,
                     sp: np.ndarray) -> tuple[float, float]:  # fmt: skip
    """(y [m], θ* [rad]) read by the encoders: trolley position and the rope angle relative
    to the trolley, θ* = θ − φ, each quantised to its count."""
    return (quantise(trolley_y, sp[SensorParam.TROLLEY_RESOLUTION]),
            quantise(sway_theta - roll, sp[SensorParam.ROPE_ANGLE_RESOLUTION]))  # fmt: skip


@jitable
def encoder_position(value: float, sp: np.ndarray) -> float:
    """A linear axis encoder (trolley y, gantry x) [m]: ``value`` quantised to its count."""
    return quantise(value, sp[SensorParam.TROLLEY_RESOLUTION])


@jitable
def rope_encoder(sway_theta: float, sway_delta: float, roll: float, pitch: float,
                 sp: np.ndarray) -> tuple[float, float]:  # fmt: skip
    """The two-axis rope-angle encoder: the rope direction in the trolley's (the MH's)
    frame, exactly in 3-D.

    With the rope unit vector u(θ, δ) in the reference frame and the MH attitude
    R = R_y(ψ)·R_x(φ), the encoder sees u_s = Rᵀu and reads the angles (θ*, δ*) of the same
    parametrisation u_s = (−cos θ* sin δ*, sin θ*, −cos θ* cos δ*): θ* = asin(u_s,y),
    δ* = atan2(−u_s,x, −u_s,z) [rad], each quantised to its count. Without pitch and δ,
    θ* = θ − φ and δ* = 0 (`encoder_readings`).
    """
    ct, st = math.cos(sway_theta), math.sin(sway_theta)
    u0, u1, u2 = -ct * math.sin(sway_delta), st, -ct * math.cos(sway_delta)
    cps, sps = math.cos(pitch), math.sin(pitch)
    v0, v2 = cps * u0 - sps * u2, sps * u0 + cps * u2
    cph, sph = math.cos(roll), math.sin(roll)
    w1 = cph * u1 + sph * v2
    w2 = -sph * u1 + cph * v2
    w1 = min(max(w1, -1.0), 1.0)
    res = sp[SensorParam.ROPE_ANGLE_RESOLUTION]
    return quantise(math.asin(w1), res), quantise(math.atan2(-v0, -w2), res)


def _vector(bias: float, std: float, q: float, res_y: float = 0.0,
            res_rel: float = 0.0) -> np.ndarray:  # fmt: skip
    out = np.zeros(SENSOR_SIZE)
    out[SensorParam.TROLLEY_RESOLUTION] = res_y
    out[SensorParam.ROPE_ANGLE_RESOLUTION] = res_rel
    out[SensorParam.ROLL_BIAS] = bias
    out[SensorParam.ROLL_NOISE_STD] = std
    out[SensorParam.ROLL_QUANTISATION] = q
    return out


def imu_noise_std(noise_density: float, sample_rate: float) -> float:
    """Per-sample σ [rad] of white noise of one-sided density ``noise_density``
    [rad/√Hz] sampled at ``sample_rate`` [Hz]: σ = density·√(f_s/2)."""
    return noise_density * math.sqrt(0.5 * positive("sample_rate", sample_rate, "Hz"))


def pack_sensors(sensors: SensorParameters, rig: object | None,
                 sample_rate: float) -> np.ndarray:  # fmt: skip
    """The `SensorParam` vector of a scenario: the ideal sensors of Sec. 4.1, or the rig's
    encoders and IMU (a `seacrane.plant.rig.RigParameters`) sampled at ``sample_rate``."""
    if rig is None:
        return _vector(0.0, sensors.roll_noise_std, 0.0)
    imu, enc = rig.imu, rig.encoders  # type: ignore[attr-defined]
    return _vector(imu.bias, imu_noise_std(imu.noise_density, sample_rate), imu.quantisation,
                   enc.trolley_resolution, enc.rope_angle_resolution)  # fmt: skip


def sensor_draws(rng: np.random.Generator, samples: int,
                 pitch_rng: np.random.Generator | None = None) -> np.ndarray:  # fmt: skip
    """The IMU's standard normal draws, one per sample, from its own stream: the roll
    channel's, followed by the pitch channel's (from ``pitch_rng``) where the run has
    pitch."""
    roll = rng.standard_normal(samples)
    if pitch_rng is None:
        return roll
    return np.concatenate([roll, pitch_rng.standard_normal(samples)])


class RollSensor:
    """Roll measurement φ_m = φ + ν, ν ~ N(0, σ²) white (`roll_measurement`).

    Parameters
    ----------
    params : SensorParameters
        Noise level.
    rng : numpy.random.Generator
        The sensor's own random stream.
    """

    def __init__(self, params: SensorParameters, rng: np.random.Generator) -> None:
        self.params = params
        self.rng = rng
        self._sp = _vector(0.0, params.roll_noise_std, 0.0)

    def measure(self, roll: float) -> float:
        """One noisy sample of the true roll ``roll`` [rad]."""
        draw = float(self.rng.standard_normal())
        return float(interpreted(roll_measurement)(float(roll), draw, self._sp))


class ImuRollSensor:
    """IMU roll measurement: truth + bias + white noise, quantised (`roll_measurement`).

    Parameters
    ----------
    params : seacrane.plant.rig.ImuParameters
        Noise density, bias, quantisation.
    sample_rate : float
        Output rate f_s [Hz] (the control rate).
    rng : numpy.random.Generator
        The sensor's own random stream.
    """

    def __init__(self, params: object, sample_rate: float, rng: np.random.Generator) -> None:
        self.params = params
        self.sigma = imu_noise_std(params.noise_density, sample_rate)  # type: ignore[attr-defined]
        self.rng = rng
        self._sp = _vector(params.bias, self.sigma, params.quantisation)  # type: ignore[attr-defined]

    def measure(self, roll: float) -> float:
        """One IMU sample of the true ``roll`` [rad]."""
        draw = float(self.rng.standard_normal())
        return float(interpreted(roll_measurement)(float(roll), draw, self._sp))
