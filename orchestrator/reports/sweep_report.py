"""The report of a sweep: axes against the metric in parallel coordinates, the sensitivity
indices with their intervals, and the rides' table linking each kept ride to its own page."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from orchestrator.errors import UserError
from orchestrator.reports import ride_figures as rf
from orchestrator.reports.html_page import Page, figure_html, table_html
from orchestrator.reports.ride_report import add_ride


def _coordinate(values: pd.Series, label: str) -> dict[str, Any]:
    """One axis of the parallel-coordinates view (categories as evenly spaced ticks)."""
    if pd.api.types.is_numeric_dtype(values):
        return {"label": label, "values": values.astype(float).to_numpy()}
    cats = list(dict.fromkeys(values.astype(str)))
    code = {c: i for i, c in enumerate(cats)}
    return {"label": label, "values": values.astype(str).map(code).to_numpy(float),
            "tickvals": list(range(len(cats))), "ticktext": cats}


def parallel_figure(table: pd.DataFrame, axes: Sequence[str], metric: str) -> object:
    """Axes against the metric: drag along an axis to keep only the rides in that range."""
    import plotly.graph_objects as go

    dims = [_coordinate(table[a], a.split(".")[-1]) for a in axes]
    dims.append(_coordinate(table[metric], metric))
    fig = go.Figure(go.Parcoords(
        line={"color": table[metric].astype(float).to_numpy(), "colorscale": "Viridis",
              "showscale": True, "colorbar": {"title": {"text": metric}}},
        dimensions=dims))
    fig.update_layout(height=450, margin={"l": 80, "r": 80, "t": 60, "b": 30})
    return fig


def sensitivity_figure(indices: pd.DataFrame, metric: str) -> object:
    import plotly.graph_objects as go

    if "S1" in indices:
        bars = (("S1", "S1_conf", "first order S1"), ("ST", "ST_conf", "total order ST"))
        ytitle = "Sobol' index"
    else:
        bars = (("mu_star", "mu_star_conf", "μ*"), ("sigma", None, "σ"))
        ytitle = f"{metric} per unit normalised input"
    fig = go.Figure([go.Bar(x=indices["axis"], y=indices[col], name=label,
                            error_y={"type": "data", "array": indices[conf]} if conf else None)
                     for col, conf, label in bars])
    fig.update_layout(barmode="group", height=380, template="plotly_white",
                      yaxis_title=ytitle, margin={"l": 60, "r": 20, "t": 30, "b": 40})
    return fig


def sweep_report(folder: Path, plotly_js: str = "inline") -> Path:
    from orchestrator.studies.sweep_results import SERIES, read_design

    folder = Path(folder)
    design = read_design(folder)
    if not (folder / "sweep.csv").is_file():
        raise UserError(f"{folder} has no sweep.csv yet; run `mscosim sweep-report {folder}`")
    table = pd.read_csv(folder / "sweep.csv")
    axes, metric = list(design["axes"]), design["metric"]
    page = Page(f"Sweep: {Path(design['sweep']).name} ({len(table)} rides, {design['kind']})",
                "sweep")
    ok = table[(table["status"] == "ok") & pd.to_numeric(table.get(metric), errors="coerce")
               .notna()] if metric in table else table.iloc[0:0]
    if len(ok):
        page.add("Axes against the metric", figure_html(parallel_figure(ok, axes, metric),
                                                        "parallel"),
                 f"One line per finished ride, coloured by {metric}. Drag along an axis to "
                 "keep the rides in a range; drag the range to move it, click the axis to "
                 "clear it.")
        page.meta["parallel"] = {"lines": len(ok), "dimensions": len(axes) + 1}
    indices_path = folder / "sensitivity.csv"
    if indices_path.is_file():
        indices = pd.read_csv(indices_path)
        page.add("Sensitivity indices", figure_html(sensitivity_figure(indices, metric),
                                                    "sensitivity")
                 + table_html(indices, "indices"),
                 "SALib; the error bars are the half-widths of the 95 % bootstrap intervals.")
    links = _ride_pages(folder, table, folder / SERIES)
    page.meta["ride_links"] = len(links)
    page.add("Rides", table_html(table, "rides", links, "ride"),
             "Click a header to sort. A ride's key links to its own report where its time "
             "series was kept (the sweep's `series` setting).")
    return page.write(folder / "report.html", plotly_js)


def _ride_pages(folder: Path, table: pd.DataFrame, series: Path) -> dict[int, str]:
    """A report for each ride whose series was kept, beside one shared plotly-VERSION.min.js."""
    links = {}
    out = folder / "rides"
    for pos, (key, status) in enumerate(zip(table["ride"], table["status"])):
        path = series / f"{key}.parquet"
        if status != "ok" or not path.is_file():
            continue
        df = pd.read_parquet(path)
        drawn = {line.column for p in rf.present_panels(df) for line in p.lines}
        others = rf.column_panels(df, [c for c in df.columns if c != "time" and c not in drawn
                                       and pd.api.types.is_numeric_dtype(df[c])])
        if "time" not in df or len(df) < 2 or not (drawn or others):
            continue
        out.mkdir(exist_ok=True)
        row = table.iloc[pos]
        summary = {k: v for k, v in row.items() if isinstance(v, (int, float, np.number))}
        page = Page(f"Sweep ride {key}", "ride")
        add_ride(page, df, summary, others)
        page.write(out / f"{key}.html", "beside")
        links[pos] = f"rides/{key}.html"
    return links
