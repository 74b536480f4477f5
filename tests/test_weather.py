"""Weather windows (issue 21.6): the limit-table and record readers, the step rule between
period classes, headings, windows with gaps, waiting times (against a brute-force count),
and the CLI on a real NDBC record (station 44005, 2012)."""

from __future__ import annotations

import csv
import datetime as dt
import gzip
import math
from pathlib import Path

import numpy as np
import pytest

from seacrane.campaign.cli import main
from seacrane.campaign.weather import (
    LIMIT_COLUMNS,
    SeaRecord,
    class_bounds,
    read_limits,
    read_record,
    relative_heading_deg,
    window_statistics,
    workable_mask,
)
from seacrane.errors import SeacraneInputError

DATA = Path(__file__).resolve().parent / "data" / "weather"
NDBC = DATA / "44005h2012.txt.gz"
LIMITS = DATA / "limits-small.csv"
HEAD = ",".join(LIMIT_COLUMNS)
H = 3600


def limits_file(tmp_path, rows, name="limits.csv"):
    p = tmp_path / name
    p.write_text(HEAD + "\n" + "\n".join(rows) + "\n")
    return p


def record(hs, tp, times=None, heading=None):
    n = len(hs)
    t = np.arange(n, dtype=np.int64) * H if times is None else np.asarray(times, np.int64)
    nan = np.full(n, np.nan)
    return SeaRecord(t, np.asarray(hs, float), np.asarray(tp, float), nan,
                     nan if heading is None else np.asarray(heading, float), "csv", "test")


def test_step_rule_between_period_classes_and_outside_the_table(tmp_path):
    p = limits_file(tmp_path, ["a,best,tp,6,2.0,,,x", "a,best,tp,8,1.0,,,x",
                               "a,best,tp,10,,,,x"])  # class 10 s: nothing workable
    table = read_limits(p)
    assert table.period_kind == "tp"
    # edges 5 | 7 | 9 | 11: [5,7) -> 2.0, [7,9) -> 1.0, [9,11] -> none
    lim = table.hs_limit("a", "best", np.array([4.99, 5.0, 6.99, 7.0, 8.99, 9.0, 11.0, 11.01]))
    assert np.array_equal(lim, [np.nan, 2.0, 2.0, 1.0, 1.0, np.nan, np.nan, np.nan],
                          equal_nan=True)
    rec = record([2.0, 2.01, 1.0, 0.1, 0.1], [6.0, 6.0, 8.0, 10.0, 12.0])
    valid, work = workable_mask(table, "a", rec)
    assert valid.all() and work.tolist() == [True, False, True, False, False]
    _, work = workable_mask(table, "a", rec, alpha=0.5)  # Hs <= 0.5 * limit
    assert work.tolist() == [False, False, False, False, False]


def test_headings_nearest_class_symmetric_fold_and_outside(tmp_path):
    rows = [f"a,{h},tz,{t},{lim},,,x" for h, lim in ((0, 3.0), (90, 1.0), (180, 2.0))
            for t in (5, 7)]
    table = read_limits(limits_file(tmp_path, rows))
    rec = record([1.5] * 6, [np.nan] * 6)
    rec = SeaRecord(rec.time_s, rec.hs, rec.tz, np.full(6, 6.0),
                    np.array([44.0, 46.0, 136.0, 200.0, 314.0, 350.0]), "csv", "t")
    _, work = workable_mask(table, "a", rec, heading="record")
    # 44 -> 0 (3.0 m), 46 -> 90 (1.0), 136 -> 180 (2.0), 200 -> 160 -> 180, 314 -> 46 -> 90,
    # 350 -> 10 -> 0
    assert work.tolist() == [True, False, True, True, False, True]
    with pytest.raises(SeacraneInputError, match="no 'best' rows for controller 'a'"):
        workable_mask(table, "a", rec, heading="best")
    with pytest.raises(SeacraneInputError, match="several headings and no 'best' rows"):
        workable_mask(table, "a", rec)  # auto: best, or the only heading
    # a full-circle table (a heading above 180): no fold, 270 +- 45 is its class
    rows = [f"b,{h},tz,{t},2.0,,,x" for h in (0, 90, 180, 270) for t in (5, 7)]
    table = read_limits(limits_file(tmp_path, rows, "full.csv"))
    assert table.headings("b") == [0.0, 90.0, 180.0, 270.0]
    rows = [f"c,{h},tz,{t},2.0,,,x" for h in (60, 90, 120) for t in (5, 7)]
    table = read_limits(limits_file(tmp_path, rows, "part.csv"))
    _, work = workable_mask(table, "c", rec, heading=20.0)  # outside 45..135
    assert not work.any()
    _, work = workable_mask(table, "c", rec, heading=134.0)
    assert work.all()


def test_missing_period_classes_and_heading_labels(tmp_path):
    # ops leaves out classes without a simulated cell: 9 s is missing between 7 and 11 s
    rows = [f"a,rose,tz,{t},2.0,,,x" for t in (5, 7, 11)] + ["a,rose,tz,13,1.0,,,x"]
    table = read_limits(limits_file(tmp_path, rows))
    lo, hi = class_bounds(np.array([5.0, 7.0, 11.0, 13.0]))
    assert lo.tolist() == [4.0, 6.0, 10.0, 12.0] and hi.tolist() == [6.0, 8.0, 12.0, 14.0]
    lim = table.hs_limit("a", "rose", np.array([4.0, 7.99, 8.0, 9.0, 9.99, 10.0, 12.0, 14.0]))
    assert np.array_equal(lim, [2.0, 2.0, np.nan, np.nan, np.nan, 2.0, 1.0, 1.0],
                          equal_nan=True)
    rec = record([1.0, 1.0], [np.nan, np.nan])
    rec = SeaRecord(rec.time_s, rec.hs, rec.tp, np.array([9.0, 12.5]), rec.heading_deg,
                    "csv", "t")
    _, work = workable_mask(table, "a", rec)  # auto: the only label, 'rose'
    assert work.tolist() == [False, True]
    with pytest.raises(SeacraneInputError, match="no 'all' rows"):
        workable_mask(table, "a", rec, heading="all")
    with pytest.raises(SeacraneInputError, match="no heading in degrees"):
        workable_mask(table, "a", rec, heading=90.0)


def test_relative_heading_convention():
    # waves from the bow are head seas (180), from the stern following (0), from starboard
    # (bow + 90 clockwise) travel toward +y_s (port): 90
    psi = 30.0
    got = relative_heading_deg(np.array([30.0, 210.0, 120.0, 300.0]), psi)
    assert np.allclose(got, [180.0, 0.0, 90.0, 270.0])


def brute_force(t, valid, work, t_r, step):
    """Independent count: windows by scanning; waiting time from every valid start."""
    n = len(t)

    def can_start(k):
        if not work[k]:
            return False
        j = k
        while j + 1 < n and work[j + 1] and t[j + 1] - t[j] <= 1.5 * step:
            j += 1
        return t[j] + step - t[k] >= t_r

    waits = []
    for s in range(n):
        if valid[s]:
            ks = [k for k in range(s, n) if can_start(k)]
            waits.append(t[ks[0]] - t[s] if ks else None)
    return waits


def test_windows_gaps_and_waiting_time_against_brute_force():
    rng = np.random.default_rng(7)
    n = 600
    steps = np.where(rng.random(n - 1) < 0.03, 5 * H, H)  # some 5 h gaps in the record
    t = np.concatenate([[0], np.cumsum(steps)]).astype(np.int64) + 1_325_376_000  # 2012
    valid = rng.random(n) > 0.05
    work = valid & (rng.random(n) < 0.8)
    stats = window_statistics(t, valid, work, 6 * H)
    waits = brute_force(t, valid, work, 6 * H, H)
    unc = [w for w in waits if w is not None]
    assert stats.censored[12] == sum(w is None for w in waits)
    assert stats.starts[12] == int(valid.sum())
    assert math.isclose(stats.waiting_mean_h[12], np.mean(unc) / H, rel_tol=1e-12)
    assert math.isclose(stats.workable_fraction[12], work.sum() / valid.sum())
    # windows: a gap or a non-workable record ends one
    lengths = [ln for _, ln in stats.all_windows]
    assert sum(lengths) == pytest.approx(work.sum())  # every workable hour in one window
    assert stats.windows[12] == sum(ln >= 6 for ln in lengths)
    assert stats.windows[12] < len(lengths)


def test_window_lengths_and_waiting_on_a_hand_made_series():
    # hourly: W W W x W W W W W W x x W (x = not workable), record starts 2012-03-31 20:00
    t0 = int(dt.datetime(2012, 3, 31, 20, tzinfo=dt.UTC).timestamp())
    work = np.array([1, 1, 1, 0, 1, 1, 1, 1, 1, 1, 0, 0, 1], bool)
    t = t0 + np.arange(work.size) * H
    s = window_statistics(t, np.ones(work.size, bool), work, 4 * H)
    assert [ln for _, ln in s.all_windows] == [3.0, 6.0, 1.0]
    # starts 0..3 wait 4, 3, 2, 1 h; 4..6 wait 0; 7.. cannot start any more (censored)
    assert s.censored[12] == 6 and s.starts[12] == 13
    assert s.waiting_mean_h[12] == pytest.approx((4 + 3 + 2 + 1 + 0 + 0 + 0) / 7)
    # March: records 20:00-23:00 (4 starts, waits 4, 3, 2, 1); the long window starts in April
    assert s.windows[2] == 0 and s.windows[3] == 1
    assert s.waiting_mean_h[2] == pytest.approx(2.5)
    # a 2 h gap instead of record 3 keeps it out of the fraction and still ends the window
    keep = np.arange(work.size) != 3
    s2 = window_statistics(t[keep], np.ones(keep.sum(), bool), work[keep], 4 * H)
    assert [ln for _, ln in s2.all_windows] == [3.0, 6.0, 1.0]
    assert s2.valid_h[12] == 12.0


def test_ndbc_fixture_is_read_with_its_missing_values():
    rec = read_record(NDBC)
    assert rec.kind == "ndbc" and rec.time_s.size == 8347 and rec.step_s == 3600.0
    assert int(np.sum(~np.isfinite(rec.hs))) == 29
    assert np.all(np.isnan(rec.heading_deg))  # MWD 999 throughout in 2012 at 44005
    first = dt.datetime.fromtimestamp(int(rec.time_s[0]), dt.UTC)
    assert first == dt.datetime(2011, 12, 31, 23, 50, tzinfo=dt.UTC)
    assert (rec.hs[0], rec.tp[0], rec.tz[0]) == (0.92, 5.56, 4.88)


def test_csv_record_equals_the_ndbc_record(tmp_path):
    rec = read_record(NDBC)
    plain = tmp_path / "44005h2012.txt"
    plain.write_bytes(gzip.decompress(NDBC.read_bytes()))
    assert np.array_equal(read_record(plain).hs, rec.hs, equal_nan=True)
    p = tmp_path / "r.csv"
    with p.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time", "hs", "tp", "tz"])
        for k in range(rec.time_s.size):
            when = dt.datetime.fromtimestamp(int(rec.time_s[k]), dt.UTC).strftime(
                "%Y-%m-%dT%H:%M")
            w.writerow([when] + ["" if not np.isfinite(v) else repr(float(v))
                                 for v in (rec.hs[k], rec.tp[k], rec.tz[k])])
    again = read_record(p)
    assert np.array_equal(again.time_s, rec.time_s)
    for a, b in ((again.hs, rec.hs), (again.tp, rec.tp), (again.tz, rec.tz)):
        assert np.array_equal(a, b, equal_nan=True)


@pytest.mark.parametrize(("row", "needle"), [
    ("a,best,tq,6,2.0,,,x", ":3: period_kind: must be 'tp' or 'tz'"),
    ("a,400,tp,6,2.0,,,x", ":3: heading_deg: must be a heading in [0, 360) deg, 'best'"),
    ("a,best,tp,-1,2.0,,,x", ":3: period_s: must be a period class centre"),
    ("a,best,tp,8,-0.5,,,x", ":3: hs_limit_m: must be an H_s limit in [0, 100) m"),
    ("a,best,tp,6,1.0,,,x", ":3: period_s: 6 s repeats a class"),
    ("a,best,tz,8,1.0,,,x", ":3: period_kind: must be one kind for the whole table"),
    ("a,best,tp,8", ":3: has 4 fields, the header 8"),
])
def test_bad_limit_tables_are_one_line_exit_2(tmp_path, capsys, row, needle):
    p = limits_file(tmp_path, ["a,best,tp,6,2.0,,,x", row])
    code = main(["weather", str(p), str(NDBC), "--duration-h", "6", "--out",
                 str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and str(p) + needle in err, err
    assert not (tmp_path / "o").exists()


def test_bad_records_and_options_are_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "r.csv"
    cases = [
        ("time,hs,tp\n2012-01-01T00:00,1.0,6\n2012-01-01T01:00,abc,6\n",
         "r.csv:3: hs: must be a number in [0, 100) m"),
        ("time,hs,tp\n2012-01-01T00:00,1.0,6\nyesterday,1.0,6\n", "r.csv:3: time: must be"),
        ("time,hs,tp\n2012-01-01T00:00,1.0,6\n2012-01-01T00:00,1.0,6\n", "appears twice"),
        ("time,hs,period\n2012-01-01T00:00,1.0,6\n", "r.csv:1: header: must be time,hs,tp"),
        ("time,hs,tp\n2012-01-01T00:00,1.0,6\n2012-01-01T01:00,1.0,6\n",
         "has no tz (it has tp)"),  # the table is per T_z class: no silent conversion
    ]
    for text, needle in cases:
        bad.write_text(text)
        code = main(["weather", str(LIMITS), str(bad), "--duration-h", "6", "--out",
                     str(tmp_path / "o")])
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1 and needle in err, (text, err)
    for opts, needle in ((["--duration-h", "0"], "--duration-h: must be in (0"),
                         (["--duration-h", "6", "--alpha", "1.5"], "--alpha: must be in (0, 1]"),
                         (["--duration-h", "6", "--heading", "north"], "--heading: must be"),
                         (["--duration-h", "6", "--controller", "pid"], "--controller: 'pid'"),
                         (["--duration-h", "6", "--heading", "record"], "no wave directions")):
        code = main(["weather", str(LIMITS), str(NDBC), *opts, "--out", str(tmp_path / "o")])
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1 and needle in err, (opts, err)
    assert not (tmp_path / "o").exists()


def test_cli_on_the_real_record_writes_the_statistics(tmp_path, capsys):
    out = tmp_path / "w"
    assert main(["weather", str(LIMITS), str(NDBC), "--duration-h", "10",
                 "--contingency-h", "2", "--out", str(out)]) == 0
    md = capsys.readouterr().out
    assert "T_R = T_POP + T_C = 12 h" in md and "## fsmc" in md and "## lqr" in md
    for name in ("weather.csv", "windows.csv", "weather.md", "weather.png",
                 "weather-windows.png"):
        assert (out / name).stat().st_size > 0
    rows = list(csv.DictReader((out / "weather.csv").open()))
    assert len(rows) == 2 * 13
    # the 'all' row against a direct count on the record
    table, rec = read_limits(LIMITS), read_record(NDBC)
    valid, work = workable_mask(table, "lqr", rec)
    row = next(r for r in rows if r["controller"] == "lqr" and r["month"] == "all")
    assert float(row["workable_fraction"]) == pytest.approx(work.sum() / valid.sum(), 1e-5)
    assert float(row["valid_h"]) == valid.sum() == 8347 - 29
    # the better controller (higher limits) works more and waits less in every month
    frac = {c: [float(r["workable_fraction"]) for r in rows if r["controller"] == c]
            for c in ("fsmc", "lqr")}
    wait = {c: [float(r["waiting_mean_h"]) for r in rows if r["controller"] == c]
            for c in ("fsmc", "lqr")}
    assert all(f >= g for f, g in zip(frac["fsmc"], frac["lqr"], strict=True))
    assert all(f <= g for f, g in zip(wait["fsmc"], wait["lqr"], strict=True))
    # winter is worse than summer in the Gulf of Maine
    assert frac["lqr"][0] < frac["lqr"][6]
    # December ends with the record (14 Dec): its late starts are censored, and say so
    dec = next(r for r in rows if r["controller"] == "lqr" and r["month"] == "12")
    assert int(dec["waiting_censored_starts"]) > 0
    assert "≥ " in md
    windows = list(csv.DictReader((out / "windows.csv").open()))
    assert sum(int(w["ge_t_r"]) for w in windows if w["controller"] == "lqr") == int(
        row["windows_ge_t_r"])


def test_a_users_file_is_never_replaced(tmp_path, capsys):
    out = tmp_path / "w"
    out.mkdir()
    (out / "weather.md").write_text("my notes\n")
    assert main(["weather", str(LIMITS), str(NDBC), "--duration-h", "6", "--out",
                 str(out)]) == 2
    assert "seacrane did not write it" in capsys.readouterr().err
    assert (out / "weather.md").read_text() == "my notes\n"


def test_the_docs_example_table_is_what_the_fixture_gives():
    docs = (Path(__file__).resolve().parents[1] / "docs" / "campaigns.md").read_text()
    lines = docs.splitlines()
    at = lines.index("| controller | workable | windows ≥ 12 h | expected waiting | January "
                     "| July |")
    table, rec = read_limits(LIMITS), read_record(NDBC)
    for line in lines[at + 2:at + 4]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        valid, work = workable_mask(table, cells[0], rec)
        s = window_statistics(rec.time_s, valid, work, 12 * H)

        def pct(x):  # noqa: ANN001, ANN202
            return f"{100 * x:.1f} %".replace("100.0 %", "100 %")

        wait = ("≥ " if s.censored[12] else "") + f"{s.waiting_mean_h[12]:.1f} h"
        assert cells[1:] == [pct(s.workable_fraction[12]), str(s.windows[12]), wait,
                             f"{pct(s.workable_fraction[0])}, {s.waiting_mean_h[0]:.1f} h",
                             f"{pct(s.workable_fraction[6])}, {s.waiting_mean_h[6]:.1f} h"]


def test_default_output_is_next_to_the_limits(tmp_path, capsys):
    folder = tmp_path / "op"  # an operability results folder
    folder.mkdir()
    (folder / "limits.csv").write_bytes(LIMITS.read_bytes())
    assert main(["weather", str(folder), str(NDBC), "--duration-h", "6",
                 "--controller", "lqr"]) == 0
    capsys.readouterr()
    rows = list(csv.DictReader((folder / "weather" / "weather.csv").open()))
    assert {r["controller"] for r in rows} == {"lqr"} and len(rows) == 13


def test_a_record_of_mostly_missing_waves_is_warned_about(tmp_path, capsys):
    p = tmp_path / "rt.csv"
    rows = ["time,hs,tp"] + [f"2012-01-01T{h:02d}:{m:02d},{'1.0' if m == 0 else ''},"
                             f"{'6' if m == 0 else ''}" for h in range(10) for m in (0, 20, 40)]
    p.write_text("\n".join(rows) + "\n")
    cfg = tmp_path / "l.csv"
    cfg.write_text(HEAD + "\na,best,tp,6,2.0,,,x\na,best,tp,8,2.0,,,x\n")
    assert main(["weather", str(cfg), str(p), "--duration-h", "1", "--out",
                 str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "67 % of the records have no H_s" in err


def _ndbc_text() -> str:
    return gzip.decompress(NDBC.read_bytes()).decode()


@pytest.mark.parametrize("lead", ["\n", "\n\n   \n", "# NDBC station 44005, downloaded 2013\n",
                                  "\n# a note\n\n"])
def test_an_ndbc_record_after_blank_or_comment_lines_is_read_as_ndbc(tmp_path, lead):
    """A blank first line was an internal error; a leading ``#`` note made it a CSV."""
    p = tmp_path / "44005.txt"
    p.write_text(lead + _ndbc_text())
    rec = read_record(p)
    assert rec.kind == "ndbc"
    assert np.array_equal(rec.hs, read_record(NDBC).hs, equal_nan=True)


@pytest.mark.parametrize("data", [b"\x00\x01\x02binary\x00" * 50, b"PK\x03\x04" + bytes(300),
                                  b"\xff\xfe\xfa" * 40])
def test_a_binary_limits_file_is_one_line_exit_2(tmp_path, capsys, data):
    p = tmp_path / "limits.csv"
    p.write_bytes(data)
    code = main(["weather", str(p), str(NDBC), "--duration-h", "6", "--out",
                 str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert "LIMITS: " in err and str(p) in err


def test_a_gzip_bomb_record_is_refused_in_bounded_memory_and_time(tmp_path):
    """0.8 MB of gzip inflating to 250 MiB of NDBC lines took 1.4 GB and 26 s before it
    was refused; the inflated record is capped (MAX_RECORD_BYTES), and so is the parse."""
    import subprocess
    import sys
    import time
    import zlib

    header, line = _ndbc_text().splitlines(keepends=True)[:2]
    packer = zlib.compressobj(9, zlib.DEFLATED, 31)
    block = (line * 10000).encode()
    parts = [packer.compress(header.encode())]
    parts += [packer.compress(block) for _ in range(250 * 2**20 // len(block))]
    bomb = tmp_path / "bomb.txt.gz"
    bomb.write_bytes(b"".join(parts) + packer.flush())
    assert bomb.stat().st_size < 2**20
    child = ("import sys\nfrom seacrane.campaign.weather import read_record\n"
             "from seacrane.errors import SeacraneInputError\ntry:\n"
             "    read_record(sys.argv[1])\nexcept SeacraneInputError as exc:\n"
             "    print(exc)\n")  # fmt: skip
    # the reader in a grandchild, measured by its own parent (a fresh RUSAGE_CHILDREN)
    parent = ("import resource, subprocess, sys\n"
              "subprocess.run([sys.executable, '-c', sys.argv[1], sys.argv[2]], check=True)\n"
              "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n")  # fmt: skip
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", parent, child, str(bomb)],
                          capture_output=True, text=True, timeout=60)  # fmt: skip
    seconds = time.perf_counter() - start
    assert done.returncode == 0 and "decompresses to more than" in done.stdout, done
    peak = int(done.stdout.split()[-1]) / 1024  # [MiB] (ru_maxrss in KiB on Linux)
    assert seconds <= 30.0 and peak <= 256.0, (seconds, peak)
