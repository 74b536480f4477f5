"""From a force command to what the trolley feels: limit, delay line and drive.

A component of the compiled loop (`seacrane.jit.jitable`). Each control period the command
is clipped to the symmetric ``force_limit``, passes the computation delay line (the command
of ``delay_samples`` periods ago comes out) and is held: as the force itself with the ideal
actuator of the paper's simulation study, or, on the rig, as the terminal voltage that the
inverted motor model gives at the velocity estimated from the trolley encoder
(`seacrane.plant.rig.drive_voltage`).
"""

from __future__ import annotations

import enum
import math

import numpy as np

from seacrane.jit import jitable
from seacrane.plant.rig import DRIVE_SIZE, drive_force, drive_voltage

__all__ = ["ActuatorParam", "ActuatorState", "MAX_DELAY", "actuate", "pack_actuator",
           "initial_actuator_state"]  # fmt: skip

MAX_DELAY = 10
"""Longest delay line [samples]."""


class ActuatorParam(enum.IntEnum):
    """Layout of the actuator vector; the drive (`seacrane.plant.rig.DriveParam`) follows
    from `DRIVE`."""

    FORCE_LIMIT = 0
    """Symmetric force limit [N] (inf: none)."""
    DELAY_SAMPLES = 1
    """Computation delay [samples]."""
    HAS_DRIVE = 2
    """1: the rig's DC drive, 0: the ideal force actuator."""
    SAMPLE_PERIOD = 3
    """T_s of the encoder velocity estimate [s]."""
    DRIVE = 4


ACTUATOR_SIZE = ActuatorParam.DRIVE + DRIVE_SIZE


class ActuatorState(enum.IntEnum):
    """Layout of the actuator state: previous trolley encoder sample, the delay line's
    head and its ``MAX_DELAY`` slots."""

    PREVIOUS_TROLLEY_Y = 0
    HEAD = 1
    LINE = 2


ACTUATOR_STATE_SIZE = ActuatorState.LINE + MAX_DELAY


def pack_actuator(force_limit: float | None, delay_samples: int, drive: object | None,
                  sample_period: float) -> np.ndarray:  # fmt: skip
    """The `ActuatorParam` vector (``drive``: a `seacrane.plant.rig.DriveParameters`)."""
    out = np.zeros(ACTUATOR_SIZE)
    out[ActuatorParam.FORCE_LIMIT] = math.inf if force_limit is None else force_limit
    out[ActuatorParam.DELAY_SAMPLES] = delay_samples
    out[ActuatorParam.SAMPLE_PERIOD] = sample_period
    if drive is not None:
        out[ActuatorParam.HAS_DRIVE] = 1.0
        out[ActuatorParam.DRIVE :] = drive.pack()  # type: ignore[attr-defined]
    return out


def initial_actuator_state() -> np.ndarray:
    """A fresh actuator state: no previous sample, an empty (zero) delay line."""
    out = np.zeros(ACTUATOR_STATE_SIZE)
    out[ActuatorState.PREVIOUS_TROLLEY_Y] = math.nan
    return out


@jitable(inline=True)
def actuate(command: float, trolley_y_measured: float, trolley_y_dot: float,
            ap: np.ndarray, st: np.ndarray) -> tuple[float, float]:  # fmt: skip
    """(held input, trolley force [N]) for the force ``command`` [N] of this sample.

    The held input is the force [N] with the ideal actuator, the terminal voltage [V] with
    the drive (the force is then the drive's at the true trolley velocity ``trolley_y_dot``
    [m/s]). ``trolley_y_measured`` [m] is this sample's encoder value; ``st`` (the
    `ActuatorState`) is updated.
    """
    limit = ap[ActuatorParam.FORCE_LIMIT]
    force = min(max(command, -limit), limit)
    delay = int(ap[ActuatorParam.DELAY_SAMPLES])
    if delay > 0:
        head = int(st[ActuatorState.HEAD])
        slot = ActuatorState.LINE + head
        out = st[slot]
        st[slot] = force
        head += 1
        st[ActuatorState.HEAD] = 0.0 if head == delay else float(head)
        force = out
    held = force
    if ap[ActuatorParam.HAS_DRIVE] != 0.0:
        prev = st[ActuatorState.PREVIOUS_TROLLEY_Y]
        v_hat = 0.0 if math.isnan(prev) else (trolley_y_measured - prev) / ap[
            ActuatorParam.SAMPLE_PERIOD]
        held = drive_voltage(force, v_hat, ap, ActuatorParam.DRIVE)
        force = drive_force(held, trolley_y_dot, ap, ActuatorParam.DRIVE)
    st[ActuatorState.PREVIOUS_TROLLEY_Y] = trolley_y_measured
    return held, force
