"""The comparison, sweep and optimisation reports of real studies (Dask workers, optuna),
opened in headless Chromium: traces, linked zoom, sorting, parallel coordinates, the
sensitivity intervals, the links to each kept ride, the best trial's ride."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from browser import coloured_fraction, drag, launch, open_report, traces_per_panel
from series_compare import RIDE_RTOL

from orchestrator.reports.folders import write_report

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
CONTROLLERS = ROOT / "scenarios" / "controllers"


@pytest.fixture(scope="module")
def browser():
    yield from launch()


def _quiet(_: str) -> None:
    pass


@pytest.fixture(scope="module")
def comparison(fmu_dir, tmp_path_factory):
    from orchestrator.studies.compare import compare

    out = tmp_path_factory.mktemp("compare")
    rides = [CONTROLLERS / f"case2-2-{n}.toml" for n in ("passive", "tilt-0.5", "tilt-1.0")]
    table = compare(rides, fmu_dir, out, 20.0, signals=("msi", "head_roll", "seat_tilt"))
    return out, table


@pytest.fixture(scope="module")
def sweep(fmu_dir, tmp_path_factory):
    from orchestrator.studies.sweep import run_sweep

    folder = tmp_path_factory.mktemp("sweep")
    path = folder / "s.toml"
    path.write_text(f'scenario = "{ROOT / "scenarios" / "case2-2.toml"}"\n'
                    "[overrides]\nduration = 8.0\n[axes]\n"
                    '"vehicle.speed_kmh" = { start = 40.0, stop = 70.0 }\n'
                    '"steering.amplitude_deg" = { start = 2.0, stop = 8.0 }\n'
                    '[design]\nkind = "sobol-sensitivity"\nsamples = 4\nseed = 1\n'
                    'metric = "lat_acc_amplitude"\n'
                    '[results]\nseries = ["time", "msi", "head_roll", "lat_acc"]\n')
    run = run_sweep(path, folder / "out", fmu_dir=fmu_dir, say=_quiet, workers=2)
    return folder / "out", run


@pytest.fixture(scope="module")
def study(fmu_dir, tmp_path_factory):
    from orchestrator.inputs.scenario import load
    from orchestrator.studies.optimize import optimize

    out = tmp_path_factory.mktemp("optimize")
    report = optimize(load(CONTROLLERS / "case2-2-tilt-0.5.toml").replace(duration=10.0),
                      fmu_dir / "TiltingSeatController.fmu", fmu_dir,
                      {"compensation": (0.3, 1.1)}, "msi_final", [], 4, out, workers=2)
    return out, report


def test_a_comparison_overlays_its_rides_and_sorts_its_table(browser, comparison):
    out, table = comparison
    opened = open_report(browser, write_report(out))
    assert opened.errors == [] and opened.requests == []
    # One panel per chosen signal, one line per ride in each.
    assert traces_per_panel(opened, "overlay") == [3, 3, 3]
    tilt = opened.js("document.getElementById('overlay')._fullData.filter(t => t.xaxis == "
                     "'x3').map(t => Math.max(...Array.from(t.y).map(Math.abs)))")
    assert tilt[0] == 0.0 and 0.0 < tilt[1] < tilt[2]  # passive seat, half, full compensation
    # Hiding a ride in the legend hides it in every panel.
    opened.page.locator("#overlay .legend .traces .legendtoggle").first.click()
    opened.page.wait_for_timeout(700)  # Plotly waits out its double-click delay (300 ms)
    visible = opened.js("document.getElementById('overlay')._fullData.map(t => "
                        "[t.name, t.visible])")
    first = table["ride"].iloc[0]
    assert {v for n, v in visible if n == first} == {"legendonly"}
    assert {v for n, v in visible if n != first} == {True}
    # Sorting by msi_final, then the other way.
    cells = "Array.from(document.querySelectorAll('#summary tbody tr')).map(r => r.children[0]"
    opened.page.locator("#summary th", has_text="msi_final").click()
    ascending = opened.js(cells + ".textContent)")
    assert ascending == list(table.sort_values("msi_final")["ride"])
    opened.page.locator("#summary th", has_text="msi_final").click()
    assert opened.js(cells + ".textContent)") == ascending[::-1]
    assert coloured_fraction(opened.page.locator("#overlay").screenshot()) > 0.005
    opened.page.close()


def test_a_sweep_report_has_parallel_axes_indices_and_ride_links(browser, sweep):
    out, run = sweep
    opened = open_report(browser, write_report(out))
    assert opened.errors == [] and opened.requests == []
    dims = opened.js("document.getElementById('parallel')._fullData[0].dimensions"
                     ".map(d => [d.label, d.values.length])")
    assert dims == [["speed_kmh", 16], ["amplitude_deg", 16], ["lat_acc_amplitude", 16]]
    bars = opened.js("document.getElementById('sensitivity')._fullData.map(t => "
                     "[t.name, Array.from(t.y), Array.from(t.error_y.array)])")
    ref = run.sensitivity
    assert [b[0] for b in bars] == ["first order S1", "total order ST"]
    # The report reads sensitivity.csv, written to 6 significant digits.
    np.testing.assert_allclose(bars[0][1], ref["S1"], rtol=5e-6)
    np.testing.assert_allclose(bars[1][2], ref["ST_conf"], rtol=5e-6)
    # Dragging a range on the metric's axis keeps only the rides inside it.
    box = opened.page.locator("#parallel .axis-brush").last.bounding_box()
    drag(opened, box, (0.5, 0.05), (0.5, 0.5), steps=6)
    brushed = opened.js("document.getElementById('parallel')._fullData[0].dimensions[2]"
                        ".constraintrange")
    assert brushed is not None and brushed[0] < brushed[1]
    # Every ride's series was kept: each row links to a ride page that opens without error.
    hrefs = opened.js("Array.from(document.querySelectorAll('#rides a')).map(a => "
                      "a.getAttribute('href'))")
    assert len(hrefs) == 16 and len(list((out / "rides").glob("plotly-*.min.js"))) == 1
    ride = open_report(browser, out / hrefs[0])
    assert ride.errors == [] and ride.requests == []
    # The series kept: MSI and head roll on the ride's own panels, lat_acc on one of its own.
    assert traces_per_panel(ride, "panels") == [1, 1, 1]
    ride.page.close()
    opened.page.close()


def test_an_optimisation_report_shows_the_history_and_the_best_ride(browser, study):
    out, report = study
    opened = open_report(browser, write_report(out))
    assert opened.errors == [] and opened.requests == []
    history = opened.js("document.getElementById('history')._fullData.map(t => "
                        "[t.name, Array.from(t.y)])")
    trials = pd.read_csv(out / "trials.csv")
    points = dict(history)
    assert sorted(points["feasible trial"]) == sorted(trials["value"])
    assert points["best so far"] == list(trials["value"].cummin())
    best = opened.js("Array.from(document.querySelectorAll('#best tbody tr')).map(r => "
                     "[r.children[0].textContent, r.children[1].dataset.v])")
    assert best[0][0] == "compensation"
    assert float(best[0][1]) == report["best_params"]["compensation"]
    # The best trial's ride, re-run and written to best/, with its own linked panels.
    summary = json.loads((out / "best" / "summary.json").read_text())
    assert summary["msi_final"] == pytest.approx(report["best_value"], rel=RIDE_RTOL)
    assert traces_per_panel(opened, "best-panels")[0] == 2
    assert coloured_fraction(opened.page.locator("#history").screenshot()) > 0.002
    opened.page.close()
