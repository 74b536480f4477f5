"""seacrane: anti-sway control of container cranes mounted on ships at sea.

The package implements the system of "Fuzzy sliding mode control of an offshore container
crane": a Lagrangian crane-on-ship model, Kalman roll prediction, roll-compensating trolley
trajectories and sliding mode / fuzzy sliding mode controllers, with a closed-loop simulator
and the paper's scenarios.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
