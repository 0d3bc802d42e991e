"""Ride reports opened in headless Chromium: no error and no network, the panels and their
traces, linked zoom, the route map's points, decimation that keeps the extremes, a screenshot
that shows something. The comparison, sweep and optimisation reports: test_report_studies."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from browser import coloured_fraction, drag, launch, open_report, traces_per_panel

from orchestrator.analysis.decimation import ENVELOPE_BINS
from orchestrator.cosim.master import run_scenario
from orchestrator.exports.results import write_result
from orchestrator.inputs.scenario import load
from orchestrator.reports import ride_figures
from orchestrator.reports.folders import write_report

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def browser():
    yield from launch()


def _ride(fmu_dir: Path, folder: Path, scenario: str, duration: float) -> pd.DataFrame:
    result = run_scenario(load(ROOT / "scenarios" / scenario).replace(duration=duration),
                          fmu_dir, build=False)
    write_result(result, folder)
    return result.df


@pytest.fixture(scope="module")
def route_ride(fmu_dir, tmp_path_factory):
    folder = tmp_path_factory.mktemp("route_ride")
    df = _ride(fmu_dir, folder, "country-sporty.toml", 40.0)
    return folder, df


def _drag(opened, div: str, subplot: int, start: float, stop: float) -> None:
    """Drag across a subplot's plot area from ``start`` to ``stop`` (fractions of its width)."""
    name = "xy" if subplot == 1 else f"x{subplot}y{subplot}"
    box = opened.page.locator(f"#{div} .draglayer .{name} .nsewdrag").bounding_box()
    drag(opened, box, (start, 0.5), (stop, 0.5))
    opened.page.wait_for_timeout(300)


def test_a_route_ride_report_in_chromium(browser, route_ride):
    folder, df = route_ride
    path = write_report(folder)
    opened = open_report(browser, path)
    assert opened.errors == [] and opened.requests == []
    # MSI with its ISO 2631-1 line, conflict, seat a_x/a_y/a_z, head f_x/f_y/f_z, head and
    # body roll, speed and the speed policy, steer; no seat tilt or roll moment (no actuator).
    assert traces_per_panel(opened, "panels") == [2, 1, 3, 3, 2, 2, 1]
    titles = opened.js("Array.from(document.querySelectorAll('#panels .annotation-text'))"
                       ".map(a => a.textContent)")
    assert titles[0] == "MSI (%)" and titles[-1] == "steer (deg)"
    # 400 rows, under the map's limit: one point per output row, in row order.
    assert opened.js("document.getElementById('route-map')._fullData[0].x.length") == len(df)
    times = opened.js("Array.from(document.getElementById('route-map')._fullData[0]"
                      ".customdata, c => c[0])")
    np.testing.assert_allclose(times, df["time"], atol=1e-4)
    # Hovering a point of the road names its time, station, speed, a_y and a_x.
    row = df.iloc[250]
    opened.page.locator("#route-map").scroll_into_view_if_needed()
    x, y = opened.js("(() => { const gd = document.getElementById('route-map'), "
                     "l = gd._fullLayout, d = gd._fullData[0], "
                     "r = gd.querySelector('.nsewdrag').getBoundingClientRect(); "
                     "return [r.left + l.xaxis.l2p(d.x[250]), r.top + l.yaxis.l2p(d.y[250])];"
                     " })()")
    opened.page.mouse.move(x, y)
    opened.page.wait_for_timeout(300)
    hover = opened.js("document.querySelector('#route-map .hoverlayer').textContent")
    for text in (f"t = {row['time']:.1f} s", f"station {row['station']:.0f} m",
                 f"speed {row['speed'] * 3.6:.1f} km/h", f"a_y {row['lat_acc']:.2f} m/s²",
                 f"a_x {row['long_acc']:.2f} m/s²"):
        assert text in hover
    for div in ("panels", "route-map"):
        assert coloured_fraction(opened.page.locator(f"#{div}").screenshot()) > 0.005, div
    opened.page.close()


def test_zooming_one_panel_zooms_the_others_and_dims_the_map(browser, route_ride):
    folder, df = route_ride
    opened = open_report(browser, write_report(folder))
    full = opened.js("document.getElementById('panels')._fullLayout.xaxis.range")
    _drag(opened, "panels", 3, 0.25, 0.5)
    ranges = opened.js("(() => { const l = document.getElementById('panels')._fullLayout;"
                       " return Object.keys(l).filter(k => /^xaxis\\d*$/.test(k))"
                       ".map(k => l[k].range); })()")
    assert len(ranges) == 7
    lo, hi = ranges[0]
    assert all(r == pytest.approx([lo, hi]) for r in ranges)
    width = full[1] - full[0]
    assert lo == pytest.approx(full[0] + 0.25 * width, abs=0.02 * width)
    assert hi == pytest.approx(full[0] + 0.5 * width, abs=0.02 * width)
    opacity = np.asarray(opened.js("document.getElementById('route-map')._fullData[0]"
                                   ".marker.opacity"))
    inside = (df["time"] >= lo) & (df["time"] <= hi)  # a 40 s ride: the axis is in seconds
    assert len(opacity) == len(df)
    assert np.all(opacity[inside.to_numpy()] == 1.0) and np.all(opacity[~inside] < 0.1)
    opened.page.mouse.dblclick(400, 300)  # zoomed out again
    assert opened.errors == []
    opened.page.close()


def test_the_map_is_thinned_as_stated(browser, route_ride, monkeypatch):
    folder, df = route_ride
    monkeypatch.setattr(ride_figures, "MAP_POINTS", 150)
    opened = open_report(browser, write_report(folder))
    stride = math.ceil(len(df) / 150)
    x = opened.js("document.getElementById('route-map')._fullData[0].x")
    assert len(x) == len(range(0, len(df), stride))
    np.testing.assert_allclose(x, df["x"].iloc[::stride], rtol=1e-6, atol=1e-3)
    meta = opened.js("JSON.parse(document.getElementById('mscosim-report').textContent)")
    assert meta["maps"]["route-map"] == {"points": len(x), "stride": stride}
    note = opened.page.locator("text=one per 3 output rows").count()
    assert stride == 3 and note == 1
    # The menu colours the road by the conflict instead of the MSI's growth.
    growth = opened.js("Array.from(document.getElementById('route-map')._fullData[0]"
                       ".marker.color)")
    t = df["time"].to_numpy()[::stride]
    np.testing.assert_allclose(growth, np.gradient(df["msi"].to_numpy()[::stride], t) * 60.0,
                               rtol=1e-5, atol=1e-7)
    opened.page.locator("#route-map .updatemenu-button", has_text="conflict").click()
    opened.page.wait_for_timeout(300)
    colour = opened.js("Array.from(document.getElementById('route-map')._fullData[0]"
                       ".marker.color)")
    np.testing.assert_allclose(colour, df["conflict"].iloc[::stride], rtol=1e-6, atol=1e-7)
    opened.page.close()


def test_a_long_ride_is_decimated_keeping_its_extremes(browser, fmu_dir, tmp_path):
    df = _ride(fmu_dir, tmp_path, "case2-2.toml", 1000.0)  # 10 001 rows
    opened = open_report(browser, write_report(tmp_path))
    assert opened.errors == []
    data = opened.js("document.getElementById('panels')._fullData.map(t => "
                     "[t.name, Array.from(t.y)])")
    by_name = dict(data)
    # 2000 runs of 5 rows, each drawn as its minimum and maximum, and the 1 row left over.
    assert len(df) == 10_001
    assert all(len(y) == 2 * ENVELOPE_BINS + 1 for y in by_name.values())
    for name, column, scale in (("MSI (SVC)", "msi", 1.0), ("lateral a_y", "seat_ay", 1.0),
                                ("head roll", "head_roll", 180.0 / math.pi)):
        y, ref = np.asarray(by_name[name]), df[column].to_numpy() * scale
        # Single precision in the page: 6e-8 relative.
        assert y.max() == pytest.approx(ref.max(), rel=1e-6, abs=1e-6)
        assert y.min() == pytest.approx(ref.min(), rel=1e-6, abs=1e-6)
    # A 1000 s ride is drawn in minutes; no route, so no map.
    assert opened.js("document.getElementById('route-map')") is None
    opened.page.close()
