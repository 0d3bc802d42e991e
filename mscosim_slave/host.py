"""Containment of two pythonfmu 0.7.0 wrapper limits, from inside the FMU (docs/fmus.md).

1. **Shutdown.** The FMU binary keeps its embedded interpreter in a global
   ``std::shared_ptr<PyState>``. At process exit the C runtime first runs that object's static
   destructor (the interpreter state is freed), then the library's ELF destructor
   ``onLibraryUnload`` assigns ``nullptr`` to the destroyed pointer, which releases the freed
   control block a second time: a write into freed malloc memory in every host, seen as glibc
   aborts ("corrupted double-linked list"). In a C host the same static destructor is also
   where Python is finalised, after the exit handlers of every library loaded before it have
   run (scipy's ``_uarray`` crashed there). :func:`release_at_exit` registers the binary's
   exported ``finalizePythonInterpreter`` with the C runtime (``__cxa_atexit``) once the
   model's modules are imported: exit handlers run in reverse order of registration, so it
   runs before that static destructor and before the handlers of the libraries already
   loaded. It empties the global while it is alive (one release, which in a C host finalises
   Python right there); the static destructor and ``onLibraryUnload`` then find an empty
   pointer and do nothing. A ``ctypes`` handle on the binary keeps it mapped until then.

2. **Errors with logging off.** pythonfmu forwards :meth:`Fmi2Slave.log` messages to the
   host only when the host turned debug logging on, although FMI 2.0 lets an FMU report
   errors regardless of ``loggingOn``. pythonfmu passes the address of its C++ logger to the
   slave (keyword ``logger``); the logger holds the host's ``fmi2CallbackFunctions``.
   :class:`HostLogger` calls the host's ``logger`` callback directly, but only for the
   pythonfmu binary whose layout was read from its source (checked by the binary's SHA-256
   and by the instance name found where the layout puts it); otherwise it is not used and
   messages go through pythonfmu as before.

Only Linux x86-64 is handled (the Windows binary unloads through ``DllMain``); elsewhere
both are no-ops.
"""

from __future__ import annotations

import ctypes
import hashlib
import sys
from pathlib import Path

# libpythonfmu-export.so of pythonfmu 0.7.0 (the wheel's linux64 binary, copied into every FMU
# as binaries/linux64/<model>.so). The logger layout below holds for this build only.
PYTHONFMU_070_LINUX64_SHA256 = (
    "4be156a552c16f30eb4395805c59855d8d4086056d0f165442565f6c5fbac0c9"
)

# Itanium C++ ABI layout of pythonfmu 0.7.0's Fmi2Logger (fmi2.cpp, Logger.hpp):
# vptr @0, bool debugLogging_ @8, std::string instanceName_ @16 (data pointer, size),
# std::vector<std::string> categories_ @48, const fmi2CallbackFunctions* f_ @72.
_DEBUG_FLAG, _NAME, _CALLBACKS = 8, 16, 72
# fmi2CallbackFunctions: logger @0, allocateMemory, freeMemory, stepFinished,
# componentEnvironment @32.
_CB_LOGGER, _CB_ENV = 0, 32
_STATUS_ERROR = 3  # fmi2Error

_LOGGER_T = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                             ctypes.c_char_p, ctypes.c_char_p)

_handles: dict[str, ctypes.CDLL] = {}
_registered_at: dict[str, int] = {}
_checked: dict[str, bool] = {}


def _supported() -> bool:
    return sys.platform.startswith("linux") and ctypes.sizeof(ctypes.c_void_p) == 8


def fmu_binary(resources: str | None, model_identifier: str) -> Path | None:
    """The FMU's Linux binary, ``<fmu>/binaries/linux64/<model>.so`` beside ``resources``."""
    if not resources or not _supported():
        return None
    path = Path(resources).parent / "binaries" / "linux64" / f"{model_identifier}.so"
    return path if path.is_file() else None


def _is_known_binary(path: Path) -> bool:
    key = str(path)
    if key not in _checked:
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        _checked[key] = digest == PYTHONFMU_070_LINUX64_SHA256
    return _checked[key]


def release_at_exit(binary: Path | None) -> None:
    """Register ``finalizePythonInterpreter`` of ``binary`` to run at C exit (see module doc).

    Registered again when modules were imported since the last registration, so that it
    stays ahead of the exit handlers of the libraries they loaded."""
    if binary is None or not _is_known_binary(binary):
        return
    key = str(binary)
    if _registered_at.get(key) == len(sys.modules):
        return
    try:
        lib = _handles.setdefault(key, ctypes.CDLL(key))  # same path: the host's own handle
        libc = ctypes.CDLL(None)
        finalize = ctypes.cast(lib.finalizePythonInterpreter, ctypes.c_void_p)
        libc.__cxa_atexit.argtypes = (ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p)
        # dso_handle NULL: runs at exit only; the handle above keeps the code mapped.
        libc.__cxa_atexit(finalize, None, None)
    except (OSError, AttributeError):
        return
    _registered_at[key] = len(sys.modules)


class HostLogger:
    """Calls the host's FMI logger callback directly when its debug logging is off."""

    def __init__(self, address: int, instance_name: str) -> None:
        self._address = address
        self._name = instance_name.encode("utf-8")

    @classmethod
    def attach(cls, address: object, instance_name: str, binary: Path | None
               ) -> HostLogger | None:
        """A logger for pythonfmu's logger at ``address``, or None when the layout cannot be
        trusted (other binary, other platform, instance name not where it should be)."""
        if not isinstance(address, int) or address == 0 or binary is None:
            return None
        if not _is_known_binary(binary):
            return None
        name = instance_name.encode("utf-8")
        data = ctypes.c_void_p.from_address(address + _NAME).value
        size = ctypes.c_size_t.from_address(address + _NAME + 8).value
        if not data or size != len(name) or ctypes.string_at(data, size) != name:
            return None
        callbacks = ctypes.c_void_p.from_address(address + _CALLBACKS).value
        if not callbacks or not ctypes.c_void_p.from_address(callbacks + _CB_LOGGER).value:
            return None
        return cls(address, instance_name)

    def debug_logging_on(self) -> bool:
        """Whether pythonfmu itself forwards messages (the host turned logging on)."""
        return ctypes.c_bool.from_address(self._address + _DEBUG_FLAG).value

    def error(self, message: str) -> None:
        """Send ``message`` to the host's logger with status fmi2Error."""
        callbacks = ctypes.c_void_p.from_address(self._address + _CALLBACKS).value
        if not callbacks:
            return
        function = ctypes.c_void_p.from_address(callbacks + _CB_LOGGER).value
        env = ctypes.c_void_p.from_address(callbacks + _CB_ENV).value
        if not function:
            return
        # The callback takes a printf format: the message must not be read as one.
        text = message.replace("%", "%%").encode("utf-8", "replace")
        _LOGGER_T(function)(env, self._name, _STATUS_ERROR, b"logStatusError", text)
