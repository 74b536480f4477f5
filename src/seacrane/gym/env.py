"""Gymnasium environments of the crane on its ship: ``seacrane/Crane-v0`` (planar, this
docstring) and ``seacrane/Crane3D-v0`` (trolley and gantry, `Crane3DEnv`).

The environment steps the same compiled loop as `seacrane run` through the step API
(`seacrane.loop.step.StepRunner`): plant, ship motion, sea, sensors, actuator limit and
delay are the scenario's; the agent replaces the controller. One step is one control
period T_s of the scenario.

Observation (``float64``, shape (4,)): what the controller's sensors give, nothing else.

===== ============================================== ====== ===========================
index meaning                                        unit   bounds
===== ============================================== ====== ===========================
0     trolley encoder minus the payload target,      m      unbounded (a rail is finite,
      y − Y_d                                               but the sensor is not)
1     rope encoder θ* = θ − φ (rope against the      rad    [−π, π]
      ship)
2     roll measurement φ_m (the last valid sample    rad    [−π, π]
      through a dropout)
3     time since the start, as a fraction of the     —      [0, 1]
      scenario's duration
===== ============================================== ====== ===========================

Action (``float32``, shape (1,), in [−1, 1]): the trolley force command as a fraction of
`CraneEnv.force_scale` [N], the scenario's ``simulation.force_limit`` or, without one,
``force_scale`` given to the constructor (default 10 (m_t + m_p) g: trolley and payload
accelerated at 10 g, above the paper's FSMC, whose commands peak at about 4 g on fig5; a
real crane's environment should give its drive's limit, ``simulation.force_limit``). The
plant's own actuator (limit, delay, rig drive, and the scenario's ``[actuator]`` speed,
acceleration, jerk and power limits) acts on it as on any controller's command: those
limits depend on the state (the speed, the rope's pull), so they are not a box the action
space could follow: the action stays the command, and the drive clips the force it applies
(the reward's F term is the command's).

An episode has n = T / T_s steps: step k holds the command over [t_k, t_{k+1}] and
observes the sample t_{k+1}, the last one t_n.

Reward of a step (T_s the control period, T the duration; every term dimensionless)::

    r = −(T_s / T) · [ w_y (e_Y / B_Y)² + w_θ (θ / B_θ)² + w_F (F / F_s)² ]

with e_Y = Y_p − Y_d the payload's error (reference frame) [m] and θ the absolute sway
[rad] at the sample the step ends on, F the step's command [N], B_Y and B_θ the scenario's
criterion bands (``[criteria]``) and F_s the force scale; the weights are
`RewardWeights`. A run that holds the payload and the sway at their bands for the whole
duration scores about −(w_y + w_θ). A diverged run ends (``terminated``) with
``divergence_penalty`` subtracted; the end of the duration truncates (``truncated``).

Seeding: ``reset(seed=s)`` runs the scenario with seed ``s`` (sea, sensor noise: the
same run as ``seacrane run SCENARIO --seed s``); ``reset()`` without a seed draws the next
scenario seed from the environment's generator, itself seeded by the last given seed. The
same seed gives the same episode, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from seacrane.control.measurement import Meas
from seacrane.control.protocol import OUT_SIZE, Out
from seacrane.errors import SeacraneInputError
from seacrane.loop.config import Scenario
from seacrane.loop.kernel import Status
from seacrane.loop.step import StepRunner
from seacrane.plant.dynamics import PlantState
from seacrane.study.scenarios import load_scenario, parse_scenario, scenario_source
from seacrane.validation import finite, non_negative

__all__ = ["Crane3DEnv", "Crane3DVectorEnv", "CraneEnv", "CraneVectorEnv", "RewardWeights"]


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward's terms (dimensionless, >= 0).

    Parameters
    ----------
    payload : float
        w_y, on (e_Y / B_Y)².
    sway : float
        w_θ, on (θ / B_θ)².
    force : float
        w_F, on (F / F_s)².
    divergence_penalty : float
        Subtracted once when the run diverges.
    """

    payload: float = 1.0
    sway: float = 1.0
    force: float = 0.1
    divergence_penalty: float = 100.0

    def __post_init__(self) -> None:
        for name in ("payload", "sway", "force", "divergence_penalty"):
            finite(f"reward.{name}", getattr(self, name), "")
            non_negative(f"reward.{name}", getattr(self, name), "")


class CraneEnv(gym.Env):
    """The planar crane on its ship as a Gymnasium environment (module docstring).

    Parameters
    ----------
    scenario : str or Path
        A built-in scenario id (``"fig5"``) or a scenario TOML file.
    reward : RewardWeights, optional
        The reward's weights.
    force_scale : float, optional
        F_s [N] of an action of 1 where the scenario has no force limit; default
        10 (m_t + m_p) g (the gantry's, in `Crane3DEnv`: 10 (m_g + m_t + m_p) g).
    """

    metadata = {"render_modes": []}
    three_d = False
    """True for the trolley and gantry of a 3-D scenario (`Crane3DEnv`)."""

    def __init__(self, scenario: str | Path = "fig5", reward: RewardWeights | None = None,
                 force_scale: float | None = None) -> None:  # fmt: skip
        self._source = scenario
        self.scenario = sc = load_scenario(scenario)
        if self.three_d and sc.own_3d is None:
            raise SeacraneInputError(
                f"scenario: {sc.id} has no [controller_3d]: seacrane/Crane3D-v0 drives the "
                "trolley and the gantry of a 3-D scenario; use seacrane/Crane-v0")
        if not self.three_d and (sc.own_3d is not None or sc.landing is not None):
            why = ("" if sc.default_3d is None else " (its base leaves the crane's plane and "
                   "a gantry is declared; [controller] kind = \"planar\" keeps it planar)")
            raise SeacraneInputError(
                f"scenario: {sc.id} is a 3-D scenario{why}; seacrane/Crane-v0 drives the "
                "trolley of a planar one (seacrane/Crane3D-v0 drives this one)")
        self.reward_weights = reward if reward is not None else RewardWeights()
        crane = sc.crane
        if force_scale is not None:
            finite("force_scale", force_scale, "N")
            if force_scale <= 0:
                raise SeacraneInputError(f"force_scale: must be > 0 N, got {force_scale!r}")
        cart = crane.trolley_mass + crane.payload_mass
        limits = [(sc.simulation.force_limit, cart)]
        if self.three_d:
            limits.append((sc.simulation.gantry_force_limit, crane.gantry_mass + cart))
        self.force_scales = np.array([
            float(limit) if limit is not None else float(force_scale) if force_scale
            else 10.0 * mass * crane.gravity for limit, mass in limits])
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(len(limits),), dtype=np.float32)
        angle = [-math.pi, math.pi]
        bounds = [[-np.inf, np.inf], angle, angle]
        if self.three_d:
            bounds += [[-np.inf, np.inf], angle, angle]
        low, high = np.array([*bounds, [0.0, 1.0]]).T
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float64)
        self._runner: StepRunner | None = None
        self._roll = 0.0
        self._over = False

    @property
    def force_scale(self) -> float:
        """F_s of the trolley [N] (`force_scales` [0])."""
        return float(self.force_scales[0])

    @property
    def target(self) -> tuple[float, float]:
        """(X_d, Y_d) [m]: the payload's targets, as the metrics take them."""
        sc = self.scenario
        x = sc.landing.target_x if sc.landing is not None else sc.crane.gantry_position
        return float(x), float(sc.target_payload_y)

    def _observe(self, meas: np.ndarray, roll: np.ndarray | None = None) -> np.ndarray:
        """Observations of the measurements ``meas`` ((N, 13) or (13,)) with the roll held
        through dropouts in ``roll`` (N,) (this environment's own by default)."""
        meas = np.atleast_2d(meas)
        held = np.array([self._roll]) if roll is None else roll
        valid = np.isfinite(meas[:, Meas.ROLL])
        held[valid] = meas[valid, Meas.ROLL]
        if roll is None:
            self._roll = float(held[0])
        x_d, y_d = self.target

        def wrap(a: np.ndarray) -> np.ndarray:
            return np.remainder(a + math.pi, 2.0 * math.pi) - math.pi

        columns = [meas[:, Meas.TROLLEY_Y] - y_d, wrap(meas[:, Meas.ROPE_ANGLE_REL]), wrap(held)]
        if self.three_d:
            columns += [meas[:, Meas.GANTRY_X] - x_d, wrap(meas[:, Meas.ROPE_ANGLE_LAT]),
                        wrap(meas[:, Meas.PITCH])]
        columns.append(np.clip(meas[:, Meas.TIME] / self.scenario.simulation.duration, 0, 1))
        obs = np.column_stack(columns)
        return obs[0] if roll is None else obs

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:  # fmt: skip
        """Start an episode: the scenario with seed ``seed`` (or the next drawn one)."""
        super().reset(seed=seed)
        self.scenario = self._scenario_for(seed)
        self._runner = StepRunner([self.scenario])
        self._roll = 0.0
        self._over = False
        meas = self._runner.reset()[0]
        return self._observe(meas), {"seed": self.scenario.seed, "time": float(meas[Meas.TIME])}

    def _scenario_for(self, seed: int | None) -> Scenario:
        """The scenario with seed ``seed``, or with the next seed of the generator."""
        run_seed = seed if seed is not None else int(self.np_random.integers(0, 2**31))
        data, folder = scenario_source(self._source)
        return parse_scenario({**data, "seed": run_seed}, folder=folder)

    def _commands(self, actions: np.ndarray, runs: int = 1) -> np.ndarray:
        """Controller outputs (N, `OUT_SIZE`) of the actions (N, 1 or 2) in [−1, 1] (a
        non-finite action, NaN or ±inf, is the command a diverging controller gives: the
        run ends; a finite one beyond ±1 is clipped)."""
        try:
            a = np.asarray(actions, dtype=float)
        except (TypeError, ValueError):
            raise SeacraneInputError(f"action: must be numbers in [-1, 1], got "
                                     f"{type(actions).__name__}") from None  # fmt: skip
        if a.size != runs * self.force_scales.size:
            raise SeacraneInputError(f"action: must hold {self.force_scales.size} number(s) "
                                     f"for each of {runs} crane(s), got shape {a.shape}"
                                     )  # fmt: skip
        a = a.reshape(-1, self.force_scales.size)
        a = np.where(np.isfinite(a), np.clip(a, -1.0, 1.0), math.nan)  # ±inf ends as NaN
        out = np.full((a.shape[0], OUT_SIZE), math.nan)
        out[:, Out.FORCE] = a[:, 0] * self.force_scales[0]
        out[:, Out.HOIST_OFFSET] = out[:, Out.HOIST_OFFSET_RATE] = 0.0  # the hoist's profile
        if self.three_d:
            out[:, Out.FORCE_X] = a[:, 1] * self.force_scales[1]
        return out

    def _judge(self, out: np.ndarray, state: np.ndarray, payload: np.ndarray,
               status: np.ndarray, k: np.ndarray, samples: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
        """(reward, terminated, truncated) of N steps with the commands ``out``, that ended
        on the plant states ``state`` (N, 12) and payload positions ``payload`` (N, 3) [m],
        with the runs' status and clock k."""
        sc, w = self.scenario, self.reward_weights
        x_d, y_d = self.target
        with np.errstate(all="ignore"):
            error2 = (payload[:, 1] - y_d) ** 2
            sway2 = state[:, PlantState.SWAY_THETA] ** 2
            force2 = (out[:, Out.FORCE] / self.force_scales[0]) ** 2
            if self.three_d:  # the horizontal radius, both sways, both drives
                error2 = error2 + (payload[:, 0] - x_d) ** 2
                sway2 = sway2 + state[:, PlantState.SWAY_DELTA] ** 2
                force2 = force2 + (out[:, Out.FORCE_X] / self.force_scales[1]) ** 2
            cost = (w.payload * error2 / sc.criteria.payload_band ** 2
                    + w.sway * sway2 / sc.criteria.sway_band ** 2 + w.force * force2)
        reward = -cost * sc.simulation.control_period / sc.simulation.duration
        terminated = (status > int(Status.OK)) & (status != int(Status.LANDED))
        # the last observation is the sample at the end of the duration (t_n)
        truncated = ~terminated & ((status != int(Status.RUNNING)) | (k >= samples))
        bad = terminated | ~np.isfinite(reward)
        reward[bad] = np.where(np.isfinite(reward[bad]), reward[bad], 0.0) - w.divergence_penalty
        return reward, terminated, truncated

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One control period with the force ``action · force_scales`` [N]."""
        if self._runner is None:
            raise SeacraneInputError("step: call reset() first")
        if self._over:
            raise SeacraneInputError("step: the episode is over (terminated or truncated); "
                                     "call reset()")
        runner = self._runner
        out = self._commands(action)
        meas, state, status = runner.step(out[:, Out.FORCE], outputs=out)
        payload = runner.payload_position()
        reward, terminated, truncated = self._judge(out, state, payload, status, runner.k,
                                                    runner.samples)
        obs = self._observe(meas[0])
        if terminated[0]:
            obs = np.nan_to_num(obs, nan=0.0, posinf=1e6, neginf=-1e6)
        self._over = bool(terminated[0] or truncated[0])
        x_d, y_d = self.target
        info = {"time": float(meas[0, Meas.TIME]),
                "payload_error_m": float(payload[0, 1] - y_d),
                "force_N": float(out[0, Out.FORCE]), "status": int(status[0])}  # fmt: skip
        if self.three_d:
            info["payload_error_x_m"] = float(payload[0, 0] - x_d)
            info["force_x_N"] = float(out[0, Out.FORCE_X])
        return obs, float(reward[0]), bool(terminated[0]), bool(truncated[0]), info


class Crane3DEnv(CraneEnv):
    """`CraneEnv` of a 3-D scenario (one with ``[controller_3d]``): the agent drives the
    trolley and the gantry; the hoist follows the scenario's profile.

    Observation (shape (7,)): the trolley encoder minus Y_d [m], the rope encoder θ*
    [rad], the roll measurement [rad], the gantry encoder minus X_d [m], the lateral rope
    encoder δ* [rad], the pitch measurement [rad] and the elapsed fraction of the duration.
    Action (shape (2,), in [−1, 1]): trolley and gantry force as fractions of their scales
    (``simulation.force_limit`` and ``gantry_force_limit``, or 10 (m_t + m_p) g and
    10 (m_g + m_t + m_p) g). Reward: as `CraneEnv` with the payload's horizontal error
    radius, θ² + δ² and the sum of both drives' squared fractions.
    """

    three_d = True


MAX_NUM_ENVS = 4096
"""Most cranes of one vector environment: each holds its scenario, its packed vectors and
its ship grid (building 100 000 took 93 s); more is refused at once."""


class CraneVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` cranes of one scenario stepped together through one `StepRunner`
    (the parallel kernel from `seacrane.loop.step.PARALLEL_MIN_RUNS` runs on): the
    environment of `CraneEnv`, vectorised natively. Sub-environment i of
    ``reset(seed=s)`` is `CraneEnv` reset with seed s + i; a sub-environment that ends is
    reset on its next step (Gymnasium's next-step autoreset: that step returns its first
    observation, reward 0, neither terminated nor truncated) with the next seed of its own
    generator.

    Parameters
    ----------
    num_envs : int
        Number of cranes, >= 1.
    scenario, reward, force_scale
        As `CraneEnv`.
    """

    metadata = {"render_modes": [], "autoreset_mode": gym.vector.AutoresetMode.NEXT_STEP}
    env_class: type[CraneEnv] = CraneEnv

    def __init__(self, num_envs: int = 8, scenario: str | Path = "fig5",
                 reward: RewardWeights | None = None,
                 force_scale: float | None = None) -> None:  # fmt: skip
        if (isinstance(num_envs, bool) or not isinstance(num_envs, int)
                or not 1 <= num_envs <= MAX_NUM_ENVS):  # fmt: skip
            raise SeacraneInputError(f"num_envs: must be an integer in [1, {MAX_NUM_ENVS}], "
                                     f"got {num_envs!r}")
        self.num_envs = num_envs
        self._envs = [self.env_class(scenario, reward, force_scale) for _ in range(num_envs)]
        first = self._envs[0]
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = gym.vector.utils.batch_space(first.observation_space, num_envs)
        self.action_space = gym.vector.utils.batch_space(first.action_space, num_envs)
        self._runner: StepRunner | None = None
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._roll = np.zeros(num_envs)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:  # fmt: skip
        """Reset every crane (crane i with seed ``seed + i`` when a seed is given)."""
        seeds = [None if seed is None else seed + i for i in range(self.num_envs)]
        for env, s in zip(self._envs, seeds, strict=True):
            gym.Env.reset(env, seed=s)
            env.scenario = env._scenario_for(s)
        self._runner = StepRunner([env.scenario for env in self._envs])
        meas = self._runner.reset()
        self._autoreset[:] = False
        self._roll = np.zeros(self.num_envs)
        obs = self._envs[0]._observe(meas, self._roll)
        return obs, {"seed": np.array([env.scenario.seed for env in self._envs])}

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                 np.ndarray, dict[str, Any]]:  # fmt: skip
        """One control period of every crane."""
        if self._runner is None:
            raise SeacraneInputError("step: call reset() first")
        runner, first = self._runner, self._envs[0]
        out = first._commands(actions, self.num_envs)
        meas, state, status = runner.step(out[:, Out.FORCE], outputs=out)
        payload = runner.payload_position()
        reward, terminated, truncated = first._judge(out, state, payload, status, runner.k,
                                                     runner.samples)
        obs = first._observe(meas, self._roll)
        ended = terminated.copy()
        for i in np.flatnonzero(self._autoreset):  # ended on the last step: start again
            env = self._envs[i]
            env.scenario = env._scenario_for(None)
            self._roll[i] = 0.0
            obs[i] = first._observe(runner.restart(i, env.scenario)[None], self._roll[i:i + 1])
            reward[i], terminated[i], truncated[i], ended[i] = 0.0, False, False, False
        obs[ended] = np.nan_to_num(obs[ended], nan=0.0, posinf=1e6, neginf=-1e6)
        self._autoreset = terminated | truncated
        return obs, reward, terminated, truncated, {}


class Crane3DVectorEnv(CraneVectorEnv):
    """`CraneVectorEnv` of `Crane3DEnv`."""

    env_class = Crane3DEnv
