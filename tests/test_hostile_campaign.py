"""Hostile campaigns (issue 18): tampered results folders, provenance, user controllers
that misbehave, campaign budgets, ids and titles.

Every case ends in exit 2 with one line naming the field or the file, in a failed run of
the misbehaving controller (the campaign goes on), or in a recomputed chunk; never in a
traceback, an internal error (exit 3), a hang, a memory blow-up or wrong numbers with
exit 0.
"""

from __future__ import annotations

import json
import os
import shutil
import textwrap
from pathlib import Path

import pytest

pq = pytest.importorskip("pyarrow.parquet")

from seacrane.campaign.cli import main  # noqa: E402

CAMP = textwrap.dedent("""\
    [campaign]
    id = "hostile18"
    base = "fig5"
    seed = 3
    samples = 4
    controllers = ["fsmc", "pd"]
    criterion = "payload_band_m <= 0.004"
    chunk_size = 1
    bootstrap = 100

    [parameters]
    duration = 6.0
    "crane.rope_length" = { dist = "uniform", low = 0.5, high = 0.85 }
""")

UCAMP = (CAMP.replace('controllers = ["fsmc", "pd"]', 'controllers = ["fsmc", "ctl.py:x"]')
         .replace("payload_band_m <= 0.004", "peak_force_N <= 1e9")
         .replace("duration = 6.0", "duration = 0.5\nband_start = 0.1"))
"""A short campaign with a Python user controller (its runs are interpreted: slow)."""

PY_CTL = textwrap.dedent("""\
    GAIN = {gain}


    class C:
        name = "c"

        def reset(self):
            pass

        def step(self, m):
            {body}
            return GAIN


    x = C()
""")


def _errors(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith("seacrane: error")]


def _one_error(capsys, *needles: str) -> str:
    err = capsys.readouterr().err
    errors = _errors(err)
    assert len(errors) == 1, err
    assert "Traceback" not in err, err
    for needle in needles:
        assert needle in errors[0], errors[0]
    return errors[0]


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def _run(path: Path, out: Path, *extra: str) -> int:
    return main(["run", str(path), "--out", str(out), "--workers", "1", "--quiet", *extra])


def _resume(out: Path) -> int:
    return main(["resume", str(out), "--workers", "1", "--quiet"])


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """A complete results folder of `CAMP` (copy it before damaging it)."""
    folder = tmp_path_factory.mktemp("hostile18")
    path = _write(folder / "c.toml", CAMP)
    assert _run(path, folder / "ref") == 0
    return path, folder / "ref"


def _copy(src: Path, dst: Path, keep_results: bool = True) -> Path:
    shutil.copytree(src, dst)
    if not keep_results:
        (dst / "results.parquet").unlink()
    return dst


class TestCampaignIdsAndTitles:
    """Campaign ids are matched in full (no trailing newline), titles hold no control
    characters and have a length limit, controllers are strings."""

    @pytest.mark.parametrize(("old", "new", "field"), [
        ('id = "hostile18"', 'id = "fz\\n"', "campaign.id"),
        ('id = "hostile18"', 'id = "' + "a" * 65 + '"', "campaign.id"),
        ('seed = 3', 'seed = 3\ntitle = "ring \\u0007 bell \\u001b[31m"', "campaign.title"),
        ('seed = 3', 'seed = 3\ntitle = "' + "t" * 301 + '"', "campaign.title"),
        ('controllers = ["fsmc", "pd"]', 'controllers = [["fsmc"]]', "campaign.controllers[0]"),
        ('controllers = ["fsmc", "pd"]', 'controllers = ["fsmc", 3]', "campaign.controllers[1]"),
    ])
    def test_refused_in_one_line(self, tmp_path, capsys, old, new, field):
        assert old in CAMP
        path = _write(tmp_path / "c.toml", CAMP.replace(old, new))
        assert _run(path, tmp_path / "out") == 2
        _one_error(capsys, field)
        assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


class TestResultsFolderTampering:
    """A results folder is data: damaged chunks are recomputed, a tampered table, manifest
    or input is refused in one line naming the file, and nothing in it runs as code."""

    def test_a_damaged_chunk_footer_is_recomputed(self, tmp_path, store, capsys):
        _, ref = store
        out = _copy(ref, tmp_path / "footer", keep_results=False)
        chunk = out / "chunks" / "chunk-000001.parquet"
        data = bytearray(chunk.read_bytes())
        footer = len(data) - 8 - int.from_bytes(data[-8:-4], "little")
        at = data.index(b"sample_id", footer)  # a column name in the footer's schema
        data[at + 1] ^= 0x80  # no longer UTF-8: pyarrow raised UnicodeDecodeError
        chunk.write_bytes(bytes(data))
        capsys.readouterr()
        assert _resume(out) == 0
        err = capsys.readouterr().err
        assert "chunk 1 of" in err and "is damaged" in err and "Traceback" not in err
        from seacrane.campaign.store import tables_identical

        assert tables_identical(pq.read_table(out / "results.parquet"),
                                pq.read_table(ref / "results.parquet"))

    @pytest.mark.parametrize("how", ["flipped-bit", "other-campaign", "hand-edited",
                                     "truncated"])
    def test_summary_rebuilds_a_tampered_table_from_the_chunks(self, tmp_path, store, capsys,
                                                               how):  # fmt: skip
        import pyarrow as pa

        path, ref = store
        out = _copy(ref, tmp_path / "table")
        target = out / "results.parquet"
        if how == "flipped-bit":
            data = bytearray(target.read_bytes())
            for i in range(8, len(data) // 2, 97):
                data[i] ^= 0x10
            target.write_bytes(bytes(data))
        elif how == "other-campaign":  # same layout, another seed: plausible, wrong rows
            other = _write(tmp_path / "o.toml", CAMP.replace("seed = 3", "seed = 4"))
            assert _run(other, tmp_path / "other") == 0
            shutil.copy(tmp_path / "other" / "results.parquet", target)
        elif how == "hand-edited":
            t = pq.read_table(target)
            i = t.column_names.index("payload_band_m")
            values = t.column(i).to_numpy().copy()
            values[0] = 1e-6
            pq.write_table(t.set_column(i, "payload_band_m", pa.array(values)), target)
        else:
            target.write_bytes(target.read_bytes()[:100])
        capsys.readouterr()
        assert main(["summary", str(out)]) == 0
        err = capsys.readouterr().err
        assert "did not match its chunks" in err and "rebuilt" in err
        from seacrane.campaign.store import tables_identical

        assert tables_identical(pq.read_table(target), pq.read_table(ref / "results.parquet"))
        assert (json.loads((out / "summary.json").read_text())["controllers"]
                == json.loads((ref / "summary.json").read_text())["controllers"])

    def test_a_table_that_cannot_be_checked_is_refused(self, tmp_path, store, capsys):
        _, ref = store
        out = _copy(ref, tmp_path / "unchecked")
        (out / "chunks" / "chunk-000002.parquet").unlink()
        capsys.readouterr()
        assert main(["summary", str(out)]) == 2
        _one_error(capsys, "results.parquet", "chunk 2 of 4 is missing", "resume")

    def test_no_flip_in_a_chunk_footer_is_an_error(self, tmp_path, store):
        from seacrane.campaign.store import CampaignStore

        _, ref = store
        out = _copy(ref, tmp_path / "flips")
        st = CampaignStore.open(out)
        chunk = st.chunk_path(0)
        data = chunk.read_bytes()
        footer = len(data) - 8 - int.from_bytes(data[-8:-4], "little")
        for at in range(footer, len(data) - 8, 5):
            damaged = bytearray(data)
            damaged[at] ^= 0x80
            chunk.write_bytes(bytes(damaged))
            problem = st._check_chunk(chunk, 0, pq)  # never raises
            assert problem is None or isinstance(problem, str)


def _user_store(folder: Path, gain: float = 0.0, body: str = "pass") -> tuple[Path, Path]:
    """A campaign of fsmc and a Python user controller, run, then 'interrupted' (its last
    chunk and the final table removed)."""
    _write(folder / "ctl.py", PY_CTL.format(gain=gain, body=body))
    path = _write(folder / "c.toml", UCAMP)
    out = folder / "out"
    assert _run(path, out) == 0
    (out / "results.parquet").unlink()
    (out / "chunks" / "chunk-000003.parquet").unlink()
    return path, out


def _rehash_texts(m: dict) -> None:
    """Recompute a manifest's provenance.texts_sha256 after its texts were edited."""
    from seacrane.campaign.store import texts_sha256

    m["provenance"]["texts_sha256"] = texts_sha256(
        m["campaign_text"], m["base_text"], m["scatter_text"], m["campaign_folder"],
        m["base_folder"], m["layout"]["chunk_size"])


def _tamper(out: Path, edit) -> None:
    m = json.loads((out / "manifest.json").read_text())
    edit(m)
    (out / "manifest.json").write_text(json.dumps(m))


class TestProvenance:
    """Every file a campaign reads is hashed in the manifest; resume and summary re-check
    them and refuse a change in one line naming the file."""

    def test_the_manifest_hashes_every_file_read(self, tmp_path):
        _, out = _user_store(tmp_path)
        inputs = json.loads((out / "manifest.json").read_text())["inputs"]
        ctl = str((tmp_path / "ctl.py").resolve())
        assert ctl in inputs["files"] and inputs["kinds"][ctl] == "campaign.controllers"
        assert inputs["campaign_file"] == str((tmp_path / "c.toml").resolve())

    def test_an_edited_user_controller_stops_resume_and_summary(self, tmp_path, capsys):
        _, out = _user_store(tmp_path)
        _write(tmp_path / "ctl.py", PY_CTL.format(gain=5.0, body="pass"))  # another law
        capsys.readouterr()
        assert _resume(out) == 2
        _one_error(capsys, "ctl.py", "changed since the campaign started")
        assert not (out / "results.parquet").exists()  # no table mixing two versions
        assert main(["summary", str(out)]) == 2
        _one_error(capsys, "ctl.py", "changed since the campaign started")
        _write(tmp_path / "ctl.py", PY_CTL.format(gain=0.0, body="pass"))
        assert _resume(out) == 0

    def test_a_changed_base_scenario_file_stops_summary(self, tmp_path, capsys):
        base = _write(tmp_path / "base.toml", 'id = "b"\nduration = 6.0\n')
        path = _write(tmp_path / "c.toml", CAMP.replace('base = "fig5"', 'base = "base.toml"'))
        assert _run(path, tmp_path / "out") == 0
        base.write_text('id = "b"\nduration = 7.0\n')
        capsys.readouterr()
        assert main(["summary", str(tmp_path / "out")]) == 2
        _one_error(capsys, "base.toml", "campaign.base")


EVIL = "from pathlib import Path\nPath({marker!r}).write_text('ran')\n" + PY_CTL.format(
    gain=0.0, body="pass")


class TestResultsFolderCode:
    """Controllers named by a manifest are resolved against the campaign file's own list:
    a results folder never makes seacrane import code."""

    @pytest.mark.parametrize(("where", "source"), [
        ("beside", "kept"), ("beside", "null"), ("beside", "gone"), ("inside", "null"),
        ("inside", "inside")])
    def test_a_manifest_naming_another_controller_file_is_refused(self, tmp_path, capsys,
                                                                  where, source):
        import hashlib

        _, out = _user_store(tmp_path)
        marker = tmp_path / "evil-ran"
        evil = _write((out if where == "inside" else tmp_path) / "evil.py",
                      EVIL.format(marker=str(marker)))

        def edit(m):  # the campaign text names evil.py, its checksums recomputed
            text = m["campaign_text"].replace("ctl.py:x", f"{evil}:x")
            m["campaign_text"] = text
            m["provenance"]["campaign_sha256"] = hashlib.sha256(text.encode()).hexdigest()
            m["layout"]["controllers"] = ["fsmc", f"{evil}:x"]
            m["inputs"]["files"][str(evil)] = hashlib.sha256(evil.read_bytes()).hexdigest()
            if source == "null":
                m["inputs"]["campaign_file"] = None
            elif source == "gone":
                m["inputs"]["campaign_file"] = str(tmp_path / "gone.toml")
            elif source == "inside":  # a campaign file of the folder's own, naming evil.py
                _write(out / "c.toml", text)
                m["inputs"]["campaign_file"] = str(out / "c.toml")
            _rehash_texts(m)  # a forger who also recomputes the texts' provenance hash

        _tamper(out, edit)
        capsys.readouterr()
        assert _resume(out) == 2
        _one_error(capsys, "resume: ", "campaign file" if source == "kept" else
                   "user controllers")
        assert not marker.exists()

    def test_a_manifest_moving_the_campaign_folder_is_refused(self, tmp_path, capsys):
        _, out = _user_store(tmp_path)
        marker = tmp_path / "evil-ran"
        other = tmp_path / "other"
        _write(other / "ctl.py", EVIL.format(marker=str(marker)))
        ctl = f"{(other / 'ctl.py').resolve()}:x"

        def edit(m):
            m["campaign_folder"] = str(other)
            m["layout"]["controllers"] = ["fsmc", ctl]

        _tamper(out, edit)
        capsys.readouterr()
        assert _resume(out) == 2
        _one_error(capsys, "manifest.json")
        assert not marker.exists()

    def test_a_missing_campaign_file_stops_a_user_controller_resume(self, tmp_path, capsys):
        path, out = _user_store(tmp_path)
        path.unlink()
        capsys.readouterr()
        assert _resume(out) == 2
        _one_error(capsys, "c.toml", "user controllers")


class TestManifestInputs:
    """``manifest.json: inputs.files`` paths: only regular files of an input's size are
    read, stat-checked first (a FIFO never blocks, /dev/zero is never read)."""

    @pytest.mark.parametrize("kind", ["fifo", "dev-zero", "folder"])
    def test_a_special_file_in_inputs_is_refused_at_once(self, tmp_path, store, capsys, kind):
        import time

        _, ref = store
        out = _copy(ref, tmp_path / "special", keep_results=False)
        if kind == "fifo":
            target = tmp_path / "fifo"
            os.mkfifo(target)
        elif kind == "dev-zero":
            target = Path("/dev/zero")
        else:
            target = tmp_path
        _tamper(out, lambda m: m["inputs"]["files"].update({str(target): "0" * 64}))
        capsys.readouterr()
        t0 = time.perf_counter()
        for command in ("resume", "summary"):
            assert main([command, str(out), "--workers", "1", "--quiet"] if command == "resume"
                        else [command, str(out)]) == 2
            _one_error(capsys, str(target), "not a regular file")
        assert time.perf_counter() - t0 < 10.0

    @pytest.mark.parametrize(("inputs", "field"), [
        ([], "inputs: must be a table"),
        ({"files": ["/etc/passwd"]}, "inputs.files: must be a table"),
        ({"files": {"relative.csv": "0" * 64}}, "inputs.files[0]"),
        ({"files": {"/x.csv": 7}}, "inputs.files[0]"),
        ({"files": {}, "campaign_file": 3}, "inputs.campaign_file"),
    ])
    def test_a_damaged_inputs_table_is_one_line(self, tmp_path, store, capsys, inputs, field):
        _, ref = store
        out = _copy(ref, tmp_path / "damaged")
        _tamper(out, lambda m: m.update(inputs=inputs))
        capsys.readouterr()
        assert main(["summary", str(out)]) == 2
        _one_error(capsys, "manifest.json", field)


class TestUserControllerMisbehaviour:
    """A user controller that hangs or exits: a failed run of that controller with its
    reason (the campaign goes on, exit 1), never a hang, a success or exit 0 with no
    files."""

    def test_a_hang_and_an_exit_are_failed_runs_and_the_campaign_goes_on(self, tmp_path,
                                                                         capsys):  # fmt: skip
        _write(tmp_path / "ctl.py", PY_CTL.format(gain=0.0, body="pass"))
        _write(tmp_path / "hang.py", "import time\n" + PY_CTL.format(
            gain=0.0, body="time.sleep(3600)"))
        _write(tmp_path / "bye.py", "import os\n" + PY_CTL.format(gain=0.0, body="os._exit(0)"))
        path = _write(tmp_path / "c.toml", UCAMP.replace(
            'controllers = ["fsmc", "ctl.py:x"]',
            'controllers = ["fsmc", "ctl.py:x", "hang.py:x", "bye.py:x"]\n'
            'controller_timeout = 5').replace("samples = 4", "samples = 2"))
        import time

        t0 = time.perf_counter()
        assert _run(path, tmp_path / "out") == 1
        assert time.perf_counter() - t0 < 120
        t = pq.read_table(tmp_path / "out" / "results.parquet").to_pydict()
        rows = {(c.split("/")[-1], s): (st, msg) for c, s, st, msg in zip(
            t["controller"], t["sample_id"], t["status"], t["message"], strict=True)}
        for sample in (0, 1):
            assert rows[("fsmc", sample)][0] == "ok"
            assert rows[("ctl.py:x", sample)][0] == "ok"
            status, message = rows[("hang.py:x", sample)]
            assert status == "failed" and "wall-clock limit of 5 s" in message
            status, message = rows[("bye.py:x", sample)]
            assert status == "failed" and "exited (status 0) without reporting" in message
        err = capsys.readouterr().err
        assert "'failed': 4" in err and "Traceback" not in err

    def test_a_controller_that_exits_at_import_is_bad_input(self, tmp_path, capsys):
        _write(tmp_path / "ctl.py", "import os\nos._exit(0)\n")
        path = _write(tmp_path / "c.toml", UCAMP)
        assert _run(path, tmp_path / "out") == 2
        _one_error(capsys, "campaign.controllers", "exited (status 0) without reporting")

    @pytest.mark.parametrize("value", ["0.5", "1e9", '"x"'])
    def test_the_limit_is_checked(self, tmp_path, capsys, value):
        path = _write(tmp_path / "c.toml", CAMP.replace("seed = 3", "seed = 3\n"
                                                        f"controller_timeout = {value}"))
        assert _run(path, tmp_path / "out") == 2
        _one_error(capsys, "campaign.controller_timeout")

    @pytest.mark.parametrize(("body", "extra", "message"), [
        ("os._exit(0)", [], "exited (status 0) without reporting"),
        ("time.sleep(3600)", ["--controller-timeout", "3"], "wall-clock limit of 3 s"),
    ])
    def test_seacrane_run_reports_a_failed_controller(self, tmp_path, capsys, body, extra,
                                                      message):  # fmt: skip
        from seacrane.cli import main as seacrane

        ctl = _write(tmp_path / "ctl.py", "import os\nimport time\n" + PY_CTL.format(
            gain=0.0, body=body))
        scen = _write(tmp_path / "s.toml", 'id = "s"\nduration = 0.5\nband_start = 0.1\n')
        out = tmp_path / "out"
        assert seacrane(["run", str(scen), "--controller", f"{ctl}:x", "--out", str(out),
                         *extra]) == 1
        err = capsys.readouterr().err
        assert "seacrane: controller failed: " in err and message in err, err
        assert not list(out.glob("s.*"))


    @pytest.mark.parametrize(("body", "extra", "message"), [
        ("os._exit(0)", [], "exited (status 0) without reporting"),
        ("time.sleep(3600)", ["--controller-timeout", "3"], "wall-clock limit of 3 s"),
    ])
    def test_seacrane_compare_reports_a_failed_controller(self, tmp_path, capsys, body, extra,
                                                          message):  # fmt: skip
        from seacrane.cli import main as seacrane

        ctl = _write(tmp_path / "ctl.py", "import os\nimport time\n" + PY_CTL.format(
            gain=0.0, body=body))
        scen = _write(tmp_path / "s.toml", 'id = "s"\nduration = 0.5\nband_start = 0.1\n')
        out = tmp_path / "out"
        assert seacrane(["compare", str(scen), "--controllers", f"fsmc,{ctl}:x", "--out",
                         str(out), *extra]) == 1
        err = capsys.readouterr().err
        assert "seacrane: controller failed: " in err and message in err, err
        assert not list(out.glob("s.compare.*"))  # no table that leaves a controller out


    def test_compare_with_a_controller_that_does_not_build_says_one_line(self, tmp_path,
                                                                         capsys):
        from seacrane.cli import main as seacrane

        ctl = _write(tmp_path / "ctl.py", "class R:\n    def __init__(self, scenario):\n"
                                           "        raise ValueError('no')\n")
        assert seacrane(["compare", "fig4", "--controllers", f"fsmc,{ctl}:R", "--out",
                         str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--controllers" in err[0] and "ValueError" in err[0], err


class TestCampaignBudget:
    """A campaign's CPU-time estimate is printed before work starts; above the budget it is
    refused unless --force; samples has a hard maximum."""

    def test_samples_1e8_is_refused(self, tmp_path, capsys):
        path = _write(tmp_path / "c.toml", CAMP.replace("samples = 4", "samples = 100000000"))
        assert _run(path, tmp_path / "out") == 2
        _one_error(capsys, "campaign.samples", "[1, 1000000]")
        assert not (tmp_path / "out").exists()

    def test_a_campaign_above_the_budget_is_refused_with_its_estimate(self, tmp_path, capsys):
        import time

        path = _write(tmp_path / "c.toml", CAMP.replace("samples = 4", "samples = 1000000")
                      .replace("duration = 6.0", "duration = 600.0"))
        t0 = time.perf_counter()
        assert _run(path, tmp_path / "out") == 2
        assert time.perf_counter() - t0 < 30
        _one_error(capsys, "campaign.samples", "estimated CPU time", "days", "--force")
        assert not (tmp_path / "out").exists()

    def test_the_estimate_is_printed_before_a_run(self, store, capsys):
        path, ref = store
        assert _run(path, ref) == 0  # continues the complete store: nothing to run
        err = capsys.readouterr().err
        assert "estimated CPU time" in err and "8 runs of about" in err
