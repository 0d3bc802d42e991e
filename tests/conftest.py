"""Shared fixtures: the FMUs are built once per session (into fmus/, only when stale)."""

from __future__ import annotations

from pathlib import Path

import pytest

from orchestrator.build import fmu_build


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    """fmus/ with every FMU of the project built from the current sources."""
    return fmu_build.ensure_fmus()


@pytest.fixture(scope="session")
def svc_fmu() -> Path:
    return fmu_build.ensure_fmus(identifiers=["SVC"]) / "SVC.fmu"
