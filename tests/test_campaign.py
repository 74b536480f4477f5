"""Campaigns: schema and validation, deterministic sampling, run statuses, chunked crash-safe
storage (kill -9 and resume), local processes and a local Dask cluster give identical rows."""

import hashlib
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import seacrane

pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")

from seacrane.campaign.cli import main  # noqa: E402
from seacrane.campaign.spec import (  # noqa: E402
    Distribution,
    load_campaign,
    parse_campaign,
    parse_criterion,
    run_chunk,
)
from seacrane.campaign.store import (  # noqa: E402
    CampaignStore,
    resume_campaign,
    run_campaign,
    tables_identical,
)
from seacrane.errors import SeacraneInputError  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

SMALL = """\
[campaign]
id = "small"
base = "fig5"
seed = 3
samples = 12
controllers = ["fsmc", "lqr"]
criterion = "payload_band_m <= 0.004 and sway_band_rad < 0.01"
chunk_size = 2
bootstrap = 200

[parameters]
duration = 6.0
"crane.rope_length" = { dist = "uniform", low = 0.5, high = 0.85 }
"crane.payload_mass" = { dist = "normal", mean = 1.0, std = 0.2, low = 0.7, high = 1.3 }
"sensors.roll_noise_std" = { dist = "loguniform", low = 1e-4, high = 1e-2 }
"ship.roll_frequency" = { dist = "choice", values = [1.0, 1.25, 1.5], weights = [1, 2, 1] }
"estimator.prediction_steps" = { dist = "integer", low = 0, high = 2 }
controller.nominal.rope_length = 0.7
"""


HEAD = SMALL[: SMALL.index("[parameters]")] + "[parameters]\nduration = 6.0\n"


def write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def cli(*args):
    proc = subprocess.run([sys.executable, "-m", "seacrane.campaign.cli", *args],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)
    return proc.returncode, proc.stdout, proc.stderr


@pytest.fixture(scope="module")
def small_reference(tmp_path_factory):
    """The small campaign run in this process: the reference table."""
    folder = tmp_path_factory.mktemp("camp")
    path = write(folder, SMALL)
    run = run_campaign(load_campaign(path), folder / "ref", workers=1, progress=False)
    return path, pq.read_table(run.results)


# --- schema ------------------------------------------------------------------------------


def test_examples_load_and_describe_their_size():
    rob = load_campaign(EXAMPLES / "campaign-robustness.toml")
    assert rob.n_runs == 210 and rob.controllers == ("fsmc", "smc", "lqr")
    assert rob.base_id == "fig5" and rob.operability is None
    op = load_campaign(EXAMPLES / "campaign-operability.toml")
    assert op.base_id == "full-scale-mh" and op.operability is not None
    assert op.samples == len(op.operability.cells) * op.operability.runs_per_cell
    assert op.operability.diagram.period_kind == "tz"


def test_criterion_parsing_and_evaluation():
    c = parse_criterion("payload_band_m <= 0.02 and sway_band_rad < 0.01")
    assert c.metrics == ["payload_band_m", "sway_band_rad"]
    assert c.evaluate({"payload_band_m": 0.02, "sway_band_rad": 0.009})
    assert not c.evaluate({"payload_band_m": 0.021, "sway_band_rad": 0.0})
    assert not c.evaluate({"payload_band_m": math.nan, "sway_band_rad": 0.0})
    with pytest.raises(SeacraneInputError, match="unknown metric 'payload_band'"):
        parse_criterion("payload_band <= 0.02")


# --- sampling ----------------------------------------------------------------------------


def test_samples_do_not_depend_on_chunking_order_or_other_parameters(tmp_path):
    a = parse_campaign(SMALL)
    b = a.with_chunk_size(5)
    assert [a.sample(i) for i in range(12)] == [b.sample(i) for i in range(12)]
    # reordered parameter lines and an extra parameter: the shared ones draw the same values
    lines = SMALL.splitlines()
    head, params = lines[: lines.index("[parameters]") + 1], lines[lines.index("[parameters]") + 1:]
    other = "\n".join(head + params[::-1] + ['"crane.crane_height" = '
                                             '{ dist = "uniform", low = 0.9, high = 1.1 }'])
    c = parse_campaign(other)
    for i in range(12):
        sa, sc = a.sample(i), c.sample(i)
        assert sa.seed == sc.seed
        assert all(sc.values[k] == v for k, v in sa.values.items())
    assert len({a.sample(i).seed for i in range(12)}) == 12
    # another campaign seed gives other draws
    d = parse_campaign(SMALL.replace("seed = 3", "seed = 4"))
    assert d.sample(0).values["crane.rope_length"] != a.sample(0).values["crane.rope_length"]


def test_distributions_stay_in_their_bounds():
    rng = np.random.default_rng(0)
    cases = [
        (Distribution("uniform", low=0.5, high=0.9), 0.5, 0.9),
        (Distribution("normal", mean=1.0, std=0.5, low=0.9, high=1.2), 0.9, 1.2),
        (Distribution("loguniform", low=1e-4, high=1e-2), 1e-4, 1e-2),
        (Distribution("integer", low=2, high=4), 2, 4),
        (Distribution("seed"), 0, 2**31 - 1),
    ]
    for dist, lo, hi in cases:
        x = np.array([dist.sample(rng) for _ in range(2000)])
        assert x.min() >= lo and x.max() <= hi, dist
    ints = [Distribution("integer", low=2, high=4).sample(rng) for _ in range(300)]
    assert set(ints) == {2, 3, 4}
    logs = np.log10([Distribution("loguniform", low=1e-4, high=1e-2).sample(rng)
                     for _ in range(4000)])
    assert abs(np.mean(logs) + 3.0) < 0.05  # uniform in the exponent
    normal = [Distribution("normal", mean=1.0, std=0.1).sample(rng) for _ in range(4000)]
    assert abs(np.mean(normal) - 1.0) < 0.01 and abs(np.std(normal) - 0.1) < 0.01
    ch = Distribution("choice", values=("a", "b"), weights=(0.75, 0.25))
    share = np.mean([ch.sample(rng) == "a" for _ in range(4000)])
    assert abs(share - 0.75) < 0.03


# --- bad input: one line, exit 2 ---------------------------------------------------------

BAD = [
    ('"crane.ropelength" = 0.6', "parameters.crane.ropelength = 0.6: crane: unknown key "
                                 "'ropelength' (did you mean 'rope_length'?)"),
    ('"ship.hs" = 2.0', "ship: unknown key 'hs'"),
    ('"crane.rope_length" = { dist = "uniform", low = 0.9, high = 0.5 }',
     "parameters.crane.rope_length: uniform needs low < high, got low=0.9, high=0.5"),
    ('"crane.rope_length" = { dist = "uniform", low = -0.1, high = 0.5 }',
     "parameters.crane.rope_length = -0.1: crane.rope_length: must be in"),
    ('"sensors.roll_noise_std" = { dist = "loguniform", low = 0.0, high = 0.1 }',
     "loguniform needs 0 < low < high"),
    ('"crane.payload_mass" = { dist = "normal", mean = 1.0, std = 0.0 }',
     "normal needs std > 0"),
    ('"crane.payload_mass" = { dist = "normal", mean = 1.0, std = 0.1, low = 5.0, high = 6.0 }',
     "holds no probability"),
    ('"crane.payload_mass" = { dist = "gauss", mean = 1.0 }',
     "parameters.crane.payload_mass.dist: must be one of fixed, uniform"),
    ('"crane.payload_mass" = { dist = "uniform", low = 0.5, hgh = 1.0 }', "unknown key 'hgh'"),
    ('"estimator.prediction_steps" = { dist = "integer", low = 3, high = 1 }',
     "integer needs low <= high"),
    ('"band_start" = { dist = "uniform", low = 1.0, high = 7.0 }',
     "parameters.band_start = 7.0: band_start: must be below the duration (6 s)"),
]


@pytest.mark.parametrize("line, message", BAD)
def test_bad_parameter_is_one_line_exit_2(tmp_path, capsys, line, message):
    p = write(tmp_path, HEAD + line + "\n")
    assert main(["run", str(p), "--out", str(tmp_path / "o"), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("seacrane: error: c.toml: ")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("old, new, message", [
    ('criterion = "payload_band_m <= 0.004 and sway_band_rad < 0.01"',
     'criterion = "payload_bnd_m <= 0.02"', "campaign.criterion: unknown metric 'payload_bnd_m' "
                                            "(did you mean 'payload_band_m'?)"),
    ('controllers = ["fsmc", "lqr"]', 'controllers = ["fsmc", "h-inf"]',
     "campaign.controllers: unknown controller 'h-inf'"),
    ('samples = 12', 'samples = 0', "campaign.samples: must be an integer in [1, "),
    ('base = "fig5"', 'base = "fig99"', "campaign.base: cannot read 'fig99'"),
    ('seed = 3', 'seed = -1', "campaign.seed: must be an integer >= 0"),
    ('[parameters]', '[parameter]', "unknown key 'parameter' (did you mean 'parameters'?)"),
])
def test_bad_campaign_key_is_one_line_exit_2(tmp_path, capsys, old, new, message):
    p = write(tmp_path, SMALL.replace(old, new))
    assert main(["run", str(p), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert len(err.strip().splitlines()) == 1


def test_operability_needs_a_sea_and_a_valid_scatter(tmp_path, capsys):
    harmonic = (SMALL.replace("samples = 12\n", "")
                + "[operability]\nscatter = 'iacs-north-atlantic'\n")
    assert main(["run", str(write(tmp_path, harmonic)), "--out", str(tmp_path / "o")]) == 2
    assert "base scenario's [ship] must be kind = \"sea\"" in capsys.readouterr().err
    base = (EXAMPLES / "campaign-operability.toml").read_text()
    (tmp_path / "full-scale-mh.toml").write_text((EXAMPLES / "full-scale-mh.toml").read_text())
    (tmp_path / "p.csv").write_text("hs\\tp,6,8\n1,0.5,0.3\n3,0.1,0.05\n")
    bad = base.replace('scatter = "iacs-north-atlantic"', 'scatter = "p.csv"').replace(
        'occurrence = "counts"', 'occurrence = "probability"')
    assert main(["run", str(write(tmp_path, bad)), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "p.csv: occurrence probabilities sum to 0.95, must be 1 within 0.001" in err
    (tmp_path / "e.csv").write_text("# nothing here\n")
    empty = base.replace('scatter = "iacs-north-atlantic"', 'scatter = "e.csv"')
    assert main(["run", str(write(tmp_path, empty)), "--out", str(tmp_path / "o")]) == 2
    assert "e.csv: empty scatter table" in capsys.readouterr().err
    hs_in = base.replace("[parameters]", '[parameters]\n"ship.hs" = 2.0')
    assert main(["run", str(write(tmp_path, hs_in)), "--out", str(tmp_path / "o")]) == 2
    assert "parameters.ship.hs: set by the scatter diagram" in capsys.readouterr().err


def test_subprocess_bad_input_has_no_traceback(tmp_path):
    p = write(tmp_path, SMALL.replace('"crane.rope_length" =', '"crane.rope_lenght" ='))
    code, _, err = cli("run", str(p), "--out", str(tmp_path / "o"))
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "unknown key 'rope_lenght' (did you mean 'rope_length'?)" in err


# --- runs --------------------------------------------------------------------------------


def test_diverged_and_invalid_runs_are_rows_not_failures(tmp_path):
    text = SMALL.replace("samples = 12", "samples = 8") + (
        '"controller.k2" = { dist = "choice", values = [2.5, 200.0] }\n'
        '"simulation.control_period" = { dist = "choice", values = [0.01, 0.006] }\n'
        '"simulation.integrator_step" = { dist = "choice", values = [0.002, 0.005] }\n'
    )
    # a base whose 2 ms step lets each choice be valid alone while one combination is not
    # (0.006 s with a 5 ms step)
    base = (Path(seacrane.__file__).parent / "builtin_scenarios" / "fig5.toml").read_text()
    base = re.sub(r"integrator_step = [0-9.]+", "integrator_step = 0.002", base)
    camp = parse_campaign(text, base_text=base)
    rows = pa.concat_tables([run_chunk(camp, c) for c in range(camp.n_chunks)]).to_pylist()
    assert [r["run_id"] for r in rows] == list(range(16))
    by = {}
    for r in rows:
        by.setdefault(r["status"], []).append(r)
    assert set(by) <= {"ok", "diverged", "invalid"} and {"diverged", "invalid"} <= set(by)
    for r in by["diverged"]:  # k2 = 200 makes the sliding surface unstable; LQR ignores it
        assert r["controller"] == "fsmc" and r["controller.k2"] == 200.0
        assert math.isnan(r["payload_band_m"]) and not r["success"] and "sway left" in r["message"]
    for r in by["invalid"]:
        assert r["simulation.control_period"] == 0.006 and r["simulation.integrator_step"] == 0.005
        assert "simulation" in r["message"] and not r["success"]
    for r in by["ok"]:
        assert math.isfinite(r["payload_band_m"])
        assert r["success"] == (r["payload_band_m"] <= 0.004 and r["sway_band_rad"] < 0.01)


def test_runner_hook_receives_batches_and_failures_are_marked(tmp_path):
    camp = parse_campaign(SMALL)
    calls = []

    def fake(scenarios, controller):
        calls.append((controller, len(scenarios)))
        if controller == "lqr":
            raise RuntimeError("engine exploded")
        from seacrane.campaign.spec import RunOutcome
        return [RunOutcome("ok", "", {"payload_band_m": 0.001, "sway_band_rad": 0.001})
                for _ in scenarios]

    rows = run_chunk(camp, 1, fake).to_pylist()
    assert calls == [("fsmc", 2), ("lqr", 2)]
    assert [r["status"] for r in rows] == ["ok", "error", "ok", "error"]
    assert rows[0]["success"] and "engine exploded" in rows[1]["message"]


def test_local_processes_and_chunk_sizes_give_identical_rows(tmp_path, small_reference):
    path, ref = small_reference
    run = run_campaign(load_campaign(path, chunk_size=5), tmp_path / "pool", workers=2,
                       progress=False)
    assert tables_identical(pq.read_table(run.results), ref)
    assert ref.num_rows == 24 and ref.column("run_id").to_pylist() == list(range(24))
    assert run.status == {"ok": 24}


def test_local_dask_cluster_gives_identical_rows(tmp_path, small_reference):
    distributed = pytest.importorskip("distributed")
    path, ref = small_reference
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        run = run_campaign(load_campaign(path, chunk_size=3), tmp_path / "dask",
                           scheduler=client, progress=False)
    assert tables_identical(pq.read_table(run.results), ref)


def test_dask_scheduler_file_plugin_and_one_numba_thread_per_worker(tmp_path, small_reference,
                                                                    capsys):  # fmt: skip
    distributed = pytest.importorskip("distributed")
    from seacrane.campaign.store import DASK_WORKER_ENV, dask_client

    path, ref = small_reference
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, env=DASK_WORKER_ENV) as cluster:
        sched = tmp_path / "scheduler.json"
        sched.write_text(json.dumps({"type": "Scheduler", "address": cluster.scheduler_address,
                                     "id": "test", "services": {}, "started": 0,
                                     "workers": {}}))  # fmt: skip
        assert main(["run", str(path), "--out", str(tmp_path / "sf"), "--scheduler-file",
                     str(sched), "--quiet"]) == 0  # fmt: skip
        assert tables_identical(pq.read_table(tmp_path / "sf" / "results.parquet"), ref)
        client, _ = dask_client(None, 2, scheduler_file=str(sched))
        try:
            plugins = client.run(lambda dask_worker: sorted(dask_worker.plugins))
            threads = client.run(lambda: os.environ.get("NUMBA_NUM_THREADS"))
        finally:
            client.close()
    assert all("seacrane" in names for names in plugins.values()), plugins
    assert set(threads.values()) == {"1"}
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(tmp_path / "x"), "--scheduler-file",
                 str(tmp_path / "nope.json")]) == 2  # fmt: skip
    assert "--scheduler-file" in capsys.readouterr().err


# --- crash safety ------------------------------------------------------------------------


def test_kill_9_then_resume_gives_the_uninterrupted_table(tmp_path, small_reference):
    path, ref = small_reference
    out = tmp_path / "killed"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "seacrane.campaign.cli", "run", str(path),
                             "--out", str(out), "--workers", "1", "--chunk-size", "1",
                             "--runner", "interpreted", "--quiet"], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    chunks = out / "chunks"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if chunks.is_dir() and len(list(chunks.glob("chunk-*.parquet"))) >= 3:
            break
        if proc.poll() is not None:
            pytest.fail("the campaign finished before it could be killed")
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    done = sorted(chunks.glob("chunk-*.parquet"))
    assert 3 <= len(done) < 12 and not (out / "results.parquet").exists()
    # what a kill in the middle of a write leaves behind, and a damaged chunk file
    (chunks / ".chunk-000011.parquet.x1y2.tmp").write_bytes(b"PAR1 half written")
    (chunks / "chunk-000010.parquet").write_bytes(b"not parquet")
    code, out_text, err = cli("resume", str(out), "--workers", "1")
    assert code == 0, err
    assert "Traceback" not in err
    table = pq.read_table(out / "results.parquet")
    ids = table.column("run_id").to_pylist()
    assert ids == list(range(24))  # none lost, none duplicated
    assert tables_identical(table, ref)
    assert not list(chunks.glob(".*.tmp"))
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "complete" and len(manifest["sessions"]) == 2
    assert manifest["sessions"][1]["stale_temporaries_removed"] == 1
    assert manifest["sessions"][1]["chunks_on_disk"] == len(done)
    assert "P(success)" in out_text  # the summary is printed


def test_run_into_a_folder_of_another_campaign_is_refused(tmp_path, capsys, small_reference):
    path, _ = small_reference
    folder = path.parent / "ref"
    other = write(tmp_path, SMALL.replace("seed = 3", "seed = 5"))
    assert main(["run", str(other), "--out", str(folder), "--workers", "1"]) == 2
    assert "holds the results of another campaign" in capsys.readouterr().err
    # the same campaign again: nothing to run, the table is unchanged
    run = run_campaign(load_campaign(path), folder, workers=1, progress=False)
    assert run.executed_runs == 0 and run.runs == 24
    assert main(["resume", str(tmp_path / "nowhere")]) == 2
    assert "not a campaign results folder" in capsys.readouterr().err


def test_provenance_in_manifest_and_every_result_file(small_reference):
    path, ref = small_reference
    folder = path.parent / "ref"
    manifest = json.loads((folder / "manifest.json").read_text())
    prov = manifest["provenance"]
    import seacrane

    assert prov["seacrane_version"] == seacrane.__version__
    assert "git_commit" in prov and (prov["git_commit"] is None or len(prov["git_commit"]) == 40)
    assert prov["campaign_sha256"] == hashlib.sha256(path.read_bytes()).hexdigest()
    base = (ROOT / "src/seacrane/builtin_scenarios/fig5.toml").read_bytes()
    assert prov["base_scenario"] == {"ref": "fig5", "id": "fig5",
                                     "sha256": hashlib.sha256(base).hexdigest()}
    assert prov["campaign_seed"] == 3 and "spawn_key" in prov["design"]["seeding"]
    names = [m["name"] for m in prov["metrics"]]
    assert "payload_band_m" in names and all(m["unit"] and m["definition"]
                                             for m in prov["metrics"])
    band = next(m for m in prov["metrics"] if m["name"] == "payload_band_m")
    assert band["unit"] == "m" and band["definition"].startswith("max |Y_p − Y_d|")
    for f in [folder / "results.parquet", *sorted((folder / "chunks").glob("*.parquet"))]:
        meta = json.loads(pq.read_schema(f).metadata[b"seacrane"])
        assert meta["provenance"] == prov
    # the seeds are in the rows, the summary carries the provenance too
    assert ref.column("seed").to_pylist()[::2] == [parse_campaign(SMALL).sample(i).seed
                                                   for i in range(12)]
    summary = json.loads((folder / "summary.json").read_text()) if (
        folder / "summary.json").exists() else None
    if summary is not None:
        assert summary["provenance"] == prov


def test_summary_command_writes_the_tables(small_reference, capsys):
    path, _ = small_reference
    folder = path.parent / "ref"
    assert main(["summary", str(folder)]) == 0
    out = capsys.readouterr().out
    assert "| fsmc | 12 |" in out and "fsmc − lqr" in out
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["controllers"]["fsmc"]["runs"] == 12 and summary["complete"]
    table = CampaignStore.open(folder).read_results()
    ok = np.asarray(table.column("success").to_pylist())
    ctl = np.asarray(table.column("controller").to_pylist())
    assert summary["controllers"]["lqr"]["success"]["estimate"] == pytest.approx(
        ok[ctl == "lqr"].mean())


def test_resume_of_a_complete_campaign_runs_nothing(small_reference):
    path, ref = small_reference
    run = resume_campaign(path.parent / "ref", workers=1, progress=False)
    assert run.executed_runs == 0
    assert tables_identical(pq.read_table(run.results), ref)


def test_compiled_runner_agrees_with_the_interpreted_one():
    # every controller of the campaign, the LQR baseline included, runs compiled
    camp = parse_campaign(SMALL)
    ref = run_chunk(camp, 0, "interpreted").to_pylist()
    fast = run_chunk(camp, 0, "compiled").to_pylist()
    assert [r["status"] for r in fast] == [r["status"] for r in ref] == ["ok"] * 4
    for a, b in zip(ref, fast, strict=True):
        assert a["success"] == b["success"]
        for m in ("payload_band_m", "sway_band_rad", "control_tv_N"):
            assert b[m] == pytest.approx(a[m], rel=1e-12)


def test_heading_campaign_reports_success_per_heading_and_controller(tmp_path, capsys):
    """Heading and the 3-D controller are campaign parameters; the summary gives the
    success per value of a ``choice`` parameter (here the wave heading)."""
    text = (EXAMPLES / "campaign-heading.toml").read_text()
    text = text.replace("samples = 30", "samples = 6").replace("duration = 20.0",
                                                               "duration = 10.0")
    camp = tmp_path / "heading.toml"
    camp.write_text(text)
    assert main(["run", str(camp), "--out", str(tmp_path / "out"), "--workers", "1"]) == 0
    md = (tmp_path / "out" / "summary.md").read_text()
    assert "Success by `ship.heading_deg`" in md
    # each metric's heading: its unit in brackets, then what it is
    assert "**payload_band_m** [m]: max |Y_p − Y_d| for t ≥ band_start" in md
    rows = [line for line in md.splitlines() if re.match(r"^\| (90|135|180) \|", line)]
    assert len(rows) == 3 and all(line.count("[") == 2 for line in rows)
