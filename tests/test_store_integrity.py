"""The campaign store under damage, concurrency and kills.

* Flipped bytes in many chunks: found by the chunk checksums, reported, recomputed; the
  resumed table equals the uninterrupted one.
* Resume checks every chunk once (linear in the number of chunks).
* A lock keeps a second run/resume out and names the holder's pid.
* A non-empty folder that is not a store is refused unless --force; nothing that seacrane
  did not write is deleted.
* A manifest naming a runner outside the registry is refused (no code from a results folder).
* A changed roll record or campaign file stops a resume.
* Worker processes die with a killed parent; SIGTERM prints how to resume.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pq = pytest.importorskip("pyarrow.parquet")

from seacrane.campaign.cli import main  # noqa: E402
from seacrane.campaign.spec import load_campaign  # noqa: E402
from seacrane.campaign.store import (  # noqa: E402
    CampaignStore,
    FolderLock,
    resume_campaign,
    run_campaign,
    tables_identical,
)

ROOT = Path(__file__).resolve().parents[1]

SMALL = """\
[campaign]
id = "integrity"
base = "fig5"
seed = 11
samples = 12
controllers = ["fsmc", "pd"]
criterion = "payload_band_m <= 0.004"
chunk_size = 1
bootstrap = 100

[parameters]
duration = 6.0
"crane.rope_length" = { dist = "uniform", low = 0.5, high = 0.85 }
"""


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    folder = tmp_path_factory.mktemp("integrity")
    path = folder / "c.toml"
    path.write_text(SMALL)
    run = run_campaign(load_campaign(path), folder / "ref", workers=1, progress=False)
    return path, folder / "ref", pq.read_table(run.results)


def _copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    (dst / "results.parquet").unlink()
    return dst


def test_flipped_data_bytes_in_many_chunks_are_found_and_recomputed(tmp_path, reference,
                                                                    capsys):  # fmt: skip
    _, ref_dir, ref = reference
    out = _copy(ref_dir, tmp_path / "damaged")
    rng = np.random.default_rng(2)
    chunks = sorted((out / "chunks").glob("chunk-*.parquet"))
    flipped = []
    for path in chunks[::2] + chunks[1::4]:  # 9 of the 12 chunks, some twice
        data = bytearray(path.read_bytes())
        for _ in range(int(rng.integers(1, 4))):
            i = int(rng.integers(4, len(data) - 8))  # past the magic, before the footer length
            data[i] ^= 1 << int(rng.integers(0, 8))
        path.write_bytes(bytes(data))
        flipped.append(int(path.stem.split("-")[1]))
    run = resume_campaign(out, workers=1, progress=False)
    err = capsys.readouterr().err
    table = pq.read_table(run.results)
    assert tables_identical(table, ref)
    reported = {int(line.split("chunk ")[1].split()[0]) for line in err.splitlines()
                if "is damaged" in line}  # fmt: skip
    # every chunk whose decoded content changed (or that no longer decodes) was reported;
    # a flip in unused bytes of a file may leave its content intact, and such a chunk may
    # stay (its rows are still right: the table is identical)
    changed = set()
    for cid in set(flipped):
        name = f"chunk-{cid:06d}.parquet"
        try:
            same = tables_identical(pq.read_table(out / "chunks" / name),  # NaN-aware
                                    pq.read_table(ref_dir / "chunks" / name))
        except Exception:  # noqa: BLE001 - any failure to decode is a change
            same = False
        if not same:
            changed.add(cid)
    assert changed <= reported <= set(flipped), (reported, changed, flipped)
    assert reported, "no flip was detected at all"
    assert run.executed_runs == 2 * len(reported)


def test_resume_checks_every_chunk_once(tmp_path, reference, monkeypatch):
    _, ref_dir, _ = reference
    out = _copy(ref_dir, tmp_path / "again")
    calls: list[int] = []
    real = CampaignStore._check_chunk

    def counted(self, path, cid, pq_):
        calls.append(cid)
        return real(self, path, cid, pq_)

    monkeypatch.setattr(CampaignStore, "_check_chunk", counted)
    run = resume_campaign(out, workers=1, progress=False)
    assert run.executed_runs == 0
    assert sorted(calls) == list(range(12))  # once each: linear, not once per chunk per chunk


def test_a_second_run_on_a_folder_in_use_is_refused_naming_the_holder(tmp_path, reference,
                                                                      capsys):  # fmt: skip
    path, ref_dir, _ = reference
    out = _copy(ref_dir, tmp_path / "busy")
    with FolderLock(out):
        assert main(["resume", str(out), "--workers", "1", "--quiet"]) == 2
        err = capsys.readouterr().err
        errors = [line for line in err.splitlines() if line.startswith("seacrane: error")]
        assert len(errors) == 1 and f"in use by seacrane process {os.getpid()}" in errors[0]
        assert main(["run", str(path), "--out", str(out), "--workers", "1", "--quiet"]) == 2
        assert "in use by seacrane process" in capsys.readouterr().err
    assert main(["resume", str(out), "--workers", "1", "--quiet"]) == 0  # released


def test_a_foreign_non_empty_folder_is_refused_unless_force_and_nothing_is_deleted(
        tmp_path, reference, capsys):  # fmt: skip
    path, _, ref = reference
    out = tmp_path / "mine"
    out.mkdir()
    foreign = {"notes.txt": b"my notes", ".draft.tmp": b"my temp file",
               ".results.tmp": b"also mine"}  # fmt: skip
    for name, data in foreign.items():
        (out / name).write_bytes(data)
    assert main(["run", str(path), "--out", str(out), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "not empty and not a campaign results folder" in err and "--force" in err
    assert not (out / "manifest.json").exists()
    assert main(["run", str(path), "--out", str(out), "--workers", "1", "--quiet",
                 "--force"]) == 0  # fmt: skip
    for name, data in foreign.items():
        assert (out / name).read_bytes() == data, name
    assert tables_identical(pq.read_table(out / "results.parquet"), ref)


def test_a_manifest_naming_code_is_refused(tmp_path, reference, capsys):
    _, ref_dir, _ = reference
    out = _copy(ref_dir, tmp_path / "evil")
    manifest = json.loads((out / "manifest.json").read_text())
    manifest["provenance"]["runner"] = "os:system"
    (out / "manifest.json").write_text(json.dumps(manifest))
    assert main(["resume", str(out), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if line.startswith("seacrane: error")]
    assert len(errors) == 1 and "names the runner 'os:system'" in errors[0]
    with pytest.raises(SystemExit) as stop:  # argparse: one line, exit 2
        main(["run", str(tmp_path / "c.toml"), "--runner", "os:system"])
    assert stop.value.code == 2 and "invalid choice" in capsys.readouterr().err


def test_a_changed_roll_record_or_campaign_file_stops_a_resume(tmp_path, capsys):
    t = np.arange(0.0, 8.0, 0.05)
    record = tmp_path / "roll.csv"
    record.write_text("time,roll\n" + "".join(f"{a:.3f},{0.02 * np.sin(1.25 * a):.6f}\n"
                                              for a in t))  # fmt: skip
    (tmp_path / "base.toml").write_text('id = "rec"\nduration = 6.0\ntarget_payload_y = 0.5\n'
                                        '[ship]\nkind = "recorded"\nfile = "roll.csv"\n')
    camp = tmp_path / "c.toml"
    camp.write_text(SMALL.replace('base = "fig5"', 'base = "base.toml"')
                    .replace("samples = 12", "samples = 2"))  # fmt: skip
    out = tmp_path / "out"
    assert main(["run", str(camp), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert str(record.resolve()) in manifest["inputs"]["files"]
    capsys.readouterr()
    original = record.read_text()
    record.write_text(original.replace("0.020000", "0.030000", 1) + "8.000,0.0\n")
    assert main(["resume", str(out), "--workers", "1", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "roll.csv" in err and "changed since the campaign started" in err
    record.write_text(original)
    assert main(["resume", str(out), "--workers", "1", "--quiet"]) == 0
    camp.write_text(camp.read_text().replace("seed = 11", "seed = 12"))
    assert main(["resume", str(out), "--workers", "1", "--quiet"]) == 2
    assert "campaign file" in capsys.readouterr().err


def _children(pid: int) -> set[int]:
    kids: set[int] = set()
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            kids |= {int(x) for x in (task / "children").read_text().split()}
        except OSError:
            pass
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs /proc (Linux)")
@pytest.mark.parametrize("how", ["SIGKILL", "SIGTERM"])
def test_workers_die_with_the_parent(tmp_path, how):
    camp = tmp_path / "c.toml"
    camp.write_text(SMALL.replace("samples = 12", "samples = 400")
                    .replace("duration = 6.0", "duration = 10.0"))  # fmt: skip
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "seacrane", "campaign", "run", str(camp),
                             "--out", str(out), "--workers", "2", "--runner", "interpreted",
                             "--quiet"], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    deadline = time.monotonic() + 120
    kids: set[int] = set()
    while time.monotonic() < deadline and proc.poll() is None:
        kids = _children(proc.pid)
        if len(kids) >= 3 and list((out / "chunks").glob("chunk-*.parquet")):
            break  # two workers and the resource tracker, work under way
        time.sleep(0.05)
    assert proc.poll() is None and len(kids) >= 3, kids
    proc.send_signal(getattr(signal, how))
    _, err = proc.communicate(timeout=60)
    end = time.monotonic() + 5.0
    while time.monotonic() < end and any(_alive(k) for k in kids):
        time.sleep(0.1)
    assert not [k for k in kids if _alive(k)], "workers outlived the parent by 5 s"
    if how == "SIGTERM":
        assert proc.returncode == 130
        assert f"resume with: seacrane campaign resume {out}" in err
        assert "Traceback" not in err
