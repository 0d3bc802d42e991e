"""`mscosim msi`: recorded head motion to MSI, and the refusals of bad recordings."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from orchestrator.cli import main


def write_record(path, duration=120.0, h=0.01, headers=None, mutate=None):
    t = np.arange(int(round(duration / h)) + 1) * h
    df = pd.DataFrame({
        "time": t, "f_x": 0.0, "f_y": 2.0 * np.sin(2 * np.pi * 0.3 * t), "f_z": 9.81,
        "omega_x": 0.1 * np.sin(2 * np.pi * 0.3 * t), "omega_y": 0.0, "omega_z": 0.0,
    })
    if mutate:
        mutate(df)
    if headers:
        df.columns = headers
    df.to_csv(path, index=False)
    return path


def test_msi_command_writes_series_summary_and_plot(tmp_path, capsys, svc_fmu):
    csv = write_record(tmp_path / "head.csv", duration=1860.0, h=0.05,
                       headers=["time [s]", "f_x [m/s2]", "f_y [m/s^2]", "f_z [m/s2]",
                                "omega_x [rad/s]", "omega_y [rad/s]", "omega_z [rad/s]"])
    out = tmp_path / "out"
    assert main(["msi", str(csv), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    series = pd.read_csv(out / "msi.csv")
    summary = json.loads((out / "summary.json").read_text())
    assert list(series.columns) == ["time", "msi", "conflict"]
    assert (out / "msi.png").stat().st_size > 10_000
    assert summary["msi_final"] == pytest.approx(series["msi"].iloc[-1])
    assert summary["msi_30min"] < summary["msi_final"]
    assert "msi_60min" not in summary
    assert "msi_30min" in printed and "msi_final" in printed
    # The folder makes a ride page too: MSI and conflict, decimated (37 201 rows).
    assert main(["report", str(out)]) == 0
    page = (out / "report.html").read_text()
    assert '"titles": ["MSI (%)", "conflict (m/s\\u00b2)"], "traces": [1, 1], ' \
           '"rows": 37201' in page
    assert "decimated to 5201 points" in page


@pytest.mark.parametrize("case, message", [
    ("missing", r"missing column omega_y"),
    ("time", r"time does not increase at row 12"),
    ("nan", r"row 7 .*column 'f_y'"),
    ("unit_g", r"column 'f_z \[g\]' is in 'g'.*multiply by 9.81"),
    ("unit_deg", r"column 'omega_x \[deg/s\]'.*pi/180"),
])
def test_bad_recordings_are_refused_by_row_or_column(tmp_path, capsys, case, message):
    headers = None
    mutate = None
    if case == "missing":
        def mutate(df):
            del df["omega_y"]
    elif case == "time":
        def mutate(df):
            df.loc[10, "time"] = df.loc[9, "time"]
    elif case == "nan":
        def mutate(df):
            df.loc[5, "f_y"] = np.nan
    elif case == "unit_g":
        headers = ["time", "f_x", "f_y", "f_z [g]", "omega_x", "omega_y", "omega_z"]
    elif case == "unit_deg":
        headers = ["time", "f_x", "f_y", "f_z", "omega_x [deg/s]", "omega_y", "omega_z"]
    csv = write_record(tmp_path / "bad.csv", duration=1.0, headers=headers, mutate=mutate)
    assert main(["msi", str(csv), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert re.search(message, err), err
    assert "Traceback" not in err


def test_bad_recording_from_the_shell_prints_no_traceback(tmp_path):
    csv = tmp_path / "bad.csv"
    csv.write_text("time,f_x\n0,1\n")
    out = subprocess.run([sys.executable, "-m", "orchestrator.cli", "msi", str(csv)],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert "missing column" in out.stderr and "Traceback" not in out.stderr
