"""The environment a C host (no Python inside) needs to load the project's FMUs.

A pythonfmu FMU's binary embeds CPython but does not link libpython, and the interpreter it
starts knows neither the base installation nor the virtual environment. Measured with the
Reference-FMUs ``fmusim`` on Linux (docs/fmus.md, "Non-Python hosts"):

- ``LD_PRELOAD`` of the base installation's shared libpython is needed; ``LD_LIBRARY_PATH``
  does nothing, because no library names libpython as a dependency;
- ``PYTHONHOME`` must be the base installation (``sys.base_prefix``), not the venv: a venv
  has no standard library of its own;
- ``PYTHONPATH`` must name the venv's site-packages (numpy, scipy).

:func:`c_host_env` builds that environment for the running interpreter, :func:`fmusim_path`
finds the ``fmusim`` executable (the Reference-FMUs simulator the tests use).
"""

from __future__ import annotations

import os
import shutil
import sys
import sysconfig
from collections.abc import Mapping
from pathlib import Path

from orchestrator.errors import UserError

FMUSIM_ENV = "MSCOSIM_FMUSIM"
"""Environment variable that names the fmusim executable."""


def libpython_path() -> Path:
    """The shared libpython of the running interpreter's base installation."""
    libdir = sysconfig.get_config_var("LIBDIR")
    name = sysconfig.get_config_var("LDLIBRARY")
    path = Path(libdir or "", name or "")
    if not name or not name.endswith(".so") and ".so." not in name or not path.is_file():
        raise UserError(
            f"this Python ({sys.executable}) has no shared libpython (LDLIBRARY={name!r} in "
            f"{libdir}); a C host needs a Python built with --enable-shared (pyenv: "
            "PYTHON_CONFIGURE_OPTS=--enable-shared; distribution packages are)."
        )
    return path


def site_packages() -> list[str]:
    """The running interpreter's site-packages folders (those of the venv in a venv)."""
    paths = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
    return sorted(p for p in paths if Path(p).is_dir())


def c_host_env(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``base`` (default ``os.environ``) plus what a C host needs to run the FMUs with the
    running interpreter's Python and packages."""
    env = dict(os.environ if base is None else base)
    env["LD_PRELOAD"] = str(libpython_path())
    env["PYTHONHOME"] = sys.base_prefix
    env["PYTHONPATH"] = os.pathsep.join(site_packages())
    # A user's PYTHONSTARTUP or -X options meant for their own shell do not belong in a host.
    env.pop("PYTHONSTARTUP", None)
    return env


def fmusim_path(default: Path | None = None) -> Path | None:
    """``$MSCOSIM_FMUSIM``, else ``fmusim`` on ``PATH``, else ``default``; None when none
    of them is a file."""
    env = os.environ.get(FMUSIM_ENV)
    if env:
        return Path(env) if Path(env).is_file() else None
    found = shutil.which("fmusim")
    if found:
        return Path(found)
    return default if default is not None and default.is_file() else None


def shell_exports() -> str:
    """The environment as ``export`` lines, for users who start a C tool by hand."""
    env = c_host_env({})
    return "\n".join(f"export {k}={v}" for k, v in sorted(env.items()))


if __name__ == "__main__":
    print(shell_exports())
