"""Headless Chromium for the report tests, driven by Playwright.

The browser is the distribution's (``.ci/run`` installs it) or the one ``MSCOSIM_CHROMIUM``
names (orchestrator.reports.browser). Without Playwright or a Chromium the tests skip and say
which is missing.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from orchestrator.reports.browser import ARGS, chromium


def launch() -> Iterator[Any]:
    """A Playwright Chromium for a test session, or a skip naming what is missing."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("the browser tests need Playwright: pip install playwright")
    path = chromium()
    if path is None:
        pytest.skip("the browser tests need Chromium: apt install chromium (or set "
                    "MSCOSIM_CHROMIUM to a Chromium or Chrome executable)")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=path, args=list(ARGS))
        yield browser
        browser.close()


@dataclass
class Opened:
    """A report open in a page, with everything the page complained about."""

    page: Any
    errors: list[str] = field(default_factory=list)
    requests: list[str] = field(default_factory=list)

    def js(self, expression: str) -> Any:
        return self.page.evaluate(expression)


def open_report(browser: Any, path: Path, width: int = 1280) -> Opened:
    """``path`` opened from disk; any request that is not a file is refused and recorded, so a
    page that needs the network fails its test."""
    page = browser.new_page(viewport={"width": width, "height": 900})
    opened = Opened(page)
    page.on("console", lambda m: opened.errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: opened.errors.append(str(e)))

    def route(r: Any) -> None:
        if r.request.url.startswith("file:"):
            r.continue_()
        else:
            opened.requests.append(r.request.url)
            r.abort()

    page.route("**/*", route)
    page.goto(Path(path).resolve().as_uri())
    page.wait_for_load_state("load")
    return opened


def drag(opened: Opened, box: dict[str, float], start: tuple[float, float],
         stop: tuple[float, float], steps: int = 8) -> None:
    """Drag the mouse across the element of bounding box ``box`` from ``start`` to ``stop``,
    each (x, y) in fractions of its width and height."""
    def at(fx: float, fy: float) -> tuple[float, float]:
        return box["x"] + fx * box["width"], box["y"] + fy * box["height"]

    opened.page.mouse.move(*at(*start))
    opened.page.mouse.down()
    opened.page.mouse.move(*at(*stop), steps=steps)
    opened.page.mouse.up()


def traces_per_panel(opened: Opened, div: str) -> list[int]:
    """The number of traces drawn on each subplot of a figure, top to bottom."""
    axes = opened.js(f"document.getElementById('{div}')._fullData.map(t => t.xaxis)")
    names = sorted(set(axes), key=lambda a: int(a[1:] or 1))
    return [axes.count(a) for a in names]


def coloured_fraction(png: bytes) -> float:
    """The fraction of a screenshot's pixels that are coloured: the lines and markers. Text,
    axes and grid are grey and the background white, so a figure with no data drawn (or a page
    that failed to draw) scores about 0."""
    import io

    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    saturation = img.max(axis=2) - img.min(axis=2)
    return float((saturation > 60).mean())
