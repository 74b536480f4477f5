"""What the rig measures: encoders and the roll sensor.

In the paper's simulation study (Sec. 4.1) the encoders are ideal and the roll measurement
carries white noise ("15 % white noise", Fig. 6). seacrane models that noise as zero-mean
Gaussian white noise, independent from sample to sample, with standard deviation
``roll_noise_std`` [rad]; the built-in ``fig6`` scenario uses 15 % of the 0.02 rad roll
amplitude, σ = 0.003 rad. The sensor draws from its own random stream, so the sea and the
noise never share random numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from seacrane.validation import non_negative

__all__ = ["SensorParameters", "RollSensor"]


@dataclass(frozen=True)
class SensorParameters:
    """Measurement model.

    Parameters
    ----------
    roll_noise_std : float
        Standard deviation of the white noise added to each roll sample [rad], >= 0.
    """

    roll_noise_std: float = 0.0

    def __post_init__(self) -> None:
        non_negative("sensors.roll_noise_std", self.roll_noise_std, "rad")


class RollSensor:
    """Roll measurement φ_m = φ + ν, ν ~ N(0, σ²) white.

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

    def measure(self, roll: float) -> float:
        """One noisy sample of the true roll ``roll`` [rad]."""
        if self.params.roll_noise_std == 0.0:
            return float(roll)
        return float(roll + self.params.roll_noise_std * self.rng.standard_normal())
