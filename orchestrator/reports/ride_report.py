"""The report of one ride: its panels, its road map (route rides), its doses and summary."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from orchestrator.analysis.decimation import ENVELOPE_BINS, envelope_points, time_axis
from orchestrator.analysis.ride_summary import ISO_COLUMN
from orchestrator.errors import UserError
from orchestrator.reports import ride_figures as rf
from orchestrator.reports.html_page import Page, figure_html, link_map, table_html

PANELS_ID, MAP_ID = "panels", "route-map"

_UNIT_SUFFIXES = (("_deg", "deg"), ("_kmh", "km/h"), ("_m", "m"), ("_s", "s"),
                  ("_amplitude", "m/s²"), ("_rms", "m/s²"))


def unit_of(key: str) -> str:
    """The unit of a summary key, from the naming the summaries keep."""
    if key.startswith(("msi", "seat_msi")):
        return "%"
    if "msdv" in key:
        return "m/s^1.5"
    return next((unit for suffix, unit in _UNIT_SUFFIXES if key.endswith(suffix)), "")


def read_ride(folder: Path) -> tuple[pd.DataFrame, dict[str, Any]]:
    """A ride folder's time series (Parquet or CSV) and summary; UserError naming what is
    missing or unreadable."""
    folder = Path(folder)
    summary_path = folder / "summary.json"
    series = [folder / n for n in ("timeseries.parquet", "timeseries.csv", "msi.csv")
              if (folder / n).is_file()]
    if not series or not summary_path.is_file():
        raise UserError(f"{folder} is not a ride folder: it needs timeseries.parquet (or .csv) "
                        "and summary.json, as `mscosim run --out` writes them (or msi.csv, "
                        "as `mscosim msi` does)")
    try:
        df = (_read_parquet(series[0]) if series[0].suffix == ".parquet"
              else pd.read_csv(series[0]))
        summary = json.loads(summary_path.read_text())
    except (OSError, ValueError) as exc:
        raise UserError(f"{folder}: cannot read the ride ({exc}); run it again") from None
    if "time" not in df or len(df) < 2:
        raise UserError(f"{series[0]} has no time column or fewer than two rows; run the "
                        "ride again")
    return df, summary


#: Columns a ride page reads besides its panels': the map, and the head attitude and
#: vertical motion of the running ISO 2631-1 dose (orchestrator.analysis.iso2631).
_ALSO_READ = ("time", "x", "y", "station", "speed", "lat_acc", "long_acc", "msi", ISO_COLUMN,
              "head_fz", "head_roll", "head_pitch", "seat_az", "g_x", "g_y", "g_z")


def _read_parquet(path: Path) -> pd.DataFrame:
    """Only the columns the page draws (a third of a ride's 96: 0.15 s less for 2 hours)."""
    import pyarrow.parquet as pq

    wanted = {*_ALSO_READ, *(line.column for p in rf.RIDE_PANELS for line in p.lines)}
    names = pq.read_schema(path).names
    return pd.read_parquet(path, columns=[n for n in names if n in wanted])


def dose_table(summary: dict[str, Any]) -> pd.DataFrame | None:
    """The ISO 2631-1 doses at the head and at the seat, one row each."""
    rows = []
    for where, p in (("head", ""), ("seat", "seat_")):
        if f"{p}msdv_z" in summary:
            rows.append({"where": where, "MSDV_x (m/s^1.5)": summary.get(f"{p}msdv_x"),
                         "MSDV_y (m/s^1.5)": summary.get(f"{p}msdv_y"),
                         "MSDV_z (m/s^1.5)": summary[f"{p}msdv_z"],
                         "MSI_ISO = MSDV_z/3 (%)": summary.get(f"{p}msi_iso")})
    return pd.DataFrame(rows) if rows else None


def summary_table(summary: dict[str, Any]) -> pd.DataFrame:
    rows = [{"quantity": k, "value": v, "unit": unit_of(k)} for k, v in sorted(summary.items())
            if isinstance(v, (int, float)) and not isinstance(v, bool)]
    return pd.DataFrame(rows, columns=["quantity", "value", "unit"])


def _iso_line(df: pd.DataFrame) -> dict[str, list[tuple[str, np.ndarray]]]:
    """The running ISO 2631-1 MSI for the MSI panel: the written column, else computed."""
    if ISO_COLUMN in df:
        return {"msi": [("ISO 2631-1 MSI = MSDV_z/3", df[ISO_COLUMN].to_numpy())]}
    from orchestrator.analysis.iso2631 import ride_overlay

    return {col: lines for col, (_, lines) in ride_overlay(df).items()}


def add_ride(page: Page, df: pd.DataFrame, summary: dict[str, Any],
             more: Sequence[rf.Panel] = (), prefix: str = "") -> None:
    """The ride's sections on ``page``, with ``more`` panels after the ride's own; ``prefix``
    keeps element ids apart when one page holds more than a ride."""
    _add_panels(page, df, [*rf.present_panels(df), *more], prefix)
    _add_map(page, df, prefix)
    doses = dose_table(summary)
    if doses is not None:
        page.add("ISO 2631-1 doses", table_html(doses, prefix + "doses"),
                 "MSDV by the Wf weighting; on the horizontal axes an extension of the "
                 "standard, which defines Wf for vertical motion only.")
    page.add("Summary", table_html(summary_table(summary), prefix + "summary"))


def _add_panels(page: Page, df: pd.DataFrame, panels: list[rf.Panel], prefix: str) -> None:
    if not panels:
        raise UserError("the time series has none of the columns a ride report draws ("
                        + ", ".join(line.column for p in rf.RIDE_PANELS for line in p.lines)
                        + ")")
    extra = _iso_line(df) if "msi" in df else {}
    rows, points = len(df), envelope_points(len(df))
    note = (f"{rows} output rows; drag across a panel to zoom, every panel follows; "
            "double-click to zoom out. "
            + (f"Each line is decimated to {points} points (the minimum and maximum of each "
               f"of {ENVELOPE_BINS} runs of samples, so peaks stay)." if points < rows
               else "Every row is drawn."))
    page.add("Time series", figure_html(rf.panels_figure(df, panels, extra),
                                        prefix + PANELS_ID), note)
    traces = [len(p.lines) + sum(len(extra.get(line.column, [])) for line in p.lines)
              for p in panels]
    page.meta.setdefault("panels", {})[prefix + PANELS_ID] = {
        "titles": [p.title for p in panels], "traces": traces, "rows": rows}


def _add_map(page: Page, df: pd.DataFrame, prefix: str) -> None:
    drawn = rf.route_map(df)
    if drawn is None:
        return
    fig, stride = drawn
    shown = len(range(0, len(df), stride))
    page.add("The road from above", figure_html(fig, prefix + MAP_ID),
             f"Coloured by the MSI's growth rate (%/min; the buttons switch to the conflict "
             f"or |a_y|); {shown} points, one per "
             + ("output row" if stride == 1 else f"{stride} output rows")
             + ". Zoom the time panels and the map dims what lies outside that window.")
    page.meta.setdefault("maps", {})[prefix + MAP_ID] = {"points": shown, "stride": stride}
    scale = 60.0 if time_axis(df["time"].to_numpy())[1].endswith("(min)") else 1.0
    page.scripts.append(link_map(prefix + PANELS_ID, prefix + MAP_ID, scale))


def ride_report(folder: Path, plotly_js: str = "inline") -> Path:
    df, summary = read_ride(folder)
    title = f"Ride: {summary.get('scenario', Path(folder).name)}"
    if summary.get("complete") is False:
        title += " (incomplete)"
    page = Page(title, "ride")
    add_ride(page, df, summary)
    return page.write(Path(folder) / "report.html", plotly_js)
