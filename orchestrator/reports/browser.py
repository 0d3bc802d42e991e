"""Finding a Chromium to open reports in headless (the report tests, the docs' screenshots).

The distribution's Chromium (``apt install chromium``) or the executable named by
``MSCOSIM_CHROMIUM``; Playwright's own browser download is not used, since it needs a CDN
that CI does not reach.
"""

from __future__ import annotations

import os
import shutil

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
#: Software WebGL, so that the route map (WebGL) draws on machines without a GPU; no sandbox,
#: since CI runs as root.
ARGS = ("--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader")


def chromium() -> str | None:
    """The Chromium executable to use, or None."""
    named = os.environ.get("MSCOSIM_CHROMIUM")
    if named:
        return named
    return next((p for p in map(shutil.which, CANDIDATES) if p), None)
