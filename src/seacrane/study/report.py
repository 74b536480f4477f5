"""Self-contained HTML reports: ``report.html`` of ``seacrane reproduce`` and of a campaign.

One file that works offline (no CDN, nothing fetched): the figures embedded as PNG, the
tables of the Markdown reports, interactive time series (a small canvas plotter: pick a
run, hover for the values, every chart's cursor in step) and, for an operability campaign,
the heat map of the success probability per sea state with the cell's numbers on hover.
The page's script marks ``<body data-ready="1">`` once everything is drawn, and collects
any script error in ``#errors`` (tests open the page in headless Chromium and read both).

Nothing here computes a reported number: the report shows what the runs and the campaign
summary already hold.
"""

from __future__ import annotations

import base64
import html
import json
import math
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from seacrane import __version__
from seacrane.io import atomic_write_text
from seacrane.loop.result import SimulationResult

__all__ = ["markdown_html", "page", "timeseries_section", "heatmap_section",
           "figures_section", "write_reproduce_report", "write_campaign_report", "SERIES",
           "html_text", "script_json", "fill_template"]

SERIES = (
    ("payload error Y_p − Y_d", "m", lambda r: r["payload_y"] - r.target_payload_y),
    ("payload error radius", "m", lambda r: np.hypot(
        r["payload_x"] - float(r.meta.get("target_payload_x_m", 0.0)),
        r["payload_y"] - r.target_payload_y)),
    ("sway θ", "rad", lambda r: r["sway_theta"]),
    ("sway δ", "rad", lambda r: r["sway_delta"]),
    ("trolley force", "N", lambda r: r["force"]),
    ("ship roll φ", "rad", lambda r: r["ship_roll"]),
)
"""The interactive charts: (name, unit, signal of a result)."""

MAX_POINTS = 800
"""Points per plotted series: longer runs keep, per bucket, the sample farthest from zero
(the envelope stays visible)."""


def _inline(text: str) -> str:
    out = html.escape(text)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)


def markdown_html(md: str) -> str:
    """The Markdown seacrane writes (headings, paragraphs, pipe tables, inline code, bold)
    as HTML."""
    out: list[str] = []
    para: list[str] = []
    lines = md.splitlines()

    def flush() -> None:
        if para:
            out.append("<p>" + _inline(" ".join(para)) + "</p>")
            para.clear()

    i = 0
    while i < len(lines):
        line = lines[i].rstrip()
        if line.startswith("#"):
            flush()
            level = min(len(line) - len(line.lstrip("#")) + 1, 6)
            out.append(f"<h{level}>{_inline(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("|"):
            flush()
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                row = lines[i].strip()
                row = row[1:-1] if row.endswith("|") and not row.endswith("\\|") else row[1:]
                cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", row)]
                if not all(re.fullmatch(r":?-+:?", c) for c in cells):
                    rows.append(cells)
                i += 1
            head, *body = rows or [[]]
            out.append("<table><thead><tr>" + "".join(f"<th>{_inline(c)}</th>" for c in head)
                       + "</tr></thead><tbody>" + "".join(
                           "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>"
                           for row in body) + "</tbody></table>")  # fmt: skip
            continue
        elif not line.strip():
            flush()
        else:
            para.append(line.strip())
        i += 1
    flush()
    return "\n".join(out)


def _envelope(t: np.ndarray, v: np.ndarray, points: int = MAX_POINTS) -> tuple[list, list]:
    """At most ``points`` (t, v) pairs: per bucket, the sample of largest |v| (NaN → None)."""
    n = t.size
    if n <= points:
        idx = np.arange(n)
    else:
        edges = np.linspace(0, n, points + 1).astype(int)
        idx = np.array([a + int(np.nanargmax(np.abs(np.nan_to_num(v[a:b], nan=0.0))))
                        for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a])
    def num(x: float) -> float | None:
        return float(f"{x:.6g}") if math.isfinite(x) else None

    return [num(float(t[i])) for i in idx], [num(float(v[i])) for i in idx]


def timeseries_section(results: Mapping[str, SimulationResult]) -> str:
    """Interactive charts of `SERIES` for every run in ``results`` (a run selector; hover
    shows t and each value)."""
    data = {}
    for sid, res in results.items():
        t = np.asarray(res.time, dtype=float)
        charts = []
        for name, unit, pick in SERIES:
            v = np.asarray(pick(res), dtype=float)
            if v.size < 2 or not np.any(np.isfinite(v)) or not np.nanmax(np.abs(v)) > 0.0:
                continue  # a still ship's roll, a planar run's δ: no empty chart
            tt, vv = _envelope(t, v)
            charts.append({"name": name, "unit": unit, "t": tt, "v": vv})
        data[sid] = {"charts": charts, "status": res.status, "message": res.message}
    options = "".join(f'<option value="{html.escape(s)}">{html.escape(s)}</option>'
                      for s in data)  # fmt: skip
    return (
        '<section id="timeseries"><h2>Time series</h2>'
        '<p>Pick a run; hover a chart for the values (every chart follows the cursor).</p>'
        f'<label>run <select id="run-select">{options}</select></label>'
        '<span id="run-status"></span><div id="charts"></div>'
        f'<script id="series-data" type="application/json">{script_json(data)}</script></section>'
    )


def heatmap_section(operability: Mapping[str, Any]) -> str:
    """The success probability per (H_s, period) cell of each controller as an SVG heat map;
    hovering a cell shows its range, occurrence, p̂ with its interval and the runs."""
    hs = operability["hs_edges_m"]
    tp = operability["period_edges_s"]
    occ = operability["occurrence"]
    kind = operability.get("period_kind", "tz")
    parts = ['<section id="operability"><h2>Operability per sea state</h2>',
             f'<p>Success criterion: <code>{html.escape(operability["criterion"])}</code>; a '
             f'cell is workable when p̂ ≥ {operability["workable_probability"]:g}. Hover a '
             'cell for its numbers; grey cells were not simulated.</p>']
    cw, ch, left, top = 56, 30, 70, 20
    for name, c in operability["controllers"].items():
        n_hs, n_t = len(hs) - 1, len(tp) - 1
        width, height = left + cw * n_t + 20, top + ch * n_hs + 50
        label = html_text(name)  # a controller may be a user's path: text, never markup
        svg = [f'<svg class="heatmap" data-controller="{label}" width="{width}" '
               f'height="{height}" role="img" aria-label="success probability, {label}">']
        for i in range(n_hs):
            for j in range(n_t):
                p = c["success"][i][j]
                x, y = left + cw * j, top + ch * (n_hs - 1 - i)
                colour = "#dddddd" if p is None else _viridis(p)
                lo, hi = c["ci_low"][i][j], c["ci_high"][i][j]
                o = occ[i][j]
                tip = (f"H_s {hs[i]:g}–{hs[i + 1]:g} m, {kind.upper()} {tp[j]:g}–{tp[j + 1]:g} "
                       f"s; occurrence {1000 * (o or 0):.2f} ‰; " + (
                           "not simulated" if p is None else
                           f"p̂ = {p:.2f} [{lo:.2f}, {hi:.2f}] over {c['runs'][i][j]} runs"))
                svg.append(f'<rect class="cell" x="{x}" y="{y}" width="{cw - 1}" '
                           f'height="{ch - 1}" fill="{colour}" data-tip="{html.escape(tip)}">'
                           f'<title>{html.escape(tip)}</title></rect>')
                if p is not None:
                    svg.append(f'<text x="{x + cw / 2}" y="{y + ch / 2 + 4}" '
                               f'text-anchor="middle" font-size="11" fill='
                               f'"{"#000" if p > 0.55 else "#fff"}" pointer-events="none">'
                               f'{p:.2f}</text>')
        for i in range(n_hs + 1):
            y = top + ch * (n_hs - i)
            svg.append(f'<text x="{left - 6}" y="{y + 4}" text-anchor="end" '
                       f'font-size="11">{hs[i]:g}</text>')
        for j in range(n_t + 1):
            svg.append(f'<text x="{left + cw * j}" y="{top + ch * n_hs + 16}" '
                       f'text-anchor="middle" font-size="11">{tp[j]:g}</text>')
        svg.append(f'<text x="{left + cw * n_t / 2}" y="{top + ch * n_hs + 36}" '
                   f'text-anchor="middle" font-size="12">{html.escape(kind.upper())} [s]</text>')
        svg.append(f'<text x="14" y="{top + ch * n_hs / 2}" font-size="12" '
                   f'transform="rotate(-90 14 {top + ch * n_hs / 2})" text-anchor="middle">'
                   'H_s [m]</text></svg>')
        parts.append(f'<h3>{label}: operability {100 * c["operability"]:.1f} %, '
                     f'expected success {100 * c["expected_success"]:.1f} %</h3>'
                     + "".join(svg))
    parts.append('<div id="tip" role="tooltip"></div></section>')
    return "".join(parts)


def _viridis(p: float) -> str:
    """A colour-blind-safe sequential colour for p ∈ [0, 1] (matplotlib's viridis)."""
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    return str(to_hex(colormaps["viridis"](max(0.0, min(1.0, float(p))))))


def figures_section(paths: Iterable[Path], title: str = "Figures") -> str:
    """The PNG files ``paths`` embedded (base64), each with its file name as caption."""
    items = []
    for p in paths:
        data = base64.b64encode(Path(p).read_bytes()).decode()
        name = html.escape(Path(p).name)
        items.append(f'<figure><img src="data:image/png;base64,{data}" alt="{name}" '
                     f'loading="lazy"><figcaption>{name}</figcaption></figure>')
    return f'<section id="figures"><h2>{html.escape(title)}</h2>{"".join(items)}</section>'


def html_text(text: str) -> str:
    """``text`` escaped for HTML text and (quoted) attribute values: ``& < > " '``."""
    return html.escape(str(text), quote=True)


_SCRIPT_ESCAPES = (("<", "\\u003c"), (">", "\\u003e"), ("&", "\\u0026"),
                   ("\u2028", "\\u2028"), ("\u2029", "\\u2029"))


def script_json(obj: object) -> str:
    """JSON to place inside a ``<script>`` element: ``<``, ``>`` and ``&`` written as
    JSON escapes (``\\u003c`` …), so that no ``</script>`` or ``<!--`` can end or change
    the element, and the line separators U+2028/2029 too; non-finite numbers refused
    (ValueError: they are not JSON)."""
    text = json.dumps(obj, separators=(",", ":"), allow_nan=False, ensure_ascii=False)
    for ch, esc in _SCRIPT_ESCAPES:
        text = text.replace(ch, esc)
    return text


_PLACEHOLDER = re.compile(r"__([A-Z]+)__")


def fill_template(template: str, values: Mapping[str, str]) -> str:
    """``template`` with every ``__NAME__`` replaced by ``values[NAME]`` in one pass: what
    is inserted is never scanned again (a title holding ``__FRAMES__`` stays that text).
    A placeholder of the template with no value is a bug (KeyError)."""
    return _PLACEHOLDER.sub(lambda m: values[m.group(1)], template)


def page(title: str, sections: Sequence[str]) -> str:
    """A whole self-contained page around ``sections`` (HTML fragments)."""
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f'<meta name="generator" content="seacrane {html.escape(__version__)}">'
            f'<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>'
            f'<header><h1>{html.escape(title)}</h1><p class="meta">seacrane '
            f'{html.escape(__version__)}: a self-contained report (works offline).</p>'
            f'</header><main>{"".join(sections)}</main><pre id="errors" hidden></pre>'
            f'<script>{_SCRIPT}</script></body></html>\n')  # fmt: skip


def write_reproduce_report(folder: Path, claims_md: str,
                           results: Mapping[str, SimulationResult]) -> Path:  # fmt: skip
    """``report.html`` of a reproduce folder: the claims, the time series of every run and
    every figure the folder holds."""
    figures = sorted(Path(folder).glob("*.png"))
    sections = [f'<section id="claims">{markdown_html(claims_md)}</section>',
                timeseries_section(results), figures_section(figures)]
    return atomic_write_text(Path(folder) / "report.html",
                             page("seacrane reproduce: the paper's claims", sections))


def write_campaign_report(folder: Path, summary_md: str, operability: Mapping | None,
                          operability_md: str = "") -> Path:  # fmt: skip
    """``report.html`` of a campaign folder: the summary's tables, the operability heat map
    (when the campaign has one) and the figures."""
    folder = Path(folder)
    sections = [f'<section id="summary">{markdown_html(summary_md)}</section>']
    if operability is not None:
        sections.append(heatmap_section(operability))
        if operability_md:
            sections.append(f'<section id="operability-tables">{markdown_html(operability_md)}'
                            '</section>')
    sections.append(figures_section(sorted(folder.glob("*.png"))))
    first = summary_md.splitlines()[0].lstrip("# ").strip() if summary_md else "campaign"
    return atomic_write_text(folder / "report.html", page(first, sections))


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,sans-serif;margin:0;color:#222;background:#fff}
header{background:#0b3954;color:#fff;padding:.8em 1.5em}header h1{margin:0;font-size:1.4em}
.meta{margin:.2em 0 0;opacity:.8;font-size:.9em}main{padding:0 1.5em 2em;max-width:1400px}
table{border-collapse:collapse;margin:.6em 0;font-size:.85em}
th,td{border:1px solid #ccc;padding:.25em .5em;vertical-align:top}th{background:#eef3f7}
tbody tr:nth-child(even){background:#fafafa}code{background:#f2f2f2;padding:0 .2em}
figure{display:inline-block;margin:.5em;max-width:48%}
figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.8em;color:#555}.chart{margin:.3em 0}
canvas{border:1px solid #ddd;width:100%;height:170px}#run-status{margin-left:1em;color:#a33}
#tip{position:fixed;display:none;background:#111;color:#fff;padding:.3em .5em;font-size:.8em;
border-radius:3px;pointer-events:none;max-width:28em}
svg.heatmap rect.cell:hover{stroke:#000;stroke-width:2}
"""

_SCRIPT = r"""
"use strict";
(function () {
  const errors = document.getElementById("errors");
  window.addEventListener("error", (e) => { errors.hidden = false;
    errors.textContent += "error: " + e.message + "\n"; });
  const COLOURS = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9"];
  function fmt(x) { return x === null ? "—" : Math.abs(x) >= 1e4 || (x !== 0 && Math.abs(x) < 1e-3)
    ? x.toExponential(3) : x.toPrecision(4); }
  function drawChart(canvas, chart, colour, cursor) {
    const dpr = window.devicePixelRatio || 1, w = canvas.clientWidth, h = canvas.clientHeight;
    canvas.width = w * dpr; canvas.height = h * dpr;
    const g = canvas.getContext("2d"); g.scale(dpr, dpr); g.clearRect(0, 0, w, h);
    const t = chart.t, v = chart.v, L = 64, R = 12, T = 18, B = 22;
    let lo = Infinity, hi = -Infinity;
    for (const x of v) { if (x !== null) { lo = Math.min(lo, x); hi = Math.max(hi, x); } }
    if (!(hi > lo)) { hi = lo + 1; }
    const t0 = t[0], t1 = t[t.length - 1] > t0 ? t[t.length - 1] : t0 + 1;
    const X = (s) => L + (s - t0) / (t1 - t0) * (w - L - R);
    const Y = (y) => T + (hi - y) / (hi - lo) * (h - T - B);
    g.strokeStyle = "#ccc"; g.lineWidth = 1; g.strokeRect(L, T, w - L - R, h - T - B);
    g.fillStyle = "#444"; g.font = "11px sans-serif";
    g.fillText(chart.name + " [" + chart.unit + "]", L, 12);
    g.fillText(fmt(hi), 4, T + 8); g.fillText(fmt(lo), 4, h - B);
    g.fillText(t0.toFixed(1) + " s", L, h - 6); g.fillText(t1.toFixed(1) + " s", w - R - 40, h - 6);
    if (lo < 0 && hi > 0) { g.strokeStyle = "#999"; g.beginPath(); g.moveTo(L, Y(0));
      g.lineTo(w - R, Y(0)); g.stroke(); }
    g.strokeStyle = colour; g.lineWidth = 1.4; g.beginPath(); let pen = false, drawn = 0;
    for (let i = 0; i < t.length; i++) {
      if (v[i] === null) { pen = false; continue; }
      if (pen) { g.lineTo(X(t[i]), Y(v[i])); } else { g.moveTo(X(t[i]), Y(v[i])); pen = true; }
      drawn++;
    }
    g.stroke(); canvas.dataset.points = String(drawn);
    if (cursor !== null) {
      let k = 0; while (k < t.length - 1 && t[k + 1] <= cursor) { k++; }
      g.strokeStyle = "#000"; g.lineWidth = 1; g.beginPath(); g.moveTo(X(t[k]), T);
      g.lineTo(X(t[k]), h - B); g.stroke();
      g.fillStyle = "#000"; g.fillText("t = " + t[k].toFixed(2) + " s: " + fmt(v[k]) + " "
        + chart.unit, Math.min(X(t[k]) + 6, w - 190), T + 14);
    }
  }
  const dataNode = document.getElementById("series-data");
  if (dataNode) {
    const data = JSON.parse(dataNode.textContent), select = document.getElementById("run-select");
    const box = document.getElementById("charts"), status = document.getElementById("run-status");
    let canvases = [], run = null, cursor = null;
    function redraw() { canvases.forEach((c, i) => drawChart(c, run.charts[i],
      COLOURS[i % COLOURS.length], cursor)); }
    function show(id) {
      run = data[id]; box.textContent = ""; canvases = [];
      status.textContent = run.status === "ok" ? "" : run.status + ": " + run.message;
      for (const chart of run.charts) {
        const c = document.createElement("canvas"); c.className = "chart";
        c.setAttribute("aria-label", chart.name); box.appendChild(c); canvases.push(c);
        c.addEventListener("mousemove", (e) => { const r = c.getBoundingClientRect();
          const t = chart.t, frac = (e.clientX - r.left - 64) / (r.width - 76);
          cursor = t[0] + Math.max(0, Math.min(1, frac)) * (t[t.length - 1] - t[0]); redraw(); });
        c.addEventListener("mouseleave", () => { cursor = null; redraw(); });
      }
      redraw();
    }
    select.addEventListener("change", () => show(select.value));
    window.addEventListener("resize", redraw);
    if (select.options.length) { show(select.value); }
  }
  const tip = document.getElementById("tip");
  document.querySelectorAll("rect.cell").forEach((cell) => {
    cell.addEventListener("mousemove", (e) => { tip.style.display = "block";
      tip.textContent = cell.dataset.tip; tip.style.left = (e.clientX + 12) + "px";
      tip.style.top = (e.clientY + 12) + "px"; });
    cell.addEventListener("mouseleave", () => { tip.style.display = "none"; });
  });
  document.body.dataset.ready = "1";
})();
"""
