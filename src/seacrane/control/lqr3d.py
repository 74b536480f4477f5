"""The 3-D LQR baseline: the LQR of the paper's comparison on both axes of the 3-D crane.

Beyond the paper. Linearised about the hanging payload on a ship at rest (θ = δ = ψ = 0),
the 3-D crane separates into two planar carts with pendulums: the trolley with θ (the
paper's plane) and the gantry with −δ, the cart mass m_g + m_t (the bridge carries the
trolley). Each axis gets the LQR gain of `seacrane.control.baselines.lqr_gain` designed on
its own linearisation, with the same weights and the nominal feedforward of its axis; the
references, the attitude filters and the exact 3-D sway come from the 3-D FSMC's
processing (`seacrane.control.smc3d.process_measurement_3d`), so the comparison with the
3-D FSMC is fair: same information, same compensation, same hoist channel.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from seacrane.control.baselines import (
    _FEEDFORWARD_CODE,
    LINEAR_SIZE,
    LinearParam,
    LqrParameters,
    channel_feedforward,
    lqr_gain,
    state_feedback,
)
from seacrane.control.estimation import KalmanState, RollKalmanParameters
from seacrane.control.measurement import (
    NOMINAL_SIZE,
    PROC_PARAMS,
    PROC_STATE,
    Est,
    Meas,
    MotionPlan,
    NominalModel,
    ProcState,
    initial_processing_state,
    pack_nominal,
    pack_processing,
)
from seacrane.control.protocol import ControllerKind, Out, ProcessingController
from seacrane.control.smc3d import (
    Smc3dParameters,
    Smc3Param,
    Smc3State,
    gantry_reference,
    hoist_offsets,
    initial_3d_state,
    pack_3d_block,
    process_measurement_3d,
)
from seacrane.jit import jitable

__all__ = ["Lqr3dController", "lqr3d_step", "L_Y", "L_X", "L_3", "LS_3"]

L_Y = PROC_PARAMS
"""Offset of the trolley's LQR block (`LinearParam`)."""
L_X = L_Y + LINEAR_SIZE
"""Offset of the gantry's LQR block."""
L_3 = L_X + LINEAR_SIZE
"""Offset of the 3-D block (`Smc3Param`)."""
LS_3 = PROC_STATE + 2
"""Offset of the 3-D state block (`Smc3State`)."""


@jitable
def lqr3d_step(cp: np.ndarray, cs: np.ndarray, meas: np.ndarray, out: np.ndarray) -> None:
    """One sample of `Lqr3dController`: u_y = u_ff,y − K_y·(e_y, θ, ė_y, θ̇) on the trolley,
    u_x = u_ff,x − K_x·(e_x, −δ, ė_x, −δ̇) on the gantry, and the hoist channel."""
    process_measurement_3d(cp, cs, meas, L_3, LS_3)
    e, s3, p3 = ProcState.EST, LS_3, L_3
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
    ny, nx = s3 + Smc3State.NOMINAL_Y, s3 + Smc3State.NOMINAL_X
    tr, trd = cs[e + Est.SWAY_THETA_REF], cs[e + Est.SWAY_THETA_REF_DOT]
    gr, grd = cs[e + Est.GANTRY_SWAY_REF], cs[e + Est.GANTRY_SWAY_REF_DOT]
    uy = state_feedback(cp, L_Y + LinearParam.K, y - yd, theta - tr, y_dot - yd_dot,
                        theta_dot - trd)  # fmt: skip
    fy = -uy + channel_feedforward(cs, ny, cp[L_Y + LinearParam.FEEDFORWARD], y, y_dot, theta,
                                   theta_dot, phi, phi_dot, phi_ddot, yd, yd_dot, yd_ddot,
                                   cs[e + Est.BASE_ACCEL_Y], tr, trd)  # fmt: skip
    ux = state_feedback(cp, L_X + LinearParam.K, x - xd, -delta - gr, x_dot - xd_dot,
                        -delta_dot - grd)  # fmt: skip
    fx = -ux + channel_feedforward(cs, nx, cp[L_X + LinearParam.FEEDFORWARD], x, x_dot, -delta,
                                   -delta_dot, -psi, -psi_dot, -psi_ddot, xd, xd_dot, xd_ddot,
                                   cs[e + Est.BASE_ACCEL_X], gr, grd)  # fmt: skip
    out[Out.FORCE] = fy
    out[Out.FORCE_X] = fx
    out[Out.TROLLEY_Y_REF] = yd
    out[Out.TROLLEY_Y_REF_DOT] = yd_dot
    out[Out.TROLLEY_Y_REF_DDOT] = yd_ddot
    out[Out.GANTRY_X_REF] = xd
    out[Out.ROLL_HAT] = phi
    out[Out.PITCH_HAT] = psi
    out[Out.SWAY_THETA_HAT] = theta
    out[Out.SWAY_DELTA_HAT] = delta
    hoist_offsets(cp, cs, p3, s3, x, x_dot, y, y_dot, out)


class Lqr3dController(ProcessingController):
    """The 3-D LQR as a kernel controller (`lqr3d_step`); it drives the gantry.

    Parameters
    ----------
    params : LqrParameters
        Weights, design, feedforward, compensation (both axes).
    params_3d : Smc3dParameters
        The 3-D processing and the hoist channel (its gain fields are the FSMC's and unused
        here).
    nominal : NominalModel
        The controller's crane (its ``gantry_mass`` enters the gantry axis' design).
    target_payload_y : float
        Y_d [m].
    estimator : RollKalmanParameters
        Roll filter; its sample period is the control period.
    motion : MotionPlan, optional
        The planned transfers of both axes and the compensation's limits (None: steps).
    """

    drives_gantry = True

    def __init__(self, params: LqrParameters, params_3d: Smc3dParameters,
                 nominal: NominalModel, target_payload_y: float,
                 estimator: RollKalmanParameters,
                 motion: MotionPlan | None = None) -> None:  # fmt: skip
        ts = estimator.sample_period
        crane = nominal.crane
        gantry_nominal = NominalModel(
            replace(crane, trolley_mass=crane.trolley_mass + crane.gantry_mass),
            nominal.rope_length)  # the gantry axis' cart: bridge and trolley
        self.K = lqr_gain(params, nominal, ts)
        self.K_x = lqr_gain(params, gantry_nominal, ts)
        block = pack_3d_block(params_3d, nominal, estimator)
        proc = pack_processing(nominal, target_payload_y, estimator, params.roll_compensation,
                               params.velocity_filter_tau, params.base_compensation,
                               float(block[Smc3Param.TARGET_PAYLOAD_X]),
                               motion=motion)  # fmt: skip
        laws = []
        for model, gains in ((nominal, self.K), (gantry_nominal, self.K_x)):
            law = np.zeros(LINEAR_SIZE)
            law[:NOMINAL_SIZE] = pack_nominal(model)
            law[LinearParam.FEEDFORWARD] = _FEEDFORWARD_CODE[params.feedforward.value]
            law[LinearParam.K : LinearParam.K + 4] = gains
            laws.append(law)
        cp = np.concatenate([proc, *laws, block])
        state3 = initial_3d_state(block, pack_nominal(nominal),
                                  crane.trolley_mass + crane.gantry_mass)  # fmt: skip
        cs = np.concatenate([initial_processing_state(proc), [math.nan, math.nan], state3])
        self.params, self.params_3d, self.nominal = params, params_3d, nominal
        self.target_payload_y = float(target_payload_y)
        super().__init__(lqr3d_step, cp, cs, name="lqr-3d", kind=ControllerKind.LQR_3D)
