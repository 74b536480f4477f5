"""The controller protocol: what the closed loop asks of a controller.

Two forms (``docs/controllers.md``):

* A **kernel controller** (`KernelController`): a numba-compilable step function
  ``step(params, state, meas, out) -> None`` over float vectors, with its parameter vector
  and initial state. The loop calls it every control period with the measurement vector
  ``meas`` (`seacrane.control.measurement.Meas`) and reads the force from ``out``
  (`Out`; the loop fills ``out`` with NaN before each call). The built-in SMC/FSMC, LQR,
  PD and ZVD are kernel controllers; they run compiled in single runs, batches and
  campaigns, and their Python ``step`` runs the same function interpreted.
* A **Python controller**: any object with ``reset()`` and ``step(Measurement)``
  returning a `ControlOutput` or a force [N]. It runs interpreted, with the same sensors,
  actuator and plant as the built-ins.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from seacrane.control.estimation import KalmanState
from seacrane.control.measurement import EST_SIZE, Measurement, ProcState
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted

__all__ = [
    "Out",
    "OUT_SIZE",
    "ControllerKind",
    "ControlOutput",
    "Controller",
    "KernelController",
    "ProcessingController",
]


class Out(enum.IntEnum):
    """Layout of the controller output vector (NaN where a controller has no such value)."""

    FORCE = 0
    """Commanded trolley force f_y [N]."""
    SLIDING = 1
    """s [m/s] (sliding mode controllers)."""
    SLIDING_DOT = 2
    """ṡ [m/s²]."""
    GAIN = 3
    """κ [m/s²]."""
    TROLLEY_Y_REF = 4
    """y_d [m]."""
    TROLLEY_Y_REF_DOT = 5
    """ẏ_d [m/s]."""
    TROLLEY_Y_REF_DDOT = 6
    """ÿ_d [m/s²]."""
    ROLL_HAT = 7
    """φ̂ [rad]."""
    SWAY_THETA_HAT = 8
    """θ̂ [rad]."""
    FORCE_X = 9
    """Commanded gantry force f_x [N] (3-D controllers; used where the gantry is
    actuated)."""
    HOIST_OFFSET = 10
    """Δl added to the hoist profile [m] (heave compensation; NaN: none)."""
    HOIST_OFFSET_RATE = 11
    """Δl̇ [m/s]."""
    GANTRY_X_REF = 12
    """x_d [m]."""
    SLIDING_X = 13
    """s_x of the gantry channel [m/s]."""
    GAIN_X = 14
    """κ_x [m/s²]."""
    PITCH_HAT = 15
    """ψ̂ [rad]."""
    SWAY_DELTA_HAT = 16
    """δ̂ [rad]."""


OUT_SIZE = len(Out)


class ControllerKind(enum.IntEnum):
    """The built-in control laws of the compiled loop (`seacrane.control.dispatch`)."""

    USER = -1
    SLIDING_MODE = 0
    LQR = 1
    PD = 2
    ZVD = 3
    SLIDING_MODE_3D = 4
    LQR_3D = 5


@dataclass(frozen=True)
class ControlOutput:
    """The force command and the controller's internals at one sample (the Python form of
    `Out`).

    Attributes
    ----------
    force : float
        Commanded trolley force f_y [N].
    sliding, sliding_dot : float
        s [m/s] and its estimated rate ṡ [m/s²] (NaN for non-SMC controllers).
    gain : float
        κ [m/s²] (NaN for non-SMC controllers).
    trolley_y_ref, trolley_y_ref_dot, trolley_y_ref_ddot : float
        y_d [m], ẏ_d [m/s], ÿ_d [m/s²].
    roll_hat : float
        Filtered roll estimate φ̂ [rad].
    sway_theta_hat : float
        Absolute sway estimate θ* + φ̂ [rad].
    force_x : float
        Commanded gantry force f_x [N] (3-D controllers).
    hoist_offset, hoist_offset_rate : float
        Δl [m] and Δl̇ [m/s] added to the hoist profile (heave compensation).
    gantry_x_ref : float
        x_d [m].
    sliding_x, gain_x : float
        s_x [m/s] and κ_x [m/s²] of the gantry channel.
    pitch_hat, sway_delta_hat : float
        ψ̂ and δ̂ [rad].
    """

    force: float
    sliding: float = math.nan
    sliding_dot: float = math.nan
    gain: float = math.nan
    trolley_y_ref: float = math.nan
    trolley_y_ref_dot: float = math.nan
    trolley_y_ref_ddot: float = math.nan
    roll_hat: float = math.nan
    sway_theta_hat: float = math.nan
    force_x: float = math.nan
    hoist_offset: float = math.nan
    hoist_offset_rate: float = math.nan
    gantry_x_ref: float = math.nan
    sliding_x: float = math.nan
    gain_x: float = math.nan
    pitch_hat: float = math.nan
    sway_delta_hat: float = math.nan

    @classmethod
    def from_vector(cls, out: np.ndarray) -> ControlOutput:
        """From an `Out` vector (NaN entries become `math.nan`, so equal outputs compare
        equal)."""
        return cls(*(float(v) if v == v else math.nan for v in out[:OUT_SIZE]))


@runtime_checkable
class Controller(Protocol):
    """A Python controller: what the interpreted loop needs."""

    def reset(self) -> None:
        """Forget all past samples."""
        ...

    def step(self, m: Measurement) -> ControlOutput | float:
        """Turn one measurement into the force [N] to hold until the next sample."""
        ...


class KernelController:
    """A controller given by a numba-compilable step function over float vectors.

    Parameters
    ----------
    step_function : callable
        ``step(params, state, meas, out) -> None``: read the `Meas` vector ``meas``,
        update ``state`` in place, write at least ``out[Out.FORCE]`` [N]. Plain Python
        that numba can compile (floats, float arrays, ``math``; seacrane's
        `seacrane.control.measurement.process_measurement` may be called).
    params : array_like
        The controller's constant parameter vector (float).
    state : array_like
        Its initial state vector (float); copied at every reset.
    name : str
        Shown in messages (e.g. when the controller fails).
    kind : ControllerKind
        `ControllerKind.USER` for a user controller; the built-ins set their own.
    """

    def __init__(self, step_function: Callable[..., Any], params: Any, state: Any,
                 name: str = "controller",
                 kind: ControllerKind = ControllerKind.USER) -> None:  # fmt: skip
        self.step_function = step_function
        self.parameter_vector = np.ascontiguousarray(params, dtype=float).copy()
        self.parameter_vector.flags.writeable = False  # what changes lives in the state
        self.initial_state = np.ascontiguousarray(state, dtype=float).copy()
        if self.parameter_vector.ndim != 1 or self.initial_state.ndim != 1:
            raise ValueError(f"{name}: params and state must be 1-D float vectors")
        self.name = name
        self.kind = ControllerKind(kind)
        self.reset()

    def reset(self) -> None:
        """Forget all past samples (the state returns to the initial state)."""
        self.state = self.initial_state.copy()

    def step(self, m: Measurement) -> ControlOutput:
        """Run the step function (interpreted) on one measurement."""
        out = np.full(OUT_SIZE, math.nan)
        interpreted(self.step_function)(self.parameter_vector, self.state, m.vector(), out)
        return ControlOutput.from_vector(out)


class ProcessingController(KernelController):
    """Base of the built-in controllers: a kernel controller whose vectors start with the
    measurement-processing blocks (`seacrane.control.measurement.ProcParam`, `ProcState`).
    """

    def step(self, m: Measurement) -> ControlOutput:
        """Run the step function (interpreted) on one measurement; the encoder values must
        be finite (a NaN roll is a dropout: the Kalman filter coasts)."""
        if not (math.isfinite(m.trolley_y) and math.isfinite(m.rope_angle_rel)):
            raise SeacraneInputError(
                f"measurement at t={m.time:g} s: encoder values must be finite, got "
                f"trolley_y={m.trolley_y!r}, rope_angle_rel={m.rope_angle_rel!r}"
            )
        return super().step(m)

    @property
    def dropouts(self) -> int:
        """Non-finite roll samples the Kalman filter coasted over so far."""
        return int(self.state[ProcState.KALMAN + KalmanState.DROPOUTS])

    def estimates(self) -> np.ndarray:
        """The last sample's estimates (`seacrane.control.measurement.Est` layout, a copy)."""
        return self.state[ProcState.EST : ProcState.EST + EST_SIZE].copy()
