"""Gymnasium environments of seacrane (optional extra ``gym``).

``import seacrane.gym`` registers ``seacrane/Crane-v0`` (`seacrane.gym.env.CraneEnv`)::

    import gymnasium
    import seacrane.gym  # noqa: F401
    env = gymnasium.make("seacrane/Crane-v0", scenario="fig5")
"""

from __future__ import annotations

import gymnasium

from seacrane.gym.env import CraneEnv, RewardWeights

__all__ = ["CraneEnv", "RewardWeights"]

if "seacrane/Crane-v0" not in gymnasium.registry:
    gymnasium.register(id="seacrane/Crane-v0", entry_point="seacrane.gym.env:CraneEnv")
