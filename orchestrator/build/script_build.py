"""Build a user's single-file slave script into an FMU with the project's pipeline.

:func:`orchestrator.build.fmu_build.build_fmu` builds the project's own FMUs from a package. A new
passenger (see docs/fmus.md and docs/examples/passenger_example.py) is often one file: a
:class:`mscosim_slave.core_slave.CoreSlave` subclass with its core. :func:`build_script` wraps that
file in a throw-away package named after it and builds it like the project's FMUs: the script
and the adapter :mod:`mscosim_slave` are bundled under names tagged with the sources' digest, and
the model description gets units, descriptions, InitialUnknowns and a source-derived GUID, so
the FMU passes ``fmpy validate`` and ``mscosim check-fmu``.

    python -m orchestrator.build.script_build docs/examples/passenger_example.py --out fmus

The model identifier (and file name) is the name of the script's slave class.
"""

from __future__ import annotations

import argparse
import ast
import shutil
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

from orchestrator.build import fmu_build
from orchestrator.errors import UserError

_SLAVE_BASES = {"CoreSlave", "Fmi2Slave"}


def slave_class_name(script: Path) -> str:
    """The one top-level class of ``script`` deriving from CoreSlave or Fmi2Slave."""
    tree = ast.parse(Path(script).read_text(encoding="utf-8"), filename=str(script))
    names = [
        node.name for node in tree.body if isinstance(node, ast.ClassDef)
        and any((b.id if isinstance(b, ast.Name) else getattr(b, "attr", "")) in _SLAVE_BASES
                for b in node.bases)
    ]
    if len(names) != 1:
        raise UserError(f"{script} must define exactly one class deriving from CoreSlave or "
                        f"Fmi2Slave (found {', '.join(names) or 'none'})")
    return names[0]


def build_script(script: str | Path, out_dir: str | Path, *, step_size: float = 0.01,
                 stop_time: float = 20.0) -> Path:
    """Build ``script`` into ``out_dir/<SlaveClass>.fmu`` and return its path."""
    script = Path(script).resolve()
    if not script.is_file() or script.suffix != ".py":
        raise UserError(f"{script} is not a Python file")
    identifier = slave_class_name(script)
    package = f"{script.stem}_pkg"
    with tempfile.TemporaryDirectory(prefix="mscosim_script_") as tmp:
        pkg_dir = Path(tmp) / package
        pkg_dir.mkdir()
        (pkg_dir / "__init__.py").write_text(
            f'"""Wrapper package of {script.name} (orchestrator.build.script_build)."""\n',
            encoding="utf-8")
        shutil.copyfile(script, pkg_dir / script.name)
        spec = fmu_build.FmuSpec(identifier, package, script.name, step_size, stop_time,
                                 source_dir=str(pkg_dir))
        return fmu_build.build_fmu(spec, Path(out_dir))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m orchestrator.build.script_build",
        description="Build a single-file CoreSlave script into a validated FMU.")
    parser.add_argument("script", help="the slave script (.py)")
    parser.add_argument("--out", default="fmus", help="output folder (default fmus/)")
    parser.add_argument("--step", type=float, default=0.01, help="default step size, s")
    parser.add_argument("--stop", type=float, default=20.0, help="default stop time, s")
    args = parser.parse_args(argv)
    try:
        path = build_script(args.script, args.out, step_size=args.step, stop_time=args.stop)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
