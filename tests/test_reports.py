"""Report pages without a browser: what they hold, that they need no network, the numbers
behind the map's colour and thinning, and the mistakes refused (test_report_browser and
test_report_studies open them in Chromium)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from orchestrator.cli import main
from orchestrator.errors import UserError
from orchestrator.reports import ride_figures as rf
from orchestrator.reports.folders import report_kind, write_report
from orchestrator.reports.html_page import table_html
from orchestrator.reports.ride_report import unit_of

CASE22 = str(Path(__file__).resolve().parents[1] / "scenarios" / "case2-2.toml")


def _meta(page: str) -> dict:
    found = re.search(r'<script type="application/json" id="mscosim-report">(.*?)</script>',
                      page)
    assert found
    return json.loads(found.group(1))


@pytest.fixture(scope="module")
def ride_folder(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("ride")
    assert main(["run", CASE22, "--duration", "20", "--out", str(out), "--report",
                 "--fmus", str(fmu_dir)]) == 0
    return out


def test_run_report_writes_one_self_contained_page(ride_folder):
    page = (ride_folder / "report.html").read_text()
    # Plotly is inlined; nothing is fetched: no script, link or image from elsewhere.
    assert "Plotly.newPlot" in page and len(page) > 4_000_000
    assert not re.search(r'<(script|link|img)[^>]+(src|href)="(https?:)?//', page)
    meta = _meta(page)
    assert meta["kind"] == "ride"
    panels = meta["panels"]["panels"]
    assert panels["rows"] == 201
    assert panels["titles"][:2] == ["MSI (%)", "conflict (m/s²)"]
    assert "maps" not in meta  # case2-2 is no route ride
    assert "ISO 2631-1 doses" in page and "msdv_z" in page
    # The running ISO 2631-1 MSI is written with the series (the page draws it without
    # scipy.signal); it ends at the summary's value.
    series = pd.read_parquet(ride_folder / "timeseries.parquet")
    summary = json.loads((ride_folder / "summary.json").read_text())
    assert series["msi_iso"].iloc[-1] == pytest.approx(summary["msi_iso"], rel=1e-12)
    assert panels["traces"][0] == 2 and "ISO 2631-1 MSI = MSDV_z" in page


def test_the_map_thins_only_past_its_limit():
    assert rf.map_stride(1) == 1 and rf.map_stride(rf.MAP_POINTS) == 1
    assert rf.map_stride(rf.MAP_POINTS + 1) == 2
    assert rf.map_stride(72_000) == 4  # a 2-hour ride at 0.1 s: 18 000 points


def test_msi_growth_is_the_derivative_in_percent_per_minute():
    t = np.linspace(0.0, 600.0, 601)
    msi = 1e-5 * t**2  # central differences are exact on a parabola, the ends one-sided
    growth = rf.msi_growth(t, msi)
    np.testing.assert_allclose(growth[1:-1], 2e-5 * t[1:-1] * 60.0, rtol=1e-9)
    assert growth[0] == pytest.approx(1e-5 * 1.0 * 60.0)


def test_summary_units_follow_the_key_names():
    assert unit_of("msi_final") == "%" and unit_of("seat_msi_iso") == "%"
    assert unit_of("seat_msdv_y") == "m/s^1.5" and unit_of("head_roll_amplitude_deg") == "deg"
    assert unit_of("distance_m") == "m" and unit_of("speed_mean_kmh") == "km/h"
    assert unit_of("lat_acc_amplitude") == "m/s²" and unit_of("simulated_s") == "s"


def test_tables_sort_on_exact_values_and_escape_text():
    html = table_html(pd.DataFrame({"ride": ["<a&b>", "c"], "msi": [1 / 3, float("nan")]}),
                      "t")
    assert "&lt;a&amp;b&gt;" in html and "<a&b>" not in html
    assert f'data-v="{1 / 3!r}"' in html and ">0.3333<" in html
    assert '<td data-v=""></td>' in html  # NaN: blank, sorted last


def test_report_refuses_what_is_no_results_folder(tmp_path, capsys):
    with pytest.raises(UserError, match="summary.json and timeseries.parquet"):
        report_kind(tmp_path)
    (tmp_path / "summary.json").write_text("{}")
    with pytest.raises(UserError, match="is not a ride folder"):
        write_report(tmp_path)
    (tmp_path / "timeseries.csv").write_text("time,msi\n0,0\n")
    with pytest.raises(UserError, match="fewer than two rows"):
        write_report(tmp_path)
    with pytest.raises(SystemExit) as stop:
        main(["report", str(tmp_path / "nowhere")])
    assert stop.value.code == 2
    assert "does not exist" in capsys.readouterr().err


def test_damaged_study_files_are_named_not_a_traceback(tmp_path):
    (tmp_path / "best.json").write_text('{"objective": "msi_final", "trials": ')  # cut short
    (tmp_path / "trials.csv").write_text("number,value,state\n0,1.0,COMPLETE\n")
    with pytest.raises(UserError, match=r"optimize results cannot be read .*JSONDecodeError"):
        write_report(tmp_path)
    (tmp_path / "best.json").write_text('{"objective": "msi_final"}')  # keys missing
    with pytest.raises(UserError, match="run `mscosim optimize` into it again"):
        write_report(tmp_path)


def test_a_report_that_cannot_be_written_keeps_the_results(ride_folder, tmp_path):
    import shutil

    folder = tmp_path / "ride"
    shutil.copytree(ride_folder, folder)
    (folder / "report.html").unlink()
    (folder / "report.html").mkdir()  # the page's path is taken by a folder
    with pytest.raises(UserError, match="cannot write the report"):
        write_report(folder)
    assert (folder / "timeseries.parquet").is_file() and not list(folder.glob(".report*"))


def test_compare_refuses_a_signal_no_ride_records_before_any_ride(fmu_dir, tmp_path, capsys):
    out = tmp_path / "cmp"
    assert main(["compare", CASE22, "--signals", "msi,lat_accc", "--out", str(out),
                 "--fmus", str(fmu_dir)]) == 2
    err = capsys.readouterr().err
    assert "--signals lat_accc" in err and "did you mean 'lat_acc'" in err
    assert not out.exists()
    with pytest.raises(SystemExit):
        main(["compare", CASE22, "--signals", "msi;rm -rf", "--out", str(out)])
    assert "column names separated by commas" in capsys.readouterr().err
