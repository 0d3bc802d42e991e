"""The figures of a ride: time-series panels with one shared (linked) time axis, and the road
from above coloured by how fast the MSI grows.

Long rides are decimated for the browser as for the PNGs: each line is cut into
:data:`~orchestrator.analysis.plots.ENVELOPE_BINS` runs of samples drawn as their minimum and
maximum in time order, so every peak stays. The map keeps one point per output row up to
:data:`MAP_POINTS` points, and one point every ``ceil(rows / MAP_POINTS)`` rows beyond.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from orchestrator.analysis.decimation import envelope, time_axis

DEG = 180.0 / math.pi

#: Points of the route map before it is thinned (a 2-hour ride at 0.1 s has 72 000 rows; at
#: 20 000 points the page stays under 10 MB and pans smoothly in WebGL).
MAP_POINTS = 20_000


@dataclass(frozen=True)
class Line:
    column: str
    label: str
    scale: float = 1.0


@dataclass(frozen=True)
class Panel:
    title: str
    lines: tuple[Line, ...]
    when_moving: bool = False
    """Drawn only where a line changes (a seat that tilts, a controller that acts)."""


RIDE_PANELS = (
    Panel("MSI (%)", (Line("msi", "MSI (SVC)"),)),
    Panel("conflict (m/s²)", (Line("conflict", "conflict"),)),
    Panel("seat acceleration (m/s²)", (Line("seat_ax", "fore-aft a_x"),
                                       Line("seat_ay", "lateral a_y"),
                                       Line("seat_az", "vertical a_z"))),
    Panel("head specific force (m/s²)", (Line("head_fx", "f_x"), Line("head_fy", "f_y"),
                                         Line("head_fz", "f_z"))),
    Panel("roll (deg)", (Line("head_roll", "head roll", DEG), Line("roll", "body roll", DEG))),
    Panel("speed (km/h)", (Line("speed", "speed", 3.6), Line("speed_target", "speed policy",
                                                             3.6))),
    Panel("steer (deg)", (Line("steer", "road-wheel steer", DEG),)),
    Panel("seat tilt (deg)", (Line("seat_tilt", "seat tilt", DEG),), when_moving=True),
    Panel("roll moment command (kN·m)", (Line("roll_moment_cmd", "roll moment", 1e-3),),
          when_moving=True),
)


def signal_panel(column: str) -> tuple[str, float]:
    """(panel title with unit, scale) of a time-series column."""
    for panel in RIDE_PANELS:
        for line in panel.lines:
            if line.column == column:
                unit = panel.title[panel.title.rfind("("):]
                return f"{line.label} {unit}", line.scale
    known = {"lat_acc": ("lateral acceleration (m/s²)", 1.0),
             "long_acc": ("longitudinal acceleration (m/s²)", 1.0),
             "tracking_error": ("tracking error (m)", 1.0)}
    return known.get(column, (column, 1.0))


def column_panels(df: pd.DataFrame, columns: Sequence[str]) -> list[Panel]:
    """One panel per column of ``columns`` that ``df`` has (a sweep's kept series)."""
    return [Panel(signal_panel(c)[0], (Line(c, c, signal_panel(c)[1]),)) for c in columns
            if c in df]


def present_panels(df: pd.DataFrame, panels: Sequence[Panel] = RIDE_PANELS) -> list[Panel]:
    """The panels with at least one column in ``df``, each with only the lines it has."""
    out = []
    for p in panels:
        lines = tuple(line for line in p.lines if line.column in df and not (
            p.when_moving and np.ptp(df[line.column].to_numpy()) == 0.0))
        if lines:
            out.append(Panel(p.title, lines))
    return out


def single(values: np.ndarray) -> np.ndarray:
    # Single precision halves the page; a 2-hour time axis keeps 0.5 ms resolution.
    return np.asarray(values, dtype=np.float32)


def panels_figure(df: pd.DataFrame, panels: Sequence[Panel],
                  extra: dict[str, list[tuple[str, np.ndarray]]] | None = None) -> object:
    """One subplot per panel, stacked, sharing the time axis: zooming one zooms all.

    ``extra[column]`` adds (label, values per row) lines to the panel holding ``column`` (the
    running ISO 2631-1 MSI on the MSI panel)."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    extra = extra or {}
    t, xlabel = time_axis(df["time"].to_numpy())
    fig = make_subplots(rows=len(panels), cols=1, shared_xaxes=True, vertical_spacing=0.025,
                        subplot_titles=[p.title for p in panels])
    for row, panel in enumerate(panels, start=1):
        lines = [(line.label, df[line.column].to_numpy() * line.scale) for line in panel.lines]
        for line in panel.lines:
            lines += extra.get(line.column, [])
        for label, values in lines:
            x, y = envelope(t, np.asarray(values, dtype=float))
            fig.add_trace(go.Scatter(x=single(x), y=single(y), name=label, mode="lines",
                                     line={"width": 1}, legendgroup=str(row),
                                     legendgrouptitle_text=panel.title if label == lines[0][0]
                                     else None), row=row, col=1)
    fig.update_xaxes(title_text=xlabel, row=len(panels), col=1)
    fig.update_layout(height=190 * len(panels) + 80, margin={"l": 60, "r": 20, "t": 40,
                                                             "b": 40},
                      template="plotly_white", hovermode="x unified",
                      legend={"groupclick": "toggleitem"})
    return fig


def map_stride(rows: int, limit: int | None = None) -> int:
    """Rows per map point: 1 up to ``limit`` (default :data:`MAP_POINTS`) rows, else the
    smallest stride that fits."""
    return max(1, math.ceil(rows / (limit or MAP_POINTS)))


def msi_growth(time: np.ndarray, msi: np.ndarray) -> np.ndarray:
    """dMSI/dt in %/min, by central differences (one-sided at the ends)."""
    if len(time) < 2:
        return np.zeros_like(msi)
    return np.gradient(msi, time) * 60.0


def _colour(values: np.ndarray, title: str, low: float | None = None) -> dict:
    """A map colouring: from 0 (or ``low``, or the lowest value below 0) to the 99th
    percentile, so that one spike does not wash out the rest."""
    hi = float(np.nanpercentile(values, 99)) if len(values) else 1.0
    lo = min(0.0, float(np.nanmin(values))) if low is None else low
    return {"marker.color": [typed_array(values)], "marker.cmin": lo,
            "marker.cmax": max(hi, lo + 1e-6), "marker.colorbar.title.text": title}


def typed_array(values: np.ndarray) -> dict[str, str]:
    """``values`` as plotly.js's typed-array spec (base64 float32), for arrays that Plotly's
    own encoder leaves as JSON text: the restyle arguments of a menu (0.5 MB less per
    2-hour map)."""
    import base64

    data = np.ascontiguousarray(values, dtype="<f4").tobytes()
    return {"dtype": "f4", "bdata": base64.b64encode(data).decode("ascii")}


def route_map(df: pd.DataFrame) -> tuple[object, int] | None:
    """The road from above, one point per ``stride`` rows coloured by the MSI's growth rate
    (a menu switches to the conflict or the lateral acceleration), with time, station,
    speed, a_y, a_x on hover; None for a ride without a route."""
    import plotly.graph_objects as go

    if not {"x", "y", "station", "time", "msi"} <= set(df.columns):
        return None
    stride = map_stride(len(df))
    d = df.iloc[::stride]
    t = d["time"].to_numpy()
    growth = msi_growth(t, d["msi"].to_numpy())
    zero = np.zeros(len(d))

    def col(name: str, scale: float = 1.0) -> np.ndarray:
        return d[name].to_numpy() * scale if name in d else zero

    custom = np.column_stack([t, col("station"), col("speed", 3.6), col("lat_acc"),
                              col("long_acc"), growth, d["msi"].to_numpy()])
    colourings = {"MSI growth": _colour(growth, "dMSI/dt<br>(%/min)")}
    if "conflict" in d:
        colourings["conflict"] = _colour(col("conflict"), "conflict<br>(m/s²)")
    if "lat_acc" in d:
        a_y = np.abs(col("lat_acc"))
        colourings["|a_y|"] = _colour(a_y, "|a_y|<br>(m/s²)")
    first = colourings["MSI growth"]
    fig = go.Figure(go.Scattergl(
        x=single(d["x"]), y=single(d["y"]), mode="markers", customdata=single(custom), name="road",
        marker={"size": 5, "color": single(growth), "colorscale": "YlOrRd",
                "cmin": first["marker.cmin"], "cmax": first["marker.cmax"],
                "colorbar": {"title": {"text": first["marker.colorbar.title.text"]}}},
        hovertemplate=("t = %{customdata[0]:.1f} s<br>station %{customdata[1]:.0f} m<br>"
                       "speed %{customdata[2]:.1f} km/h<br>a_y %{customdata[3]:.2f} m/s²<br>"
                       "a_x %{customdata[4]:.2f} m/s²<br>MSI %{customdata[6]:.3f} %, "
                       "growing %{customdata[5]:.3f} %/min<extra></extra>")))
    fig.add_trace(go.Scatter(x=single(d["x"].iloc[:1]), y=single(d["y"].iloc[:1]), mode="markers",
                             marker={"symbol": "triangle-right", "size": 14, "color": "black"},
                             name="start", hoverinfo="skip"))
    fig.update_yaxes(scaleanchor="x", scaleratio=1.0, title_text="y (m)")
    fig.update_xaxes(title_text="x (m)")
    fig.update_layout(
        height=600, template="plotly_white", showlegend=False,
        margin={"l": 60, "r": 20, "t": 40, "b": 40},
        updatemenus=[{"type": "buttons", "direction": "right", "x": 0.0, "y": 1.08,
                      "xanchor": "left", "showactive": True,
                      "buttons": [{"label": f"colour: {name}", "method": "restyle",
                                   "args": [args, [0]]}
                                  for name, args in colourings.items()]}])
    return fig, stride
