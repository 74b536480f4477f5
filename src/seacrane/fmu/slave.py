"""The FMI 2.0 co-simulation slaves of `seacrane fmu export` (built with pythonfmu).

Every slave advances the step API (`seacrane.loop.step.StepRunner`): the compiled loop of
`seacrane run`, nothing re-implemented. Three parts:

* `LoopSlave` — the closed loop (plant, ship motion, sensors, actuator and the scenario's
  controller); outputs named as the run CSV's columns.
* `PlantSlave` — the crane on its ship: inputs the drive commands (``force``, ``force_x``)
  [N], outputs the sensor readings (``meas.*``) and the true signals.
* `ControllerSlave` — the scenario's controller: inputs the sensor readings (``meas.*``),
  outputs the commands.

Step-size contract: a communication step must be a whole number of control periods T_s
(within 1e-9 T_s), the controller's exactly one; a step past the scenario's duration or off
the slave's clock is refused — the step is not taken, ``fmi2DoStep`` returns fmi2Discard
(pythonfmu's status for a refused step) and the slave logs why at the error level — never
a crash; the slave stays where it was and takes a valid step after. A run that diverges
is reported the same way, and so is a controller input that is no sensor reading (±inf, or
beyond `MAX_READING` = 1e6 in SI units; NaN is a reading not taken), named in the log.

Timing: `ControllerSlave.do_step(t, h)` reads the measurement of t and outputs the command
for [t, t + h]; `PlantSlave.do_step(t, h)` holds its input command over [t, t + h] and
outputs the measurement of t + h. A master that steps the controller before the plant and
hands its output over at once (Gauss–Seidel) reproduces the closed loop exactly. A master
that steps both at once and exchanges afterwards (Jacobi: libcosim's fixed-step algorithm)
delays every command by one step; the plant's parameter ``master_delay_samples`` (default 1)
takes that many samples off its own computation delay line, so that on a rig scenario
(one sample of delay, `seacrane.plant.rig`) the Jacobi-coupled pair is the closed loop
again. On a scenario without a delay line the Jacobi pair runs with one period of delay.

The slave's configuration is ``seacrane_fmu.json`` in the FMU's resources (written by
`seacrane.fmu.export_fmu`): the part and the scenario's TOML document (data only; no code
is read from it).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
from pythonfmu import (
    DefaultExperiment,
    Fmi2Causality,
    Fmi2Initial,
    Fmi2Slave,
    Fmi2Variability,
    Integer,
    Real,
)
from pythonfmu.enums import Fmi2Status

from seacrane import __version__
from seacrane.control.dispatch import make_controller
from seacrane.control.measurement import MEAS_SIZE, Meas, Measurement
from seacrane.control.protocol import OUT_SIZE, Out
from seacrane.errors import SeacraneInputError
from seacrane.loop.kernel import Status
from seacrane.loop.simulate import _as_output, scenario_controller
from seacrane.loop.step import StepRunner
from seacrane.plant.dynamics import PlantState, ShipRow
from seacrane.study.scenarios import parse_scenario

__all__ = ["CONFIG_NAME", "LOOP_OUTPUTS", "ControllerSlave", "LoopSlave", "PlantSlave"]

_MODULE_REFERENCES: list[Any] = []

CONFIG_NAME = "seacrane_fmu.json"
"""The slave's configuration file in the FMU's resources."""

LOOP_OUTPUTS: dict[str, str] = {
    "trolley_y": "trolley position y [m]",
    "sway_theta": "absolute payload sway θ [rad]",
    "sway_delta": "absolute lateral payload sway δ [rad]",
    "trolley_y_dot": "trolley velocity ẏ [m/s]",
    "sway_theta_dot": "sway rate θ̇ [rad/s]",
    "sway_delta_dot": "lateral sway rate δ̇ [rad/s]",
    "gantry_x": "gantry position x [m]",
    "rope_length": "rope length l [m]",
    "rope_stretch": "stretch e of an elastic rope ([rope]) [m] (0: rigid rope)",
    "ship_roll": "true MH roll φ [rad]",
    "ship_pitch": "true MH pitch ψ [rad]",
    "ship_heave": "true MH heave z [m]",
    "payload_x": "payload position X, reference frame [m]",
    "payload_y": "payload position Y, reference frame [m]",
    "payload_z": "payload position Z, reference frame [m]",
}
"""The true signals every part with a plant outputs (the run CSV's columns) → meaning."""

_STATE = {"trolley_y": PlantState.TROLLEY_Y, "sway_theta": PlantState.SWAY_THETA,
          "sway_delta": PlantState.SWAY_DELTA, "trolley_y_dot": PlantState.TROLLEY_Y_DOT,
          "sway_theta_dot": PlantState.SWAY_THETA_DOT,
          "sway_delta_dot": PlantState.SWAY_DELTA_DOT, "gantry_x": PlantState.GANTRY_X,
          "rope_length": PlantState.ROPE_LENGTH,
          "rope_stretch": PlantState.ROPE_STRETCH}  # fmt: skip
_SHIP = {"ship_roll": ShipRow.ROLL, "ship_pitch": ShipRow.PITCH, "ship_heave": ShipRow.HEAVE}
MEAS_NAMES = tuple(f"meas.{m.name.lower()}" for m in Meas if m != Meas.TIME)
"""The sensor readings the plant outputs and the controller takes (`Meas`, time aside)."""
MAX_READING = 1e6
"""Largest magnitude of a sensor reading the controller slave takes (SI units: m, rad,
m/s, rad/s); beyond it, or ±inf, the step is refused (NaN stays: a reading not taken)."""
COMMANDS = {"force": Out.FORCE, "force_x": Out.FORCE_X}
"""The commands the controller outputs and the plant takes → their `Out` slot."""


def _out(name: str, text: str, getter: Any) -> Real:
    return Real(name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                initial=Fmi2Initial.exact, description=text, getter=getter, start=0.0)


def _input(name: str, text: str, values: dict[str, float]) -> Real:
    return Real(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                description=text, start=0.0, getter=lambda: values[name],
                setter=lambda v: values.__setitem__(name, float(v)))


class _Part(Fmi2Slave):
    """What the three parts share: the configuration, the scenario, the clock."""

    description = "seacrane crane on a ship"

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        # pythonfmu 0.7's binary releases one reference too many to the slave's module and
        # its namespace when an instance is freed, so a second instance of the same FMU in
        # one process found them freed (pythonfmu issue #228): every instance keeps one more
        # of each
        module = sys.modules.get(type(self).__module__)
        _MODULE_REFERENCES.append((module, vars(module) if module is not None else None))
        self.author = "seacrane"
        self.version = __version__
        self.license = "MIT"
        config = json.loads((Path(self.resources) / CONFIG_NAME).read_text(encoding="utf-8"))
        self._data: dict[str, Any] = config["scenario"]
        self._folder = Path(config["folder"]) if config.get("folder") else None
        self.seed = int(self._data.get("seed", 0))
        self.register_variable(Integer(
            "seed", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
            description="root of the scenario's random streams (sea, noise)", start=self.seed,
            getter=lambda: self.seed, setter=lambda v: setattr(self, "seed", int(v))))
        self._parameters = dict(_numeric_leaves(self._data))
        for name, value in self._parameters.items():
            self.register_variable(Real(
                name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                start=value, description=f"scenario field {name} (SI units; docs/inputs.md)",
                getter=lambda n=name: self._parameters[n],
                setter=lambda v, n=name: self._parameters.__setitem__(n, float(v))))
        self.scenario = parse_scenario(self._data, folder=self._folder)
        sim = self.scenario.simulation
        # the model description's DefaultExperiment (pythonfmu reads the class's first):
        # a master's default run is the scenario's, at its control period
        type(self).default_experiment = DefaultExperiment(
            start_time=0.0, stop_time=sim.duration, step_size=sim.control_period)
        self._values = dict.fromkeys(LOOP_OUTPUTS, 0.0)
        self._runner: StepRunner | None = None
        self._k = 0

    def _build(self, data: dict[str, Any]) -> None:
        """The scenario with the parameters' values (validated as a scenario file is)."""
        data = json.loads(json.dumps(data))
        for name, value in self._parameters.items():
            *tables, key = name.split(".")
            table = data
            for t in tables:
                table = table[t]
            table[key] = value
        data["seed"] = self.seed
        self.scenario = parse_scenario(data, folder=self._folder)

    def _initialise(self) -> bool:
        """`_start`; a parameter value a scenario file could not hold is logged (error
        level, naming the field and its range) and ends the initialisation (pythonfmu
        reports an exception as fmi2Fatal: returning False there is not seen)."""
        try:
            self._start()
        except SeacraneInputError as exc:
            self.log(f"parameter: {exc}", Fmi2Status.error)
            raise
        return True

    def exit_initialization_mode(self) -> bool:
        return self._initialise()

    def _periods(self, current_time: float, step_size: float) -> int | None:
        """Control periods in this step, or None (logged) when the step breaks the
        contract."""
        ts = self.scenario.simulation.control_period
        if not (math.isfinite(step_size) and math.isfinite(current_time)):
            self.log(f"step from {current_time!r} s of {step_size!r} s: must be finite",
                     Fmi2Status.error)
            return None
        n = round(step_size / ts)
        k = self._clock()
        if n < 1 or abs(n * ts - step_size) > 1e-9 * ts:
            self.log(f"step size {step_size!r} s: must be a whole number of control periods "
                     f"({ts:g} s)", Fmi2Status.error)  # fmt: skip
            return None
        if abs(current_time - k * ts) > 1e-9 * max(ts, abs(current_time)):
            self.log(f"current time {current_time!r} s: the slave is at {k * ts:g} s",
                     Fmi2Status.error)
            return None
        if k + n > round(self.scenario.simulation.duration / ts):
            self.log(f"step to {current_time + step_size:g} s: past the scenario's duration "
                     f"({self.scenario.simulation.duration:g} s)", Fmi2Status.error)
            return None
        return n

    def _clock(self) -> int:
        """The slave's sample index: its time is k·T_s (it goes on after a run ended at a
        landing, with the outputs held)."""
        return self._k

    def _advance(self, out: np.ndarray) -> int | None:
        """One control period with the controller outputs ``out`` (1, `OUT_SIZE`): the
        run's status, or None (logged) when it diverged."""
        meas, _, status = self._runner.step(out[:, Out.FORCE], outputs=out)
        self._meas = meas[0]
        return int(status[0]) if self._running(int(status[0])) else None

    def _stepped(self, n: int) -> bool:
        """Close a step of ``n`` periods: publish the outputs, move the clock."""
        self._publish()
        self._k += n
        return True

    def _running(self, status: int) -> bool:
        """False (logged) when the run diverged: the FMU reports fmi2Error from then on."""
        if status in (int(Status.RUNNING), int(Status.OK), int(Status.LANDED)):
            return True
        t = self._clock() * self.scenario.simulation.control_period
        self.log(f"the run diverged at {t:g} s ({Status(status).name})", Fmi2Status.error)
        return False

    def _publish(self) -> None:
        """The true signals of the current sample."""
        runner = self._runner
        x, ship = runner.x[0], runner._ship_now[0]
        for name, slot in _STATE.items():
            self._values[name] = float(x[slot])
        for name, row in _SHIP.items():
            self._values[name] = float(ship[row])
        px, py, pz = runner.payload_position()[0]
        self._values.update(payload_x=float(px), payload_y=float(py), payload_z=float(pz))


def _numeric_leaves(table: dict[str, Any], prefix: str = ""):
    """(dotted name, value) of every real-valued field of a scenario document: the FMU's
    parameters (integers, such as a seed or a delay in samples, and strings are left)."""
    for key, value in table.items():
        if isinstance(value, dict):
            yield from _numeric_leaves(value, f"{prefix}{key}.")
        elif isinstance(value, float):
            yield f"{prefix}{key}", value


def _register_outputs(slave: _Part, names: dict[str, str]) -> None:
    for name, text in names.items():
        slave.register_variable(_out(name, text, getter=lambda n=name: slave._values[n]))


class LoopSlave(_Part):
    """The closed loop of a scenario as one FMU (module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        _register_outputs(self, {**LOOP_OUTPUTS, "force_command":
                                 "trolley force commanded for the coming period [N]"})
        self._values["force_command"] = 0.0

    def _start(self) -> None:
        self._build(self._data)
        sc = self.scenario
        self._controller = (make_controller(sc.user_controller, sc) if sc.user_controller
                            else scenario_controller(sc))  # fmt: skip
        self._controller.reset()
        self._runner = StepRunner([sc])
        self._meas = self._runner.reset()[0]
        self._command = np.empty(OUT_SIZE)
        self._control()
        self._publish()

    def _control(self) -> None:
        self._command[:] = math.nan
        problem = _as_output(self._controller.step(Measurement.from_vector(self._meas)),
                             self._command)  # fmt: skip
        if problem is not None:
            raise SeacraneInputError(f"controller: {problem}")
        self._values["force_command"] = float(self._command[Out.FORCE])

    def do_step(self, current_time: float, step_size: float) -> bool:
        n = self._periods(current_time, step_size)
        if n is None:
            return False
        for _ in range(n):
            status = self._advance(self._command[None])
            if status is None:
                return False
            if status != int(Status.RUNNING):
                break  # the run is over (its duration, or the payload landed): outputs hold
            self._control()
        return self._stepped(n)


class PlantSlave(_Part):
    """The crane on its ship, without its controller (module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self.master_delay_samples = 1
        self.register_variable(Integer(
            "master_delay_samples", causality=Fmi2Causality.parameter,
            variability=Fmi2Variability.fixed, start=1,
            description="samples of command delay the master's exchange adds (1: Jacobi, "
                        "e.g. libcosim; 0: Gauss-Seidel); taken off the rig's delay line",
            getter=lambda: self.master_delay_samples,
            setter=lambda v: setattr(self, "master_delay_samples", int(v))))
        self._inputs = dict.fromkeys(COMMANDS, 0.0)
        for name, slot in COMMANDS.items():
            self.register_variable(_input(name, f"{slot.__doc__ or name} [N]", self._inputs))
        _register_outputs(self, LOOP_OUTPUTS)
        for name in MEAS_NAMES:
            self._values[name] = 0.0
            self.register_variable(_out(name, f"sensor reading {name[5:]} (SI units)",
                                        getter=lambda n=name: self._values[n]))

    def _start(self) -> None:
        if not 0 <= self.master_delay_samples <= 10:
            raise SeacraneInputError(f"master_delay_samples: must be an integer in [0, 10], "
                                     f"got {self.master_delay_samples}")
        data = json.loads(json.dumps(self._data))
        rig = data.get("rig")
        if isinstance(rig, dict):
            delay = int(rig.get("delay_samples", 1))
            rig["delay_samples"] = max(delay - self.master_delay_samples, 0)
        self._build(data)
        self._runner = StepRunner([self.scenario])
        self._meas = self._runner.reset()[0]
        self._publish()

    def _publish(self) -> None:
        super()._publish()
        for i, name in enumerate(MEAS_NAMES, start=1):
            self._values[name] = float(self._meas[i])

    def do_step(self, current_time: float, step_size: float) -> bool:
        n = self._periods(current_time, step_size)
        if n is None:
            return False
        out = np.full((1, OUT_SIZE), math.nan)
        for name, slot in COMMANDS.items():
            out[0, slot] = self._inputs[name]
        for _ in range(n):
            if self._advance(out) is None:
                return False
        return self._stepped(n)


class ControllerSlave(_Part):
    """The scenario's controller (module docstring): one control period per step."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._inputs = dict.fromkeys(MEAS_NAMES, 0.0)
        for name in MEAS_NAMES:
            self.register_variable(_input(name, f"sensor reading {name[5:]} (SI units)",
                                          self._inputs))
        self._values = dict.fromkeys(COMMANDS, 0.0)
        _register_outputs(self, {"force": "trolley force command [N]",
                                 "force_x": "gantry force command [N] (3-D controllers)"})

    def _start(self) -> None:
        self._build(self._data)
        sc = self.scenario
        self._controller = (make_controller(sc.user_controller, sc) if sc.user_controller
                            else scenario_controller(sc))  # fmt: skip
        self._controller.reset()
        self._k = 0

    def do_step(self, current_time: float, step_size: float) -> bool:
        n = self._periods(current_time, step_size)
        if n is None:
            return False
        if n != 1:
            self.log("the controller's step must be one control period "
                     f"({self.scenario.simulation.control_period:g} s)", Fmi2Status.error)
            return False
        meas = np.empty(MEAS_SIZE)
        meas[Meas.TIME] = self._k * self.scenario.simulation.control_period
        for i, name in enumerate(MEAS_NAMES, start=1):
            value = self._inputs[name]
            if not (value != value or abs(value) <= MAX_READING):
                self.log(f"input {name}: {value!r} is not a sensor reading (finite, at most "
                         f"{MAX_READING:g} in SI units, or NaN for none); step refused",
                         Fmi2Status.error)  # fmt: skip
                return False
            meas[i] = value
        out = np.full(OUT_SIZE, math.nan)
        problem = _as_output(self._controller.step(Measurement.from_vector(meas)), out)
        if problem is not None:
            self.log(f"controller: {problem}", Fmi2Status.error)
            return False
        for name, slot in COMMANDS.items():
            self._values[name] = float(out[slot]) if out[slot] == out[slot] else 0.0
        self._k += 1
        return True
