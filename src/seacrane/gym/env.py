"""A Gymnasium environment of the crane on its ship: ``seacrane/Crane-v0``.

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
plant's own actuator (limit, delay, rig drive) acts on it as on any controller's command.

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
from seacrane.errors import SeacraneInputError
from seacrane.loop.config import Scenario
from seacrane.loop.kernel import Status
from seacrane.loop.step import StepRunner
from seacrane.study.scenarios import load_scenario, parse_scenario, scenario_source
from seacrane.validation import finite, non_negative

__all__ = ["CraneEnv", "CraneVectorEnv", "RewardWeights"]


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
        10 (m_t + m_p) g.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: str | Path = "fig5", reward: RewardWeights | None = None,
                 force_scale: float | None = None) -> None:  # fmt: skip
        self._source = scenario
        self.scenario = load_scenario(scenario)
        if self.scenario.controller_3d is not None or self.scenario.landing is not None:
            raise SeacraneInputError(
                f"scenario: {self.scenario.id} is a 3-D scenario; seacrane/Crane-v0 drives the "
                "trolley of a planar one")
        self.reward_weights = reward if reward is not None else RewardWeights()
        crane = self.scenario.crane
        limit = self.scenario.simulation.force_limit
        if limit is not None:
            self.force_scale = float(limit)
        elif force_scale is not None:
            finite("force_scale", force_scale, "N")
            if force_scale <= 0:
                raise SeacraneInputError(f"force_scale: must be > 0 N, got {force_scale!r}")
            self.force_scale = float(force_scale)
        else:
            self.force_scale = 10.0 * (crane.trolley_mass + crane.payload_mass) * crane.gravity
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        high = np.array([np.inf, math.pi, math.pi, 1.0])
        low = np.array([-np.inf, -math.pi, -math.pi, 0.0])
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float64)
        self._runner: StepRunner | None = None
        self._roll = 0.0

    def _observe(self, meas: np.ndarray, roll: np.ndarray | None = None) -> np.ndarray:
        """Observations of the measurements ``meas`` ((N, 10) or (10,)) with the roll held
        through dropouts in ``roll`` (N,) (this environment's own by default)."""
        meas = np.atleast_2d(meas)
        held = np.array([self._roll]) if roll is None else roll
        valid = np.isfinite(meas[:, Meas.ROLL])
        held[valid] = meas[valid, Meas.ROLL]
        if roll is None:
            self._roll = float(held[0])
        duration = self.scenario.simulation.duration
        obs = np.column_stack([
            meas[:, Meas.TROLLEY_Y] - self.scenario.target_payload_y,
            np.remainder(meas[:, Meas.ROPE_ANGLE_REL] + math.pi, 2.0 * math.pi) - math.pi,
            np.remainder(held + math.pi, 2.0 * math.pi) - math.pi,
            np.clip(meas[:, Meas.TIME] / duration, 0.0, 1.0),
        ])
        return obs[0] if roll is None else obs

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:  # fmt: skip
        """Start an episode: the scenario with seed ``seed`` (or the next drawn one)."""
        super().reset(seed=seed)
        self.scenario = self._scenario_for(seed)
        self._runner = StepRunner([self.scenario])
        self._roll = 0.0
        meas = self._runner.reset()[0]
        return self._observe(meas), {"seed": self.scenario.seed, "time": float(meas[Meas.TIME])}

    def _scenario_for(self, seed: int | None) -> Scenario:
        """The scenario with seed ``seed``, or with the next seed of the generator."""
        run_seed = seed if seed is not None else int(self.np_random.integers(0, 2**31))
        data, folder = scenario_source(self._source)
        return parse_scenario({**data, "seed": run_seed}, folder=folder)

    def _judge(self, force: np.ndarray, sway: np.ndarray, payload_y: np.ndarray,
               status: np.ndarray, k: np.ndarray, samples: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
        """(reward, terminated, truncated) of N steps that ended on sway θ [rad] and payload
        Y_p [m] under the commands ``force`` [N], with the runs' status and clock k."""
        sc, w = self.scenario, self.reward_weights
        error = payload_y - sc.target_payload_y
        with np.errstate(all="ignore"):
            cost = (w.payload * (error / sc.criteria.payload_band) ** 2
                    + w.sway * (sway / sc.criteria.sway_band) ** 2
                    + w.force * (force / self.force_scale) ** 2)  # fmt: skip
        reward = -cost * sc.simulation.control_period / sc.simulation.duration
        terminated = (status > int(Status.OK)) & (status != int(Status.LANDED))
        # the last observation is the sample at the end of the duration (t_n)
        truncated = ~terminated & ((status != int(Status.RUNNING)) | (k >= samples))
        bad = terminated | ~np.isfinite(reward)
        reward[bad] = np.where(np.isfinite(reward[bad]), reward[bad], 0.0) - w.divergence_penalty
        return reward, terminated, truncated

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One control period with the force ``action[0] · force_scale`` [N]."""
        if self._runner is None:
            raise SeacraneInputError("step: call reset() first")
        a = float(np.clip(np.asarray(action, dtype=float).reshape(-1)[0], -1.0, 1.0))
        force = a * self.force_scale
        runner = self._runner
        meas, state, status = runner.step([force])
        meas, status = meas[0], int(status[0])
        _, payload_y, _ = runner.payload_position()[0]
        reward, terminated, truncated = (float(v[0]) if v.dtype.kind == "f" else bool(v[0])
                                         for v in self._judge(
            np.array([force]), state[:, 1], np.array([payload_y]), np.array([status]),
            runner.k, runner.samples))  # fmt: skip
        obs = self._observe(meas)
        if terminated:
            obs = np.nan_to_num(obs, nan=0.0, posinf=1e6, neginf=-1e6)
        info = {"time": float(meas[Meas.TIME]),
                "payload_error_m": float(payload_y - self.scenario.target_payload_y),
                "force_N": force, "status": status}  # fmt: skip
        return obs, reward, terminated, truncated, info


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

    def __init__(self, num_envs: int = 8, scenario: str | Path = "fig5",
                 reward: RewardWeights | None = None,
                 force_scale: float | None = None) -> None:  # fmt: skip
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise SeacraneInputError(f"num_envs: must be an integer >= 1, got {num_envs!r}")
        self.num_envs = num_envs
        self._envs = [CraneEnv(scenario, reward, force_scale) for _ in range(num_envs)]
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
        runner, n = self._runner, self.num_envs
        a = np.clip(np.asarray(actions, dtype=float).reshape(n, -1)[:, 0], -1.0, 1.0)
        force = a * np.array([env.force_scale for env in self._envs])
        meas, state, status = runner.step(force)
        payload = runner.payload_position()
        first = self._envs[0]
        reward, terminated, truncated = first._judge(force, state[:, 1], payload[:, 1], status,
                                                     runner.k, runner.samples)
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
