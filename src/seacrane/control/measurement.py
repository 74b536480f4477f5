"""What a controller knows: the rig's measurements and how every controller processes them.

The controller sees only what a rig measures: the trolley encoder y, the rope encoder θ*
(rope angle relative to the trolley; θ = θ* + φ, Sec. 3.3) and a roll measurement — the
measurement vector `Meas` (or the `Measurement` record in Python). `process_measurement`
turns each sample into estimates, identically for the SMC/FSMC and every baseline (a fair
comparison needs the same information):

1. the Kalman roll filter of eqs. (5)–(8) gives φ̂, φ̂̇, φ̂̈, and its ``prediction_steps``
   prediction;
2. the trolley reference (y_d, ẏ_d, ÿ_d) is eq. (4) with the predicted roll, or the constant
   Y_d without compensation;
3. the absolute sway is θ = θ* + φ̂, and the velocities are backward differences of the
   encoder samples, ẏ = Δy/T_s and θ̇ = Δθ*/T_s + φ̂̇ (optionally low-passed; zero at the
   first sample);
4. with base compensation (the crane on deck), the base's measured surge, sway and yaw are
   filtered and predicted like the roll, and the target the references hold is the target
   of the crane's mean frame seen from the moving base (`base_target`; eq. (4) with a
   moving target, `moving_target_reference`).

Every built-in controller's parameter vector starts with the processing block `ProcParam`
(its Kalman filter included) and its state vector with `ProcState`; the law's own entries
follow from `PROC_PARAMS` and `PROC_STATE`. A user controller may call
`process_measurement` the same way (``docs/controllers.md``).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from seacrane.control.estimation import (
    KALMAN_SIZE,
    KALMAN_STATE_SIZE,
    KalmanState,
    RollKalmanParameters,
    initial_kalman_state,
    kalman_predict,
    kalman_update,
    pack_kalman,
)
from seacrane.control.planner import PLAN_SIZE, MovePlan, PlanParam, pack_plan, plan_state
from seacrane.control.trajectory import (
    base_target,
    compensated_reference,
    moving_target_reference,
)
from seacrane.errors import SeacraneInputError
from seacrane.jit import interpreted, jitable
from seacrane.plant.model import CraneParameters, planar_base_trolley_dynamics
from seacrane.validation import finite, non_negative, positive

__all__ = [
    "NominalModel",
    "MotionPlan",
    "Measurement",
    "NominalParam",
    "pack_nominal",
    "nominal_trolley_dynamics",
    "Meas",
    "Est",
    "ProcParam",
    "ProcState",
    "PROC_PARAMS",
    "PROC_STATE",
    "pack_processing",
    "initial_processing_state",
    "process_measurement",
    "rope_direction_from_encoder",
    "ProcessedMeasurement",
    "MeasurementProcessor",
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
class MotionPlan:
    """How a controller's references move (`pack_processing`): the planned transfers and
    what the compensating references may ask of the drives.

    Parameters
    ----------
    trolley, gantry : MovePlan or None
        The planned rest-to-rest moves of the suspension point towards Y_d and X_d
        (`seacrane.control.planner.plan_move`), starting at t = 0; None: the target is
        held as a step (the paper's reference).
    compensation_scale : float
        c_r in [0, 1]: the fraction of the predicted roll and pitch the compensating
        references follow (1: eq. (4) as it is).
    accel_limit_y, accel_limit_x : float
        The trolley's and gantry's acceleration limits [m/s²] (> 0, inf: none): the
        references' accelerations are held within them.
    """

    trolley: MovePlan | None = None
    gantry: MovePlan | None = None
    compensation_scale: float = 1.0
    accel_limit_y: float = math.inf
    accel_limit_x: float = math.inf

    def __post_init__(self) -> None:
        if not 0.0 <= self.compensation_scale <= 1.0:
            raise SeacraneInputError(f"reference.compensation_scale: must be in [0, 1], got "
                                     f"{self.compensation_scale!r}")  # fmt: skip
        for name in ("accel_limit_y", "accel_limit_x"):
            if not getattr(self, name) > 0.0:  # inf: none
                raise SeacraneInputError(f"reference.{name}: must be > 0 m/s^2 (inf: none), "
                                         f"got {getattr(self, name)!r}")  # fmt: skip


class NominalParam(enum.IntEnum):
    """Layout of a nominal-model block in a controller's parameter vector."""

    TROLLEY_MASS = 0
    PAYLOAD_MASS = 1
    GRAVITY = 2
    CRANE_HEIGHT = 3
    ROPE_LENGTH = 4


NOMINAL_SIZE = len(NominalParam)


def pack_nominal(nominal: NominalModel) -> np.ndarray:
    """The `NominalParam` block of a nominal model."""
    c = nominal.crane
    return np.array([c.trolley_mass, c.payload_mass, c.gravity, c.crane_height,
                     nominal.rope_length])  # fmt: skip


@jitable
def nominal_trolley_dynamics(cp: np.ndarray, no: int, y: float, theta: float, y_dot: float,
                             theta_dot: float, roll: float, roll_dot: float, roll_ddot: float,
                             base_accel: float) -> tuple[float, float]:  # fmt: skip
    """(m11 [kg], w11 [N]) of eq. (9) in the nominal model at ``cp[no:]``
    (`NominalParam`) with the base's estimated acceleration along the axis ``base_accel``
    [m/s²] (`Est.BASE_ACCEL_Y`, 0 without base compensation): the unmeasured δ, ψ, z̈ are
    taken as zero, so the planar form is exact
    (`seacrane.plant.model.planar_base_trolley_dynamics`)."""
    return planar_base_trolley_dynamics(
        y, theta, y_dot, theta_dot, roll, roll_dot, roll_ddot, base_accel,
        cp[no + NominalParam.ROPE_LENGTH], cp[no + NominalParam.TROLLEY_MASS],
        cp[no + NominalParam.PAYLOAD_MASS], cp[no + NominalParam.GRAVITY],
        cp[no + NominalParam.CRANE_HEIGHT],
    )  # fmt: skip


@dataclass(frozen=True)
class Measurement:
    """One sample of what the rig measures (the Python form of `Meas`).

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
    gantry_x : float
        Gantry encoder x [m].
    rope_angle_lat : float
        Two-axis rope encoder δ* [rad].
    pitch : float
        Measured MH pitch [rad].
    heave : float
        Measured MH heave [m].
    rope_length : float
        Rope-length encoder l [m] (NaN: not given).
    deck_z : float
        Landing deck displacement from rest [m].
    base_x, base_y : float
        The crane origin's surge and sway in its mean frame n_c [m] (an MRU's position
        outputs at the crane).
    yaw : float
        The crane's yaw from its mean heading [rad].
    """

    time: float
    trolley_y: float
    rope_angle_rel: float
    roll: float
    gantry_x: float = 0.0
    rope_angle_lat: float = 0.0
    pitch: float = 0.0
    heave: float = 0.0
    rope_length: float = math.nan
    deck_z: float = 0.0
    base_x: float = 0.0
    base_y: float = 0.0
    yaw: float = 0.0

    def vector(self) -> np.ndarray:
        """The `Meas` vector of this sample."""
        out = np.empty(MEAS_SIZE)
        out[Meas.TIME] = self.time
        out[Meas.TROLLEY_Y] = self.trolley_y
        out[Meas.ROPE_ANGLE_REL] = self.rope_angle_rel
        out[Meas.ROLL] = self.roll
        out[Meas.GANTRY_X] = self.gantry_x
        out[Meas.ROPE_ANGLE_LAT] = self.rope_angle_lat
        out[Meas.PITCH] = self.pitch
        out[Meas.HEAVE] = self.heave
        out[Meas.ROPE_LENGTH] = self.rope_length
        out[Meas.DECK_Z] = self.deck_z
        out[Meas.BASE_X] = self.base_x
        out[Meas.BASE_Y] = self.base_y
        out[Meas.YAW] = self.yaw
        return out

    @classmethod
    def from_vector(cls, meas: np.ndarray) -> Measurement:
        """From a `Meas` vector."""
        return cls(*(float(meas[i]) for i in range(MEAS_SIZE)))


class Meas(enum.IntEnum):
    """Layout of the measurement vector a controller step receives."""

    TIME = 0
    """Sample time [s]."""
    TROLLEY_Y = 1
    """Trolley encoder y [m]."""
    ROPE_ANGLE_REL = 2
    """Rope encoder θ* [rad]."""
    ROLL = 3
    """Roll measurement [rad] (NaN: dropout)."""
    GANTRY_X = 4
    """Gantry encoder x [m]."""
    ROPE_ANGLE_LAT = 5
    """Two-axis rope encoder δ* [rad] (0 in a planar run; see
    `seacrane.plant.sensors.rope_encoder`)."""
    PITCH = 6
    """Pitch measurement [rad] (the IMU's second axis)."""
    HEAVE = 7
    """Heave measurement [m] (motion reference unit)."""
    ROPE_LENGTH = 8
    """Rope-length (hoist drum) encoder l [m]."""
    DECK_Z = 9
    """Landing deck's vertical displacement from its rest height [m] (a relative motion
    sensor; 0 without a deck)."""
    BASE_X = 10
    """The crane origin's surge in its mean frame n_c [m] (`seacrane.plant.ship.
    transfer_to_crane`): an MRU's position output at a monitoring point on the crane; 0
    where the base does not surge."""
    BASE_Y = 11
    """The crane origin's sway in n_c [m]."""
    YAW = 12
    """The crane's yaw from its mean heading [rad]."""


MEAS_SIZE = len(Meas)


class Est(enum.IntEnum):
    """Layout of the estimate vector `process_measurement` writes."""

    TROLLEY_Y = 0
    """Encoder y [m]."""
    TROLLEY_Y_DOT = 1
    """Backward-difference ẏ [m/s]."""
    SWAY_THETA = 2
    """θ = θ* + φ̂ [rad]."""
    SWAY_THETA_DOT = 3
    """θ̇ = Δθ*/T_s + φ̂̇ [rad/s]."""
    ROLL = 4
    """φ̂ [rad]."""
    ROLL_DOT = 5
    """φ̂̇ [rad/s]."""
    ROLL_DDOT = 6
    """φ̂̈ [rad/s²]."""
    TROLLEY_Y_REF = 7
    """y_d [m]."""
    TROLLEY_Y_REF_DOT = 8
    """ẏ_d [m/s]."""
    TROLLEY_Y_REF_DDOT = 9
    """ÿ_d [m/s²]."""
    TARGET_X = 10
    """X_h, the payload target X_d seen in the base's frame h (`base_target`) [m]."""
    TARGET_X_DOT = 11
    """Ẋ_h [m/s]."""
    TARGET_X_DDOT = 12
    """Ẍ_h [m/s²]."""
    TARGET_Y = 13
    """Y_h [m]: the target the trolley reference holds (eq. (4) with a moving target)."""
    TARGET_Y_DOT = 14
    """Ẏ_h [m/s]."""
    TARGET_Y_DDOT = 15
    """Ÿ_h [m/s²]."""
    BASE_ACCEL_Y = 16
    """The base's predicted acceleration along y of h [m/s²] (the nominal models'
    feedforward; 0 without base compensation)."""
    BASE_ACCEL_X = 17
    """The same along x [m/s²]."""
    SWAY_THETA_REF = 18
    """ϑ_ref: the planned move's sway of the nominal pendulum in the trolley channel [rad]
    (`seacrane.control.planner`; 0 without a plan): the sway the laws leave alone."""
    SWAY_THETA_REF_DOT = 19
    """Its rate [rad/s]."""
    GANTRY_SWAY_REF = 20
    """The gantry channel's planned sway, in the channel's convention −δ [rad] (0 without
    a plan)."""
    GANTRY_SWAY_REF_DOT = 21
    """Its rate [rad/s]."""


EST_SIZE = len(Est)


class ProcParam(enum.IntEnum):
    """Layout of the processing block of a controller's parameter vector."""

    TARGET_PAYLOAD_Y = 0
    """Y_d [m]."""
    CRANE_HEIGHT = 1
    """Nominal h of eq. (4) [m]."""
    VELOCITY_ALPHA = 2
    """T_s/(T_s + τ) of the velocity low-pass [-] (1: plain backward difference)."""
    ROLL_COMPENSATION = 3
    """1: eq. (4) reference, 0: y_d = Y_d."""
    SAMPLE_PERIOD = 4
    """T_s [s]."""
    TARGET_PAYLOAD_X = 5
    """X_d [m] (the gantry's position for a planar controller)."""
    BASE_COMPENSATION = 6
    """1: the references follow the base's measured surge, sway and yaw (`base_target`)."""
    KALMAN = 7
    """The `seacrane.control.estimation.KalmanParam` vector."""
    BASE_KALMAN = 7 + KALMAN_SIZE
    """The base filters' (`RollKalmanParameters.base`, else the roll filter's)."""
    COMPENSATION_SCALE = 7 + 2 * KALMAN_SIZE
    """c_r in [0, 1]: the fraction of the predicted roll and pitch the compensating
    references follow (1: all of it, eq. (4); below 1 where the compensation needs more
    acceleration than the drive gives, `seacrane.control.planner`)."""
    ACCEL_LIMIT_Y = 8 + 2 * KALMAN_SIZE
    """a_max of the trolley drive [m/s²] (inf: none): the reference's acceleration ÿ_d is
    held within it (what is reachable)."""
    ACCEL_LIMIT_X = 9 + 2 * KALMAN_SIZE
    """a_max of the gantry drive [m/s²] (inf: none)."""
    TROLLEY_PLAN = 10 + 2 * KALMAN_SIZE
    """The trolley's planned move (`seacrane.control.planner.PlanParam`, `PLAN_SIZE`
    entries; inactive: the target Y_d is held as a step)."""
    GANTRY_PLAN = 10 + 2 * KALMAN_SIZE + PLAN_SIZE
    """The gantry's planned move (inactive for a planar controller)."""


PROC_PARAMS = ProcParam.GANTRY_PLAN + PLAN_SIZE
"""Length of the processing block; a law's parameters start here."""


class ProcState(enum.IntEnum):
    """Layout of the processing block of a controller's state vector."""

    TROLLEY_Y_PREV = 0
    ROPE_ANGLE_REL_PREV = 1
    TROLLEY_Y_DOT = 2
    ROPE_ANGLE_REL_DOT = 3
    EST = 4
    """The estimates of the current sample (`Est` layout)."""
    KALMAN = 4 + EST_SIZE
    """The `seacrane.control.estimation.KalmanState` vector."""
    BASE_X_KALMAN = 4 + EST_SIZE + KALMAN_STATE_SIZE
    """The surge filter's state (the roll filter's tuning)."""
    BASE_Y_KALMAN = 4 + EST_SIZE + 2 * KALMAN_STATE_SIZE
    """The sway filter's."""
    YAW_KALMAN = 4 + EST_SIZE + 3 * KALMAN_STATE_SIZE
    """The yaw filter's."""
    BASE_ACTIVE = 4 + EST_SIZE + 4 * KALMAN_STATE_SIZE
    """1 from the first sample in which the base's surge, sway or yaw reads nonzero: the
    base filters run from then on (a still base costs nothing and changes no bit)."""


PROC_STATE = ProcState.BASE_ACTIVE + 1
"""Length of the processing state; a law's state starts here."""


def pack_processing(nominal: NominalModel, target_payload_y: float,
                    estimator: RollKalmanParameters, roll_compensation: bool,
                    velocity_filter_tau: float, base_compensation: bool | None = None,
                    target_payload_x: float | None = None,
                    motion: MotionPlan | None = None) -> np.ndarray:  # fmt: skip
    """The `ProcParam` block of a controller: Y_d [m], the nominal h [m], the velocity
    low-pass τ [s], eq. (4) on or off, the base compensation (None: as
    ``roll_compensation``), X_d [m] (None: the nominal gantry position), the roll
    filter and the planned motion (`MotionPlan`; None: the targets held as steps, full
    compensation, no acceleration limit on the references)."""
    ts = estimator.sample_period
    tau = non_negative("velocity_filter_tau", velocity_filter_tau, "s")
    out = np.zeros(PROC_PARAMS)
    out[ProcParam.TARGET_PAYLOAD_Y] = finite("target.payload_y", target_payload_y, "m")
    out[ProcParam.CRANE_HEIGHT] = nominal.crane.crane_height
    out[ProcParam.VELOCITY_ALPHA] = ts / (ts + tau)
    out[ProcParam.ROLL_COMPENSATION] = 1.0 if roll_compensation else 0.0
    out[ProcParam.SAMPLE_PERIOD] = ts
    base = roll_compensation if base_compensation is None else base_compensation
    out[ProcParam.BASE_COMPENSATION] = 1.0 if base else 0.0
    out[ProcParam.TARGET_PAYLOAD_X] = (nominal.crane.gantry_position if target_payload_x is None
                                       else finite("target.payload_x", target_payload_x,
                                                   "m"))  # fmt: skip
    out[ProcParam.KALMAN : ProcParam.BASE_KALMAN] = pack_kalman(estimator)
    out[ProcParam.BASE_KALMAN : ProcParam.COMPENSATION_SCALE] = pack_kalman(estimator.base
                                                                             or estimator)
    motion = motion if motion is not None else MotionPlan()
    out[ProcParam.COMPENSATION_SCALE] = motion.compensation_scale
    out[ProcParam.ACCEL_LIMIT_Y] = motion.accel_limit_y
    out[ProcParam.ACCEL_LIMIT_X] = motion.accel_limit_x
    if motion.trolley is not None:  # the move from the start towards Y_d
        out[ProcParam.TROLLEY_PLAN : ProcParam.GANTRY_PLAN] = pack_plan(
            motion.trolley, out[ProcParam.TARGET_PAYLOAD_Y] - motion.trolley.distance)
    if motion.gantry is not None:
        out[ProcParam.GANTRY_PLAN : PROC_PARAMS] = pack_plan(
            motion.gantry, out[ProcParam.TARGET_PAYLOAD_X] - motion.gantry.distance)
    return out


def initial_processing_state(params: np.ndarray) -> np.ndarray:
    """A fresh `ProcState` block for the processing block ``params``."""
    out = np.zeros(PROC_STATE)
    out[ProcState.EST : ProcState.EST + EST_SIZE] = _NAN
    out[ProcState.TROLLEY_Y_PREV] = _NAN
    out[ProcState.ROPE_ANGLE_REL_PREV] = _NAN
    roll = initial_kalman_state(params[ProcParam.KALMAN : ProcParam.BASE_KALMAN])
    base = initial_kalman_state(params[ProcParam.BASE_KALMAN : PROC_PARAMS])
    out[ProcState.KALMAN : ProcState.KALMAN + KALMAN_STATE_SIZE] = roll
    for slot in (ProcState.BASE_X_KALMAN, ProcState.BASE_Y_KALMAN, ProcState.YAW_KALMAN):
        out[slot : slot + KALMAN_STATE_SIZE] = base
    return out


@jitable
def process_measurement(cp: np.ndarray, cs: np.ndarray, meas: np.ndarray) -> None:
    """Turn the measurement ``meas`` (`Meas`) into this sample's estimates.

    ``cp``/``cs`` are a controller's parameter and state vectors, starting with the
    `ProcParam`/`ProcState` blocks; the state is updated and the estimates (`Est` layout)
    are written to ``cs[ProcState.EST:]`` (see `estimates`).
    """
    ko, so = ProcParam.KALMAN, ProcState.KALMAN
    kalman_update(cs, so, cp, ko, meas[Meas.ROLL])
    phi = cs[so + KalmanState.X]
    phi_dot = cs[so + KalmanState.X + 1]
    phi_ddot = cs[so + KalmanState.X + 2]
    e = ProcState.EST
    target_x, target = cp[ProcParam.TARGET_PAYLOAD_X], cp[ProcParam.TARGET_PAYLOAD_Y]
    vx_p, ax_p, vy_p, ay_p = 0.0, 0.0, 0.0, 0.0
    th_ref, thd_ref, gx_ref, gxd_ref = 0.0, 0.0, 0.0, 0.0
    t = meas[Meas.TIME]
    planned = cp[ProcParam.TROLLEY_PLAN + PlanParam.ACTIVE] != 0.0 or (
        cp[ProcParam.GANTRY_PLAN + PlanParam.ACTIVE] != 0.0)
    if cp[ProcParam.TROLLEY_PLAN + PlanParam.ACTIVE] != 0.0:
        target, vy_p, ay_p, th_ref, thd_ref = plan_state(cp, ProcParam.TROLLEY_PLAN, t, t)
    if cp[ProcParam.GANTRY_PLAN + PlanParam.ACTIVE] != 0.0:
        target_x, vx_p, ax_p, gx_ref, gxd_ref = plan_state(cp, ProcParam.GANTRY_PLAN, t, t)
    tx, tx1, tx2, ty, ty1, ty2 = target_x, vx_p, ax_p, target, vy_p, ay_p
    ax, ay = 0.0, 0.0
    if cp[ProcParam.BASE_COMPENSATION] != 0.0 and cs[ProcState.BASE_ACTIVE] == 0.0 and (
            meas[Meas.BASE_X] != 0.0 or meas[Meas.BASE_Y] != 0.0 or meas[Meas.YAW] != 0.0):
        cs[ProcState.BASE_ACTIVE] = 1.0
    moving = cp[ProcParam.BASE_COMPENSATION] != 0.0 and cs[ProcState.BASE_ACTIVE] != 0.0
    if moving:
        bx, by, bz = ProcState.BASE_X_KALMAN, ProcState.BASE_Y_KALMAN, ProcState.YAW_KALMAN
        bk = ProcParam.BASE_KALMAN
        kalman_update(cs, bx, cp, bk, meas[Meas.BASE_X])
        kalman_update(cs, by, cp, bk, meas[Meas.BASE_Y])
        kalman_update(cs, bz, cp, bk, meas[Meas.YAW])
        x0, x1, x2 = kalman_predict(cs, bx, cp, bk)
        y0, y1, y2 = kalman_predict(cs, by, cp, bk)
        c0, c1, c2 = kalman_predict(cs, bz, cp, bk)
        tx, tx1, tx2, ty, ty1, ty2 = base_target(target_x, target, x0, x1 - vx_p, x2 - ax_p,
                                                 y0, y1 - vy_p, y2 - ay_p, c0, c1,
                                                 c2)  # fmt: skip
        cc, sc = math.cos(c0), math.sin(c0)
        ax, ay = cc * x2 + sc * y2, cc * y2 - sc * x2
    if cp[ProcParam.ROLL_COMPENSATION] != 0.0:
        pp0, pp1, pp2 = kalman_predict(cs, so, cp, ko)
        scale = cp[ProcParam.COMPENSATION_SCALE]
        if scale != 1.0:  # the compensation the drive can deliver
            pp0, pp1, pp2 = scale * pp0, scale * pp1, scale * pp2
        if moving or planned:
            yd, yd_dot, yd_ddot = moving_target_reference(ty, ty1, ty2,
                                                          cp[ProcParam.CRANE_HEIGHT], pp0, pp1,
                                                          pp2)  # fmt: skip
        else:
            yd, yd_dot, yd_ddot = compensated_reference(target, cp[ProcParam.CRANE_HEIGHT], pp0,
                                                        pp1, pp2)  # fmt: skip
    else:
        yd, yd_dot, yd_ddot = ty, ty1, ty2
    limit = cp[ProcParam.ACCEL_LIMIT_Y]  # what the drive can reach (inf: as it is)
    yd_ddot = min(max(yd_ddot, -limit), limit)
    y = meas[Meas.TROLLEY_Y]
    rel = meas[Meas.ROPE_ANGLE_REL]
    ts = cp[ProcParam.SAMPLE_PERIOD]
    alpha = cp[ProcParam.VELOCITY_ALPHA]
    y_prev = cs[ProcState.TROLLEY_Y_PREV]
    if math.isnan(y_prev):
        y_dot_raw = 0.0
        rel_dot_raw = 0.0
    else:
        y_dot_raw = (y - y_prev) / ts
        rel_dot_raw = (rel - cs[ProcState.ROPE_ANGLE_REL_PREV]) / ts
    y_dot = cs[ProcState.TROLLEY_Y_DOT] + alpha * (y_dot_raw - cs[ProcState.TROLLEY_Y_DOT])
    rel_dot = cs[ProcState.ROPE_ANGLE_REL_DOT] + alpha * (
        rel_dot_raw - cs[ProcState.ROPE_ANGLE_REL_DOT])
    cs[ProcState.TROLLEY_Y_DOT] = y_dot
    cs[ProcState.ROPE_ANGLE_REL_DOT] = rel_dot
    cs[ProcState.TROLLEY_Y_PREV] = y
    cs[ProcState.ROPE_ANGLE_REL_PREV] = rel
    cs[e + Est.TROLLEY_Y] = y
    cs[e + Est.TROLLEY_Y_DOT] = y_dot
    cs[e + Est.SWAY_THETA] = rel + phi
    cs[e + Est.SWAY_THETA_DOT] = rel_dot + phi_dot
    cs[e + Est.ROLL] = phi
    cs[e + Est.ROLL_DOT] = phi_dot
    cs[e + Est.ROLL_DDOT] = phi_ddot
    cs[e + Est.TROLLEY_Y_REF] = yd
    cs[e + Est.TROLLEY_Y_REF_DOT] = yd_dot
    cs[e + Est.TROLLEY_Y_REF_DDOT] = yd_ddot
    cs[e + Est.TARGET_X] = tx
    cs[e + Est.TARGET_X_DOT] = tx1
    cs[e + Est.TARGET_X_DDOT] = tx2
    cs[e + Est.TARGET_Y] = ty
    cs[e + Est.TARGET_Y_DOT] = ty1
    cs[e + Est.TARGET_Y_DDOT] = ty2
    cs[e + Est.BASE_ACCEL_X] = ax
    cs[e + Est.BASE_ACCEL_Y] = ay
    cs[e + Est.SWAY_THETA_REF] = th_ref
    cs[e + Est.SWAY_THETA_REF_DOT] = thd_ref
    cs[e + Est.GANTRY_SWAY_REF] = gx_ref
    cs[e + Est.GANTRY_SWAY_REF_DOT] = gxd_ref


@jitable
def rope_direction_from_encoder(rel: float, lat: float, roll: float,
                                pitch: float) -> tuple[float, float]:  # fmt: skip
    """(θ, δ) [rad], the absolute sway in the reference frame, from the two-axis rope
    encoder's (θ*, δ*) = (``rel``, ``lat``) [rad] and the MH attitude φ, ψ [rad]: the
    inverse of `seacrane.plant.sensors.rope_encoder`, u = R_y(ψ)·R_x(φ)·u_s(θ*, δ*)."""
    ca = math.cos(rel)
    u0, u1, u2 = -ca * math.sin(lat), math.sin(rel), -ca * math.cos(lat)
    cph, sph = math.cos(roll), math.sin(roll)
    v1, v2 = cph * u1 - sph * u2, sph * u1 + cph * u2
    cps, sps = math.cos(pitch), math.sin(pitch)
    w0, w2 = cps * u0 + sps * v2, -sps * u0 + cps * v2
    return math.asin(min(max(v1, -1.0), 1.0)), math.atan2(-w0, -w2)


@dataclass(frozen=True)
class ProcessedMeasurement:
    """What a controller knows at one sample (the Python form of `Est`).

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
        Trolley reference (y_d [m], ẏ_d [m/s], ÿ_d [m/s²]).
    target : tuple of float
        The payload target seen in the base's frame h (X_h [m], Ẋ_h [m/s], Ẍ_h [m/s²],
        Y_h [m], Ẏ_h [m/s], Ÿ_h [m/s²]); (X_d, 0, 0, Y_d, 0, 0) where the base is still.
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
    target: tuple[float, float, float, float, float, float] = (math.nan,) * 6


class MeasurementProcessor:
    """The controllers' measurement processing (`process_measurement`) as a Python object.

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
    base_compensation : bool or None
        Follow the base's measured surge, sway and yaw (None: as ``roll_compensation``).
    target_payload_x : float or None
        X_d [m]; None: the nominal gantry position.
    """

    def __init__(
        self,
        nominal: NominalModel,
        target_payload_y: float,
        estimator: RollKalmanParameters,
        *,
        roll_compensation: bool = True,
        velocity_filter_tau: float = 0.0,
        base_compensation: bool | None = None,
        target_payload_x: float | None = None,
    ) -> None:
        self.nominal = nominal
        self.params = pack_processing(nominal, target_payload_y, estimator,
                                      roll_compensation, velocity_filter_tau,
                                      base_compensation, target_payload_x)  # fmt: skip
        self.target_payload_y = float(target_payload_y)
        self.sample_period = estimator.sample_period
        self.roll_compensation = bool(roll_compensation)
        self.reset()

    def reset(self) -> None:
        """Forget all past samples (estimator and differences)."""
        self.state = initial_processing_state(self.params)

    def process(self, m: Measurement) -> ProcessedMeasurement:
        """Turn one measurement into estimates and the trolley reference."""
        interpreted(process_measurement)(self.params, self.state, m.vector())
        e = [float(v) for v in self.state[ProcState.EST : ProcState.EST + EST_SIZE]]
        return ProcessedMeasurement(
            time=m.time, trolley_y=e[Est.TROLLEY_Y], trolley_y_dot=e[Est.TROLLEY_Y_DOT],
            sway_theta=e[Est.SWAY_THETA], sway_theta_dot=e[Est.SWAY_THETA_DOT],
            roll=e[Est.ROLL], roll_dot=e[Est.ROLL_DOT], roll_ddot=e[Est.ROLL_DDOT],
            reference=(e[Est.TROLLEY_Y_REF], e[Est.TROLLEY_Y_REF_DOT],
                       e[Est.TROLLEY_Y_REF_DDOT]),
            target=(e[Est.TARGET_X], e[Est.TARGET_X_DOT], e[Est.TARGET_X_DDOT],
                    e[Est.TARGET_Y], e[Est.TARGET_Y_DOT], e[Est.TARGET_Y_DDOT]),
        )  # fmt: skip
