"""The 3-D fuzzy sliding mode controller: trolley, gantry and hoist channels.

Beyond the paper. The trolley channel is the paper's FSMC (`seacrane.control.smc.smc_channel`
on y and θ, eq. (4) reference); the gantry channel is a second channel of the same form on
x and the out-of-plane sway. Seen along x, the crane is the paper's planar crane with the
cart mass m_g + m_t, the sway angle −δ (δ > 0 swings the payload toward −x) and the tilt −ψ
(ψ > 0 lowers the +x end): the channel uses the same sliding surface, fuzzy gain and
nominal model with those substitutions. Its reference holds the suspension point at X_d in
the reference frame under roll *and* pitch (`compensated_gantry_reference`). The hoist
channel (heave compensation) asks the hoist to pay out Δl = Z_t − h, the height of the
suspension point above its height on a ship at rest, so that the payload keeps the height
its rope profile plans in the reference frame.

Each compensated motion has its own Kalman filter and predictor (eqs. 5–8): roll (in the
measurement processing), pitch and heave (the same filter, other measurements). The sway
comes from the two-axis rope encoder and the filtered attitude, exactly in 3-D
(`rope_direction_from_encoder`); the rates are backward differences, low-passed as the
trolley's. The nominal models take the rope length from the rope-length encoder.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, replace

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
from seacrane.control.fuzzy import FUZZY_SCRATCH
from seacrane.control.measurement import (
    NOMINAL_SIZE,
    PROC_PARAMS,
    PROC_STATE,
    Est,
    Meas,
    MotionPlan,
    NominalModel,
    NominalParam,
    ProcParam,
    ProcState,
    process_measurement,
    rope_direction_from_encoder,
)
from seacrane.control.planner import PLAN_SIZE, pack_plan
from seacrane.control.protocol import ControllerKind, Out, ProcessingController
from seacrane.control.smc import SlidingModeController, SlidingModeParameters, SmcParam, smc_channel
from seacrane.control.trajectory import (
    compensated_gantry_reference,
    moving_target_gantry_reference,
)
from seacrane.jit import jitable
from seacrane.validation import finite, non_negative, positive

__all__ = ["Smc3dParameters", "Smc3Param", "Smc3State", "smc3d_step", "Fsmc3dController",
           "process_measurement_3d", "gantry_reference", "hoist_offsets", "pack_3d_block",
           "initial_3d_state"]

_LAW = int(SmcParam.FUZZY_TABLE)
P_Y = PROC_PARAMS
"""Offset of the trolley law block in the parameter vector."""
P_X = P_Y + _LAW
"""Offset of the gantry law block."""


class Smc3Param(enum.IntEnum):
    """Layout of the 3-D block of the parameter vector (from `P_3`)."""

    TARGET_PAYLOAD_X = 0
    """X_d [m] (also the processing's `ProcParam.TARGET_PAYLOAD_X`, which the references
    read)."""
    PITCH_COMPENSATION = 1
    """1: the gantry reference compensates roll and pitch; 0: x_d = X_d."""
    HEAVE_COMPENSATION = 2
    """1: the hoist channel compensates heave, roll and pitch."""
    PITCH_KALMAN = 3
    """The pitch filter (`seacrane.control.estimation.KalmanParam`)."""
    HEAVE_KALMAN = 3 + KALMAN_SIZE
    """The heave filter."""
    DECK_COMPENSATION = 3 + 2 * KALMAN_SIZE
    """1: the hoist also follows the landing deck's measured motion (landing)."""
    DECK_KALMAN = 4 + 2 * KALMAN_SIZE
    """The deck-motion filter."""


P_3 = P_X + _LAW
"""Offset of the 3-D block."""
P_TABLE = P_3 + Smc3Param.DECK_KALMAN + KALMAN_SIZE
"""Offset of the fuzzy scheduler's tables (shared by both channels)."""


class Smc3State(enum.IntEnum):
    """Layout of the 3-D block of the state vector (from `S_3`)."""

    GANTRY_X_PREV = 0
    GANTRY_X_DOT = 1
    THETA_PREV = 2
    THETA_DOT = 3
    DELTA_PREV = 4
    DELTA_DOT = 5
    THETA = 6
    DELTA = 7
    NOMINAL_Y = 8
    """The trolley channel's nominal model with the measured rope (`NominalParam`)."""
    NOMINAL_X = 8 + NOMINAL_SIZE
    """The gantry channel's: cart mass m_g + m_t, the measured rope."""
    PITCH_KALMAN = 8 + 2 * NOMINAL_SIZE
    HEAVE_KALMAN = 8 + 2 * NOMINAL_SIZE + KALMAN_STATE_SIZE
    DECK_KALMAN = 8 + 2 * NOMINAL_SIZE + 2 * KALMAN_STATE_SIZE


S_Y = PROC_STATE
"""Offset of the trolley law's state (`seacrane.control.smc.SmcState`, 2 entries)."""
S_X = S_Y + 2
"""Offset of the gantry law's state."""
S_3 = S_X + 2
"""Offset of the 3-D state block."""
S_SCRATCH = S_3 + Smc3State.DECK_KALMAN + KALMAN_STATE_SIZE
"""Offset of the fuzzy scheduler's scratch."""


@jitable
def _rate(cs: np.ndarray, prev: int, rate: int, value: float, ts: float,
          alpha: float) -> float:  # fmt: skip
    """Low-passed backward difference of ``value`` (state slots ``prev``, ``rate``)."""
    last = cs[prev]
    raw = 0.0 if math.isnan(last) else (value - last) / ts
    r = cs[rate] + alpha * (raw - cs[rate])
    cs[rate] = r
    cs[prev] = value
    return r


@jitable
def smc3d_step(cp: np.ndarray, cs: np.ndarray, meas: np.ndarray, out: np.ndarray) -> None:
    """One sample of the 3-D FSMC: measurement processing (roll filter, eq. (4), ẏ), the
    pitch and heave filters, the exact 3-D sway, the trolley and gantry channels
    (`smc_channel`) and the hoist offset of heave compensation."""
    process_measurement_3d(cp, cs, meas, P_3, S_3)
    e, s3, p3 = ProcState.EST, S_3, P_3
    ts = cp[ProcParam.SAMPLE_PERIOD]
    y, y_dot = cs[e + Est.TROLLEY_Y], cs[e + Est.TROLLEY_Y_DOT]
    yd, yd_dot, yd_ddot = (cs[e + Est.TROLLEY_Y_REF], cs[e + Est.TROLLEY_Y_REF_DOT],
                           cs[e + Est.TROLLEY_Y_REF_DDOT])
    phi, phi_dot, phi_ddot = cs[e + Est.ROLL], cs[e + Est.ROLL_DOT], cs[e + Est.ROLL_DDOT]
    pk = s3 + Smc3State.PITCH_KALMAN + KalmanState.X
    psi, psi_dot, psi_ddot = cs[pk], cs[pk + 1], cs[pk + 2]
    theta, delta = cs[s3 + Smc3State.THETA], cs[s3 + Smc3State.DELTA]
    theta_dot, delta_dot = cs[s3 + Smc3State.THETA_DOT], cs[s3 + Smc3State.DELTA_DOT]
    x, x_dot = meas[Meas.GANTRY_X], cs[s3 + Smc3State.GANTRY_X_DOT]
    xd, xd_dot, xd_ddot = gantry_reference(cp, cs, p3, s3, yd, yd_dot, yd_ddot)
    fy, sy, sdy, ky = smc_channel(
        cp, P_Y, P_TABLE, cs, S_Y, S_SCRATCH, ts, cs, s3 + Smc3State.NOMINAL_Y, y, y_dot, yd,
        yd_dot, yd_ddot, theta, theta_dot, phi, phi_dot, phi_ddot, cs[e + Est.BASE_ACCEL_Y],
        cs[e + Est.SWAY_THETA_REF], cs[e + Est.SWAY_THETA_REF_DOT],
    )  # fmt: skip
    fx, sx, _, kx = smc_channel(
        cp, P_X, P_TABLE, cs, S_X, S_SCRATCH, ts, cs, s3 + Smc3State.NOMINAL_X, x, x_dot, xd,
        xd_dot, xd_ddot, -delta, -delta_dot, -psi, -psi_dot, -psi_ddot, cs[e + Est.BASE_ACCEL_X],
        cs[e + Est.GANTRY_SWAY_REF], cs[e + Est.GANTRY_SWAY_REF_DOT],
    )  # fmt: skip
    out[Out.FORCE] = fy
    out[Out.FORCE_X] = fx
    out[Out.SLIDING] = sy
    out[Out.SLIDING_DOT] = sdy
    out[Out.GAIN] = ky
    out[Out.SLIDING_X] = sx
    out[Out.GAIN_X] = kx
    out[Out.TROLLEY_Y_REF] = yd
    out[Out.TROLLEY_Y_REF_DOT] = yd_dot
    out[Out.TROLLEY_Y_REF_DDOT] = yd_ddot
    out[Out.GANTRY_X_REF] = xd
    out[Out.ROLL_HAT] = phi
    out[Out.PITCH_HAT] = psi
    out[Out.SWAY_THETA_HAT] = theta
    out[Out.SWAY_DELTA_HAT] = delta
    hoist_offsets(cp, cs, p3, s3, x, x_dot, y, y_dot, out)


@jitable
def gantry_reference(cp: np.ndarray, cs: np.ndarray, p3: int, s3: int, yd: float,
                     yd_dot: float, yd_ddot: float) -> tuple[float, float, float]:  # fmt: skip
    """(x_d [m], ẋ_d [m/s], ẍ_d [m/s²]): `moving_target_gantry_reference` with the
    predicted roll and pitch, or the target itself without pitch compensation; the trolley
    on its reference (y_d, ẏ_d, ÿ_d). The target is the processing's X_h (`Est.TARGET_X`:
    X_d, or X_d seen from the moving base with base compensation)."""
    e = ProcState.EST
    tx, tx1, tx2 = cs[e + Est.TARGET_X], cs[e + Est.TARGET_X_DOT], cs[e + Est.TARGET_X_DDOT]
    limit = cp[ProcParam.ACCEL_LIMIT_X]  # what the gantry drive can reach (inf: as it is)
    if cp[p3 + Smc3Param.PITCH_COMPENSATION] == 0.0:
        return tx, tx1, min(max(tx2, -limit), limit)
    r0, r1, r2 = kalman_predict(cs, ProcState.KALMAN, cp, ProcParam.KALMAN)
    q0, q1, q2 = kalman_predict(cs, s3 + Smc3State.PITCH_KALMAN, cp,
                                p3 + Smc3Param.PITCH_KALMAN)  # fmt: skip
    scale = cp[ProcParam.COMPENSATION_SCALE]
    if scale != 1.0:  # the compensation the drives can deliver
        r0, r1, r2, q0, q1, q2 = (scale * r0, scale * r1, scale * r2, scale * q0, scale * q1,
                                  scale * q2)  # fmt: skip
    if cs[ProcState.BASE_ACTIVE] == 0.0 and tx1 == 0.0 and tx2 == 0.0:  # a fixed target
        xd, xd_dot, xd_ddot = compensated_gantry_reference(
            tx, cp[ProcParam.CRANE_HEIGHT], yd, yd_dot, yd_ddot, r0, r1, r2, q0, q1, q2)
    else:
        xd, xd_dot, xd_ddot = moving_target_gantry_reference(
            tx, tx1, tx2, cp[ProcParam.CRANE_HEIGHT], yd, yd_dot, yd_ddot, r0, r1, r2, q0, q1,
            q2)  # fmt: skip
    return xd, xd_dot, min(max(xd_ddot, -limit), limit)


@jitable
def hoist_offsets(cp: np.ndarray, cs: np.ndarray, p3: int, s3: int, x: float, x_dot: float,
                  y: float, y_dot: float, out: np.ndarray) -> None:  # fmt: skip
    """The hoist channel: Δl and Δl̇ of heave compensation (the suspension point's height
    above rest, `suspension_height_offset`) and of deck compensation (minus the deck's
    predicted displacement), written to ``out`` where enabled."""
    h = cp[ProcParam.CRANE_HEIGHT]
    if cp[p3 + Smc3Param.HEAVE_COMPENSATION] != 0.0:
        r0, r1, _ = kalman_predict(cs, ProcState.KALMAN, cp, ProcParam.KALMAN)
        q0, q1, _ = kalman_predict(cs, s3 + Smc3State.PITCH_KALMAN, cp,
                                   p3 + Smc3Param.PITCH_KALMAN)  # fmt: skip
        z0, z1, _ = kalman_predict(cs, s3 + Smc3State.HEAVE_KALMAN, cp,
                                   p3 + Smc3Param.HEAVE_KALMAN)  # fmt: skip
        offset, rate = suspension_height_offset(x, x_dot, y, y_dot, h, z0, z1, r0, r1, q0, q1)
        out[Out.HOIST_OFFSET] = offset
        out[Out.HOIST_OFFSET_RATE] = rate
    if cp[p3 + Smc3Param.DECK_COMPENSATION] != 0.0:  # follow the deck: pay out as it falls
        d0, d1, _ = kalman_predict(cs, s3 + Smc3State.DECK_KALMAN, cp,
                                   p3 + Smc3Param.DECK_KALMAN)  # fmt: skip
        base = out[Out.HOIST_OFFSET] if out[Out.HOIST_OFFSET] == out[Out.HOIST_OFFSET] else 0.0
        base_rate = (out[Out.HOIST_OFFSET_RATE]
                     if out[Out.HOIST_OFFSET_RATE] == out[Out.HOIST_OFFSET_RATE] else 0.0)
        out[Out.HOIST_OFFSET] = base - d0
        out[Out.HOIST_OFFSET_RATE] = base_rate - d1


@jitable
def suspension_height_offset(x: float, x_dot: float, y: float, y_dot: float, h: float,
                             heave: float, heave_dot: float, roll: float, roll_dot: float,
                             pitch: float, pitch_dot: float) -> tuple[float, float]:  # fmt: skip
    """(Z_t − h [m], Ż_t [m/s]): the height of the suspension point
    Z_t = z − x sin ψ + y cos ψ sin φ + h cos ψ cos φ above its height h on a ship at rest,
    and its rate, for the gantry x, trolley y [m] and their rates [m/s], heave z [m], ż
    [m/s], roll φ, pitch ψ [rad] and their rates [rad/s]."""
    sph, cph = math.sin(roll), math.cos(roll)
    sps, cps = math.sin(pitch), math.cos(pitch)
    zt = heave - x * sps + y * cps * sph + h * cps * cph
    zt_dot = (heave_dot - x_dot * sps - x * cps * pitch_dot + y_dot * cps * sph
              + y * (cps * cph * roll_dot - sps * sph * pitch_dot)
              - h * (sps * cph * pitch_dot + cps * sph * roll_dot))  # fmt: skip
    return zt - h, zt_dot


@jitable
def process_measurement_3d(cp: np.ndarray, cs: np.ndarray, meas: np.ndarray, p3: int,
                           s3: int) -> None:  # fmt: skip
    """The 3-D controllers' processing: `process_measurement` (roll filter, eq. (4), ẏ),
    the pitch, heave and deck filters, the sway (θ, δ) from the two-axis encoder and the
    filtered attitude with their rates, ẋ, and the nominal models' rope from the rope
    encoder. ``cp[p3:]`` is the `Smc3Param` block, ``cs[s3:]`` the `Smc3State` block."""
    process_measurement(cp, cs, meas)
    e = ProcState.EST
    kalman_update(cs, s3 + Smc3State.PITCH_KALMAN, cp, p3 + Smc3Param.PITCH_KALMAN,
                  meas[Meas.PITCH])  # fmt: skip
    kalman_update(cs, s3 + Smc3State.HEAVE_KALMAN, cp, p3 + Smc3Param.HEAVE_KALMAN,
                  meas[Meas.HEAVE])  # fmt: skip
    kalman_update(cs, s3 + Smc3State.DECK_KALMAN, cp, p3 + Smc3Param.DECK_KALMAN,
                  meas[Meas.DECK_Z])  # fmt: skip
    psi = cs[s3 + Smc3State.PITCH_KALMAN + KalmanState.X]
    theta, delta = rope_direction_from_encoder(meas[Meas.ROPE_ANGLE_REL],
                                               meas[Meas.ROPE_ANGLE_LAT], cs[e + Est.ROLL],
                                               psi)  # fmt: skip
    ts, alpha = cp[ProcParam.SAMPLE_PERIOD], cp[ProcParam.VELOCITY_ALPHA]
    cs[s3 + Smc3State.THETA] = theta
    cs[s3 + Smc3State.DELTA] = delta
    _rate(cs, s3 + Smc3State.THETA_PREV, s3 + Smc3State.THETA_DOT, theta, ts, alpha)
    _rate(cs, s3 + Smc3State.DELTA_PREV, s3 + Smc3State.DELTA_DOT, delta, ts, alpha)
    _rate(cs, s3 + Smc3State.GANTRY_X_PREV, s3 + Smc3State.GANTRY_X_DOT, meas[Meas.GANTRY_X],
          ts, alpha)  # fmt: skip
    rope = meas[Meas.ROPE_LENGTH]
    if math.isfinite(rope) and rope > 0.0:
        cs[s3 + Smc3State.NOMINAL_Y + NominalParam.ROPE_LENGTH] = rope
        cs[s3 + Smc3State.NOMINAL_X + NominalParam.ROPE_LENGTH] = rope


@dataclass(frozen=True)
class Smc3dParameters:
    """The 3-D FSMC's gantry and hoist channels (the trolley channel is the scenario's
    `SlidingModeParameters`). A gain left None takes the trolley channel's value (the
    gantry's sway pendulum is the same; its cart is heavier, which the nominal model
    handles).

    Parameters
    ----------
    k1 : float or None
        Gantry sliding-surface weight on the position error [1/s], > 0.
    k2 : float or None
        Weight on the out-of-plane sway [m/(s·rad)], >= 0.
    switching_gain : float or None
        K of the gantry channel [m/s²], > 0.
    boundary_layer : float or None
        ε [m/s], > 0: the fuzzy gain acts for |s_x| ≤ ε.
    saturation_width : float or None
        λ of sat(s_x, λ) [m/s], > 0.
    target_payload_x : float or None
        X_d [m]; None: the crane's gantry position (the payload stays where it hangs).
    pitch_compensation : bool
        Compensate roll and pitch in the gantry reference (`compensated_gantry_reference`).
    heave_compensation : bool
        Hold the payload's planned height in the reference frame with the hoist.
    deck_compensation : bool
        Landing: the hoist also follows the landing deck's measured vertical motion, so that
        the payload approaches the deck at its planned speed.
    pitch_estimator, heave_estimator, deck_estimator : RollKalmanParameters or None
        Tuning of the pitch [rad], heave [m] and deck-motion [m] filters; None: the roll
        filter's.
    """

    k1: float | None = None
    k2: float | None = None
    switching_gain: float | None = None
    boundary_layer: float | None = None
    saturation_width: float | None = None
    target_payload_x: float | None = None
    pitch_compensation: bool = True
    heave_compensation: bool = False
    deck_compensation: bool = False
    pitch_estimator: RollKalmanParameters | None = None
    heave_estimator: RollKalmanParameters | None = None
    deck_estimator: RollKalmanParameters | None = None

    def __post_init__(self) -> None:
        if self.k1 is not None:
            positive("controller_3d.k1", self.k1, "1/s")
        if self.k2 is not None:
            non_negative("controller_3d.k2", self.k2, "m/(s rad)")
        for name in ("switching_gain", "boundary_layer", "saturation_width"):
            value = getattr(self, name)
            if value is not None:
                positive(f"controller_3d.{name}", value)
        if self.target_payload_x is not None:
            finite("controller_3d.target_payload_x", self.target_payload_x, "m")

    def gantry_law(self, trolley: SlidingModeParameters) -> SlidingModeParameters:
        """The gantry channel's tuning: the trolley's with this block's gains."""
        changes = {name: getattr(self, name) for name in
                   ("k1", "k2", "switching_gain", "boundary_layer", "saturation_width")
                   if getattr(self, name) is not None}  # fmt: skip
        return replace(trolley, **changes)


BLOCK_3D = int(Smc3Param.DECK_KALMAN) + KALMAN_SIZE
"""Length of the `Smc3Param` block."""
STATE_3D = int(Smc3State.DECK_KALMAN) + KALMAN_STATE_SIZE
"""Length of the `Smc3State` block."""


def pack_3d_block(params_3d: Smc3dParameters, nominal: NominalModel,
                  estimator: RollKalmanParameters) -> np.ndarray:  # fmt: skip
    """The `Smc3Param` block of a 3-D controller (its X_d, compensation flags, the pitch,
    heave and deck filters)."""
    block = np.zeros(BLOCK_3D)
    crane = nominal.crane
    target_x = (crane.gantry_position if params_3d.target_payload_x is None
                else params_3d.target_payload_x)  # fmt: skip
    block[Smc3Param.TARGET_PAYLOAD_X] = target_x
    block[Smc3Param.PITCH_COMPENSATION] = 1.0 if params_3d.pitch_compensation else 0.0
    block[Smc3Param.HEAVE_COMPENSATION] = 1.0 if params_3d.heave_compensation else 0.0
    block[Smc3Param.DECK_COMPENSATION] = 1.0 if params_3d.deck_compensation else 0.0
    for slot, est in ((Smc3Param.PITCH_KALMAN, params_3d.pitch_estimator),
                      (Smc3Param.HEAVE_KALMAN, params_3d.heave_estimator),
                      (Smc3Param.DECK_KALMAN, params_3d.deck_estimator)):  # fmt: skip
        block[slot : slot + KALMAN_SIZE] = pack_kalman(est or estimator)
    return block


def initial_3d_state(block: np.ndarray, nominal_y: np.ndarray,
                     cart_mass_x: float) -> np.ndarray:  # fmt: skip
    """A fresh `Smc3State` block: no previous sample, the nominal models (the gantry's with
    the cart mass m_g + m_t [kg]) and the filters' initial states."""
    state3 = np.zeros(STATE_3D)
    for slot in (Smc3State.GANTRY_X_PREV, Smc3State.THETA_PREV, Smc3State.DELTA_PREV):
        state3[slot] = math.nan
    ny, nx = Smc3State.NOMINAL_Y, Smc3State.NOMINAL_X
    state3[ny : ny + NOMINAL_SIZE] = nominal_y
    state3[nx : nx + NOMINAL_SIZE] = nominal_y
    state3[nx + NominalParam.TROLLEY_MASS] = cart_mass_x
    for s_slot, p_slot in ((Smc3State.PITCH_KALMAN, Smc3Param.PITCH_KALMAN),
                           (Smc3State.HEAVE_KALMAN, Smc3Param.HEAVE_KALMAN),
                           (Smc3State.DECK_KALMAN, Smc3Param.DECK_KALMAN)):  # fmt: skip
        state3[s_slot : s_slot + KALMAN_STATE_SIZE] = initial_kalman_state(
            block[p_slot : p_slot + KALMAN_SIZE])
    return state3


class Fsmc3dController(ProcessingController):
    """The 3-D FSMC as a kernel controller (`smc3d_step`); it drives the gantry.

    Parameters
    ----------
    params : SlidingModeParameters
        The trolley channel (the paper's FSMC tuning; its fuzzy table is shared).
    params_3d : Smc3dParameters
        The gantry and hoist channels.
    nominal : NominalModel
        The controller's crane (its ``gantry_mass`` enters the gantry channel).
    target_payload_y : float
        Y_d [m].
    estimator : RollKalmanParameters
        Roll filter; its sample period is the control period.
    motion : MotionPlan, optional
        The planned transfers of both axes and the compensation's limits (None: steps).
    """

    drives_gantry = True

    def __init__(self, params: SlidingModeParameters, params_3d: Smc3dParameters,
                 nominal: NominalModel, target_payload_y: float,
                 estimator: RollKalmanParameters,
                 motion: MotionPlan | None = None) -> None:  # fmt: skip
        trolley = SlidingModeController(params, nominal, target_payload_y, estimator, motion)
        gantry = SlidingModeController(params_3d.gantry_law(params), nominal,
                                       target_payload_y, estimator)  # fmt: skip
        tc, gc = trolley.parameter_vector, gantry.parameter_vector
        block = pack_3d_block(params_3d, nominal, estimator)
        target_x = float(block[Smc3Param.TARGET_PAYLOAD_X])
        crane = nominal.crane
        cp = np.concatenate([tc[:P_X], gc[P_Y:P_X], block, tc[P_X:]])
        cp[ProcParam.TARGET_PAYLOAD_X] = target_x
        if motion is not None and motion.gantry is not None:  # the move towards X_d
            cp[ProcParam.GANTRY_PLAN : ProcParam.GANTRY_PLAN + PLAN_SIZE] = pack_plan(
                motion.gantry, target_x - motion.gantry.distance)
        state3 = initial_3d_state(block, tc[P_Y + SmcParam.NOMINAL:
                                            P_Y + SmcParam.NOMINAL + NOMINAL_SIZE],
                                  crane.trolley_mass + crane.gantry_mass)  # fmt: skip
        ts0 = trolley.initial_state
        cs = np.concatenate([ts0[:S_Y + 2], [math.nan, 0.0], state3, np.zeros(FUZZY_SCRATCH)])
        self.params, self.params_3d, self.nominal = params, params_3d, nominal
        self.target_payload_x = float(target_x)
        super().__init__(smc3d_step, cp, cs, name="fsmc-3d" if params.fuzzy else "smc-3d",
                         kind=ControllerKind.SLIDING_MODE_3D)  # fmt: skip
