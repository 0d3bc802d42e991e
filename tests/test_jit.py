"""The compiled physics kernels (mscosim_slave/jit.py, docs/performance.md): same results as the
Python source, and a cache that a fresh FMU extraction folder still finds."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from orchestrator.build.fmu_build import _stage, _staged_names, spec_for

ROOT = Path(__file__).resolve().parent.parent
# Each test compiles the kernels in fresh processes (20-30 s apiece): after the quick suite.
pytestmark = pytest.mark.slow


#: The cache tests compile, even in a suite run with NUMBA_DISABLE_JIT=1.
_COMPILED = {"NUMBA_DISABLE_JIT": "0"}


def _run(args: list[str], env: dict[str, str] | None = None, cwd: Path = ROOT) -> str:
    full = {**os.environ, **(env or {})}
    out = subprocess.run([sys.executable, *args], cwd=cwd, env=full, capture_output=True,
                         text=True, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    return out.stdout


@pytest.fixture(scope="module")
def probes(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, dict]:
    tmp = tmp_path_factory.mktemp("jit")
    cache = {"MSCOSIM_JIT_CACHE_DIR": str(tmp / "cache")}
    _run([str(ROOT / "tests" / "jit_probe.py"), str(tmp / "jit.npz")],
         {**cache, **_COMPILED})
    _run([str(ROOT / "tests" / "jit_probe.py"), str(tmp / "py.npz")],
         {"NUMBA_DISABLE_JIT": "1"})
    return dict(np.load(tmp / "jit.npz")), dict(np.load(tmp / "py.npz"))


def test_the_probe_ran_compiled_and_interpreted(probes):
    jit, py = probes
    assert bool(jit["enabled"]) and not bool(py["enabled"])


def test_vehicle_is_bit_identical_with_and_without_numba(probes):
    jit, py = probes
    assert np.isfinite(py["vehicle"]).all()
    # The ride brakes and drives: the combined-slip branch ran (some F_x far from zero).
    assert np.abs(py["vehicle"][:, 13 + 34:13 + 38]).max() > 1000.0
    np.testing.assert_array_equal(jit["vehicle"], py["vehicle"])


@pytest.mark.parametrize("core", ["vehicle", "passenger", "svc"])
@pytest.mark.parametrize("mode", ["compiled", "interpreted"])
def test_fused_step_is_bit_identical_to_step_and_outputs(probes, core, mode):
    # The FMUs step through kernel() (one kernel call a step); every other user of a core
    # through step and outputs: the two must not drift apart, compiled or not.
    probe = probes[0 if mode == "compiled" else 1]
    plain, fused = probe[f"{core}_plain"], probe[f"{core}_fused"]
    assert np.isfinite(plain).all() and plain.shape == fused.shape
    np.testing.assert_array_equal(fused, plain)


def test_fused_vehicle_ride_tilts_the_seat(probes):
    from vehicle_fmu.dynamics import OUTPUT_NAMES, STATE_NAMES

    plain = probes[0]["vehicle_plain"]
    tilt = plain[:, len(STATE_NAMES) + len(OUTPUT_NAMES)]
    assert np.abs(tilt).max() > 0.04 and (tilt == 0.0).sum() > 100  # both branches ran


@pytest.mark.parametrize("core", ["passenger", "svc"])
def test_linear_algebra_cores_agree_to_1e_12(probes, core):
    # Their products are numpy's (BLAS) in Python and plain loops when compiled: the sums
    # round in another order, nothing else differs.
    jit, py = probes
    assert np.isfinite(py[core]).all() and np.abs(py[core]).max() > 0.1
    scale = np.abs(py[core]).max(axis=0) + 1e-300
    assert (np.abs(jit[core] - py[core]) / scale).max() < 1e-12


_CACHE_PROBE = textwrap.dedent("""
    import importlib, json, sys, time
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    t0 = time.perf_counter()
    integ = importlib.import_module(sys.argv[2] + ".integrator")
    params = importlib.import_module(sys.argv[2] + ".params")
    st = integ.SVCStepper(params.IN1)
    u = np.array([0.1, 0.2, 9.81, 0.1, 0.0, 0.1])
    x = st.step(st.initial_state(), u, u, 0.01)
    y = st.outputs(x, u)
    stats = integ._substep.stats
    print(json.dumps({"hits": sum(stats.cache_hits.values()),
                      "misses": sum(stats.cache_misses.values()),
                      "seconds": time.perf_counter() - t0, "msi": float(y[0])}))
""")


def _stage_svc(folder: Path) -> str:
    spec = spec_for("SVC")
    _stage(spec, folder)
    return _staged_names(spec)["svc_fmu"]


def test_cache_is_found_from_a_new_extraction_folder(tmp_path):
    """As FMPy does, each run imports the bundled sources from a new folder: the first run
    compiles and stores, the second loads (numba's own cache would miss: it keys by path)."""
    env = {"MSCOSIM_JIT_CACHE_DIR": str(tmp_path / "cache"), **_COMPILED}
    script = tmp_path / "probe.py"
    script.write_text(_CACHE_PROBE)
    runs = []
    for run in ("first", "second"):
        package = _stage_svc(tmp_path / run)
        runs.append(json.loads(_run([str(script), str(tmp_path / run), package], env,
                                    cwd=tmp_path)))
    assert runs[0]["misses"] >= 1 and runs[0]["hits"] == 0
    assert runs[1]["hits"] >= 1 and runs[1]["misses"] == 0
    assert runs[1]["msi"] == runs[0]["msi"]
    # The cache folder is named by the bundle's digest tag, not by the extraction path.
    assert (tmp_path / "cache" / package).is_dir()


@pytest.mark.parametrize("damage", ["unwritable", "corrupt"])
def test_a_broken_cache_falls_back_to_compiling(tmp_path, damage):
    script = tmp_path / "probe.py"
    script.write_text(_CACHE_PROBE)
    package = _stage_svc(tmp_path / "stage")
    if damage == "unwritable":
        # A file where the cache folder should be: nothing can be created under it.
        (tmp_path / "cache").write_text("not a folder")
    else:
        env = {"MSCOSIM_JIT_CACHE_DIR": str(tmp_path / "cache"), **_COMPILED}
        _run([str(script), str(tmp_path / "stage"), package], env, cwd=tmp_path)
        for entry in (tmp_path / "cache" / package).iterdir():
            entry.write_bytes(b"\x80\x04garbage")
    env = {"MSCOSIM_JIT_CACHE_DIR": str(tmp_path / "cache"), **_COMPILED}
    result = json.loads(_run([str(script), str(tmp_path / "stage"), package], env,
                             cwd=tmp_path))
    assert result["hits"] == 0 and result["misses"] >= 1
    assert result["msi"] > 0.0
