"""Hostile campaigns (issue 18): tampered results folders, provenance, user controllers
that misbehave, campaign budgets, ids and titles.

Every case ends in exit 2 with one line naming the field or the file, in a failed run of
the misbehaving controller (the campaign goes on), or in a recomputed chunk; never in a
traceback, an internal error (exit 3), a hang, a memory blow-up or wrong numbers with
exit 0.
"""

from __future__ import annotations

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
