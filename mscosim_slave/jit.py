"""One source for the physics kernels: compiled by numba when it is installed, plain Python
when it is not (docs/performance.md).

:func:`jit` is ``numba.njit`` (no fastmath: results stay those of the Python source to
rounding, bit for bit where LLVM keeps the operation order) with an on-disk cache, or the
identity. ``NUMBA_DISABLE_JIT=1`` also gives the identity, so a test can run the same source
both ways.

The cache. numba keys its cache folder by the source file's folder path, and FMPy extracts an
FMU into a new temporary folder on every run, so the default cache would miss every time.
The build renames every bundled package with a tag from the digest of all the FMU's sources
(``vehicle_fmu_<tag>``, orchestrator/build/fmu_build.py); :class:`_DigestLocator` keys the cache
folder by that package name instead of its path, under the user's cache folder
(``$MSCOSIM_JIT_CACHE_DIR`` or e.g. ``~/.cache/mscosim/numba``). Kernels outside a tagged
package (the host's own import) keep numba's path-keyed folder under the same root. numba's
index also holds a hash of the source file's content and the CPU it was compiled for, so a
stale or foreign entry is recompiled, never used. A cache that cannot be created, read or
written is skipped (the kernel is compiled in memory); it never fails a model.
"""

from __future__ import annotations

import hashlib
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

F = TypeVar("F", bound=Callable[..., Any])

try:  # numba is a dependency, but a host may fail to load it (llvmlite): then interpret
    import numba
    from numba.core import caching as _caching
except Exception:  # noqa: BLE001 - missing, or unloadable in this host (llvmlite): interpret
    numba = None  # type: ignore[assignment]
    _caching = None  # type: ignore[assignment]

#: True when :func:`jit` compiles (numba importable and not disabled by NUMBA_DISABLE_JIT).
ENABLED: bool = numba is not None and not numba.config.DISABLE_JIT

_F64 = np.dtype(np.float64)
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

        def get_source_stamp(self) -> str:
            # The content, not the modification time (older numba releases used it): FMPy's
            # extraction gives the same file a new time on every run.
            return hashlib.sha256(Path(self._py_file).read_bytes()).hexdigest()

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
        if type(values) is np.ndarray and values.dtype is _F64 and values.flags.c_contiguous:
            return values
        return np.ascontiguousarray(values, dtype=np.float64)
    if hasattr(values, "tolist"):
        return values.tolist()
    return [float(v) for v in values]


def matrix(m: Any) -> Any:
    """A kernel's matrix for :data:`matvec`: Fortran order for the compiled loops, as given
    for numpy (whose product, and so its rounding, then stays what it was)."""
    return np.asfortranarray(m) if ENABLED else m


def buffer(size: int) -> Any:
    """A kernel's output vector of ``size`` entries (contents undefined until written)."""
    if ENABLED:
        return np.empty(size)
    return [0.0] * size


@jit
def total(v: Any) -> float:
    """The sum of a kernel vector: not finite if an entry is not (or if the sum overflows)."""
    s = 0.0
    for i in range(len(v)):
        s += v[i]
    return s


@jit
def nonfinite(v: Any) -> float:
    """0.0 if every entry of a kernel vector is finite, else NaN (added to a kernel's return
    value, it marks a step from non-finite inputs as failed)."""
    s = 0.0
    for i in range(len(v)):
        s += 0.0 * v[i]
    return s


def _matvec_list(m: Any, v: Any) -> Any:
    # numpy's product, as plain floats: the kernels index the result element by element.
    return (m @ v).tolist()


def _matvec_add_list(m: Any, v: Any, base: Any) -> Any:
    return np.add(base, m @ v).tolist()


#: ``m @ v`` and ``base + m @ v`` for a kernel: numpy's product as a list of floats, or, under
#: numba, plain loops (for the 6 to 42 columns here they are several times faster than a call
#: into BLAS). The one primitive with two implementations; the physics around it is one
#: source. The sums' order may differ from BLAS's by rounding (~1e-16 relative).
matvec: Callable[[Any, Any], Any] = _matvec_list
matvec_add: Callable[[Any, Any, Any], Any] = _matvec_add_list
if ENABLED:

    @jit
    def _matvec_loops(m: Any, v: Any) -> Any:
        # Column by column: each row's sum keeps its order (no fastmath), while the rows,
        # independent, vectorise; give ``m`` in Fortran order for unit strides.
        rows, cols = m.shape
        out = np.zeros(rows)
        for j in range(cols):
            vj = v[j]
            for i in range(rows):
                out[i] += m[i, j] * vj
        return out

    @jit
    def _matvec_add_loops(m: Any, v: Any, base: Any) -> Any:
        out = _matvec_loops(m, v)
        for i in range(out.shape[0]):
            out[i] = base[i] + out[i]
        return out

    matvec = _matvec_loops
    matvec_add = _matvec_add_loops
