"""`seacrane reproduce`: the paper's simulation study and its claims."""

import json
from pathlib import Path

import numpy as np
import pytest

from seacrane.study.reproduce import (
    CLAIMS,
    ENSEMBLES,
    PAPER_CLAIMS,
    SEED_ENSEMBLES,
    THREE_D_CLAIMS,
    _plan,
    builtin_ids,
    claims_markdown,
    reproduce,
)


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    metrics, results = reproduce(out, workers=2)  # as `seacrane reproduce` on 2 cores
    return out, metrics, results


def test_files_are_written(reproduced):
    out, metrics, results = reproduced
    saved = json.loads((out / "results.json").read_text())
    assert set(saved) == set(metrics)
    assert set(metrics) - set(results) == {f"{sid}:{agg}" for sid in ENSEMBLES
                                           for agg in ("worst", "best", "mean_abs")} | {
        f"{sid}@{k}" for sid in SEED_ENSEMBLES for k in range(20)}
    for sid in results:
        assert (out / f"{sid}.csv").stat().st_size > 0
        assert (out / f"{sid}.png").stat().st_size > 0
    assert (out / "compensation.png").exists() and (out / "oblique.png").exists()
    for sid in ("harmonic-3d", "hoist-transfer", "landing"):
        assert (out / f"{sid}-planar-vs-3d.png").stat().st_size > 0
    assert "| paper | claim |" in (out / "claims.md").read_text()


def test_figures_drawn_in_workers_are_those_drawn_here_and_all_are_planned(reproduced,
                                                                          tmp_path):  # fmt: skip
    # the fixture compiled its kernels and drew its figures in two worker processes,
    # beside the runs; drawn in this process they are the same bytes. Every figure
    # written is in the progress plan (its cost counted in the ETA).
    out, _, _ = reproduced
    reproduce(tmp_path, ["fig4", "fig5", "fig5-nocomp"])
    for name in ("fig4.png", "fig5.png", "fig5-nocomp.png", "compensation.png"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name
    planned = {key for key, _ in _plan(builtin_ids())}
    assert {p.name for p in out.glob("*.png")} <= planned


def test_acceptance_numbers(reproduced):
    _, m, results = reproduced
    assert all(r.ok for r in results.values())
    assert m["fig4"]["trolley_settle_time_s"] <= 4.0
    assert abs(results["fig4"]["trolley_y"][-1] - 0.5) <= 0.01
    assert m["fig4"]["sway_band_rad"] <= 0.005
    assert m["fig5"]["payload_band_m"] <= 0.02 and m["fig5"]["sway_band_rad"] <= 0.01
    assert m["fig6"]["payload_band_m"] <= 0.04 and m["fig6"]["sway_band_rad"] <= 0.05
    for sid in ("fig7", "fig8"):
        assert m[sid]["payload_band_m"] <= 0.02 and m[sid]["sway_band_rad"] <= 0.01
    assert m["fig5-nocomp"]["payload_band_m"] >= 3 * m["fig5"]["payload_band_m"]


def test_claims_hold_and_are_reported(reproduced):
    _, m, _ = reproduced
    text = claims_markdown(m)
    for claim in CLAIMS:
        value, holds = claim.check(m)
        assert np.isfinite(value), claim.text
        if claim.required:
            assert holds, (claim.text, value)
        assert claim.criterion.replace("|", "\\|") in text
    paper = sum(c.required for c in PAPER_CLAIMS)
    three_d = sum(c.required for c in THREE_D_CLAIMS)
    assert f"{paper} of {paper} required claims of the paper hold." in text
    assert f"{three_d} of {three_d} required claims of 3-D operation hold." in text


def test_claims_not_run_say_so_and_are_not_counted():
    m = {"fig5": {"payload_band_m": 0.003, "sway_band_rad": 0.003}}
    text = claims_markdown(m)
    assert "| not run |" in text and "| no |" not in text
    assert "2 of 2 required claims of the paper hold (14 not run)." in text


def test_experiment_acceptance(reproduced):
    _, m, results = reproduced
    assert m["exp3"]["payload_band_m"] <= 0.02
    for sid in ("exp2-smc", "exp2-fsmc"):
        assert m["exp3"]["payload_band_m"] * 2 <= m[sid]["payload_band_m"]
    for sid in ("exp4-short", "exp4-long"):
        assert m[sid]["payload_band_m"] <= 0.02
    assert np.all(np.isfinite(results["exp3"]["voltage"]))


def test_random_claims_are_reported_over_twenty_seeds(reproduced):
    from seacrane.study.reproduce import over_seeds

    _, m, _ = reproduced
    md = claims_markdown(m)
    assert "over seeds 0–19" in md
    fig6 = next(c for c in CLAIMS if c.criterion.startswith("fig6 payload_band_m"))
    values, holds = over_seeds(fig6, m)
    assert len(values) == 20 and len(set(values)) == 20  # each seed its own noise
    assert values == [m[f"fig6@{k}"]["payload_band_m"] for k in range(20)]
    assert f"holds in {sum(holds)}/20" in md
    # a deterministic claim has no spread; a claim over several random runs pairs the seeds
    fig5 = next(c for c in CLAIMS if c.criterion.startswith("fig5 payload_band_m"))
    assert over_seeds(fig5, m) is None
    ratio = next(c for c in CLAIMS if c.criterion.startswith("min(exp2-smc"))
    v, _ = over_seeds(ratio, m)
    assert v[3] == pytest.approx(min(m["exp2-smc@3"]["payload_band_m"],
                                     m["exp2-fsmc@3"]["payload_band_m"])
                                 / m["exp3@3"]["payload_band_m"])


def test_a_failing_claim_says_no(reproduced):
    _, m, _ = reproduced
    worse = {k: dict(v) for k, v in m.items()}
    worse["fig5"]["payload_band_m"] = 0.5
    assert "| no |" in claims_markdown(worse)


def test_readme_claims_are_the_generated_ones(reproduced):
    _, m, _ = reproduced
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = readme.split("<!-- claims:start -->\n")[1].split("\n<!-- claims:end -->")[0]
    generated = claims_markdown(m)
    generated = generated[generated.index("## Sec. 4.1"):].replace("## Sec.", "### Sec.").replace(
        "## Beyond", "### Beyond")
    assert block.strip() == generated.strip()


def test_readme_three_d_paragraph_is_what_reproduce_measures(reproduced):
    _, m, _ = reproduced
    text = " ".join((Path(__file__).resolve().parents[1] / "README.md").read_text().split())
    planar = (m["sea-oblique-planar:best"]["delta_band_rad"],
              m["sea-oblique-planar:worst"]["delta_band_rad"])  # fmt: skip
    assert f"δ grow to {planar[0]:.2f}–{planar[1]:.2f} rad" in text
    assert f"holds δ within {m['sea-oblique:worst']['delta_band_rad']:.2g} rad" in text
    radius_mm = 1e3 * m["sea-oblique:worst"]["payload_band_radius_m"]
    assert f"the payload within {radius_mm:.1f} mm" in text
    v_off = m["landing-nocomp:mean_abs"]["touchdown_velocity_m_per_s"]
    v_on = m["landing:mean_abs"]["touchdown_velocity_m_per_s"]
    assert f"from {v_off:.2g} m/s to {v_on:.3g} m/s" in text
    # docs/controllers.md quotes the same landing, with its worst cases and the ratio
    doc = " ".join((Path(__file__).resolve().parents[1] / "docs" / "controllers.md")
                   .read_text(encoding="utf-8").split())  # fmt: skip
    def worst_abs(sid: str) -> float:
        key = "touchdown_velocity_m_per_s"
        return max(abs(m[f"{sid}:worst"][key]), abs(m[f"{sid}:best"][key]))

    worst_off, worst_on = worst_abs("landing-nocomp"), worst_abs("landing")
    assert (f"from {v_off:.2g} m/s (mean of 20 deck phases, up to {worst_off:.2g} m/s) to "
            f"{v_on:.3g} m/s (at most {worst_on:.3g} m/s), against the profile's 0.01 m/s "
            f"approach: ×{v_off / v_on:.1f}") in doc


def test_report_html_opens_in_a_real_browser(reproduced):
    """report.html: self-contained (nothing fetched), loads in headless Chromium with no
    console message, draws its charts, and shows the claims, the time series and the
    figures."""
    import re

    from browser import check_page, open_page

    out, _, results = reproduced
    page_text = (out / "report.html").read_text(encoding="utf-8")
    assert not re.search(r"(src|href)=[\"']?(https?:)?//", page_text)  # offline
    assert page_text.count("data:image/png;base64,") == len(list(out.glob("*.png")))
    page = open_page(out / "report.html")
    check_page(page, ["claims", "timeseries", "run-select", "charts", "figures", "lightbox"])
    assert len(page_text.encode()) < 3_000_000  # 11.6 MB before issue 18; 2.58 MB after
    assert page.dom.count("<option") == len(results)
    drawn = [int(n) for n in re.findall(r'data-points="(\d+)"', page.dom)]
    assert len(drawn) >= 4 and min(drawn) > 100


def test_docs_figures_are_what_reproduce_draws(reproduced):
    """docs/figures holds reproduce's figures as reproduce draws them now
    (`scripts/docs_figures.py` regenerates them): same size, pixels within rendering
    noise."""
    import importlib.util

    import matplotlib.pyplot as plt

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("docs_figures",
                                                  root / "scripts" / "docs_figures.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    out, _, _ = reproduced
    for name in module.FROM_REPRODUCE:
        docs = plt.imread(root / "docs" / "figures" / name)
        now = plt.imread(out / name)
        assert docs.shape == now.shape, (name, docs.shape, now.shape,
                                         "run python scripts/docs_figures.py")
        diff = float(np.abs(docs[..., :3] - now[..., :3]).mean())
        assert diff < 0.01, (name, diff, "run python scripts/docs_figures.py")
