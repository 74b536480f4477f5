"""The closed loop as compositions of the components: one period, one run, many runs.

Timeline of control period k (T_s = control period, t_k = k·T_s):

1. `sense`: the sensors sample the plant at t_k — trolley encoder y, rope encoder
   θ* = θ − φ, roll φ + noise (`seacrane.plant.sensors`);
2. the controller turns the measurement into a force command (`Out`);
3. `advance`: the drives (`drives`: hoist, trolley, gantry) clip, delay, limit and hold
   it (`seacrane.plant.actuator`; with speed, acceleration, jerk or power limits each drive
   reads the model's response at the sample, `drive_response`), the sample is recorded
   (log rows and the metric accumulator, `seacrane.loop.metrics`), the plant is integrated
   over [t_k, t_{k+1}] by RK4 (`seacrane.plant.dynamics`), the state is checked, and the
   sensors sample t_{k+1}.

`run` composes these into a whole run around a controller step, `batch` runs many runs in
parallel (numba ``prange``), and `advance_runs` is the step API's kernel: it advances N
runs by one period with given commands. Each composition is a plain
function of `jitable` components: `compile_kernel` compiles it, and the same function
called as it is runs interpreted.

A run stops early when the held input is not finite, the state becomes non-finite or a
sway leaves (−π/2, π/2); everything up to that sample is kept (`Status`).
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from seacrane.control.dispatch import smc_control
from seacrane.control.measurement import MEAS_SIZE, Meas
from seacrane.control.protocol import OUT_SIZE, Out
from seacrane.jit import composition, jitable, prange, source_fingerprint, specialise
from seacrane.loop.metrics import MetricAcc, metrics_finish, metrics_update
from seacrane.plant.actuator import (
    ActuatorParam,
    ActuatorState,
    actuate,
    gantry_drive,
    gantry_force,
    hoist_drive,
    planned_rope,
)
from seacrane.plant.dynamics import (
    GRID_ROWS,
    PLANT_STATE_SIZE,
    ROPE_COLLAPSE_FRACTION,
    Mode,
    PlantParam,
    PlantState,
    ShipKind,
    ShipRow,
    ShipSource,
    accelerations,
    accelerations_elastic_only,
    accelerations_full_only,
    accelerations_gantry_only,
    accelerations_planar_only,
    base_column,
    deck_at,
    fill_harmonic_grid,
    payload_in_mean_frame,
    rk4_elastic_gantry_period,
    rk4_elastic_period,
    rk4_full_period,
    rk4_gantry_period,
    rk4_period,
    rk4_planar_period,
    sample,
    sample_elastic_only,
    sample_full_only,
    sample_gantry_only,
    sample_planar_only,
)
from seacrane.plant.sensors import (
    SensorParam,
    encoder_position,
    encoder_readings,
    roll_measurement,
    rope_encoder,
)

__all__ = [
    "Status",
    "RunParam",
    "LogRow",
    "LOG_ROWS",
    "sense",
    "advance",
    "prepare_ship",
    "run",
    "run_for",
    "batch",
    "batch_for",
    "advance_runs",
    "FINGERPRINT",
]

_HALF_PI = 0.5 * math.pi
_PLANAR_MODE = float(Mode.PLANAR)
_BASE_FIRST = int(ShipRow.BASE_ACCEL_X)
_GANTRY_MODE = int(Mode.GANTRY)
_ELASTIC_GANTRY_MODE = int(Mode.ELASTIC_GANTRY)
_HARMONIC = float(ShipKind.HARMONIC)


def _component_files() -> list[Path]:
    """Every source file a kernel compiles in (numba keys its cache on the entry's file)."""
    root = Path(__file__).resolve().parents[1]
    files = [root / "jit.py"]
    for layer in ("plant", "control", "loop"):
        files += sorted((root / layer).glob("*.py"))
    return files


FINGERPRINT = source_fingerprint(_component_files())
"""SHA-256 of the plant, control and loop sources: closed over by every kernel."""


class Status(enum.IntEnum):
    """How a run (or one period of it) ended."""

    RUNNING = -1
    OK = 0
    BAD_FORCE = 1
    """The held input (force or voltage) is not finite."""
    BAD_STATE = 2
    """The plant state became non-finite during the period."""
    BAD_SWAY = 3
    """A sway angle left (−π/2, π/2)."""
    CONTROLLER_FAILED = 4
    """A Python controller raised or returned something that is not a force."""
    LANDED = 5
    """The payload touched the landing deck: the run ends there (a success)."""
    BAD_ROPE = 6
    """An elastic rope went so slack that the payload came within
    `seacrane.plant.dynamics.ROPE_COLLAPSE_FRACTION` of the paid-out length of the
    trolley."""


class RunParam(enum.IntEnum):
    """Layout of the run vector."""

    SAMPLES = 0
    """n: control periods; samples 0…n are logged."""
    SUBSTEPS = 1
    """RK4 steps per period."""
    SAMPLE_PERIOD = 2
    """T_s [s]."""
    INTEGRATOR_STEP = 3
    """dt [s]."""
    MODE = 4
    """The model (`seacrane.plant.dynamics.Mode`): 1 planar (δ ≡ 0), 0 full with the
    gantry fixed, 2 with the gantry actuated; 3 and 4 the same two with an elastic rope."""
    TRACES = 5
    """1: fill the log rows."""


RUN_SIZE = len(RunParam)
SCRATCH = MEAS_SIZE + OUT_SIZE + GRID_ROWS
"""Scratch floats of one run (measurement, controller output, true ship at the sample)."""

# Status codes as plain ints inside the kernels (numba casts IntEnum members to floats badly).
_RUNNING = int(Status.RUNNING)
_OK = int(Status.OK)
_BAD_FORCE = int(Status.BAD_FORCE)
_BAD_STATE = int(Status.BAD_STATE)
_BAD_SWAY = int(Status.BAD_SWAY)
_LANDED = int(Status.LANDED)
_BAD_ROPE = int(Status.BAD_ROPE)


class LogRow(enum.IntEnum):
    """Rows of a run's log (the signals of `seacrane.loop.result.SIGNALS`)."""

    TROLLEY_Y = 0
    SWAY_THETA = 1
    SWAY_DELTA = 2
    TROLLEY_Y_DOT = 3
    SWAY_THETA_DOT = 4
    SWAY_DELTA_DOT = 5
    SHIP_ROLL_MEASURED = 6
    SHIP_ROLL_HAT = 7
    TROLLEY_Y_REF = 8
    FORCE_COMMAND = 9
    FORCE = 10
    SLIDING = 11
    SLIDING_DOT = 12
    GAIN = 13
    VOLTAGE = 14
    SHIP_ROLL = 15
    SHIP_PITCH = 16
    SHIP_HEAVE = 17
    PAYLOAD_X = 18
    PAYLOAD_Y = 19
    PAYLOAD_Z = 20
    ROPE_TENSION = 21
    GANTRY_X = 22
    GANTRY_X_DOT = 23
    ROPE_LENGTH = 24
    ROPE_LENGTH_DOT = 25
    FORCE_X = 26
    GANTRY_X_REF = 27
    SHIP_PITCH_HAT = 28
    SWAY_DELTA_HAT = 29
    PAYLOAD_Z_REF = 30
    PAYLOAD_Z_DOT = 31
    DECK_Z = 32
    DECK_Z_DOT = 33
    ROPE_STRETCH = 34
    ROPE_STRETCH_DOT = 35
    TROLLEY_Y_DDOT = 36
    GANTRY_X_DDOT = 37
    ROPE_LENGTH_DDOT = 38
    FORCE_X_COMMAND = 39
    TROLLEY_LIMITS = 40
    GANTRY_LIMITS = 41
    HOIST_LIMITS = 42
    DECK_X = 43
    DECK_Y = 44
    SHIP_SURGE = 45
    SHIP_SWAY = 46
    SHIP_YAW = 47


LOG_ROWS = len(LogRow)
SIGNAL_NAMES = tuple(r.name.lower() for r in LogRow)


@jitable
def encoders_planar(k: int, x: np.ndarray, rp: np.ndarray, sens: np.ndarray,
                    draws: np.ndarray, roll: float, pitch: float,
                    meas: np.ndarray) -> None:  # fmt: skip
    """The encoders and the pitch channel in a planar run: θ* = θ − φ (exact there),
    δ* = 0, no pitch."""
    y_m, rel_m = encoder_readings(x[0], x[1], roll, sens)
    meas[Meas.TROLLEY_Y] = y_m
    meas[Meas.ROPE_ANGLE_REL] = rel_m
    meas[Meas.ROPE_ANGLE_LAT] = 0.0
    meas[Meas.PITCH] = pitch


@jitable
def encoders_3d(k: int, x: np.ndarray, rp: np.ndarray, sens: np.ndarray, draws: np.ndarray,
                roll: float, pitch: float, meas: np.ndarray) -> None:  # fmt: skip
    """The encoders and the pitch channel in a 3-D run: the two-axis rope encoder
    (`rope_encoder`, exact in 3-D) and the IMU's pitch axis (its own draws)."""
    a, b = rope_encoder(x[1], x[2], roll, pitch, sens)
    meas[Meas.TROLLEY_Y] = encoder_position(x[0], sens)
    meas[Meas.ROPE_ANGLE_REL] = a
    meas[Meas.ROPE_ANGLE_LAT] = b
    meas[Meas.PITCH] = roll_measurement(pitch, draws[int(rp[RunParam.SAMPLES]) + 1 + k], sens)


@jitable
def encoders_any(k: int, x: np.ndarray, rp: np.ndarray, sens: np.ndarray, draws: np.ndarray,
                 roll: float, pitch: float, meas: np.ndarray) -> None:  # fmt: skip
    """`encoders_planar` or `encoders_3d` by the run's mode."""
    if rp[RunParam.MODE] == _PLANAR_MODE:
        encoders_planar(k, x, rp, sens, draws, roll, pitch, meas)
    else:
        encoders_3d(k, x, rp, sens, draws, roll, pitch, meas)


encoders = encoders_any
"""The encoders `sense` reads: by mode, or one mode's in a kernel specialised for it."""


@jitable
def sense(k: int, x: np.ndarray, rp: np.ndarray, sp: np.ndarray, grid: np.ndarray,
          sens: np.ndarray, draws: np.ndarray, meas: np.ndarray,
          ship_now: np.ndarray) -> None:  # fmt: skip
    """Sample the plant at t_k: the measurement ``meas`` (`Meas`) and the true ship
    kinematics ``ship_now`` (`ShipRow`) at that instant. In a planar run the rope encoder
    reads θ* = θ − φ (exact there); otherwise the two-axis encoder reads the rope direction
    in the trolley's frame exactly (`encoders`)."""
    n = 2 * k * int(rp[RunParam.SUBSTEPS])
    i = n * int(sp[0] != 0.0)  # a still ship: point 0
    for r in range(_BASE_FIRST):
        ship_now[r] = grid[r, i]
    b = base_column(sp, n)
    for r in range(_BASE_FIRST, GRID_ROWS):
        ship_now[r] = grid[r, b]
    roll = ship_now[ShipRow.ROLL]
    meas[Meas.TIME] = k * rp[RunParam.SAMPLE_PERIOD]
    meas[Meas.ROLL] = roll_measurement(roll, draws[k], sens)
    meas[Meas.HEAVE] = ship_now[ShipRow.HEAVE]
    meas[Meas.GANTRY_X] = encoder_position(x[PlantState.GANTRY_X], sens)
    meas[Meas.ROPE_LENGTH] = x[PlantState.ROPE_LENGTH]
    _, _, deck_z, _ = deck_at(meas[Meas.TIME], sp)
    meas[Meas.DECK_Z] = deck_z - sp[ShipSource.DECK_HEIGHT] if deck_z > -math.inf else 0.0
    if sens[SensorParam.MRU] != 0.0:  # the MRU's readings, after the roll and pitch draws
        s1 = int(rp[RunParam.SAMPLES]) + 1
        m = 2 * s1 + k
        meas[Meas.BASE_X] = draws[m]
        meas[Meas.BASE_Y] = draws[m + s1]
        meas[Meas.HEAVE] = draws[m + 2 * s1]
        meas[Meas.YAW] = draws[m + 3 * s1]
    else:  # the true motion at the crane
        meas[Meas.BASE_X] = ship_now[ShipRow.BASE_X]
        meas[Meas.BASE_Y] = ship_now[ShipRow.BASE_Y]
        meas[Meas.YAW] = ship_now[ShipRow.YAW]
    encoders(k, x, rp, sens, draws, roll, ship_now[ShipRow.PITCH], meas)


sense_planar = specialise(sense, encoders=encoders_planar)
sense_3d = specialise(sense, encoders=encoders_3d)


@jitable
def _record(k: int, x: np.ndarray, meas: np.ndarray, out: np.ndarray, ship_now: np.ndarray,
            held: float, force: float, force_x: float, hoist: float, limits: float,
            limits_x: float, limits_hoist: float, pp: np.ndarray, sp: np.ndarray,
            ap: np.ndarray, rp: np.ndarray, mp: np.ndarray, acc: np.ndarray,
            log: np.ndarray) -> float:  # fmt: skip
    """Add sample k to the metric accumulator and, with traces, to the log; ``hoist`` is
    the period's l̈ [m/s²], ``limits*`` the `seacrane.plant.actuator.Limit` bits of the
    trolley, gantry and hoist drives. Returns the rope tension [N]."""
    roll = ship_now[ShipRow.ROLL]
    pitch = ship_now[ShipRow.PITCH]
    heave = ship_now[ShipRow.HEAVE]
    px, py, pz, tension, vz, ydd, xdd = sample_plant(x, ship_now, force, force_x, pp,
                                                     int(rp[RunParam.MODE]),
                                                     hoist)  # fmt: skip
    px, py = payload_in_mean_frame(px, py, ship_now)
    deck_x, deck_y, deck_z, deck_z_dot = deck_at(meas[Meas.TIME], sp)
    command = out[Out.FORCE]
    z_ref = pp[PlantParam.CRANE_HEIGHT] - planned_rope(meas[Meas.TIME], ap,
                                                       pp[PlantParam.ROPE_LENGTH])  # fmt: skip
    metrics_update(acc, mp, k, x[1], x[2], px, py, pz, z_ref, x[0], roll, pitch, heave, force,
                   command, tension, force_x, x[PlantState.ROPE_LENGTH_DOT], vz, deck_z,
                   deck_z_dot, deck_x, deck_y, ydd, xdd, limits, limits_x,
                   limits_hoist)  # fmt: skip
    if rp[RunParam.TRACES] != 0.0:
        for r in range(6):
            log[r, k] = x[r]
        log[LogRow.SHIP_ROLL_MEASURED, k] = meas[Meas.ROLL]
        log[LogRow.SHIP_ROLL_HAT, k] = out[Out.ROLL_HAT]
        log[LogRow.TROLLEY_Y_REF, k] = out[Out.TROLLEY_Y_REF]
        log[LogRow.FORCE_COMMAND, k] = command
        log[LogRow.FORCE, k] = force
        log[LogRow.SLIDING, k] = out[Out.SLIDING]
        log[LogRow.SLIDING_DOT, k] = out[Out.SLIDING_DOT]
        log[LogRow.GAIN, k] = out[Out.GAIN]
        log[LogRow.VOLTAGE, k] = held if ap[ActuatorParam.HAS_DRIVE] != 0.0 else math.nan
        log[LogRow.SHIP_ROLL, k] = roll
        log[LogRow.SHIP_PITCH, k] = pitch
        log[LogRow.SHIP_HEAVE, k] = heave
        log[LogRow.PAYLOAD_X, k] = px
        log[LogRow.PAYLOAD_Y, k] = py
        log[LogRow.PAYLOAD_Z, k] = pz
        log[LogRow.ROPE_TENSION, k] = tension
        log[LogRow.GANTRY_X, k] = x[PlantState.GANTRY_X]
        log[LogRow.GANTRY_X_DOT, k] = x[PlantState.GANTRY_X_DOT]
        log[LogRow.ROPE_LENGTH, k] = x[PlantState.ROPE_LENGTH]
        log[LogRow.ROPE_LENGTH_DOT, k] = x[PlantState.ROPE_LENGTH_DOT]
        log[LogRow.FORCE_X, k] = force_x
        log[LogRow.GANTRY_X_REF, k] = out[Out.GANTRY_X_REF]
        log[LogRow.SHIP_PITCH_HAT, k] = out[Out.PITCH_HAT]
        log[LogRow.SWAY_DELTA_HAT, k] = out[Out.SWAY_DELTA_HAT]
        log[LogRow.PAYLOAD_Z_REF, k] = z_ref
        log[LogRow.PAYLOAD_Z_DOT, k] = vz
        log[LogRow.DECK_Z, k] = deck_z
        log[LogRow.DECK_Z_DOT, k] = deck_z_dot
        log[LogRow.DECK_X, k] = deck_x
        log[LogRow.DECK_Y, k] = deck_y
        log[LogRow.ROPE_STRETCH, k] = x[PlantState.ROPE_STRETCH]
        log[LogRow.ROPE_STRETCH_DOT, k] = x[PlantState.ROPE_STRETCH_DOT]
        log[LogRow.TROLLEY_Y_DDOT, k] = ydd
        log[LogRow.GANTRY_X_DDOT, k] = xdd
        log[LogRow.ROPE_LENGTH_DDOT, k] = hoist
        log[LogRow.FORCE_X_COMMAND, k] = out[Out.FORCE_X] if int(rp[RunParam.MODE]) in (
            _GANTRY_MODE, _ELASTIC_GANTRY_MODE) else 0.0  # fmt: skip
        log[LogRow.TROLLEY_LIMITS, k] = limits
        log[LogRow.GANTRY_LIMITS, k] = limits_x
        log[LogRow.HOIST_LIMITS, k] = limits_hoist
        log[LogRow.SHIP_SURGE, k] = ship_now[ShipRow.BASE_X]
        log[LogRow.SHIP_SWAY, k] = ship_now[ShipRow.BASE_Y]
        log[LogRow.SHIP_YAW, k] = ship_now[ShipRow.YAW]
    return tension


@jitable
def drive_response(x: np.ndarray, ship_now: np.ndarray, hoist: float, pp: np.ndarray,
                   mode: int) -> tuple[float, float, float, float, float, float]:  # fmt: skip
    """The drives' view of the plant at this sample: ÿ = a_y + b_yy·f + b_yx·f_x and
    ẍ = a_x + b_xy·f + b_xx·f_x (the model's accelerations, `plant_accelerations`, affine
    in the trolley and gantry forces f, f_x [N]) under the period's hoist l̈ ``hoist``
    [m/s²]; returns (a_y, b_yy, b_yx, a_x, b_xy, b_xx) [m/s², 1/kg]. The slopes are
    differences over a force of (m_t + m_p)·1 m/s² (exact up to rounding: the response is
    affine)."""
    scale = pp[PlantParam.TROLLEY_MASS] + pp[PlantParam.PAYLOAD_MASS]
    y0, x0 = plant_accelerations(x, ship_now, 0.0, 0.0, hoist, pp, mode)
    y1, x1 = plant_accelerations(x, ship_now, scale, 0.0, hoist, pp, mode)
    if mode != _GANTRY_MODE and mode != _ELASTIC_GANTRY_MODE:
        return y0, (y1 - y0) / scale, 0.0, x0, 0.0, 1.0
    scale_x = scale + pp[PlantParam.GANTRY_MASS]
    y2, x2 = plant_accelerations(x, ship_now, 0.0, scale_x, hoist, pp, mode)
    return (y0, (y1 - y0) / scale, (y2 - y0) / scale_x, x0, (x1 - x0) / scale,
            (x2 - x0) / scale_x)  # fmt: skip


plant_accelerations = accelerations
"""The model's (ÿ, ẍ) the drives read (`drive_response`): by mode, or one mode's in a
kernel specialised for it."""


@jitable
def drives(out: np.ndarray, x: np.ndarray, meas: np.ndarray, ship_now: np.ndarray,
           pp: np.ndarray, ap: np.ndarray, ast: np.ndarray,
           mode: int) -> tuple:  # fmt: skip
    """The drives of period k: (held input, trolley force [N], gantry force [N], hoist l̈
    [m/s²], and the trolley's, gantry's and hoist's `seacrane.plant.actuator.Limit`
    bits). The hoist first (its l̈ enters the trolley's response), then the trolley with
    the gantry's clipped command, then the gantry with the trolley's applied force; with
    drive limits each reads the model's response at the sample (`drive_response`)."""
    hoist, limits_hoist = hoist_drive(meas[Meas.TIME], x[PlantState.ROPE_LENGTH],
                                      x[PlantState.ROPE_LENGTH_DOT], out[Out.HOIST_OFFSET],
                                      out[Out.HOIST_OFFSET_RATE], ap, ast)  # fmt: skip
    gantry = mode == _GANTRY_MODE or mode == _ELASTIC_GANTRY_MODE
    a_y, b_yy, b_yx, a_x, b_xy, b_xx = math.nan, math.nan, 0.0, math.nan, 0.0, math.nan
    if ap[ActuatorParam.HAS_LIMITS] != 0.0:
        a_y, b_yy, b_yx, a_x, b_xy, b_xx = drive_response(x, ship_now, hoist, pp, mode)
        if gantry:
            a_y += b_yx * gantry_force(out[Out.FORCE_X], ap)
    held, force, limits = actuate(out[Out.FORCE], meas[Meas.TROLLEY_Y], x[3], a_y, b_yy, ap,
                                  ast)  # fmt: skip
    force_x, limits_x = 0.0, 0.0
    if gantry:
        force_x, limits_x = gantry_drive(out[Out.FORCE_X], x[PlantState.GANTRY_X_DOT],
                                         a_x + b_xy * force, b_xx, ap, ast)  # fmt: skip
    return held, force, force_x, hoist, limits, limits_x, limits_hoist


@jitable
def advance(k: int, out: np.ndarray, x: np.ndarray, meas: np.ndarray, ship_now: np.ndarray,
            rp: np.ndarray, pp: np.ndarray, sp: np.ndarray, grid: np.ndarray,
            sens: np.ndarray, draws: np.ndarray, ap: np.ndarray, ast: np.ndarray,
            mp: np.ndarray, acc: np.ndarray, log: np.ndarray) -> int:  # fmt: skip
    """Period k with the controller output ``out`` (`Out`): actuate (`drives`), record,
    integrate, check, and sense t_{k+1}. Returns a `Status` (RUNNING while the run goes
    on)."""
    mode = int(rp[RunParam.MODE])
    held, force, force_x, hoist, limits, limits_x, limits_hoist = drives(
        out, x, meas, ship_now, pp, ap, ast, mode)  # fmt: skip
    tension = _record(k, x, meas, out, ship_now, held, force, force_x, hoist, limits, limits_x,
                      limits_hoist, pp, sp, ap, rp, mp, acc, log)  # fmt: skip
    ast[ActuatorState.ROPE_TENSION] = tension
    if k == int(rp[RunParam.SAMPLES]):
        return _OK
    if acc[MetricAcc.TOUCHDOWN_TIME] == acc[MetricAcc.TOUCHDOWN_TIME]:
        return _LANDED
    if not (math.isfinite(held) and math.isfinite(force_x)):
        return _BAD_FORCE
    n_sub = int(rp[RunParam.SUBSTEPS])
    rk4_period(x, sp, grid, 2 * k * n_sub, n_sub, rp[RunParam.INTEGRATOR_STEP], held, force_x,
               hoist, pp, ap, ActuatorParam.DRIVE, ap[ActuatorParam.HAS_DRIVE] != 0.0,
               mode)  # fmt: skip
    for r in range(PLANT_STATE_SIZE):
        if not math.isfinite(x[r]):
            return _BAD_STATE
    if abs(x[1]) >= _HALF_PI or abs(x[2]) >= _HALF_PI:
        return _BAD_SWAY
    if x[PlantState.ROPE_STRETCH] <= (ROPE_COLLAPSE_FRACTION - 1.0) * x[PlantState.ROPE_LENGTH]:
        return _BAD_ROPE  # r = l + e at most the fraction of l: the payload at the trolley
    sense(k + 1, x, rp, sp, grid, sens, draws, meas, ship_now)
    return _RUNNING


@jitable
def prepare_ship(sp: np.ndarray, rp: np.ndarray, grid: np.ndarray) -> None:
    """Fill the grid of a harmonic ship source for this run (other kinds come filled)."""
    if sp[ShipSource.KIND] == _HARMONIC:
        count = 2 * int(rp[RunParam.SAMPLES]) * int(rp[RunParam.SUBSTEPS]) + 1
        fill_harmonic_grid(sp, 0.5 * rp[RunParam.INTEGRATOR_STEP], count, grid)


sample_plant = sample
"""What `_record` samples of the plant (payload position, rope tension): `sample`, or in
a kernel of one mode the sample of that mode only."""

_record_planar = specialise(_record, sample_plant=sample_planar_only)
drives_planar = specialise(drives, drive_response=specialise(
    drive_response, plant_accelerations=accelerations_planar_only))  # fmt: skip
advance_planar = specialise(advance, rk4_period=rk4_planar_period, _record=_record_planar,
                            sense=sense_planar, drives=drives_planar)  # fmt: skip
"""`advance` of a run known to be planar."""
_record_full = specialise(_record, sample_plant=sample_full_only)
drives_full = specialise(drives, drive_response=specialise(
    drive_response, plant_accelerations=accelerations_full_only))  # fmt: skip
advance_full = specialise(advance, rk4_period=rk4_full_period, _record=_record_full,
                          sense=sense_3d, drives=drives_full)  # fmt: skip
"""`advance` of a run known to keep the gantry fixed."""
_record_gantry = specialise(_record, sample_plant=sample_gantry_only)
drives_gantry = specialise(drives, drive_response=specialise(
    drive_response, plant_accelerations=accelerations_gantry_only))  # fmt: skip
advance_gantry = specialise(advance, rk4_period=rk4_gantry_period, _record=_record_gantry,
                            sense=sense_3d, drives=drives_gantry)  # fmt: skip
"""`advance` of a run with the gantry actuated."""
_record_elastic = specialise(_record, sample_plant=sample_elastic_only)
drives_elastic = specialise(drives, drive_response=specialise(
    drive_response, plant_accelerations=accelerations_elastic_only))  # fmt: skip
advance_elastic = specialise(advance, rk4_period=rk4_elastic_period, _record=_record_elastic,
                             sense=sense_3d, drives=drives_elastic)  # fmt: skip
"""`advance` of a run with an elastic rope and the gantry held."""
advance_elastic_gantry = specialise(advance, rk4_period=rk4_elastic_gantry_period,
                                    _record=_record_elastic, sense=sense_3d,
                                    drives=drives_elastic)  # fmt: skip
"""`advance` of a run with an elastic rope and the gantry actuated."""
ADVANCE_BY_MODE = {int(Mode.PLANAR): advance_planar, int(Mode.FULL): advance_full,
                   int(Mode.GANTRY): advance_gantry, int(Mode.ELASTIC): advance_elastic,
                   int(Mode.ELASTIC_GANTRY): advance_elastic_gantry}  # fmt: skip
SENSE_BY_MODE = {int(Mode.PLANAR): sense_planar, int(Mode.FULL): sense_3d,
                 int(Mode.GANTRY): sense_3d, int(Mode.ELASTIC): sense_3d,
                 int(Mode.ELASTIC_GANTRY): sense_3d}  # fmt: skip

control_step = smc_control
"""The controller step `run` calls: the paper's SMC/FSMC; `run_for` specialises the same
source for another law (`seacrane.control.dispatch.CONTROL_BY_KIND`) or a user
`KernelController`."""


def _make_run(label: str = "builtin") -> Callable[..., None]:
    # in the closure: numba hashes it into the cache key (sources, and which specialisation)
    fingerprint = FINGERPRINT + ":" + label

    def run(kind: int, cp: np.ndarray, cs: np.ndarray, x: np.ndarray, rp: np.ndarray,
            pp: np.ndarray, sp: np.ndarray, grid: np.ndarray, sens: np.ndarray,
            draws: np.ndarray, ap: np.ndarray, ast: np.ndarray, mp: np.ndarray,
            acc: np.ndarray, metrics: np.ndarray, log: np.ndarray, res: np.ndarray,
            scratch: np.ndarray) -> None:  # fmt: skip
        """One whole run around ``control_step(kind, cp, cs, meas, out)``: from the plant
        state ``x`` (updated in place), fill the log (with traces) and ``metrics``
        (`seacrane.loop.metrics.METRICS` order); ``res = (status, last sample)``.
        ``scratch`` (`SCRATCH` floats) holds the measurement, the controller output and the
        true ship of the current sample."""
        _ = fingerprint
        meas = scratch[:MEAS_SIZE]
        out = scratch[MEAS_SIZE : MEAS_SIZE + OUT_SIZE]
        ship_now = scratch[MEAS_SIZE + OUT_SIZE : SCRATCH]
        n = int(rp[RunParam.SAMPLES])
        prepare_ship(sp, rp, grid)
        sense(0, x, rp, sp, grid, sens, draws, meas, ship_now)
        status = _RUNNING
        last = n
        for k in range(n + 1):
            res[1] = k  # progress, for a controller that raises (interpreted)
            out[:] = np.nan
            control_step(kind, cp, cs, meas, out)
            status = advance(k, out, x, meas, ship_now, rp, pp, sp, grid, sens, draws, ap,
                             ast, mp, acc, log)  # fmt: skip
            if status != _RUNNING:
                last = k
                break
        metrics_finish(acc, mp, metrics)
        res[0] = status
        res[1] = last

    return run


run = _make_run()
"""The whole-run composition (a plain function: `seacrane.jit.compile_kernel` compiles it,
`seacrane.jit.interpreted` runs it in CPython)."""
run_component = composition(run)


def run_for(step: Callable[..., None], label: str, mode: int | None = None
            ) -> Callable[..., None]:  # fmt: skip
    """`run` with another controller step ``step(kind, cp, cs, meas, out)`` (a component),
    and for a run of one ``mode`` (`seacrane.plant.dynamics.Mode`) with that mode's plant
    step only (the other models are then not compiled in); ``label`` names the
    specialisation in the kernel's cache key."""
    if mode is not None:
        return specialise(_make_run(f"{label}:mode{int(mode)}"), control_step=step,
                          advance=ADVANCE_BY_MODE[int(mode)],
                          sense=SENSE_BY_MODE[int(mode)])  # fmt: skip
    return specialise(_make_run(label), control_step=step)


def batch_for(run_fn: Callable[..., None], label: str) -> Callable[..., None]:
    """`batch` over another run composition (``run_for``)."""
    return specialise(_make_batch(label), run_component=composition(run_fn))


def _make_batch(label: str = "builtin") -> Callable[..., None]:
    fingerprint = FINGERPRINT + ":" + label

    def batch(rows: np.ndarray, kind: np.ndarray, cp: np.ndarray, cs: np.ndarray,
              x: np.ndarray, rp: np.ndarray, pp: np.ndarray, sp: np.ndarray,
              grid: np.ndarray, sens: np.ndarray, draws: np.ndarray, ap: np.ndarray,
              ast: np.ndarray, mp: np.ndarray, acc: np.ndarray, metrics: np.ndarray,
              log: np.ndarray, res: np.ndarray, scratch: np.ndarray) -> None:  # fmt: skip
        """`run` for the ``rows`` given, in parallel; every argument of `run` becomes an
        array with one row per run."""
        _ = fingerprint
        for q in prange(rows.shape[0]):
            r = rows[q]
            run_component(kind[r], cp[r], cs[r], x[r], rp[r], pp[r], sp[r], grid[r], sens[r],
                          draws[r], ap[r], ast[r], mp[r], acc[r], metrics[r], log[r], res[r],
                          scratch[r])  # fmt: skip

    return batch


batch = _make_batch()
"""Many runs of `run` in parallel (numba ``prange``)."""


def _make_entries() -> tuple[Callable[..., Any], ...]:
    """Entry points for drivers that step from Python (the step API, Python controllers):
    `prepare_ship`, `sense` and `advance` for one run, and `advance_runs` for N. Each closes
    over the fingerprint so that its cache entry follows every component it compiles in."""
    fingerprint = FINGERPRINT

    def prepare_entry(sp: np.ndarray, rp: np.ndarray, grid: np.ndarray) -> None:
        _ = fingerprint
        prepare_ship(sp, rp, grid)

    def sense_entry(k: int, x: np.ndarray, rp: np.ndarray, sp: np.ndarray, grid: np.ndarray,
                    sens: np.ndarray, draws: np.ndarray, meas: np.ndarray,
                    ship_now: np.ndarray) -> None:  # fmt: skip
        _ = fingerprint
        sense(k, x, rp, sp, grid, sens, draws, meas, ship_now)

    def advance_entry(k: int, out: np.ndarray, x: np.ndarray, meas: np.ndarray,
                      ship_now: np.ndarray, rp: np.ndarray, pp: np.ndarray, sp: np.ndarray,
                      grid: np.ndarray, sens: np.ndarray, draws: np.ndarray, ap: np.ndarray,
                      ast: np.ndarray, mp: np.ndarray, acc: np.ndarray,
                      log: np.ndarray) -> int:  # fmt: skip
        _ = fingerprint
        return advance(k, out, x, meas, ship_now, rp, pp, sp, grid, sens, draws, ap, ast, mp,
                       acc, log)

    def advance_runs(out: np.ndarray, x: np.ndarray, meas: np.ndarray, ship_now: np.ndarray,
                     k: np.ndarray, rp: np.ndarray, pp: np.ndarray, sp: np.ndarray,
                     grid: np.ndarray, sens: np.ndarray, draws: np.ndarray, ap: np.ndarray,
                     ast: np.ndarray, mp: np.ndarray, acc: np.ndarray, log: np.ndarray,
                     status: np.ndarray) -> None:  # fmt: skip
        """The step API's kernel: advance every run whose status is RUNNING by one period
        with its controller output ``out[r]`` (`advance`), in parallel; ``k[r]`` counts
        periods."""
        _ = fingerprint
        for r in prange(out.shape[0]):
            if status[r] != _RUNNING:
                continue
            status[r] = advance(k[r], out[r], x[r], meas[r], ship_now[r], rp[r], pp[r], sp[r],
                                grid[r], sens[r], draws[r], ap[r], ast[r], mp[r], acc[r],
                                log[r])  # fmt: skip
            if status[r] == _RUNNING:
                k[r] += 1

    def payload_runs(x: np.ndarray, ship_now: np.ndarray, rp: np.ndarray, pp: np.ndarray,
                     out: np.ndarray) -> None:  # fmt: skip
        """The payload position (X, Y, Z) [m] of N runs at their current samples into
        ``out`` (N, 3): `sample`, as `advance` records it."""
        _ = fingerprint
        for r in range(x.shape[0]):
            px, py, pz, _, _, _, _ = sample_plant(x[r], ship_now[r], 0.0, 0.0, pp[r],
                                                  int(rp[r, RunParam.MODE]), 0.0)  # fmt: skip
            px, py = payload_in_mean_frame(px, py, ship_now[r])
            out[r, 0] = px
            out[r, 1] = py
            out[r, 2] = pz

    return prepare_entry, sense_entry, advance_entry, advance_runs, payload_runs


prepare_entry, sense_entry, advance_entry, advance_runs, payload_runs = _make_entries()


