"""The error every route reader raises."""

from __future__ import annotations


class RouteError(ValueError):
    """A route source that cannot be read; the message names the place and the fix."""
