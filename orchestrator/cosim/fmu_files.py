"""Where an FMU a scenario or a command names is found: its own path, the scenario's folder,
the FMU folder (a module of its own, so that the master, the driver link, the exports and the
argument checks all import it without importing one another)."""

from __future__ import annotations

from pathlib import Path

from orchestrator.errors import UserError


def resolve_fmu(name: str, fmu_dir: Path, base_dir: Path | None = None) -> Path:
    """An FMU path: as given if it exists, else relative to the scenario, else in fmu_dir."""
    path = Path(name)
    for candidate in (path, (base_dir / path) if base_dir else None, fmu_dir / path):
        if candidate is not None and candidate.is_file():
            return candidate
    raise UserError(f"FMU {name} not found (looked in {fmu_dir}"
                    f"{' and ' + str(base_dir) if base_dir else ''}); build it with "
                    "`mscosim build` or give its path")
