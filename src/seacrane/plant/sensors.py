"""What the rig measures: encoders and the roll sensor (components of the compiled loop),
and the motion reference unit (MRU) that logs the ship's six motions (`MruParameters`).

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

The MRU (`mru_readings`, outside the loop) reads six channels the way a real one does:
attitude drift-free with white noise, surge, sway and heave through a high-pass filter,
yaw from a heading input; `write_mru_log` writes them in the log format
`seacrane.plant.ship.RecordedMotion` reads. The kernel's roll measurement is the MRU's roll
channel in the crane's axes: the true roll of the crane frame (the same at every point of
the rigid hull; with the crane turned on deck, `seacrane.plant.ship.CraneOnDeck`, it is the
crane's roll, a mix of the ship's roll and pitch) plus white noise ``roll_noise_std`` —
set it to ``MruParameters.attitude_noise_std`` for an MRU's roll. An MRU's attitude carries
no high-pass, so nothing else differs; its filtered heave, surge and sway are not used in
the loop.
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
    "MRU_CHANNELS",
    "MruParameters",
    "mru_highpass",
    "mru_readings",
    "mru_filtered",
    "mru_loop_readings",
    "MRU_LOOP_CHANNELS",
    "write_mru_log",
]


@dataclass(frozen=True)
class SensorParameters:
    """Measurement model of the paper's simulation study.

    Parameters
    ----------
    roll_noise_std : float
        Standard deviation of the white noise added to each roll sample [rad], >= 0.
    mru : MruParameters or None
        The motion reference unit whose outputs at the crane (a virtual monitoring point)
        the controller gets for heave, surge, sway and yaw: high-pass filtered
        translations and noise (`MruParameters`; its ``position`` is not used, the
        outputs are the crane's). None: the true motion at the crane.
    """

    roll_noise_std: float = 0.0
    mru: MruParameters | None = None

    def __post_init__(self) -> None:
        non_negative("sensors.roll_noise_std", self.roll_noise_std, "rad")
        if self.mru is not None and not isinstance(self.mru, MruParameters):
            from seacrane.errors import SeacraneInputError

            raise SeacraneInputError(f"sensors.mru: must be a table, got {self.mru!r}")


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
    MRU = 5
    """1: heave, surge, sway and yaw are the MRU's readings (`mru_loop_readings`, after
    the roll and pitch draws in the draws vector); 0: the true motion at the crane."""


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
        out = _vector(0.0, sensors.roll_noise_std, 0.0)
    else:
        imu, enc = rig.imu, rig.encoders  # type: ignore[attr-defined]
        out = _vector(imu.bias, imu_noise_std(imu.noise_density, sample_rate), imu.quantisation,
                      enc.trolley_resolution, enc.rope_angle_resolution)  # fmt: skip
    out[SensorParam.MRU] = 0.0 if sensors.mru is None else 1.0
    return out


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


# --------------------------------------------------------------------------- the MRU

MRU_CHANNELS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""What a motion reference unit outputs, in the order of its log (`write_mru_log`)."""


@dataclass(frozen=True)
class MruParameters:
    """A marine motion reference unit (MRU) with a heading input: what it reads.

    A real MRU (e.g. Kongsberg Seatex MRU 5: roll and pitch 0.02° RMS, heave 5 cm or 5 %,
    heave periods up to 25 s — Kongsberg Seatex, "5th generation MRU products", 2013)
    measures attitude from gyros and accelerometers, drift-free, and obtains heave, surge
    and sway by integrating accelerations twice through a high-pass ("heave") filter: they
    read zero in static conditions and return to zero after a step (SBG Systems, "ship
    motion" documentation; NovAtel SPAN ``SETHEAVEWINDOW``: a heave filter of length
    ≈ 5 × the wave period, default 20 s). Yaw is the heading from a gyrocompass or GNSS
    compass fed to it. This model reads the true motion at the MRU's place and then:

    * roll, pitch: + white noise of standard deviation ``attitude_noise_std``;
    * surge, sway, heave: a second-order Butterworth high-pass of corner period
      ``highpass_period`` (no DC, no drift; at a period T the gain is
      1/√(1 + (T/T_hp)⁴) and the phase lead atan2(√2 (T/T_hp), 1 − (T/T_hp)²)), then +
      white noise ``translation_noise_std``;
    * yaw: + white noise ``heading_noise_std``.

    Parameters
    ----------
    position : tuple of float
        Where the MRU is mounted [m], ship axes from the RAO reference point (x forward,
        y to port, z up); its axes are the ship's.
    attitude_noise_std : float
        Roll and pitch noise [rad], >= 0 (default 0.02° = 3.5e-4 rad, MRU 5).
    highpass_period : float
        Corner period T_hp of the translation filter [s], > 0 (default 100 s: a 10 s wave
        reads 0.99995 of its amplitude, 8° early; a 25 s swell 0.998, 21° early).
    translation_noise_std : float
        Surge, sway and heave noise [m], >= 0 (default 0.01 m, assumed: the 5 cm
        specification covers the filter's own error too).
    heading_noise_std : float
        Yaw noise [rad], >= 0 (default 0.1° = 1.7e-3 rad, assumed for a gyrocompass
        heading input).
    """

    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    attitude_noise_std: float = math.radians(0.02)
    highpass_period: float = 100.0
    translation_noise_std: float = 0.01
    heading_noise_std: float = math.radians(0.1)

    def __post_init__(self) -> None:
        from seacrane.plant.ship import MAX_DECK_POSITION
        from seacrane.validation import in_range

        pos = tuple(self.position)
        if len(pos) != 3:
            from seacrane.errors import SeacraneInputError

            raise SeacraneInputError(f"mru.position: must be [x, y, z] in m, got {pos!r}")
        object.__setattr__(self, "position", tuple(
            in_range(f"mru.position[{i}]", v, -MAX_DECK_POSITION, MAX_DECK_POSITION, "m")
            for i, v in enumerate(pos)))  # fmt: skip
        non_negative("mru.attitude_noise_std", self.attitude_noise_std, "rad")
        positive("mru.highpass_period", self.highpass_period, "s")
        non_negative("mru.translation_noise_std", self.translation_noise_std, "m")
        non_negative("mru.heading_noise_std", self.heading_noise_std, "rad")


def mru_highpass(x: np.ndarray, sample_period: float, corner_period: float) -> np.ndarray:
    """A second-order Butterworth high-pass of ``x`` sampled every ``sample_period`` [s],
    corner period ``corner_period`` [s] (bilinear transform, prewarped), started in the
    steady state of a constant ``x[0]`` (so a record that starts displaced reads no step);
    ``x``'s unit."""
    from scipy.signal import butter, sosfilt, sosfilt_zi

    positive("mru.sample_period", sample_period, "s")
    positive("mru.highpass_period", corner_period, "s")
    x = np.asarray(x, dtype=float)
    sos = butter(2, 1.0 / corner_period, btype="highpass", fs=1.0 / sample_period,
                 output="sos")  # fmt: skip
    out, _ = sosfilt(sos, x, zi=sosfilt_zi(sos) * (x[0] if x.size else 0.0))
    return out


def mru_readings(motion: object, t: np.ndarray, mru: MruParameters,
                 rng: np.random.Generator) -> dict[str, np.ndarray]:  # fmt: skip
    """The six channels an MRU (`MruParameters`) logs of a ship motion on a uniform time
    grid ``t`` [s] (at least 2 samples): surge, sway, heave [m], roll, pitch, yaw [rad]
    in ship axes at the MRU's place (`seacrane.plant.ship.transfer_to_crane` of the
    motion's `seacrane.plant.ship.grid_kinematics`). The noise draws come from ``rng``,
    one standard normal per channel and sample, channel by channel in `MRU_CHANNELS`
    order."""
    clean = mru_filtered(motion, t, mru)
    out: dict[str, np.ndarray] = {}
    for name in MRU_CHANNELS:
        out[name] = clean[name] + _mru_noise(mru, name) * rng.standard_normal(clean[name].size)
    return out


def _mru_noise(mru: MruParameters, name: str) -> float:
    """The noise standard deviation of MRU channel ``name`` [m or rad]."""
    if name in ("surge", "sway", "heave"):
        return mru.translation_noise_std
    return mru.heading_noise_std if name == "yaw" else mru.attitude_noise_std


def mru_filtered(motion: object, t: np.ndarray, mru: MruParameters) -> dict[str, np.ndarray]:
    """`mru_readings` without the noise: the true motion at the MRU's place on the uniform
    grid ``t`` [s], its translations through the high-pass (`mru_highpass`)."""
    from seacrane.errors import SeacraneInputError
    from seacrane.plant.ship import grid_kinematics, transfer_to_crane

    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1 or tt.size < 2:
        raise SeacraneInputError("mru.t: need a 1-D time grid of at least 2 samples")
    step = float(tt[1] - tt[0])
    if not step > 0.0 or not np.allclose(np.diff(tt), step, rtol=1e-9, atol=0.0):
        raise SeacraneInputError("mru.t: must be uniform and increasing (an MRU samples at "
                                 "a fixed rate)")  # fmt: skip
    k = transfer_to_crane(grid_kinematics(motion, tt), mru.position, 0.0)  # type: ignore[arg-type]
    out: dict[str, np.ndarray] = {}
    for name in MRU_CHANNELS:
        true = np.broadcast_to(np.asarray(getattr(k, name), dtype=float), tt.shape)
        if name in ("surge", "sway", "heave"):
            true = mru_highpass(true, step, mru.highpass_period)
        out[name] = np.array(true, dtype=float)
    return out


MRU_LOOP_CHANNELS = ("surge", "sway", "heave", "yaw")
"""The MRU channels the controller reads (`Meas.BASE_X`, `BASE_Y`, `HEAVE`, `YAW`), in the
order of their blocks in the draws vector."""


def mru_loop_readings(motion: object, samples: int, sample_period: float,
                      mru: MruParameters, rng: np.random.Generator) -> np.ndarray:  # fmt: skip
    """The MRU's readings the controller gets at t_k = k·T_s, k = 0 … ``samples`` − 1 (T_s
    = ``sample_period`` [s]): `mru_filtered` of the crane's motion ``motion`` at the crane
    itself (the MRU's ``position`` is not used) plus its noise, the `MRU_LOOP_CHANNELS` one
    block after the other [m, m, m, rad]. The noise is drawn sample by sample (the four
    channels of sample k, then k + 1) and the filter is causal, so a longer run reads the
    same first samples."""
    if samples < 2:
        return np.zeros(len(MRU_LOOP_CHANNELS) * max(samples, 0))
    from dataclasses import replace

    t = np.arange(samples) * float(sample_period)
    clean = mru_filtered(motion, t, replace(mru, position=(0.0, 0.0, 0.0)))
    draws = rng.standard_normal((samples, len(MRU_LOOP_CHANNELS)))
    return np.concatenate([clean[name] + _mru_noise(mru, name) * draws[:, c]
                           for c, name in enumerate(MRU_LOOP_CHANNELS)])  # fmt: skip


def write_mru_log(path: str | object, t: np.ndarray, channels: dict[str, np.ndarray],
                  angle_unit: str = "deg", comments: tuple[str, ...] = ()) -> object:  # fmt: skip
    """Write an MRU log that `seacrane.plant.ship.RecordedMotion.from_csv` reads back:
    header ``time_s, surge_m, sway_m, heave_m, roll_<u>, pitch_<u>, yaw_<u>`` with
    ``<u>`` = ``angle_unit`` (``"deg"`` or ``"rad"``), one row per sample of ``t`` [s]
    (``channels`` as `mru_readings` gives them: m and rad), values written with ``repr``
    (exact in rad), ``comments`` as ``#`` lines first; written atomically. Returns the
    path."""
    from seacrane.errors import SeacraneInputError
    from seacrane.io import atomic_write_text

    if angle_unit not in ("deg", "rad"):
        raise SeacraneInputError(f"mru.angle_unit: must be 'deg' or 'rad', got {angle_unit!r}")
    tt = np.asarray(t, dtype=float)
    cols = []
    for name in MRU_CHANNELS:
        if name not in channels:
            raise SeacraneInputError(f"mru.channels: missing {name!r}")
        v = np.asarray(channels[name], dtype=float)
        if v.shape != tt.shape or not np.all(np.isfinite(v)):
            raise SeacraneInputError(f"mru.channels[{name!r}]: must be finite, one value per "
                                     f"sample ({tt.size})")  # fmt: skip
        cols.append(np.rad2deg(v) if angle_unit == "deg" and name in ("roll", "pitch", "yaw")
                    else v)  # fmt: skip
    header = ["time_s"] + [f"{n}_{'m' if n in ('surge', 'sway', 'heave') else angle_unit}"
                           for n in MRU_CHANNELS]  # fmt: skip
    lines = [f"# {c}" for c in comments] + [",".join(header)]
    lines += [",".join(repr(float(x)) for x in (tt[i], *(c[i] for c in cols)))
              for i in range(tt.size)]  # fmt: skip
    return atomic_write_text(path, "\n".join(lines) + "\n")
