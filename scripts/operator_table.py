"""The planned-transfer table of docs/controllers.md ("Planned transfers"): every built-in
controller on the full-scale examples in still water with their own ship-to-shore drive
limits, and the rolling case with and without compensation.

    python scripts/operator_table.py [--controllers fsmc,lqr] [--examples operator-40t,...]
                                     [--rope-error -0.15]

Prints a Markdown table: transfer time against its bound, overshoot, the drive limiter's
time, peak acceleration, the payload's and the sway's bands.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from seacrane.loop.metrics import compute_all
from seacrane.loop.simulate import simulate
from seacrane.study.scenarios import parse_scenario, scenario_source

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ("operator-40t", "full-scale-20t", "full-scale-40t", "full-scale-60t",
            "user-crane-barge")  # fmt: skip
CONTROLLERS = ("own", "fsmc", "smc", "bl-smc", "lqr", "pd", "zvd", "fsmc-3d", "lqr-3d")


def still_water(name: str, rope_error: float = 0.0):
    """The example ``name`` with its ship replaced by still water; with ``rope_error`` the
    plant's rope is (1 + rope_error) × the controller's (the plan's) nominal rope."""
    data, folder = scenario_source(ROOT / "examples" / f"{name}.toml")
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in data.items()}
    data["ship"] = {"kind": "still"}
    data.pop("sensors", None)
    if rope_error:
        rope = float(data["crane"]["rope_length"])
        data.setdefault("controller", {})["nominal"] = {"rope_length": rope}
        data["crane"]["rope_length"] = rope * (1.0 + rope_error)
    return parse_scenario(data, folder=folder)


def row(sc, name: str) -> dict[str, float]:
    """The transfer metrics of controller ``name`` ("own": the scenario's own)."""
    m = compute_all(simulate(sc, None if name == "own" else name))
    move = abs(sc.target_payload_y - sc.simulation.initial_trolley_y)
    return {"T": m["transfer_time_s"], "bound": m["transfer_time_bound_s"],
            "over": m["payload_overshoot_m"] / move, "limiter": m["trolley_limit_time_s"],
            "accel": m["peak_trolley_accel_m_per_s2"], "band": m["payload_band_radius_m"],
            "sway": m["sway_band_rad"]}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--controllers", default=",".join(CONTROLLERS))
    ap.add_argument("--examples", default=",".join(EXAMPLES))
    ap.add_argument("--rope-error", type=float, default=0.0,
                    help="the plant's rope is (1 + this) x the controller's, e.g. -0.15")
    args = ap.parse_args()
    print("| example (still water) | controller | transfer [s] | bound [s] | ratio | "
          "overshoot [% of move] | limiter [s] | peak accel [m/s²] | radius band [m] | "
          "sway band [rad] |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for ex in args.examples.split(","):
        sc = still_water(ex, args.rope_error)
        for name in args.controllers.split(","):
            r = row(sc, name)
            ratio = r["T"] / r["bound"] if r["bound"] > 0 else math.nan
            print(f"| {ex} | {name} | {r['T']:.2f} | {r['bound']:.2f} | {ratio:.3f} | "
                  f"{100 * r['over']:.2f} | {r['limiter']:.2f} | {r['accel']:.3f} | "
                  f"{r['band']:.4f} | {r['sway']:.4f} |", flush=True)


if __name__ == "__main__":
    main()
