"""A sweep's results folder: Parquet rows appended as rides finish, sweep.csv, report plots.

Layout of ``DIR``::

    design.json          the sweep's axes, design, metric and rides (key, index, unit point)
    rows/part-*.parquet  one file per batch of finished rides (DuckDB: 'DIR/rows/*.parquet')
    series/<ride>.parquet  the selected time-series columns of each ride
    sweep.csv            one row per ride of the design, latest attempt, in design order
    *.png                metric against each axis, a heatmap, MSI against time

A ride is done when its latest row has status "ok"; a re-run runs every other ride.
"""

from __future__ import annotations

import json
import logging
import math
import time
from collections.abc import Mapping, Sequence
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from orchestrator.errors import UserError

LOG = logging.getLogger(__name__)
ROWS, SERIES = "rows", "series"
FIXED = ("index", "ride")
STATUS = ("status", "message", "wall_time_s", "worker", "finished_at")
#: Columns that differ between two runs of the same rides (machine and timing).
RUN_COLUMNS = ("wall_time_s", "worker", "finished_at",
               *(f"time_in_{c}_s" for c in ("commands", "driver", "controller", "limits",
                                            "vehicle", "passenger", "svc")))
#: Summary keys not copied into the rows (the row's own wall time and status say it).
_SKIP = {"wall_time_s", "complete"}


def outcome_row(index: int, values: Mapping[str, Any], outcome: Any) -> dict[str, Any]:
    """One Parquet row: design position, ride key, swept values, status, summary."""
    row: dict[str, Any] = {"index": index, "ride": outcome.key, **values,
                           "status": outcome.status, "message": outcome.message,
                           "wall_time_s": float(outcome.wall_time_s),
                           "worker": outcome.worker,
                           "finished_at": datetime.now(timezone.utc).isoformat()}
    for k, v in outcome.summary.items():
        if k not in _SKIP and k not in row:
            row[k] = v
    return row


class RowWriter:
    """Appends rows to DIR/rows as Parquet files (never rewriting one), at most one file per
    ``max_age_s``: a killed sweep loses at most that much of its finished rides."""

    def __init__(self, out: Path, max_age_s: float = 1.0) -> None:
        self.dir = Path(out) / ROWS
        self.dir.mkdir(parents=True, exist_ok=True)
        self.max_age_s = max_age_s
        self.pending: list[Mapping[str, Any]] = []
        self._last = -math.inf
        self._n = 0

    def add(self, rows: Sequence[Mapping[str, Any]]) -> None:
        self.pending += rows
        self.flush_if_due()

    def flush_if_due(self) -> None:
        if self.pending and time.monotonic() - self._last >= self.max_age_s:
            self.flush()

    def flush(self) -> Path | None:
        if not self.pending:
            return None
        self._n += 1
        path = _write_parts(self.dir, pd.DataFrame(self.pending), f"{self._n:05d}")
        self.pending, self._last = [], time.monotonic()
        return path


def _write_parts(folder: Path, df: pd.DataFrame, tag: str) -> Path:
    name = f"part-{time.time_ns()}-{tag}.parquet"
    tmp = folder / f".{name}.tmp"
    df.to_parquet(tmp, index=False)
    # Renamed into place so a killed writer never leaves half a file behind.
    tmp.replace(folder / name)
    return folder / name


def compact(out: Path) -> None:
    """Merge the row files into one (written before the others are removed)."""
    folder = Path(out) / ROWS
    files = sorted(folder.glob("part-*.parquet"))
    if len(files) > 1:
        _write_parts(folder, read_rows(out), "compact")
        for f in files:
            f.unlink()


#: Where row files that cannot be read are moved (their rides count as not run).
UNREADABLE = "unreadable"


def read_rows(out: Path) -> pd.DataFrame:
    """Every row written so far (all attempts), oldest first. A row file that cannot be read
    (truncated by a crash, overwritten) is moved to rows/unreadable/ with a warning: its rides
    are then missing and a resumed sweep computes them again."""
    folder = Path(out) / ROWS
    frames = []
    for f in sorted(folder.glob("part-*.parquet")):
        try:
            frames.append(pd.read_parquet(f))
        except Exception as exc:  # noqa: BLE001 - pyarrow raises several kinds for a bad file
            aside = folder / UNREADABLE / f.name
            aside.parent.mkdir(exist_ok=True)
            f.replace(aside)
            LOG.warning("%s cannot be read (%s); moved to %s, its rides will be run again",
                        f, str(exc).splitlines()[0] if str(exc) else type(exc).__name__, aside)
    if not frames:
        return pd.DataFrame(columns=[*FIXED, *STATUS])
    return pd.concat(frames, ignore_index=True)


def latest(rows: pd.DataFrame) -> pd.DataFrame:
    """The latest attempt of each ride (indexed by ride key)."""
    if rows.empty:
        return rows.set_index("ride")
    return rows.sort_values("finished_at", kind="stable").groupby("ride").tail(1).set_index(
        "ride")


def done_keys(out: Path) -> set[str]:
    last = latest(read_rows(out))
    return set(last.index[last["status"] == "ok"]) if len(last) else set()


def write_series(out: Path, key: str, df: pd.DataFrame) -> Path:
    path = Path(out) / SERIES / f"{key}.parquet"
    path.parent.mkdir(parents=True, exist_ok=True)
    df.to_parquet(path, index=False)
    return path


def write_design(out: Path, design: Mapping[str, Any]) -> Path:
    path = Path(out) / "design.json"
    path.write_text(json.dumps(design, indent=1, default=str) + "\n")
    return path


def read_design(out: Path) -> dict[str, Any]:
    path = Path(out) / "design.json"
    if not path.is_file():
        raise UserError(f"{out} is not a sweep folder (no design.json); give the --out folder "
                        "of `mscosim sweep`")
    try:
        design = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(design, dict) or not {"sweep", "axes", "rides"} <= set(design):
            raise ValueError("not the design of a sweep")
    except (ValueError, UnicodeDecodeError) as exc:
        raise UserError(f"{path} is damaged ({exc}); run `mscosim sweep SWEEP.toml --out "
                        f"{out}` to write it again (finished rides are kept)") from None
    return design


def check_not_shrinking(out: Path, table: pd.DataFrame) -> None:
    """Refuse to replace a sweep.csv that lists more finished rides than ``table``."""
    path = Path(out) / "sweep.csv"
    if not path.is_file():
        return
    try:
        before = int((pd.read_csv(path, usecols=["status"])["status"] == "ok").sum())
    except (ValueError, pd.errors.ParserError, pd.errors.EmptyDataError):
        return  # not a table of ours: nothing to keep
    now = int((table["status"] == "ok").sum())
    if now < before:
        raise UserError(f"{out}: the row files hold {now} finished rides but {path} lists "
                        f"{before}; rows/ lost some (moved or deleted?), so {path.name} is kept "
                        "as it is. Restore rows/, or run `mscosim sweep` on the folder to "
                        "recompute the missing rides")


def sweep_table(design: Mapping[str, Any], rows: pd.DataFrame) -> pd.DataFrame:
    """One row per ride of the design (latest attempt), in design order; rides never run
    have status "missing"."""
    axes = list(design["axes"])
    plan = pd.DataFrame([{"index": r["index"], "ride": r["ride"], **r["values"]}
                         for r in design["rides"]], columns=["index", "ride", *axes])
    last = latest(rows)
    extra = [c for c in last.columns if c not in ("index", *axes)]
    table = plan.join(last[extra], on="ride") if len(last) else plan.assign(
        **{c: np.nan for c in STATUS})
    # Text columns, also when no ride has a row yet (then they came out as float NaN).
    table["status"] = table["status"].astype(object).fillna("missing")
    table["message"] = table["message"].astype(object).fillna("")
    front = ["index", "ride", *axes, *STATUS]
    return table[front + [c for c in table.columns if c not in front]]


def write_csv(out: Path, table: pd.DataFrame) -> Path:
    path = Path(out) / "sweep.csv"
    table.to_csv(path, index=False, float_format="%.10g")
    return path


# -- report plots ---------------------------------------------------------------------------


def _numeric(s: pd.Series) -> bool:
    return pd.api.types.is_numeric_dtype(s) and not pd.api.types.is_bool_dtype(s)


def plot_metric_vs_axes(table: pd.DataFrame, axes: Sequence[str], metric: str,
                        out: Path) -> list[Path]:
    """The metric against each axis: every finished ride, and the mean per value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = table[table["status"] == "ok"]
    paths = []
    for axis in axes:
        fig, ax = plt.subplots(figsize=(6, 4))
        x = ok[axis] if _numeric(ok[axis]) else ok[axis].astype(str)
        ax.plot(x, ok[metric], "o", ms=4, alpha=0.6, label="rides")
        if ok[axis].nunique() <= 20:
            mean = ok.groupby(axis)[metric].mean()
            ax.plot(mean.index if _numeric(ok[axis]) else mean.index.astype(str), mean.values,
                    "-", lw=1.5, label="mean over the other axes")
        ax.set_xlabel(axis)
        ax.set_ylabel(metric)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        fig.tight_layout()
        path = out / f"{metric}_vs_{axis}.png"
        fig.savefig(path, dpi=100)
        plt.close(fig)
        paths.append(path)
    return paths


def plot_heatmap(table: pd.DataFrame, x: str, y: str, metric: str, out: Path) -> Path:
    """The metric over two axes: a grid's cells (mean over other axes), or sampled points."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = table[table["status"] == "ok"]
    fig, ax = plt.subplots(figsize=(6.5, 5))
    if ok[x].nunique() * ok[y].nunique() <= max(len(ok), 1):
        grid = ok.pivot_table(index=y, columns=x, values=metric, aggfunc="mean")
        im = ax.imshow(grid.to_numpy(float), origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(grid.shape[1]), [f"{v:g}" if isinstance(v, float) else str(v)
                                             for v in grid.columns])
        ax.set_yticks(range(grid.shape[0]), [f"{v:g}" if isinstance(v, float) else str(v)
                                             for v in grid.index])
        for (i, j), v in np.ndenumerate(grid.to_numpy(float)):
            if math.isfinite(v):
                ax.text(j, i, f"{v:.3g}", ha="center", va="center", color="w", fontsize=8)
    else:
        im = ax.scatter(ok[x], ok[y], c=ok[metric], cmap="viridis", s=18)
    fig.colorbar(im, ax=ax, label=metric)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    fig.tight_layout()
    path = out / f"{metric}_heatmap.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def select_rides(table: pd.DataFrame, metric: str, n: int = 6) -> list[str]:
    """Up to n finished rides spread over the metric's range (lowest to highest)."""
    ok = table[(table["status"] == "ok") & table[metric].notna()].sort_values(metric)
    if len(ok) <= n:
        return list(ok["ride"])
    picks = np.unique(np.round(np.linspace(0, len(ok) - 1, n)).astype(int))
    return list(ok["ride"].iloc[picks])


def plot_msi_vs_time(table: pd.DataFrame, axes: Sequence[str], metric: str,
                     out: Path) -> Path | None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rides = [r for r in select_rides(table, metric)
             if (out / SERIES / f"{r}.parquet").is_file()]
    if not rides:
        return None
    by_key = table.set_index("ride")
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for key in rides:
        df = pd.read_parquet(out / SERIES / f"{key}.parquet")
        if "msi" not in df or "time" not in df:
            plt.close(fig)
            return None
        label = ", ".join(f"{a.split('.')[-1]}={_fmt(by_key.loc[key, a])}" for a in axes)
        ax.plot(df["time"] / 60.0, df["msi"], lw=1.0, label=label)
    ax.set_xlabel("time (min)")
    ax.set_ylabel("MSI (%)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"MSI against time, rides spread over {metric}")
    fig.tight_layout()
    path = out / "msi_vs_time.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _fmt(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, (float, np.floating)) else str(v)


def report_plots(out: Path, design: Mapping[str, Any], table: pd.DataFrame) -> list[Path]:
    """Every report plot the finished rides allow."""
    out = Path(out)
    axes, metric = list(design["axes"]), design["metric"]
    ok = table[table["status"] == "ok"]
    if ok.empty or metric not in table or not _numeric(ok[metric]):
        return []
    paths = plot_metric_vs_axes(table, axes, metric, out)
    numeric = [a for a in axes if _numeric(ok[a])] + [a for a in axes if not _numeric(ok[a])]
    if len(axes) >= 2:
        paths.append(plot_heatmap(table, numeric[0], numeric[1], metric, out))
    msi = plot_msi_vs_time(table, axes, metric, out)
    return paths + ([msi] if msi else [])
