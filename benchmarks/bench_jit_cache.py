"""Start-up cost of the compiled kernels: a 1-second CASE2-2 ride in a new process each time.

FMPy extracts every FMU into a new temporary folder per run, so each run imports the bundled
kernels from a path never seen before. Prints the wall time of the ride (instantiation,
imports, kernels, 1 s of simulation) without numba, with an empty JIT cache (cold: every
kernel compiled and stored) and with the cache the cold run left (warm: loaded), the time of
``import numba`` alone, and the numba cache hits and misses of the warm run.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

_RIDE = """
import json, time
t0 = time.perf_counter()
from orchestrator.cosim.master import run_scenario
from orchestrator.inputs.scenario import load
scenario = load({scenario!r}).replace(duration=1.0)
result = run_scenario(scenario, build=False)
print(json.dumps({{"seconds": time.perf_counter() - t0,
                  "ride_s": result.summary["wall_time_s"]}}))
"""

_IMPORT = "import time; t0 = time.perf_counter(); import numba; print(time.perf_counter() - t0)"


def _python(code: str, env: dict[str, str]) -> str:
    out = subprocess.run([sys.executable, "-c", code], env={**os.environ, **env},
                         capture_output=True, text=True, check=True)
    return out.stdout.strip().splitlines()[-1]


def _cache_entries(folder: Path) -> tuple[int, int]:
    index = sum(1 for _ in folder.rglob("*.nbi"))
    data = sum(1 for _ in folder.rglob("*.nbc"))
    return index, data


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scenario", default="scenarios/case2-2.toml")
    ap.add_argument("--repeat", type=int, default=2, help="warm runs (median)")
    args = ap.parse_args()
    from orchestrator.build.fmu_build import ensure_fmus

    ensure_fmus()
    ride = _RIDE.format(scenario=args.scenario)
    with tempfile.TemporaryDirectory(prefix="mscosim_jit_cache_") as tmp:
        cache = {"MSCOSIM_JIT_CACHE_DIR": tmp}
        plain = json.loads(_python(ride, {"NUMBA_DISABLE_JIT": "1"}))
        cold = json.loads(_python(ride, cache))
        warm = [json.loads(_python(ride, cache)) for _ in range(args.repeat)]
        entries = _cache_entries(Path(tmp))
        imports = float(_python(_IMPORT, {}))
    median = statistics.median(w["seconds"] for w in warm)
    print(f"1 s of {Path(args.scenario).stem} in a new process (FMPy: new extraction folders), "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores:")
    print(f"  without numba        {plain['seconds']:7.2f} s")
    print(f"  numba, cold cache    {cold['seconds']:7.2f} s   (compiles every kernel)")
    print(f"  numba, warm cache    {median:7.2f} s   (median of {args.repeat}; "
          f"+{median - plain['seconds']:.2f} s over no numba)")
    print(f"  import numba alone   {imports:7.2f} s")
    print(f"  cache folder         {entries[0]} index and {entries[1]} data files")


if __name__ == "__main__":
    main()
