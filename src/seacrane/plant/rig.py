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

import enum
import math
from dataclasses import dataclass

import numpy as np

from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted, jitable
from seacrane.validation import finite, non_negative, positive

__all__ = [
    "DriveParam",
    "drive_voltage",
    "drive_force",
    "DriveParameters",
    "EncoderParameters",
    "ImuParameters",
    "RigParameters",
]


class DriveParam(enum.IntEnum):
    """Layout of the drive vector (`DriveParameters.pack`)."""

    FORCE_PER_VOLT = 0
    """n k_t / (r R) [N/V]."""
    BACK_EMF_DAMPING = 1
    """n² k_t k_e / (r² R) [N·s/m]."""
    VISCOUS_FRICTION = 2
    """b [N·s/m]."""
    COULOMB_FRICTION = 3
    """F_c [N]."""
    FRICTION_VELOCITY = 4
    """v_s [m/s]."""
    VOLTAGE_LIMIT = 5
    """V_max [V]."""
    EMF_PER_VELOCITY = 6
    """k_e n / r [V·s/m]."""


DRIVE_SIZE = len(DriveParam)


@jitable
def drive_voltage(force: float, velocity_estimate: float, dp: np.ndarray, do: int) -> float:
    """Terminal voltage [V] that gives ``force`` [N] at ``velocity_estimate`` [m/s] by the
    inverted motor model, clipped to ±V_max (``dp[do:]``: `DriveParam` layout)."""
    v = (force / dp[do + DriveParam.FORCE_PER_VOLT]
         + dp[do + DriveParam.EMF_PER_VELOCITY] * velocity_estimate)
    limit = dp[do + DriveParam.VOLTAGE_LIMIT]
    return min(max(v, -limit), limit)


@jitable
def drive_force(voltage: float, velocity: float, dp: np.ndarray, do: int) -> float:
    """Net force on the trolley [N] at terminal ``voltage`` [V] and ``velocity`` [m/s]:
    motor force, back-EMF, viscous and regularised Coulomb friction."""
    return (
        dp[do + DriveParam.FORCE_PER_VOLT] * voltage
        - dp[do + DriveParam.BACK_EMF_DAMPING] * velocity
        - dp[do + DriveParam.VISCOUS_FRICTION] * velocity
        - dp[do + DriveParam.COULOMB_FRICTION]
        * math.tanh(velocity / dp[do + DriveParam.FRICTION_VELOCITY])
    )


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

    def pack(self) -> np.ndarray:
        """The drive as a `DriveParam` vector for the compiled loop."""
        out = np.zeros(DRIVE_SIZE)
        out[DriveParam.FORCE_PER_VOLT] = self.force_per_volt
        out[DriveParam.BACK_EMF_DAMPING] = self.back_emf_damping
        out[DriveParam.VISCOUS_FRICTION] = self.viscous_friction
        out[DriveParam.COULOMB_FRICTION] = self.coulomb_friction
        out[DriveParam.FRICTION_VELOCITY] = self.friction_velocity
        out[DriveParam.VOLTAGE_LIMIT] = self.voltage_limit
        emf = self.torque_constant * self.gear_ratio
        out[DriveParam.EMF_PER_VELOCITY] = emf / self.pulley_radius
        return out

    def voltage_for(self, force: float, velocity_estimate: float) -> float:
        """Terminal voltage [V] that produces ``force`` [N] at ``velocity_estimate`` [m/s],
        clipped to ±V_max (`drive_voltage`)."""
        fn = interpreted(drive_voltage)
        return float(fn(float(force), float(velocity_estimate), self.pack(), 0))

    def trolley_force(self, voltage: float, velocity: float) -> float:
        """Net force on the trolley [N] at terminal ``voltage`` [V] and ``velocity`` [m/s]
        (`drive_force`)."""
        return float(interpreted(drive_force)(float(voltage), float(velocity), self.pack(), 0))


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
