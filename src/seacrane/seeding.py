"""Random streams: one independent generator per source, spawned from a scenario's seed.

``numpy.random.SeedSequence(seed).spawn(len(STREAMS))`` gives the children in the fixed order
of `STREAMS`; adding a source appends to the tuple, so existing streams never change. The
ship's wave realisation and the sensor noise therefore never share random numbers, and the
same seed gives the same run bit for bit.
"""

from __future__ import annotations

import numpy as np

__all__ = ["STREAMS", "random_streams"]

STREAMS = ("waves", "roll_sensor", "pitch_sensor", "mru")
"""Random streams spawned from a scenario's seed, in this fixed order (append only)."""


def random_streams(seed: int) -> dict[str, np.random.Generator]:
    """One independent generator per source in `STREAMS`, spawned from ``seed`` (>= 0)."""
    children = np.random.SeedSequence(seed).spawn(len(STREAMS))
    return {name: np.random.default_rng(ss) for name, ss in zip(STREAMS, children, strict=True)}
