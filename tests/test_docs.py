"""Every Python snippet of README.md and docs/*.md runs as written (in a fresh folder, the
snippets of one document in order, sharing their names)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def snippets(path: Path) -> list[str]:
    return _BLOCK.findall(path.read_text(encoding="utf-8"))


def test_the_docs_have_snippets():
    assert sum(len(snippets(p)) for p in DOCS) >= 5


@pytest.mark.parametrize("doc", [p for p in DOCS if snippets(p)], ids=lambda p: p.name)
def test_every_snippet_runs(doc, tmp_path, monkeypatch):
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "__snippet__"}
    for i, code in enumerate(snippets(doc)):
        try:
            exec(compile(code, f"{doc.name}[{i}]", "exec"), namespace)  # noqa: S102
        except Exception as exc:  # pragma: no cover - the failure message
            pytest.fail(f"{doc.name}, snippet {i}: {type(exc).__name__}: {exc}")
    assert os.getcwd() == str(tmp_path)


def _readme() -> str:
    return (ROOT / "README.md").read_text(encoding="utf-8")


def _num(text: str) -> float:
    return float(text.replace(" ", "").replace("\u202f", ""))


def test_readme_comparison_table_is_what_compare_measures():
    # the exp3 table of "Realistic seas, the rig, and fair baselines", to its printed digits
    from seacrane.loop.metrics import compute_all
    from seacrane.loop.simulate import simulate
    from seacrane.study.scenarios import load_scenario

    text = _readme()
    table = text.split("On the rig with irregular roll (`exp3`):")[1].split("\n\n")[1]
    sc = load_scenario("exp3")
    rows = [line.split("|")[1:-1] for line in table.splitlines()[2:]]
    assert [r[0].strip() for r in rows] == ["fsmc", "smc", "lqr", "zvd"]
    for name, band, sway, peak, tv in ((c.strip() for c in r) for r in rows):
        m = compute_all(simulate(sc, name))
        for printed, metric in ((band, "payload_band_m"), (sway, "sway_band_rad"),
                                (peak, "peak_force_N"), (tv, "control_tv_N")):
            compact = printed.replace(" ", "")
            digits = compact.replace(".", "").lstrip("0")
            if "." not in compact:
                digits = digits.rstrip("0") or "0"  # 17 490: four significant digits
            sig = max(len(digits), 1)
            assert f"{m[metric]:.{sig}g}" == f"{_num(printed):.{sig}g}", (
                name, metric, m[metric], printed)


def test_readme_baselines_paragraph_numbers():
    from seacrane.loop.metrics import compute_all
    from seacrane.loop.simulate import simulate
    from seacrane.study.scenarios import load_scenario

    text = " ".join(_readme().split())
    assert "a 5.9× smaller payload band (0.51 against 3.04 mm)" in text
    assert "4.5× smaller peak force (45 against 203 N)" in text
    sc = load_scenario("fig5")
    fsmc, lqr = compute_all(simulate(sc, "fsmc")), compute_all(simulate(sc, "lqr"))
    assert round(fsmc["payload_band_m"] * 1e3, 2) == 3.04
    assert round(lqr["payload_band_m"] * 1e3, 2) == 0.51
    assert round(fsmc["payload_band_m"] / lqr["payload_band_m"], 1) == 5.9
    assert abs(fsmc["peak_force_N"] - 203) <= 0.5 and abs(lqr["peak_force_N"] - 45) <= 0.5
    assert round(fsmc["peak_force_N"] / lqr["peak_force_N"], 1) == 4.5


def test_readme_robustness_numbers_are_the_campaign_summary(tmp_path):
    pytest.importorskip("pyarrow")
    from seacrane.campaign.spec import load_campaign
    from seacrane.campaign.store import CampaignStore, run_campaign, summarise_store

    text = " ".join(_readme().split())
    assert "P(payload band ≤ 5 mm) 1.00 [0.95, 1.00] against 0.77 [0.66, 0.85]" in text
    run = run_campaign(load_campaign(ROOT / "examples" / "campaign-robustness.toml"),
                       tmp_path / "rob", workers=1, progress=False)  # fmt: skip
    s = summarise_store(CampaignStore.open(run.folder))["controllers"]
    for name, (est, lo, hi) in {"lqr": (1.00, 0.95, 1.00), "fsmc": (0.77, 0.66, 0.85)}.items():
        got = s[name]["success"]
        assert (round(got["estimate"], 2), round(got["low"], 2), round(got["high"], 2)) == (
            est, lo, hi), (name, got)
    fsmc_tv = s["fsmc"]["metrics"]["control_tv_N"]["mean"]["estimate"]
    smc_tv = s["smc"]["metrics"]["control_tv_N"]["mean"]["estimate"]
    assert round(100 * (1 - fsmc_tv / smc_tv)) == 43  # "−43 % force variation"
