"""Gymnasium environments of seacrane (optional extra ``gym``).

``import seacrane.gym`` registers ``seacrane/Crane-v0`` (`seacrane.gym.env.CraneEnv`) and
``seacrane/Crane3D-v0`` (`seacrane.gym.env.Crane3DEnv`)::

    import gymnasium
    import seacrane.gym  # noqa: F401
    env = gymnasium.make("seacrane/Crane-v0", scenario="fig5")
    envs = gymnasium.make_vec("seacrane/Crane-v0", num_envs=64, scenario="exp3",
                              vectorization_mode="vector_entry_point")  # one StepRunner
"""

from __future__ import annotations

import gymnasium

from seacrane.gym.env import (
    Crane3DEnv,
    Crane3DVectorEnv,
    CraneEnv,
    CraneVectorEnv,
    RewardWeights,
)

__all__ = ["Crane3DEnv", "Crane3DVectorEnv", "CraneEnv", "CraneVectorEnv", "RewardWeights"]

if "seacrane/Crane-v0" not in gymnasium.registry:
    gymnasium.register(id="seacrane/Crane-v0", entry_point="seacrane.gym.env:CraneEnv",
                       vector_entry_point="seacrane.gym.env:CraneVectorEnv")
if "seacrane/Crane3D-v0" not in gymnasium.registry:
    gymnasium.register(id="seacrane/Crane3D-v0", entry_point="seacrane.gym.env:Crane3DEnv",
                       vector_entry_point="seacrane.gym.env:Crane3DVectorEnv")
