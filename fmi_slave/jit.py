"""One source for the physics kernels: compiled by numba when it is installed, plain Python
when it is not (docs/performance.md).

:func:`jit` is ``numba.njit`` (no fastmath: results stay those of the Python source to
rounding, bit for bit where LLVM keeps the operation order) with an on-disk cache, or the
identity. ``NUMBA_DISABLE_JIT=1`` also gives the identity, so a test can run the same source
both ways.

The cache. numba keys its cache folder by the source file's folder path, and FMPy extracts an
FMU into a new temporary folder on every run, so the default cache would miss every time.
The build renames every bundled package with a tag from the digest of all the FMU's sources
(``vehicle_fmu_<tag>``, orchestrator/fmu_build.py); :class:`_DigestLocator` keys the cache
folder by that package name instead of its path, under the user's cache folder
(``$MSCOSIM_JIT_CACHE_DIR`` or e.g. ``~/.cache/mscosim/numba``). Kernels outside a tagged
package (the host's own import) keep numba's path-keyed folder under the same root. numba's
index also holds a content hash of the source file and the CPU it was compiled for, so a
stale or foreign entry is recompiled, never used. A cache that cannot be created, read or
written is skipped (the kernel is compiled in memory); it never fails a model.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])

try:  # numba is optional (the "fast" extra)
    import numba
    from numba.core import caching as _caching
except ImportError:  # pragma: no cover - exercised in the test that hides numba
    numba = None  # type: ignore[assignment]
    _caching = None  # type: ignore[assignment]

#: True when :func:`jit` compiles (numba importable and not disabled by NUMBA_DISABLE_JIT).
ENABLED: bool = numba is not None and not numba.config.DISABLE_JIT

_TAGGED = re.compile(r"_[0-9a-f]{10}$")


def cache_root() -> Path:
    """Folder of the JIT cache: ``$MSCOSIM_JIT_CACHE_DIR``, else the user cache folder."""
    env = os.environ.get("MSCOSIM_JIT_CACHE_DIR")
    if env:
        return Path(env)
    from numba.misc.appdirs import AppDirs

    return Path(AppDirs(appname="mscosim", appauthor=False).user_cache_dir) / "numba"


if ENABLED:

    class _DigestLocator(_caching._SourceFileBackedLocatorMixin, _caching._CacheLocator):
        """Cache folder named by the bundled package (its digest tag), not its path."""

        def __init__(self, py_func: Callable[..., Any], py_file: str) -> None:
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            package = Path(py_file).resolve().parent.name
            sub = package if _TAGGED.search(package) else self.get_suitable_cache_subpath(
                py_file)
            self._cache_path = str(cache_root() / sub)

        def get_cache_path(self) -> str:
            return self._cache_path

    class _Impl(_caching.CompileResultCacheImpl):
        _locator_classes = [_DigestLocator]

    class _SafeCache(_caching.FunctionCache):
        """numba's cache, with any failure to read or write it turned into a miss."""

        _impl_class = _Impl

        def load_overload(self, sig: Any, target_context: Any) -> Any:
            try:
                return super().load_overload(sig, target_context)
            except Exception:  # noqa: BLE001 - a bad cache entry means: compile
                return None

        def save_overload(self, sig: Any, data: Any) -> None:
            try:
                super().save_overload(sig, data)
            except Exception:  # noqa: BLE001, S110 - an unwritable cache means: don't keep
                pass


def jit(func: F) -> F:
    """``numba.njit`` with the digest-keyed cache when numba is available, else ``func``."""
    if not ENABLED:
        return func
    dispatcher = numba.njit(func)
    try:
        dispatcher._cache = _SafeCache(func)
    except Exception:  # noqa: BLE001, S110 - no writable cache folder: compile every run
        pass
    return dispatcher  # type: ignore[return-value]


def vector(values: Any) -> Any:
    """A kernel's vector argument: a float64 array for numba, a list of floats for Python
    (scalar arithmetic on list items is several times faster than on numpy scalars)."""
    if ENABLED:
        import numpy as np

        return np.ascontiguousarray(values, dtype=np.float64)
    if hasattr(values, "tolist"):
        return values.tolist()
    return [float(v) for v in values]


def buffer(size: int) -> Any:
    """A kernel's output vector of ``size`` entries (contents undefined until written)."""
    if ENABLED:
        import numpy as np

        return np.empty(size)
    return [0.0] * size
