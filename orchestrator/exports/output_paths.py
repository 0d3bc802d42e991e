"""Output folders checked before a ride starts, and a fallback when writing fails anyway.

A 2-hour ride takes tens of seconds; a mistake in ``--out`` must cost nothing. The folder is
created and a probe file written and removed before simulating (as root, permission bits do
not stop writes, so only a real write proves a folder writable). If writing still fails at the
end (the folder was removed or replaced meanwhile, the disk filled), :func:`write_or_rescue`
writes the results to a fallback folder and names it in the error.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable, Iterable
from pathlib import Path

from orchestrator.errors import UserError

RESCUE_ENV = "MSCOSIM_RESCUE_DIR"
"""Environment variable naming the folder for results that could not be written."""


def _first_existing(path: Path) -> Path:
    for candidate in (path, *path.parents):
        if candidate.exists():
            return candidate
    return Path(path.anchor or ".")


def folder_problem(path: Path) -> str | None:
    """Why no folder can be made at ``path`` ("is a file", "lies under the file X"), or None."""
    path = Path(path)
    existing = _first_existing(path)
    if existing.exists() and not existing.is_dir():
        return "is a file" if existing == path else f"lies under the file {existing}"
    return None


def check_output_dir(path: Path, flag: str, files: Iterable[str] = ()) -> Path:
    """Create ``path`` and prove it writable; ``files`` are the names the run will write.

    Raises UserError naming ``flag`` and the fix: the path is a file, lies under a file, is
    not writable, or one of ``files`` exists as a folder."""
    path = Path(path)
    problem = folder_problem(path)
    if problem:
        raise UserError(f"{flag} {path} {problem}; give a folder path (it is created if "
                        "missing)")
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".mscosim-probe-", dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise UserError(f"{flag} {path} is not writable ({exc.strerror or exc}); choose a "
                        "folder you can write to") from None
    for name in files:
        target = path / name
        if target.is_dir():
            raise UserError(f"{flag} {path}: {target} is a folder but the run writes a file "
                            "there; remove it or choose another folder")
    return path


def rescue_dir(label: str) -> Path:
    """A new folder for results that could not be written where asked:
    ``$MSCOSIM_RESCUE_DIR``, else ``mscosim-rescue`` in the working folder, else in the
    system's temporary folder."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    bases = [Path(p) for p in (os.environ.get(RESCUE_ENV),) if p]
    bases += [Path.cwd() / "mscosim-rescue", Path(tempfile.gettempdir()) / "mscosim-rescue"]
    for base in bases:
        try:
            base.mkdir(parents=True, exist_ok=True)
            return Path(tempfile.mkdtemp(prefix=f"{label}-{stamp}-", dir=base))
        except OSError:
            continue
    raise OSError("no writable fallback folder (working folder and temporary folder failed)")


def write_or_rescue(write: Callable[[Path], list[Path]], out: Path, flag: str,
                    label: str) -> list[Path]:
    """``write(out)``; if that fails, ``write`` into :func:`rescue_dir` and raise UserError
    naming both folders (nothing computed is lost)."""
    try:
        return write(out)
    except OSError as exc:
        first = f"{exc.strerror or exc}" + (f": {exc.filename}" if exc.filename else "")
    try:
        fallback = rescue_dir(label)
        paths = write(fallback)
    except OSError as exc:
        raise UserError(f"could not write the results to {flag} {out} ({first}) nor to a "
                        f"fallback folder ({exc}); nothing was saved") from None
    raise UserError(f"could not write the results to {flag} {out} ({first}); they were saved "
                    f"to {fallback} instead ({len(paths)} files)")


def check_output_file(path: Path, flag: str) -> Path:
    """Prove that the file ``path`` can be written (its folder created, a probe written there)
    before the work that makes it; UserError naming ``flag`` and the fix otherwise."""
    path = Path(path)
    if path.is_dir():
        raise UserError(f"{flag} {path} is a folder; give a file name")
    check_output_dir(path.parent, flag)
    return path
