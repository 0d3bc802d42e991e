"""Waiting on a child process for an event it reports, instead of sleeping."""

from __future__ import annotations

import os
import select
import subprocess
import time


def wait_for_output(proc: subprocess.Popen, text: str, timeout: float) -> str:
    """Read ``proc``'s stderr until ``text`` appears in it; returns what was read. Fails the
    test when the process ends or ``timeout`` (s) passes first."""
    fd = proc.stderr.fileno()
    seen = b""
    deadline = time.monotonic() + timeout
    while text.encode() not in seen:
        if proc.poll() is not None:
            raise AssertionError(f"the process ended before printing {text!r}: "
                                 f"{seen.decode(errors='replace')[-2000:]}")
        if time.monotonic() > deadline:
            raise AssertionError(f"no {text!r} within {timeout:g} s: "
                                 f"{seen.decode(errors='replace')[-2000:]}")
        ready, _, _ = select.select([fd], [], [], 0.2)
        if ready:
            seen += os.read(fd, 65536)
    return seen.decode(errors="replace")
