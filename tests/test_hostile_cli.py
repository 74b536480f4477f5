"""Hostile and rough-edge inputs of the command line (issue 18): seeds, ids, titles,
scenario bounds, user controllers given as classes, outputs over inputs, help and hints.

Each case ends in exit 2 with one line naming the field, or in the documented result.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from seacrane.cli import main
from seacrane.loop.result import SimulationResult

ROOT = Path(__file__).resolve().parents[1]


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


def _short_sea(tmp_path, seed_line: str = "seed = 7\n") -> str:
    """sea-oblique's sea, 2 s long, planar (fast)."""
    p = tmp_path / "sea.toml"
    p.write_text(_short_sea_text(seed_line))
    return str(p)


def _short_sea_text(seed_line: str = "seed = 7\n") -> str:
    return ('id = "sea"\n' + seed_line + 'duration = 2.0\nband_start = 1.0\n'
            '[ship]\nkind = "sea"\nhs = 4.0\ntp = 10.0\nheading_deg = 135.0\n'
            'model_scale = 25.0\n[ship.hull]\nlength = 120.0\nbeam = 40.0\n'
            'draught = 6.0\nblock_coefficient = 0.8\nmetacentric_height = 5.0\n'
            '[simulation]\nintegrator_step = 0.005\n')


class TestSeeds:
    """``--seed`` replaces the file's seed before the sea is drawn from it."""

    def _run(self, scenario, out, *extra):
        assert main(["run", scenario, "--out", str(out), *extra]) == 0
        return SimulationResult.from_npz(out / "sea.npz")

    def test_seed_changes_the_sea_and_is_recorded(self, tmp_path, capsys):
        sc = _short_sea(tmp_path)
        a = self._run(sc, tmp_path / "a", "--seed", "1")
        b = self._run(sc, tmp_path / "b", "--seed", "2")
        again = self._run(sc, tmp_path / "c", "--seed", "1")
        assert not np.array_equal(a["ship_roll"], b["ship_roll"]), "seeds 1, 2: same sea"
        for k in a:
            assert np.array_equal(a[k], again[k], equal_nan=True), k
        assert (a.meta["seed"], b.meta["seed"]) == (1, 2)

    def test_seed_equal_to_the_files_is_the_files_run(self, tmp_path, capsys):
        sc = _short_sea(tmp_path)
        a = self._run(sc, tmp_path / "a")
        b = self._run(sc, tmp_path / "b", "--seed", "7")
        for k in a:
            assert np.array_equal(a[k], b[k], equal_nan=True), k

    def test_compare_seed_changes_the_sea(self, tmp_path, capsys):
        sc = _short_sea(tmp_path)
        rows = []
        for seed in ("1", "2"):
            out = tmp_path / seed
            assert main(["compare", sc, "--controllers", "fsmc", "--seed", seed,
                         "--out", str(out)]) == 0
            rows.append((out / "sea.compare.csv").read_text())
        assert rows[0] != rows[1]
        assert "same seed (2)" in (tmp_path / "2" / "sea.compare.md").read_text()

    @pytest.mark.parametrize("seed", ["-1", str(2**63)])
    def test_bad_seed_one_line(self, tmp_path, capsys, seed):
        assert main(["run", _short_sea(tmp_path), "--seed", seed,
                     "--out", str(tmp_path / "o")]) == 2
        assert _one_line(capsys.readouterr().err).startswith("seacrane: error: --seed:")



_CLASSES = '''
class Idle:
    """No force at all (a constructor without arguments)."""

    def reset(self):
        pass

    def step(self, m):
        return 0.0


class Tuned:
    """No force, built for the scenario."""

    def __init__(self, scenario):
        self.target = scenario.target_payload_y

    def reset(self):
        pass

    def step(self, m):
        return 0.0


class Picky:
    def __init__(self, scenario, gains):
        pass

    def reset(self):
        pass

    def step(self, m):
        return 0.0
'''


class TestUserControllerClasses:
    """A controller class named as ``file.py:Class`` is a factory (issue 18: exit 3)."""

    def _scenario(self, tmp_path):
        p = tmp_path / "short.toml"
        p.write_text('id = "short"\nduration = 0.5\nband_start = 0.2\n[ship]\nkind = "harmonic"\n')
        return str(p)

    @pytest.mark.parametrize("name", ["Idle", "Tuned"])
    def test_class_runs(self, tmp_path, capsys, name):
        (tmp_path / "ctl.py").write_text(_CLASSES)
        assert main(["run", self._scenario(tmp_path), "--controller",
                     f"{tmp_path / 'ctl.py'}:{name}", "--out", str(tmp_path / "o")]) == 0
        result = SimulationResult.from_npz(tmp_path / "o" / "short.npz")
        assert np.all(result["force_command"][1:] == 0.0)

    def test_example_class_equals_its_factory(self, tmp_path, capsys):
        from seacrane.loop.simulate import simulate
        from seacrane.study.scenarios import load_scenario

        example = ROOT / "examples" / "user_controller.py"
        sc = load_scenario(self._scenario(tmp_path))
        a = simulate(sc, f"{example}:PythonPd")
        b = simulate(sc, f"{example}:make_python_pd")
        assert a.ok and np.array_equal(a["payload_y"], b["payload_y"])

    def test_class_with_other_constructor_one_line(self, tmp_path, capsys):
        (tmp_path / "ctl.py").write_text(_CLASSES)
        assert main(["run", self._scenario(tmp_path), "--controller",
                     f"{tmp_path / 'ctl.py'}:Picky", "--out", str(tmp_path / "o")]) == 2
        line = _one_line(capsys.readouterr().err)
        assert line.startswith("seacrane: error: --controller:") and "constructor" in line


class TestCliRoughEdges:
    """Empty lists, hints for near-miss names, the help texts."""

    @pytest.mark.parametrize("argv, field", [
        (["reproduce", "--only", ""], "--only"),
        (["reproduce", "--only", " , "], "--only"),
        (["compare", "fig5", "--controllers", ""], "--controllers"),
        (["compare", "fig5", "--controllers", ","], "--controllers"),
        (["run", "fig5", "--controller", ""], "--controller"),
    ])
    def test_empty_list_is_refused(self, tmp_path, capsys, argv, field):
        assert main([*argv, "--out", str(tmp_path / "o")]) == 2
        assert _one_line(capsys.readouterr().err).startswith(f"seacrane: error: {field}:")
        assert not (tmp_path / "o").exists()

    @pytest.mark.parametrize("command", ["run", "compare"])
    def test_help_lists_every_builtin_controller(self, capsys, command):
        from seacrane.control.dispatch import CONTROLLERS

        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        for name in CONTROLLERS:
            assert f" {name}," in text or f" {name} " in text, name

    def test_scenarios_lists_the_full_scale_runs(self, capsys):
        from seacrane.study.reproduce import FULL_SCALE

        assert main(["scenarios"]) == 0
        out = capsys.readouterr().out
        for sid in FULL_SCALE:
            assert f"{sid}-full-scale " in out and "reproduce only" in out

    @pytest.mark.parametrize("argv, hint", [
        (["run", "fig5", "--controller", "lqr3d"], "'lqr-3d'"),
        (["compare", "fig5", "--controllers", "fsmc,fsmc3d"], "'fsmc-3d'"),
        (["run", "fig55"], "'fig5'"),
    ])
    def test_near_miss_names_hint(self, tmp_path, capsys, argv, hint):
        assert main([*argv, "--out", str(tmp_path / "o")]) == 2
        assert f"(did you mean {hint}?)" in _one_line(capsys.readouterr().err)

    def test_run_names_the_controller_it_used(self, tmp_path, capsys):
        sc = _scenario_file(tmp_path, 'id = "s"\nduration = 6.0\ntitle = "FSMC on a '
                            'harmonic roll"\n[ship]\nkind = "harmonic"\n')
        assert main(["run", sc, "--controller", "lqr", "--out", str(tmp_path / "o")]) == 0
        first, second = capsys.readouterr().out.splitlines()[:2]
        assert first.startswith("s with controller lqr (instead of the scenario's own)")
        assert second.split() == ["controller:", "lqr", "(recorded", "in", "the", "run's",
                                  "metadata)"]
        assert SimulationResult.from_npz(tmp_path / "o" / "s.npz").meta["controller"] == "lqr"
        assert main(["run", sc, "--out", str(tmp_path / "p")]) == 0
        assert "instead" not in capsys.readouterr().out

    def test_only_unknown_id_hints(self, tmp_path, capsys):
        assert main(["reproduce", "--only", "fig5,fig-5x", "--out", str(tmp_path / "o")]) == 2
        assert "did you mean" in _one_line(capsys.readouterr().err)


class TestScenarioBounds:
    """Values valid alone, meaningless together or beyond what the docs say."""

    @pytest.mark.parametrize("extra", ["", "band_start = 5.0\n", "band_start = 3.0\n"])
    def test_run_not_longer_than_band_start(self, tmp_path, capsys, extra):
        p = tmp_path / "s.toml"
        p.write_text('id = "s"\nduration = 3.0\n' + extra)
        assert main(["run", str(p), "--out", str(tmp_path / "o")]) == 2
        line = _one_line(capsys.readouterr().err)
        assert "band_start: must be below the duration (3 s)" in line
        assert ("default 5 s" in line) == (not extra)
        assert not (tmp_path / "o").exists()

    def test_band_start_below_a_short_duration_runs(self, tmp_path, capsys):
        p = tmp_path / "s.toml"
        p.write_text('id = "s"\nduration = 3.0\nband_start = 2.0\n')
        assert main(["run", str(p), "--out", str(tmp_path / "o")]) == 0
        metrics = json.loads((tmp_path / "o" / "s.metrics.json").read_text())
        assert metrics["payload_band_m"] is not None

    @pytest.mark.parametrize("heading, code", [(400.0, 2), (-361.0, 2), (360.0, 0),
                                               (-90.0, 0)])
    def test_heading_range(self, tmp_path, capsys, heading, code):
        sc = _scenario_file(tmp_path, _short_sea_text().replace("heading_deg = 135.0",
                                                                f"heading_deg = {heading}"))
        assert main(["check", sc]) == code
        if code:
            line = _one_line(capsys.readouterr().err)
            assert "ship.heading_deg: must be in [-360, 360] deg" in line

    @pytest.mark.parametrize("body, field", [
        ("[crane]\ncrane_height = 1.0\nrope_length = 1.2\n", "crane.rope_length"),
        ("[crane]\ncrane_height = 0.5\n", "crane.rope_length"),
        ("[controller.nominal]\nrope_length = 1.5\n", "controller.nominal.rope_length"),
    ])
    def test_rope_longer_than_the_crane_is_refused(self, tmp_path, capsys, body, field):
        sc = _scenario_file(tmp_path, 'id = "s"\nduration = 6.0\n' + body)
        assert main(["check", sc]) == 2
        line = _one_line(capsys.readouterr().err)
        assert f"s.toml: {field}: must be at most" in line and "crane_height" in line

    def test_rope_as_long_as_the_crane_is_fine(self, tmp_path, capsys):
        sc = _scenario_file(tmp_path, 'id = "s"\nduration = 6.0\n[crane]\nrope_length = 1.0\n')
        assert main(["check", sc]) == 0

    def test_every_documented_bound_is_the_fields_own(self, tmp_path):
        """Both ends of each `BOUNDS` row (the docs/inputs.md table) are accepted, or refused
        only for a relation to another field: never by the field's own narrower range
        (``hoist.time_constant`` was documented as [0, 100] s and refused above 10 s)."""
        import copy
        import re

        from seacrane.errors import SeacraneInputError
        from seacrane.study.scenarios import BOUNDS, builtin_data, parse_scenario

        t = np.arange(0.0, 30.0, 0.01)
        (tmp_path / "roll.csv").write_text("time,roll\n" + "".join(
            f"{a:.2f},{0.02 * np.sin(1.25 * a):.6f}\n" for a in t))
        bases = [builtin_data(b) for b in ("fig5", "exp3", "sea-oblique", "landing",
                                           "harmonic-3d", "hoist-transfer", "fig4")]
        bases.append({"id": "rec", "ship": {"kind": "recorded", "file": "roll.csv",
                                            "smoothing": 0.0}})
        integers = {"ship.n_components"}

        def value(path, end, old):
            if path.endswith("prediction_steps") or path in integers:
                end = int(end)
            if path.endswith("_range"):
                return [end, end + abs(end) + 1.0] if end == old[0] or end < 0 or (
                    end == BOUNDS[path][0]) else [end / 2, end]
            if isinstance(old, list) or path.endswith(("process_noise", "initial_covariance")):
                return [end] * 3
            return end

        mismatches = []
        for path, (lo, hi, _) in BOUNDS.items():
            own = re.compile(rf"^{re.escape(path)}(\[\d+\])?: must be (an integer )?"
                             rf"(in [\[(]|[<>]=? ?-?\d)")
            for end in (lo, hi):
                refusals = []
                for base in bases:
                    data = copy.deepcopy(base)
                    *parents, key = path.split(".")
                    node = data
                    for part in parents:
                        node = node.setdefault(part, {})
                    old = node.get(key, [lo, hi] if path.endswith("_range") else None)
                    node[key] = value(path, end, old)
                    try:
                        parse_scenario(data, folder=tmp_path)
                    except SeacraneInputError as exc:
                        refusals.append(str(exc))
                    else:
                        break
                else:
                    mine = [m for m in refusals if own.match(m)]
                    if mine:
                        mismatches.append(mine[0])
                    elif all("unknown key" in m for m in refusals):
                        mismatches.append(f"{path} = {end:g}: no base scenario takes it")
        assert not mismatches, "\n".join(mismatches)


def _scenario_file(tmp_path, body: str, name: str = "s.toml") -> str:
    p = tmp_path / name
    p.write_text(body, encoding="utf-8")
    return str(p)


class TestIds:
    """Ids name files: the whole string must be letters, digits, '-' or '_'."""

    @pytest.mark.parametrize("sid", ["fz\n", "fz\r", "a b", "\u00e9t\u00e9", "x" * 65, "-x",
                                     "a/b", ""])
    def test_bad_scenario_id_one_line_no_files(self, tmp_path, capsys, sid):
        sc = _scenario_file(tmp_path, f"id = {json.dumps(sid)}\nduration = 6.0\n")
        out = tmp_path / "o"
        assert main(["run", sc, "--out", str(out)]) == 2
        assert _one_line(capsys.readouterr().err).startswith("seacrane: error: s.toml: id:")
        assert not out.exists() or not any(out.iterdir())

    def test_api_refuses_a_newline_id(self):
        from dataclasses import replace

        from seacrane.errors import SeacraneInputError
        from seacrane.study.scenarios import load_scenario

        with pytest.raises(SeacraneInputError, match="^id:"):
            replace(load_scenario("fig5"), id="fz\n")

    def test_campaign_id_with_newline(self, tmp_path, capsys):
        camp = _scenario_file(tmp_path, '[campaign]\nid = "fz\\n"\nbase = "fig5"\nsamples = 2\n'
                              'controllers = ["fsmc"]\ncriterion = "payload_band_m <= 0.02"\n',
                              "c.toml")
        assert main(["check", camp]) == 2
        assert "campaign.id" in _one_line(capsys.readouterr().err)


class TestTitles:
    """Titles reach terminals and figures: one bounded line of printable text."""

    @pytest.mark.parametrize("title, what", [
        ("red \u001b[31malert", "U+001B"),
        ("bell \u0007", "U+0007"),
        ("two\nlines", "U+000A"),
        ("rtl \u202eoverride", "U+202E"),
        ("x" * 201, "at most 200 characters"),
    ])
    def test_bad_title_one_line(self, tmp_path, capsys, title, what):
        sc = _scenario_file(tmp_path, f'id = "s"\nduration = 6.0\ntitle = {json.dumps(title)}\n')
        assert main(["run", sc, "--out", str(tmp_path / "o")]) == 2
        line = _one_line(capsys.readouterr().err)
        assert line.startswith("seacrane: error: s.toml: title:") and what in line
        assert "\u001b" not in line and "\u0007" not in line

    def test_paper_note_too(self, tmp_path, capsys):
        sc = _scenario_file(tmp_path, 'id = "s"\npaper = "Fig. \\u001b[2J5"\n')
        assert main(["check", sc]) == 2
        assert "s.toml: paper:" in _one_line(capsys.readouterr().err)

    def test_unicode_title_of_200_characters_is_fine(self, tmp_path, capsys):
        sc = _scenario_file(tmp_path, f'id = "s"\nduration = 6.0\ntitle = "{"δ≈" * 100}"\n')
        assert main(["check", sc]) == 0

    def test_huge_title_refused_at_once(self, tmp_path, capsys):
        import time

        sc = _scenario_file(tmp_path, 'id = "s"\ntitle = "' + "a" * 500_000 + '"\n')
        start = time.perf_counter()
        assert main(["run", sc, "--out", str(tmp_path / "o")]) == 2
        assert time.perf_counter() - start < 5.0
        assert "title: must be at most 200 characters" in _one_line(capsys.readouterr().err)

    def test_scenario_file_size_bound(self, tmp_path, capsys):
        sc = _scenario_file(tmp_path, 'id = "s"\n' + "# padding\n" * 120_000)
        assert main(["check", sc]) == 2
        line = _one_line(capsys.readouterr().err)
        assert "scenario" in line and "1048576" in line

    def test_campaign_title_with_escape(self, tmp_path, capsys):
        camp = _scenario_file(tmp_path, '[campaign]\nid = "c"\ntitle = "\\u001b]0;pwned\\u0007"'
                              '\nbase = "fig5"\nsamples = 2\ncontrollers = ["fsmc"]\n'
                              'criterion = "payload_band_m <= 0.02"\n', "c.toml")
        assert main(["check", camp]) == 2
        assert "campaign.title" in _one_line(capsys.readouterr().err)


class TestOutputsOverInputs:
    """An output file must never replace a file the run reads."""

    def _record(self, folder, name="roll.csv"):
        t = np.arange(0.0, 8.0, 0.01)
        text = "time,roll\n" + "".join(f"{a:.2f},{0.02 * np.sin(1.25 * a):.6f}\n" for a in t)
        (folder / name).write_text(text)
        return text

    def test_run_into_the_input_folder_keeps_the_record(self, tmp_path, capsys):
        text = self._record(tmp_path)
        sc = _scenario_file(tmp_path, 'id = "roll"\nduration = 6.0\n[ship]\nkind = "recorded"\n'
                            'file = "roll.csv"\nsmoothing = 0.0\n')
        for out in (tmp_path, tmp_path / "link"):
            if out.name == "link":
                out.symlink_to(tmp_path, target_is_directory=True)
            assert main(["run", sc, "--out", str(out)]) == 2
            line = _one_line(capsys.readouterr().err)
            assert line.startswith("seacrane: error: --out:") and "ship.file" in line
            assert (tmp_path / "roll.csv").read_text() == text
        assert not (tmp_path / "roll.npz").exists()

    def test_run_elsewhere_or_other_id_is_fine(self, tmp_path, capsys):
        self._record(tmp_path)
        sc = _scenario_file(tmp_path, 'id = "rec"\nduration = 6.0\n[ship]\nkind = "recorded"\n'
                            'file = "roll.csv"\nsmoothing = 0.0\n')
        assert main(["run", sc, "--out", str(tmp_path)]) == 0
        assert (tmp_path / "rec.csv").exists()

    def test_compare_keeps_the_record(self, tmp_path, capsys):
        text = self._record(tmp_path, "x.compare.csv")
        sc = _scenario_file(tmp_path, 'id = "x"\nduration = 6.0\n[ship]\nkind = "recorded"\n'
                            'file = "x.compare.csv"\nsmoothing = 0.0\n')
        assert main(["compare", sc, "--controllers", "fsmc", "--out", str(tmp_path)]) == 2
        assert "ship.file" in _one_line(capsys.readouterr().err)
        assert (tmp_path / "x.compare.csv").read_text() == text

    def test_run_keeps_the_scenario_file(self, tmp_path, capsys):
        sc = _scenario_file(tmp_path, 'id = "s"\nduration = 6.0\n', "s.metrics.json")
        body = (tmp_path / "s.metrics.json").read_text()
        # a scenario given by path need not end in .toml when the file exists
        assert main(["run", sc, "--out", str(tmp_path)]) == 2
        assert "--out:" in _one_line(capsys.readouterr().err)
        assert (tmp_path / "s.metrics.json").read_text() == body


class TestRaoUnits:
    """A roll RAO table in deg/m is refused naming the table and the likely cause."""

    def _table(self, tmp_path, per_degree: bool) -> None:
        from importlib import resources

        text = (resources.files("seacrane") / "data" / "example_rao.csv").read_text()
        rows = []
        for line in text.splitlines():
            parts = line.split(",")
            if per_degree and len(parts) == 5 and parts[2] in ("roll", "pitch"):
                parts[3] = repr(float(parts[3]) * 180.0 / np.pi)
            rows.append(",".join(parts))
        (tmp_path / "rao.csv").write_text("\n".join(rows) + "\n")

    @pytest.mark.parametrize("per_degree", [True, False])
    def test_deg_per_m_table(self, tmp_path, capsys, per_degree):
        self._table(tmp_path, per_degree)
        sc = _scenario_file(tmp_path, 'id = "s"\nduration = 6.0\n[ship]\nkind = "sea"\n'
                            'hs = 2.0\ntp = 10.0\nheading_deg = 90.0\nrao_file = "rao.csv"\n')
        code = main(["check", sc])
        if not per_degree:
            assert code == 0
            return
        assert code == 2
        line = _one_line(capsys.readouterr().err)
        assert "s.toml: ship.rao_file: 'rao.csv'" in line and "deg/m" in line
        assert "hull" not in line


class TestCompareMetrics:
    """``compare --metrics`` picks the table's columns; the default is a readable subset."""

    def _columns(self, md_path):
        header = next(line for line in md_path.read_text().splitlines()
                      if line.startswith("| controller |"))
        return [c.strip().split(" [")[0] for c in header.strip("|").split("|")][1:]

    @pytest.mark.parametrize("flag, expect", [
        (None, ["payload_band_m", "sway_band_rad", "settle_time_s", "peak_sway_rad",
                "peak_force_N", "control_tv_N"]),
        ("peak_force_N, payload_band_m", ["peak_force_N", "payload_band_m"]),
        ("all", None),
    ])
    def test_columns(self, tmp_path, capsys, flag, expect):
        from seacrane.loop.metrics import METRICS

        sc = _scenario_file(tmp_path, 'id = "s"\nduration = 6.0\n')
        argv = ["compare", sc, "--controllers", "fsmc,lqr", "--out", str(tmp_path / "o")]
        assert main(argv + ([] if flag is None else ["--metrics", flag])) == 0
        assert self._columns(tmp_path / "o" / "s.compare.md") == (expect or list(METRICS))
        csv_header = (tmp_path / "o" / "s.compare.csv").read_text().splitlines()[0]
        assert csv_header.count(",") == len(METRICS)  # the CSV keeps every metric

    def test_landing_default_has_the_touchdown(self):
        from seacrane.study.compare import default_metrics
        from seacrane.study.scenarios import load_scenario

        chosen = default_metrics(load_scenario("landing"), ["fsmc-3d"])
        assert {"touchdown_velocity_m_per_s", "hoist_travel_m", "delta_band_rad"} <= set(chosen)

    @pytest.mark.parametrize("flag, what", [("peak_forse_N", "did you mean 'peak_force_N'?"),
                                            ("", "give at least one metric"),
                                            ("peak_force_N,peak_force_N", "named twice")])
    def test_bad_metrics_one_line(self, tmp_path, capsys, flag, what):
        assert main(["compare", "fig4", "--metrics", flag, "--out", str(tmp_path / "o")]) == 2
        line = _one_line(capsys.readouterr().err)
        assert line.startswith("seacrane: error: --metrics:") and what in line
        assert not (tmp_path / "o").exists()


class TestSchemaDoc:
    """The scenario schema the README points to names every key the loader accepts."""

    def test_every_accepted_key_is_in_the_schema_docstring(self):
        import re
        from dataclasses import fields

        import seacrane.study.scenarios as sc
        from seacrane.loop.config import CRITERIA_KEYS
        from seacrane.plant.vessel import ParametricHull

        doc = sc.__doc__
        schema = doc[doc.index("Schema"):]
        words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", schema))
        sections = set(re.findall(r"^\s*\[([a-z_.0-9]+)\]", schema, re.MULTILINE))
        accepted = {
            "": sc._TOP_KEYS, "crane": sc._CRANE_KEYS,
            "ship": set().union(*sc._SHIP_KEYS.values()),
            "ship.hull": {f.name for f in fields(ParametricHull) if f.init} - {"speed",
                                                                                "gravity"},
            "controller": sc._CONTROLLER_KEYS, "hoist": sc._HOIST_KEYS,
            "landing": sc._LANDING_KEYS, "controller_3d": sc._CONTROLLER_3D_KEYS,
            "estimator": sc._ESTIMATOR_KEYS, "sensors": sc._SENSOR_KEYS,
            "simulation": sc._SIM_KEYS, "criteria": set(CRITERIA_KEYS),
            "rig": set(sc._RIG_PARTS) | {"delay_samples"},
            **{f"rig.{part}": {f.name for f in fields(cls)} for part, cls in
               sc._RIG_PARTS.items()},
        }
        missing = [f"{sec}.{key}".strip(".") for sec, keys in accepted.items()
                   for key in sorted(keys) if key not in words]
        missing += [f"[{sec}]" for sec in sorted(sc._SECTIONS) if sec not in sections]
        assert not missing, f"not in the schema of seacrane.study.scenarios: {missing}"


class TestOutputsOverUserFiles:
    """run and compare never replace a file seacrane did not write (a user's fig4.csv in
    --out); their own files from an earlier run they replace."""

    @pytest.mark.parametrize("ext", ["csv", "png", "metrics.json", "mat", "npz"])
    def test_run_refuses_to_replace_a_users_file(self, tmp_path, capsys, ext):
        from seacrane.cli import main

        out = tmp_path / "o"
        out.mkdir()
        mine = out / f"fig4.{ext}"
        mine.write_text("user data")
        assert main(["run", "fig4", "--format", "csv,npz,mat", "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--out" in err[0] and f"fig4.{ext}" in err[0], err
        assert mine.read_text() == "user data"

    def test_run_and_compare_replace_their_own_files(self, tmp_path, capsys):
        from seacrane.cli import main

        out = tmp_path / "o"
        for _ in range(2):
            assert main(["run", "fig4", "--format", "csv,npz,mat", "--out", str(out)]) == 0
            assert main(["compare", "fig4", "--controllers", "fsmc,lqr", "--out",
                         str(out)]) == 0
        (out / "fig4.compare.md").write_text("my notes")
        assert main(["compare", "fig4", "--controllers", "fsmc,lqr", "--out", str(out)]) == 2
        assert (out / "fig4.compare.md").read_text() == "my notes"
