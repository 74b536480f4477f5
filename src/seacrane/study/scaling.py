"""Froude scaling between the lab rig and a full-scale mobile harbour.

With gravity unchanged, Froude similarity scales lengths by λ, masses by λ³, times by √λ,
so velocities scale by √λ, accelerations by 1, forces by λ³ and angles by 1. A scenario
scaled by λ gives the same dimensionless response: every length divided by λ, every time
by √λ and every force by λ³ equals the original run (to round-off). This holds for the whole
closed loop, because the controller's gains and the Kalman filter are scaled consistently:

| quantity | unit | factor |
|---|---|---|
| k1 | 1/s | λ^-1/2 |
| k2, ε, λ_sat, s universe | m/s (per rad) | λ^1/2 |
| K, k̂ universe, ṡ universe | m/s² | 1 |
| T_s, integrator step, filter time constants, duration | s | λ^1/2 |
| Q = diag(q_φ, q_φ̇, q_φ̈) | rad², rad²/s², rad²/s⁴ | 1, 1/λ, 1/λ² |
| force limit | N | λ³ |
| LQR q_position, q_sway, q_velocity | 1/m², 1/rad², s²/m² | λ⁻², 1, λ⁻¹ |
| LQR q_sway_rate, r_force | s²/rad², 1/N² | λ, λ⁻⁶ |
| PD/ZVD k_p, k_d | 1/s², 1/s | λ⁻¹, λ^-1/2 |
| PD k_θ, k_θ̇; ZVD ω_n | m/(s² rad), m/(s rad); rad/s | 1, λ^1/2; λ^-1/2 |
| drive speed limits (`[actuator]` *_speed_max, hoist.speed_max) | m/s | λ^1/2 |
| drive acceleration limits (*_accel_max, hoist.accel_max) | m/s² | 1 |
| drive jerk limits (*_jerk_max, hoist.jerk_max) | m/s³ | λ^-1/2 |
| drive power limits (*_power_max, hoist.power_max) | W | λ^7/2 (force × speed) |
| criteria payload_band, radius_band, overshoot | m | λ |
| criteria transfer_time; touchdown_velocity | s; m/s | λ^1/2; λ^1/2 |

(For the filter, with D = diag(1, λ^-1/2, λ^-1): A(√λ T_s) = D A(T_s) D⁻¹ and Q' = D Q D,
so the scaled filter is the original one in scaled coordinates.)

The DC-motor drive of the rig has no Froude-similar counterpart (its electrical constants do
not scale with g), so a scenario with a ``[rig]`` is not scaled.
"""

from __future__ import annotations

import math
from dataclasses import replace

from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.measurement import NominalModel
from seacrane.control.smc import SlidingModeParameters
from seacrane.control.smc3d import Smc3dParameters
from seacrane.errors import SeacraneInputError
from seacrane.loop.config import Criteria, Scenario, SimulationSettings
from seacrane.plant.actuator import ActuatorLimits, HoistParameters
from seacrane.plant.model import CraneParameters
from seacrane.plant.ship import DECK_CHANNELS, LandingDeck, ScaledMotion
from seacrane.validation import positive

__all__ = ["ScaledMotion", "scale_crane", "scale_limits", "froude_scale"]


def scale_crane(crane: CraneParameters, factor: float) -> CraneParameters:
    """Crane parameters at Froude scale λ (masses ×λ³, lengths ×λ, g unchanged)."""
    lam = positive("scale.factor", factor)
    return replace(
        crane,
        trolley_mass=crane.trolley_mass * lam**3,
        payload_mass=crane.payload_mass * lam**3,
        gantry_mass=crane.gantry_mass * lam**3,
        crane_height=crane.crane_height * lam,
        gantry_position=crane.gantry_position * lam,
    )


def _scale_controller(p: SlidingModeParameters, lam: float) -> SlidingModeParameters:
    c = math.sqrt(lam)
    return replace(
        p,
        k1=p.k1 / c,
        k2=p.k2 * c,
        boundary_layer=p.boundary_layer * c,
        saturation_width=p.saturation_width * c,
        velocity_filter_tau=p.velocity_filter_tau * c,
        sliding_rate_filter_tau=p.sliding_rate_filter_tau * c,
        sliding_range=(p.sliding_range[0] * c, p.sliding_range[1] * c),
    )


def _scale_estimator(p: RollKalmanParameters, lam: float) -> RollKalmanParameters:
    d = (1.0, 1.0 / lam, 1.0 / lam**2)
    return replace(
        p,
        sample_period=p.sample_period * math.sqrt(lam),
        process_noise=tuple(q * f for q, f in zip(p.process_noise, d, strict=True)),
        initial_covariance=tuple(q * f for q, f in zip(p.initial_covariance, d, strict=True)),
    )


def _scale_baselines(scenario: Scenario, lam: float) -> dict[str, object]:
    """The LQR weights, PD and ZVD gains at scale λ (module docstring): the cost and the
    laws in scaled coordinates are the original ones."""
    c = math.sqrt(lam)
    q, pd, zvd = scenario.lqr, scenario.pd, scenario.zvd
    return {
        "lqr": replace(q, q_position=q.q_position / lam**2, q_velocity=q.q_velocity / lam,
                       q_sway_rate=q.q_sway_rate * lam, r_force=q.r_force / lam**6,
                       velocity_filter_tau=q.velocity_filter_tau * c),
        "pd": replace(pd, kp=pd.kp / lam, kd=pd.kd / c, k_theta_dot=pd.k_theta_dot * c,
                      velocity_filter_tau=pd.velocity_filter_tau * c),
        "zvd": replace(zvd, kp=zvd.kp / lam, kd=zvd.kd / c,
                       natural_frequency=(None if zvd.natural_frequency is None
                                          else zvd.natural_frequency / c),
                       velocity_filter_tau=zvd.velocity_filter_tau * c),
    }  # fmt: skip


def _scale_simulation(s: SimulationSettings, lam: float) -> SimulationSettings:
    c = math.sqrt(lam)
    return replace(
        s,
        duration=s.duration * c,
        control_period=s.control_period * c,
        integrator_step=s.integrator_step * c,
        force_limit=None if s.force_limit is None else s.force_limit * lam**3,
        gantry_force_limit=(None if s.gantry_force_limit is None
                            else s.gantry_force_limit * lam**3),
        initial_trolley_y=s.initial_trolley_y * lam,
    )


def _scale_hoist(h: HoistParameters | None, lam: float) -> HoistParameters | None:
    if h is None:
        return None
    c = math.sqrt(lam)
    return replace(h, profile=tuple((t * c, length * lam) for t, length in h.profile),
                   speed_max=h.speed_max * c, gain=h.gain / c,
                   min_length=h.min_length * lam, time_constant=h.time_constant * c,
                   jerk_max=h.jerk_max / c, power_max=h.power_max * lam**3.5)  # fmt: skip


def scale_limits(limits: ActuatorLimits, factor: float) -> ActuatorLimits:
    """Drive limits at Froude scale λ: speeds ×√λ, accelerations ×1, jerks ×1/√λ, powers
    ×λ^3.5 (force λ³ × speed √λ); an absent limit (inf) stays absent."""
    lam = positive("scale.factor", factor)
    c = math.sqrt(lam)
    per_kind = {"speed": c, "accel": 1.0, "jerk": 1.0 / c, "power": lam**3.5}
    return replace(limits, **{name: getattr(limits, name) * per_kind[name.split("_")[1]]
                              for name in limits.__dataclass_fields__})  # fmt: skip


def _scale_criteria(c: Criteria, lam: float) -> Criteria:
    """``[criteria]`` in scaled units: lengths × λ, times and speeds × √λ, angles × 1 (an
    absent criterion, None, stays the default: scaled with the crane by the verdict)."""
    def times(value: float | None, factor: float) -> float | None:
        return None if value is None else value * factor

    root = math.sqrt(lam)
    return replace(c, payload_band=c.payload_band * lam, radius_band=times(c.radius_band, lam),
                   overshoot=times(c.overshoot, lam),
                   transfer_time=times(c.transfer_time, root),
                   touchdown_velocity=times(c.touchdown_velocity, root))  # fmt: skip


def _scale_deck(d: LandingDeck | None, lam: float) -> LandingDeck | None:
    if d is None:
        return None
    c = math.sqrt(lam)
    return replace(d, target_x=d.target_x * lam, target_y=d.target_y * lam,
                   height=d.height * lam, heave_amplitude=d.heave_amplitude * lam,
                   roll_lever=d.roll_lever * lam, lever_x=d.lever_x * lam,
                   surge_amplitude=d.surge_amplitude * lam,
                   sway_amplitude=d.sway_amplitude * lam,
                   **{f"{ch}_frequency": getattr(d, f"{ch}_frequency") / c
                      for ch in DECK_CHANNELS})  # fmt: skip


def _length_filter(p: RollKalmanParameters, lam: float) -> RollKalmanParameters:
    """A filter of a length [m] (heave, deck motion) at scale λ: variances ×λ²."""
    s = _scale_estimator(p, lam)
    sq = lam * lam
    return replace(s, process_noise=tuple(q * sq for q in s.process_noise),
                   initial_covariance=tuple(q * sq for q in s.initial_covariance),
                   measurement_noise=s.measurement_noise * sq)  # fmt: skip


def _scale_3d(p: Smc3dParameters | None, lam: float,
              roll: RollKalmanParameters) -> Smc3dParameters | None:  # fmt: skip
    """The 3-D channels at scale λ; the heave and deck filters, which default to the roll
    filter's tuning, become length filters (variances ×λ²) so that the scaled loop is the
    original one in scaled coordinates."""
    if p is None:
        return None
    c = math.sqrt(lam)

    def times(value: float | None, f: float) -> float | None:
        return None if value is None else value * f

    return replace(
        p, k1=times(p.k1, 1 / c), k2=times(p.k2, c), boundary_layer=times(p.boundary_layer, c),
        saturation_width=times(p.saturation_width, c),
        target_payload_x=times(p.target_payload_x, lam),
        pitch_estimator=None if p.pitch_estimator is None else _scale_estimator(
            p.pitch_estimator, lam),
        heave_estimator=_length_filter(p.heave_estimator or roll, lam),
        deck_estimator=_length_filter(p.deck_estimator or roll, lam),
    )  # fmt: skip


def froude_scale(scenario: Scenario, factor: float, new_id: str | None = None) -> Scenario:
    """The scenario at Froude scale λ = ``factor`` (see the module docstring).

    Raises
    ------
    SeacraneInputError
        For λ <= 0 or a scenario with a rig.
    """
    lam = positive("scale.factor", factor)
    if scenario.rig is not None:
        raise SeacraneInputError(
            "rig: a scenario with a [rig] cannot be Froude-scaled (the DC drive has no "
            "Froude-similar counterpart); scale the scenario without its rig"
        )
    return replace(
        scenario,
        id=new_id or f"{scenario.id}-x{factor:g}".replace(".", "p"),
        crane=scale_crane(scenario.crane, lam),
        rope_length=scenario.rope_length * lam,
        ship=ScaledMotion(scenario.ship, lam),
        controller=_scale_controller(scenario.controller, lam),
        nominal=NominalModel(
            scale_crane(scenario.nominal.crane, lam), scenario.nominal.rope_length * lam
        ),
        estimator=_scale_estimator(scenario.estimator, lam),
        target_payload_y=scenario.target_payload_y * lam,
        simulation=_scale_simulation(scenario.simulation, lam),
        title=f"{scenario.title} (Froude scale x{factor:g})",
        band_start=scenario.band_start * math.sqrt(lam),
        hoist=_scale_hoist(scenario.hoist, lam),
        actuator=scale_limits(scenario.actuator, lam),
        controller_3d=_scale_3d(scenario.controller_3d, lam, scenario.estimator),
        default_3d=_scale_3d(scenario.default_3d, lam, scenario.estimator),
        landing=_scale_deck(scenario.landing, lam),
        criteria=_scale_criteria(scenario.criteria, lam),
        **_scale_baselines(scenario, lam),
    )
