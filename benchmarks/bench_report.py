"""The report page of a 2-hour ride: its size and the time to write it (targets: <= 10 MB,
written in <= 3 s).

Two 2-hour rides, 72 001 output rows each: CASE2-2 (no route, so no map) and the country
road of ``country-sporty`` driven at 5 km/h (a route ride: its map has 18 001 points). Each
is run once (about 3 minutes for both; ``--rides DIR`` keeps and reuses them). For each ride
the benchmark prints:

- the page's size;
- *write, new process*: from calling the report writer in a new Python process (its imports
  of pandas, scipy.signal and Plotly included) to the page on disk, the median of
  ``--repeat`` processes; this is the target's figure;
- *``mscosim report DIR``*: the whole command, interpreter start included;
- *write, warm*: the writer again in one process, what ``--report`` adds after a ride.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

_WRITE = """
import sys, time
t0 = time.perf_counter()
from orchestrator.reports.folders import write_report
write_report(sys.argv[1])
print(time.perf_counter() - t0)
"""


def slow_country(folder: Path) -> Path:
    """country-sporty at 5 km/h: the same 10 km road, two hours long."""
    text = (ROOT / "scenarios" / "country-sporty.toml").read_text()
    road = (ROOT / "scenarios" / "roads" / "country.xodr").as_posix()
    text = (text.replace('name = "country-sporty"', 'name = "country-5kmh"')
            .replace("max_speed_kmh = 100.0", "max_speed_kmh = 5.0")
            .replace("start_speed_kmh = 60.0", "start_speed_kmh = 5.0")
            .replace('file = "roads/country.xodr"', f'file = "{road}"'))
    path = folder / "country-5kmh.toml"
    path.write_text(text)
    return path


def ride(scenario: Path, out: Path) -> Path:
    if not (out / "summary.json").is_file():
        print(f"running {scenario.name} into {out} ...", flush=True)
        subprocess.run(["mscosim", "run", str(scenario), "--out", str(out)], check=True,
                       stdout=subprocess.DEVNULL)
    return out


def measure(folder: Path, repeat: int) -> dict[str, float]:
    from orchestrator.reports.folders import write_report

    cold = [float(subprocess.run([sys.executable, "-c", _WRITE, str(folder)], cwd=ROOT,
                                 capture_output=True, text=True, check=True).stdout)
            for _ in range(repeat)]
    command = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(["mscosim", "report", str(folder)], check=True,
                       stdout=subprocess.DEVNULL)
        command.append(time.perf_counter() - t0)
    write_report(folder)  # imports done
    warm = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        path = write_report(folder)
        warm.append(time.perf_counter() - t0)
    return {"size_mb": path.stat().st_size / 1e6, "cold": statistics.median(cold),
            "cold_max": max(cold), "command": statistics.median(command),
            "warm": statistics.median(warm)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rides", type=Path, help="folder to keep (and reuse) the two rides in")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = args.rides or Path(tmp)
        base.mkdir(parents=True, exist_ok=True)
        rides = {"CASE2-2, 2 h": ride(ROOT / "scenarios" / "case2-2.toml", base / "case2-2"),
                 "country road at 5 km/h, 2 h": ride(slow_country(base), base / "country")}
        print(f"report of a 2-hour ride (72 001 rows), median of {args.repeat}:")
        print(f"  {'ride':30s} {'size':>8s} {'write, new process':>20s} "
              f"{'mscosim report':>15s} {'write, warm':>12s}")
        for name, folder in rides.items():
            m = measure(folder, args.repeat)
            print(f"  {name:30s} {m['size_mb']:6.2f} MB {m['cold']:8.2f} s "
                  f"(max {m['cold_max']:.2f})"
                  f" {m['command']:13.2f} s {m['warm']:10.2f} s")
        print("  targets: <= 10 MB, written in <= 3 s")


if __name__ == "__main__":
    main()
