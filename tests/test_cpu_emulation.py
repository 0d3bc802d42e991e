"""The emulated CPU (tests/cpu_emulation.py) that CI's second run of the tests marked
``numerics`` uses: it must change the last bits of real results, or that run would catch
nothing; and the physics must not notice."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cpu_emulation import EMULATED_MARK, child_env
from series_compare import rounding_atol

pytestmark = pytest.mark.numerics

ROOT = Path(__file__).resolve().parents[1]

#: The 12-DOF passenger on the golden-data ride, and the fit quantities of its parameters.
PROBE = """
import json, sys
import numpy as np
from passenger_fmu import core, fit
from passenger_fmu.params import PassengerParams
u8 = np.load("tests/data/lateral_outputs_ccd5543.npz")["inputs"]
us = np.hstack((u8, np.zeros((len(u8), 4))))
p = PassengerParams()
x = core.initial_state(p)
ys = [core.outputs(x, us[0], p)]
for k in range(1, len(us)):
    x = core.step(x, us[k - 1], us[k], 0.05, p)
    ys.append(core.outputs(x, us[k], p))
json.dump({"outputs": np.array(ys).tolist(), "steps": len(us), "terms": len(x),
           "achieved": {k: float(v) for k, v in fit.achieved(p).items()}}, sys.stdout)
"""


def _probe(env: dict[str, str]) -> dict:
    out = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, env=env, text=True,
                         capture_output=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def both(tmp_path_factory) -> tuple[dict, dict]:
    native = {k: v for k, v in os.environ.items()
              if k not in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE", "NUMBA_CPU_NAME")}
    return _probe(native), _probe(child_env(tmp_path_factory.mktemp("jit")))


def test_the_emulated_cpu_changes_the_last_bits(both):
    """A test comparing golden data bit for bit fails in the emulated run."""
    native, emulated = both
    a, b = np.array(native["outputs"]), np.array(emulated["outputs"])
    changed = [k for k in native["achieved"] if native["achieved"][k] != emulated["achieved"][k]]
    assert not np.array_equal(a, b) or changed, "the emulation changed no bit"


def test_the_emulated_cpu_agrees_to_rounding(both):
    native, emulated = both
    a, b = np.array(native["outputs"]), np.array(emulated["outputs"])
    np.testing.assert_allclose(b, a, rtol=0.0,
                               atol=rounding_atol(a, native["terms"], native["steps"]))
    for key, value in native["achieved"].items():
        assert emulated["achieved"][key] == pytest.approx(value, rel=1e-9, abs=1e-12), key


def test_the_emulated_environment_is_announced():
    env = child_env()
    assert env[EMULATED_MARK] == "1" and env["NUMBA_CPU_NAME"] == "generic"
    assert env["OPENBLAS_CORETYPE"] == "Nehalem"
