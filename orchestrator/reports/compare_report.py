"""The report of a comparison: the rides' signals overlaid on linked panels, and the summary
table, sortable."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import pandas as pd

from orchestrator.analysis.decimation import envelope
from orchestrator.reports import ride_figures as rf
from orchestrator.reports.html_page import Page, figure_html, table_html


def overlay_figure(rides: Mapping[str, pd.DataFrame], signals: Sequence[str]) -> object:
    """One panel per signal, one line per ride, sharing the time axis; a ride's lines share a
    legend entry, so clicking it hides that ride in every panel."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    longest = max(float(df["time"].iloc[-1]) for df in rides.values())
    minutes = longest > 600.0
    fig = make_subplots(rows=len(signals), cols=1, shared_xaxes=True, vertical_spacing=0.03,
                        subplot_titles=[rf.signal_panel(s)[0] for s in signals])
    colours = fig.layout.template.layout.colorway or None
    for i, (name, df) in enumerate(rides.items()):
        colour = colours[i % len(colours)] if colours else None
        t = df["time"].to_numpy() / (60.0 if minutes else 1.0)
        for row, signal in enumerate(signals, start=1):
            if signal not in df:
                continue
            x, y = envelope(t, df[signal].to_numpy() * rf.signal_panel(signal)[1])
            fig.add_trace(go.Scatter(x=rf.single(x), y=rf.single(y),
                                     name=name, legendgroup=name, showlegend=row == 1,
                                     mode="lines", line={"width": 1, "color": colour}),
                          row=row, col=1)
    fig.update_xaxes(title_text="time (min)" if minutes else "time (s)", row=len(signals))
    fig.update_layout(height=200 * len(signals) + 120, template="plotly_white",
                      hovermode="x unified", legend={"orientation": "h", "y": -0.08},
                      margin={"l": 60, "r": 20, "t": 40, "b": 40})
    return fig


def compare_report(folder: Path, plotly_js: str = "inline") -> Path:
    folder = Path(folder)
    table = pd.read_csv(folder / "compare.csv")
    rides = {}
    if "series" in table:
        names = table["ride"].astype(str)
        for i, (name, rel) in enumerate(zip(names, table["series"])):
            if isinstance(rel, str) and (folder / rel).is_file():
                key = name if (names == name).sum() == 1 else f"{name} [{i + 1}]"
                rides[key] = pd.read_parquet(folder / rel)
    page = Page(f"Comparison of {len(table)} rides", "compare")
    signals = [s for s in _signals(folder, rides) if any(s in df for df in rides.values())]
    if rides and signals:
        page.add("Rides overlaid", figure_html(overlay_figure(rides, signals), "overlay"),
                 "Drag across a panel to zoom, every panel follows; click a ride in the legend "
                 "to hide it everywhere. Long rides are drawn as their min-max envelope.")
        page.meta["panels"] = {"overlay": {"titles": [rf.signal_panel(s)[0] for s in signals],
                                           "traces": [sum(s in df for df in rides.values())
                                                      for s in signals]}}
    else:
        page.add("Rides overlaid", "<p>No time series were kept for these rides.</p>")
    shown = table.drop(columns=[c for c in ("series",) if c in table])
    shown = shown[[c for c in shown.columns if shown[c].notna().any()]]
    page.add("Summary", table_html(shown, "summary"), "Click a column's header to sort by it.")
    return page.write(folder / "report.html", plotly_js)


def _signals(folder: Path, rides: Mapping[str, pd.DataFrame]) -> list[str]:
    meta = folder / "compare.json"
    if meta.is_file():
        return list(json.loads(meta.read_text())["signals"])
    cols = [c for df in rides.values() for c in df.columns if c != "time"]
    return list(dict.fromkeys(cols))
