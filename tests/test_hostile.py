"""A corpus of hostile inputs through the command line (`docs/inputs.md`).

Every case must end in exit 2 with one line naming the field by its schema path, or in a
documented result (exit 0 for a valid, if odd, input; 1 for a run that diverges) — never a
traceback, an internal error (exit 3), a hang or a memory blow-up. The cases run in one
subprocess (``seacrane.cli.main`` in-process, output captured) with its address space
capped at 8 GiB; each case's time is recorded. Outcome counts are printed (``-s``).

Cases: every leaf field of seven built-in scenarios (the paper's planar and rig scenarios,
a sea state, the 3-D, hoist and landing ones) with NaN, inf, −1, 0, 1e300, 1e-300, a
string, a list and a table (validated by ``seacrane check``, which loads the scenario,
reads its files and packs it for the loop exactly as ``run`` does before simulating);
binary, non-UTF-8, BOM, ``/dev/zero``, FIFOs, folders, oversized and deeply nested files;
lists where names go; 1e9 s durations, 1e-8 s steps, 10 kHz roll records, 300-character
ids; roll-record, RAO and scatter CSVs; campaign TOML; damaged manifests; CLI flags and
``--out`` targets (a file, ``/dev/null``, ``/proc``, ``/sys``, under a file, read-only), and
a full disk on a small tmpfs where root can mount one.
"""

from __future__ import annotations

import collections
import copy
import json
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

from seacrane.study.scenarios import builtin_data

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("fig5", "exp3", "sea-oblique", "landing", "hoist-transfer", "harmonic-3d",
             "fig4")  # fmt: skip
MUTATIONS = {"nan": math.nan, "inf": math.inf, "neg": -1.0, "zero": 0.0, "huge": 1e300,
             "tiny": 1e-300, "str": "text", "list": [1.0, 2.0], "table": {"a": 1.0}}  # fmt: skip
ALWAYS_BAD = {"nan", "inf", "huge", "list", "table"}

RUNNER = textwrap.dedent("""
    import contextlib, io, json, resource, sys, time
    resource.setrlimit(resource.RLIMIT_AS, (8 * 2**30, 8 * 2**30))
    from seacrane.cli import main
    cases = json.load(open(sys.argv[1]))
    out = []
    for case in cases:
        err, std = io.StringIO(), io.StringIO()
        t = time.perf_counter()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(std):
            try:
                rc = main(case["argv"])
            except SystemExit as exc:  # argparse usage errors
                rc = exc.code if isinstance(exc.code, int) else 2
        out.append({"id": case["id"], "rc": rc, "stderr": err.getvalue(),
                    "seconds": time.perf_counter() - t})
    json.dump(out, open(sys.argv[2], "w"))
""")


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"


def toml_dump(d: dict, prefix: str = "") -> str:
    """A TOML document of a dict (tables after the scalars)."""
    lines, tables = [], []
    for k, v in d.items():
        (tables if isinstance(v, dict) else lines).append((k, v))
    text = "".join(f"{k} = {_toml_value(v)}\n" for k, v in lines)
    for k, v in tables:
        text += f"\n[{prefix}{k}]\n" + toml_dump(v, f"{prefix}{k}.")
    return text


def _leaves(d: dict, path: tuple = ()):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, (*path, k))
        else:
            yield (*path, k), v


class Corpus:
    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.cases: list[dict] = []
        self.expect: dict[str, tuple[str, str | None]] = {}

    def file(self, name: str, content: str | bytes) -> Path:
        p = self.folder / name
        p.parent.mkdir(parents=True, exist_ok=True)
        (p.write_bytes if isinstance(content, bytes) else p.write_text)(content)
        return p

    def add(self, cid: str, argv: list[str], expect: str, field: str | None = None) -> None:
        """``expect``: "input" (exit 2 naming ``field``), "ok" (exit 0), "input_or_ok" (0,
        or 2 naming ``field``), "done" (0 or 1: a result, maybe a diverged run)."""
        assert cid not in self.expect, cid
        self.cases.append({"id": cid, "argv": [str(a) for a in argv]})
        self.expect[cid] = (expect, field)


def build(folder: Path) -> Corpus:
    c = Corpus(folder)
    out = folder / "out"
    # 1. every leaf field of seven built-in scenarios, nine mutations each
    for sid in SCENARIOS:
        base = builtin_data(sid)
        for path, value in _leaves(base):
            field = ".".join(path)
            for name, new in MUTATIONS.items():
                if name == "str" and isinstance(value, str):
                    continue
                data = copy.deepcopy(base)
                node = data
                for k in path[:-1]:
                    node = node[k]
                node[path[-1]] = copy.deepcopy(new)
                f = c.file(f"fields/{sid}/{field}.{name}.toml", toml_dump(data))
                expect = "input" if (name in ALWAYS_BAD or isinstance(value, str | bool)
                                     or name == "str") else "input_or_ok"  # fmt: skip
                c.add(f"{sid}:{field}:{name}", ["check", f], expect, field)
    # 2. files that are not scenario text
    fig5 = toml_dump(builtin_data("fig5"))
    c.add("binary", ["run", c.file("bin.toml", bytes(range(256)) * 8), "--out", out],
          "input", "scenario")
    c.add("latin-1", ["run", c.file("latin.toml", 'id = "caf\xe9"\n'.encode("latin-1")),
                      "--out", out], "input", "scenario")  # fmt: skip
    c.add("bom", ["check", c.file("bom.toml", b"\xef\xbb\xbf" + fig5.encode())], "ok")
    c.add("utf-16", ["check", c.file("u16.toml", fig5.encode("utf-16"))], "input", "scenario")
    c.add("dev-zero", ["run", "/dev/zero", "--out", out], "input", "scenario")
    c.add("dev-null", ["check", "/dev/null"], "input", "scenario")
    fifo = folder / "fifo.toml"
    os.mkfifo(fifo)
    c.add("fifo", ["run", fifo, "--out", out], "input", "scenario")
    (folder / "dir.toml").mkdir()
    c.add("folder", ["check", folder / "dir.toml"], "input", "scenario")
    big = folder / "big.toml"
    with open(big, "wb") as fh:
        fh.truncate(65 * 2**20)  # sparse: 65 MiB of NULs, over the 64 MiB limit
    c.add("oversized", ["check", big], "input", "scenario")
    c.add("missing", ["check", folder / "nope.toml"], "input", "scenario")
    c.add("empty", ["check", c.file("empty.toml", "")], "input", "id")
    c.add("deep-array", ["check", c.file("deep.toml", "x = " + "[" * 50000 + "]" * 50000)],
          "input", "nested too deeply")
    c.add("deep-table", ["check", c.file("deep2.toml", 'id = "d"\nship = ' + "{a = " * 3000
                                          + "1" + "}" * 3000)], "input")  # fmt: skip
    c.add("malformed", ["check", c.file("bad.toml", "id = \n[[[")], "input", "malformed TOML")
    c.add("typo-key", ["check", c.file("typo.toml", fig5.replace("trolley_mass", "trolly_mass"))],
          "input", "trolly_mass")
    c.add("typo-section", ["check", c.file("typo2.toml", fig5.replace("[crane]", "[crame]"))],
          "input", "crame")
    # lists and tables where names go
    for key, line in {"id": 'id = ["a", "b"]', "ship.kind": '[ship]\nkind = ["sea"]',
                      "controller.switching": '[controller]\nswitching = ["sat"]',
                      "ship.spectrum": '[ship]\nkind = "sea"\nspectrum = ["jonswap"]',
                      "ship.motions": '[ship]\nkind = "sea"\nmotions = "roll"',
                      "controller.user": '[controller]\nuser = ["x.py:f"]'}.items():
        text = (line if key == "id" else 'id = "lists"\n' + line) + "\n"
        c.add(f"list-for-name:{key}", ["check", c.file(f"lists/{key}.toml", text)], "input",
              key)
    c.add("id-300", ["run", c.file("longid.toml", fig5.replace('id = "fig5"', 'id = "'
                                                                + "a" * 300 + '"')),
                     "--out", out], "input", "id")  # fmt: skip
    c.add("id-path", ["check", c.file("pathid.toml", fig5.replace('id = "fig5"',
                                                                  'id = "../../etc/x"'))],
          "input", "id")  # fmt: skip
    for name, text in {"duration-1e9": ("duration = 20.0", "duration = 1e9"),
                       "duration-1e6-1e-4": ("integrator_step = 0.01", "integrator_step = 1e-4"
                                             "\ncontrol_period = 0.01")}.items():
        if name == "duration-1e6-1e-4":
            body = fig5.replace("duration = 20.0", "duration = 1e6").replace(*text)
        else:
            body = fig5.replace(*text)
        c.add(name, ["run", c.file(f"{name}.toml", body), "--out", out], "input", "duration")
    c.add("step-1e-8", ["run", c.file("step.toml", fig5.replace("integrator_step = 0.01",
                                                                "integrator_step = 1e-8")),
                        "--out", out], "input", "integrator_step")  # fmt: skip
    c.add("step-1e-7", ["run", c.file("step7.toml", fig5.replace("integrator_step = 0.01",
                                                                 "integrator_step = 1e-7")),
                        "--out", out], "input", "integrator_step")  # fmt: skip
    c.add("step-not-dividing", ["check", c.file("step3.toml", fig5.replace(
        "integrator_step = 0.01", "integrator_step = 0.003"))], "input", "integrator_step")
    c.add("duration-below-period", ["check", c.file("short.toml", fig5.replace(
        "duration = 20.0", "duration = 0.004"))], "input", "duration")
    # 3. roll records
    t = np.arange(0.0, 25.0, 0.01)
    good = "time,roll\n" + "".join(f"{a:.4f},{0.02 * np.sin(1.25 * a):.6f}\n" for a in t)
    records = {
        "ok": good,
        "10kHz": "time,roll\n" + "".join(f"{a:.5f},{0.02 * np.sin(1.25 * a):.6f}\n"
                                         for a in np.arange(0.0, 25.0, 1e-4)),
        "nan": good.replace("0.0100,", "0.0100,nan\n0.0150,", 1),
        "text": good.replace("0.0100,", "0.0100,abc\n#", 1),
        "non-monotonic": good.replace("0.0200,", "0.0050,", 1),
        "empty": "",
        "header-only": "time,roll\n",
        "no-roll": "time,heave\n0,0\n1,0\n2,0\n3,0\n",
        "unknown-column": "time,roll,yaw\n0,0,0\n",
        "ragged": "time,roll\n0,0\n1\n",
        "short": "time,roll\n0,0\n1,0\n",
        "too-short-for-the-run": "time,roll\n" + "".join(f"{a:.4f},0.0\n" for a in t[:500]),
        "binary": "time,roll\n\x00\x01\x02",
        "huge-values": good.replace("0.0100,", "0.0100,1e300\n0.0150,", 1),
        "inf-time": good.replace("0.0100,", "inf,", 1),
    }
    for name, text in records.items():
        c.file(f"rec/{name}.csv", text)
        scen = c.file(f"rec/{name}.toml", f'id = "rec"\nduration = 20.0\n[ship]\nkind = '
                                          f'"recorded"\nfile = "{name}.csv"\n')  # fmt: skip
        c.add(f"roll-csv:{name}", ["check", scen], "ok" if name == "ok" else "input",
              None if name == "ok" else "ship")
    c.add("roll-csv:missing", ["check", c.file("rec/missing.toml", 'id = "rec"\n[ship]\nkind '
                                               '= "recorded"\nfile = "gone.csv"\n')],
          "input", "ship.file")  # fmt: skip
    c.add("roll-csv:folder", ["check", c.file("rec/folder.toml", 'id = "rec"\n[ship]\nkind = '
                                              '"recorded"\nfile = "."\n')], "input",
          "ship.file")  # fmt: skip
    c.add("roll-csv:dev-zero", ["check", c.file("rec/zero.toml", 'id = "rec"\n[ship]\nkind '
                                                '= "recorded"\nfile = "/dev/zero"\n')],
          "input", "ship.file")  # fmt: skip
    # 4. RAO tables
    sea = toml_dump(builtin_data("exp3"))
    raos = {
        "garbage": "a,b,c\n1,2\n",
        "nan": "dof,omega,heading_deg,amplitude,phase_deg\nroll,0.5,90,nan,0\n",
        "negative-omega": "dof,omega,heading_deg,amplitude,phase_deg\nroll,-0.5,90,0.1,0\n",
        "unknown-dof": "dof,omega,heading_deg,amplitude,phase_deg\nyawl,0.5,90,0.1,0\n",
        "binary": "\x00\x00\x00",
        "empty": "",
    }
    for name, text in raos.items():
        c.file(f"rao/{name}.csv", text)
        scen = c.file(f"rao/{name}.toml", sea.replace('model_scale = 25.0', 'model_scale = '
                                                      f'25.0\nrao_file = "{name}.csv"'))
        c.add(f"rao-csv:{name}", ["check", scen], "input", "rao")
    # 5. campaign files
    camp = textwrap.dedent("""\
        [campaign]
        id = "hostile"
        base = "fig5"
        seed = 1
        samples = 4
        controllers = ["fsmc"]
        criterion = "payload_band_m <= 0.004"
        chunk_size = 2

        [parameters]
        duration = 6.0
        "crane.rope_length" = { dist = "uniform", low = 0.5, high = 0.85 }
    """)
    c.add("campaign:ok", ["check", c.file("camp/ok.toml", camp)], "ok")
    bad_campaigns = {
        "samples-zero": ("samples = 4", "samples = 0", "samples"),
        "samples-neg": ("samples = 4", "samples = -3", "samples"),
        "samples-huge": ("samples = 4", "samples = 1000000000000", "samples"),
        "samples-str": ("samples = 4", 'samples = "many"', "samples"),
        "samples-list": ("samples = 4", "samples = [4]", "samples"),
        "seed-neg": ("seed = 1", "seed = -1", "seed"),
        "seed-float": ("seed = 1", "seed = 1.5", "seed"),
        "no-controllers": ('controllers = ["fsmc"]', "controllers = []", "controllers"),
        "unknown-controller": ('controllers = ["fsmc"]', 'controllers = ["fsmcc"]',
                               "controllers"),
        "controllers-str": ('controllers = ["fsmc"]', 'controllers = "fsmc"', "controllers"),
        "criterion-syntax": ('criterion = "payload_band_m <= 0.004"', 'criterion = "<= <="',
                             "criterion"),
        "criterion-code": ('criterion = "payload_band_m <= 0.004"',
                           'criterion = "__import__(\'os\').system(\'true\')"', "criterion"),
        "criterion-unknown-metric": ('criterion = "payload_band_m <= 0.004"',
                                     'criterion = "nope <= 1"', "criterion"),
        "chunk-zero": ("chunk_size = 2", "chunk_size = 0", "chunk_size"),
        "chunk-str": ("chunk_size = 2", 'chunk_size = "2"', "chunk_size"),
        "base-missing": ('base = "fig5"', 'base = "nowhere.toml"', "base"),
        "base-list": ('base = "fig5"', 'base = ["fig5"]', "base"),
        "base-dev-zero": ('base = "fig5"', 'base = "/dev/zero"', "base"),
        "dist-unknown": ('dist = "uniform"', 'dist = "unifrom"', "dist"),
        "dist-low-high": ("low = 0.5, high = 0.85", "low = 0.85, high = 0.5",
                          "crane.rope_length"),
        "dist-nan": ("low = 0.5", "low = nan", "crane.rope_length"),
        "param-unknown": ('"crane.rope_length"', '"crane.rope_lenght"', "crane.rope_lenght"),
        "param-out-of-bounds": ("high = 0.85", "high = 1e6", "crane.rope_length"),
        "id-list": ('id = "hostile"', 'id = ["x"]', "id"),
        "unknown-section": ("[parameters]", "[paramters]", "paramters"),
        "duration-huge": ("duration = 6.0", "duration = 1e12", "duration"),
    }
    for name, (old, new, field) in bad_campaigns.items():
        assert old in camp, name
        c.add(f"campaign:{name}", ["check", c.file(f"camp/{name}.toml", camp.replace(old, new))],
              "input", field)
    c.add("campaign-run:bad-workers", ["campaign", "run", folder / "camp/ok.toml", "--workers",
                                       "0", "--out", folder / "cw"], "input", "workers")
    c.add("campaign-run:bad-chunk", ["campaign", "run", folder / "camp/ok.toml",
                                     "--chunk-size", "-1", "--out", folder / "cc"], "input",
          "chunk")  # fmt: skip
    c.add("campaign-run:out-file", ["campaign", "run", folder / "camp/ok.toml", "--out",
                                    c.file("afile", "x")], "input", "--out")
    c.add("campaign-run:out-proc", ["campaign", "run", folder / "camp/ok.toml", "--out",
                                    "/proc/seacrane"], "input", "--out")
    c.add("campaign-run:runner-code", ["campaign", "run", folder / "camp/ok.toml", "--runner",
                                       "os:system"], "input", "runner")
    # 6. damaged manifests: a real store, then damaged copies of its manifest
    store = folder / "store"
    c.add("store:run", ["campaign", "run", folder / "camp/ok.toml", "--out", store, "--workers",
                        "1", "--quiet"], "done")  # fmt: skip
    c.add("store:summary", ["campaign", "summary", store], "ok")
    damage = {
        "not-json": "{not json",
        "binary": "\x00\x01\x02",
        "empty": "",
        "list": "[]",
        "format": {"format": "other/1"},
        "runner-code": {"provenance.runner": "os:system"},
        "runner-list": {"provenance.runner": ["compiled"]},
        "layout-str": {"layout": "big"},
        "n-chunks-huge": {"layout.n_chunks": 10**12},
        "runs-neg": {"layout.runs": -5},
        "chunk-size-zero": {"layout.chunk_size": 0},
        "samples-float": {"layout.samples": 4.5},
        "controllers-code": {"layout.controllers": ["__import__('os')"]},
        "text-edited": {"campaign_text": "[campaign]\nid = 'x'\n"},
        "base-text-int": {"base_text": 5},
        "sessions-str": {"sessions": "none"},
        "no-provenance": {"provenance": None},
    }
    c.damage = damage  # applied by the test after store:run (the store must exist first)
    for name in damage:
        for cmd in ("resume", "summary"):
            # a runner is only ever run by resume: summary reads the table and runs nothing
            expect = "ok" if cmd == "summary" and name.startswith("runner") else "input"
            c.add(f"manifest:{name}:{cmd}", ["campaign", cmd, folder / f"damaged-{name}"],
                  expect, "manifest" if name in ("not-json", "binary", "empty") else None)
    # 7. command-line flags and --out targets
    fig5_file = c.file("fig5.toml", fig5)
    flags = {
        "unknown-command": (["fly"], "invalid choice"),
        "no-command": ([], "usage"),
        "engine": (["run", "fig5", "--engine", "turbo"], "engine"),
        "seed-neg": (["run", "fig5", "--seed", "-1", "--out", out], "seed"),
        "seed-text": (["run", "fig5", "--seed", "x"], "seed"),
        "step-zero": (["run", "fig5", "--integrator-step", "0", "--out", out], "integrator_step"),
        "step-nan": (["run", "fig5", "--integrator-step", "nan", "--out", out],
                     "integrator_step"),
        "step-neg": (["run", "fig5", "--integrator-step", "-0.01", "--out", out],
                     "integrator_step"),
        "controller-unknown": (["run", "fig5", "--controller", "fsmcc", "--out", out],
                               "controller"),
        "controller-missing-file": (["run", "fig5", "--controller", "nope.py:f", "--out", out],
                                    "controller"),
        "compare-empty": (["compare", "fig5", "--controllers", "", "--out", out], "controllers"),
        "compare-unknown": (["compare", "fig5", "--controllers", "fsmc,xyz", "--out", out],
                            "controllers"),
        "only-unknown": (["reproduce", "--only", "fig99", "--out", out], "--only"),
        "scenario-typo": (["run", "fig55", "--out", out], "scenario"),
        "out-file": (["run", fig5_file, "--out", fig5_file], "--out"),
        "out-dev-null": (["run", "fig5", "--out", "/dev/null"], "--out"),
        "out-proc": (["run", "fig5", "--out", "/proc/seacrane"], "--out"),
        "out-sys": (["run", "fig5", "--out", "/sys/seacrane"], "--out"),
        "out-under-file": (["run", "fig5", "--out", str(fig5_file) + "/sub"], "--out"),
        "compare-out-proc": (["compare", "fig5", "--out", "/proc/x"], "--out"),
        "reproduce-out-file": (["reproduce", "--only", "fig5", "--out", fig5_file], "--out"),
        "check-nothing": (["check"], None),
    }
    for name, (argv, field) in flags.items():
        c.add(f"flag:{name}", argv, "input", field)
    if os.geteuid() != 0:  # root writes through permissions
        ro = folder / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        c.add("out-read-only", ["run", "fig5", "--out", ro / "sub"], "input", "--out")
    c.add("valid-run", ["run", fig5_file, "--out", out], "ok")
    # 8. found by a hostile review: jointly odd values, user code that exits, option names
    odd = {
        "title-mentions-campaign": ('id = "t"\ntitle = "see [campaign] docs"\n', "ok", None),
        "nested-estimator-steps": ('id = "e"\n[controller_3d.pitch_estimator]\n'
                                   'prediction_steps = 4611686018427387904\n', "input",
                                   "controller_3d.pitch_estimator.prediction_steps"),
        "nested-estimator-noise": ('id = "e"\n[controller_3d.heave_estimator]\n'
                                   'measurement_noise = 1e300\n', "input",
                                   "controller_3d.heave_estimator.measurement_noise"),
        "process-noise-huge": ('id = "e"\n[estimator]\nprocess_noise = [1e308, 1e308, 1e308]'
                               '\n', "input", "estimator.process_noise[0]"),
        "rig-torque": ('id = "e"\n[rig.drive]\ntorque_constant = 1e300\n', "input",
                       "rig.drive.torque_constant"),
        "rig-imu-bias": ('id = "e"\n[rig.imu]\nbias = 1e300\n', "input", "rig.imu.bias"),
        "fuzzy-gain-negative": ('id = "e"\n[controller]\nfuzzy_gain_range = [-1e6, -1e5]\n',
                                "input", "controller.fuzzy_gain_range"),
        "sliding-range-huge": ('id = "e"\n[controller]\nsliding_range = [-1e308, 1e308]\n',
                               "input", "controller.sliding_range"),
        "sea-capsizes": ('id = "e"\n[ship]\nkind = "sea"\nhs = 30.0\ntp = 1.0\n[ship.hull]'
                         '\nlength = 1.0\nbeam = 0.5\ndraught = 0.1\nblock_coefficient = 0.8'
                         '\nmetacentric_height = 5.0\n', "input", "ship.hs"),
        "hull-incomplete": ('id = "e"\n[ship]\nkind = "sea"\n[ship.hull]\nlength = 100.0\n',
                            "input", "ship.hull."),
        "omega-band": ('id = "e"\n[ship]\nkind = "sea"\nomega_min = 3.0\nomega_max = 1.0\n'
                       '[ship.hull]\nlength = 120.0\nbeam = 40.0\ndraught = 6.0\n'
                       'block_coefficient = 0.8\nmetacentric_height = 5.0\n', "input",
                       "ship.omega_max"),
        "motions-twice": ('id = "e"\n[ship]\nkind = "sea"\nmotions = ["roll", "roll"]\n'
                          '[ship.hull]\nlength = 120.0\nbeam = 40.0\ndraught = 6.0\n'
                          'block_coefficient = 0.8\nmetacentric_height = 5.0\n', "input",
                          "ship.motions"),
        "hoist-strings": ('id = "e"\n[hoist]\nprofile = [["0", "0.9"], ["1e1", "0.5"]]\n',
                          "input", "hoist.profile[0][0]"),
        "initial-sway-near-half-pi": ('id = "e"\n[simulation]\ninitial_sway_theta = 1.5707963'
                                      '\n', "input", "simulation.initial_sway_theta"),
        "landing-pitch-phase": ('id = "e"\n[landing]\npitch_phase = 1e9\n', "input",
                                "pitch_phase"),
        "band-start-after-end": ('id = "e"\nband_start = 6.0\n', "input", "band_start"),
        "seed-beyond-int64": ('id = "e"\nseed = 9223372036854775807\n', "ok", None),
        "gamma-with-pm": ('id = "e"\n[ship]\nkind = "sea"\nspectrum = "pierson-moskowitz"'
                          '\ngamma = 3.3\n[ship.hull]\nlength = 120.0\nbeam = 40.0\n'
                          'draught = 6.0\nblock_coefficient = 0.8\nmetacentric_height = 5.0\n',
                          "input", "ship.gamma"),
        "deck-compensation-without-deck": ('id = "e"\n[controller_3d]\ndeck_compensation = '
                                           'true\n', "input",
                                           "controller_3d.deck_compensation"),
        "user-controller-and-3d": ('id = "e"\n[controller]\nuser = "ok_ctl.py:x"\n'
                                   '[controller_3d]\n', "input", "controller_3d"),
    }
    c.file("review/ok_ctl.py", "class C:\n    name = 'c'\n\n    def reset(self):\n"
           "        pass\n\n    def step(self, m):\n        return 0.0\n\n\nx = C()\n")
    for name, (text, expect, field) in odd.items():
        c.add(f"review:{name}", ["check", c.file(f"review/{name}.toml", "duration = 6.0\n"
                                                 + text)], expect, field)  # fmt: skip
    c.file("review/exits.py", "import sys\nsys.exit(7)\n")
    c.file("review/base_exc.py", "class E(BaseException):\n    pass\n\nraise E('x')\n")
    c.file("review/notfunc.py", "import numpy as np\nfrom seacrane.control.protocol import "
           "KernelController\nctl = KernelController(42, np.zeros(3), np.zeros(3), "
           "name='k')\n")
    c.file("review/stepexit.py", "class C:\n    name = 'c'\n\n    def reset(self):\n"
           "        pass\n\n    def step(self, m):\n        raise SystemExit(5)\n\n\n"
           "x = C()\n")
    for name, spec in (("exits-at-import", "exits.py:x"), ("base-exception", "base_exc.py:x"),
                       ("step-not-a-function", "notfunc.py:ctl")):
        c.add(f"review:controller-{name}", ["run", "fig4", "--controller",
                                            folder / "review" / spec, "--out", out], "input",
              "--controller")  # fmt: skip
        c.add(f"review:compare-{name}", ["compare", "fig4", "--controllers",
                                         f"fsmc,{folder / 'review' / spec}", "--out", out],
              "input", "--controllers")  # fmt: skip
    c.add("review:step-raises-systemexit", ["run", "fig4", "--controller",
                                            folder / "review" / "stepexit.py:x", "--out", out],
          "done")  # fmt: skip
    c.file("review/camp-exit.toml", camp.replace('controllers = ["fsmc"]',
                                                 'controllers = ["exits.py:x"]'))
    c.add("review:campaign-controller-exits", ["check", folder / "review" / "camp-exit.toml"],
          "input", "campaign.controllers")
    c.add("review:campaign-weights-overflow", ["check", c.file("review/w.toml", camp.replace(
        '"crane.rope_length" = { dist = "uniform", low = 0.5, high = 0.85 }',
        '"ship.roll_frequency" = { dist = "choice", values = [1.0, 2.0], weights = '
        '[1e308, 1e308] }'))], "ok")
    c.add("review:campaign-metric-twice", ["check", c.file("review/m.toml", camp.replace(
        "criterion = ", 'metrics = ["peak_force_N", "peak_force_N"]\ncriterion = '))],
          "input", "campaign.metrics")
    c.add("review:campaign-radius-band-before-start", ["check", c.file(
        "review/rb.toml", camp.replace('"payload_band_m <= 0.004"',
                                       '"payload_band_radius_m <= 0.004"').replace(
            "duration = 6.0", "duration = 3.0"))], "input", "band_start")
    c.add("review:campaign-fixed-unknown-path", ["check", c.file(
        "review/fp.toml", camp + '"foo.bar" = 1.0\n')], "input", "parameters.foo.bar")
    c.add("review:workers-huge", ["campaign", "run", folder / "camp/ok.toml", "--workers",
                                  "100000", "--out", folder / "wh"], "input", "--workers")
    c.add("review:controller-list", ["run", "fig4", "--controller", "fsmc,smc", "--out", out],
          "input", "--controller")
    c.add("review:step-option", ["run", "fig4", "--integrator-step", "0.003", "--out", out],
          "input", "--integrator-step")
    c.add("review:seed-flag-huge", ["run", "fig4", "--seed", str(2**64), "--out", out],
          "input", "--seed")
    c.add("review:out-name-too-long", ["run", "fig4", "--out", folder / ("a" * 300)], "input",
          "--out")
    return c


def _damage_manifest(store: Path, target: Path, change) -> None:
    import shutil

    shutil.copytree(store, target)
    path = target / "manifest.json"
    if isinstance(change, str):
        path.write_text(change)
        return
    m = json.loads(path.read_text())
    for key, value in change.items():
        node = m
        parts = key.split(".")
        for p in parts[:-1]:
            node = node[p]
        node[parts[-1]] = value
    path.write_text(json.dumps(m))


def _run(folder: Path, cases: list[dict]) -> dict[str, dict]:
    (folder / "cases.json").write_text(json.dumps(cases))
    proc = subprocess.run([sys.executable, "-c", RUNNER, str(folder / "cases.json"),
                           str(folder / "results.json")], capture_output=True, text=True,
                          timeout=900, cwd=folder)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    return {r["id"]: r for r in json.loads((folder / "results.json").read_text())}


def _judge(result: dict, expect: str, field: str | None) -> str | None:
    rc, err = result["rc"], result["stderr"]
    if "Traceback" in err:
        return "traceback"
    if result["seconds"] > 60:
        return f"took {result['seconds']:.0f} s"
    if expect == "ok":
        return None if rc == 0 else f"exit {rc}: {err.strip()[-300:]}"
    if expect == "done":
        return None if rc in (0, 1) else f"exit {rc}: {err.strip()[-300:]}"
    if expect == "input_or_ok" and rc == 0:
        return None
    if rc != 2:
        return f"exit {rc}, expected 2: {err.strip()[-300:]}"
    if field == "usage":  # no command: the help, exit 2
        return None if "usage:" in err + result.get("stdout", "") or rc == 2 else "no usage"
    errors = [line for line in err.splitlines() if "error:" in line]
    if len(errors) != 1:
        return f"{len(errors)} error lines: {err.strip()[-300:]}"
    if field is not None and field not in errors[0]:
        return f"does not name {field!r}: {errors[0][:300]}"
    return None


def test_hostile_corpus(tmp_path, capsys):
    corpus = build(tmp_path)
    # the store first (the damaged manifests are copies of it), then everything else
    first = [c for c in corpus.cases if c["id"].startswith("store:")]
    results = _run(tmp_path, first)
    assert results["store:run"]["rc"] == 0, results["store:run"]["stderr"][-2000:]
    for name, change in corpus.damage.items():
        _damage_manifest(tmp_path / "store", tmp_path / f"damaged-{name}", change)
    results.update(_run(tmp_path, [c for c in corpus.cases if c not in first]))
    if os.geteuid() == 0 and sys.platform.startswith("linux"):
        full = tmp_path / "full"
        full.mkdir()
        mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=96k", "tmpfs",
                                  str(full)], capture_output=True).returncode == 0
        if mounted:
            try:
                corpus.add("full-disk", ["run", "fig5", "--out", full], "input",
                           "No space left on device")
                results.update(_run(tmp_path, [corpus.cases[-1]]))
            finally:
                subprocess.run(["umount", str(full)], capture_output=True)
    bad = {}
    outcomes: collections.Counter[str] = collections.Counter()
    for case in corpus.cases:
        r = results[case["id"]]
        expect, field = corpus.expect[case["id"]]
        problem = _judge(r, expect, field)
        outcomes[{0: "exit 0 (valid)", 1: "exit 1 (diverged)", 2: "exit 2 (bad input)"}.get(
            r["rc"], f"exit {r['rc']}")] += 1
        if problem:
            bad[case["id"]] = problem
    with capsys.disabled():
        print(f"\nhostile corpus: {len(corpus.cases)} cases: "
              + ", ".join(f"{v} {k}" for k, v in sorted(outcomes.items()))
              + f"; slowest {max(r['seconds'] for r in results.values()):.1f} s")
    assert len(corpus.cases) >= 200
    assert not bad, "\n".join(f"{k}: {v}" for k, v in list(bad.items())[:40])


def test_the_inputs_doc_lists_every_bound_and_the_budget():
    from seacrane.loop.config import GRID_ROWS_BOUND
    from seacrane.plant.dynamics import GRID_ROWS
    from seacrane.study.scenarios import BOUNDS, bounds_markdown

    text = (ROOT / "docs" / "inputs.md").read_text(encoding="utf-8")
    assert bounds_markdown() in text  # regenerate the table from BOUNDS when it changes
    assert GRID_ROWS_BOUND == GRID_ROWS
    from seacrane.loop.config import SAMPLE_ROWS_BOUND
    from seacrane.loop.kernel import LOG_ROWS
    from seacrane.plant.sensors import MRU_LOOP_CHANNELS

    assert SAMPLE_ROWS_BOUND == LOG_ROWS + 2 + len(MRU_LOOP_CHANNELS)
    assert all(lo <= hi for lo, hi, _ in BOUNDS.values())


def test_every_builtin_and_example_is_within_the_bounds():
    from seacrane.campaign.spec import load_campaign
    from seacrane.study.scenarios import builtin_ids, load_scenario

    for sid in builtin_ids():
        load_scenario(sid)
    for path in sorted((ROOT / "examples").glob("*.toml")):
        if "campaign" in path.name:
            campaign = load_campaign(path)
            for i in range(min(campaign.samples, 40)):
                campaign.scenario(i)
        else:
            load_scenario(path)
