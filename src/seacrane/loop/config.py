"""What defines one closed-loop run: the validated `Scenario` and its `SimulationSettings`.

These are the loop's inputs; the study layer builds them from scenario files
(`seacrane.study.scenarios`), but they depend only on the plant and control layers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from seacrane.control.baselines import LqrParameters, PdParameters, ZvdShaperParameters
from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.measurement import NominalModel
from seacrane.control.planner import ReferenceSettings
from seacrane.control.smc import SlidingModeParameters
from seacrane.control.smc3d import Smc3dParameters
from seacrane.errors import SeacraneInputError
from seacrane.plant.actuator import ActuatorLimits, HoistParameters
from seacrane.plant.model import CraneParameters, ElasticRope
from seacrane.plant.rig import RigParameters
from seacrane.plant.sensors import SensorParameters
from seacrane.plant.ship import LandingDeck, RecordedMotion, ShipMotion
from seacrane.validation import finite, identifier, non_negative, positive, shown, text_line

__all__ = ["SimulationSettings", "Scenario", "MAX_ID_LENGTH", "MEMORY_BUDGET_BYTES",
           "AXIAL_STEPS_MIN", "CONTROLLER_KINDS", "CRITERIA_KEYS", "Criteria"]

MAX_SEED = 2**63 - 1
"""The largest seed: numpy seeds take any integer, but stores and manifests keep int64."""

MAX_ID_LENGTH = 64
"""Longest scenario id [characters]."""
CONTROLLER_KINDS = ("auto", "planar")
"""``[controller] kind``: ``"auto"`` (the 3-D FSMC where the run leaves the plane and a
gantry is declared) or ``"planar"`` (the planar SMC/FSMC always)."""
MEMORY_BUDGET_BYTES = 2 * 2**30
"""The most one run may allocate [bytes] (2 GiB): checked before anything is allocated."""
GRID_ROWS_BOUND = 18
"""Rows of the ship grid (`seacrane.plant.dynamics.GRID_ROWS`; a test keeps them equal)."""
SAMPLE_ROWS_BOUND = 54
"""Rows kept per sample: the log (`seacrane.loop.kernel.LOG_ROWS`, 48) and the draws (roll,
pitch and the MRU's four channels); a test keeps them equal."""
MAX_STATIC_STRETCH = 0.05
"""Largest static stretch of an elastic rope under the payload's weight, m_p·g·l/EA, as a
fraction of the rope length l [-]: a steel wire rope stretches well under 1 % at its
rated load; 5 % is far above any, far below a stiffness given in the wrong unit."""
AXIAL_STEPS_MIN = 20
"""RK4 steps an elastic rope's shortest axial period must span at least: ω·dt <= 2π/20
(≈ 0.31). RK4's relative amplitude error of an oscillation is about (ω·dt)⁶/144 per step,
so 20 steps per period lose about 1.3e-4 of the axial amplitude per period, and halving
the step changes the reported metrics by far less than 0.5 % (tested)."""
"""Floats stored per sample (log rows, sensor draws), an upper bound."""


@dataclass(frozen=True)
class SimulationSettings:
    """How a scenario is integrated.

    Parameters
    ----------
    duration : float
        Simulated time [s], > 0.
    control_period : float
        T_s, the controller's sample period [s], > 0.
    integrator_step : float
        Fixed RK4 step of the plant [s]; must divide T_s into a whole number of steps.
    force_limit : float or None
        Symmetric actuator limit on the trolley force [N]; None for none.
    initial_trolley_y : float
        y(0) [m].
    initial_sway_theta, initial_sway_delta : float
        θ(0), δ(0) [rad], absolute, in (−π/2, π/2).
    gantry_force_limit : float or None
        Symmetric limit on the gantry force [N] where the gantry is actuated; None for none.
    """

    duration: float = 20.0
    control_period: float = 0.01
    integrator_step: float = 0.002
    force_limit: float | None = None
    initial_trolley_y: float = 0.0
    initial_sway_theta: float = 0.0
    initial_sway_delta: float = 0.0
    gantry_force_limit: float | None = None

    def __post_init__(self) -> None:
        positive("duration", self.duration, "s")
        positive("simulation.control_period", self.control_period, "s")
        positive("simulation.integrator_step", self.integrator_step, "s")
        if self.integrator_step > self.control_period * (1 + 1e-12):
            raise SeacraneInputError(
                f"simulation.integrator_step: must be <= control_period "
                f"({self.control_period:g} s), got {self.integrator_step:g}"
            )
        ratio = self.control_period / self.integrator_step
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise SeacraneInputError(
                f"simulation.integrator_step: must divide control_period "
                f"({self.control_period:g} s) into whole steps, got {self.integrator_step:g} s"
            )
        if self.force_limit is not None:
            positive("simulation.force_limit", self.force_limit, "N")
        if self.gantry_force_limit is not None:
            positive("simulation.gantry_force_limit", self.gantry_force_limit, "N")
        if self.samples < 1:
            raise SeacraneInputError(
                f"duration: must cover at least one control period "
                f"({self.control_period:g} s), got {self.duration:g} s"
            )
        need = self.memory_bytes
        if need > MEMORY_BUDGET_BYTES:
            raise SeacraneInputError(
                f"duration, simulation.integrator_step: {self.samples} control periods of "
                f"{self.substeps} steps need about {need / 2**30:.3g} GiB, more than the "
                f"{MEMORY_BUDGET_BYTES / 2**30:g} GiB allowed; make the run shorter or the "
                f"step longer"
            )
        finite("simulation.initial_trolley_y", self.initial_trolley_y, "m")
        for name in ("initial_sway_theta", "initial_sway_delta"):
            v = finite(f"simulation.{name}", getattr(self, name), "rad")
            if abs(v) >= math.pi / 2:
                raise SeacraneInputError(
                    f"simulation.{name}: must be in (-pi/2, pi/2) rad, got {v!r}"
                )

    @property
    def substeps(self) -> int:
        """Integrator steps per control period."""
        return round(self.control_period / self.integrator_step)

    @property
    def samples(self) -> int:
        """Control periods in the run."""
        return round(self.duration / self.control_period)

    @property
    def memory_bytes(self) -> int:
        """What one run with full traces allocates, about [bytes]: the ship grid (11 rows
        at every half step) and the log and noise rows at every sample."""
        points = 2 * self.samples * self.substeps + 1
        return 8 * (GRID_ROWS_BOUND * points + SAMPLE_ROWS_BOUND * (self.samples + 1))


CRITERIA_KEYS = ("payload_band", "sway_band", "delta_band", "radius_band", "transfer_time",
                 "overshoot", "touchdown_velocity")
"""The ``[criteria]`` keys, in the order a verdict lists them."""


@dataclass(frozen=True)
class Criteria:
    """What the scenario's runs are judged by: the bands its figures draw, its claims
    check and its verdict (`seacrane.study.verdict`) reports.

    A scenario file's absent keys are the lab's values scaled to the crane (the scenario
    parser fills ``payload_band`` and ``sway_band`` and names them in ``defaults``; the
    other criteria stay None and the verdict resolves them, `seacrane.study.verdict`).

    Parameters
    ----------
    payload_band : float
        Allowed payload error after ``band_start`` [m], > 0: |Y_p − Y_d| (the metric
        ``payload_band_m``). Default 0.02 m, the lab's.
    sway_band : float
        Allowed in-plane sway |θ| after ``band_start`` [rad], > 0 (``sway_band_rad``).
        Default 0.01 rad, the lab's.
    delta_band : float or None
        Allowed out-of-plane sway |δ| after ``band_start`` [rad], > 0
        (``delta_band_rad``); None: the default.
    radius_band : float or None
        Allowed horizontal payload error after ``band_start`` [m], > 0
        (``payload_band_radius_m``); None: the default.
    transfer_time : float or None
        Latest transfer time [s], > 0 (``transfer_time_s``); None: the default.
    overshoot : float or None
        Largest payload overshoot past Y_d [m], >= 0 (``payload_overshoot_m``); None:
        the default.
    touchdown_velocity : float or None
        Largest |vertical payload velocity relative to the deck| at touchdown [m/s], > 0
        (``touchdown_velocity_m_per_s``; judged only in a landing); None: the default.
    defaults : tuple of str
        The criteria (of `CRITERIA_KEYS`) whose values here are defaults, not given by the
        scenario file (how the verdict labels them).
    """

    payload_band: float = 0.02
    sway_band: float = 0.01
    delta_band: float | None = None
    radius_band: float | None = None
    transfer_time: float | None = None
    overshoot: float | None = None
    touchdown_velocity: float | None = None
    defaults: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        positive("criteria.payload_band", self.payload_band, "m")
        positive("criteria.sway_band", self.sway_band, "rad")
        for name, unit in (("delta_band", "rad"), ("radius_band", "m"),
                           ("transfer_time", "s"), ("touchdown_velocity", "m/s")):
            if getattr(self, name) is not None:
                positive(f"criteria.{name}", getattr(self, name), unit)
        if self.overshoot is not None:
            non_negative("criteria.overshoot", self.overshoot, "m")
        unknown = [k for k in self.defaults if k not in CRITERIA_KEYS]
        if unknown:
            raise SeacraneInputError(f"criteria.defaults: unknown criterion {unknown[0]!r}; "
                                     f"allowed: {', '.join(CRITERIA_KEYS)}")


@dataclass(frozen=True)
class Scenario:
    """Everything that defines one closed-loop run (validated on construction).

    Parameters
    ----------
    id : str
        Short identifier.
    crane : CraneParameters
        The plant's crane.
    rope_length : float
        The plant's rope length l [m], > 0.
    ship : ShipMotion
        Prescribed MH motion.
    controller : SlidingModeParameters
        Controller tuning.
    nominal : NominalModel
        The controller's model of the crane.
    estimator : RollKalmanParameters
        Roll filter; its sample period equals ``simulation.control_period``.
    sensors : SensorParameters
        Measurement noise.
    target_payload_y : float
        Y_d [m].
    simulation : SimulationSettings
        Duration, periods, limits, initial state.
    seed : int
        Root of all random streams, >= 0.
    title, paper : str
        Description and the paper's figure it reproduces.
    rig : RigParameters or None
        The simulated test rig (motor drive, encoders, IMU, delay); None for the ideal
        force actuator and sensors of the paper's simulation study.
    band_start : float
        Start of the window of the band metrics [s], >= 0 (the paper's figures: 5 s);
        band metrics are NaN when the run is shorter.
    user_controller : str or None
        ``path/to/file.py:name`` of a user controller that runs instead of the SMC/FSMC of
        ``controller`` (`seacrane.control.user`); None for the scenario's own.
    hoist : HoistParameters or None
        The hoist and its rope-length profile; None for a constant rope.
    controller_3d : Smc3dParameters or None
        The 3-D FSMC's gantry and hoist channels: when given, the scenario's own controller
        is the 3-D FSMC (`seacrane.control.smc3d`), whose trolley channel is ``controller``;
        the named 3-D controllers (``fsmc-3d``, ``lqr-3d``) take their gantry channel from it.
    controller_kind : str
        ``[controller] kind``: ``"auto"`` (default) lets the scenario's own controller be
        the 3-D FSMC where the run leaves the plane and a gantry is declared (``default_3d``);
        ``"planar"`` keeps the planar SMC/FSMC.
    default_3d : Smc3dParameters or None
        The gantry and hoist channels the scenario's own controller takes by the rule of
        ``controller_kind = "auto"`` (no ``controller_3d``, the base pitches, surges or
        yaws, ``crane.gantry_mass > 0``), designed for the crane as a ``[controller_3d]``
        would be; None otherwise. Only the scenario's own controller reads it: the named
        controllers (``fsmc``, ``fsmc-3d``, ...) are as without it. See `own_3d`.
    landing : LandingDeck or None
        A landing spot on a second vessel: the run ends when the payload touches it (the
        payload's targets are the spot's X and Y; a hoist must lower it there).
    criteria : Criteria
        What the runs are judged by: the bands the figures draw and the verdict's limits
        (`seacrane.study.verdict`).
    actuator : ActuatorLimits
        Speed, acceleration, jerk and power limits of the trolley and gantry drives
        (``[actuator]``; default: none).
    lqr, pd, zvd : LqrParameters, PdParameters, ZvdShaperParameters
        Tuning of the baselines ``lqr``/``lqr-3d``, ``pd`` and ``zvd``
        (``[controller.lqr]``, ``[controller.pd]``, ``[controller.zvd]``); their
        ``roll_compensation`` is the scenario's ``controller.roll_compensation``.
    reference : ReferenceSettings
        ``[reference]``: the paper's step to the target (this class's default) or the
        planned transfer within the drives' limits (a scenario file's default,
        `seacrane.control.planner`).
    rope : ElasticRope or None
        An elastic hoisting wire (``[rope]``): the payload's distance from the trolley
        becomes a coordinate, the wire goes slack when it would push; None for the rigid
        rope of the paper. Its shortest axial period, 2π√(m_p·l_min/EA) with l_min the
        shortest rope the run can have (``hoist.min_length`` with a hoist), must span
        `AXIAL_STEPS_MIN` integrator steps.
    """

    id: str
    crane: CraneParameters
    rope_length: float
    ship: ShipMotion
    controller: SlidingModeParameters
    nominal: NominalModel
    estimator: RollKalmanParameters
    sensors: SensorParameters
    target_payload_y: float
    simulation: SimulationSettings
    seed: int = 0
    title: str = ""
    paper: str = ""
    rig: RigParameters | None = None
    band_start: float = 5.0
    user_controller: str | None = None
    hoist: HoistParameters | None = None
    controller_3d: Smc3dParameters | None = None
    landing: LandingDeck | None = None
    criteria: Criteria = Criteria()
    actuator: ActuatorLimits = ActuatorLimits()
    lqr: LqrParameters = LqrParameters()
    pd: PdParameters = PdParameters()
    zvd: ZvdShaperParameters = ZvdShaperParameters()
    rope: ElasticRope | None = None
    reference: ReferenceSettings = ReferenceSettings()
    controller_kind: str = "auto"
    default_3d: Smc3dParameters | None = None

    def __post_init__(self) -> None:
        identifier("id", self.id, MAX_ID_LENGTH)
        text_line("title", self.title)
        text_line("paper", self.paper)
        positive("crane.rope_length", self.rope_length, "m")
        for where, rope, crane in (("crane", self.rope_length, self.crane),
                                   ("controller.nominal", self.nominal.rope_length,
                                    self.nominal.crane)):
            if rope > crane.crane_height:
                raise SeacraneInputError(
                    f"{where}.rope_length: must be at most {where}.crane_height "
                    f"({crane.crane_height:g} m; a longer rope hangs the payload below the "
                    f"rail base), got {rope:g} m")
        finite("target_payload_y", self.target_payload_y, "m")
        non_negative("band_start", self.band_start, "s")
        if (isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0
                or self.seed > MAX_SEED):  # fmt: skip
            raise SeacraneInputError(f"seed: must be an integer in [0, 2^63 - 1], got "
                                     f"{shown(self.seed)}")  # fmt: skip
        if self.controller_3d is not None and self.user_controller is not None:
            raise SeacraneInputError(
                "controller_3d: a user controller (controller.user) replaces the built-in "
                "laws, so [controller_3d] would be ignored; remove one of them")
        if self.controller_kind not in CONTROLLER_KINDS:
            raise SeacraneInputError(
                f"controller.kind: must be one of {', '.join(map(repr, CONTROLLER_KINDS))} "
                f"(\"auto\": the 3-D FSMC where the run leaves the plane and a gantry is "
                f"declared), got {shown(self.controller_kind)}")
        if self.default_3d is not None and (self.controller_3d is not None
                                            or self.user_controller is not None
                                            or self.controller_kind != "auto"):  # fmt: skip
            raise SeacraneInputError(
                "default_3d: only for the scenario's own built-in controller of kind \"auto\" "
                "without a [controller_3d] (controller_3d gives the 3-D channels otherwise)")
        if (self.controller_3d is not None and self.controller_3d.deck_compensation
                and self.landing is None):  # fmt: skip
            raise SeacraneInputError(
                "controller_3d.deck_compensation: needs a [landing] deck to follow")
        if abs(self.estimator.sample_period - self.simulation.control_period) > 1e-15:
            raise SeacraneInputError(
                f"estimator.sample_period: must equal simulation.control_period "
                f"({self.simulation.control_period:g} s), got {self.estimator.sample_period:g}"
            )
        if isinstance(self.ship, RecordedMotion) and not self.ship.covers(
            self.simulation.duration
        ):
            raise SeacraneInputError(
                f"ship.file: the record spans [{self.ship.time[0]:g}, {self.ship.time[-1]:g}] s "
                f"but the run needs [0, {self.simulation.duration:g}] s (record too short)"
            )

        if self.hoist is not None:
            if abs(self.hoist.initial_length - self.rope_length) > 1e-12:
                raise SeacraneInputError(
                    f"hoist.profile[0][1]: the profile must start at crane.rope_length "
                    f"({self.rope_length:g} m), got {self.hoist.initial_length:g} m")
            h = self.crane.crane_height
            for i, (_, length) in enumerate(self.hoist.profile):
                if length > h:
                    raise SeacraneInputError(
                        f"hoist.profile[{i}][1]: rope length must be in "
                        f"[{self.hoist.min_length:g}, {h:g}] m (hoist.min_length to "
                        f"crane.crane_height), got {length:g} m")

        if self.landing is not None:
            self._check_landing(self.landing)
        if self.rope is not None:
            self._check_static_stretch(self.rope)
            self._check_axial_mode(self.rope)

    @property
    def own_3d(self) -> Smc3dParameters | None:
        """The gantry and hoist channels of the scenario's own controller: ``controller_3d``,
        else ``default_3d``; None where the own controller is the planar SMC/FSMC."""
        return self.controller_3d if self.controller_3d is not None else self.default_3d

    @property
    def shortest_rope(self) -> float:
        """The shortest paid-out rope the run can have [m]: ``hoist.min_length`` with a
        hoist (its controller may pay in below the profile), else ``crane.rope_length``."""
        if self.hoist is None:
            return self.rope_length
        return min(self.rope_length, self.hoist.min_length)

    def _check_static_stretch(self, rope: ElasticRope) -> None:
        """Refuse a rope that the payload's weight stretches more than `MAX_STATIC_STRETCH`
        of its length (a stiffness in kN or per metre instead of EA [N])."""
        m_p = self.crane.payload_mass
        longest = self.rope_length if self.hoist is None else max(self.rope_length,
                                                                  self.hoist.longest)
        fraction = m_p * self.crane.gravity / rope.stiffness
        if fraction > MAX_STATIC_STRETCH:
            raise SeacraneInputError(
                f"rope.stiffness: {rope.stiffness:g} N with crane.payload_mass {m_p:g} kg "
                f"stretches the rope statically by m_p*g*l/EA = {fraction:.3g} of its length "
                f"({fraction * longest:.3g} m at l = {longest:g} m), more than "
                f"{MAX_STATIC_STRETCH:g}: make rope.stiffness (EA [N] of all falls, "
                f"1e7 to 1e9 N for a steel wire rope) at least "
                f"{m_p * self.crane.gravity / MAX_STATIC_STRETCH:.3g} N, or crane.payload_mass "
                f"smaller")

    def _check_axial_mode(self, rope: ElasticRope) -> None:
        """Refuse a run whose integrator step does not resolve the rope's axial mode."""
        length, m_p = self.shortest_rope, self.crane.payload_mass
        period = 2.0 * math.pi / rope.axial_frequency(length, m_p)
        dt_max = period / AXIAL_STEPS_MIN
        dt = self.simulation.integrator_step
        if dt > dt_max * (1 + 1e-12):
            ea_max = rope.stiffness * (dt_max / dt) ** 2
            raise SeacraneInputError(
                f"simulation.integrator_step: must be <= {dt_max:.3g} s with rope.stiffness "
                f"{rope.stiffness:g} N (the axial period 2*pi*sqrt(m_p*l/EA) = {period:.3g} s "
                f"at l = {length:g} m needs {AXIAL_STEPS_MIN} RK4 steps), got {dt:g} s; lower "
                f"simulation.integrator_step or make rope.stiffness at most {ea_max:.3g} N")

    def _check_landing(self, deck: LandingDeck) -> None:
        h = self.crane.crane_height
        if self.hoist is None:
            raise SeacraneInputError("landing: needs a [hoist] whose profile lowers the payload "
                                     "onto the deck")
        reach = h - self.hoist.min_length
        if deck.highest >= reach:
            raise SeacraneInputError(
                f"landing.height: the deck's highest point ({deck.highest:g} m) overlaps the "
                f"crane: it must stay below crane_height - hoist.min_length ({reach:g} m)")
        lowest = h - self.hoist.longest
        if lowest > deck.lowest:
            raise SeacraneInputError(
                f"landing.height: the hoist profile never lowers the payload to the deck "
                f"(lowest payload height h - l = {lowest:g} m, above the deck's lowest point "
                f"{deck.lowest:g} m); lengthen the last rope of hoist.profile")
        if abs(deck.target_y - self.target_payload_y) > 1e-12:
            raise SeacraneInputError(
                f"landing.target_y: must equal target_payload_y ({self.target_payload_y:g} m), "
                f"got {deck.target_y:g} m")

    def with_simulation(self, **changes: Any) -> Scenario:
        """A copy with some `SimulationSettings` fields changed (e.g. ``integrator_step``)."""
        return replace(self, simulation=replace(self.simulation, **changes))
