"""Two user controllers for seacrane: a compiled step function and a plain Python class.

Both implement the same law, a PD anti-sway law on the eq. (4) reference with seacrane's
shared measurement processing (Kalman roll filter, θ = θ* + φ̂, backward differences):

    f = (m_t + m_p)·(−k_p·e_y − k_d·ė_y + k_θ·θ + k_θ̇·θ̇)        [N]

Run them (``docs/controllers.md``)::

    seacrane run fig5 --controller examples/user_controller.py:make_kernel_pd
    seacrane run fig5 --controller examples/user_controller.py:make_python_pd
    seacrane compare exp3 --controllers fsmc,lqr,examples/user_controller.py:make_kernel_pd

or from a scenario file (``[controller] user = "user_controller.py:make_kernel_pd"``) or a
campaign file (``controllers = ["fsmc", "user_controller.py:make_kernel_pd"]``).
"""

from __future__ import annotations

import numpy as np

from seacrane.control.measurement import (
    PROC_PARAMS,
    PROC_STATE,
    Est,
    ProcState,
    initial_processing_state,
    pack_processing,
    process_measurement,
)
from seacrane.control.protocol import ControlOutput, KernelController, Out
from seacrane.jit import interpreted

GAINS = (6.0, 6.0, 12.0, 1.5)
"""k_p [1/s²], k_d [1/s], k_θ [m/(s²·rad)], k_θ̇ [m/(s·rad)]."""


def pd_step(params: np.ndarray, state: np.ndarray, meas: np.ndarray, out: np.ndarray) -> None:
    """The step function: numba compiles it into seacrane's loop (batch, campaigns)."""
    process_measurement(params, state, meas)  # writes the estimates into state[EST...]
    e = ProcState.EST
    mass, kp, kd, k_th, k_thd = (params[PROC_PARAMS], params[PROC_PARAMS + 1],
                                 params[PROC_PARAMS + 2], params[PROC_PARAMS + 3],
                                 params[PROC_PARAMS + 4])
    err = state[e + Est.TROLLEY_Y] - state[e + Est.TROLLEY_Y_REF]
    err_dot = state[e + Est.TROLLEY_Y_DOT] - state[e + Est.TROLLEY_Y_REF_DOT]
    acc = (-kp * err - kd * err_dot + k_th * state[e + Est.SWAY_THETA]
           + k_thd * state[e + Est.SWAY_THETA_DOT])
    out[Out.FORCE] = mass * acc
    out[Out.TROLLEY_Y_REF] = state[e + Est.TROLLEY_Y_REF]
    out[Out.ROLL_HAT] = state[e + Est.ROLL]
    out[Out.SWAY_THETA_HAT] = state[e + Est.SWAY_THETA]


def _vectors(scenario: object, gains: tuple[float, ...] = GAINS
             ) -> tuple[np.ndarray, np.ndarray]:
    nominal = scenario.nominal  # type: ignore[attr-defined]
    proc = pack_processing(nominal, scenario.target_payload_y,  # type: ignore[attr-defined]
                           scenario.estimator, roll_compensation=True,  # type: ignore[attr-defined]
                           velocity_filter_tau=0.0)
    mass = nominal.crane.trolley_mass + nominal.crane.payload_mass
    params = np.concatenate([proc, [mass, *gains]])
    return params, initial_processing_state(proc)


def make_kernel_pd(scenario: object) -> KernelController:
    """Factory seacrane calls with the scenario: a compiled (kernel) controller."""
    params, state = _vectors(scenario)
    assert state.size == PROC_STATE and params.size == PROC_PARAMS + 5
    return KernelController(pd_step, params, state, name="kernel-pd")


def make_tunable_pd(scenario: object, kp: float = 6.0, kd: float = 6.0, k_theta: float = 12.0,
                    k_theta_dot: float = 1.5) -> KernelController:
    """The kernel PD with its gains as keyword arguments, for ``seacrane tune``: it calls
    ``make_tunable_pd(scenario, **gains)`` with the gains its ``TUNABLE`` names::

        seacrane tune fig5 --controller examples/user_controller.py:make_tunable_pd --out out
    """
    params, state = _vectors(scenario, (kp, kd, k_theta, k_theta_dot))
    return KernelController(pd_step, params, state, name="kernel-pd")


make_tunable_pd.TUNABLE = {  # type: ignore[attr-defined]
    "kp": (0.6, 60.0, "log"),          # [1/s^2]
    "kd": (0.6, 60.0, "log"),          # [1/s]
    "k_theta": (1.2, 120.0, "log"),    # [m/(s^2 rad)]
    "k_theta_dot": (0.15, 15.0, "log"),  # [m/(s rad)]
}
"""What ``seacrane tune`` may vary: keyword -> (lower, upper, 'log' | 'lin')."""


class PythonPd:
    """The same law as a plain Python class (runs interpreted, period by period)."""

    def __init__(self, scenario: object) -> None:
        self.params, self.initial = _vectors(scenario)
        self.reset()

    def reset(self) -> None:
        """Forget all past samples."""
        self.state = self.initial.copy()

    def step(self, m: object) -> ControlOutput:
        """One measurement in, the force [N] to hold until the next sample out."""
        out = np.full(len(Out), np.nan)
        interpreted(pd_step)(self.params, self.state, m.vector(), out)  # all of it in CPython
        return ControlOutput.from_vector(out)


def make_python_pd(scenario: object) -> PythonPd:
    """Factory for the Python-class form."""
    return PythonPd(scenario)

