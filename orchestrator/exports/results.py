"""Writing a co-simulation result: time series, summary.json and the PNG plots."""

from __future__ import annotations

import json
import math
from pathlib import Path

from orchestrator.analysis import plots
from orchestrator.analysis.ride_summary import ISO_COLUMN
from orchestrator.cosim.master import Result

RIDE_PANELS = (
    ("steer", "steer (deg)", 180.0 / math.pi),
    ("lat_acc", "lat. acc. (m/s²)", 1.0),
    ("roll", "body roll (deg)", 180.0 / math.pi),
    ("head_roll", "head roll (deg)", 180.0 / math.pi),
    ("msi", "MSI (%)", 1.0),
    ("tracking_error", "tracking error (m)", 1.0),
)
#: Added to the ride plot when the speed changes (a [speed] profile, braking...).
LONGITUDINAL_PANELS = (
    ("speed", "speed (m/s)", 1.0),
    ("long_acc", "long. acc. (m/s²)", 1.0),
    ("pitch", "body pitch (deg)", 180.0 / math.pi),
)
ZOOM_S = 30.0


def write_result(result: Result, out: Path, fmt: str = "parquet") -> list[Path]:
    """Write ``timeseries.parquet`` (or .csv), ``summary.json``, ``ride.png`` and
    ``ride_zoom.png`` (the last 30 s) into ``out``; returns the paths written."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    df = result.df
    overlay = {}
    if len(df) > 1:
        # scipy.signal: not imported before the ride (Ctrl-C must reach it).
        from orchestrator.analysis import iso2631

        overlay = iso2631.ride_overlay(df)
        # The running ISO 2631-1 MSI is kept with the series, so that a report of this folder
        # draws it without importing scipy.signal (1 s of a report's 3 s budget).
        for _, lines in overlay.values():  # {"msi": (label, [(label, running MSI_ISO)])}
            df = df.assign(**{ISO_COLUMN: lines[0][1]})
    written = []
    series = out / f"timeseries.{fmt}"
    if fmt == "parquet":
        df.to_parquet(series, index=False)
    else:
        df.to_csv(series, index=False, float_format="%.9g")
    written.append(series)
    summary = dict(result.summary, scenario=result.name)
    if result.message:
        summary["message"] = result.message
    path = out / "summary.json"
    path.write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    written.append(path)
    if len(df) > 1:
        title = f"{result.name}" + ("" if result.complete else " (incomplete)")
        panels = RIDE_PANELS
        if "speed" in df and df["speed"].max() - df["speed"].min() > 0.1:
            panels = (*RIDE_PANELS[:1], *LONGITUDINAL_PANELS, *RIDE_PANELS[1:])
        written.append(plots.plot_panels(df, panels, out / "ride.png", title=title,
                                         overlays=overlay))
        late = df[df["time"] >= df["time"].iloc[-1] - ZOOM_S]
        written.append(plots.plot_panels(late, RIDE_PANELS[:4], out / "ride_zoom.png",
                                         title=f"{title}: last {ZOOM_S:.0f} s"))
        if {"station", "x", "y", "speed"} <= set(df.columns):  # a ride on a route
            written += plots.plot_route(df, out, title)
    return written


def print_summary(result: Result) -> None:
    s = result.summary
    print(f"{result.name}: ", end="")
    parts = [f"{k} = {s[k]:.2f} %" for k in ("msi_30min", "msi_60min", "msi_120min")
             if k in s]
    parts.append(f"MSI at {s['simulated_s']:.0f} s = {s['msi_final']:.3f} %")
    print(", ".join(parts))
    from orchestrator.analysis.iso2631 import summary_lines

    for line in summary_lines(s):
        print(line)
    for key, label, unit in (("lat_acc_amplitude", "lateral acceleration amplitude", "m/s²"),
                             ("long_acc_amplitude", "longitudinal acceleration amplitude",
                              "m/s²"),
                             ("pitch_amplitude_deg", "body pitch amplitude", "deg"),
                             ("head_roll_amplitude_deg", "head roll amplitude", "deg"),
                             ("roll_amplitude_deg", "body roll amplitude", "deg")):
        if key in s:
            print(f"  {label}: {s[key]:.3f} {unit}")
    from orchestrator.recordings.imu_replay import summary_lines as replay_lines

    for line in replay_lines(s):
        print(line)
    if "tracking_error_max_m" in s:
        print(f"  tracking error: max {s['tracking_error_max_m']:.3f} m, "
              f"rms {s['tracking_error_rms_m']:.3f} m")
    print(f"  wall time {s['wall_time_s']:.1f} s")
    if not result.complete:
        print(f"  INCOMPLETE: {result.message}")
