"""control layer.

``seacrane.control.linearize(scenario)`` is `seacrane.control.linear.linearize` (loaded on
first use).
"""

from typing import Any

__all__ = ["linearize", "LinearPlant"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from seacrane.control import linear

        return getattr(linear, name)
    raise AttributeError(f"module 'seacrane.control' has no attribute {name!r}")
