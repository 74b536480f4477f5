"""The auto design on full-scale cranes: bands, peak trolley acceleration and speed over
seeds, and what the paper's lab gains give on the same cranes (docs/controllers.md,
"Designed for your crane").

Run: ``PYTHONPATH=src python benchmarks/design_fixtures.py [n_seeds]`` (default 5). Each
row: the controller (designed, or ``fsmc(lab)`` with the paper's gains written out), the
worst over the seeds of the payload band [m] and the sway band [rad] after band_start, the
peak |θ| [rad], the 99th percentile and the peak of the trolley's |ÿ| [m/s²] against the
drive's limit, the peak |ẏ| [m/s] and the CPU time of the runs.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from seacrane.control.dispatch import make_controller
from seacrane.control.smc import SlidingModeParameters
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.study.scenarios import load_scenario

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
FILES = ["user-crane-barge.toml", "full-scale-20t.toml", "full-scale-40t.toml",
         "full-scale-60t.toml"]  # fmt: skip
CONTROLLERS = ["fsmc", "smc", "lqr", "pd", "zvd", "fsmc(lab)"]


def main(n_seeds: int = 5) -> None:
    for name in FILES:
        base = load_scenario(EXAMPLES / name)
        print(f"{base.id}: a_max {base.actuator.trolley_accel_max:g} m/s^2, v_max "
              f"{base.actuator.trolley_speed_max:g} m/s, transfer {base.target_payload_y:g} m, "
              f"{n_seeds} seeds")
        print(f"  {'controller':<10} {'payload':>8} {'sway':>7} {'peak θ':>7} "
              f"{'ÿ p99':>6} {'ÿ max':>6} {'ẏ max':>6} {'CPU s':>6}")
        for ctl in CONTROLLERS:
            rows = []
            cpu = time.process_time()
            for seed in range(1, n_seeds + 1):
                sc = load_scenario(EXAMPLES / name, seed=seed)
                if ctl == "fsmc(lab)":
                    sc = dataclasses.replace(sc, controller=SlidingModeParameters())
                    run = simulate(sc, engine="compiled")
                else:
                    run = simulate(sc, make_controller(ctl, sc), engine="compiled")
                m = compute_all(run)
                v = run.signals["trolley_y_dot"]
                acc = np.abs(np.diff(v) / np.diff(run.time))
                rows.append((m["payload_band_m"], m["sway_band_rad"], m["peak_sway_rad"],
                             np.percentile(acc, 99), acc.max(), np.abs(v).max()))
            worst = np.max(np.array(rows), axis=0)
            print(f"  {ctl:<10} {worst[0]:8.3f} {worst[1]:7.4f} {worst[2]:7.3f} "
                  f"{worst[3]:6.2f} {worst[4]:6.2f} {worst[5]:6.2f} "
                  f"{time.process_time() - cpu:6.1f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
