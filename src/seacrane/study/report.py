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
import io
import json
import math
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from seacrane import __version__
from seacrane.io import atomic_write_text
from seacrane.loop.result import SimulationResult
from seacrane.study.plots import criteria

__all__ = ["markdown_html", "page", "timeseries_section", "heatmap_section",
           "figures_section", "write_reproduce_report", "write_campaign_report", "SERIES",
           "html_text", "script_json", "fill_template", "Chart", "run_series"]

def _inline(text: str) -> str:
    """One line of Markdown as HTML: the text escaped, then `code`, **strong** and *em*
    (code spans are left as they are: an asterisk inside one is literal)."""
    parts = re.split(r"(`[^`]+`)", html.escape(text))
    out = []
    for i, part in enumerate(parts):
        if i % 2:  # a code span
            out.append(f"<code>{part[1:-1]}</code>")
            continue
        part = re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", part)
        out.append(re.sub(r"(?<![\w*])\*(?=\S)([^*]*?\S)\*(?![\w*])", r"<em>\1</em>", part))
    return "".join(out)


def markdown_html(md: str) -> str:
    """The Markdown seacrane writes (headings, paragraphs, pipe tables, inline code, bold,
    emphasis) as HTML."""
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


@dataclass(frozen=True)
class Chart:
    """One interactive chart of `timeseries_section`.

    Attributes
    ----------
    name, unit : str
        Title and SI unit of the values.
    lines : tuple of (label, signal)
        The curves: a label and a function of the result giving the series (NaN: a gap).
    band : callable or None
        (low, high) of the scenario's criterion band for these values, from the result
        (``[criteria]`` as the PNG figures draw it: `seacrane.study.plots.criteria`).
    shown : callable
        Whether the result has this chart (a landing's deck, a hoist's rope length).
    """

    name: str
    unit: str
    lines: tuple[tuple[str, Callable[[SimulationResult], np.ndarray]], ...]
    band: Callable[[SimulationResult], tuple[float, float]] | None = None
    shown: Callable[[SimulationResult], bool] = lambda r: True


def _payload_band(r: SimulationResult) -> tuple[float, float]:
    b = criteria(r)[0]
    return (-b, b)


def _sway_band(r: SimulationResult) -> tuple[float, float]:
    b = criteria(r)[1]
    return (-b, b)


def _has_deck(r: SimulationResult) -> bool:
    return "deck_z" in r.signals and bool(np.isfinite(np.asarray(r["deck_z"], float)).any())


def _deck(r: SimulationResult) -> np.ndarray:
    z = np.asarray(r["deck_z"], dtype=float)
    return np.where(np.isfinite(z), z, np.nan)


def _varies(name: str) -> Callable[[SimulationResult], bool]:
    def shown(r: SimulationResult) -> bool:
        v = np.asarray(r.signals.get(name, [0.0]), dtype=float)
        v = v[np.isfinite(v)]
        return v.size > 1 and float(np.ptp(v)) > 0.0

    return shown


SERIES = (
    Chart("payload error Y_p − Y_d", "m",
          (("Y_p − Y_d", lambda r: r["payload_y"] - r.target_payload_y),), _payload_band),
    Chart("payload error radius", "m", (("radius", lambda r: np.hypot(
        r["payload_x"] - float(r.meta.get("target_payload_x_m", 0.0)),
        r["payload_y"] - r.target_payload_y)),), lambda r: (0.0, criteria(r)[0])),
    Chart("sway θ", "rad", (("θ", lambda r: r["sway_theta"]),), _sway_band),
    Chart("sway δ", "rad", (("δ", lambda r: r["sway_delta"]),), _sway_band),
    Chart("trolley force", "N", (("f", lambda r: r["force"]),)),
    Chart("ship roll φ", "rad", (("φ", lambda r: r["ship_roll"]),)),
    Chart("payload and deck height", "m", (("payload Z_p", lambda r: r["payload_z"]),
                                           ("deck Z_deck", _deck)), shown=_has_deck),
    Chart("rope length l", "m", (("l", lambda r: r["rope_length"]),),
          shown=_varies("rope_length")),
)
"""The interactive charts of a run, in order (a chart whose values are all zero or
missing is left out: a still ship's roll, a planar run's δ)."""

MAX_POINTS = 1500
"""At most this many points per plotted series: a longer run keeps, per bucket of
consecutive samples, its minimum and its maximum (the envelope stays, a spike too)."""


def _b64(values: np.ndarray) -> str:
    """``values`` as base64 of little-endian float32 (NaN: a gap), 5⅓ characters each."""
    return base64.b64encode(np.asarray(values, dtype="<f4").tobytes()).decode("ascii")


def _buckets(n: int, points: int = MAX_POINTS) -> int:
    """Samples per bucket so that two points per bucket are at most ``points``."""
    return 1 if n <= points else math.ceil(n / (points // 2))


def _minmax(v: np.ndarray, k: int) -> np.ndarray:
    """Two values per bucket of ``k`` samples: its minimum and maximum (NaN ignored), the
    earlier first; the samples themselves when ``k`` is 1."""
    v = np.asarray(v, dtype=float)
    if k == 1:
        return v
    rows = math.ceil(v.size / k)
    grid = np.full(rows * k, np.nan)
    grid[:v.size] = v
    grid = grid.reshape(rows, k)
    empty = np.isnan(grid).all(axis=1)
    lo = np.where(np.isnan(grid), np.inf, grid).argmin(axis=1)
    hi = np.where(np.isnan(grid), -np.inf, grid).argmax(axis=1)
    first, second = np.minimum(lo, hi), np.maximum(lo, hi)
    rows_i = np.arange(rows)
    out = np.column_stack([grid[rows_i, first], grid[rows_i, second]])
    out[empty] = np.nan
    return out.ravel()


def _bucket_times(t: np.ndarray, k: int) -> np.ndarray:
    """The times of `_minmax`'s points: each bucket's first and last sample."""
    t = np.asarray(t, dtype=float)
    if k == 1:
        return t
    starts = np.arange(0, t.size, k)
    ends = np.minimum(starts + k, t.size) - 1
    return np.column_stack([t[starts], t[ends]]).ravel()


def run_series(res: SimulationResult, points: int = MAX_POINTS) -> dict[str, Any]:
    """The charts of one run as `timeseries_section` embeds them: the time of each point
    (``t``; ``k`` samples per bucket, 1 for every sample), ``band_start`` [s], and per
    chart its name, unit, criterion band and curves (values as `_b64`)."""
    t = np.asarray(res.time, dtype=float)
    k = _buckets(t.size, points)
    charts = []
    for chart in SERIES:
        if not chart.shown(res):
            continue
        lines = []
        for label, pick in chart.lines:
            v = np.asarray(pick(res), dtype=float)
            v = np.where(np.isfinite(v), v, np.nan)
            if v.size == t.size and np.isfinite(v).any():
                lines.append((label, v))
        if t.size < 2 or not lines or not any(np.nanmax(np.abs(v)) > 0.0 for _, v in lines):
            continue  # a still ship's roll, a planar run's δ: no empty chart
        band = chart.band(res) if chart.band is not None else None
        charts.append({"name": chart.name, "unit": chart.unit,
                       "band": [float(band[0]), float(band[1])] if band else None,
                       "lines": [{"label": label, "v": _b64(_minmax(v, k))}
                                 for label, v in lines]})  # fmt: skip
    start = float(res.meta.get("band_start_s", 5.0))
    return {"t": _b64(_bucket_times(t, k)), "k": k, "samples": int(t.size),
            "band_start": start if math.isfinite(start) else 0.0, "charts": charts,
            "status": str(res.status), "message": str(res.message)}


def timeseries_section(results: Mapping[str, SimulationResult]) -> str:
    """Interactive charts of `SERIES` for every run in ``results``: a run selector; the
    charts open zoomed to the window after ``band_start`` (where the claims are judged),
    with the scenario's criterion band, a grid and labelled axes; buttons switch to the
    whole run, a drag on a chart zooms all of them to its time span (double-click: back),
    hover shows t and each value. The address may name the run and the view:
    ``#run=<id>&view=whole``."""
    data = {sid: run_series(res) for sid, res in results.items()}
    options = "".join(f'<option value="{html_text(s)}">{html_text(s)}</option>'
                      for s in data)  # fmt: skip
    return (
        '<section id="timeseries"><h2>Time series</h2>'
        '<p>Pick a run. The charts open on the window after <code>band_start</code>, where '
        'the claims are judged, with the criterion band in grey; drag across a chart to '
        'zoom every chart to that span, double-click to go back; hover for the values. '
        f'Long runs are drawn as the minimum and maximum of each of at most {MAX_POINTS // 2}'
        ' spans.</p>'
        f'<div class="controls"><label>run <select id="run-select">{options}</select></label>'
        '<button type="button" id="view-after">after band_start</button>'
        '<button type="button" id="view-whole">whole run</button>'
        '<span id="view-label"></span><span id="run-status"></span></div><div id="charts">'
        f'</div><script id="series-data" type="application/json">{script_json(data)}'
        '</script></section>'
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


FIGURE_WIDTH_PX = 1100
"""Figures are embedded at most this wide (the PNG beside the report keeps its full
resolution; the report links to it)."""

FIGURE_COLOURS = 32
"""Palette of an embedded figure: matplotlib's line colours, greys and their anti-aliased
blends fit; it makes the page about a quarter of the size of the PNGs themselves."""

COMPANIONS = {"compensation": "fig5-nocomp", "oblique": "sea-oblique-planar",
              "roll_record": "exp3"}
"""Figures that compare runs, placed after the last run they draw (as in
`seacrane.study.reproduce`'s plan)."""


def figure_order(paths: Iterable[Path], order: Sequence[str]) -> list[Path]:
    """``paths`` in the order of the claims: each figure after the scenario it belongs to
    (``order``: the scenario ids, in the paper's order), that scenario's own figure first,
    then its companions (``<id>-planar-vs-3d``, `COMPANIONS`); the rest by name."""
    rank = {sid: i for i, sid in enumerate(order)}

    def key(p: Path) -> tuple:
        stem = Path(p).stem
        owner = COMPANIONS.get(stem)
        if owner is None:
            owner = max((s for s in rank if stem == s or stem.startswith(s + "-")),
                        key=len, default=None)
        if owner is None or owner not in rank:
            return (len(rank), 1, stem)
        return (rank[owner], 0 if stem == owner else 1, stem)

    return sorted(paths, key=key)


def _embedded_png(path: Path) -> tuple[bytes, tuple[int, int]]:
    """The PNG at ``path`` as the page embeds it (at most `FIGURE_WIDTH_PX` wide, a
    `FIGURE_COLOURS`-colour palette) and its original size [px]."""
    from PIL import Image

    with Image.open(path) as im:
        size = im.size
        rgb = im.convert("RGB")
    if rgb.width > FIGURE_WIDTH_PX:
        rgb = rgb.resize((FIGURE_WIDTH_PX, round(rgb.height * FIGURE_WIDTH_PX / rgb.width)),
                         Image.Resampling.BOX)
    buf = io.BytesIO()
    rgb.quantize(colors=FIGURE_COLOURS, method=Image.Quantize.FASTOCTREE).save(
        buf, format="PNG", compress_level=9)  # fmt: skip
    return buf.getvalue(), size


def figures_section(paths: Iterable[Path], title: str = "Figures") -> str:
    """The PNG files ``paths`` embedded once each (base64, `_embedded_png`), in the order
    given, as a gap-free responsive grid; each captioned with its file name and a link to
    the full-resolution file beside the report. A click enlarges a figure (a lightbox:
    Escape, a click or the close button ends it; ``#figure=<name>`` opens one)."""
    items = []
    for p in paths:
        data, (w, h) = _embedded_png(Path(p))
        name = html_text(Path(p).name)
        items.append(
            f'<figure><button type="button" class="enlarge" data-name="{name}" title="enlarge">'
            f'<img src="data:image/png;base64,{base64.b64encode(data).decode()}" alt="{name}" '
            f'loading="lazy"></button><figcaption>{name} <a href="{name}">full resolution '
            f'({w}×{h} px)</a></figcaption></figure>')
    return (f'<section id="figures"><h2>{html_text(title)}</h2><p>Click a figure to '
            f'enlarge it.</p><div class="grid">{"".join(items)}</div>'
            '<div id="lightbox" hidden role="dialog" aria-label="enlarged figure">'
            '<button type="button" id="lightbox-close" aria-label="close">×</button>'
            '<img id="lightbox-img" alt=""><p id="lightbox-caption"></p></div></section>')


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
    every figure the folder holds, in the order of the runs (`figure_order`)."""
    figures = figure_order(Path(folder).glob("*.png"), list(results))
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
.meta{margin:.2em 0 0;opacity:.8;font-size:.9em}main{padding:0 1.5em 2em;max-width:1600px}
table{border-collapse:collapse;margin:.6em 0;font-size:.85em}
th,td{border:1px solid #ccc;padding:.25em .5em;vertical-align:top}th{background:#eef3f7}
tbody tr:nth-child(even){background:#fafafa}code{background:#f2f2f2;padding:0 .2em}
#figures .grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(min(100%,460px),1fr));
gap:1em;align-items:start}
figure{margin:0;min-width:0}figure button.enlarge{display:block;width:100%;padding:0;border:0;
background:none;cursor:zoom-in}figure img{display:block;width:100%;height:auto;
border:1px solid #ddd}
figcaption{font-size:.8em;color:#555;margin-top:.2em}figcaption a{color:#0b3954}
#lightbox{position:fixed;inset:0;background:rgba(0,0,0,.85);z-index:10;display:flex;
flex-direction:column;align-items:center;justify-content:center;cursor:zoom-out}
#lightbox[hidden]{display:none}#lightbox img{max-width:96vw;max-height:90vh;background:#fff}
#lightbox p{color:#fff;margin:.4em}#lightbox-close{position:absolute;top:.3em;right:.6em;
font-size:2em;color:#fff;background:none;border:0;cursor:pointer}
.controls{display:flex;flex-wrap:wrap;gap:.6em;align-items:center;margin:.4em 0}
.controls button[aria-pressed="true"]{background:#0b3954;color:#fff}
canvas.chart{display:block;border:1px solid #ddd;width:100%;height:210px;margin:.4em 0;
cursor:crosshair}#run-status{color:#a33}#view-label{color:#555;font-size:.9em}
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
  const L = 70, R = 14, T = 22, B = 30;  // plot margins [CSS px]
  function fmt(x) { return !Number.isFinite(x) ? "—" : Math.abs(x) >= 1e4
    || (x !== 0 && Math.abs(x) < 1e-3) ? x.toExponential(3) : x.toPrecision(4); }
  function lineColour(chart, j) {  // one curve: the chart's colour; several: 0, 1, ...
    return COLOURS[(chart.values.length > 1 ? j : chart.colour) % COLOURS.length]; }
  function floats(b64) {  // base64 of little-endian float32 -> Float32Array
    const s = atob(b64), n = s.length / 4, view = new DataView(new ArrayBuffer(s.length));
    for (let i = 0; i < s.length; i++) { view.setUint8(i, s.charCodeAt(i)); }
    const out = new Float32Array(n);
    for (let i = 0; i < n; i++) { out[i] = view.getFloat32(4 * i, true); }
    return out;
  }
  function ticks(lo, hi, count) {  // round steps of 1, 2 or 5 x 10^k
    const raw = (hi - lo) / count, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
      out.push(Math.abs(v) < step * 1e-9 ? 0 : v); }
    return { values: out, step: step };
  }
  function tickText(v, step) { const d = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return Math.abs(v) >= 1e5 || (step < 1e-4 && v !== 0) ? v.toExponential(1)
      : v.toFixed(Math.min(d, 10)); }
  function lowerBound(a, x) { let lo = 0, hi = a.length;
    while (lo < hi) { const m = (lo + hi) >> 1; if (a[m] < x) { lo = m + 1; } else { hi = m; } }
    return lo; }
  function range(chart, t, x0, x1) {  // y-limits: the values in the window and the band
    let lo = Infinity, hi = -Infinity;
    const a = lowerBound(t, x0), b = lowerBound(t, x1 + 1e-9);
    for (const line of chart.values) { for (let i = a; i < b; i++) { const y = line[i];
      if (Number.isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); } } }
    if (chart.band) {
      const [blo, bhi] = chart.band;
      if (blo < 0 && bhi > 0) { const peak = Math.max(Math.abs(lo), Math.abs(hi), bhi, -blo);
        return [-1.15 * peak, 1.15 * peak]; }
      lo = Math.min(lo, blo); hi = Math.max(hi, bhi);
      if (blo === 0 && lo >= 0) { return [0, 1.15 * hi]; }
    }
    if (!Number.isFinite(lo)) { return [-1, 1]; }
    if (!(hi > lo)) { const d = Math.abs(lo) * 0.05 || 1; return [lo - d, hi + d]; }
    const pad = 0.06 * (hi - lo);
    return [lo - pad, hi + pad];
  }
  function drawChart(canvas, chart, t, view, cursor, run, select) {
    const dpr = window.devicePixelRatio || 1, w = canvas.clientWidth, h = canvas.clientHeight;
    canvas.width = w * dpr; canvas.height = h * dpr;
    const g = canvas.getContext("2d"); g.scale(dpr, dpr); g.clearRect(0, 0, w, h);
    const x0 = view.x0, x1 = view.x1 > view.x0 ? view.x1 : view.x0 + 1;
    const [lo, hi] = range(chart, t, x0, x1), pw = w - L - R, ph = h - T - B;
    const X = (s) => L + (s - x0) / (x1 - x0) * pw, Y = (y) => T + (hi - y) / (hi - lo) * ph;
    g.font = "11px sans-serif";
    if (chart.band) {  // the criterion band, as the PNG figures draw it
      const top = Y(Math.min(chart.band[1], hi)), bottom = Y(Math.max(chart.band[0], lo));
      g.fillStyle = "rgba(136,136,136,0.18)"; g.fillRect(L, top, pw, bottom - top); }
    const ty = ticks(lo, hi, Math.max(2, Math.floor(ph / 32))), tx = ticks(x0, x1,
      Math.max(2, Math.floor(pw / 90)));
    g.strokeStyle = "#e3e3e3"; g.lineWidth = 1; g.fillStyle = "#444"; g.beginPath();
    g.textAlign = "right";
    for (const v of ty.values) { const y = Math.round(Y(v)) + 0.5; g.moveTo(L, y);
      g.lineTo(w - R, y); g.fillText(tickText(v, ty.step), L - 5, y + 4); }
    g.textAlign = "center";
    for (const v of tx.values) { const x = Math.round(X(v)) + 0.5; g.moveTo(x, T);
      g.lineTo(x, h - B); g.fillText(tickText(v, tx.step), x, h - B + 13); }
    g.stroke(); g.textAlign = "left";
    g.fillText("time [s]", w - R - 48, h - 3);
    g.strokeStyle = "#999"; g.strokeRect(L + 0.5, T + 0.5, pw, ph);
    if (lo < 0 && hi > 0) { g.strokeStyle = "#888"; g.beginPath(); g.moveTo(L, Y(0));
      g.lineTo(w - R, Y(0)); g.stroke(); }
    const start = run.band_start;
    if (start > x0 && start < x1) { g.strokeStyle = "#555"; g.setLineDash([3, 3]);
      g.beginPath(); g.moveTo(X(start), T); g.lineTo(X(start), h - B); g.stroke();
      g.setLineDash([]); }
    g.save(); g.beginPath(); g.rect(L, T, pw, ph); g.clip();
    const a = Math.max(0, lowerBound(t, x0) - 1), b = Math.min(t.length,
      lowerBound(t, x1 + 1e-9) + 1);
    let drawn = 0;
    chart.values.forEach((v, j) => {
      g.strokeStyle = lineColour(chart, j); g.lineWidth = 1.4;
      g.beginPath(); let pen = false;
      for (let i = a; i < b; i++) {
        if (!Number.isFinite(v[i])) { pen = false; continue; }
        if (pen) { g.lineTo(X(t[i]), Y(v[i])); } else { g.moveTo(X(t[i]), Y(v[i])); pen = true; }
        drawn++;
      }
      g.stroke(); });
    if (select) { g.fillStyle = "rgba(11,57,84,0.15)";
      g.fillRect(Math.min(select[0], select[1]), T, Math.abs(select[1] - select[0]), ph); }
    g.restore();
    g.fillStyle = "#222"; g.font = "bold 11px sans-serif";
    let title = chart.name + " [" + chart.unit + "]";
    if (chart.band) { const b = String(Number(chart.band[1].toPrecision(4)));
      title += (chart.band[0] < 0 ? "   criterion ±" : "   criterion ≤ ") + b + " "
        + chart.unit; }
    g.fillText(title, L, 14); g.font = "11px sans-serif";
    if (chart.values.length > 1) { let x = L + g.measureText(title).width + 60;
      chart.labels.forEach((label, j) => { g.fillStyle = lineColour(chart, j);
        g.fillRect(x, 7, 14, 3); g.fillStyle = "#222";
        g.fillText(label, x + 18, 14); x += g.measureText(label).width + 40; }); }
    canvas.dataset.points = String(drawn);
    canvas.dataset.x0 = String(x0); canvas.dataset.x1 = String(x1);
    canvas.dataset.y0 = String(lo); canvas.dataset.y1 = String(hi);
    canvas.dataset.band = chart.band ? chart.band.join(",") : "";
    if (cursor !== null && cursor >= x0 && cursor <= x1) {
      let k = Math.min(t.length - 1, lowerBound(t, cursor));
      if (k > 0 && cursor - t[k - 1] < t[k] - cursor) { k--; }
      const x = X(t[k]); g.strokeStyle = "#000"; g.lineWidth = 1; g.beginPath();
      g.moveTo(x, T); g.lineTo(x, h - B); g.stroke();
      let when = "t = " + t[k].toFixed(2) + " s";
      const values = chart.values.map((v) => v[k]);
      if (run.k > 1) { const p = k - (k % 2);  // a span: its minimum and maximum
        when = "t " + t[p].toFixed(2) + "–" + t[p + 1].toFixed(2) + " s";
        values.forEach((_, j) => { const v = chart.values[j];
          values[j] = fmt(Math.min(v[p], v[p + 1])) + " … " + fmt(Math.max(v[p], v[p + 1])); });
      } else { values.forEach((v, j) => { values[j] = fmt(v); }); }
      const text = when + ": " + values.map((v, j) => (chart.values.length > 1
        ? chart.labels[j] + " " : "") + v).join(", ") + " " + chart.unit;
      g.fillStyle = "#000"; g.fillText(text, Math.min(x + 6, w - R - g.measureText(text).width
        - 4), T + 14);
    }
  }
  const dataNode = document.getElementById("series-data");
  if (dataNode) {
    const data = JSON.parse(dataNode.textContent), select = document.getElementById("run-select");
    const box = document.getElementById("charts"), status = document.getElementById("run-status");
    const after = document.getElementById("view-after");
    const whole = document.getElementById("view-whole");
    const label = document.getElementById("view-label");
    let canvases = [], run = null, t = null, cursor = null, view = null, mode = "after";
    let drag = null;
    const hash = /(?:^#|&)view=(whole|after)/.exec(location.hash);
    if (hash) { mode = hash[1]; }
    function setView(m, x0, x1) {
      mode = m; const end = t[t.length - 1], start = run.band_start;
      if (m === "after") { view = start > t[0] && start < end ? { x0: start, x1: end }
        : { x0: t[0], x1: end }; }
      else if (m === "whole") { view = { x0: t[0], x1: end }; }
      else { view = { x0: x0, x1: x1 }; }
      after.setAttribute("aria-pressed", String(m === "after"));
      whole.setAttribute("aria-pressed", String(m === "whole"));
      label.textContent = "showing t = " + view.x0.toFixed(2) + "–" + view.x1.toFixed(2) + " s"
        + (m === "after" ? " (after band_start)" : m === "whole" ? " (whole run)" : " (zoomed)");
      box.dataset.view = m; redraw(); }
    function redraw() { canvases.forEach((c, i) => drawChart(c, run.charts[i], t, view,
      cursor, run, drag && drag.canvas === c ? [drag.a, drag.b] : null)); }
    function timeAt(c, e) { const r = c.getBoundingClientRect();
      const frac = (e.clientX - r.left - L) / (r.width - L - R);
      return view.x0 + Math.max(0, Math.min(1, frac)) * (view.x1 - view.x0); }
    function show(id) {
      run = data[id]; box.textContent = ""; canvases = [];
      t = floats(run.t);
      status.textContent = run.status === "ok" ? "" : run.status + ": " + run.message;
      run.charts.forEach((chart, i) => {
        chart.values = chart.lines.map((line) => floats(line.v));
        chart.labels = chart.lines.map((line) => line.label); chart.colour = i;
        const c = document.createElement("canvas"); c.className = "chart";
        c.setAttribute("aria-label", chart.name); c.dataset.name = chart.name;
        box.appendChild(c); canvases.push(c);
        c.addEventListener("mousedown", (e) => { const r = c.getBoundingClientRect();
          drag = { canvas: c, a: e.clientX - r.left, b: e.clientX - r.left, t0: timeAt(c, e) }; });
        c.addEventListener("mousemove", (e) => { cursor = timeAt(c, e);
          if (drag && drag.canvas === c) { drag.b = e.clientX - c.getBoundingClientRect().left; }
          redraw(); });
        c.addEventListener("mouseup", (e) => { if (!drag) { return; }
          const t1 = timeAt(c, e), a = Math.min(drag.t0, t1), b = Math.max(drag.t0, t1);
          const wide = Math.abs(drag.b - drag.a) > 4; drag = null;
          if (wide && b > a) { setView("zoom", a, b); } else { redraw(); } });
        c.addEventListener("mouseleave", () => { cursor = null; drag = null; redraw(); });
        c.addEventListener("dblclick", () => setView("after"));
      });
      setView(mode === "zoom" ? "after" : mode);
    }
    select.addEventListener("change", () => show(select.value));
    after.addEventListener("click", () => setView("after"));
    whole.addEventListener("click", () => setView("whole"));
    window.addEventListener("resize", redraw);
    const wantRun = /(?:^#|&)run=([^&]+)/.exec(location.hash);
    if (wantRun && decodeURIComponent(wantRun[1]) in data) {
      select.value = decodeURIComponent(wantRun[1]); }
    if (select.options.length) { show(select.value); }
  }
  const tip = document.getElementById("tip");
  document.querySelectorAll("rect.cell").forEach((cell) => {
    cell.addEventListener("mousemove", (e) => { tip.style.display = "block";
      tip.textContent = cell.dataset.tip; tip.style.left = (e.clientX + 12) + "px";
      tip.style.top = (e.clientY + 12) + "px"; });
    cell.addEventListener("mouseleave", () => { tip.style.display = "none"; });
  });
  const lightbox = document.getElementById("lightbox");
  if (lightbox) {
    const big = document.getElementById("lightbox-img");
    const caption = document.getElementById("lightbox-caption");
    const open = (button) => { const img = button.querySelector("img");
      big.src = img.src; big.alt = img.alt; caption.textContent = button.dataset.name;
      lightbox.hidden = false; lightbox.dataset.open = button.dataset.name; };
    const close = () => { lightbox.hidden = true; big.removeAttribute("src");
      delete lightbox.dataset.open; };
    const buttons = document.querySelectorAll("button.enlarge");
    buttons.forEach((b) => b.addEventListener("click", () => open(b)));
    lightbox.addEventListener("click", close);
    document.addEventListener("keydown", (e) => { if (e.key === "Escape") { close(); } });
    const want = /(?:^#|&)figure=([^&]+)/.exec(location.hash);
    if (want) { const name = decodeURIComponent(want[1]);
      buttons.forEach((b) => { if (b.dataset.name === name) { open(b); } }); }
  }
  document.body.dataset.ready = "1";
})();
"""
