"""One HTML page of sections, Plotly figures and sortable tables, written atomically.

The page needs no network when it is opened: Plotly's JavaScript is either inlined in the page
(``plotly_js="inline"``, one self-contained file) or written once beside it as
``plotly-VERSION.min.js`` (``"beside"``, for the many ride pages of a sweep, which would
otherwise repeat the same 4.8 MB each). A small script of our own sorts a table when its header is
clicked and dims the route map outside the time window the panels are zoomed to.
"""

from __future__ import annotations

import html
import json
import math
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

#: Plotly's own options for every figure: no logo, no link to its cloud service.
FIGURE_CONFIG = {"displaylogo": False, "responsive": True,
                 "modeBarButtonsToRemove": ["sendDataToCloud"]}

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1200px;
       color: #222; padding: 0 1em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
p.note { color: #555; font-size: 0.9em; }
table.data { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
table.data th, table.data td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
table.data th { background: #f2f2f2; cursor: pointer; user-select: none; }
table.data th[aria-sort="ascending"]::after { content: " \\25B2"; }
table.data th[aria-sort="descending"]::after { content: " \\25BC"; }
table.data td.text { text-align: left; }
table.data td { white-space: nowrap; max-width: 28em; overflow: hidden;
                text-overflow: ellipsis; }
div.scroll { max-height: 30em; overflow: auto; }
"""

# Sorting a table by a clicked header: numbers as numbers, blanks last, toggling direction.
# Dimming the map: the panels' x range (a time window) sets each map point's opacity.
_SCRIPT = r"""
function mscosimSort(th) {
  const table = th.closest('table'), body = table.tBodies[0];
  const col = Array.from(th.parentNode.children).indexOf(th);
  const dir = th.getAttribute('aria-sort') === 'ascending' ? 'descending' : 'ascending';
  table.querySelectorAll('th').forEach(h => h.removeAttribute('aria-sort'));
  th.setAttribute('aria-sort', dir);
  const key = r => { const c = r.children[col]; return c.dataset.v ?? c.textContent; };
  const rows = Array.from(body.rows), sign = dir === 'ascending' ? 1 : -1;
  rows.sort((a, b) => {
    const x = key(a), y = key(b), nx = parseFloat(x), ny = parseFloat(y);
    if (x === '' || y === '') return (x === '') - (y === '');
    if (!isNaN(nx) && !isNaN(ny)) return sign * (nx - ny);
    return sign * x.localeCompare(y);
  });
  rows.forEach(r => body.appendChild(r));
}
function mscosimLinkMap(panelsId, mapId, scale) {
  const panels = document.getElementById(panelsId), map = document.getElementById(mapId);
  const times = Array.from(map._fullData[0].customdata, c => c[0]);
  const window_of = ev => {  // a drag gives range[0] and range[1], Plotly.relayout a range
    for (const k in ev) {
      if (/^xaxis\d*\.range$/.test(k)) return ev[k];
      const m = k.match(/^(xaxis\d*)\.range\[0\]$/);
      if (m) return [ev[k], ev[m[1] + '.range[1]']];
    }
    return null;
  };
  panels.on('plotly_relayout', ev => {
    const range = window_of(ev);
    let opacity = 1.0;
    if (range) {
      opacity = times.map(t => (t / scale >= range[0] && t / scale <= range[1]) ? 1.0 : 0.08);
    } else if (!Object.keys(ev).some(k => /^xaxis\d*\.autorange$/.test(k))) { return; }
    Plotly.restyle(map, {'marker.opacity': [opacity]}, [0]);
  });
}
"""


def _cell(value: Any) -> tuple[str, str, bool]:
    """(shown text, sort key, is text) of one table cell."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "", "", False
    if isinstance(value, bool):
        return str(value), str(value), True
    if isinstance(value, (int, float)):
        return f"{value:.4g}", repr(float(value)), False
    return str(value), str(value), True


def table_html(df: pd.DataFrame, table_id: str, links: Mapping[int, str] | None = None,
               link_column: str | None = None) -> str:
    """A sortable HTML table of ``df`` (click a header); ``links[row position]`` makes the cell
    of ``link_column`` in that row a link (relative to the page)."""
    links = links or {}
    head = "".join(f'<th onclick="mscosimSort(this)">{html.escape(str(c))}</th>'
                   for c in df.columns)
    rows = []
    for pos, record in enumerate(df.itertuples(index=False)):
        cells = []
        for column, value in zip(df.columns, record):
            text, key, is_text = _cell(value)
            shown = html.escape(text)
            if column == link_column and pos in links:
                shown = f'<a href="{html.escape(links[pos])}">{shown}</a>'
            cls = ' class="text"' if is_text else ""
            tip = f' title="{html.escape(text)}"' if len(text) > 40 else ""
            cells.append(f'<td{cls}{tip} data-v="{html.escape(key)}">{shown}</td>')
        rows.append("<tr>" + "".join(cells) + "</tr>")
    return (f'<div class="scroll"><table class="data" id="{table_id}"><thead><tr>{head}'
            f'</tr></thead><tbody>{"".join(rows)}</tbody></table></div>')


def figure_html(fig: Any, div_id: str) -> str:
    """A Plotly figure as a div and its drawing script (Plotly itself loaded by the page)."""
    return fig.to_html(full_html=False, include_plotlyjs=False, div_id=div_id,
                       config=FIGURE_CONFIG)


@dataclass
class Page:
    """A report page: a title, its sections in order, and facts for programs reading it."""

    title: str
    kind: str
    sections: list[str] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)
    scripts: list[str] = field(default_factory=list)

    def add(self, heading: str, body: str, note: str = "") -> None:
        note_html = f'<p class="note">{html.escape(note)}</p>' if note else ""
        self.sections.append(f"<h2>{html.escape(heading)}</h2>{note_html}{body}")

    def render(self, plotly_js: str) -> str:
        # "</" would end the script element early; JSON allows it escaped.
        meta = json.dumps({"kind": self.kind, **self.meta}, default=float).replace("</", "<\\/")
        scripts = "".join(f"<script>{s}</script>" for s in self.scripts)
        return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
                f'<title>{html.escape(self.title)}</title><style>{_STYLE}</style>'
                f"{plotly_js}<script>{_SCRIPT}</script>"
                f'<script type="application/json" id="mscosim-report">{meta}</script>'
                f'</head><body><h1>{html.escape(self.title)}</h1>{"".join(self.sections)}'
                f"{scripts}</body></html>\n")

    def write(self, path: Path, plotly_js: str = "inline") -> Path:
        """Write the page to ``path``: the whole file appears at once (a reader never sees
        half a page) and an existing report is replaced only when the new one is complete."""
        import plotly
        from plotly.offline import get_plotlyjs

        path = Path(path)
        if plotly_js == "inline":
            tag = f"<script>{get_plotlyjs()}</script>"
        else:  # versioned: a page never loads another Plotly than the one that wrote it
            beside = path.parent / f"plotly-{plotly.__version__}.min.js"
            if not beside.is_file():
                _atomic_write(beside, get_plotlyjs())
            tag = f'<script src="{beside.name}"></script>'
        _atomic_write(path, self.render(tag))
        return path


def _atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would hide a shared report from its readers
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def link_map(panels_id: str, map_id: str, time_scale: float) -> str:
    """The script that dims the map outside the panels' zoomed time window."""
    return f"mscosimLinkMap({json.dumps(panels_id)}, {json.dumps(map_id)}, {time_scale!r});"
