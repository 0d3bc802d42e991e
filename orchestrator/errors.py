"""Errors the command line reports as a message, never as a traceback."""

from __future__ import annotations


class UserError(Exception):
    """A problem with the user's input (file, scenario, FMU) and how to fix it."""


class SimulationError(UserError):
    """A co-simulation that stopped early; ``partial`` holds what was computed."""

    def __init__(self, message: str, partial: object | None = None) -> None:
        super().__init__(message)
        self.partial = partial
