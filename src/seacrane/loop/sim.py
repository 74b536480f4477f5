"""Closed-loop simulation: sampled controller, zero-order hold, fixed-step RK4 plant.

Timeline of one control period k (T_s = ``control_period``):

1. at t_k = k·T_s the sensors sample the plant: trolley encoder y, rope encoder
   θ* = θ − φ, roll φ + noise (the sensor's own random stream);
2. the controller turns the measurement into a force; the actuator clips it to
   ``force_limit``;
3. the force is held (ZOH) while the plant is integrated over [t_k, t_{k+1}] by
   ``substeps`` classic RK4 steps of ``integrator_step``.

Ship motion is sampled on the RK4 grid (step ends and midpoints) from a `ShipMotion` whose
realisation is fixed at construction, so a change of integrator step never changes the sea.
Series are logged at the control instants. If the sway leaves (−π/2, π/2) or the state
becomes non-finite, the run stops, the result gets ``status = "diverged"`` and a message, and
everything up to that sample is kept.

This is the readable reference path; faster paths must be pinned to it by tests.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol

import numpy as np

from seacrane import __version__
from seacrane.control.measurement import Measurement
from seacrane.control.smc import ControlOutput, SlidingModeController
from seacrane.errors import SeacraneInputError
from seacrane.loop.result import SimulationResult
from seacrane.plant.model import accelerations_scalar, payload_position
from seacrane.plant.rig import ImuRollSensor, quantise
from seacrane.plant.sensors import RollSensor
from seacrane.seeding import random_streams
from seacrane.study.scenarios import Scenario

__all__ = ["Controller", "ENGINES", "simulate", "simulator", "build_controller"]

_HALF_PI = 0.5 * math.pi


def _axpy(x: tuple, k: tuple, c: float) -> tuple:
    """x + c·k for state tuples."""
    return tuple(a + c * b for a, b in zip(x, k, strict=True))


class Controller(Protocol):
    """What the simulator needs of a controller (SMC, FSMC and the baselines)."""

    def reset(self) -> None:
        """Forget all past samples."""
        ...

    def step(self, m: Measurement) -> ControlOutput:
        """Turn one measurement into the force to hold until the next sample."""
        ...


def build_controller(scenario: Scenario) -> SlidingModeController:
    """The scenario's controller, freshly reset."""
    return SlidingModeController(
        scenario.controller, scenario.nominal, scenario.target_payload_y, scenario.estimator
    )


def simulate(scenario: Scenario, controller: Controller | None = None) -> SimulationResult:
    """Run one scenario through the closed loop (reference path).

    Parameters
    ----------
    scenario : Scenario
        The validated scenario.
    controller : Controller, optional
        A controller to use instead of the scenario's own (e.g. a baseline); it is reset
        before the run.

    Returns
    -------
    SimulationResult
        Series at the control instants; ``status`` is ``"diverged"`` when the run stopped
        early, with the samples up to that point.
    """
    sim = scenario.simulation
    crane = scenario.crane
    m_t, m_p, g = crane.trolley_mass, crane.payload_mass, crane.gravity
    h, x_g = crane.crane_height, crane.gantry_position
    ts, n_sub, n = sim.control_period, sim.substeps, sim.samples
    dt = ts / n_sub
    rope = scenario.rope_length

    # ship motion on the half-step grid: index 2*(k*n_sub + j) is a step start, +1 a midpoint
    t_half = np.arange(2 * n * n_sub + 1) * (0.5 * dt)
    kin = scenario.ship.kinematics(t_half)
    zdd = np.broadcast_to(kin.heave_ddot, t_half.shape).tolist()
    phi = np.broadcast_to(kin.roll, t_half.shape).tolist()
    phid = np.broadcast_to(kin.roll_dot, t_half.shape).tolist()
    phidd = np.broadcast_to(kin.roll_ddot, t_half.shape).tolist()
    psi = np.broadcast_to(kin.pitch, t_half.shape).tolist()
    psid = np.broadcast_to(kin.pitch_dot, t_half.shape).tolist()
    psidd = np.broadcast_to(kin.pitch_ddot, t_half.shape).tolist()

    rig = scenario.rig
    drive = rig.drive if rig is not None else None

    def deriv(i: int, s: tuple, u: float) -> tuple:
        # u is the held force [N] (ideal actuator) or the held voltage [V] (rig drive)
        f = u if drive is None else drive.trolley_force(u, s[3])
        ydd, thdd, dedd = accelerations_scalar(
            s[0], s[1], s[2], s[3], s[4], s[5],
            zdd[i], phi[i], phid[i], phidd[i], psi[i], psid[i], psidd[i],
            rope, 0.0, 0.0, f, m_t, m_p, g, h, x_g,
        )  # fmt: skip
        return (s[3], s[4], s[5], ydd, thdd, dedd)

    streams = random_streams(scenario.seed)
    if rig is None:
        sensor: RollSensor | ImuRollSensor = RollSensor(scenario.sensors, streams["roll_sensor"])
        res_y = res_rel = 0.0
        pending: list[float] = []
    else:
        sensor = ImuRollSensor(rig.imu, 1.0 / ts, streams["roll_sensor"])
        res_y = rig.encoders.trolley_resolution
        res_rel = rig.encoders.rope_angle_resolution
        pending = [0.0] * rig.delay_samples
    if controller is None:
        controller = build_controller(scenario)
    else:
        controller.reset()
    limit = sim.force_limit
    y_meas_prev = math.nan

    names = (
        "trolley_y", "sway_theta", "sway_delta", "trolley_y_dot", "sway_theta_dot",
        "sway_delta_dot", "ship_roll_measured", "ship_roll_hat", "trolley_y_ref",
        "force_command", "force", "sliding", "sliding_dot", "gain", "voltage",
    )  # fmt: skip
    log = {name: np.full(n + 1, np.nan) for name in names}
    state = (sim.initial_trolley_y, sim.initial_sway_theta, sim.initial_sway_delta, 0.0, 0.0, 0.0)
    status, message, last = "ok", "", n
    for k in range(n + 1):
        i0 = 2 * k * n_sub
        for j in range(6):
            log[names[j]][k] = state[j]
        roll_now = phi[i0]
        measured = sensor.measure(roll_now)
        y_meas = quantise(state[0], res_y)
        out = controller.step(
            Measurement(
                time=k * ts,
                trolley_y=y_meas,
                rope_angle_rel=quantise(state[1] - roll_now, res_rel),
                roll=measured,
            )
        )
        force = out.force
        if limit is not None:
            force = min(max(force, -limit), limit)
        if pending:  # computation delay: apply the command of delay_samples ago
            pending.append(force)
            force = pending.pop(0)
        if drive is None:
            held = force
        else:
            v_hat = 0.0 if math.isnan(y_meas_prev) else (y_meas - y_meas_prev) / ts
            held = drive.voltage_for(force, v_hat)
            force = drive.trolley_force(held, state[3])
            log["voltage"][k] = held
        y_meas_prev = y_meas
        log["ship_roll_measured"][k] = measured
        log["ship_roll_hat"][k] = out.roll_hat
        log["trolley_y_ref"][k] = out.trolley_y_ref
        log["force_command"][k] = out.force
        log["force"][k] = force
        log["sliding"][k] = out.sliding
        log["sliding_dot"][k] = out.sliding_dot
        log["gain"][k] = out.gain
        if k == n:
            break
        if not math.isfinite(held):
            status, last = "diverged", k
            message = f"controller produced a non-finite force at t={k * ts:.4g} s"
            break
        for j in range(n_sub):
            i = i0 + 2 * j
            k1 = deriv(i, state, held)
            k2 = deriv(i + 1, _axpy(state, k1, 0.5 * dt), held)
            k3 = deriv(i + 1, _axpy(state, k2, 0.5 * dt), held)
            k4 = deriv(i + 2, _axpy(state, k3, dt), held)
            state = tuple(
                a + dt / 6.0 * (b + 2.0 * c + 2.0 * d + e)
                for a, b, c, d, e in zip(state, k1, k2, k3, k4, strict=True)
            )
        if not all(math.isfinite(v) for v in state):
            status, last = "diverged", k
            message = f"state became non-finite between t={k * ts:.4g} s and {(k + 1) * ts:.4g} s"
            break
        if abs(state[1]) >= _HALF_PI or abs(state[2]) >= _HALF_PI:
            status, last = "diverged", k
            message = (
                f"sway left (-pi/2, pi/2) rad by t={(k + 1) * ts:.4g} s "
                f"(theta={state[1]:.3g}, delta={state[2]:.3g} rad)"
            )
            break

    keep = slice(0, last + 1)
    signals: dict[str, np.ndarray] = {"time": np.arange(last + 1) * ts}
    signals.update({name: log[name][keep] for name in names if name != "voltage" or drive})
    idx = 2 * n_sub * np.arange(last + 1)
    signals["ship_roll"] = np.broadcast_to(kin.roll, t_half.shape)[idx].copy()
    signals["ship_pitch"] = np.broadcast_to(kin.pitch, t_half.shape)[idx].copy()
    signals["ship_heave"] = np.broadcast_to(kin.heave, t_half.shape)[idx].copy()
    signals["rope_length"] = np.full(last + 1, rope)
    px, py, pz = payload_position(
        signals["trolley_y"], signals["sway_theta"], signals["sway_delta"],
        signals["ship_roll"], signals["ship_pitch"], signals["ship_heave"],
        signals["rope_length"], crane,
    )  # fmt: skip
    signals["payload_x"] = np.asarray(px, dtype=float) * np.ones(last + 1)
    signals["payload_y"] = np.asarray(py, dtype=float) * np.ones(last + 1)
    signals["payload_z"] = np.asarray(pz, dtype=float) * np.ones(last + 1)
    return SimulationResult(
        scenario_id=scenario.id,
        signals=signals,
        target_payload_y=scenario.target_payload_y,
        status=status,
        message=message,
        meta={
            "seed": scenario.seed,
            "control_period_s": ts,
            "integrator_step_s": dt,
            "duration_s": sim.duration,
            "band_start_s": scenario.band_start,
            "seacrane_version": __version__,
        },
    )


ENGINES = ("fast", "reference")
"""Simulator choices: the compiled `seacrane.loop.engine` (default) or this reference path."""


def simulator(engine: str = "fast") -> Callable[..., SimulationResult]:
    """The simulate function of ``engine``: ``"fast"`` → `seacrane.loop.engine.simulate_fast`
    (pinned to this module by tests; it falls back here for what it cannot compile),
    ``"reference"`` → `simulate`. Both take ``(scenario, controller=None)``."""
    if engine == "reference":
        return simulate
    if engine == "fast":
        from seacrane.loop.engine import simulate_fast

        return simulate_fast
    raise SeacraneInputError(f"engine: must be one of {', '.join(ENGINES)}, got {engine!r}")
