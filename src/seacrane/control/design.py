"""Controllers designed for the crane a scenario describes (``[controller] design = "auto"``).

The paper tunes its FSMC on one crane, the 1 kg lab model (m_t = 4.5 kg, m_p = 1 kg,
h = 1 m, l = 0.7 m, g = 9.81 m/s², T_s = 0.01 s, no actuator limits): k1 = 1.83 1/s,
k2 = 2.5 m/(s·rad), K = 45 m/s², ε = 0.3 m/s, λ = 0.5 m/s, fuzzy universes s ∈ ±0.3 m/s,
ṡ ∈ ±2 m/s², k̂ ∈ [10, 40] m/s². The baselines' defaults (`seacrane.control.baselines`)
were tuned on the same crane. The rules here make those tunings transferable: each is the
lab value times a dimensionless ratio of the crane's own scales, so that

* on the lab crane every ratio is exactly 1.0 and the design *is* the paper's gains and the
  documented baseline defaults (bit for bit);
* a Froude-scaled crane (lengths ×λ, masses ×λ³, times ×√λ, accelerations ×1) gets the
  Froude-scaled design (every ratio is a ratio of like quantities);
* a real crane's limits bound what Froude scaling alone would ask for: the trolley's
  acceleration limit and the force limit over the moving mass cap the switching gain and
  the linear designs' force scale, and the speed limit caps the sliding surface's slope.

The scales (from the controller's nominal crane, not the plant's: the controller can only
design for what it believes):

* ω₀ = √(g/l), the pendulum frequency [rad/s], and v₀ = √(g·l) [m/s];
* a_lim = min(trolley_accel_max, force_limit/(m_t + m_p)) [m/s²], ∞ without limits;
* v_lim = trolley_speed_max [m/s]; D = |Y_d − y(0)|, the transfer [m].

The rules (constants `C_*`; derivations in docs/controllers.md, "Designed for your crane"):

=================  ===============================================================
k1                 1.83·(ω₀/ω₀,lab), at most C_SPEED·v_lim/D
k2                 2.5·(v₀/v₀,lab)
K                  45·(g/g_lab), at most C_ACCEL·a_lim
λ (sat width)      0.5·(K/K_lab)·(ω₀,lab/ω₀): the s-pole K/λ keeps its lab ratio to ω₀;
                   at least K·T_s/C_DISCRETE (the discrete layer stays monotone)
ε, s universe      0.3·(λ/λ_lab), ±0.3·(λ/λ_lab)
ṡ universe, k̂     ±2·(K/K_lab), [10, 40]·(K/K_lab)
LQR (Bryson)       q = 1/x_max², r = 1/u_max²: e_max = 1 m·(l/l_lab), θ_max lab,
                   v_max = v₀·(v_max,lab/v₀,lab), u_max = 100 N·(M g/(M g)_lab), at most
                   C_LQR_ACCEL·M·a_lim·e_max/D (M = m_t + m_p)
PD, ZVD            k_p·(ω₀/ω₀,lab)², k_d·(ω₀/ω₀,lab), k_θ·(g/g_lab),
                   k_θ̇·(v₀/v₀,lab); when k_p·D·A₀ > C_PD_ACCEL·a_lim, k_p ×β², k_d ×β
                   with β² = C_PD_ACCEL·a_lim/(k_p·D·A₀) (A₀ = 1 for the PD, the
                   ZVD shaper's largest impulse ½ for the ZVD)
Kalman filter      q_i·(ω₀/ω₀,lab)^(2i+1)·(T_s/T_s,lab) (per sample, φ, φ̇, φ̈)
noisy sensor       r = max(σ², floor), q = (0, 0, r·T_s²·ω_f⁶), P₀ = r·(1, ω_f², ω_f⁴),
                   ω_f the rule above's bandwidth, at most C_FILTER_BANDWIDTH·ω_m
                   where the motion's peak ω_m is given (the roll and pitch filters)
gantry channel     the trolley channel's rule with the gantry's limits and the moving
                   mass m_g + m_t + m_p (None where it equals the trolley channel's)
hoist servo        gain 5 1/s·(ω₀/ω₀,lab)
=================  ===============================================================

Every function here is pure: crane parameters and limits in, frozen parameter dataclasses
(or the changes to apply to one) out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from seacrane.control.baselines import LqrParameters, PdParameters, ZvdShaperParameters
from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.smc import SlidingModeParameters
from seacrane.control.smc3d import Smc3dParameters
from seacrane.errors import SeacraneInputError
from seacrane.plant.model import CraneParameters
from seacrane.validation import non_negative, positive

__all__ = [
    "LAB_CRANE",
    "LAB_ROPE",
    "LAB_SAMPLE_PERIOD",
    "SMC_GAIN_KEYS",
    "SMC3D_GAIN_KEYS",
    "BASELINE_GAIN_KEYS",
    "DesignBasis",
    "design_smc",
    "design_smc3d",
    "design_lqr",
    "design_pd",
    "design_zvd",
    "design_estimator",
    "design_noisy_estimator",
    "filter_bandwidth",
    "R_FLOOR",
    "C_FILTER_BANDWIDTH",
    "design_hoist_gain",
]

LAB_CRANE = CraneParameters(trolley_mass=4.5, payload_mass=1.0, crane_height=1.0)
"""The paper's lab crane (m_t = 4.5 kg, m_p = 1 kg, h = 1 m, g = 9.81 m/s²)."""
LAB_ROPE = 0.7
"""The lab crane's rope [m]."""
LAB_SAMPLE_PERIOD = 0.01
"""The lab loop's control period [s]."""

C_SPEED = 0.8
"""k1·D at most this fraction of the trolley speed limit (on the surface ė ≈ −k1·e, so the
trolley's speed peaks near k1·D; the sway term adds the rest)."""
C_ACCEL = 0.4
"""K at most this fraction of a_lim (the law commands η − κ·σ(s), |η| adds up to about
as much again in a transfer; measured on the full-scale fixtures, docs/controllers.md)."""
C_DISCRETE = 0.9
"""K·T_s/λ at most this (the lab's value: the discrete boundary-layer map s ↦ (1 − KT_s/λ)s
stays monotone below 1)."""
C_LQR_ACCEL = 0.5
"""The LQR's force scale u_max at most M·a_lim·e_max/D times this (its first-sample force is
about u_max·D/e_max)."""
C_PD_ACCEL = 0.5
"""The PD's first-sample acceleration k_p·D·A₀ at most this fraction of a_lim."""

SMC_GAIN_KEYS = ("k1", "k2", "switching_gain", "boundary_layer", "saturation_width",
                 "sliding_range", "sliding_rate_range", "fuzzy_gain_range")  # fmt: skip
"""The ``[controller]`` keys the rule designs (the others are choices, not gains)."""
SMC3D_GAIN_KEYS = ("k1", "k2", "switching_gain", "boundary_layer", "saturation_width")
"""The ``[controller_3d]`` keys the rule designs."""
BASELINE_GAIN_KEYS = {
    "lqr": ("q_position", "q_sway", "q_velocity", "q_sway_rate", "r_force"),
    "pd": ("kp", "kd", "k_theta", "k_theta_dot"),
    "zvd": ("kp", "kd"),
}
"""The keys of ``[controller.lqr]``, ``[controller.pd]``, ``[controller.zvd]`` the rules
design."""

_SMC = SlidingModeParameters()
_LQR = LqrParameters()
_PD = PdParameters()
_ZVD = ZvdShaperParameters()
_EST = RollKalmanParameters()
_HOIST_GAIN_LAB = 5.0
"""The hoist servo's default gain [1/s] (`seacrane.plant.actuator.HoistParameters`)."""


@dataclass(frozen=True)
class DesignBasis:
    """What a design is made from: the controller's crane, its limits, the loop's period.

    Parameters
    ----------
    crane : CraneParameters
        The controller's nominal crane (masses [kg], h [m], g [m/s²], m_g [kg]).
    rope_length : float
        Nominal rope length l [m], > 0.
    sample_period : float
        T_s [s], > 0.
    transfer : float
        |Y_d − y(0)| [m], >= 0 (the trolley's first move).
    trolley_accel_max, trolley_speed_max : float
        Trolley limits [m/s², m/s]; inf = none.
    force_limit : float
        Trolley force limit [N]; inf = none.
    gantry_accel_max, gantry_speed_max, gantry_force_limit : float
        The gantry's [m/s², m/s, N]; inf = none.
    """

    crane: CraneParameters
    rope_length: float
    sample_period: float = LAB_SAMPLE_PERIOD
    transfer: float = 0.0
    trolley_accel_max: float = math.inf
    trolley_speed_max: float = math.inf
    force_limit: float = math.inf
    gantry_accel_max: float = math.inf
    gantry_speed_max: float = math.inf
    gantry_force_limit: float = math.inf

    def __post_init__(self) -> None:
        positive("controller.nominal.rope_length", self.rope_length, "m")
        positive("simulation.control_period", self.sample_period, "s")
        non_negative("transfer", self.transfer, "m")
        for name in ("trolley_accel_max", "trolley_speed_max", "force_limit",
                     "gantry_accel_max", "gantry_speed_max", "gantry_force_limit"):
            value = getattr(self, name)
            if not value > 0.0:  # inf (no limit) allowed
                raise SeacraneInputError(f"{name}: must be > 0 or inf, got {value!r}")

    @classmethod
    def of(cls, scenario: Any) -> DesignBasis:
        """The basis of a scenario (duck-typed `seacrane.loop.config.Scenario`)."""
        sim, act = scenario.simulation, scenario.actuator
        inf = math.inf
        return cls(
            crane=scenario.nominal.crane, rope_length=scenario.nominal.rope_length,
            sample_period=sim.control_period,
            transfer=abs(scenario.target_payload_y - sim.initial_trolley_y),
            trolley_accel_max=act.trolley_accel_max, trolley_speed_max=act.trolley_speed_max,
            force_limit=inf if sim.force_limit is None else sim.force_limit,
            gantry_accel_max=act.gantry_accel_max, gantry_speed_max=act.gantry_speed_max,
            gantry_force_limit=inf if sim.gantry_force_limit is None else sim.gantry_force_limit,
        )  # fmt: skip

    # the dimensionless ratios of the crane's scales to the lab's (exactly 1.0 on the lab)
    @property
    def omega_ratio(self) -> float:
        """ω₀/ω₀,lab = √((g/l)/(g/l)_lab)."""
        g, lab = self.crane.gravity, LAB_CRANE.gravity
        return math.sqrt((g / self.rope_length) / (lab / LAB_ROPE))

    @property
    def speed_ratio(self) -> float:
        """v₀/v₀,lab = √((g·l)/(g·l)_lab)."""
        g, lab = self.crane.gravity, LAB_CRANE.gravity
        return math.sqrt((g * self.rope_length) / (lab * LAB_ROPE))

    @property
    def gravity_ratio(self) -> float:
        """g/g_lab."""
        return self.crane.gravity / LAB_CRANE.gravity

    @property
    def length_ratio(self) -> float:
        """l/l_lab."""
        return self.rope_length / LAB_ROPE

    @property
    def moving_mass(self) -> float:
        """M = m_t + m_p [kg], what the trolley drive accelerates."""
        return self.crane.trolley_mass + self.crane.payload_mass

    @property
    def weight_ratio(self) -> float:
        """(M·g)/(M·g)_lab."""
        lab = LAB_CRANE.trolley_mass + LAB_CRANE.payload_mass
        return self.moving_mass * self.crane.gravity / (lab * LAB_CRANE.gravity)

    def accel_limit(self, gantry: bool = False) -> float:
        """a_lim [m/s²]: the drive's acceleration limit and its force limit over the moving
        mass (the gantry moves m_g + m_t + m_p), the smaller; inf without limits."""
        if gantry:
            mass = self.crane.gantry_mass + self.moving_mass
            return min(self.gantry_accel_max, self.gantry_force_limit / mass)
        return min(self.trolley_accel_max, self.force_limit / self.moving_mass)


def _smc_gains(basis: DesignBasis, given: dict[str, Any], gantry: bool) -> dict[str, Any]:
    """The SMC rule (module docstring) with the ``given`` values kept and fed forward."""
    out: dict[str, Any] = {}
    k1 = _SMC.k1 * basis.omega_ratio
    speed = basis.gantry_speed_max if gantry else basis.trolley_speed_max
    if math.isfinite(speed) and basis.transfer > 0.0:
        k1 = min(k1, C_SPEED * speed / basis.transfer)
    out["k1"] = given.get("k1", k1)
    out["k2"] = given.get("k2", _SMC.k2 * basis.speed_ratio)
    gain = _SMC.switching_gain * basis.gravity_ratio
    a_lim = basis.accel_limit(gantry)
    if math.isfinite(a_lim):
        gain = min(gain, C_ACCEL * a_lim)
    gain = given.get("switching_gain", gain)
    out["switching_gain"] = gain
    share = gain / _SMC.switching_gain  # K/K_lab
    width = _SMC.saturation_width * share / basis.omega_ratio
    if gain * basis.sample_period / width > 1.0:
        width = gain * basis.sample_period / C_DISCRETE
    width = given.get("saturation_width", width)
    out["saturation_width"] = width
    layer = given.get("boundary_layer", _SMC.boundary_layer * (width / _SMC.saturation_width))
    out["boundary_layer"] = layer
    if not gantry:
        lo, hi = _SMC.sliding_range
        scale = layer / _SMC.boundary_layer
        out["sliding_range"] = given.get("sliding_range", (lo * scale, hi * scale))
        lo, hi = _SMC.sliding_rate_range
        out["sliding_rate_range"] = given.get("sliding_rate_range", (lo * share, hi * share))
        lo, hi = _SMC.fuzzy_gain_range
        out["fuzzy_gain_range"] = given.get("fuzzy_gain_range", (lo * share, hi * share))
    return out


def design_smc(basis: DesignBasis, given: dict[str, Any] | None = None) -> dict[str, Any]:
    """The (F)SMC's gains for the crane of ``basis``: the keys of `SMC_GAIN_KEYS`.

    Parameters
    ----------
    basis : DesignBasis
        The crane, its limits and T_s.
    given : dict, optional
        Gains the user fixed (by `SMC_GAIN_KEYS` name, in their units): kept, and the
        designed values that derive from them (λ and the universes from K, ε from λ) follow
        them.

    Returns
    -------
    dict
        ``SlidingModeParameters`` field → value, for `dataclasses.replace`.
    """
    return _smc_gains(basis, dict(given or {}), gantry=False)


def design_smc3d(basis: DesignBasis, trolley: SlidingModeParameters,
                 given: dict[str, Any] | None = None) -> dict[str, Any]:  # fmt: skip
    """The 3-D FSMC's gantry-channel gains (`SMC3D_GAIN_KEYS`): the trolley channel's rule
    with the gantry's limits; a gain equal to the trolley channel's is left None (it
    follows ``[controller]``), as are those the user did not give when the gantry has the
    trolley's limits."""
    given = dict(given or {})
    gantry = _smc_gains(basis, given, gantry=True)
    out: dict[str, Any] = {}
    for key in SMC3D_GAIN_KEYS:
        value = gantry[key]
        out[key] = given.get(key, None if value == getattr(trolley, key) else value)
    return out


def design_lqr(basis: DesignBasis, given: dict[str, Any] | None = None) -> dict[str, Any]:
    """The LQR's weights by Bryson's rule (q_i = 1/x_i,max², r = 1/u_max²), with the lab's
    allowed excursions transferred (module docstring); ``given`` weights are kept."""
    given = dict(given or {})
    length, speed = basis.length_ratio, basis.speed_ratio
    e_max = length / math.sqrt(_LQR.q_position)  # 1 m on the lab crane
    u_max = basis.weight_ratio / math.sqrt(_LQR.r_force)  # 100 N on the lab crane
    a_lim = basis.accel_limit()
    if math.isfinite(a_lim) and basis.transfer > 0.0:
        u_max = min(u_max, C_LQR_ACCEL * basis.moving_mass * a_lim * e_max / basis.transfer)
    designed = {
        "q_position": _LQR.q_position / (length * length),
        "q_sway": _LQR.q_sway,
        "q_velocity": _LQR.q_velocity / (speed * speed),
        "q_sway_rate": _LQR.q_sway_rate / (speed * speed) * (length * length),
        "r_force": 1.0 / (u_max * u_max),
    }
    return {**designed, **given}


def _linear_gains(basis: DesignBasis, kp: float, kd: float, first_share: float) -> tuple[
        float, float]:  # fmt: skip
    w = basis.omega_ratio
    kp, kd = kp * w * w, kd * w
    a_lim = basis.accel_limit()
    demand = kp * basis.transfer * first_share
    if math.isfinite(a_lim) and demand > C_PD_ACCEL * a_lim:
        beta2 = C_PD_ACCEL * a_lim / demand
        kp, kd = kp * beta2, kd * math.sqrt(beta2)
    return kp, kd


def design_pd(basis: DesignBasis, given: dict[str, Any] | None = None) -> dict[str, Any]:
    """The PD anti-sway gains (module docstring); ``given`` gains are kept."""
    kp, kd = _linear_gains(basis, _PD.kp, _PD.kd, 1.0)
    designed = {"kp": kp, "kd": kd, "k_theta": _PD.k_theta * basis.gravity_ratio,
                "k_theta_dot": _PD.k_theta_dot * basis.speed_ratio}  # fmt: skip
    return {**designed, **dict(given or {})}


def design_zvd(basis: DesignBasis, given: dict[str, Any] | None = None) -> dict[str, Any]:
    """The ZVD's trolley-loop gains (module docstring; the shaper follows the designed loop's
    sway mode); ``given`` gains are kept."""
    kp, kd = _linear_gains(basis, _ZVD.kp, _ZVD.kd, 0.5)
    return {**{"kp": kp, "kd": kd}, **dict(given or {})}


def design_estimator(basis: DesignBasis) -> tuple[float, float, float]:
    """The roll filter's process noise (variances per sample of φ [rad²], φ̇ [rad²/s²],
    φ̈ [rad²/s⁴]): the lab's, in the crane's time unit 1/ω₀.

    A white-noise intensity on the i-th derivative of the roll has the unit rad²/s^(2i+1),
    so in the time unit 1/ω₀ it scales as ω₀^(2i+1); the per-sample variance is the
    intensity times T_s: q_i = q_i,lab·(ω₀/ω₀,lab)^(2i+1)·(T_s/T_s,lab). Under Froude
    scaling this is the map of `seacrane.study.scaling` (q_i ×λ^(−i)); on a crane whose
    loop keeps the lab's T_s it smooths the roll's rate and acceleration in proportion to
    the slower dynamics (the eq. (4) reference needs h·φ̈, so at h = 35 m an unsmoothed φ̈
    is a noisy force)."""
    w = basis.omega_ratio
    t = basis.sample_period / LAB_SAMPLE_PERIOD
    q0, q1, q2 = _EST.process_noise
    return (q0 * w * t, q1 * w**3 * t, q2 * w**5 * t)


R_FLOOR = 1e-12
"""The least measurement-noise variance a designed filter assumes [rad² or m²] (the
plausibility bound of ``estimator.measurement_noise``): a noise-free channel of a noisy
sensor set still gets a finite r."""
C_FILTER_BANDWIDTH = 5.0
"""A designed filter's bandwidth ω_f at most this multiple of the ship motion's peak
frequency ω_m (the white-jerk filter tracks a sinusoid at ω_m with a relative error of
about (ω_m/ω_f)³ < 1 %; a sea has roll well above its peak, and on the full-scale examples
2.2 and 3.5 cut the force's variation by up to 2.9× but widened the payload band up to 6×,
docs/controllers.md)."""


def filter_bandwidth(process_noise: tuple[float, float, float], measurement_noise: float,
                     sample_period: float) -> float:  # fmt: skip
    """ω_f [rad/s] of a roll filter: the corner of its white-jerk part,
    ω_f = (q₂/(r·T_s²))^(1/6) (q₂ per sample [rad²/s⁴], r [rad²], T_s [s]); the filter
    passes the roll below ω_f and the measurement noise above it falls as (ω_f/ω)³."""
    q2 = process_noise[2]
    return (q2 / (measurement_noise * sample_period * sample_period)) ** (1.0 / 6.0)


def design_noisy_estimator(basis: DesignBasis, noise_std: float,
                           motion_frequency: float | None = None) -> dict[str, Any]:  # fmt: skip
    """A filter tuning for a sensor of white noise σ = ``noise_std`` [rad or m] (the
    `RollKalmanParameters` fields to set: ``measurement_noise``, ``process_noise``,
    ``initial_covariance``).

    * r = max(σ², `R_FLOOR`): the sensor's own variance;
    * the process noise is the white-jerk model's, q = (0, 0, r·T_s²·ω_f⁶) per sample
      (a jerk intensity S_j = q₂/T_s over a noise density S_v = r·T_s has the corner
      ω_f = (S_j/S_v)^(1/6), `filter_bandwidth`), with ω_f the bandwidth of today's
      design (`design_estimator`, the same filter at any r) and at most
      `C_FILTER_BANDWIDTH`·ω_m where the ship motion's peak frequency ω_m [rad/s] is known:
      the noise above the motion's band does not reach the eq. (4) reference h·φ̂̈;
    * P₀ = r·(1, ω_f², ω_f⁴): the start at the filter's own steady-state scale, so that
      the first samples do not fit the noise (with P₀ = 1 and r = 10⁻⁶ rad² they make
      h·φ̂̈ hundreds of m/s²).

    Parameters
    ----------
    basis : DesignBasis
        The crane and T_s.
    noise_std : float
        σ of the sensor's white noise per sample [rad (roll, pitch, yaw) or m], > 0.
    motion_frequency : float, optional
        ω_m [rad/s], > 0; None: unknown (today's bandwidth).
    """
    positive("sensors.noise_std", noise_std, "rad or m")
    r = max(noise_std * noise_std, R_FLOOR)
    ts = basis.sample_period
    today = design_estimator(basis)
    w = filter_bandwidth(today, _EST.measurement_noise, ts)
    if motion_frequency is not None:
        positive("ship motion frequency", motion_frequency, "rad/s")
        w = min(w, C_FILTER_BANDWIDTH * motion_frequency)
    return {"measurement_noise": r, "process_noise": (0.0, 0.0, r * ts * ts * w**6),
            "initial_covariance": (r, r * w * w, r * w**4)}  # fmt: skip


def design_hoist_gain(basis: DesignBasis) -> float:
    """The hoist servo's position gain [1/s]: the lab default 5 1/s·(ω₀/ω₀,lab)."""
    return _HOIST_GAIN_LAB * basis.omega_ratio


def _check() -> None:  # the lab design is the paper's and the defaults, bit for bit
    lab = DesignBasis(LAB_CRANE, LAB_ROPE)
    assert SlidingModeParameters(**design_smc(lab)) == _SMC
    assert Smc3dParameters(**design_smc3d(lab, _SMC)) == Smc3dParameters()
    assert LqrParameters(**design_lqr(lab)) == _LQR
    assert PdParameters(**design_pd(lab)) == _PD
    assert ZvdShaperParameters(**design_zvd(lab)) == _ZVD
