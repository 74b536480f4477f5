"""Run scenarios through the closed loop: one run, many runs, any controller.

``simulate(scenario)`` runs one scenario with its own SMC/FSMC; ``simulate(scenario, c)``
with another controller: a `seacrane.control.dispatch.CONTROLLERS` name, a built-in or user
`KernelController`, or a Python controller (``reset``/``step``). ``simulate_batch`` runs
many scenarios in parallel and returns their metrics (or full results).

Engines (`ENGINES`): ``"compiled"`` (default) runs the compositions of `seacrane.loop.kernel`
compiled by numba; ``"interpreted"`` runs the *same functions* in CPython (the readable /
debug path). A Python controller always runs interpreted, driven period by period through
the same `advance` composition (compiled unless the engine is ``"interpreted"``).

Everything that does not depend on the plant state is prepared here, in numpy: the ship
motion on the RK4 half-step grid (for motions other than still and harmonic, which the
kernel evaluates in place), the roll sensor's draws from its own random stream, and the
parameter vectors of plant, sensors, actuator, controller and metrics (`Prepared`).
"""

from __future__ import annotations

import functools
import math
import threading
import time
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from seacrane import __version__
from seacrane.control.dispatch import CONTROL_BY_KIND, is_builtin, make_controller
from seacrane.control.measurement import Meas, Measurement
from seacrane.control.motion import motion_for
from seacrane.control.protocol import (
    OUT_SIZE,
    ControllerKind,
    ControlOutput,
    KernelController,
    Out,
)
from seacrane.control.smc import SlidingModeController
from seacrane.control.smc3d import Fsmc3dController
from seacrane.errors import SeacraneInputError, SeacraneWarning
from seacrane.jit import (
    NUMBA_AVAILABLE,
    compile_kernel,
    compiled_ready,
    interpreted,
    jitable,
    set_threads,
    thread_count,
)
from seacrane.loop.config import Scenario
from seacrane.loop.kernel import (
    LOG_ROWS,
    RUN_SIZE,
    SCRATCH,
    SIGNAL_NAMES,
    LogRow,
    RunParam,
    Status,
    advance_entry,
    advance_runs,
    batch_for,
    payload_runs,
    prepare_entry,
    run_for,
    sense_entry,
)
from seacrane.loop.metrics import (
    METRIC_ACC,
    METRICS,
    N_METRICS,
    TRANSFER_TOLERANCE_PER_ROPE,
    compute_all,
    initial_metrics,
    metric_parameters,
    metrics_finish,
)
from seacrane.loop.result import SimulationResult
from seacrane.plant.actuator import initial_actuator_state, pack_actuator
from seacrane.plant.dynamics import (
    GRID_ROWS,
    PLANT_SIZE,
    PLANT_STATE_SIZE,
    SHIP_ROWS,
    SHIP_SOURCE_SIZE,
    Mode,
    PlantParam,
    PlantState,
    ShipKind,
    ShipRow,
    ShipSource,
    fill_base_rows,
    fill_roll_trig,
    full_sample,
    gantry_sample,
    pack_deck,
)
from seacrane.plant.model import base_motion_args
from seacrane.plant.sensors import mru_loop_readings, pack_sensors, sensor_draws
from seacrane.plant.ship import HarmonicMotion, HarmonicRoll, StillShip, grid_kinematics
from seacrane.seeding import random_streams

__all__ = [
    "ENGINES",
    "Prepared",
    "prepare",
    "simulate",
    "simulate_batch",
    "run_batch",
    "RunSummary",
    "scenario_controller",
    "leaves_plane",
    "plane_warnings",
    "warm_up",
    "COMPILE_BUDGET_S",
    "interpreted_estimate_s",
    "initial_stretch",
]

ENGINES = ("auto", "compiled", "interpreted")
"""``compiled``: numba; ``interpreted``: the same functions in CPython (bit-identical
results: tested on every built-in scenario and controller); ``auto``: a single run of a
built-in law runs compiled when its kernel is ready (compiled in this process or in numba's
disk cache) and otherwise interpreted until the interpreted time spent on that kernel in
this process would exceed `COMPILE_BUDGET_S` (then it is compiled); batches run compiled."""

COMPILE_BUDGET_S = 8.0
"""What compiling one run kernel costs, about [s] (7–12 s measured on a 2-core VM): ``auto``
interprets single runs of a kernel that is not ready while their total stays below it, so a
process never spends more than about twice the better of the two choices."""

_INTERPRETED_SPENT: dict[tuple[int, int], float] = {}
"""Seconds spent interpreting single runs of each (law, mode) kernel under ``auto``."""


def _check_engine(engine: str) -> bool:
    """Validate ``engine``; True to run compiled (``auto`` counts as compiled here: the
    per-run choice is `_auto_compiled`)."""
    if engine not in ENGINES:
        raise SeacraneInputError(f"engine: must be one of {', '.join(ENGINES)}, got {engine!r}")
    return engine != "interpreted" and NUMBA_AVAILABLE


def interpreted_estimate_s(samples: int, substeps: int, mode: int) -> float:
    """Expected CPU time of one interpreted run [s] of ``samples`` control periods with
    ``substeps`` RK4 steps each (measured: 65–80 µs per period and step for the planar
    model, 100–145 µs for the 3-D ones, on a 2-core VM; taken at the upper end)."""
    per = 85e-6 if mode == int(Mode.PLANAR) else 150e-6
    return samples * (1 + substeps) * per


# --------------------------------------------------------------------------------------
# Preparation
# --------------------------------------------------------------------------------------


def scenario_controller(scenario: Scenario) -> SlidingModeController | Fsmc3dController:
    """The scenario's own controller (its SMC/FSMC, or the 3-D FSMC where the scenario has
    a ``controller_3d`` or the default rule makes it 3-D, ``Scenario.own_3d``), freshly
    built, tracking the scenario's planned motion (`seacrane.control.motion.motion_for`)."""
    motion = motion_for(scenario, gantry=scenario.own_3d is not None)
    if scenario.own_3d is not None:
        return Fsmc3dController(scenario.controller, scenario.own_3d, scenario.nominal,
                                scenario.target_payload_y, scenario.estimator,
                                motion)  # fmt: skip
    return SlidingModeController(scenario.controller, scenario.nominal,
                                 scenario.target_payload_y, scenario.estimator,
                                 motion)  # fmt: skip


@functools.lru_cache(maxsize=512)
def _packed_controller(params: Any, nominal: Any, target: float, estimator: Any,
                       params_3d: Any = None,
                       motion: Any = None) -> tuple[int, np.ndarray, np.ndarray]:  # fmt: skip
    """(kind, parameter vector, initial state) of an SMC/FSMC, built once per tuning and
    motion plan (the frozen dataclasses are the key; building costs more than a short
    run)."""
    ctl = (SlidingModeController(params, nominal, target, estimator, motion)
           if params_3d is None
           else Fsmc3dController(params, params_3d, nominal, target, estimator, motion))
    cp = ctl.parameter_vector
    cp.flags.writeable = False
    return int(ctl.kind), cp, ctl.initial_state


def _resolve_controller(scenario: Scenario, controller: Any) -> Any:
    if controller is None:
        if scenario.user_controller is not None:
            return make_controller(scenario.user_controller, scenario)
        return scenario_controller(scenario)
    if isinstance(controller, str):
        return make_controller(controller, scenario)
    return controller


@functools.lru_cache(maxsize=16)
def _half_grid(size: int, dt: float) -> np.ndarray:
    t = np.arange(size) * (0.5 * dt)
    t.flags.writeable = False
    return t


def _ship_source(motion: Any, size: int, dt: float, grid_out: np.ndarray | None
                 ) -> tuple[np.ndarray, np.ndarray, bool]:  # fmt: skip
    """(source vector, grid, in-plane) of a ship motion on the half-step grid of ``size``
    points. A harmonic grid is left for the kernel to fill (`prepare_ship`). In-plane: no
    pitch, no surge acceleration a_x and no yaw (the motions that excite δ; the base's sway
    acceleration a_y stays in the plane), so the planar model is exact."""
    sp = np.zeros(SHIP_SOURCE_SIZE)
    if type(motion) is StillShip:
        sp[ShipSource.KIND] = ShipKind.STILL
        still = np.zeros((GRID_ROWS, 1))
        still[ShipRow.COS_ROLL] = 1.0
        return sp, still, True
    grid = np.empty((GRID_ROWS, size)) if grid_out is None else grid_out[:, :size]
    if type(motion) is HarmonicRoll:
        sp[ShipSource.KIND] = ShipKind.HARMONIC
        sp[ShipSource.ROLL_AMPLITUDE] = motion.amplitude
        sp[ShipSource.ROLL_FREQUENCY] = motion.frequency
        sp[ShipSource.ROLL_PHASE] = motion.phase
        return sp, grid, True
    if type(motion) is HarmonicMotion and _kernel_harmonic(motion):
        sp[ShipSource.KIND] = ShipKind.HARMONIC
        first = {"heave": ShipSource.HEAVE_AMPLITUDE, "roll": ShipSource.ROLL_AMPLITUDE,
                 "pitch": ShipSource.PITCH_AMPLITUDE}  # fmt: skip
        for name, values in motion.channels().items():
            if name in first:  # any other channel is zero here (`_kernel_harmonic`)
                sp[first[name] : first[name] + 3] = values
        return sp, grid, motion.pitch_amplitude == 0.0
    sp[ShipSource.KIND] = ShipKind.GRID
    t = _half_grid(size, dt)
    kin = grid_kinematics(motion, t)
    for row, name in enumerate(SHIP_ROWS):
        grid[row] = np.broadcast_to(getattr(kin, name), t.shape)
    fill_roll_trig(grid)
    fill_base_rows(kin, grid)
    in_plane = not any(np.any(grid[row]) for row in _OUT_OF_PLANE_ROWS)
    return sp, grid, in_plane


def leaves_plane(ship: Any, simulation: Any) -> bool:
    """Whether a run of ``simulation`` on ``ship`` is out of the crane's plane by the loop's
    own test (the one that picks the plant model in `prepare`): the base pitches, surges
    (a_x) or yaws somewhere on the run's integrator grid, or the sway starts with δ ≠ 0.
    In the plane the out-of-plane sway δ stays 0 and the planar model is exact."""
    n_sub = simulation.substeps
    size = 2 * simulation.samples * n_sub + 1
    _, _, in_plane = _ship_source(ship, size, simulation.control_period / n_sub, None)
    return not in_plane or simulation.initial_sway_delta != 0.0


_OUT_OF_PLANE_ROWS = (ShipRow.PITCH, ShipRow.PITCH_DOT, ShipRow.PITCH_DDOT,
                      ShipRow.BASE_ACCEL_X, ShipRow.YAW_DOT, ShipRow.YAW_DDOT)  # fmt: skip
"""Grid rows whose motion makes δ ≡ 0 inexact (the planar model is used only without)."""


def _kernel_harmonic(motion: Any) -> bool:
    """Whether the kernel's harmonic source (heave, roll and pitch channels) carries all of
    a `HarmonicMotion`: one with a harmonic surge, sway or yaw goes the grid path (sampled
    by its ``kinematics``)."""
    amplitudes = [values[0] for name, values in motion.channels().items()
                  if name not in ("heave", "roll", "pitch")]  # fmt: skip
    amplitudes += [getattr(motion, f"{name}_amplitude", 0.0) for name in ("surge", "sway", "yaw")]
    return not any(a != 0.0 for a in amplitudes)


_TLS = threading.local()


def _thread_grid(size: int) -> np.ndarray:
    """This thread's reusable ship-grid buffer (first-touch page faults of a fresh buffer
    cost more than a run)."""
    buf = getattr(_TLS, "grid", None)
    if buf is None or buf.size < GRID_ROWS * size:
        buf = np.zeros(GRID_ROWS * size)
        _TLS.grid = buf
    return buf[: GRID_ROWS * size].reshape(GRID_ROWS, size)  # C-contiguous


@dataclass(frozen=True)
class _OwnController:
    """Stands for the scenario's own SMC/FSMC (packed once per tuning, `_packed_controller`)."""

    name: str


_OWN = {(True, False): _OwnController("fsmc"), (False, False): _OwnController("smc"),
        (True, True): _OwnController("fsmc-3d"), (False, True): _OwnController("smc-3d")}


def _compiled_builtin(ctl: Any) -> bool:
    return isinstance(ctl, _OwnController) or is_builtin(ctl)


@dataclass
class Prepared:
    """One scenario and controller, packed for the kernels (see `seacrane.loop.kernel`)."""

    scenario: Scenario
    controller: Any
    kind: int
    cp: np.ndarray
    cs: np.ndarray
    x: np.ndarray
    rp: np.ndarray
    pp: np.ndarray
    sp: np.ndarray
    grid: np.ndarray
    sens: np.ndarray
    draws: np.ndarray
    ap: np.ndarray
    ast: np.ndarray
    mp: np.ndarray
    traces: bool
    out_of_plane: bool = False
    """The run leaves the crane's plane (`leaves_plane`)."""

    @property
    def samples(self) -> int:
        """n: control periods (samples 0…n)."""
        return int(self.rp[RunParam.SAMPLES])


def _metric_targets(scenario: Scenario) -> dict[str, float]:
    """Reference-frame targets of the 3-D metrics: the payload hanging on a ship at rest
    (X_d = x, or the landing spot's X [m]; Z_d = h − l [m]), the static tension m_p g [N]
    and the landing spot (NaN: none)."""
    crane = scenario.crane
    deck = scenario.landing
    out = {"target_payload_x_m": float(crane.gantry_position if deck is None
                                       else deck.target_x),
           "target_payload_z_m": float(crane.crane_height - scenario.rope_length),
           "static_tension_N": float(crane.payload_mass * crane.gravity),
           "criteria_payload_band_m": float(scenario.criteria.payload_band),
           "criteria_sway_band_rad": float(scenario.criteria.sway_band),
           "transfer_tolerance_m": float(scenario.rope_length * TRANSFER_TOLERANCE_PER_ROPE),
           "move_direction": float(np.sign(scenario.target_payload_y
                                           - scenario.simulation.initial_trolley_y)),
           }  # fmt: skip
    bound = transfer_time_bound(scenario)
    if math.isfinite(bound):  # NaN (no limit to plan within): left out, as compute_all reads
        out["transfer_time_bound_s"] = bound
    if deck is not None:
        out["deck_x_m"], out["deck_y_m"] = float(deck.target_x), float(deck.target_y)
        out["deck_z_m"] = float(deck.height)  # at rest: the Z metrics' deck reference
    return out


def _metric_parameters(scenario: Scenario) -> np.ndarray:
    t = _metric_targets(scenario)
    return metric_parameters(float(scenario.target_payload_y), scenario.band_start,
                             scenario.simulation.control_period,
                             target_payload_x=t["target_payload_x_m"],
                             target_payload_z=t["target_payload_z_m"],
                             static_tension=t["static_tension_N"],
                             deck_x=t.get("deck_x_m", math.nan),
                             deck_y=t.get("deck_y_m", math.nan),
                             deck_height=t.get("deck_z_m", math.nan),
                             transfer_tolerance=t["transfer_tolerance_m"],
                             move_direction=t["move_direction"],
                             transfer_time_bound=t.get("transfer_time_bound_s",
                                                       math.nan))  # fmt: skip


def transfer_time_bound(scenario: Scenario) -> float:
    """The minimum transfer time of the scenario's move [s]: the rest-to-rest move of the
    trolley (and of the gantry towards ``controller_3d.target_payload_x``) with zero
    residual sway of the plant's linearised pendulum within the drives' full limits
    (`seacrane.control.planner.minimum_transfer_time`; the slower axis); NaN where an
    axis that moves has no finite acceleration limit, 0 without a move."""
    from seacrane.control.motion import axis_limits, rope_profile
    from seacrane.control.planner import minimum_transfer_time

    crane = scenario.crane
    moves = [(scenario.target_payload_y - scenario.simulation.initial_trolley_y, False)]
    p3 = scenario.controller_3d
    if p3 is not None and p3.target_payload_x is not None:
        moves.append((p3.target_payload_x - crane.gantry_position, True))
    bound = 0.0
    for distance, gantry in moves:
        if distance == 0.0:
            continue
        a_lim, _, speed, jerk = axis_limits(scenario, gantry)
        if not math.isfinite(a_lim):
            return math.nan
        bound = max(bound, minimum_transfer_time(float(distance), float(scenario.rope_length),
                                                 float(crane.gravity), speed, a_lim, jerk,
                                                 rope_profile(scenario)))
    return bound


def _drives_gantry(scenario: Scenario, ctl: Any) -> bool:
    """Whether the controller commands the gantry force (a 3-D controller): the gantry is
    then an actuated axis of the plant."""
    if isinstance(ctl, _OwnController):
        return scenario.own_3d is not None
    return bool(getattr(ctl, "drives_gantry", False))


def _draws(seed: int, samples: int, pitch: bool) -> np.ndarray:
    """The sensor noise draws of a run (a fresh array: `_cached_draws` keeps the last ones
    of each seed, since spawning the streams costs more than the run's arithmetic)."""
    if samples > _DRAWS_CACHE_SAMPLES:
        return _new_draws(seed, samples, pitch)
    return _cached_draws(seed, samples, pitch).copy()


def _run_draws(scenario: Scenario, samples: int, pitch: bool) -> np.ndarray:
    """The draws vector of a run: the IMU's roll (and pitch) draws (`_draws`); with an MRU
    (`sensors.mru`) the pitch block always, then the MRU's readings at the samples
    (`seacrane.plant.sensors.mru_loop_readings`, its own stream ``mru``)."""
    mru = scenario.sensors.mru
    if mru is None:
        return _draws(scenario.seed, samples, pitch)
    readings = mru_loop_readings(scenario.ship, samples, scenario.simulation.control_period,
                                 mru, random_streams(scenario.seed)["mru"])  # fmt: skip
    return np.concatenate([_draws(scenario.seed, samples, True), readings])


def _new_draws(seed: int, samples: int, pitch: bool) -> np.ndarray:
    streams = random_streams(seed)
    return sensor_draws(streams["roll_sensor"], samples,
                        streams["pitch_sensor"] if pitch else None)  # fmt: skip


_DRAWS_CACHE_SAMPLES = 50_000
"""Runs up to this many samples keep their draws in `_cached_draws` (16 × 0.8 MB at most)."""


@functools.lru_cache(maxsize=16)
def _cached_draws(seed: int, samples: int, pitch: bool) -> np.ndarray:
    draws = _new_draws(seed, samples, pitch)
    draws.flags.writeable = False
    return draws


def initial_stretch(scenario: Scenario, x: np.ndarray, pp: np.ndarray,
                    gantry_free: bool) -> float:  # fmt: skip
    """The elastic rope's stretch at t = 0 [m]: the rigid rope's tension at the initial
    state (at rest, the ship's motion at t = 0, no trolley or gantry force) over
    k = EA/l, so that the payload starts in the quasi-static equilibrium of the wire
    (m_p·g·l/EA hanging still on a ship at rest) and converges to the rigid run as
    EA → ∞; ė(0) = 0 (the rigid tension's rate is 0 from rest)."""
    kin = scenario.ship.kinematics(0.0)
    ship = np.array([float(getattr(kin, name)) for name in SHIP_ROWS]
                    + [math.sin(float(kin.roll)), math.cos(float(kin.roll))]
                    + list(base_motion_args(kin)))  # fmt: skip
    rigid = x.copy()
    rigid[PlantState.ROPE_STRETCH] = 0.0
    if gantry_free:
        _, _, _, tension, _, _, _ = interpreted(gantry_sample)(rigid, ship, 0.0, 0.0, pp, 0.0)
    else:
        _, _, _, tension, _, _, _ = interpreted(full_sample)(rigid, ship, 0.0, pp, 0.0)
    assert scenario.rope is not None
    return float(tension) * scenario.rope_length / scenario.rope.stiffness


def prepare(scenario: Scenario, controller: Any = None, *, traces: bool = True,
            grid_out: np.ndarray | None = None) -> Prepared:  # fmt: skip
    """Pack a scenario and a controller for the kernels.

    Parameters
    ----------
    scenario : Scenario
        The validated scenario.
    controller : str, KernelController or Python controller, optional
        Instead of the scenario's own SMC/FSMC.
    traces : bool
        Keep the log rows (full signals) or only the metrics.
    grid_out : ndarray, optional
        A (11, >= grid) buffer for the ship grid (reused).
    """
    sim = scenario.simulation
    ts, n_sub, n = sim.control_period, sim.substeps, sim.samples
    dt = ts / n_sub
    ctl = (_OWN[(bool(scenario.controller.fuzzy), scenario.own_3d is not None)]
           if controller is None and scenario.user_controller is None
           else _resolve_controller(scenario, controller))
    sp, grid, in_plane = _ship_source(scenario.ship, 2 * n * n_sub + 1, dt, grid_out)
    pack_deck(scenario.landing, sp)
    rp = np.zeros(RUN_SIZE)
    rp[RunParam.SAMPLES] = n
    rp[RunParam.SUBSTEPS] = n_sub
    rp[RunParam.SAMPLE_PERIOD] = ts
    rp[RunParam.INTEGRATOR_STEP] = dt
    if scenario.rope is not None:
        mode = Mode.ELASTIC_GANTRY if _drives_gantry(scenario, ctl) else Mode.ELASTIC
    elif _drives_gantry(scenario, ctl):
        mode = Mode.GANTRY
    elif in_plane and sim.initial_sway_delta == 0.0 and scenario.hoist is None:
        mode = Mode.PLANAR
    else:
        mode = Mode.FULL
    rp[RunParam.MODE] = float(mode)
    rp[RunParam.TRACES] = 1.0 if traces else 0.0
    crane = scenario.crane
    pp = np.zeros(PLANT_SIZE)
    pp[PlantParam.TROLLEY_MASS] = crane.trolley_mass
    pp[PlantParam.PAYLOAD_MASS] = crane.payload_mass
    pp[PlantParam.GRAVITY] = crane.gravity
    pp[PlantParam.CRANE_HEIGHT] = crane.crane_height
    pp[PlantParam.GANTRY_POSITION] = crane.gantry_position
    pp[PlantParam.ROPE_LENGTH] = scenario.rope_length
    pp[PlantParam.GANTRY_MASS] = crane.gantry_mass
    if scenario.rope is not None:
        pp[PlantParam.ROPE_STIFFNESS] = scenario.rope.stiffness
        pp[PlantParam.ROPE_DAMPING] = scenario.rope.damping
    rig = scenario.rig
    ap = pack_actuator(sim.force_limit, 0 if rig is None else rig.delay_samples,
                       None if rig is None else rig.drive, ts,
                       gantry_force_limit=sim.gantry_force_limit,
                       hoist=scenario.hoist, limits=scenario.actuator)  # fmt: skip
    x = np.zeros(PLANT_STATE_SIZE)
    x[PlantState.TROLLEY_Y] = sim.initial_trolley_y
    x[PlantState.SWAY_THETA] = sim.initial_sway_theta
    x[PlantState.SWAY_DELTA] = sim.initial_sway_delta
    x[PlantState.GANTRY_X] = crane.gantry_position
    x[PlantState.ROPE_LENGTH] = scenario.rope_length
    if scenario.rope is not None:
        x[PlantState.ROPE_STRETCH] = initial_stretch(scenario, x, pp, mode == Mode.ELASTIC_GANTRY)
    if controller is None and scenario.user_controller is None:
        kind, cp, cs0 = _packed_controller(scenario.controller, scenario.nominal,
                                           float(scenario.target_payload_y),
                                           scenario.estimator,
                                           scenario.own_3d,
                                           motion_for(scenario, gantry=(
                                               scenario.own_3d is not None)))  # fmt: skip
        cs = cs0.copy()
    elif isinstance(ctl, KernelController):
        kind, cp, cs = int(ctl.kind), ctl.parameter_vector.view(), ctl.initial_state.copy()
    else:
        kind, cp, cs = -1, np.zeros(1), np.zeros(1)
    # the parameters read-only, as the scenario's own packed controller's: numba types a
    # read-only array apart, and one kernel would otherwise compile twice
    cp.flags.writeable = False
    return Prepared(
        scenario=scenario, controller=ctl, kind=kind, cp=cp, cs=cs, x=x, rp=rp, pp=pp,
        sp=sp, grid=grid, sens=pack_sensors(scenario.sensors, rig, 1.0 / ts),
        draws=_run_draws(scenario, n + 1, mode != Mode.PLANAR),
        ap=ap, ast=initial_actuator_state(),
        mp=_metric_parameters(scenario),
        traces=traces,
        out_of_plane=not in_plane or sim.initial_sway_delta != 0.0,
    )  # fmt: skip


# --------------------------------------------------------------------------------------
# Kernels (compiled lazily, cached on disk)
# --------------------------------------------------------------------------------------


_COMPOSITIONS = {"advance": advance_entry,
                 "sense": sense_entry, "prepare_ship": prepare_entry,
                 "advance_runs": advance_runs, "payload_runs": payload_runs,
                 "initial_metrics": initial_metrics,
                 "metrics_finish": metrics_finish}  # fmt: skip


@functools.cache
def _compiled(name: str) -> Callable[..., Any]:
    """The compiled form of a built-in composition (numba caches it on disk)."""
    fn = _COMPOSITIONS[name]
    if name in ("initial_metrics", "metrics_finish"):
        return fn  # type: ignore[no-any-return]  # components: compiled on their own when called
    return compile_kernel(fn, parallel=name == "advance_runs")


@functools.cache
def _kind_kernels(kind: int, mode: int) -> tuple[Any, Any]:
    """(run, batch) compositions specialised to the built-in law of ``kind`` and to the
    plant model of ``mode`` (`seacrane.plant.dynamics.Mode`)."""
    label = f"kind{int(kind)}"
    run_fn = run_for(CONTROL_BY_KIND[ControllerKind(kind)], label, mode)
    return run_fn, batch_for(run_fn, f"{label}:mode{int(mode)}")


@functools.cache
def _kind_compiled(kind: int, mode: int, name: str) -> Callable[..., Any]:
    """The compiled run or batch kernel of the built-in law ``kind`` (cached on disk)."""
    fn = _kind_kernels(kind, mode)[0 if name == "run" else 1]
    return compile_kernel(fn, parallel=name == "batch")


@functools.cache
def _kind_plain(kind: int, mode: int, name: str) -> Callable[..., Any]:
    """The interpreted run or batch composition of the built-in law ``kind``."""
    return interpreted(_kind_kernels(kind, mode)[0 if name == "run" else 1])


@functools.cache
def _plain(name: str) -> Callable[..., Any]:
    """The interpreted form of a built-in composition."""
    return interpreted(_COMPOSITIONS[name])


def _user_kernels(ctl: KernelController) -> tuple[Callable[..., Any], Callable[..., Any]]:
    """(interpreted run, compiled run) for a user `KernelController` (compiled without a
    cache: its code lives outside seacrane)."""
    cached = _USER_KERNELS.get(id(ctl.step_function))
    if cached is not None and cached[0] is ctl.step_function:
        return cached[1]  # type: ignore[no-any-return]
    user = jitable(ctl.step_function)

    def adapter(kind: int, cp: np.ndarray, cs: np.ndarray, meas: np.ndarray,
                out: np.ndarray) -> None:  # fmt: skip
        user(cp, cs, meas, out)

    user_run = run_for(jitable(adapter), f"user:{id(ctl.step_function)}")
    kernels = (interpreted(user_run), compile_kernel(user_run, cache=False))
    _USER_KERNELS[id(ctl.step_function)] = (ctl.step_function, kernels)
    return kernels


_USER_KERNELS: dict[int, tuple[Any, tuple[Callable[..., Any], Callable[..., Any]]]] = {}
"""Kernels of user step functions, compiled once per function and process."""


# --------------------------------------------------------------------------------------
# Results
# --------------------------------------------------------------------------------------


def _message(status: int, last: int, ts: float, x: np.ndarray, name: str) -> tuple[str, str]:
    if status == Status.OK:
        return "ok", ""
    if status == Status.LANDED:
        return "ok", f"landed at t={last * ts:.4g} s"
    if status == Status.BAD_FORCE:
        return "diverged", (f"controller {name!r} produced a non-finite force at "
                            f"t={last * ts:.4g} s")  # fmt: skip
    if status == Status.BAD_STATE:
        return "diverged", (f"state became non-finite between t={last * ts:.4g} s and "
                            f"{(last + 1) * ts:.4g} s")  # fmt: skip
    if status == Status.BAD_ROPE:
        return "diverged", (f"the slack rope let the payload rise to the trolley by "
                            f"t={(last + 1) * ts:.4g} s (stretch "
                            f"{x[PlantState.ROPE_STRETCH]:.3g} m of "
                            f"{x[PlantState.ROPE_LENGTH]:.3g} m paid out)")  # fmt: skip
    return "diverged", (f"sway left (-pi/2, pi/2) rad by t={(last + 1) * ts:.4g} s "
                        f"(theta={x[1]:.3g}, delta={x[2]:.3g} rad)")  # fmt: skip


def _controller_name(ctl: Any) -> str:
    return str(getattr(ctl, "name", type(ctl).__name__))


def _result(p: Prepared, log: np.ndarray, count: int, status: str, message: str
            ) -> SimulationResult:  # fmt: skip
    sc = p.scenario
    ts = float(p.rp[RunParam.SAMPLE_PERIOD])
    signals: dict[str, np.ndarray] = {"time": np.arange(count) * ts}
    drive = sc.rig is not None
    for row, name in enumerate(SIGNAL_NAMES):
        if row == LogRow.VOLTAGE and not drive:
            continue
        signals[name] = log[row, :count]  # views of the run's own log (no other owner)
    return SimulationResult(
        scenario_id=sc.id,
        signals=signals,
        target_payload_y=sc.target_payload_y,
        status=status,
        message=message,
        meta={
            "seed": sc.seed,
            "control_period_s": ts,
            "integrator_step_s": float(p.rp[RunParam.INTEGRATOR_STEP]),
            "duration_s": sc.simulation.duration,
            "band_start_s": sc.band_start,
            "crane_height_m": sc.crane.crane_height,
            "trolley_mass_kg": sc.crane.trolley_mass,
            "gantry_mass_kg": sc.crane.gantry_mass,
            "gravity_m_per_s2": sc.crane.gravity,
            **({} if sc.simulation.force_limit is None
               else {"force_limit_N": sc.simulation.force_limit}),
            **({} if sc.simulation.gantry_force_limit is None
               else {"gantry_force_limit_N": sc.simulation.gantry_force_limit}),
            **_metric_targets(sc),
            "drive_limits": ", ".join(f.name for f in fields(sc.actuator)
                                      if math.isfinite(getattr(sc.actuator, f.name))),
            **({} if sc.rope is None else {"rope_stiffness_N": sc.rope.stiffness,
                                           "rope_damping": sc.rope.damping}),
            "controller": _controller_name(p.controller),
            "seacrane_version": __version__,
        },
    )


# --------------------------------------------------------------------------------------
# One run
# --------------------------------------------------------------------------------------


def _auto_compiled(p: Prepared, mode: int, args: tuple) -> tuple[bool, tuple[int, int] | None]:
    """``auto``'s choice for one run of a built-in law: (compiled?, the key under which to
    book the interpreted time, or None). Compiled when the kernel is ready; else
    interpreted while the time spent interpreting it stays within `COMPILE_BUDGET_S`."""
    key = (int(p.kind), mode)
    if compiled_ready(_kind_compiled(p.kind, mode, "run"), args):
        return True, None
    estimate = interpreted_estimate_s(p.samples, int(p.rp[RunParam.SUBSTEPS]), mode)
    if _INTERPRETED_SPENT.get(key, 0.0) + estimate > COMPILE_BUDGET_S:
        return True, None
    return False, key


def _run_kernel(p: Prepared, compiled: bool, auto: bool = False) -> SimulationResult:
    n = p.samples
    log = np.full((LOG_ROWS, n + 1) if p.traces else (LOG_ROWS, 1), math.nan)
    acc = np.empty(METRIC_ACC)
    _plain("initial_metrics")(acc)
    metrics = np.empty(N_METRICS)
    res = np.zeros(2)
    ctl = p.controller
    scratch = np.empty(SCRATCH)
    args = (p.kind, p.cp, p.cs, p.x, p.rp, p.pp, p.sp, p.grid, p.sens, p.draws, p.ap, p.ast,
            p.mp, acc, metrics, log, res, scratch)  # fmt: skip
    spent_key = None
    if _compiled_builtin(ctl):
        mode = int(p.rp[RunParam.MODE])
        if compiled and auto:
            compiled, spent_key = _auto_compiled(p, mode, args)
        kernel = (_kind_compiled(p.kind, mode, "run") if compiled
                  else _kind_plain(p.kind, mode, "run"))  # fmt: skip
    else:
        plain_run, compiled_run = _user_kernels(ctl)
        kernel = compiled_run if compiled else plain_run
    start = time.process_time()
    try:
        with np.errstate(all="ignore"):
            kernel(*args)
    except KeyboardInterrupt:
        raise
    except BaseException as exc:  # noqa: BLE001 - a user kernel step raised (SystemExit too)
        if _compiled_builtin(ctl):
            raise  # a built-in law does not raise: a bug, not a bad input
        return _user_failure(p, ctl, exc, log, int(res[1]))
    if spent_key is not None:
        _INTERPRETED_SPENT[spent_key] = (_INTERPRETED_SPENT.get(spent_key, 0.0)
                                         + time.process_time() - start)  # fmt: skip
    status, last = int(res[0]), int(res[1])
    text, message = _message(status, last, float(p.rp[RunParam.SAMPLE_PERIOD]), p.x,
                             _controller_name(ctl))  # fmt: skip
    return _result(p, log, last + 1, text, message)


def _user_failure(p: Prepared, ctl: Any, exc: Exception, log: np.ndarray,
                  k: int) -> SimulationResult:  # fmt: skip
    """A user kernel controller that does not compile (bad input, exit 2) or raised at
    sample ``k`` (a failed run: the samples before it are kept)."""
    name = _controller_name(ctl)
    text = " ".join(str(exc).split())
    if NUMBA_AVAILABLE:
        from numba.core.errors import NumbaError

        if isinstance(exc, NumbaError):
            first = text.split("During:")[0].strip()[:300]
            hint = ("the parameter vector is read-only: keep what changes in the state "
                    "vector" if "readonly" in text and "setitem" in text else
                    "fix it, or give a Python controller with reset() and step() instead")
            raise SeacraneInputError(
                f"controller {name!r}: the step function does not compile with numba "
                f"({type(exc).__name__}: {first}); {hint}"
            ) from None
    ts = float(p.rp[RunParam.SAMPLE_PERIOD])
    message = (f"controller {name!r} failed at t={k * ts:.4g} s: raised "
               f"{type(exc).__name__}: {text[:300]}")  # fmt: skip
    return _result(p, log, k, "failed", message)


def _as_output(value: Any, out: np.ndarray) -> str | None:
    """Copy a Python controller's return value into ``out``; an error text if it is no force."""
    if isinstance(value, ControlOutput):
        for slot in Out:
            out[slot] = float(getattr(value, slot.name.lower()))
        return None
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        shape = getattr(value, "shape", None)
        what = f"an array of shape {shape}" if shape is not None else type(value).__name__
        return f"returned {what}, expected a ControlOutput or a force [N]"
    out[Out.FORCE] = float(value)
    return None


def _run_python_controller(p: Prepared, compiled: bool) -> SimulationResult:
    """Drive a Python controller period by period through `advance` (same sensors,
    actuator, plant and metrics as the kernels)."""
    ctl = p.controller
    name = _controller_name(ctl)
    n = p.samples
    ts = float(p.rp[RunParam.SAMPLE_PERIOD])
    log = np.full((LOG_ROWS, n + 1) if p.traces else (LOG_ROWS, 1), math.nan)
    acc = np.empty(METRIC_ACC)
    _plain("initial_metrics")(acc)
    meas = np.empty(len(Meas))
    ship_now = np.empty(GRID_ROWS)
    out = np.empty(OUT_SIZE)
    adv = _compiled("advance") if compiled else _plain("advance")
    sns = _compiled("sense") if compiled else _plain("sense")
    ctl.reset()
    (_compiled("prepare_ship") if compiled else _plain("prepare_ship"))(p.sp, p.rp, p.grid)
    sns(0, p.x, p.rp, p.sp, p.grid, p.sens, p.draws, meas, ship_now)
    status, last = Status.RUNNING, n
    for k in range(n + 1):
        m = Measurement.from_vector(meas)
        out[:] = math.nan
        try:
            problem = _as_output(ctl.step(m), out)
        except KeyboardInterrupt:
            raise
        except BaseException as exc:  # noqa: BLE001 - a user controller failed (SystemExit too)
            problem = f"raised {type(exc).__name__}: {exc}"
        if problem is not None:
            message = f"controller {name!r} failed at t={k * ts:.4g} s: {problem}"
            return _result(p, log, k, "failed", message)
        with np.errstate(all="ignore"):
            status = Status(int(adv(k, out, p.x, meas, ship_now, p.rp, p.pp, p.sp, p.grid,
                                    p.sens, p.draws, p.ap, p.ast, p.mp, acc, log)))
        if status != Status.RUNNING:
            last = k
            break
    text, message = _message(int(status), last, ts, p.x, name)
    return _result(p, log, last + 1, text, message)


def simulate(scenario: Scenario, controller: Any = None, *,
             engine: str = "auto") -> SimulationResult:  # fmt: skip
    """Run one scenario through the closed loop.

    Parameters
    ----------
    scenario : Scenario
        The validated scenario.
    controller : str, KernelController or Python controller, optional
        Instead of the scenario's own SMC/FSMC: a `seacrane.control.dispatch.CONTROLLERS`
        name, a built-in controller object, a user `KernelController`, or any object with
        ``reset()`` and ``step(Measurement)`` (run interpreted). It is reset before the run.
    engine : str
        ``"auto"`` (default: compiled when the kernel is ready, else interpreted while that
        is cheaper than compiling; see `ENGINES`), ``"compiled"`` or ``"interpreted"``
        (the same functions in CPython). The result is the same, bit for bit.

    Returns
    -------
    SimulationResult
        Series at the control instants; ``status`` is ``"diverged"`` when the run stopped
        early (or ``"failed"`` when a Python controller failed), with the samples up to
        that point and the reason in ``message``.

    Warns (`seacrane.errors.SeacraneWarning`, through `warnings`) where a 3-D controller
    drives a gantry of ``crane.gantry_mass = 0``, and where the run leaves the crane's
    plane while the scenario's own controller stays planar for want of a declared gantry
    (`plane_warnings`).
    """
    compiled = _check_engine(engine)
    sim = scenario.simulation
    p = prepare(scenario, controller,
                grid_out=_thread_grid(2 * sim.samples * sim.substeps + 1))  # fmt: skip
    if isinstance(p.controller, KernelController | _OwnController):
        result = _run_kernel(p, compiled, auto=engine == "auto")
    else:
        if not (callable(getattr(p.controller, "step", None))
                and callable(getattr(p.controller, "reset", None))):  # fmt: skip
            raise SeacraneInputError(
                f"controller: must be a controller name, a KernelController or an object "
                f"with reset() and step(Measurement), got {type(p.controller).__name__}"
            )
        result = _run_python_controller(p, compiled)
    for text in plane_warnings(p, result):
        warnings.warn(text, SeacraneWarning, stacklevel=2)
    return result


def plane_warnings(p: Prepared, result: SimulationResult) -> list[str]:
    """The warnings of a run about the two sway planes (each one line, without a prefix).

    * A controller that drives the gantry (``fsmc-3d``, a ``[controller_3d]``, ...) on a
      crane with ``crane.gantry_mass = 0``: the model then takes the gantry bridge as
      massless, the gantry drive moving only the trolley and the payload.
    * A run out of the crane's plane (`leaves_plane`) whose own controller stays the planar
      SMC/FSMC because no gantry is declared (``crane.gantry_mass = 0``,
      ``[controller] kind = "auto"``): the out-of-plane sway δ is left alone; the warning
      gives the δ band and the horizontal payload radius the run measured.
    """
    sc = p.scenario
    name = _controller_name(p.controller)
    out: list[str] = []
    if sc.crane.gantry_mass == 0.0 and _drives_gantry(sc, p.controller):
        out.append(
            f"{sc.id}: {name} drives the gantry, but crane.gantry_mass = 0: the model takes "
            f"the gantry bridge as massless (the gantry drive moves only the trolley and the "
            f"payload); declare the bridge's mass with [crane] gantry_mass [kg]")
    if (p.out_of_plane and isinstance(p.controller, _OwnController)
            and sc.own_3d is None and sc.crane.gantry_mass == 0.0
            and sc.controller_kind == "auto"):  # fmt: skip
        m = compute_all(result)
        out.append(
            f"{sc.id}: the run leaves the crane's plane (the base pitches, surges or yaws) "
            f"but the scenario's own controller is the planar {name}, which leaves the "
            f"out-of-plane sway alone: delta_band_rad {m['delta_band_rad']:.3g} rad, "
            f"payload_band_radius_m {m['payload_band_radius_m']:.3g} m (sway_band_rad "
            f"{m['sway_band_rad']:.3g} rad) after band_start; no gantry is declared: give "
            f"[crane] gantry_mass [kg] (the gantry bridge, > 0) and the own controller "
            f"becomes the 3-D FSMC that holds both planes, or set [controller] kind = "
            f"\"planar\" to keep the planar one")
    return out


# --------------------------------------------------------------------------------------
# Many runs
# --------------------------------------------------------------------------------------


class _Chunk:
    """Stacked kernel arrays of up to ``cap`` runs (reused from chunk to chunk)."""

    def __init__(self, cap: int, widths: dict[str, int], grid: int, n: int,
                 traces: bool) -> None:  # fmt: skip
        self.cap = cap
        self.kind = np.zeros(cap, dtype=np.int64)
        self.cp = np.zeros((cap, widths["cp"]))
        self.cs = np.zeros((cap, widths["cs"]))
        self.x = np.zeros((cap, PLANT_STATE_SIZE))
        self.rp = np.zeros((cap, RUN_SIZE))
        self.pp = np.zeros((cap, PLANT_SIZE))
        self.sp = np.zeros((cap, SHIP_SOURCE_SIZE))
        self.grid = np.zeros((cap, GRID_ROWS, grid))
        self.sens = np.zeros((cap, widths["sens"]))
        self.draws = np.zeros((cap, 2 * n))  # roll, then pitch where the run has it
        self.ap = np.zeros((cap, widths["ap"]))
        self.ast = np.zeros((cap, widths["ast"]))
        self.mp = np.zeros((cap, widths["mp"]))
        self.acc = np.zeros((cap, METRIC_ACC))
        self.metrics = np.zeros((cap, N_METRICS))
        self.log = np.full((cap, LOG_ROWS, n if traces else 1), math.nan)
        self.res = np.zeros((cap, 2))
        self.scratch = np.zeros((cap, SCRATCH))
        self.prepared: list[tuple[int, Prepared]] = []

    def fill(self, slot: int, p: Prepared) -> None:
        self.kind[slot] = p.kind
        for name in ("cp", "cs", "sens", "ap", "ast", "mp", "rp", "pp", "sp", "x"):
            row = getattr(self, name)[slot]
            v = getattr(p, name)
            row[: v.size] = v
            row[v.size :] = 0.0
        self.draws[slot, : p.draws.size] = p.draws
        grid_kind = p.sp[ShipSource.KIND] == ShipKind.GRID
        if grid_kind and not np.shares_memory(p.grid, self.grid[slot]):
            self.grid[slot, :, : p.grid.shape[1]] = p.grid
        _plain("initial_metrics")(self.acc[slot])
        if p.traces:
            self.log[slot] = math.nan


@dataclass(frozen=True)
class RunSummary:
    """How one run of a batch ended and what it measured (no traces).

    Attributes
    ----------
    status : str
        ``"ok"``, ``"diverged"`` or ``"failed"`` (a Python controller failed).
    message : str
        Why the run stopped early (empty when it did not).
    metrics : dict
        `seacrane.loop.metrics.METRICS` of the samples it has.
    """

    status: str
    message: str
    metrics: dict[str, float]

    @property
    def ok(self) -> bool:
        """True when the run reached its end."""
        return self.status == "ok"


class _BatchState:
    """The buffers and bookkeeping of one `run_batch` call."""

    def __init__(self, items: list[Scenario], controller: Any, traces: bool, engine: str,
                 compiled: bool, threads: int, cap: int, grid_max: int, n_max: int,
                 out: list[Any]) -> None:  # fmt: skip
        self.items, self.controller, self.traces = items, controller, traces
        self.engine, self.compiled, self.threads = engine, compiled, threads
        self.cap, self.grid_max, self.n_max, self.out = cap, grid_max, n_max, out
        self.buffers: list[_Chunk | None] = [None, None]

    def fill(self, which: int, group: range) -> tuple[_Chunk, list[tuple[int, Prepared]],
                                                       list[int]]:  # fmt: skip
        """Prepare the runs of ``group`` into buffer ``which``; user controllers run here."""
        buf = self.buffers[which]
        per_run = isinstance(self.controller, list)
        prepared = [(i, prepare(self.items[i], self.controller[i] if per_run
                                else self.controller, traces=self.traces,
                                grid_out=None if buf is None else buf.grid[slot]))
                    for slot, i in enumerate(group)]  # fmt: skip
        widths = {name: max(getattr(p, name).size for _, p in prepared)
                  for name in ("cp", "cs", "sens", "ap", "ast", "mp")}  # fmt: skip
        if buf is None or any(getattr(buf, k).shape[1] < w for k, w in widths.items()):
            buf = _Chunk(self.cap, widths, self.grid_max, self.n_max, self.traces)
            self.buffers[which] = buf
        rows = []
        for slot, (i, p) in enumerate(prepared):
            if _compiled_builtin(p.controller):
                buf.fill(slot, p)
                rows.append(slot)
            else:  # user controllers: one run at a time, same kernels
                res = simulate(self.items[i], p.controller, engine=self.engine)
                self.out[i] = res if self.traces else RunSummary(res.status, res.message,
                                                                 compute_all(res))  # fmt: skip
        return buf, prepared, rows

    def launch(self, job: tuple[_Chunk, list[tuple[int, Prepared]], list[int]]) -> None:
        """Run the kernels of a filled buffer (one per control law); releases the GIL."""
        buf, _, rows = job
        set_threads(self.threads)  # numba's thread count is per launching thread
        groups = sorted({(int(buf.kind[r]), int(buf.rp[r, RunParam.MODE])) for r in rows})
        for kind, mode in groups:  # one kernel per law and plant model
            runner = (_kind_compiled(kind, mode, "batch") if self.compiled
                      else _kind_plain(kind, mode, "batch"))  # fmt: skip
            these = np.array([r for r in rows if buf.kind[r] == kind
                              and int(buf.rp[r, RunParam.MODE]) == mode],
                             dtype=np.int64)  # fmt: skip
            with np.errstate(all="ignore"):
                runner(these, buf.kind, buf.cp, buf.cs, buf.x, buf.rp, buf.pp, buf.sp,
                       buf.grid, buf.sens, buf.draws, buf.ap, buf.ast, buf.mp, buf.acc,
                       buf.metrics, buf.log, buf.res, buf.scratch)  # fmt: skip

    def collect(self, job: tuple[_Chunk, list[tuple[int, Prepared]], list[int]]) -> None:
        """Move a finished buffer's metrics (or results) into the output."""
        buf, prepared, rows = job
        for slot in rows:
            i, p = prepared[slot]
            status, last = int(buf.res[slot, 0]), int(buf.res[slot, 1])
            text, message = _message(status, last, float(p.rp[RunParam.SAMPLE_PERIOD]),
                                     buf.x[slot], _controller_name(p.controller))
            if self.traces:
                self.out[i] = _result(p, buf.log[slot], last + 1, text, message)
            else:
                self.out[i] = RunSummary(text, message, dict(zip(
                    METRICS, (float(v) for v in buf.metrics[slot]), strict=True)))


def simulate_batch(
    scenarios: Iterable[Scenario],
    controller: str | None = None,
    *,
    traces: bool = False,
    workers: int | None = None,
    chunk_size: int | None = None,
    memory_budget: int = 32 * 2**20,
    engine: str = "compiled",
) -> list[dict[str, float]] | list[SimulationResult]:
    """Run many scenarios in parallel; return their metrics (or full results with
    ``traces=True``). Arguments as in `run_batch`, which also gives each run's status."""
    out = run_batch(scenarios, controller, traces=traces, workers=workers,
                    chunk_size=chunk_size, memory_budget=memory_budget, engine=engine)
    return out if traces else [s.metrics for s in out]  # type: ignore[union-attr]


def run_batch(
    scenarios: Iterable[Scenario],
    controller: Any = None,
    *,
    traces: bool = False,
    workers: int | None = None,
    chunk_size: int | None = None,
    memory_budget: int = 32 * 2**20,
    engine: str = "compiled",
) -> list[RunSummary] | list[SimulationResult]:
    """Run many scenarios in parallel; return their metrics (or full results).

    Runs are prepared in chunks (ship kinematics and sensor draws in numpy) and each chunk
    is integrated by one parallel kernel (numba ``prange`` over the runs, GIL released).
    Without traces only the metrics of each run are kept (the loop accumulates them).

    Parameters
    ----------
    scenarios : iterable of Scenario
        The runs; they may differ in every parameter, seed, ship motion and duration.
    controller : str, controller or sequence, optional
        A `seacrane.control.dispatch.CONTROLLERS` name (or a built controller) to run
        instead of each scenario's own controller (paired comparisons), or a sequence of
        them, one per scenario (a tuner's candidates, each built once: `seacrane.campaign
        .tune`). Every built-in runs compiled.
    traces : bool
        False (default): ``{metric: value}`` per run. True: the `SimulationResult` of every
        run.
    workers : int, optional
        Threads for the kernel (default: all cores numba may use).
    chunk_size : int, optional
        Runs per kernel call (default: as many as fit in ``memory_budget``, 8 to 512).
    memory_budget : int
        Bytes one chunk's buffers aim at [B].
    engine : str
        ``"compiled"`` or ``"interpreted"``.

    Returns
    -------
    list of RunSummary or list of SimulationResult
        In the order of ``scenarios``: status, message and metrics (keys of
        `seacrane.loop.metrics.METRICS`, NaN where a metric does not apply), or the full
        results with ``traces=True``.
    """
    compiled = _check_engine(engine)
    items = list(scenarios)
    if isinstance(controller, list | tuple):
        controller = list(controller)
        if len(controller) != len(items):
            raise ValueError(f"run_batch: {len(controller)} controllers for {len(items)} "
                             f"scenarios (give one per scenario)")
    out: list[Any] = [None] * len(items)
    if not items:
        return out
    threads = set_threads(thread_count() if workers is None else int(workers))
    # size the chunk from the largest run
    n_max = max(sc.simulation.samples for sc in items) + 1
    grid_max = 1
    for sc in items:
        if type(sc.ship) is not StillShip:
            sim = sc.simulation
            grid_max = max(grid_max, 2 * sim.samples * sim.substeps + 1)
    per_run = 8 * (GRID_ROWS * grid_max + n_max * (2 + (LOG_ROWS if traces else 0)))
    cap = chunk_size or min(512, max(8, memory_budget // per_run))
    cap = max(1, min(cap, len(items)))
    state = _BatchState(items, controller, traces, engine, compiled, threads, cap, grid_max,
                        n_max, out)  # fmt: skip
    starts = list(range(0, len(items), cap))
    from concurrent.futures import ThreadPoolExecutor

    # double-buffered: numpy prepares chunk k+1 while the kernel (GIL released) runs chunk k
    with ThreadPoolExecutor(max_workers=1) as pool:
        running = None
        for turn, start in enumerate(starts):
            job = state.fill(turn % 2, range(start, min(start + cap, len(items))))
            if running is not None:
                running[0].result()
                state.collect(running[1])
            running = (pool.submit(state.launch, job), job)
        if running is not None:
            running[0].result()
            state.collect(running[1])
    return out


def warm_up() -> float:
    """Compile (or load from the on-disk cache) the built-in kernels by running a short
    still-ship case through each of them; return the seconds it took."""
    import time

    start = time.perf_counter()
    if NUMBA_AVAILABLE:
        sc = _warm_up_scenario()
        simulate(sc, engine="compiled")
        simulate_batch([sc], workers=1)
        simulate_batch([sc], traces=True, workers=1)
    return time.perf_counter() - start


def _warm_up_scenario() -> Scenario:
    from seacrane.control.estimation import RollKalmanParameters
    from seacrane.control.measurement import NominalModel
    from seacrane.control.smc import SlidingModeParameters
    from seacrane.loop.config import SimulationSettings
    from seacrane.plant.model import CraneParameters
    from seacrane.plant.sensors import SensorParameters

    crane = CraneParameters(trolley_mass=4.5, payload_mass=1.0, crane_height=1.0)
    return Scenario(id="warm-up", crane=crane, rope_length=0.7, ship=StillShip(),
                    controller=SlidingModeParameters(), nominal=NominalModel(crane, 0.7),
                    estimator=RollKalmanParameters(), sensors=SensorParameters(),
                    target_payload_y=0.5,
                    simulation=SimulationSettings(duration=0.05, integrator_step=0.01))
