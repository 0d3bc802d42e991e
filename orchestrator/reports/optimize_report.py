"""The report of an optimisation study: the trial history, the parameters against the
objective, the best trial and its ride."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from orchestrator.reports.html_page import Page, figure_html, table_html
from orchestrator.reports.ride_report import add_ride, read_ride
from orchestrator.reports.sweep_report import parallel_figure


def history_figure(trials: pd.DataFrame, objective: str) -> object:
    """Each trial's objective (failed and infeasible trials marked) and the best so far."""
    import plotly.graph_objects as go

    done = trials[trials["state"] == "COMPLETE"]
    feasible = done["feasible"] if "feasible" in done else pd.Series(True, index=done.index)
    params = [c for c in trials.columns if c.startswith("params_")]
    hover = "<br>".join(f"{c[7:]} = %{{customdata[{i}]:.4g}}" for i, c in enumerate(params))
    fig = go.Figure()
    for mask, name, symbol in ((feasible, "feasible trial", "circle"),
                               (~feasible, "infeasible trial", "x")):
        part = done[mask]
        if len(part):
            fig.add_trace(go.Scatter(
                x=part["number"], y=part["value"], mode="markers", name=name,
                marker={"symbol": symbol, "size": 8},
                customdata=part[params].to_numpy(float) if params else None,
                hovertemplate=f"trial %{{x}}<br>{objective} = %{{y:.4g}}<br>{hover}"
                              "<extra></extra>"))
    best = done["value"].where(feasible).cummin()
    fig.add_trace(go.Scatter(x=done["number"], y=best, mode="lines", name="best so far",
                             line={"shape": "hv"}))
    failed = trials[trials["state"] == "FAIL"]
    if len(failed):
        fig.add_trace(go.Scatter(x=failed["number"], y=[best.min()] * len(failed),
                                 mode="markers", name="failed trial",
                                 marker={"symbol": "triangle-down", "color": "grey"}))
    fig.update_layout(height=380, template="plotly_white", xaxis_title="trial",
                      yaxis_title=objective, margin={"l": 60, "r": 20, "t": 30, "b": 40})
    return fig


def optimize_report(folder: Path, plotly_js: str = "inline") -> Path:
    folder = Path(folder)
    best = json.loads((folder / "best.json").read_text())
    trials = pd.read_csv(folder / "trials.csv")
    objective = best["objective"]
    if "user_attrs_constraints" in trials:
        trials["feasible"] = trials["user_attrs_constraints"].map(_feasible)
    page = Page(f"Optimisation: {objective} over {best['trials']} trials", "optimize")
    page.add("Trial history", figure_html(history_figure(trials, objective), "history"),
             "Hover a trial for its parameters.")
    done = trials[trials["state"] == "COMPLETE"]
    params = [c for c in trials.columns if c.startswith("params_")]
    if params and len(done) > 1:
        view = done.rename(columns={c: c[7:] for c in params}).rename(
            columns={"value": objective})
        page.add("Parameters against the objective",
                 figure_html(parallel_figure(view, [c[7:] for c in params], objective),
                             "parallel"), "One line per complete trial.")
    rows = [{"parameter": k, "value": v} for k, v in best["best_params"].items()]
    rows += [{"parameter": f"{objective} (trial)", "value": best["best_value"]},
             {"parameter": f"{objective} (re-run)", "value": best["rerun_value"]}]
    page.add(f"Best trial: number {best['best_trial']}", table_html(pd.DataFrame(rows),
                                                                    "best"))
    keep = ("number", "state", "value", *params, "user_attrs_constraints",
            "user_attrs_message", "duration")
    shown = trials[[c for c in keep if c in trials]].rename(
        columns=lambda c: c.removeprefix("params_").removeprefix("user_attrs_"))
    page.add("Trials", table_html(shown, "trials"), "Click a header to sort.")
    ride_dir = folder / "best"
    if (ride_dir / "summary.json").is_file():
        df, summary = read_ride(ride_dir)
        page.sections.append("<h2>The best trial's ride</h2>")
        add_ride(page, df, summary, prefix="best-")
    return page.write(folder / "report.html", plotly_js)


def _feasible(text: Any) -> bool:
    if not isinstance(text, str):
        return True
    try:
        return all(v <= 0.0 for v in json.loads(text.replace("'", '"')))
    except (ValueError, TypeError):
        return True
