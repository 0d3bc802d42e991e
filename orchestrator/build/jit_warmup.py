"""Fill the JIT cache while building an FMU, so that its first run loads compiled kernels.

The cache is keyed by the bundled package's digest tag (mscosim_slave/jit.py), and the build
imports exactly the sources it bundles, under the same tagged names: one initialisation and
one step of the staged slave here compile its kernels into the cache its runs will find (in
FMPy, fmusim or any host on this machine). Without numba this does nothing. A failure only
costs the first run its compile time, so it is never fatal to the build.
"""

from __future__ import annotations

import contextlib
import io


def warm_up(slave_cls: type, resources: str, step: float) -> None:
    """Initialise a throw-away instance of ``slave_cls`` (default parameters) and step it by
    ``step`` (s)."""
    from mscosim_slave import jit

    if not jit.ENABLED:
        return
    with contextlib.suppress(Exception), contextlib.redirect_stderr(io.StringIO()):
        slave = slave_cls(instance_name="jit_warm_up", resources=resources)
        slave.exit_initialization_mode()
        slave.do_step(0.0, step)
