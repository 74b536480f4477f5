"""Hostile results folders, schedulers and clusters (issue 30): nothing lost, nothing hangs,
nothing forged accepted.

The cases that could hang or blow up memory run the command line in a subprocess of a
small wrapper that reports the command's exit status, wall time and peak memory
(``getrusage(RUSAGE_CHILDREN).ru_maxrss``); each must end within 30 s below 256 MiB, with
exit 2 and one line naming the file or the field, and no traceback.
"""

from __future__ import annotations

import json
import os
import shlex
import shutil
import socket
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import pytest

pq = pytest.importorskip("pyarrow.parquet")

from seacrane.campaign.cli import main  # noqa: E402
from seacrane.campaign.store import (  # noqa: E402
    CHUNK_DIGESTS,
    CampaignStore,
    chunk_file_bytes,
    table_digest,
    tables_identical,
    texts_sha256,
)

ROOT = Path(__file__).resolve().parents[1]
LIMIT_S = 30.0
LIMIT_MIB = 256.0

CAMP = textwrap.dedent("""\
    [campaign]
    id = "hostile30"
    base = "fig5"
    seed = 3
    samples = 3
    controllers = ["fsmc", "pd"]
    criterion = "payload_band_m <= 0.004"
    chunk_size = 1
    bootstrap = 100

    [parameters]
    duration = 2.0
    band_start = 0.5
    "crane.rope_length" = { dist = "uniform", low = 0.5, high = 0.85 }
""")

WRAPPER = textwrap.dedent("""\
    import json, resource, subprocess, sys, time
    t0 = time.monotonic()
    try:
        done = subprocess.run(sys.argv[2:], capture_output=True, text=True,
                              timeout=float(sys.argv[1]))
        code, out, err = done.returncode, done.stdout, done.stderr
    except subprocess.TimeoutExpired as exc:
        code, out, err = "timeout", "", str(exc.stderr or "")
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    print(json.dumps({"code": code, "wall_s": time.monotonic() - t0, "peak_mib": peak,
                      "stdout": out, "stderr": err}))
""")


def _cli(*args: str, timeout: float = LIMIT_S + 5.0) -> dict:
    """``seacrane campaign ARGS`` in a measured subprocess: exit status, wall time, peak
    memory, output (the command is stopped after ``timeout`` [s])."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    done = subprocess.run([sys.executable, "-c", WRAPPER, str(timeout), sys.executable, "-m",
                           "seacrane", "campaign", *args], capture_output=True, text=True,
                          env=env, timeout=timeout + 15.0, cwd=ROOT)
    return json.loads(done.stdout)


def _refused(result: dict, *needles: str) -> str:
    """The one error line of a run that must end in exit 2 within the limits."""
    err = result["stderr"]
    assert result["code"] == 2, err
    assert result["wall_s"] < LIMIT_S and result["peak_mib"] < LIMIT_MIB, result
    assert "Traceback" not in err, err
    errors = [line for line in err.splitlines() if line.startswith("seacrane: error")]
    assert len(errors) == 1, err
    for needle in needles:
        assert needle in errors[0], errors[0]
    return errors[0]


def _one_error(capsys, *needles: str) -> str:
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if line.startswith("seacrane: error")]
    assert len(errors) == 1 and "Traceback" not in err, err
    for needle in needles:
        assert needle in errors[0], errors[0]
    return errors[0]


def _run(path: Path, out: Path, *extra: str) -> int:
    return main(["run", str(path), "--out", str(out), "--workers", "1", "--quiet", *extra])


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    """(campaign file, a complete results folder of `CAMP`); copy it before damaging it."""
    folder = tmp_path_factory.mktemp("hostile30")
    path = folder / "c.toml"
    path.write_text(CAMP)
    assert _run(path, folder / "ref") == 0
    return path, folder / "ref"


def _copy(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst, symlinks=True)
    return dst


def _manifest(out: Path) -> dict:
    return json.loads((out / "manifest.json").read_text())


def _save(out: Path, m: dict) -> None:
    (out / "manifest.json").write_text(json.dumps(m))


class TestLockFile:
    """``.seacrane.lock`` is opened without following links and must be a regular file of
    one name: a results folder from elsewhere cannot make seacrane empty another file."""

    def _victim(self, tmp_path: Path) -> tuple[Path, bytes]:
        victim = tmp_path / "precious.txt"
        victim.write_bytes(b"the user's data\n" * 100)
        return victim, victim.read_bytes()

    @pytest.mark.parametrize("how", ["symlink", "hardlink"])
    def test_a_linked_lock_is_refused_and_its_target_kept(self, tmp_path, store, how):
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        victim, before = self._victim(tmp_path)
        (out / ".seacrane.lock").unlink(missing_ok=True)
        (os.symlink if how == "symlink" else os.link)(victim, out / ".seacrane.lock")
        _refused(_cli("resume", str(out), "--workers", "1", "--quiet"), ".seacrane.lock",
                 "symbolic link" if how == "symlink" else "hard link")
        assert victim.read_bytes() == before

    def test_run_force_into_a_folder_with_a_linked_lock_keeps_the_target(self, tmp_path,
                                                                        store):  # fmt: skip
        path, _ = store
        out = tmp_path / "mine"
        out.mkdir()
        (out / "notes.txt").write_text("mine")
        victim, before = self._victim(tmp_path)
        os.symlink(victim, out / ".seacrane.lock")
        _refused(_cli("run", str(path), "--out", str(out), "--force", "--workers", "1",
                      "--quiet"), ".seacrane.lock", "symbolic link")
        assert victim.read_bytes() == before
        assert sorted(p.name for p in out.iterdir()) == [".seacrane.lock", "notes.txt"]

    def test_a_fifo_lock_is_refused_without_blocking(self, tmp_path, store):
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        (out / ".seacrane.lock").unlink(missing_ok=True)
        os.mkfifo(out / ".seacrane.lock")
        _refused(_cli("resume", str(out), "--workers", "1", "--quiet"),
                 str(out / ".seacrane.lock"), "not a regular file")


class TestReportsNeverReplaceUserFiles:
    """The reports apply the own-outputs check of ``run``/``tune``
    (`seacrane.io.check_own_outputs`)."""

    def test_run_force_keeps_the_users_summary_md(self, tmp_path, store, capsys):
        path, _ = store
        out = tmp_path / "mine"
        out.mkdir()
        mine = out / "summary.md"
        mine.write_text("my notes of the trial, not seacrane's\n")
        capsys.readouterr()
        assert _run(path, out, "--force") == 2
        _one_error(capsys, "summary.md", "seacrane did not write it")
        assert mine.read_text() == "my notes of the trial, not seacrane's\n"
        assert sorted(p.name for p in out.iterdir() if p.name != ".seacrane.lock") == [
            "summary.md"]  # refused before any work

    def test_summary_keeps_a_users_file_and_rewrites_its_own(self, tmp_path, store, capsys):
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        assert main(["summary", str(out)]) == 0  # its own reports are rewritten
        summary = json.loads((out / "summary.json").read_text())
        assert summary["format"] == "seacrane-campaign-summary"
        # a summary.json of an older seacrane (no format): known by its provenance
        del summary["format"]
        (out / "summary.json").write_text(json.dumps(summary, indent=1))
        assert main(["summary", str(out)]) == 0
        (out / "summary.json").write_text(json.dumps({"mine": {"a": 1}}))
        capsys.readouterr()
        assert main(["summary", str(out)]) == 2
        _one_error(capsys, "summary.json", "seacrane did not write it")
        assert json.loads((out / "summary.json").read_text()) == {"mine": {"a": 1}}


class TestManifestIsReadGuarded:
    """``manifest.json`` is read by the guarded reader (`seacrane.io.read_input_text`): a
    FIFO or a device is refused in one line, never read."""

    @pytest.mark.parametrize("command", ["summary", "resume", "run"])
    def test_a_fifo_manifest_does_not_block(self, tmp_path, store, command):
        path, ref = store
        out = _copy(ref, tmp_path / "out")
        (out / "manifest.json").unlink()
        os.mkfifo(out / "manifest.json")
        args = {"summary": ["summary", str(out)],
                "resume": ["resume", str(out), "--workers", "1", "--quiet"],
                "run": ["run", str(path), "--out", str(out), "--workers", "1", "--quiet"]}
        _refused(_cli(*args[command]), "manifest.json", "not a regular file")

    def test_a_manifest_linked_to_dev_zero_is_not_read(self, tmp_path, store):
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        (out / "manifest.json").unlink()
        os.symlink("/dev/zero", out / "manifest.json")
        _refused(_cli("summary", str(out)), "manifest.json", "not a regular file")

    def test_a_fifo_chunk_and_table_are_never_read(self, tmp_path, store, capsys):
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        (out / "chunks" / "chunk-000001.parquet").unlink()
        os.mkfifo(out / "chunks" / "chunk-000001.parquet")
        st = CampaignStore.open(out)
        assert st.completed_chunks(repair=False) == {0, 2}
        (out / "results.parquet").unlink()
        os.mkfifo(out / "results.parquet")
        # not a refusal: the chunk is recomputed, which compiles the kernels where the
        # cache is cold (CI's first minutes), so the time is not the refusals' 30 s
        result = _cli("resume", str(out), "--workers", "1", "--quiet", timeout=300.0)
        assert result["code"] == 0, result
        assert "chunk 1 of" in result["stderr"] and "not a regular file" in result["stderr"]
        assert tables_identical(pq.read_table(out / "results.parquet"),
                                pq.read_table(ref / "results.parquet"))

    def test_a_chunks_folder_that_links_elsewhere_is_refused(self, tmp_path, store, capsys):
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        elsewhere = tmp_path / "elsewhere"
        shutil.move(str(out / "chunks"), elsewhere)
        (elsewhere / "chunk-000001.parquet").write_bytes(b"not parquet: would be deleted")
        os.symlink(elsewhere, out / "chunks")
        capsys.readouterr()
        assert main(["resume", str(out), "--workers", "1", "--quiet"]) == 2
        _one_error(capsys, "chunks is a symbolic link")
        assert (elsewhere / "chunk-000001.parquet").read_bytes().startswith(b"not parquet")


class TestForgedFolders:
    """The stored texts are covered by ``provenance.texts_sha256`` (in the manifest and in
    every chunk) and every chunk's checksum is anchored in the manifest: an edit of one
    file is detected."""

    def test_every_chunk_carries_the_texts_hash_and_is_anchored(self, store):
        _, ref = store
        m = _manifest(ref)
        want = texts_sha256(m["campaign_text"], m["base_text"], m["scatter_text"],
                            m["campaign_folder"], m["base_folder"], m["layout"]["chunk_size"])
        assert m["provenance"]["texts_sha256"] == want
        assert sorted(m[CHUNK_DIGESTS]) == ["0", "1", "2"]
        for cid in range(3):
            table = pq.read_table(ref / "chunks" / f"chunk-{cid:06d}.parquet")
            meta = json.loads(table.schema.metadata[b"seacrane"])
            assert meta["provenance"]["texts_sha256"] == want
            assert m[CHUNK_DIGESTS][str(cid)] == table_digest(
                table.replace_schema_metadata(None))

    def test_an_edited_base_text_is_refused(self, tmp_path, store, capsys):
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        (out / "results.parquet").unlink()
        (out / "chunks" / "chunk-000002.parquet").unlink()
        m = _manifest(out)
        m["base_text"] = m["base_text"].replace("payload_mass = 1.0", "payload_mass = 9.0", 1)
        assert m["base_text"] != _manifest(ref)["base_text"]
        _save(out, m)
        capsys.readouterr()
        for argv in (["resume", str(out), "--workers", "1", "--quiet"], ["summary", str(out)]):
            assert main(argv) == 2
            _one_error(capsys, "manifest.json", "texts_sha256")
        assert not (out / "results.parquet").exists()
        # a coordinated edit (the hash recomputed too): no chunk of the other crane is
        # taken for one of this campaign (each carries the hash it was computed under)
        m["provenance"]["texts_sha256"] = texts_sha256(
            m["campaign_text"], m["base_text"], m["scatter_text"], m["campaign_folder"],
            m["base_folder"], m["layout"]["chunk_size"])
        _save(out, m)
        assert CampaignStore.open(out).completed_chunks(repair=False) == set()

    def test_a_chunk_edited_with_its_checksum_recomputed_is_recomputed(self, tmp_path, store,
                                                                       capsys):  # fmt: skip
        import pyarrow as pa

        _, ref = store
        out = _copy(ref, tmp_path / "out")
        path = out / "chunks" / "chunk-000001.parquet"
        table = pq.read_table(path)
        meta = json.loads(table.schema.metadata[b"seacrane"])
        col = table.column_names.index("success")
        forged = table.set_column(col, "success", pa.array([True] * table.num_rows))
        data, _ = chunk_file_bytes(1, forged.replace_schema_metadata(None), meta["provenance"],
                                   table.num_rows)  # the public digest, recomputed
        path.write_bytes(data)
        capsys.readouterr()
        assert main(["summary", str(out)]) == 2  # the table is not checked against it
        _one_error(capsys, "chunk 1 of 3 is damaged")
        assert main(["resume", str(out), "--workers", "1", "--quiet"]) == 0
        err = capsys.readouterr().err
        assert "chunk 1 of" in err and "checksum the manifest records" in err, err
        assert tables_identical(pq.read_table(out / "results.parquet"),
                                pq.read_table(ref / "results.parquet"))

    def test_a_folder_of_an_older_seacrane_is_read_with_a_warning(self, tmp_path, store,
                                                                  capsys):  # fmt: skip
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        m = _manifest(out)
        del m[CHUNK_DIGESTS]
        _save(out, m)
        capsys.readouterr()
        assert main(["summary", str(out)]) == 0
        err = capsys.readouterr().err
        assert "older seacrane" in err and "not detected" in err, err

    @pytest.mark.parametrize("columns", ["everything", [{"name": "run_id", "type": "complex"}],
                                         [["run_id", "int64"]], None])
    def test_columns_of_the_wrong_type_are_refused(self, tmp_path, store, capsys, columns):
        _, ref = store
        out = _copy(ref, tmp_path / "out")
        m = _manifest(out)
        if columns is None:
            del m["columns"]
        else:
            m["columns"] = columns
        _save(out, m)
        capsys.readouterr()
        assert main(["summary", str(out)]) == 2
        _one_error(capsys, "manifest.json", "columns")


def _server(kind: str) -> tuple[socket.socket, int]:
    """A TCP server on 127.0.0.1 that accepts and never speaks (``silent``) or answers
    like an HTTP server once it has read a request line (``http``)."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    held: list[socket.socket] = []

    def serve() -> None:
        while True:
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            held.append(conn)
            if kind == "http":
                def answer(c: socket.socket = conn) -> None:
                    try:
                        if c.recv(1024):
                            c.sendall(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n")
                    except OSError:
                        pass
                threading.Thread(target=answer, daemon=True).start()

    threading.Thread(target=serve, daemon=True).start()
    return srv, srv.getsockname()[1]


def test_a_scheduler_address_that_is_not_dask_is_refused_in_bounded_time(tmp_path, store):
    pytest.importorskip("distributed")
    path, _ = store
    servers = [_server(kind) for kind in ("silent", "http")]
    try:
        with_threads = []
        results: dict[int, dict] = {}
        for i, (_, port) in enumerate(servers):
            def go(i: int = i, port: int = port) -> None:
                results[i] = _cli("run", str(path), "--out", str(tmp_path / f"o{i}"),
                                  "--quiet", "--scheduler", f"tcp://127.0.0.1:{port}")
            with_threads.append(threading.Thread(target=go))
            with_threads[-1].start()
        for t in with_threads:
            t.join(LIMIT_S + 30)
        for i in range(len(servers)):
            _refused(results[i], "--scheduler", "is not a Dask scheduler")
            assert not (tmp_path / f"o{i}" / "manifest.json").exists()
    finally:
        for srv, _ in servers:
            srv.close()


class TestClusterConfig:
    """A jobqueue-local worker that cannot start, a size too small for a worker: one line
    naming the ``cluster.`` key; every value quoted for bash."""

    def _config(self, tmp_path: Path, body: str) -> Path:
        cfg = tmp_path / "cluster.toml"
        cfg.write_text("[cluster]\njobs = 1\ncores = 1\nwait_s = 20\n" + body)
        return cfg

    @pytest.mark.parametrize(("body", "field"), [
        ('python = "/nonexistent/bin/python3"\n', "cluster.python"),
        ('local_directory = "{file}/scratch"\n', "cluster.local_directory"),
        ('memory = "1KB"\n', "cluster.memory"),
    ])
    def test_a_worker_that_cannot_start_is_one_line(self, tmp_path, store, body, field):
        pytest.importorskip("dask_jobqueue")
        path, _ = store
        afile = tmp_path / "a file"
        afile.write_text("not a folder")
        cfg = self._config(tmp_path, body.format(file=afile))
        _refused(_cli("run", str(path), "--out", str(tmp_path / "o"), "--quiet", "--cluster",
                      "jobqueue-local", "--cluster-config", str(cfg)), field, str(cfg))
        assert not (tmp_path / "o" / "manifest.json").exists()

    HOSTILE = {"local_directory": "/tmp/my scratch/$(touch {m})",
               "python": "/opt/py env/bin/python`touch {m}`",
               "worker_extra_args": ["--resources", "x=1 $(touch {m})", "; touch {m}"]}

    def _hostile_config(self, marker: Path) -> str:
        def toml(v: str) -> str:
            return json.dumps(v.format(m=marker))
        h = self.HOSTILE
        return ("[cluster]\ncores = 1\nmemory = \"2GB\"\n"
                f"local_directory = {toml(h['local_directory'])}\n"
                f"python = {toml(h['python'])}\n"
                f"worker_extra_args = [{', '.join(toml(a) for a in h['worker_extra_args'])}]\n")

    @pytest.mark.parametrize("kind", ["slurm", "jobqueue-local"])
    def test_every_value_is_quoted_for_bash(self, tmp_path, kind):
        pytest.importorskip("dask_jobqueue")
        from seacrane.campaign.cluster import job_script, parse_cluster_config

        marker = tmp_path / "ran"
        config = parse_cluster_config(self._hostile_config(marker), "c.toml")
        script = job_script(kind, config)
        command = script.strip().splitlines()[-1]
        words = shlex.split(command)  # as bash (and the local stand-in) splits it
        h = {k: (v.format(m=marker) if isinstance(v, str) else [a.format(m=marker) for a in v])
             for k, v in self.HOSTILE.items()}
        assert words[0] == h["python"]
        assert words[words.index("--local-directory") + 1] == h["local_directory"]
        assert words[-3:] == h["worker_extra_args"]
        if kind == "slurm":  # bash itself runs the script: no command substitution
            bash = shutil.which("bash")
            if bash is not None:
                probe = script.replace(command, "printf '%s\\n' " + command)
                done = subprocess.run([bash, "-c", probe], capture_output=True, text=True,
                                      timeout=10, cwd=tmp_path)
                assert h["local_directory"] in done.stdout.splitlines(), done
        assert not marker.exists()

    def test_the_local_stand_in_starts_with_spaces_in_its_paths(self, tmp_path):
        pytest.importorskip("dask_jobqueue")
        from seacrane.campaign.cluster import jobqueue_cluster, parse_cluster_config

        marker = tmp_path / "ran"
        spaced = tmp_path / "py env $(touch ran)"
        spaced.mkdir()
        os.symlink(sys.executable, spaced / "python")
        scratch = tmp_path / "my scratch $(touch ran)"
        config = parse_cluster_config(
            "[cluster]\ncores = 1\nmemory = \"2GB\"\nwait_s = 60\n"
            f"local_directory = {json.dumps(str(scratch))}\n"
            f"python = {json.dumps(str(spaced / 'python'))}\n", "local.toml")
        client, cluster = jobqueue_cluster("jobqueue-local", config)
        try:
            assert len(client.scheduler_info()["workers"]) == 1
        finally:
            client.close()
            cluster.close()
        assert scratch.is_dir() and not marker.exists()
        assert not (tmp_path / "ran").exists() and not Path("ran").exists()
