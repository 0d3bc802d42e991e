"""Run an SSP archive in DNV's libcosim (libcosimpy, a C++ master): the test of whether another
SSP master accepts our exports (tests/test_exports_self_contained.py)."""

from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path

NANOSECONDS = 1_000_000_000
"""libcosim's time unit is the nanosecond."""


def final_values(archive: Path, stop_time: float, outputs: dict[str, list[str]],
                 step: float | None = None) -> dict[str, float]:
    """``component.name`` -> value at ``stop_time`` (s) of the ``outputs`` of each component,
    libcosim stepping the archive at ``step`` (s), or at the step of the archive's own
    ``osp:FixedStepAlgorithm`` annotation when None."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    with tempfile.TemporaryDirectory() as folder:
        zipfile.ZipFile(archive).extractall(folder)
        execution = CosimExecution.from_ssp_file(
            folder, None if step is None else int(round(step * NANOSECONDS)))
        observer = CosimObserver.create_last_value()
        execution.add_observer(observer)
        assert execution.simulate_until(int(round(stop_time * NANOSECONDS)))
        values = {}
        for component, names in outputs.items():
            index = execution.slave_index_from_instance_name(component)
            refs = {_name(v): v.reference for v in execution.slave_variables(index)}
            got = observer.last_real_values(index, [refs[n] for n in names])
            values.update({f"{component}.{n}": float(v) for n, v in zip(names, got)})
        return values


def _name(variable) -> str:
    name = variable.name
    return name.decode() if isinstance(name, bytes) else name
