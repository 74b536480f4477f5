"""`seacrane tune`: realisations, objective, optimiser, checkpoint/resume, outputs."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from seacrane.campaign import tune as tn
from seacrane.cli import main
from seacrane.errors import SeacraneInputError
from seacrane.io import toml_text, written_by_seacrane
from seacrane.loop.simulate import RunSummary
from seacrane.study.scenarios import builtin_data, load_scenario

ROOT = Path(__file__).resolve().parents[1]
USER_PD = f"{ROOT / 'examples' / 'user_controller.py'}:make_tunable_pd"


def _short_fig5(folder: Path, duration: float = 6.0, band_start: float = 3.0) -> Path:
    """fig5 cut to a few seconds (band metrics after band_start), as a scenario file."""
    data = builtin_data("fig5")
    data.update(id="fig5-short", duration=duration, band_start=band_start)
    path = folder / "fig5-short.toml"
    path.write_text(toml_text(data))
    return path


@pytest.fixture(scope="module")
def short(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _short_fig5(tmp_path_factory.mktemp("tune"))


def _spec(problem: tn.Problem, source: Path, controller: str = "fsmc", **kw) -> tn.TuneSpec:
    args = dict(gains="controller.k1,controller.k2", population=5, generations=2,
                realisations=8, held_out=8)
    args.update(kw)
    return tn.build_spec(str(source), controller, problem, **args)


# ---------------------------------------------------------------------------------------
# the pieces


def test_toml_text_round_trips_through_tomllib():
    doc = {"id": "x", "seed": 3, "duration": 0.1 + 0.2, "title": 'a"b\\c\x7f\x01é\n',
           "crane": {"m": 1e-300, "big": float("inf")}, "ship": {"hull": {"length": 1.5}},
           "hoist": {"profile": [[0.0, 0.7], [4.0, 0.9]]}, "odd key": {"x.y": True},
           "empty": {}, "flags": [True, False], "inline": [{"a": 1}]}
    text = toml_text(doc, header="Written by seacrane tune\nsecond line")
    assert text.startswith("# Written by seacrane tune\n# second line\n")
    assert tomllib.loads(text) == doc


def test_written_by_seacrane_knows_the_tune_outputs(tmp_path):
    own = tmp_path / "a.toml"
    own.write_text(toml_text({"id": "a"}, header="Written by seacrane tune"))
    theirs = tmp_path / "b.toml"
    theirs.write_text('id = "b"\n')
    ckpt = tmp_path / "c.json"
    ckpt.write_text(json.dumps({"format": "seacrane-tune-checkpoint", "x": ["y"] * 30000}))
    other = tmp_path / "d.json"
    other.write_text(json.dumps({"format": "mine", "x": ["y"]}))
    html = tmp_path / "report.html"
    html.write_text('<!DOCTYPE html>\n<html><head><meta name="generator" content="seacrane 1">')
    mine = tmp_path / "mine.html"
    mine.write_text("<html>my notes</html>")
    assert written_by_seacrane(own) and written_by_seacrane(ckpt) and written_by_seacrane(html)
    assert not (written_by_seacrane(theirs) or written_by_seacrane(other)
                or written_by_seacrane(mine))


def test_registry_and_default_bounds():
    sc = load_scenario("fig5")
    by = {t.path: t for t in tn.default_tunables("fsmc", sc)}
    assert set(by) == {"controller.k1", "controller.k2", "controller.switching_gain",
                       "controller.boundary_layer", "controller.saturation_width"}
    assert by["controller.k1"].low == pytest.approx(0.183)
    assert by["controller.k1"].high == pytest.approx(18.3) and by["controller.k1"].scale == "log"
    lqr = {t.path: t for t in tn.default_tunables("lqr", sc)}
    assert "controller.lqr.r_force" not in lqr  # only Q/r matters: r stays
    assert lqr["controller.lqr.q_sway_rate"].scale == "lin"  # its value is 0
    three = {t.path for t in tn.default_tunables("fsmc-3d", load_scenario("sea-oblique"))}
    assert {"controller_3d.k1", "controller_3d.saturation_width"} <= three
    for name in ("smc", "smc-sign", "bl-smc", "pd", "zvd", "lqr-3d"):
        assert tn.default_tunables(name, sc)
    t = tn.Tunable("x", 0.1, 10.0, "log")
    assert t.from_unit(t.to_unit(2.5)) == pytest.approx(2.5, rel=1e-14)


def test_every_builtin_controller_builds_at_both_ends_of_every_default_bound():
    from seacrane.control.dispatch import CONTROLLERS, make_controller

    planar, oblique = load_scenario("fig5"), load_scenario("sea-oblique")
    for name in CONTROLLERS:
        sc = oblique if name.endswith("-3d") else planar
        for t in tn.default_tunables(name, sc):
            for v in (t.low, t.high):
                make_controller(name, tn.apply_values(sc, {t.path: v}))


@pytest.mark.parametrize("text, needle", [
    ("controller.k1=5:1", "lower < upper"),
    ("controller.k1=0:1", "log scale needs lower > 0"),
    ("controller.kk=1:2", "not a tuned gain"),
    ("controller.k1=1", "cannot read"),
    ("controller.k1=1:2:cubic", "'log' or 'lin'"),
    ("controller.k1=1:2,controller.k1=1:3", "twice"),
    ("controller.k1=1e-9:2", "schema's bound"),
])
def test_bad_bounds_name_the_option(text, needle):
    tun = tn.default_tunables("fsmc", load_scenario("fig5"))
    with pytest.raises(SeacraneInputError, match=needle) as exc:
        tn.parse_bounds(text, tun)
    assert str(exc.value).startswith("--bounds:")


def test_bounds_override_and_apply_values():
    sc = load_scenario("fig5")
    tun = tn.parse_bounds("controller.k2=1:20:lin", tn.default_tunables("fsmc", sc))
    k2 = next(t for t in tun if t.path == "controller.k2")
    assert (k2.low, k2.high, k2.scale) == (1.0, 20.0, "lin")
    s2 = tn.apply_values(sc, {"controller.k1": 2.0, "controller.lqr.q_sway": 3.0,
                             "controller_3d.k2": 4.0})
    assert s2.controller.k1 == 2.0 and s2.lqr.q_sway == 3.0 and s2.controller_3d.k2 == 4.0
    assert s2.controller.k2 == sc.controller.k2 and sc.controller.k1 == 1.83


def _summary(ok: bool, band: float, tv: float) -> RunSummary:
    m = {"payload_band_m": band, "sway_band_rad": 0.0, "control_tv_N": tv,
         "gantry_control_tv_N": 0.0}
    return RunSummary("ok" if ok else "diverged", "", m if ok else {})


def test_the_objective_is_lexicographic_success_then_force(short):
    problem, _ = tn.load_problem(str(short), "fsmc", 2, 1, 0)

    def score(bands, tvs, ok=None):
        ok = ok or [True] * len(bands)
        runs = [_summary(o, b, t) for o, b, t in zip(ok, bands, tvs, strict=True)]
        return tn.objective_value(runs, problem, "success", tv_ref=100.0).objective

    good, bad = 0.001, 1.0  # criterion payload_band_m <= 0.02
    # one more success beats any force saving
    assert score([good] * 10, [1e9] * 10) < score([good] * 9 + [bad], [0.0] * 10)
    # among equal successes, less force variation wins
    assert score([good] * 10, [50.0] * 10) < score([good] * 10, [60.0] * 10)
    # a diverged run is a failure, and the worst tie-break
    assert score([good] * 9 + [bad], [50.0] * 10) < score(
        [good] * 10, [50.0] * 10, ok=[True] * 9 + [False])
    cv = tn.objective_value([_summary(True, b, 1.0) for b in np.linspace(0.0, 0.009, 10)],
                           problem, "cvar", 1.0, alpha=0.8)
    assert cv.objective == pytest.approx(np.mean([0.008, 0.009]))


def test_held_out_set_is_disjoint_from_the_tuning_set(short):
    problem, _ = tn.load_problem(str(short), "fsmc", 20, 30, 3)
    tuning = {sc.seed for sc in problem.tuning}
    held = {sc.seed for sc in problem.held_out}
    assert len(tuning) == 20 and len(held) == 30 and not tuning & held
    # the default spreads vary the plant, and hold the controller's nominal model
    masses = {sc.crane.payload_mass for sc in problem.tuning}
    assert len(masses) == 20 and min(masses) >= 0.8 and max(masses) <= 1.2
    assert {sc.nominal.crane.payload_mass for sc in problem.tuning} == {1.0}
    assert {sc.nominal.rope_length for sc in problem.tuning} == {0.7}


# ---------------------------------------------------------------------------------------
# the optimisation


def test_resume_equals_an_uninterrupted_tune_bit_for_bit(short, tmp_path):
    problem, sha = tn.load_problem(str(short), "fsmc", 6, 2, 0)
    spec = _spec(problem, short, realisations=6, held_out=2, source_sha256=sha)
    whole = tn.tune(spec, problem, checkpoint=tmp_path / "a.json")
    part = tmp_path / "b.json"
    with pytest.raises(tn.TuneStoppedError):
        tn.tune(spec, problem, checkpoint=part, stop_after_generations=2)
    recorded = json.loads(part.read_text())["evaluations"]
    assert len(recorded) == 2 * spec.population
    resumed = tn.tune(spec, problem, checkpoint=part, resume_from=part)
    assert resumed.simulated <= spec.population  # only the last generation ran again
    assert [(e.z, e.score) for e in resumed.evaluations] == [
        (e.z, e.score) for e in whole.evaluations]
    assert resumed.tuned == whole.tuned and resumed.tuned_score == whole.tuned_score
    assert resumed.best_per_generation == whole.best_per_generation
    # another spec's checkpoint is refused
    other = _spec(problem, short, realisations=6, held_out=2, seed=1, source_sha256=sha)
    with pytest.raises(SeacraneInputError, match="--resume: .*seed"):
        tn.tune(other, problem, resume_from=part)
    # the same seed, the same tune; another seed, another search
    again = tn.tune(spec, problem)
    assert [e.z for e in again.evaluations] == [e.z for e in whole.evaluations]
    assert [e.z for e in tn.tune(other, problem).evaluations] != [e.z for e in
                                                                  whole.evaluations]
    # the initial population holds the scenario's own gains, so tuned is never worse
    assert whole.tuned_score.objective <= whole.before_score.objective
    assert whole.evaluations[0].score == whole.before_score


def test_cmaes_runs_seeded(short):
    pytest.importorskip("cma")
    problem, sha = tn.load_problem(str(short), "fsmc", 4, 1, 0)
    spec = _spec(problem, short, method="cmaes", generations=1, realisations=4, held_out=1,
                 source_sha256=sha)
    a, b = tn.tune(spec, problem), tn.tune(spec, problem)
    assert len(a.evaluations) == 2 * spec.population
    assert [e.z for e in a.evaluations] == [e.z for e in b.evaluations]


def test_a_user_kernel_controller_with_tunable_is_tuned(tmp_path):
    short = _short_fig5(tmp_path, duration=3.5, band_start=3.0)
    problem, sha = tn.load_problem(str(short), USER_PD, 3, 2, 0)
    spec = tn.build_spec(str(short), USER_PD, problem, gains="kp,kd", population=5,
                        generations=1, realisations=3, held_out=2, source_sha256=sha)
    assert [g.path for g in spec.gains] == ["kp", "kd"]
    # interpreted: the same bits as compiled without a minute of compiling the user loop
    res = tn.tune(spec, problem, engine="interpreted")
    assert res.before == {"kp": 6.0, "kd": 6.0}  # the factory's keyword defaults
    assert len(res.evaluations) == 10 and res.tuned_score.objective <= res.before_score.objective
    held = tn.held_out_comparison(res, n_boot=200, engine="interpreted")
    assert held["controllers"][f"{USER_PD} (tuned)"]["success"]["n"] == 2
    with pytest.raises(SeacraneInputError, match="declares no TUNABLE"):
        tn.default_tunables(f"{ROOT / 'examples' / 'user_controller.py'}:make_kernel_pd",
                           problem.tuning[0])


# ---------------------------------------------------------------------------------------
# the command


def test_cli_tune_writes_everything_and_the_tuned_file_reproduces_it(short, tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["tune", str(short), "--controller", "fsmc", "--out", str(out), "--population",
            "5", "--generations", "2", "--realisations", "8", "--held-out", "8", "--gains",
            "controller.k1,controller.k2,controller.switching_gain", "--baselines", "lqr",
            "--quiet"]
    assert main(argv) == 0
    names = ["fig5-short-tuned.toml", "tune.md", "tune.json", "convergence.png",
             "report.html", "tune-checkpoint.json"]
    assert all((out / n).is_file() for n in names)
    doc = json.loads((out / "tune.json").read_text())
    md = (out / "tune.md").read_text()
    assert "held-out set" in md and "fsmc (tuned)" in md and "| lqr |" in md
    assert "<title>seacrane tune" in (out / "report.html").read_text()
    assert set(doc["tuning_seeds"]).isdisjoint(doc["held_out_seeds"])
    # the tuned file holds the tuned gains, and reproduces the reported tuning objective
    tuned = load_scenario(out / "fig5-short-tuned.toml")
    assert tuned.controller.k1 == doc["tuned"]["controller.k1"]
    assert tuned.controller.k2 == doc["tuned"]["controller.k2"]
    # K is tuned: the fuzzy universes the auto design lets follow K are written out as
    # evaluated, so that the file is the tuned controller (not a re-derived one)
    assert tuned.controller.switching_gain == doc["tuned"]["controller.switching_gain"]
    assert tuned.controller.fuzzy_gain_range == (10.0, 40.0)
    problem, _ = tn.load_problem(str(out / "fig5-short-tuned.toml"), "fsmc", 8, 8, 0)
    assert [s.seed for s in problem.tuning] == doc["tuning_seeds"]
    runs = tn.run_candidates(tn._Builder("fsmc"), problem.tuning, [{}])[0]
    tv_ref = json.loads((out / "tune-checkpoint.json").read_text())["tv_ref"]
    again = tn.objective_value(runs, problem, "success", tv_ref)
    assert again.objective == doc["tuning"]["tuned"]["objective"]
    # a second tune into the folder is refused; --resume serves it from the checkpoint
    capsys.readouterr()
    assert main(argv) == 2
    assert "--resume" in capsys.readouterr().err
    assert main([*argv, "--resume"]) == 0
    assert json.loads((out / "tune.json").read_text())["tuned"] == doc["tuned"]


def test_cli_tune_bad_input_is_one_line_exit_2(short, tmp_path, capsys):
    base = ["tune", str(short), "--controller", "fsmc", "--out", str(tmp_path / "o"),
            "--realisations", "2", "--held-out", "1", "--quiet"]
    for extra, needle in ((["--bounds", "controller.k1=3:1"], "--bounds"),
                          (["--bounds", "controller.k9=1:3"], "--bounds"),
                          (["--gains", "controller.zz"], "--gains"),
                          (["--population", "3"], "--population"),
                          (["--controller", "fsmcc"], "--controller"),
                          (["--resume"], "--resume")):
        assert main([*base, *extra]) == 2
        err = capsys.readouterr().err
        assert needle in err and len(err.strip().splitlines()) == 1, err
    typo = tmp_path / "typo.toml"
    typo.write_text('id = "t"\n[crane]\npayload_mas = 1.0\n')
    assert main(["tune", str(typo), "--controller", "fsmc", "--out", str(tmp_path / "p")]) == 2
    assert "payload_mass" in capsys.readouterr().err
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "tune.md").write_text("my notes\n")
    assert main([*base[:5], str(mine), *base[6:]]) == 2
    assert "did not write" in capsys.readouterr().err
    assert (mine / "tune.md").read_text() == "my notes\n"


def test_docs_tables_are_the_recorded_tunes():
    """docs/controllers.md quotes the tunes recorded in docs/tune/ (made by
    scripts/tune_tables.py from their tune.json), and each was a tune on held-out sets
    that the compared tunes share."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("tune_tables",
                                                  ROOT / "scripts" / "tune_tables.py")
    tables = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tables)
    doc = (ROOT / "docs" / "controllers.md").read_text(encoding="utf-8")
    assert tables.robustness_table() in doc
    if (ROOT / "docs" / "tune" / "obl-fsmc3d.json").is_file():
        assert tables.oblique_table() in doc
    for rows in (tables.ROBUSTNESS, getattr(tables, "OBLIQUE", [])):
        shas = {tables.load(name)["held_out_seeds_sha256"] for _, name, _ in rows
                if (ROOT / "docs" / "tune" / f"{name}.json").is_file()}
        assert len(shas) <= 1  # one held-out set per comparison
    readme = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    fsmc = tables.load("rob-fsmc")["held_out"]["controllers"]
    assert (f"P(payload band ≤ 5 mm) {fsmc['fsmc (before)']['success']['estimate']:.2f} to "
            f"{fsmc['fsmc (tuned)']['success']['estimate']:.2f}") in readme
    obl = tables.load("obl-fsmc3d")["held_out"]
    peak = {k: v["metrics"]["peak_force_N"]["estimate"] for k, v in obl["controllers"].items()}
    assert (f"({peak['fsmc-3d (tuned)']:.1f} against {peak['fsmc-3d (before)']:.1f} N)"
            in readme)
    gap = next(q for q in obl["paired"] if q["other"].startswith("lqr-3d (tuned"))
    band = gap["metrics"]["payload_band_radius_m"]["mean_difference"]["estimate"]
    assert f"holds the payload {band * 1e3:.1f} mm looser than the tuned 3-D LQR" in readme
