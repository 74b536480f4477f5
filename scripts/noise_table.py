"""The sensor-noise table of docs/controllers.md ("Designed for your crane", filters from
the sensors): each full-scale example with sensor noise run three ways on the same seed,

* ``clean``: its ``[sensors]`` noise set to 0 (the filters are today's design);
* ``today``: with its noise and today's filters (``[estimator] measurement_noise = 1``
  given, so the sensor rule does not apply);
* ``designed``: with its noise and the filters designed from the sensors (the default).

    python scripts/noise_table.py [--examples user-crane-barge,...] [--seeds 3]
                                  [--duration 120]

Prints a Markdown table per seed and example: control TV (trolley; gantry where there is
one) and the payload, sway and δ bands of the noisy runs as ratios to the clean run's, and
the drive limiter's time (the examples have no jerk limit; a limiter acting only with the
noise is the noise reaching the drive).
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

from seacrane.control.design import DesignBasis, design_estimator
from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.study.scenarios import parse_scenario, scenario_source

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ("full-scale-20t", "full-scale-40t", "full-scale-60t", "user-crane-barge",
            "fpso-deck-crane", "s175-deck-crane")  # fmt: skip
KEYS = ("control_tv_N", "gantry_control_tv_N", "payload_band_radius_m", "sway_band_rad",
        "delta_band_rad", "trolley_limit_time_s", "gantry_limit_time_s")  # fmt: skip


def variant(name: str, kind: str, seed_offset: int, duration: float | None):
    """The example ``name`` as run ``kind`` ("clean", "today", "designed")."""
    data, folder = scenario_source(ROOT / "examples" / f"{name}.toml")
    data = copy.deepcopy(data)
    data["seed"] = int(data.get("seed", 0)) + seed_offset
    if duration is not None:
        data["duration"] = duration
    sensors = data.setdefault("sensors", {})
    if kind == "clean":
        sensors["roll_noise_std"] = 0.0
        if "mru" in sensors:
            sensors["mru"]["translation_noise_std"] = 0.0
            sensors["mru"]["heading_noise_std"] = 0.0
    elif kind == "today":  # the file gives today's roll and base filters
        today = design_estimator(DesignBasis.of(parse_scenario(data, folder=folder)))
        data["estimator"] = {"measurement_noise": 1.0, "process_noise": list(today)}
        if "mru" in sensors:
            data["estimator"]["base"] = {"process_noise": list(today)}
    return parse_scenario(data, folder=folder)


def metrics(name: str, kind: str, seed_offset: int, duration: float | None) -> dict:
    m = compute_all(simulate(variant(name, kind, seed_offset, duration)))
    return {k: float(m.get(k, 0.0) or 0.0) for k in KEYS}


def _ratio(a: float, b: float) -> str:
    return f"{a / b:.2f}" if b > 0.0 else ("1.00" if a == 0.0 else "inf")


def _bands(today: dict, des: dict, clean: dict, key: str) -> str:
    return f"{_ratio(today[key], clean[key])} / {_ratio(des[key], clean[key])}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", default=",".join(EXAMPLES))
    ap.add_argument("--seeds", type=int, default=3, help="seeds: the file's, +1, ...")
    ap.add_argument("--duration", type=float, default=None, help="[s] (default: the file's)")
    args = ap.parse_args()
    print("| example | seed | clean TV [N] | today TV × | designed TV × "
          "| gantry TV × today/designed | payload band × today/designed "
          "| sway band × today/designed | δ band × today/designed "
          "| limiter clean/today/designed [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for ex in args.examples.split(","):
        for off in range(args.seeds):
            clean = metrics(ex, "clean", off, args.duration)
            today = metrics(ex, "today", off, args.duration)
            des = metrics(ex, "designed", off, args.duration)
            lim = [m["trolley_limit_time_s"] + m["gantry_limit_time_s"]
                   for m in (clean, today, des)]  # fmt: skip
            seed = int(scenario_source(ROOT / "examples" / f"{ex}.toml")[0].get("seed", 0))
            print(f"| {ex} | {seed + off} | {clean['control_tv_N']:.3g} | "
                  f"{_ratio(today['control_tv_N'], clean['control_tv_N'])} | "
                  f"{_ratio(des['control_tv_N'], clean['control_tv_N'])} | "
                  f"{_bands(today, des, clean, 'gantry_control_tv_N')} | "
                  f"{_bands(today, des, clean, 'payload_band_radius_m')} | "
                  f"{_bands(today, des, clean, 'sway_band_rad')} | "
                  f"{_bands(today, des, clean, 'delta_band_rad')} | "
                  f"{lim[0]:.2f} / {lim[1]:.2f} / {lim[2]:.2f} |", flush=True)


if __name__ == "__main__":
    main()
