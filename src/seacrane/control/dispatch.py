"""The built-in controllers by kind (for the compiled loop) and by name (for users).

`CONTROL_BY_KIND` gives the controller step of each built-in law in the loop's signature
``step(kind, cp, cs, meas, out)``; the whole-run and batch kernels are specialised per law
(`seacrane.loop.kernel.run_for`), so a run compiles only the law it uses. `CONTROLLERS`
names the controller variants that `seacrane compare`, the campaigns and the API accept.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from seacrane.control.baselines import (
    LqrController,
    PdAntiSwayController,
    ZvdShapedController,
    lqr_step,
    pd_step,
    zvd_step,
)
from seacrane.control.lqr3d import Lqr3dController, lqr3d_step
from seacrane.control.motion import motion_for
from seacrane.control.protocol import ControllerKind, KernelController
from seacrane.control.smc import SlidingModeController, Switching, smc_step
from seacrane.control.smc3d import Fsmc3dController, Smc3dParameters, smc3d_step
from seacrane.control.user import is_user_spec, split_spec, user_controller
from seacrane.errors import SeacraneInputError
from seacrane.jit import jitable
from seacrane.validation import did_you_mean

__all__ = ["CONTROL_BY_KIND", "CONTROLLERS", "make_controller", "parse_controller_list",
           "is_builtin"]  # fmt: skip


@jitable
def smc_control(kind: int, cp: np.ndarray, cs: np.ndarray, meas: np.ndarray,
                out: np.ndarray) -> None:  # fmt: skip
    """`smc_step` with the loop's controller-step signature."""
    smc_step(cp, cs, meas, out)


@jitable
def lqr_control(kind: int, cp: np.ndarray, cs: np.ndarray, meas: np.ndarray,
                out: np.ndarray) -> None:  # fmt: skip
    """`lqr_step` with the loop's controller-step signature."""
    lqr_step(cp, cs, meas, out)


@jitable
def pd_control(kind: int, cp: np.ndarray, cs: np.ndarray, meas: np.ndarray,
               out: np.ndarray) -> None:  # fmt: skip
    """`pd_step` with the loop's controller-step signature."""
    pd_step(cp, cs, meas, out)


@jitable
def zvd_control(kind: int, cp: np.ndarray, cs: np.ndarray, meas: np.ndarray,
                out: np.ndarray) -> None:  # fmt: skip
    """`zvd_step` with the loop's controller-step signature."""
    zvd_step(cp, cs, meas, out)


@jitable
def smc3d_control(kind: int, cp: np.ndarray, cs: np.ndarray, meas: np.ndarray,
                  out: np.ndarray) -> None:  # fmt: skip
    """`smc3d_step` with the loop's controller-step signature."""
    smc3d_step(cp, cs, meas, out)


@jitable
def lqr3d_control(kind: int, cp: np.ndarray, cs: np.ndarray, meas: np.ndarray,
                  out: np.ndarray) -> None:  # fmt: skip
    """`lqr3d_step` with the loop's controller-step signature."""
    lqr3d_step(cp, cs, meas, out)


CONTROL_BY_KIND = {
    ControllerKind.SLIDING_MODE: smc_control,
    ControllerKind.LQR: lqr_control,
    ControllerKind.PD: pd_control,
    ControllerKind.ZVD: zvd_control,
    ControllerKind.SLIDING_MODE_3D: smc3d_control,
    ControllerKind.LQR_3D: lqr3d_control,
}
"""The controller step of each built-in kind (the whole-run kernel is specialised per kind:
a run compiles only the law it uses)."""

_BUILTIN_STEPS = {
    ControllerKind.SLIDING_MODE: smc_step,
    ControllerKind.LQR: lqr_step,
    ControllerKind.PD: pd_step,
    ControllerKind.ZVD: zvd_step,
    ControllerKind.SLIDING_MODE_3D: smc3d_step,
    ControllerKind.LQR_3D: lqr3d_step,
}


def is_builtin(controller: object) -> bool:
    """True for a `KernelController` whose step is the built-in law of its kind."""
    return (isinstance(controller, KernelController)
            and _BUILTIN_STEPS.get(controller.kind) is controller.step_function)  # fmt: skip


def _smc(**changes: object) -> Callable[[Any], KernelController]:
    def build(sc: Any) -> KernelController:
        return SlidingModeController(
            replace(sc.controller, **changes), sc.nominal, sc.target_payload_y, sc.estimator,
            motion_for(sc),
        )

    return build


def _smc3d(fuzzy: bool) -> Callable[[Any], KernelController]:
    def build(sc: Any) -> KernelController:
        params_3d = sc.controller_3d if sc.controller_3d is not None else Smc3dParameters()
        return Fsmc3dController(replace(sc.controller, fuzzy=fuzzy), params_3d, sc.nominal,
                                sc.target_payload_y, sc.estimator,
                                motion_for(sc, gantry=True))  # fmt: skip

    return build


def _lqr3d(sc: Any) -> KernelController:
    params_3d = sc.controller_3d if sc.controller_3d is not None else Smc3dParameters()
    return Lqr3dController(replace(sc.lqr, roll_compensation=sc.controller.roll_compensation,
                                   base_compensation=sc.controller.base_compensation),
                           params_3d, sc.nominal, sc.target_payload_y, sc.estimator,
                           motion_for(sc, gantry=True))  # fmt: skip


def _baseline(section: str, ctl_cls: type) -> Callable[[Any], KernelController]:
    def build(sc: Any) -> KernelController:
        params = replace(getattr(sc, section),
                         roll_compensation=sc.controller.roll_compensation,
                         base_compensation=sc.controller.base_compensation)
        return ctl_cls(params, sc.nominal, sc.target_payload_y, sc.estimator,  # type: ignore[no-any-return]
                       motion_for(sc, rigid=section == "zvd"))

    return build


CONTROLLERS: dict[str, tuple[str, Callable[[Any], KernelController]]] = {
    "fsmc": ("fuzzy sliding mode (eq. 13)", _smc(fuzzy=True)),
    "smc": ("sliding mode, constant K", _smc(fuzzy=False)),
    "smc-sign": ("sliding mode, constant K, sgn(s)", _smc(fuzzy=False, switching=Switching.SIGN)),
    "bl-smc": ("boundary-layer sliding mode, sat(s, λ)",
               _smc(fuzzy=False, switching=Switching.SATURATION)),
    "fsmc-3d": ("3-D fuzzy sliding mode: trolley, gantry and hoist channels", _smc3d(True)),
    "lqr": ("LQR state feedback", _baseline("lqr", LqrController)),
    "pd": ("PD anti-sway", _baseline("pd", PdAntiSwayController)),
    "lqr-3d": ("LQR on both axes of the 3-D linearisation (trolley and gantry), 3-D "
               "processing and hoist channel", _lqr3d),
    "zvd": ("ZVD input shaper + PD trolley loop", _baseline("zvd", ZvdShapedController)),
}
"""Name → (description, factory building the controller for a scenario). A factory reads
the scenario's ``controller`` (SMC tuning, its ``roll_compensation`` and
``base_compensation``), ``lqr``, ``pd``,
``zvd`` (the baselines' tuning), ``nominal``, ``target_payload_y`` and ``estimator``."""


def parse_controller_list(text: str, field: str = "--controllers") -> list[str]:
    """Split ``"fsmc,smc,lqr,my_ctl.py:make"``; raise `SeacraneInputError` on an unknown or
    repeated name (a ``file.py:name`` must name an existing file)."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise SeacraneInputError(f"{field}: give at least one of {', '.join(CONTROLLERS)}")
    for n in names:
        if is_user_spec(n):
            path, _ = split_spec(n, field)
            if not path.is_file():
                raise SeacraneInputError(f"{field}: no such file {str(path)!r}")
            continue
        if n not in CONTROLLERS:
            raise SeacraneInputError(
                f"{field}: unknown controller {n!r}{did_you_mean(n, CONTROLLERS)}; allowed: "
                f"{', '.join(CONTROLLERS)} or path/to/file.py:name"
            )
    if len(set(names)) != len(names):
        raise SeacraneInputError(f"{field}: a controller is named twice in {text!r}")
    return names


def make_controller(name: str, scenario: Any) -> Any:
    """Build controller ``name`` of `CONTROLLERS` (or a user ``file.py:name``) for
    ``scenario``."""
    if is_user_spec(name):
        return user_controller(name, scenario)
    if name not in CONTROLLERS:
        raise SeacraneInputError(
            f"controller: unknown controller {name!r}{did_you_mean(name, CONTROLLERS)}; "
            f"allowed: {', '.join(CONTROLLERS)}"
        )
    ctl = CONTROLLERS[name][1](scenario)
    ctl.name = name
    return ctl
