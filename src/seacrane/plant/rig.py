"""The laboratory test rig: DC-motor/belt trolley drive, encoders and the IMU (Sec. 4.2).

Drive
-----
The trolley is pulled by a belt over a pulley of radius r, driven by a DC motor through a
gear of ratio n (motor turns per pulley turn). The armature inductance is neglected (its
electrical time constant L/R is well below the 10 ms control period), so at a terminal
voltage V and trolley velocity v

.. math::

    i = \\frac{V - k_e n v / r}{R}, \\qquad
    F_{motor} = \\frac{n k_t}{r} i, \\qquad
    f = F_{motor} - b v - F_c \\tanh(v / v_s),

with viscous friction b and Coulomb friction F_c, regularised over v_s so that the plant
stays smooth for the RK4 integrator (an approximation of stick–slip: below |v| ≈ v_s the
friction acts like a viscous term of slope F_c/v_s). In SI units k_t [N·m/A] equals
k_e [V·s/rad].

Why v_s = 5 cm/s by default: with quantised encoders the closed loop chatters, and a
sharper friction kink (v_s = 1 mm/s) makes the fixed-step integration error near each
velocity reversal large enough to flip an encoder count now and then, after which the
trajectory — and every max-type metric — differs by 1–8 % when the integrator step is
halved. At v_s = 5 cm/s every metric of the rig scenarios changes by < 0.1 % (the
project's 0.5 % rule); at 1–3 cm/s by up to 1–5 %.

How a force command is realised: the drive electronics invert the motor model at the
controller's velocity estimate v̂,
V = R r F_cmd / (n k_t) + k_e n v̂ / r, clipped to ±V_max, and hold V over the sample (zero-
order hold on the *voltage*). The force the trolley feels then follows the true velocity
through the back-EMF, and friction is not compensated: these are the rig effects a
controller has to live with.

Sensors
-------
* Encoders quantise: trolley position in steps of ``trolley_resolution`` [m], rope angle in
  steps of ``rope_angle_resolution`` [rad] (rounding to the nearest count).
* The IMU (an MPU-6050 class sensor with on-board fusion) reports roll at the control rate
  with white noise of one-sided density ``noise_density`` [rad/√Hz] (per-sample standard
  deviation σ = density·√(f_s/2)), a constant ``bias`` [rad] and quantisation
  ``quantisation`` [rad]. Its noise draws from the sensor's own random stream.
* The controller's force is applied ``delay_samples`` control periods after the sample it
  was computed from (one sample of computation delay on the rig).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.validation import finite, non_negative, positive

__all__ = [
    "DriveParameters",
    "EncoderParameters",
    "ImuParameters",
    "RigParameters",
    "quantise",
    "ImuRollSensor",
]


@dataclass(frozen=True)
class DriveParameters:
    """DC motor, gear and belt of the trolley drive.

    Parameters
    ----------
    torque_constant : float
        k_t = k_e [N·m/A] = [V·s/rad], > 0.
    resistance : float
        Armature resistance R [Ω], > 0.
    pulley_radius : float
        Belt pulley radius r [m], > 0.
    gear_ratio : float
        n, motor turns per pulley turn [-], > 0.
    voltage_limit : float
        Supply limit V_max [V], > 0.
    viscous_friction : float
        b [N·s/m], >= 0.
    coulomb_friction : float
        F_c [N], >= 0.
    friction_velocity : float
        v_s of the tanh regularisation [m/s], > 0.
    """

    torque_constant: float = 0.06
    resistance: float = 1.0
    pulley_radius: float = 0.02
    gear_ratio: float = 10.0
    voltage_limit: float = 24.0
    viscous_friction: float = 2.0
    coulomb_friction: float = 2.0
    friction_velocity: float = 0.05

    def __post_init__(self) -> None:
        positive("rig.drive.torque_constant", self.torque_constant, "N m/A")
        positive("rig.drive.resistance", self.resistance, "ohm")
        positive("rig.drive.pulley_radius", self.pulley_radius, "m")
        positive("rig.drive.gear_ratio", self.gear_ratio)
        positive("rig.drive.voltage_limit", self.voltage_limit, "V")
        non_negative("rig.drive.viscous_friction", self.viscous_friction, "N s/m")
        non_negative("rig.drive.coulomb_friction", self.coulomb_friction, "N")
        positive("rig.drive.friction_velocity", self.friction_velocity, "m/s")

    @property
    def force_per_volt(self) -> float:
        """n k_t / (r R) [N/V]."""
        return self.gear_ratio * self.torque_constant / (self.pulley_radius * self.resistance)

    @property
    def back_emf_damping(self) -> float:
        """n² k_t k_e / (r² R) [N·s/m]: the electrical damping of a short-circuited drive."""
        return self.force_per_volt * self.torque_constant * self.gear_ratio / self.pulley_radius

    def voltage_for(self, force: float, velocity_estimate: float) -> float:
        """Terminal voltage [V] that produces ``force`` [N] at ``velocity_estimate`` [m/s],
        clipped to ±V_max."""
        v = force / self.force_per_volt + (
            self.torque_constant * self.gear_ratio * velocity_estimate / self.pulley_radius
        )
        return min(max(v, -self.voltage_limit), self.voltage_limit)

    def trolley_force(self, voltage: float, velocity: float) -> float:
        """Net force on the trolley [N] at terminal ``voltage`` [V] and ``velocity`` [m/s]."""
        return (
            self.force_per_volt * voltage
            - self.back_emf_damping * velocity
            - self.viscous_friction * velocity
            - self.coulomb_friction * math.tanh(velocity / self.friction_velocity)
        )


@dataclass(frozen=True)
class EncoderParameters:
    """Encoder resolutions.

    Parameters
    ----------
    trolley_resolution : float
        Trolley position per count [m], >= 0 (0 = ideal).
    rope_angle_resolution : float
        Rope angle per count [rad], >= 0 (0 = ideal).
    """

    trolley_resolution: float = 2 * math.pi * 0.02 / 4000  # 1000-line quadrature on r
    rope_angle_resolution: float = 2 * math.pi / 4000

    def __post_init__(self) -> None:
        non_negative("rig.encoders.trolley_resolution", self.trolley_resolution, "m")
        non_negative("rig.encoders.rope_angle_resolution", self.rope_angle_resolution, "rad")


@dataclass(frozen=True)
class ImuParameters:
    """IMU roll channel (MPU-6050 class, fused roll output).

    Parameters
    ----------
    noise_density : float
        One-sided white-noise density of the roll output [rad/√Hz], >= 0.
    bias : float
        Constant roll bias [rad].
    quantisation : float
        Output resolution [rad], >= 0 (0 = none).
    """

    noise_density: float = 1.5e-4
    bias: float = 0.0
    quantisation: float = math.radians(0.01)

    def __post_init__(self) -> None:
        non_negative("rig.imu.noise_density", self.noise_density, "rad/sqrt(Hz)")
        finite("rig.imu.bias", self.bias, "rad")
        non_negative("rig.imu.quantisation", self.quantisation, "rad")


@dataclass(frozen=True)
class RigParameters:
    """The simulated test rig.

    Parameters
    ----------
    drive : DriveParameters
        Motor, gear, belt, friction.
    encoders : EncoderParameters
        Trolley and rope-angle encoders.
    imu : ImuParameters
        Roll sensor.
    delay_samples : int
        Computation delay between a sample and the application of its force [samples].
    """

    drive: DriveParameters = DriveParameters()
    encoders: EncoderParameters = EncoderParameters()
    imu: ImuParameters = ImuParameters()
    delay_samples: int = 1

    def __post_init__(self) -> None:
        if (
            isinstance(self.delay_samples, bool)
            or not isinstance(self.delay_samples, int)
            or not 0 <= self.delay_samples <= 10
        ):
            raise SeacraneInputError(
                f"rig.delay_samples: must be an integer in [0, 10], got {self.delay_samples!r}"
            )


def quantise(value: float, resolution: float) -> float:
    """Round ``value`` to the nearest multiple of ``resolution`` (unchanged when 0)."""
    if resolution == 0.0:
        return value
    return round(value / resolution) * resolution


class ImuRollSensor:
    """IMU roll measurement: truth + bias + white noise, quantised.

    Parameters
    ----------
    params : ImuParameters
        Noise density, bias, quantisation.
    sample_rate : float
        Output rate f_s [Hz] (the control rate).
    rng : numpy.random.Generator
        The sensor's own random stream.
    """

    def __init__(self, params: ImuParameters, sample_rate: float, rng: np.random.Generator):
        self.params = params
        self.sigma = params.noise_density * math.sqrt(0.5 * positive("sample_rate", sample_rate))
        self.rng = rng

    def measure(self, roll: float) -> float:
        """One IMU sample of the true ``roll`` [rad]."""
        noisy = roll + self.params.bias + self.sigma * float(self.rng.standard_normal())
        return quantise(noisy, self.params.quantisation)
