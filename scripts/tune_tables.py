"""The tables of docs/controllers.md ("Tuned against tuned") from the recorded tunes in
docs/tune/*.json (tests/test_tune.py checks that the document holds exactly these)::

    python scripts/tune_tables.py      # print them
"""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TUNES = ROOT / "docs" / "tune"

ROBUSTNESS = [  # (row, recorded tune, controller label in it)
    ("FSMC, the paper's gains", "rob-fsmc", "fsmc (before)"),
    ("FSMC, tuned (default bounds)", "rob-fsmc", "fsmc (tuned)"),
    ("FSMC, tuned (ε, λ up to 30, 50 m/s)", "rob-fsmc-wide", "fsmc (tuned)"),
    ("LQR, default weights", "rob-lqr", "lqr (before)"),
    ("LQR, tuned", "rob-lqr", "lqr (tuned)"),
    ("FSMC, tuned for CVaR₀.₉ of the band (wide bounds)", "rob-fsmc-cvar", "fsmc (tuned)"),
    ("LQR, tuned for CVaR₀.₉ of the band", "rob-lqr-cvar", "lqr (tuned)"),
]
ROBUSTNESS_PAIRS = [
    ("tuned FSMC − tuned LQR", "rob-fsmc", "lqr (tuned, rob-lqr/tune.json)"),
    ("tuned FSMC (wide) − tuned LQR", "rob-fsmc-wide", "lqr (tuned, rob-lqr/tune.json)"),
    ("CVaR: tuned FSMC − tuned LQR", "rob-fsmc-cvar", "lqr (tuned, rob-lqr-cvar/tune.json)"),
]
OBLIQUE = [
    ("3-D FSMC, default gains", "obl-fsmc3d", "fsmc-3d (before)"),
    ("3-D FSMC, tuned", "obl-fsmc3d", "fsmc-3d (tuned)"),
    ("3-D LQR, default weights", "obl-lqr3d", "lqr-3d (before)"),
    ("3-D LQR, tuned", "obl-lqr3d", "lqr-3d (tuned)"),
]
OBLIQUE_PAIRS = [
    ("tuned 3-D FSMC − tuned 3-D LQR", "obl-fsmc3d", "lqr-3d (tuned, obl-lqr3d/tune.json)"),
]


def load(name: str) -> dict:
    return json.loads((TUNES / f"{name}.json").read_text(encoding="utf-8"))


def _iv(d: dict, scale: float = 1.0, fmt: str | None = None, sign: str = "") -> str:
    """``estimate [low, high]``; digits by size (0 above 100, 1 above 10, else 2)."""
    if fmt is None:
        top = max(abs(d["estimate"] * scale), abs(d["low"] * scale), abs(d["high"] * scale))
        fmt = ".0f" if top >= 100 else ".1f" if top >= 10 else ".2f"
    f = f"{sign}{fmt}"
    return (f"{d['estimate'] * scale:{f}} [{d['low'] * scale:{f}}, "
            f"{d['high'] * scale:{f}}]")


def table(rows: list, pairs: list, band: str) -> str:
    """A held-out table and its paired differences."""
    out = ["| held out | P(success) [95 % Wilson] | payload band, mean [mm] | "
           "peak force, mean [N] | force TV, mean [N] |", "|---|---|---|---|---|"]
    for label, name, ctl in rows:
        e = load(name)["held_out"]["controllers"][ctl]
        s = e["success"]
        out.append(f"| {label} | {s['estimate']:.3f} [{s['low']:.3f}, {s['high']:.3f}] | "
                   f"{_iv(e['metrics'][band], 1e3)} | "
                   f"{_iv(e['metrics']['peak_force_N'])} | "
                   f"{_iv(e['metrics']['control_tv_N'])} |")
    out += ["", "| paired, held out | Δ P(success) | Δ payload band [mm] | Δ peak force [N] | "
            "Δ force TV [N] |", "|---|---|---|---|---|"]
    for label, name, other in pairs:
        p = next(q for q in load(name)["held_out"]["paired"] if q["other"] == other)
        m = p["metrics"]
        out.append(f"| {label} | {_iv(p['success_difference'], 1.0, '.3f', '+')} | "
                   f"{_iv(m[band]['mean_difference'], 1e3, '.2f', '+')} | "
                   f"{_iv(m['peak_force_N']['mean_difference'], 1.0, None, '+')} | "
                   f"{_iv(m['control_tv_N']['mean_difference'], 1.0, None, '+')} |")
    return "\n".join(out) + "\n"


def robustness_table() -> str:
    return table(ROBUSTNESS, ROBUSTNESS_PAIRS, "payload_band_m")


def oblique_table() -> str:
    return table(OBLIQUE, OBLIQUE_PAIRS, "payload_band_radius_m")


if __name__ == "__main__":
    print(robustness_table())
    print(oblique_table())
