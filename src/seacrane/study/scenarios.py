"""Scenario files (TOML): schema, validation and the built-in scenarios.

A scenario fixes everything about one closed-loop run: the plant crane, the ship motion, the
controller and its nominal model, the estimator, the sensors, the target, the simulation
settings and the seed. ``load_scenario`` accepts a built-in id (``fig5``) or a path to a
TOML file; every problem is reported as one `SeacraneInputError` naming the field, e.g.
``fig5.toml: crane.payload_mass: must be > 0 kg, got -1.0``.

Schema (all keys optional unless marked; units in brackets)::

    id = "my-run"                 # required, 1 to 64 letters, digits, '-', '_'
    title = "..."                 # one line of text, at most 200 characters
    paper = "Fig. 5"              # which figure of the paper it reproduces
    seed = 0                      # integer >= 0
    duration = 20.0               # [s]
    target_payload_y = 0.5        # Y_d [m]
    band_start = 5.0              # window start of the band metrics [s], below duration

    [crane]                       # the plant
    trolley_mass = 4.5            # [kg]
    payload_mass = 1.0            # [kg]
    crane_height = 1.0            # h [m], rail height above the deck
    rope_length = 0.7             # l [m], at most crane_height
    gantry_position = 0.0         # x [m]
    gantry_mass = 0.0             # m_g [kg], the gantry bridge (where the gantry is actuated)
    gravity = 9.81                # [m/s^2]
    position = [0.0, 0.0, 0.0]    # [m] the crane frame's origin from the RAO reference
                                  # point, ship axes (x forward, y to port, z up), each
                                  # within +-500 m; the ship's motion is transferred to it
    yaw_on_deck_deg = 0.0         # [deg] in [-360, 360]: the crane's x axis (gantry) from
                                  # the ship's x axis (0 along, 90 across the ship)

    [ship]
    kind = "harmonic"             # "still" | "harmonic" | "recorded" | "sea"
    roll_amplitude = 0.02         # [rad]  (or roll_amplitude_deg [deg])
    roll_frequency = 1.25         # [rad/s]
    roll_phase = 0.0              # [rad]
    # roll_phase_deg [deg] instead of roll_phase; roll_amplitude_deg instead of roll_amplitude
    # with any heave_*, pitch_*, surge_*, sway_* or yaw_* key: deterministic motion in six
    #   channels, each with *_amplitude (heave, surge, sway [m], at most 30 m; roll, pitch,
    #   yaw [rad] or *_amplitude_deg, at most 0.5 rad), *_frequency [rad/s] (default 1.0)
    #   and *_phase [rad] (or *_phase_deg), e.g. heave_amplitude, heave_frequency,
    #   heave_phase, heave_phase_deg, pitch_amplitude_deg, surge_amplitude, yaw_frequency;
    #   all of them: surge_frequency, surge_phase, surge_phase_deg, sway_amplitude,
    #   sway_frequency, sway_phase, sway_phase_deg, yaw_amplitude, yaw_amplitude_deg,
    #   yaw_phase, yaw_phase_deg (and the same for heave, pitch)
    # kind = "recorded": file = "mru.csv" (relative to the scenario file; an MRU log
    #   time_s, surge_m, sway_m, heave_m, roll_deg, pitch_deg, yaw_deg, or the older
    #   time, heave, roll, pitch in SI), smoothing
    # kind = "sea": a seeded irregular sea through RAOs (seacrane.plant.sea, seacrane.plant.vessel):
    #   spectrum = "jonswap" | "pierson-moskowitz", hs [m], tp [s], gamma,
    #   heading_deg [deg] in [-360, 360] (180 head, 90 beam, 0 following seas),
    #   speed [m/s], n_components, omega_min/omega_max [rad/s], motions = ["roll", ...]
    #   (any of surge, sway, heave, roll, pitch, yaw; all six by default),
    #   model_scale (Froude scale of a model, e.g. 25), and rao_file = "rao.csv" (heave
    #   [m/m], roll and pitch [rad/m], not deg/m), a WAMIT "ship.4" (rao_ulen [m] when no
    #   ship.out beside it; rao_period_kind = "period" | "omega"), an MSS vessel "ship.mat"
    #   (the RAOs at ship.speed) or a Capytaine "ship.nc"; rao_format overrides the
    #   extension (csv, wamit, mss, capytaine); "builtin:fpso-rao.csv" is the MSS FPSO's
    #   table packaged with the built-ins — or
    #   [ship.hull] length, beam, draught [m], block_coefficient, metacentric_height [m],
    #   roll_period [s], roll_damping_ratio, effective_slope_factor (r, IMO),
    #   vertical_centre_of_gravity (KG [m], for the IMO r)

    [controller]                  # see seacrane.control.smc.SlidingModeParameters
    design = "auto"               # "auto" (default): every gain not given here, in
                                  # [controller.lqr|pd|zvd], [controller_3d],
                                  # estimator.process_noise and hoist.gain is designed for
                                  # the nominal crane and its limits (seacrane.control.design),
                                  # the filters from the sensors' noise where the file gives
                                  # none of their values;
                                  # "given": gains not given take the paper's lab defaults
    kind = "auto"                 # "auto" (default): the 3-D FSMC where the run leaves the
                                  # plane (pitch, surge, yaw) and crane.gantry_mass > 0;
                                  # "planar": the planar SMC/FSMC always
    fuzzy = true                  # FSMC (true) or SMC (false)
    k1 = 1.83                     # [1/s]
    k2 = 2.5                      # [m/(s rad)]
    switching_gain = 45.0         # K [m/s^2]
    boundary_layer = 0.3          # epsilon [m/s]
    switching = "sat"             # "sat" | "sign"
    saturation_width = 0.5        # lambda [m/s]
    roll_compensation = true
    base_compensation = true      # follow the base's measured surge, sway and yaw (the
                                  # crane on deck); default: as roll_compensation
    velocity_filter_tau = 0.0     # [s], 0: plain backward differences
    sliding_rate_filter_tau = 0.0 # [s]
    sliding_range = [-0.3, 0.3]   # fuzzy input s [m/s]
    sliding_rate_range = [-2.0, 2.0]  # fuzzy input ds/dt [m/s^2]
    fuzzy_gain_range = [10.0, 40.0]   # fuzzy output kappa [m/s^2]

    user = "my_ctl.py:make"       # a user controller instead of the SMC (docs/controllers.md)

    [controller.nominal]          # the controller's crane model; defaults to [crane]
    rope_length = 0.7

    [controller.lqr]              # the LQR baseline (control.baselines.LqrParameters)
    q_position = 1.0              # [1/m^2]; q_sway [1/rad^2], q_velocity [s^2/m^2],
    r_force = 1e-4                # q_sway_rate [s^2/rad^2], r_force [1/N^2], design,
                                  # feedforward, velocity_filter_tau [s]
    [controller.pd]               # kp [1/s^2], kd [1/s], k_theta, k_theta_dot, feedforward
    [controller.zvd]              # kp, kd, shaped_mode, natural_frequency [rad/s],
                                  # damping_ratio, feedforward, velocity_filter_tau

    [actuator]                    # drive limits (plant.actuator.ActuatorLimits); omit: none
    trolley_speed_max = 4.0       # [m/s]; trolley_accel_max [m/s^2], trolley_jerk_max
    trolley_power_max = 2e6       # [m/s^3], trolley_power_max [W]; gantry_* the same

    [estimator]                   # see seacrane.control.estimation.RollKalmanParameters
    process_noise = [0.1, 20.0, 10000.0]
    measurement_noise = 1.0
    initial_covariance = [1.0, 1.0, 1.0]
    prediction_steps = 1

    [estimator.base]              # the base's surge, sway and yaw filters (the crane on
    measurement_noise = 1.6e-7    # deck): keys as [estimator], variances in m^2 (yaw
                                  # rad^2); default: the roll filter's tuning

    [sensors]
    roll_noise_std = 0.0          # [rad]

    [sensors.mru]                 # optional: the controller's heave, surge, sway and yaw
    highpass_period = 100.0       # are an MRU's readings at the crane: T_hp [s] of its
    translation_noise_std = 0.01  # 2nd-order translation high-pass, noise [m] and
    heading_noise_std = 0.0017    # heading noise [rad]; without: the true motion

    [simulation]
    control_period = 0.01         # T_s [s]
    integrator_step = 0.002       # RK4 step [s], divides T_s
    force_limit = 200.0           # [N]; omit for none
    gantry_force_limit = 2000.0   # [N] on an actuated gantry; omit for none
    initial_trolley_y = 0.0       # [m]
    initial_sway_theta = 0.0      # [rad]
    initial_sway_delta = 0.0      # [rad]

    [criteria]                    # what the runs are judged by: the figures draw the bands,
                                  # run/compare/reproduce print the verdict (study.verdict);
                                  # an absent key: the lab's value scaled to the crane
                                  # (l: controller.nominal.rope_length; lengths x l/0.7 m,
                                  # times and speeds x sqrt(l/0.7 m), angles unchanged)
    payload_band = 0.02           # |Y_p - Y_d| after band_start [m] (0.02 x l/0.7)
    sway_band = 0.01              # |theta| after band_start [rad] (0.01)
    delta_band = 0.01             # |delta| after band_start [rad] (sway_band)
    radius_band = 0.02            # horizontal payload error after band_start [m]
                                  # (payload_band)
    transfer_time = 4.0           # transfer_time_s at most [s] (1.1 x transfer_time_bound_s,
                                  # else 4 x sqrt(l/0.7)); judged where the payload moves
    overshoot = 0.005             # payload_overshoot_m at most [m] (1 % of |Y_d - y(0)|)
    touchdown_velocity = 0.02     # |touchdown_velocity_m_per_s| at most [m/s], a landing's
                                  # (0.02 x sqrt(l/0.7))

    [rig]                         # the simulated test rig (seacrane.plant.rig); omit for ideal
    delay_samples = 1             # computation delay [samples]
    [rig.drive]                   # torque_constant, resistance, pulley_radius, gear_ratio,
    voltage_limit = 24.0          # voltage_limit, viscous_friction, coulomb_friction,
                                  # friction_velocity
    [rig.encoders]                # trolley_resolution [m], rope_angle_resolution [rad]
    [rig.imu]                     # noise_density [rad/sqrt(Hz)], bias [rad], quantisation

    [hoist]                       # a hoist changing the rope length (plant.actuator)
    profile = [[0.0, 0.7], [4.0, 0.9]]  # required: [time [s], rope length [m]] pairs,
                                  # starting at crane.rope_length, at most crane_height
    speed_max = 0.5               # [m/s]
    accel_max = 1.0               # [m/s^2]
    gain = 5.0                    # tracking gain [1/s]
    min_length = 0.1              # [m]
    time_constant = 0.0           # servo lag tau [s], in [0, 10]; 0 for none
    jerk_max = 2.0                # [m/s^3]; omit for none
    power_max = 1e6               # [W] |tension x rope speed|; omit for none

    [landing]                     # a landing spot on a second vessel (needs [hoist])
    target_x = 0.3                # required, X of the spot [m]
    target_y = 0.5                # required, must equal target_payload_y [m]
    height = 0.2                  # required, the spot's mean height [m]
    heave_amplitude = 0.0         # [m]; heave_frequency [rad/s], heave_phase [rad]
    roll_amplitude = 0.0          # [rad] (or roll_amplitude_deg); roll_frequency [rad/s],
                                  # roll_phase [rad]; heave_phase_deg, roll_phase_deg
    roll_lever = 0.0              # the spot's y distance from the vessel's rotation centre
                                  # (its roll axis) [m]
    pitch_amplitude = 0.0         # [rad] (or pitch_amplitude_deg); pitch_frequency [rad/s],
                                  # pitch_phase [rad] (or pitch_phase_deg); yaw_* likewise
    surge_amplitude = 0.0         # [m]; surge_frequency [rad/s], surge_phase [rad] (or
                                  # surge_phase_deg); sway_amplitude, sway_frequency,
                                  # sway_phase, sway_phase_deg likewise; yaw_amplitude [rad]
                                  # (or yaw_amplitude_deg), yaw_frequency, yaw_phase,
                                  # yaw_phase_deg (frequencies default to 1 rad/s)
    lever_x = 0.0                 # the spot's x distance from the rotation centre [m]

    [reference]                   # how the payload is moved (seacrane.control.planner)
    kind = "planned"              # "planned" (default): the minimum-time rest-to-rest move
                                  # with zero residual sway within the drives' limits,
                                  # tracked by every built-in controller; "step": the
                                  # paper's step to the target (every paper scenario)

    [rope]                        # an elastic hoisting wire; omit for the rigid rope
    stiffness = 1.9e8             # required: axial stiffness EA [N] of all falls together;
                                  # the spring rate is EA / l at the paid-out length l
    damping = 0.02                # damping ratio of the axial mode [-], in [0, 1]

    [controller_3d]               # the 3-D FSMC's gantry and hoist channels (control.smc3d)
    k1 = 1.83                     # k1, k2, switching_gain, boundary_layer,
                                  # saturation_width: default the trolley channel's
    target_payload_x = 0.3        # X_d [m] (default: landing.target_x, else gantry_position)
    pitch_compensation = true
    heave_compensation = false
    deck_compensation = false     # follow the [landing] deck
    [controller_3d.pitch_estimator]  # heave_estimator, deck_estimator: keys as [estimator]
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import MISSING, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

from seacrane.control.baselines import LqrParameters, PdParameters, ZvdShaperParameters
from seacrane.control.design import (
    SMC3D_GAIN_KEYS,
    SMC_GAIN_KEYS,
    DesignBasis,
    design_estimator,
    design_hoist_gain,
    design_lqr,
    design_noisy_estimator,
    design_pd,
    design_smc,
    design_smc3d,
    design_zvd,
)
from seacrane.control.estimation import RollKalmanParameters
from seacrane.control.measurement import NominalModel
from seacrane.control.planner import ReferenceSettings
from seacrane.control.smc import SlidingModeParameters
from seacrane.control.smc3d import Smc3dParameters
from seacrane.control.user import split_spec
from seacrane.errors import SeacraneInputError
from seacrane.io import read_input_text
from seacrane.loop.config import (
    CONTROLLER_KINDS,
    CRITERIA_KEYS,
    MAX_ID_LENGTH,
    Criteria,
    Scenario,
    SimulationSettings,
)
from seacrane.loop.simulate import leaves_plane
from seacrane.plant.actuator import ActuatorLimits, HoistParameters
from seacrane.plant.bem import check_plausible, format_from_path
from seacrane.plant.model import CraneParameters, ElasticRope
from seacrane.plant.rig import DriveParameters, EncoderParameters, ImuParameters, RigParameters
from seacrane.plant.sensors import MruParameters, SensorParameters, imu_noise_std
from seacrane.plant.ship import (
    DECK_CHANNELS,
    MAX_ATTITUDE_AMPLITUDE,
    MAX_DECK_POSITION,
    CraneOnDeck,
    HarmonicMotion,
    HarmonicRoll,
    LandingDeck,
    RecordedMotion,
    SelectedMotion,
    ShipMotion,
    StillShip,
)
from seacrane.validation import identifier, in_range, non_negative, positive, shown, text_line

__all__ = [
    "BOUNDS",
    "bounds_markdown",
    "builtin_ids",
    "builtin_data",
    "load_scenario",
    "parse_scenario",
    "scenario_inputs",
]



# ---------------------------------------------------------------------------------------
# Plausibility bounds of the scenario schema

MAX_SCENARIO_BYTES = 2**20
"""The largest scenario TOML file [bytes] (1 MiB; real ones are a few KiB; data such as a
roll record lives in its own file)."""
DEFAULT_BAND_START = 5.0
"""``band_start`` when a scenario file does not give it [s] (the paper's figures)."""
MAX_SEA_ATTITUDE = 0.5
"""Largest significant roll or pitch amplitude (2√m0) of a sea state [rad]."""
MAX_SEA_HEAVE = 30.0
"""Largest significant heave amplitude of a sea state [m]."""

_HARMONIC_CHANNELS = ("heave", "roll", "pitch", "surge", "sway", "yaw")
"""The channels of ``kind = "harmonic"`` (`seacrane.plant.ship.HarmonicMotion`)."""
_MASS = (1e-3, 1e6, "kg")
_LENGTH = (1e-2, 200.0, "m")
_POSITION = (-1e3, 1e3, "m")
_GAIN = (1e-6, 1e4)
BOUNDS: dict[str, tuple[float, float, str]] = {
    "duration": (1e-3, 1e6, "s"),
    "target_payload_y": _POSITION,
    "band_start": (0.0, 1e6, "s"),
    "criteria.payload_band": (1e-6, 100.0, "m"),
    "criteria.sway_band": (1e-6, 1.5, "rad"),
    "criteria.delta_band": (1e-6, 1.5, "rad"),
    "criteria.radius_band": (1e-6, 100.0, "m"),
    "criteria.transfer_time": (1e-3, 1e6, "s"),
    "criteria.overshoot": (0.0, 100.0, "m"),
    "criteria.touchdown_velocity": (1e-6, 100.0, "m/s"),
    "crane.trolley_mass": _MASS,
    "crane.payload_mass": _MASS,
    "crane.gantry_mass": (0.0, 1e7, "kg"),
    "crane.crane_height": _LENGTH,
    "crane.rope_length": _LENGTH,
    "crane.gravity": (1.0, 30.0, "m/s^2"),
    "crane.gantry_position": _POSITION,
    "controller.nominal.trolley_mass": _MASS,
    "controller.nominal.payload_mass": _MASS,
    "controller.nominal.gantry_mass": (0.0, 1e7, "kg"),
    "controller.nominal.crane_height": _LENGTH,
    "controller.nominal.rope_length": _LENGTH,
    "controller.nominal.gravity": (1.0, 30.0, "m/s^2"),
    "controller.k1": (*_GAIN, "1/s"),
    "controller.k2": (*_GAIN, "m/(s rad)"),
    "controller.switching_gain": (1e-6, 1e6, "m/s^2"),
    "controller.boundary_layer": (1e-9, 1e3, "m/s"),
    "controller.saturation_width": (1e-9, 1e3, "m/s"),
    "controller.velocity_filter_tau": (0.0, 1e3, "s"),
    "controller.sliding_rate_filter_tau": (0.0, 1e3, "s"),
    "controller.lqr.q_position": (1e-12, 1e12, "1/m^2"),
    "controller.lqr.q_sway": (0.0, 1e12, "1/rad^2"),
    "controller.lqr.q_velocity": (0.0, 1e12, "s^2/m^2"),
    "controller.lqr.q_sway_rate": (0.0, 1e12, "s^2/rad^2"),
    "controller.lqr.r_force": (1e-30, 1e6, "1/N^2"),
    "controller.lqr.velocity_filter_tau": (0.0, 1e3, "s"),
    "controller.pd.kp": (1e-9, 1e6, "1/s^2"),
    "controller.pd.kd": (1e-9, 1e6, "1/s"),
    "controller.pd.k_theta": (-1e6, 1e6, "m/(s^2 rad)"),
    "controller.pd.k_theta_dot": (-1e6, 1e6, "m/(s rad)"),
    "controller.pd.velocity_filter_tau": (0.0, 1e3, "s"),
    "controller.zvd.kp": (1e-9, 1e6, "1/s^2"),
    "controller.zvd.kd": (1e-9, 1e6, "1/s"),
    "controller.zvd.natural_frequency": (1e-6, 1e3, "rad/s"),
    "controller.zvd.velocity_filter_tau": (0.0, 1e3, "s"),
    "actuator.trolley_speed_max": (1e-6, 100.0, "m/s"),
    "actuator.trolley_accel_max": (1e-6, 1e3, "m/s^2"),
    "actuator.trolley_jerk_max": (1e-6, 1e6, "m/s^3"),
    "actuator.trolley_power_max": (1e-6, 1e9, "W"),
    "actuator.gantry_speed_max": (1e-6, 100.0, "m/s"),
    "actuator.gantry_accel_max": (1e-6, 1e3, "m/s^2"),
    "actuator.gantry_jerk_max": (1e-6, 1e6, "m/s^3"),
    "actuator.gantry_power_max": (1e-6, 1e9, "W"),
    "controller_3d.k1": (*_GAIN, "1/s"),
    "controller_3d.k2": (*_GAIN, "m/(s rad)"),
    "controller_3d.switching_gain": (1e-6, 1e6, "m/s^2"),
    "controller_3d.boundary_layer": (1e-9, 1e3, "m/s"),
    "controller_3d.saturation_width": (1e-9, 1e3, "m/s"),
    "controller_3d.target_payload_x": _POSITION,
    "estimator.measurement_noise": (1e-12, 1e12, "rad^2 (as the filter's units)"),
    "estimator.prediction_steps": (0.0, 1000.0, "samples"),
    "sensors.roll_noise_std": (0.0, 1.0, "rad"),
    "sensors.mru.highpass_period": (0.1, 1e4, "s"),
    "sensors.mru.translation_noise_std": (0.0, 10.0, "m"),
    "sensors.mru.heading_noise_std": (0.0, 0.5, "rad"),
    "simulation.control_period": (1e-5, 10.0, "s"),
    "simulation.integrator_step": (1e-6, 10.0, "s"),
    "simulation.force_limit": (1e-6, 1e9, "N"),
    "simulation.gantry_force_limit": (1e-6, 1e9, "N"),
    "simulation.initial_trolley_y": _POSITION,
    "ship.heave_amplitude": (0.0, 30.0, "m"),
    "ship.roll_amplitude": (0.0, 0.5, "rad"),
    "ship.roll_amplitude_deg": (0.0, 28.6, "deg"),
    "ship.pitch_amplitude": (0.0, 0.5, "rad"),
    "ship.pitch_amplitude_deg": (0.0, 28.6, "deg"),
    "ship.heave_frequency": (1e-3, 100.0, "rad/s"),
    "ship.roll_frequency": (1e-3, 100.0, "rad/s"),
    "ship.pitch_frequency": (1e-3, 100.0, "rad/s"),
    "ship.surge_amplitude": (0.0, 30.0, "m"),
    "ship.sway_amplitude": (0.0, 30.0, "m"),
    "ship.yaw_amplitude": (0.0, 0.5, "rad"),
    "ship.yaw_amplitude_deg": (0.0, 28.6, "deg"),
    "ship.surge_frequency": (1e-3, 100.0, "rad/s"),
    "ship.sway_frequency": (1e-3, 100.0, "rad/s"),
    "ship.yaw_frequency": (1e-3, 100.0, "rad/s"),
    "crane.position": (-500.0, 500.0, "m (each of x, y, z)"),
    "crane.yaw_on_deck_deg": (-360.0, 360.0, "deg"),
    "ship.hs": (1e-3, 30.0, "m"),
    "ship.tp": (1.0, 40.0, "s"),
    "ship.gamma": (1.0, 10.0, "1"),
    "ship.rao_ulen": (1e-3, 1e4, "m"),
    "ship.speed": (0.0, 30.0, "m/s"),
    "ship.n_components": (10.0, 5000.0, "1"),
    "ship.omega_min": (1e-3, 100.0, "rad/s"),
    "ship.omega_max": (1e-3, 100.0, "rad/s"),
    "ship.model_scale": (1.0, 1000.0, "1"),
    "ship.smoothing": (0.0, 1e6, "1"),
    "ship.hull.length": (1.0, 600.0, "m"),
    "ship.hull.beam": (0.5, 150.0, "m"),
    "ship.hull.draught": (0.1, 50.0, "m"),
    "ship.hull.block_coefficient": (0.1, 1.0, "1"),
    "ship.hull.metacentric_height": (1e-3, 50.0, "m"),
    "hoist.speed_max": (1e-6, 10.0, "m/s"),
    "hoist.accel_max": (1e-6, 100.0, "m/s^2"),
    "hoist.gain": (1e-6, 1e4, "1/s"),
    "hoist.min_length": (1e-3, 200.0, "m"),
    "hoist.time_constant": (0.0, 10.0, "s"),
    "hoist.jerk_max": (1e-6, 1e6, "m/s^3"),
    "hoist.power_max": (1e-6, 1e9, "W"),
    "landing.target_x": _POSITION,
    "landing.target_y": _POSITION,
    "landing.height": (-200.0, 200.0, "m"),
    "landing.heave_amplitude": (0.0, 30.0, "m"),
    "landing.heave_frequency": (1e-3, 100.0, "rad/s"),
    "landing.roll_amplitude": (0.0, 0.5, "rad"),
    "landing.roll_amplitude_deg": (0.0, 28.6, "deg"),
    "landing.roll_frequency": (1e-3, 100.0, "rad/s"),
    "landing.roll_lever": (-1e3, 1e3, "m"),
    "landing.pitch_amplitude": (0.0, 0.5, "rad"),
    "landing.pitch_amplitude_deg": (0.0, 28.6, "deg"),
    "landing.pitch_frequency": (1e-3, 100.0, "rad/s"),
    "landing.surge_amplitude": (0.0, 30.0, "m"),
    "landing.surge_frequency": (1e-3, 100.0, "rad/s"),
    "landing.sway_amplitude": (0.0, 30.0, "m"),
    "landing.sway_frequency": (1e-3, 100.0, "rad/s"),
    "landing.yaw_amplitude": (0.0, 0.5, "rad"),
    "landing.yaw_amplitude_deg": (0.0, 28.6, "deg"),
    "landing.yaw_frequency": (1e-3, 100.0, "rad/s"),
    "landing.lever_x": (-1e3, 1e3, "m"),
    "ship.heading_deg": (-360.0, 360.0, "deg"),
    **{f"{where}.{channel}_phase": (-100.0, 100.0, "rad") for where, channels in
       (("ship", _HARMONIC_CHANNELS), ("landing", DECK_CHANNELS))
       for channel in channels},
    **{f"{where}.{channel}_phase_deg": (-7200.0, 7200.0, "deg") for where, channels in
       (("ship", _HARMONIC_CHANNELS), ("landing", DECK_CHANNELS))
       for channel in channels},
    "simulation.initial_sway_theta": (-1.2, 1.2, "rad"),
    "simulation.initial_sway_delta": (-1.2, 1.2, "rad"),
    "estimator.process_noise": (1e-12, 1e12, "variance per sample (each of the 3)"),
    "estimator.initial_covariance": (0.0, 1e12, "variance (each of the 3)"),
    **{f"{e}.{k}": bounds for e in ("controller_3d.pitch_estimator",
                                    "controller_3d.heave_estimator",
                                    "controller_3d.deck_estimator", "estimator.base")
       for k, bounds in (("measurement_noise", (1e-12, 1e12, "as the filter's units")),
                         ("prediction_steps", (0.0, 1000.0, "samples")),
                         ("process_noise", (1e-12, 1e12, "variance per sample (each)")),
                         ("initial_covariance", (0.0, 1e12, "variance (each)")))},
    "controller.sliding_range": (-1e3, 1e3, "m/s (each end)"),
    "controller.sliding_rate_range": (-1e4, 1e4, "m/s^2 (each end)"),
    "controller.fuzzy_gain_range": (1e-6, 1e6, "m/s^2 (each end)"),
    "rig.drive.torque_constant": (1e-6, 1e3, "N m/A"),
    "rig.drive.resistance": (1e-6, 1e3, "ohm"),
    "rig.drive.pulley_radius": (1e-4, 10.0, "m"),
    "rig.drive.gear_ratio": (1e-3, 1e4, "1"),
    "rig.drive.voltage_limit": (1e-3, 1e5, "V"),
    "rig.drive.viscous_friction": (0.0, 1e6, "N s/m"),
    "rig.drive.coulomb_friction": (0.0, 1e6, "N"),
    "rig.drive.friction_velocity": (1e-9, 10.0, "m/s"),
    "rig.encoders.trolley_resolution": (0.0, 0.1, "m"),
    "rig.encoders.rope_angle_resolution": (0.0, 0.1, "rad"),
    "rig.imu.noise_density": (0.0, 1.0, "rad/sqrt(Hz)"),
    "rig.imu.bias": (-0.1, 0.1, "rad"),
    "rig.imu.quantisation": (0.0, 0.1, "rad"),
    "rope.stiffness": (1.0, 1e11, "N"),
    "rope.damping": (0.0, 1.0, "1"),
}
"""Plausibility bounds of the scenario schema: path → (lowest, highest, unit), inclusive.
They are far wider than any crane (a 1:25 model to an ultra-large STS crane on any ship)
but exclude numbers that make no physical sense (a 1e300 kg trolley, a 1e6 m rope, a
1e6 s peak period, a 1:1e-6 model scale); a value outside gives one line naming the path
and the range. Fields whose own checks are tighter keep them. `docs/inputs.md` lists them
(`bounds_markdown`, a test keeps the two equal)."""


def bounds_markdown() -> str:
    """The `BOUNDS` table in Markdown (docs/inputs.md)."""
    lines = ["| field | lowest | highest | unit |", "|---|---|---|---|"]
    lines += [f"| `{path}` | {lo:g} | {hi:g} | {unit} |"
              for path, (lo, hi, unit) in BOUNDS.items()]  # fmt: skip
    return "\n".join(lines) + "\n"


def _check_bounds(data: dict[str, Any]) -> None:
    """Every number of ``data`` (a scenario TOML dict) within its `BOUNDS` entry."""
    for path, (lo, hi, unit) in BOUNDS.items():
        node: Any = data
        for part in path.split("."):
            node = node.get(part) if isinstance(node, dict) else None
            if node is None:
                break
        values = node if isinstance(node, list) else [node]
        for i, v in enumerate(values):
            if v is None or isinstance(v, bool) or not isinstance(v, int | float):
                continue  # absent, or the wrong type: the section's own check names it
            where = f"{path}[{i}]" if isinstance(node, list) else path
            if not math.isfinite(v):
                raise SeacraneInputError(f"{where}: must be a finite number [{unit}], got "
                                         f"{v!r}")  # fmt: skip
            if not lo <= v <= hi:
                raise SeacraneInputError(f"{where}: must be in [{lo:g}, {hi:g}] {unit} "
                                         f"(plausibility bound, docs/inputs.md), got {v!r}")


# ---------------------------------------------------------------------------------------
# TOML parsing

_TOP_KEYS = {"id", "title", "paper", "seed", "duration", "target_payload_y", "band_start"}
_SECTIONS = {"crane", "ship", "controller", "estimator", "sensors", "simulation", "rig",
             "hoist", "controller_3d", "landing", "criteria", "actuator", "rope",
             "reference"}
_RIG_PARTS = {"drive": DriveParameters, "encoders": EncoderParameters, "imu": ImuParameters}
_CRANE_KEYS = {f.name for f in fields(CraneParameters)} | {"rope_length"}
_DECK_KEYS = {"position", "yaw_on_deck_deg"}
"""``[crane]`` keys of the crane's place on deck (`CraneOnDeck`), not of the crane itself."""
_SHIP_KEYS = {
    "still": {"kind"},
    "harmonic": {"kind"} | {
        f"{channel}_{key}"
        for channel in _HARMONIC_CHANNELS
        for key in ("amplitude", "frequency", "phase", "phase_deg")
    } | {"roll_amplitude_deg", "pitch_amplitude_deg", "yaw_amplitude_deg"},
    "recorded": {"kind", "file", "smoothing"},
    "sea": {
        "kind", "spectrum", "hs", "tp", "gamma", "heading_deg", "speed", "n_components",
        "omega_min", "omega_max", "motions", "model_scale", "rao_file", "hull", "rao_format",
        "rao_ulen", "rao_period_kind",
    },
}
_BASELINES = {"lqr": LqrParameters, "pd": PdParameters, "zvd": ZvdShaperParameters}
"""The baselines' sub-tables of ``[controller]`` (``roll_compensation`` and
``base_compensation`` follow ``controller``'s)."""
_BASELINE_DESIGNS = {"lqr": design_lqr, "pd": design_pd, "zvd": design_zvd}
"""The rule of each baseline (`seacrane.control.design`)."""
_BASELINE_TEXT = {"design", "feedforward", "shaped_mode"}
_DESIGN_MODES = ("auto", "given")
_CONTROLLER_KEYS = ({f.name for f in fields(SlidingModeParameters)}
                    | {"nominal", "user", "design", "kind"} | set(_BASELINES))
_ACTUATOR_KEYS = {f.name for f in fields(ActuatorLimits)}
_HOIST_KEYS = {f.name for f in fields(HoistParameters)}
_LANDING_KEYS = ({f.name for f in fields(LandingDeck)}
                 | {f"{c}_phase_deg" for c in DECK_CHANNELS}
                 | {f"{a}_amplitude_deg" for a in ("roll", "pitch", "yaw")})
_CONTROLLER_3D_KEYS = {f.name for f in fields(Smc3dParameters)}
_ROPE_KEYS = {f.name for f in fields(ElasticRope)}
_ESTIMATOR_KEYS = {f.name for f in fields(RollKalmanParameters)} - {"sample_period", "base"}
_SENSOR_KEYS = {f.name for f in fields(SensorParameters)}
_MRU_KEYS = {"highpass_period", "translation_noise_std", "heading_noise_std"}
"""``[sensors.mru]``: the MRU's translation filter and noise (its attitude channels are the
roll and pitch sensors', its outputs are at the crane)."""
_SIM_KEYS = {f.name for f in fields(SimulationSettings)} - {"duration"}

_CRANE_DEFAULTS = {
    "trolley_mass": 4.5,
    "payload_mass": 1.0,
    "crane_height": 1.0,
    "rope_length": 0.7,
}


def _check_keys(section: str, table: Any, allowed: set[str]) -> dict[str, Any]:
    where = f"{section}: " if section else ""
    if not isinstance(table, dict):
        raise SeacraneInputError(f"{section or 'scenario'}: must be a table, got {shown(table)}")
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(key, sorted(allowed), n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise SeacraneInputError(
                f"{where}unknown key {shown(key)}{hint}; allowed: {', '.join(sorted(allowed))}"
            )
    return table


def _typed(name: str, value: Any, kind: type) -> Any:
    if kind is bool:
        if not isinstance(value, bool):
            raise SeacraneInputError(f"{name}: must be true or false, got {shown(value)}")
        return value
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise SeacraneInputError(f"{name}: must be a number, got {shown(value)}")
        return float(value)
    if kind is str:
        if not isinstance(value, str):
            raise SeacraneInputError(f"{name}: must be a string, got {shown(value)}")
        return value
    return value


def _float_table(section: str, table: dict[str, Any], skip: set[str] = frozenset()) -> dict:
    return {
        k: (_typed(f"{section}.{k}", v, float) if k not in skip else v) for k, v in table.items()
    }


def _build_crane(section: str, table: dict[str, Any], base: dict[str, Any]) -> tuple:
    _check_keys(section, table, _CRANE_KEYS | (_DECK_KEYS if section == "crane" else set()))
    merged = {**base, **_float_table(section, table)}
    rope = merged.pop("rope_length")
    positive(f"{section}.rope_length", rope, "m")
    try:
        crane = CraneParameters(**merged)
    except SeacraneInputError as exc:
        raise SeacraneInputError(str(exc).replace("crane.", f"{section}.", 1)) from None
    return crane, rope, {**merged, "rope_length": rope}


def _build_sea(table: dict[str, Any], folder: Path | None, seed: int) -> ShipMotion:
    from seacrane.plant.sea import JonswapSpectrum, PiersonMoskowitzSpectrum
    from seacrane.plant.ship import ScaledMotion
    from seacrane.plant.vessel import ParametricHull, RaoTable, WaveInducedMotion
    from seacrane.seeding import random_streams

    kind = _typed("ship.spectrum", table.get("spectrum", "jonswap"), str)
    hs = _typed("ship.hs", table.get("hs", 2.0), float)
    tp = _typed("ship.tp", table.get("tp", 10.0), float)
    if kind == "jonswap":
        gamma = table.get("gamma")
        spectrum = JonswapSpectrum(
            hs=hs, tp=tp, gamma=None if gamma is None else _typed("ship.gamma", gamma, float)
        )
    elif kind == "pierson-moskowitz":
        if "gamma" in table:
            raise SeacraneInputError("ship.gamma: only for spectrum = 'jonswap' (the "
                                     "Pierson-Moskowitz spectrum has no peak enhancement)")
        spectrum = PiersonMoskowitzSpectrum(hs=hs, tp=tp)
    else:
        raise SeacraneInputError(
            f"ship.spectrum: must be 'jonswap' or 'pierson-moskowitz', got {kind!r}"
        )
    speed = _typed("ship.speed", table.get("speed", 0.0), float)
    if ("rao_file" in table) == ("hull" in table):
        raise SeacraneInputError(
            "ship: give exactly one of rao_file (an RAO table CSV) or [ship.hull] "
            "(main dimensions of the parametric hull)"
        )
    if "rao_file" in table:
        path = _builtin_or_path(_typed("ship.rao_file", table["rao_file"], str), folder,
                                "ship.rao_file")  # fmt: skip
        options = {key: _typed(f"ship.rao_{key}", table[f"rao_{key}"], kind)
                   for key, kind in (("format", str), ("ulen", float), ("period_kind", str))
                   if f"rao_{key}" in table}  # fmt: skip
        try:
            fmt = format_from_path(path, options.pop("format", None), "ship.rao_file")
            rao: Any = RaoTable.from_file(path, fmt, speed=speed if fmt == "mss" else None,
                                          check=False, field="ship.rao_file",
                                          **options)  # fmt: skip
            check_plausible(rao.omega, rao.heading, dict(rao.values),
                            repr(table["rao_file"]), "ship.rao_file",
                            "ship.rao_ulen")  # fmt: skip
        except SeacraneInputError as exc:  # the reader's option names → the scenario's
            text = str(exc)
            for api, schema in (("rao.ulen", "ship.rao_ulen"), ("rao.format", "ship.rao_format"),
                                ("rao.period_kind", "ship.rao_period_kind"),
                                ("rao.speed", "ship.speed")):  # fmt: skip
                text = text.replace(api, schema, 1) if text.startswith(api) else text
            raise SeacraneInputError(text) from None
    else:
        hull_keys = {f.name for f in fields(ParametricHull) if f.init} - {"speed", "gravity"}
        hull = _check_keys("ship.hull", table["hull"], hull_keys)
        required = {f.name for f in fields(ParametricHull) if f.init and f.default is MISSING
                    and f.default_factory is MISSING} - {"speed", "gravity"}  # fmt: skip
        missing = sorted(required - set(hull))
        if missing:
            raise SeacraneInputError(f"ship.hull.{missing[0]}: required (the hull needs "
                                     f"{', '.join(sorted(required))})")
        rao = ParametricHull(speed=speed, **_float_table("ship.hull", hull))
    n = table.get("n_components", 200)
    if isinstance(n, bool) or not isinstance(n, int) or not 10 <= n <= 5000:
        raise SeacraneInputError(f"ship.n_components: must be an integer in [10, 5000], got {n!r}")
    optional = {k: _typed(f"ship.{k}", table[k], float) for k in ("omega_min", "omega_max")
                if k in table}
    try:
        motion: ShipMotion = WaveInducedMotion(
            spectrum=spectrum,
            rao=rao,
            heading=_typed("ship.heading_deg", table.get("heading_deg", 90.0), float),
            speed=speed,
            n_components=n,
            rng=random_streams(seed)["waves"],
            **optional,
        )
    except SeacraneInputError as exc:  # the API names its fields waves.*: the file's are ship.*
        raise SeacraneInputError(str(exc).replace("waves.", "ship.")) from None
    for dof, limit, unit in (("roll", MAX_SEA_ATTITUDE, "rad"), ("pitch", MAX_SEA_ATTITUDE,
                                                                   "rad"),
                             ("heave", MAX_SEA_HEAVE, "m")):  # fmt: skip
        amplitude = motion.significant_amplitude(dof)
        if not amplitude <= limit and "rao_file" in table:
            per = "rad/m, not deg/m (a table in deg/m reads 57.3 times too large)" if (
                dof != "heave") else "m/m"
            raise SeacraneInputError(
                f"ship.rao_file: {table['rao_file']!r} gives a significant {dof} amplitude of "
                f"{amplitude:.3g} {unit} in this sea (more than {limit:g} {unit}: no ship "
                f"works, or floats, there); its {dof} RAO must be in {per}; else check "
                f"ship.hs and ship.tp")
        if not amplitude <= limit:
            raise SeacraneInputError(
                f"ship: hs, tp and the hull give a significant {dof} amplitude of "
                f"{amplitude:.3g} {unit} (more than {limit:g} {unit}: no ship works, or "
                f"floats, there); check ship.hs, ship.tp and ship.hull"
            )
    if "motions" in table:
        keep = table["motions"]
        if not isinstance(keep, list) or len(set(map(str, keep))) != len(keep):
            raise SeacraneInputError(f"ship.motions: must be a list of distinct names, got "
                                     f"{shown(keep)}")
        motion = SelectedMotion(motion, tuple(str(k) for k in keep))
    if "model_scale" in table:
        scale = positive("ship.model_scale", _typed("ship.model_scale", table["model_scale"],
                                                     float))
        motion = ScaledMotion(motion, 1.0 / scale)
    return motion


BUILTIN_PREFIX = "builtin:"
"""A file name ``builtin:<name>`` is the file ``<name>`` packaged with the built-in scenarios
(``fpso-deck``'s RAO table ``builtin:fpso-rao.csv``): read wherever the scenario is."""


def _builtin_or_path(name: str, folder: Path | None, field: str) -> Path:
    """The file a scenario names: ``builtin:<name>`` (`BUILTIN_PREFIX`), else the path,
    relative to ``folder`` when it has one."""
    if name.startswith(BUILTIN_PREFIX):
        base = name[len(BUILTIN_PREFIX):]
        if not base or "/" in base or "\\" in base or base.startswith("."):
            raise SeacraneInputError(f"{field}: {name!r}: a built-in file is a plain file name "
                                     f"after {BUILTIN_PREFIX!r}")  # fmt: skip
        return Path(str(resources.files("seacrane") / "builtin_scenarios" / base))
    path = Path(name)
    return folder / path if not path.is_absolute() and folder is not None else path


def _angle(table: dict[str, Any], key: str, default: float, limit: float | None = None
           ) -> float:  # fmt: skip
    """``key`` [rad] or ``key_deg`` [deg] of a table (not both), checked against
    [0, ``limit``] [rad] in the unit the file uses when ``limit`` is given."""
    if key in table and f"{key}_deg" in table:
        raise SeacraneInputError(f"ship: give {key} or {key}_deg, not both")
    if f"{key}_deg" in table:
        value = _typed(f"ship.{key}_deg", table[f"{key}_deg"], float)
        if limit is not None:
            in_range(f"ship.{key}_deg", value, 0.0, math.degrees(limit), "deg")
        return math.radians(value)
    value = float(_typed(f"ship.{key}", table.get(key, default), float))
    if limit is not None:
        in_range(f"ship.{key}", value, 0.0, limit, "rad")
    return value


def _build_harmonic(table: dict[str, Any]) -> ShipMotion:
    """``kind = "harmonic"``: the paper's roll (`HarmonicRoll`, roll keys only) or any of
    the six channels (`HarmonicMotion`)."""
    if not any(k.startswith(("heave_", "pitch_", "surge_", "sway_", "yaw_")) for k in table):
        return HarmonicRoll(amplitude=_angle(table, "roll_amplitude", 0.02),
                            frequency=_typed("ship.roll_frequency",
                                             table.get("roll_frequency", 1.25), float),
                            phase=_angle(table, "roll_phase", 0.0))  # fmt: skip
    values: dict[str, float] = {}
    for channel in _HARMONIC_CHANNELS:
        if channel in ("heave", "surge", "sway"):
            values[f"{channel}_amplitude"] = _typed(f"ship.{channel}_amplitude",
                                                    table.get(f"{channel}_amplitude", 0.0),
                                                    float)  # fmt: skip
        else:
            values[f"{channel}_amplitude"] = _angle(table, f"{channel}_amplitude", 0.0,
                                                    MAX_ATTITUDE_AMPLITUDE)  # fmt: skip
        values[f"{channel}_frequency"] = _typed(f"ship.{channel}_frequency",
                                                table.get(f"{channel}_frequency", 1.0), float)
        values[f"{channel}_phase"] = _angle(table, f"{channel}_phase", 0.0)
    return HarmonicMotion(**values)


def _build_ship(table: Any, folder: Path | None, seed: int = 0) -> ShipMotion:
    if not isinstance(table, dict):
        raise SeacraneInputError(f"ship: must be a table, got {shown(table)}")
    kind = table.get("kind", "still")
    if not isinstance(kind, str) or kind not in _SHIP_KEYS:
        raise SeacraneInputError(
            f"ship.kind: must be one of {', '.join(map(repr, _SHIP_KEYS))}, got {shown(kind)}"
        )
    _check_keys("ship", table, _SHIP_KEYS[kind])
    if kind == "still":
        return StillShip()
    if kind == "sea":
        return _build_sea(table, folder, seed)
    if kind == "harmonic":
        return _build_harmonic(table)
    if "file" not in table:
        raise SeacraneInputError("ship.file: required for kind = 'recorded' (a CSV path)")
    path = Path(_typed("ship.file", table["file"], str))
    if not path.is_absolute() and folder is not None:
        path = folder / path
    smoothing = table.get("smoothing")
    if smoothing is not None:
        smoothing = non_negative("ship.smoothing", _typed("ship.smoothing", smoothing, float))
    return RecordedMotion.from_csv(path, smoothing=smoothing)


def _build_hoist(table: Any) -> HoistParameters:
    """``[hoist]``: profile = [[t, l], ...] [s, m], speed_max [m/s], accel_max [m/s²],
    gain [1/s], min_length [m]."""
    table = _check_keys("hoist", table, _HOIST_KEYS)
    if "profile" not in table:
        raise SeacraneInputError("hoist.profile: required (a list of [time, length] pairs)")
    kwargs: dict[str, Any] = {k: _typed(f"hoist.{k}", v, float)
                              for k, v in table.items() if k != "profile"}  # fmt: skip
    profile = table["profile"]
    if isinstance(profile, list):
        for i, point in enumerate(profile):
            if isinstance(point, list):
                for j, v in enumerate(point):
                    _typed(f"hoist.profile[{i}][{j}]", v, float)  # numbers, not "0.9"
    return HoistParameters(profile=profile, **kwargs)


def _build_landing(table: Any) -> LandingDeck:
    """``[landing]``: the landing spot (`LandingDeck`); phases also in degrees."""
    table = _check_keys("landing", table, _LANDING_KEYS)
    values: dict[str, float] = {}
    for key, value in table.items():
        if key.endswith("_deg"):
            base = key[: -len("_deg")]
            if base in table:
                raise SeacraneInputError(f"landing: give {base} or {key}, not both")
            values[base] = math.radians(_typed(f"landing.{key}", value, float))
        else:
            values[key] = _typed(f"landing.{key}", value, float)
    for req in ("target_x", "target_y", "height"):
        if req not in values:
            raise SeacraneInputError(f"landing.{req}: required [m]")
    return LandingDeck(**values)


def _build_rope(table: Any) -> ElasticRope:
    """``[rope]``: stiffness = EA [N] (required), damping = ζ [-] (`ElasticRope`)."""
    table = _check_keys("rope", table, _ROPE_KEYS)
    if "stiffness" not in table:
        raise SeacraneInputError("rope.stiffness: required, the axial stiffness EA [N] of the "
                                 "wire (omit [rope] for a rigid rope)")
    return ElasticRope(**_float_table("rope", table))


def _nested_estimator(name: str, value: Any, sample_period: float) -> RollKalmanParameters:
    """A filter tuning in a table of its own (``[controller_3d.pitch_estimator]``,
    ``[estimator.base]``): the keys of ``[estimator]``, its errors naming ``name``."""
    est = _check_keys(name, value, _ESTIMATOR_KEYS)
    est_kwargs: dict[str, Any] = {"sample_period": sample_period}
    for k, v in est.items():
        if k == "prediction_steps":
            if isinstance(v, bool) or not isinstance(v, int):
                raise SeacraneInputError(f"{name}.{k}: must be an integer >= 0, got {v!r}")
            est_kwargs[k] = v
        elif k in {"process_noise", "initial_covariance"}:
            if not isinstance(v, list):
                raise SeacraneInputError(f"{name}.{k}: must be a list of 3 variances, "
                                         f"got {v!r}")  # fmt: skip
            est_kwargs[k] = tuple(_typed(f"{name}.{k}[{i}]", x, float) for i, x in enumerate(v))
        else:
            est_kwargs[k] = _typed(f"{name}.{k}", v, float)
    try:
        return RollKalmanParameters(**est_kwargs)
    except SeacraneInputError as exc:  # name the nested section, not [estimator]
        raise SeacraneInputError(str(exc).replace("estimator.", f"{name}.", 1)) from None


def _build_controller_3d(table: Any, sample_period: float) -> Smc3dParameters:
    """``[controller_3d]``: the 3-D FSMC's gantry and hoist channels."""
    table = _check_keys("controller_3d", table, _CONTROLLER_3D_KEYS)
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        name = f"controller_3d.{key}"
        if key in {"pitch_compensation", "heave_compensation", "deck_compensation"}:
            kwargs[key] = _typed(name, value, bool)
        elif key in {"pitch_estimator", "heave_estimator", "deck_estimator"}:
            kwargs[key] = _nested_estimator(name, value, sample_period)
        else:
            kwargs[key] = _typed(name, value, float)
    return Smc3dParameters(**kwargs)


def parse_scenario(data: dict[str, Any], *, folder: Path | None = None) -> Scenario:
    """Build a validated `Scenario` from a parsed TOML document.

    Parameters
    ----------
    data : dict
        The TOML document as a dict.
    folder : Path, optional
        Folder that relative file names (a roll record) are resolved against.
    """
    _check_keys("", data, _TOP_KEYS | _SECTIONS)
    if "id" not in data:
        raise SeacraneInputError("id: required (a short name for the scenario)")
    identifier("id", data["id"], MAX_ID_LENGTH)  # the names and texts before any work
    for key in ("title", "paper"):
        text_line(key, data.get(key, ""))
    _check_bounds(data)
    crane_data = data.get("crane", {})
    deck: dict[str, Any] = {}
    if isinstance(crane_data, dict):
        deck = {k: v for k, v in crane_data.items() if k in _DECK_KEYS}
        crane_data = {k: v for k, v in crane_data.items() if k not in _DECK_KEYS}
    crane, rope, crane_table = _build_crane("crane", crane_data, dict(_CRANE_DEFAULTS))
    position, yaw_on_deck = _deck_place(deck)
    seed = data.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SeacraneInputError(f"seed: must be an integer >= 0, got {seed!r}")
    ship = _build_ship(data.get("ship", {}), folder, seed)
    if position != (0.0, 0.0, 0.0) or yaw_on_deck != 0.0:  # the defaults keep the motion
        if isinstance(ship, RecordedMotion) and not ship.covers(_duration(data)):
            raise SeacraneInputError(
                f"ship.file: the record spans [{ship.time[0]:g}, {ship.time[-1]:g}] s but "
                f"the run needs [0, {_duration(data):g}] s (record too short)")
        ship = CraneOnDeck(ship, position, yaw_on_deck)

    ctl_table = dict(_check_keys("controller", data.get("controller", {}), _CONTROLLER_KEYS))
    design = _design_mode(ctl_table.pop("design", "auto"))
    kind = _controller_kind(ctl_table.pop("kind", "auto"))
    baseline_given = {key: _baseline_kwargs(key, ctl_table.pop(key, {})) for key in _BASELINES}
    nominal_table = ctl_table.pop("nominal", {})
    user = ctl_table.pop("user", None)
    if user is not None:
        path, name = split_spec(_typed("controller.user", user, str), "controller.user")
        if not path.is_absolute() and folder is not None:
            path = folder / path
        if not path.is_file():
            raise SeacraneInputError(f"controller.user: no such file {str(path)!r}")
        user = f"{path.resolve()}:{name}"
    nominal_crane, nominal_rope, _ = _build_crane(
        "controller.nominal", nominal_table, crane_table
    )
    ctl_kwargs: dict[str, Any] = {}
    for key, value in ctl_table.items():
        name = f"controller.{key}"
        if key in {"fuzzy", "roll_compensation", "base_compensation"}:
            ctl_kwargs[key] = _typed(name, value, bool)
        elif key == "switching":
            ctl_kwargs[key] = _typed(name, value, str)
        elif key.endswith("_range"):
            if not isinstance(value, list):
                raise SeacraneInputError(f"{name}: must be a pair [low, high], got {value!r}")
            ctl_kwargs[key] = tuple(_typed(f"{name}[{i}]", v, float) for i, v in enumerate(value))
        else:
            ctl_kwargs[key] = _typed(name, value, float)
    SlidingModeParameters(**ctl_kwargs)  # the given values checked before any design

    sim_table = _check_keys("simulation", data.get("simulation", {}), _SIM_KEYS)
    sim_kwargs = _float_table("simulation", sim_table)
    if "duration" in data:
        sim_kwargs["duration"] = _typed("duration", data["duration"], float)
    simulation = SimulationSettings(**sim_kwargs)
    actuator = ActuatorLimits(**_float_table("actuator", _check_keys(
        "actuator", data.get("actuator", {}), _ACTUATOR_KEYS)))
    target_payload_y = _typed("target_payload_y", data.get("target_payload_y", 0.5), float)
    reference = _build_reference(data.get("reference", {}))
    basis = DesignBasis(
        crane=nominal_crane, rope_length=nominal_rope, sample_period=simulation.control_period,
        transfer=abs(target_payload_y - simulation.initial_trolley_y),
        trolley_accel_max=actuator.trolley_accel_max,
        trolley_speed_max=actuator.trolley_speed_max,
        force_limit=math.inf if simulation.force_limit is None else simulation.force_limit,
        gantry_accel_max=actuator.gantry_accel_max, gantry_speed_max=actuator.gantry_speed_max,
        gantry_force_limit=(math.inf if simulation.gantry_force_limit is None
                            else simulation.gantry_force_limit),
    )  # fmt: skip
    if design == "auto":  # every gain not given designed for this crane (control.design)
        given = {k: ctl_kwargs[k] for k in SMC_GAIN_KEYS if k in ctl_kwargs}
        ctl_kwargs.update(design_smc(basis, given))
    controller = SlidingModeParameters(**ctl_kwargs)
    baselines = {key: _BASELINES[key](**(
        {**_BASELINE_DESIGNS[key](basis), **kwargs} if design == "auto" else kwargs))
        for key, kwargs in baseline_given.items()}  # fmt: skip

    est_table = dict(_check_keys("estimator", data.get("estimator", {}),
                                 _ESTIMATOR_KEYS | {"base"}))  # fmt: skip
    est_kwargs: dict[str, Any] = {"sample_period": simulation.control_period}
    if "base" in est_table:
        est_kwargs["base"] = _nested_estimator("estimator.base", est_table.pop("base"),
                                               simulation.control_period)  # fmt: skip
    for key, value in est_table.items():
        name = f"estimator.{key}"
        if key == "prediction_steps":
            if isinstance(value, bool) or not isinstance(value, int):
                raise SeacraneInputError(f"{name}: must be an integer >= 0, got {value!r}")
            est_kwargs[key] = value
        elif key in {"process_noise", "initial_covariance"}:
            if not isinstance(value, list):
                raise SeacraneInputError(f"{name}: must be a list of 3 variances, got {value!r}")
            est_kwargs[key] = tuple(_typed(f"{name}[{i}]", v, float) for i, v in enumerate(value))
        else:
            est_kwargs[key] = _typed(name, value, float)
    if design == "auto" and "process_noise" not in est_table:
        est_kwargs["process_noise"] = design_estimator(basis)
    estimator = RollKalmanParameters(**est_kwargs)
    # the filters designed from the sensors: only where the file gives none of the filter's
    # values (the paper's built-ins give theirs, so their bits stay)
    noisy_roll = design == "auto" and not est_table
    noisy_base = design == "auto" and "base" not in est_kwargs

    sensors_table = dict(_check_keys("sensors", data.get("sensors", {}), _SENSOR_KEYS))
    mru_table = sensors_table.pop("mru", None)
    mru = None
    if mru_table is not None:
        if not isinstance(mru_table, dict):
            raise SeacraneInputError(f"sensors.mru: must be a table, got {shown(mru_table)}")
        try:
            mru = MruParameters(**_float_table("sensors.mru", _check_keys(
                "sensors.mru", mru_table, _MRU_KEYS)))  # fmt: skip
        except SeacraneInputError as exc:  # MruParameters names its fields "mru.…"
            text = str(exc)
            raise SeacraneInputError("sensors." + text if text.startswith("mru.")
                                     else text) from None
    sensors = SensorParameters(**_float_table("sensors", sensors_table), mru=mru)
    rig = _build_rig(data["rig"]) if "rig" in data else None
    today = replace(estimator, base=None)  # the heave and deck filters keep this tuning
    estimator, filters_3d = _sensor_filters(basis, estimator, sensors, rig, data.get("ship", {}),
                                            noisy_roll, noisy_base)  # fmt: skip
    hoist = _build_hoist(data["hoist"]) if "hoist" in data else None
    if hoist is not None and design == "auto" and "gain" not in data["hoist"]:
        hoist = replace(hoist, gain=design_hoist_gain(basis))
    controller_3d = (_build_controller_3d(data["controller_3d"], simulation.control_period)
                     if "controller_3d" in data else None)  # fmt: skip
    if controller_3d is not None and design == "auto":
        given_3d = {k: getattr(controller_3d, k) for k in SMC3D_GAIN_KEYS
                    if k in data["controller_3d"]}  # fmt: skip
        controller_3d = replace(controller_3d, **design_smc3d(basis, controller, given_3d))
    landing = _build_landing(data["landing"]) if "landing" in data else None
    elastic = _build_rope(data["rope"]) if "rope" in data else None
    if landing is not None and controller_3d is not None and (
            controller_3d.target_payload_x is None):
        controller_3d = replace(controller_3d, target_payload_x=landing.target_x)
    default_3d = None  # the rule of controller.kind = "auto" (docs/controllers.md)
    if (kind == "auto" and controller_3d is None and user is None
            and crane.gantry_mass > 0.0 and leaves_plane(ship, simulation)):  # fmt: skip
        default_3d = Smc3dParameters(target_payload_x=None if landing is None
                                     else landing.target_x)  # fmt: skip
        if design == "auto":
            default_3d = replace(default_3d, **design_smc3d(basis, controller, {}))
    if filters_3d:  # the pitch filter designed, heave and deck keep today's roll tuning
        given_3d = data.get("controller_3d", {})
        def _with_filters(c3: Smc3dParameters) -> Smc3dParameters:
            changes = {k: v for k, v in (("pitch_estimator", filters_3d["pitch"]),
                                         ("heave_estimator", today), ("deck_estimator", today))
                       if k not in given_3d}  # fmt: skip
            return replace(c3, **changes)
        controller_3d = None if controller_3d is None else _with_filters(controller_3d)
        default_3d = None if default_3d is None else _with_filters(default_3d)
    band_start = _typed("band_start", data.get("band_start", DEFAULT_BAND_START), float)
    if band_start >= simulation.duration:
        given = (f"got {band_start:g} s" if "band_start" in data else
                 f"not given, so the default {DEFAULT_BAND_START:g} s")
        raise SeacraneInputError(
            f"band_start: must be below the duration ({simulation.duration:g} s), where the band "
            f"metrics start, {given}; set band_start below duration (e.g. band_start = 0) "
            f"or make duration longer")
    return Scenario(
        id=_typed("id", data["id"], str),
        title=_typed("title", data.get("title", ""), str),
        paper=_typed("paper", data.get("paper", ""), str),
        crane=crane,
        rope_length=rope,
        ship=ship,
        controller=controller,
        nominal=NominalModel(nominal_crane, nominal_rope),
        estimator=estimator,
        sensors=sensors,
        target_payload_y=target_payload_y,
        simulation=simulation,
        seed=seed,
        rig=rig,
        band_start=band_start,
        user_controller=user,
        hoist=hoist,
        controller_3d=controller_3d,
        landing=landing,
        criteria=_build_criteria(data.get("criteria", {}), basis),
        actuator=actuator,
        **baselines,
        rope=elastic,
        reference=reference,
        controller_kind=kind,
        default_3d=default_3d,
    )


def _build_criteria(table: Any, basis: DesignBasis) -> Criteria:
    """``[criteria]``: the given keys as given; an absent ``payload_band`` or ``sway_band``
    the lab's scaled to the crane (`seacrane.study.verdict.default_bands`), an absent other
    key None (the verdict's default, `seacrane.study.verdict`)."""
    from seacrane.study.verdict import default_bands

    given = _float_table("criteria", _check_keys("criteria", table, set(CRITERIA_KEYS)))
    bands = {k: v for k, v in default_bands(basis.length_ratio).items() if k not in given}
    return Criteria(**given, **bands,
                    defaults=tuple(k for k in CRITERIA_KEYS if k not in given))


def _motion_frequency(table: Any) -> float | None:
    """ω_m [rad/s], the ship motion's peak frequency where the ``[ship]`` table gives it:
    2π/T_p of a sea (at its model scale), a harmonic roll's frequency; None otherwise."""
    if not isinstance(table, dict):
        return None
    kind = table.get("kind", "still")
    if kind == "sea":
        tp = float(table.get("tp", 10.0)) / math.sqrt(float(table.get("model_scale", 1.0)))
        return 2.0 * math.pi / tp
    if kind == "harmonic" and not any(k.startswith(("heave_", "pitch_", "surge_", "sway_",
                                                    "yaw_")) for k in table):  # fmt: skip
        return float(table.get("roll_frequency", 1.25))
    return None


def _sensor_filters(basis: DesignBasis, estimator: RollKalmanParameters,
                    sensors: SensorParameters, rig: RigParameters | None, ship: Any,
                    roll: bool, base: bool) -> tuple[RollKalmanParameters, dict[str, Any]]:
    """The filters designed from the sensors' noise (`design_noisy_estimator`): the roll
    filter (and the 3-D FSMC's pitch filter, the same sensor) where ``roll`` and the roll
    sensor (``sensors.roll_noise_std`` or the rig's IMU) is noisy, the base filters where
    ``base`` and the MRU's translations or heading are noisy. Returns the roll filter and
    ``{"pitch": tuning}`` where the pitch filter is designed ({} where not)."""
    if rig is not None:
        imu = rig.imu
        sigma = math.hypot(imu_noise_std(imu.noise_density, 1.0 / basis.sample_period),
                           imu.quantisation / math.sqrt(12.0))  # fmt: skip
    else:
        sigma = sensors.roll_noise_std
    mru = sensors.mru
    base_sigma = 0.0 if mru is None else max(mru.translation_noise_std, mru.heading_noise_std)
    roll = roll and sigma > 0.0
    base = base and base_sigma > 0.0
    if not (roll or base):
        return estimator, {}
    frequency = _motion_frequency(ship)
    today = replace(estimator, base=None)
    out = estimator
    if base:
        # the base's surge, sway and yaw have no known peak (the sea's is the roll's): the
        # bandwidth stays today's (capped at 5·ω_m the FPSO's δ band grew up to 1.35x)
        out = replace(out, base=replace(today, **design_noisy_estimator(basis, base_sigma)))
    elif out.base is None:  # the base filters keep today's roll tuning
        out = replace(out, base=today)
    if not roll:
        return out, {}
    out = replace(out, **design_noisy_estimator(basis, sigma, frequency))
    return out, {"pitch": replace(out, base=None)}


def _build_reference(table: Any) -> ReferenceSettings:
    """``[reference]``: ``kind = "planned"`` (default) or ``"step"``."""
    if not isinstance(table, dict):
        raise SeacraneInputError(f"reference: must be a table, got {shown(table)}")
    table = _check_keys("reference", table, {"kind"})
    kind = table.get("kind", "planned")
    if not isinstance(kind, str):
        raise SeacraneInputError(f"reference.kind: must be \"planned\" or \"step\", got "
                                 f"{shown(kind)}")  # fmt: skip
    return ReferenceSettings(kind=kind)


def _deck_place(deck: dict[str, Any]) -> tuple[tuple[float, float, float], float]:
    """``crane.position`` [m] and ``crane.yaw_on_deck_deg`` [deg → rad] (`CraneOnDeck`):
    the crane frame's origin from the RAO reference point in ship axes (x forward, y to
    port, z up) and the angle of its x axis (the gantry) from the ship's x axis."""
    position = deck.get("position", [0.0, 0.0, 0.0])
    if not isinstance(position, list) or len(position) != 3:
        raise SeacraneInputError(f"crane.position: must be [x, y, z] in m (ship axes from the "
                                 f"RAO reference point), got {shown(position)}")  # fmt: skip
    values = tuple(in_range(f"crane.position[{i}]", _typed(f"crane.position[{i}]", v, float),
                            -MAX_DECK_POSITION, MAX_DECK_POSITION, "m")
                   for i, v in enumerate(position))  # fmt: skip
    yaw = _typed("crane.yaw_on_deck_deg", deck.get("yaw_on_deck_deg", 0.0), float)
    in_range("crane.yaw_on_deck_deg", yaw, -360.0, 360.0, "deg")
    return values, math.radians(yaw)  # type: ignore[return-value]


def _duration(data: dict[str, Any]) -> float:
    """The run's duration [s] as the file gives it (the default otherwise)."""
    if "duration" in data:
        return float(_typed("duration", data["duration"], float))
    return float(next(f.default for f in fields(SimulationSettings) if f.name == "duration"))


def _design_mode(value: Any) -> str:
    """``controller.design``: ``"auto"`` (default) or ``"given"``."""
    if value not in _DESIGN_MODES:
        raise SeacraneInputError(
            f"controller.design: must be one of {', '.join(map(repr, _DESIGN_MODES))} "
            f"(\"auto\": gains not given are designed for this crane; \"given\": they take "
            f"the paper's lab defaults), got {shown(value)}")
    return str(value)


def _controller_kind(value: Any) -> str:
    """``controller.kind``: ``"auto"`` (default) or ``"planar"`` (`CONTROLLER_KINDS`)."""
    if value not in CONTROLLER_KINDS:
        raise SeacraneInputError(
            f"controller.kind: must be one of {', '.join(map(repr, CONTROLLER_KINDS))} "
            f"(\"auto\": the 3-D FSMC where the run leaves the plane and a gantry is "
            f"declared), got {shown(value)}")
    return str(value)


def _baseline_kwargs(key: str, table: Any) -> dict[str, Any]:
    """``[controller.lqr]``, ``[controller.pd]`` or ``[controller.zvd]``: the given keys of a
    baseline's tuning (`seacrane.control.baselines`), typed and checked."""
    cls = _BASELINES[key]
    section = f"controller.{key}"
    allowed = {f.name for f in fields(cls)} - {"roll_compensation", "base_compensation"}
    table = _check_keys(section, table, allowed)
    kwargs = {k: (_typed(f"{section}.{k}", v, str) if k in _BASELINE_TEXT
                  else _typed(f"{section}.{k}", v, float)) for k, v in table.items()}
    cls(**kwargs)  # the given values checked before any design
    return kwargs


def _build_rig(table: Any) -> RigParameters:
    _check_keys("rig", table, set(_RIG_PARTS) | {"delay_samples"})
    parts: dict[str, Any] = {}
    for name, cls in _RIG_PARTS.items():
        sub = _check_keys(f"rig.{name}", table.get(name, {}), {f.name for f in fields(cls)})
        parts[name] = cls(**_float_table(f"rig.{name}", sub))
    delay = table.get("delay_samples", 1)
    if isinstance(delay, bool) or not isinstance(delay, int):
        raise SeacraneInputError(f"rig.delay_samples: must be an integer in [0, 10], got {delay!r}")
    return RigParameters(delay_samples=delay, **parts)


def _builtin_files() -> dict[str, Any]:
    folder = resources.files("seacrane") / "builtin_scenarios"
    return {p.name[: -len(".toml")]: p for p in folder.iterdir() if p.name.endswith(".toml")}


def builtin_ids() -> list[str]:
    """Ids of the built-in scenarios, in the paper's order."""
    return sorted(_builtin_files(), key=_paper_order)


def _paper_order(sid: str) -> tuple:
    """Simulation figures (fig*) first, then experiments (exp*), each in number order."""
    m = re.match(r"^([a-z]+)(\d+)(.*)$", sid)
    if not m:
        return (2, sid, 0, "")
    return ({"fig": 0, "exp": 1}.get(m.group(1), 2), m.group(1), int(m.group(2)), m.group(3))


def builtin_data(sid: str) -> dict[str, Any]:
    """The parsed TOML document of built-in scenario ``sid`` (e.g. to vary its seed)."""
    builtins = _builtin_files()
    if sid not in builtins:
        raise SeacraneInputError(f"scenario: unknown built-in scenario id {sid!r}")
    return tomllib.loads(builtins[sid].read_text(encoding="utf-8"))


def scenario_source(id_or_path: str | Path) -> tuple[dict[str, Any], Path | None]:
    """The parsed TOML document of a built-in scenario or a scenario file, and the folder
    its relative file names are read from (None for a built-in): what `parse_scenario`
    takes, e.g. with another seed."""
    data, folder, _ = _scenario_document(id_or_path)
    return data, folder


def load_scenario(id_or_path: str | Path, *, seed: int | None = None) -> Scenario:
    """Load a built-in scenario by id, or a scenario TOML file by path.

    Parameters
    ----------
    id_or_path : str or Path
        Built-in id (``fig5``) or path to a scenario TOML file.
    seed : int, optional
        Replaces the file's ``seed`` *before* anything is drawn from it (the sea's phases
        and frequencies as well as the sensor noise), so the whole run follows it; a
        ``dataclasses.replace`` of a loaded scenario's seed would keep the file's sea.

    Raises
    ------
    SeacraneInputError
        Unknown id, unreadable file, malformed TOML, unknown key or out-of-range value;
        the message starts with the file name and names the field.
    """
    data, folder, source = _scenario_document(id_or_path)
    if seed is not None:
        data["seed"] = seed
    try:
        return parse_scenario(data, folder=folder)
    except SeacraneInputError as exc:
        raise SeacraneInputError(f"{source}: {exc}") from None


def _scenario_document(id_or_path: str | Path) -> tuple[dict[str, Any], Path | None, str]:
    text_id = str(id_or_path)
    builtins = _builtin_files()
    if text_id in builtins:
        return builtin_data(text_id), None, f"{text_id}.toml"
    path = Path(text_id)
    if path.suffix != ".toml" and not path.exists():
        close = difflib.get_close_matches(text_id, sorted(builtins), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise SeacraneInputError(
            f"scenario: unknown scenario id {text_id!r}{hint}; built-ins: "
            f"{', '.join(builtin_ids())}; or give a path to a .toml file"
        )
    raw = read_input_text(path, "scenario", MAX_SCENARIO_BYTES)
    source, folder = path.name, path.parent
    try:
        data = tomllib.loads(raw)
    except tomllib.TOMLDecodeError as exc:
        raise SeacraneInputError(f"{source}: malformed TOML: {exc}") from None
    except RecursionError:
        raise SeacraneInputError(f"{source}: malformed TOML: nested too deeply") from None
    return data, folder, source


def scenario_inputs(id_or_path: str | Path) -> dict[str, Path]:
    """The files a scenario reads, by the field that names them: ``scenario`` (the TOML
    file; none for a built-in), ``ship.file``, ``ship.rao_file`` and ``controller.user``
    (relative paths resolved against the scenario's folder), so that outputs can be kept
    from overwriting them. Call it on a scenario that `load_scenario` accepted."""
    data, folder, _ = _scenario_document(id_or_path)
    if folder is None:  # a built-in reads no file of the user's
        return {}
    found = {"scenario": Path(str(id_or_path))}
    ship = data.get("ship", {})
    for key in ("file", "rao_file"):
        if isinstance(ship, dict) and isinstance(ship.get(key), str) and not ship[
                key].startswith(BUILTIN_PREFIX):  # fmt: skip
            found[f"ship.{key}"] = folder / ship[key]
    rao = found.get("ship.rao_file")
    if rao is not None and rao.suffix == ".4" and rao.with_suffix(".out").is_file():
        found["ship.rao_file (its WAMIT .out)"] = rao.with_suffix(".out")  # ULEN read there
    user = data.get("controller", {}).get("user") if isinstance(data.get("controller"),
                                                                dict) else None
    if isinstance(user, str):
        found["controller.user"] = folder / split_spec(user, "controller.user")[0]
    return found
