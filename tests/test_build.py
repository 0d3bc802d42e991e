"""The FMU build: validation, units, determinism, unique module names, staleness."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from orchestrator.build import fmu_build

ROOT = Path(__file__).resolve().parents[1]


def shipped(fmu_dir: Path) -> list[Path]:
    return [fmu_dir / spec.filename for spec in fmu_build.FMUS]


def test_every_fmu_passes_fmpy_validate(fmu_dir):
    for path in shipped(fmu_dir):
        out = subprocess.run([sys.executable, "-c", "from fmpy.cli import main; main()",
                              "validate", str(path)],
                             capture_output=True, text=True)
        assert "No problems found" in out.stdout, (path.name, out.stdout, out.stderr)


def test_every_variable_has_a_unit_and_a_description_and_parameters_are_fixed(fmu_dir):
    for path in shipped(fmu_dir):
        md = read_model_description(str(path))
        for v in md.modelVariables:
            assert v.unit or v.type == "String", f"{path.name}: {v.name} has no unit"
            assert v.description, f"{path.name}: {v.name} has no description"
            if v.causality == "parameter":
                assert v.variability == "fixed" and v.initial == "exact"
        units = {u.name for u in md.unitDefinitions}
        assert {v.unit for v in md.modelVariables if v.unit} <= units


def test_build_is_deterministic(tmp_path):
    """Two builds in two fresh processes, seconds apart and with other hash seeds, give the
    same bytes: no time stamp, set order or path leaks into the archive."""
    script = ("import sys; from pathlib import Path; from orchestrator.build import fmu_build; "
              "fmu_build.build_fmu(fmu_build.spec_for('SVC'), Path(sys.argv[1]))")
    for folder, seed in (("a", "1"), ("b", "2")):
        subprocess.run([sys.executable, "-c", script, str(tmp_path / folder)], cwd=ROOT,
                       check=True, timeout=300, env={**os.environ, "PYTHONHASHSEED": seed})
    a, b = ((tmp_path / f / "SVC.fmu").read_bytes() for f in "ab")
    assert a == b


def test_bundled_module_names_are_unique_to_each_fmu(fmu_dir):
    owners: dict[str, str] = {}
    for path in shipped(fmu_dir):
        with zipfile.ZipFile(path) as zf:
            slave = zf.read("resources/slavemodule.txt").decode().strip()
            tops = {n.split("/")[1].removesuffix(".py") for n in zf.namelist()
                    if n.startswith("resources/") and n.count("/") >= 1}
        tops -= {"pythonfmu", "slavemodule.txt"}
        assert slave in tops
        for name in tops:
            assert name not in owners, f"{name} is bundled by {owners.get(name)} and {path.name}"
            owners[name] = path.name


def test_stale_fmu_is_detected_and_rebuilt(tmp_path, fmu_dir):
    spec = fmu_build.spec_for("SVC")
    target = tmp_path / spec.filename
    shutil.copy2(fmu_dir / spec.filename, target)
    assert not fmu_build.is_stale(spec, tmp_path)
    # An FMU from other sources has another GUID: rewrite it as such an FMU would have.
    with zipfile.ZipFile(target) as zf:
        entries = {n: zf.read(n) for n in zf.namelist()}
    root = ET.fromstring(entries["modelDescription.xml"])
    root.set("guid", "{00000000-0000-0000-0000-000000000000}")
    entries["modelDescription.xml"] = ET.tostring(root)
    with zipfile.ZipFile(target, "w") as zf:
        for n, data in entries.items():
            zf.writestr(n, data)
    assert fmu_build.is_stale(spec, tmp_path)
    fmu_build.ensure_fmus(tmp_path, ["SVC"])
    assert not fmu_build.is_stale(spec, tmp_path)
    assert target.read_bytes() == (fmu_dir / spec.filename).read_bytes()


@pytest.mark.parametrize("unit, factor, exps", [
    ("m/s2", 1.0, {"m": 1, "s": -2}), ("N.m.s/rad", 1.0, {"kg": 1, "m": 2, "s": -1, "rad": -1}),
    ("%", 0.01, {}), ("deg/s", 0.017453292519943295, {"rad": 1, "s": -1}), ("1", 1.0, {}),
])
def test_unit_strings_resolve_to_si_base_units(unit, factor, exps):
    from orchestrator.units import base_units

    assert base_units(unit) == (pytest.approx(factor), exps)


def test_build_command_builds_and_validates_every_fmu(tmp_path, capsys):
    from orchestrator.cli import main

    assert main(["build", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    for spec in fmu_build.FMUS:
        assert f"{spec.filename}: valid" in out
        assert (tmp_path / spec.filename).is_file()
