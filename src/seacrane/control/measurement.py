"""What a controller knows: the rig's measurements and how every controller processes them.

The controller sees only what a rig measures (`Measurement`): the trolley encoder y, the rope
encoder θ* (rope angle relative to the trolley; θ = θ* + φ, Sec. 3.3) and a roll
measurement. `MeasurementProcessor` turns each sample into estimates, identically for the
SMC/FSMC and every baseline (a fair comparison needs the same information):

1. the Kalman roll filter of eqs. (5)–(8) gives φ̂, φ̂̇, φ̂̈, and its ``prediction_steps``
   prediction;
2. the trolley reference (y_d, ẏ_d, ÿ_d) is eq. (4) with the predicted roll, or the constant
   Y_d without compensation;
3. the absolute sway is θ = θ* + φ̂, and the velocities are backward differences of the
   encoder samples, ẏ = Δy/T_s and θ̇ = Δθ*/T_s + φ̂̇ (optionally low-passed; zero at the
   first sample).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from seacrane.control.estimation import RollKalmanFilter, RollKalmanParameters
from seacrane.control.trajectory import compensated_reference, uncompensated_reference
from seacrane.errors import SeacraneInputError
from seacrane.plant.model import CraneParameters
from seacrane.validation import finite, non_negative, positive

__all__ = [
    "NominalModel",
    "Measurement",
    "ProcessedMeasurement",
    "MeasurementProcessor",
    "ProcessingController",
]

_NAN = math.nan


@dataclass(frozen=True)
class NominalModel:
    """What the controller believes about the crane (may differ from the plant).

    Parameters
    ----------
    crane : CraneParameters
        Nominal masses [kg], crane height [m], gantry position [m], gravity [m/s²].
    rope_length : float
        Nominal rope length [m], > 0.
    """

    crane: CraneParameters
    rope_length: float

    def __post_init__(self) -> None:
        positive("controller.nominal.rope_length", self.rope_length, "m")


@dataclass(frozen=True)
class Measurement:
    """One sample of what the rig measures.

    Attributes
    ----------
    time : float
        Sample time [s].
    trolley_y : float
        Trolley encoder: position along the MH's y_s axis [m].
    rope_angle_rel : float
        Rope encoder θ*: rope angle relative to the trolley [rad].
    roll : float
        Measured MH roll [rad] (NaN for a dropout: the estimator coasts).
    """

    time: float
    trolley_y: float
    rope_angle_rel: float
    roll: float


@dataclass(frozen=True)
class ProcessedMeasurement:
    """What a controller knows at one sample, after the SMC's measurement processing.

    Attributes
    ----------
    time : float
        Sample time [s].
    trolley_y, trolley_y_dot : float
        Encoder position y [m] and its backward-difference velocity ẏ [m/s].
    sway_theta, sway_theta_dot : float
        Absolute sway θ = θ* + φ̂ [rad] and θ̇ = Δθ*/T_s + φ̂̇ [rad/s].
    roll, roll_dot, roll_ddot : float
        Filtered roll φ̂ [rad], φ̂̇ [rad/s], φ̂̈ [rad/s²].
    reference : tuple of float
        Trolley reference (y_d [m], ẏ_d [m/s], ÿ_d [m/s²]): eq. (4) with the predicted roll,
        or the constant Y_d without compensation.
    """

    time: float
    trolley_y: float
    trolley_y_dot: float
    sway_theta: float
    sway_theta_dot: float
    roll: float
    roll_dot: float
    roll_ddot: float
    reference: tuple[float, float, float]


class MeasurementProcessor:
    """The SMC's measurement processing, reusable by any controller.

    Kalman roll filter (eqs. 5–8) and its prediction, θ = θ* + φ̂, backward-difference
    velocities (θ̇ = Δθ*/T_s + φ̂̇, optionally low-passed with time constant
    ``velocity_filter_tau``) and the eq. (4) trolley reference with the predicted roll when
    ``roll_compensation`` is on.

    Parameters
    ----------
    nominal : NominalModel
        The controller's crane model (its crane height h enters eq. 4).
    target_payload_y : float
        Y_d [m].
    estimator : RollKalmanParameters
        Roll filter; its ``sample_period`` is the control period T_s [s].
    roll_compensation : bool
        Eq. (4) reference (True) or y_d = Y_d (False).
    velocity_filter_tau : float
        First-order low-pass time constant on the differenced velocities [s], >= 0.
    """

    def __init__(
        self,
        nominal: NominalModel,
        target_payload_y: float,
        estimator: RollKalmanParameters,
        *,
        roll_compensation: bool = True,
        velocity_filter_tau: float = 0.0,
    ) -> None:
        self.nominal = nominal
        self.target_payload_y = finite("target.payload_y", target_payload_y, "m")
        self.estimator = RollKalmanFilter(estimator)
        self.sample_period = estimator.sample_period
        self.roll_compensation = bool(roll_compensation)
        tau = non_negative("velocity_filter_tau", velocity_filter_tau, "s")
        self._alpha = self.sample_period / (self.sample_period + tau)
        self.reset()

    def reset(self) -> None:
        """Forget all past samples (estimator and differences)."""
        self.estimator.reset()
        self._y = _NAN
        self._rel = _NAN
        self._y_dot = 0.0
        self._rel_dot = 0.0

    def process(self, m: Measurement) -> ProcessedMeasurement:
        """Turn one measurement into estimates and the trolley reference."""
        if not (math.isfinite(m.trolley_y) and math.isfinite(m.rope_angle_rel)):
            raise SeacraneInputError(
                f"measurement at t={m.time:g} s: encoder values must be finite, got "
                f"trolley_y={m.trolley_y!r}, rope_angle_rel={m.rope_angle_rel!r}"
            )
        phi, phi_dot, phi_ddot = (float(v) for v in self.estimator.update(m.roll))
        if self.roll_compensation:
            pp, pp_dot, pp_ddot = (float(v) for v in self.estimator.predict())
            reference = compensated_reference(
                self.target_payload_y, self.nominal.crane.crane_height, pp, pp_dot, pp_ddot
            )
        else:
            reference = uncompensated_reference(self.target_payload_y)
        if math.isnan(self._y):
            y_dot_raw = rel_dot_raw = 0.0
        else:
            y_dot_raw = (m.trolley_y - self._y) / self.sample_period
            rel_dot_raw = (m.rope_angle_rel - self._rel) / self.sample_period
        self._y_dot += self._alpha * (y_dot_raw - self._y_dot)
        self._rel_dot += self._alpha * (rel_dot_raw - self._rel_dot)
        self._y, self._rel = m.trolley_y, m.rope_angle_rel
        return ProcessedMeasurement(
            time=m.time,
            trolley_y=m.trolley_y,
            trolley_y_dot=self._y_dot,
            sway_theta=m.rope_angle_rel + phi,
            sway_theta_dot=self._rel_dot + phi_dot,
            roll=phi,
            roll_dot=phi_dot,
            roll_ddot=phi_ddot,
            reference=reference,
        )


class ProcessingController:
    """Base of the controllers that see the rig through a `MeasurementProcessor`.

    Subclasses get ``params``, ``nominal``, ``processor`` (built with the parameters'
    ``roll_compensation`` and ``velocity_filter_tau``), ``estimator`` (the processor's Kalman
    filter), ``target_payload_y`` [m] and ``sample_period`` [s], and implement
    ``step(Measurement) -> ControlOutput``; ``reset`` forgets the processor's past.

    Parameters
    ----------
    params : object
        The controller's tuning; must have ``roll_compensation`` and ``velocity_filter_tau``.
    nominal : NominalModel
        The controller's model of the crane.
    target_payload_y : float
        Y_d [m].
    estimator : RollKalmanParameters
        Roll filter; its ``sample_period`` is the control period T_s [s].
    """

    def __init__(
        self,
        params: object,
        nominal: NominalModel,
        target_payload_y: float,
        estimator: RollKalmanParameters,
    ) -> None:
        self.params = params
        self.nominal = nominal
        self.processor = MeasurementProcessor(
            nominal, target_payload_y, estimator,
            roll_compensation=params.roll_compensation,  # type: ignore[attr-defined]
            velocity_filter_tau=params.velocity_filter_tau,  # type: ignore[attr-defined]
        )  # fmt: skip
        self.target_payload_y = self.processor.target_payload_y
        self.estimator = self.processor.estimator
        self.sample_period = self.processor.sample_period

    def reset(self) -> None:
        """Forget all past samples."""
        self.processor.reset()
