"""The numeric CSV tables that command-source FMUs take as a String parameter or a resource
(the route, the command table, the recorded motion): header check and parsing, one place."""

from __future__ import annotations

import io

import numpy as np


def read_table(lines: list[str], what: str,
               headers: tuple[tuple[str, ...], ...]) -> tuple[tuple[str, ...], np.ndarray]:
    """(header, rows) of a table's non-empty ``lines``; the header must be one of ``headers``
    and every row as many numbers as it has columns, two rows at least. ValueError names
    ``what`` (e.g. "route table") and what is wrong. Finiteness is the caller's check."""
    header = tuple(h.strip() for h in lines[0].split(","))
    if header not in headers:
        raise ValueError(f"{what} header is {','.join(header)}; expected "
                         f"{' or '.join(','.join(h) for h in headers)}")
    try:
        data = np.loadtxt(io.StringIO("\n".join(lines[1:])), delimiter=",", ndmin=2)
    except ValueError as exc:
        raise ValueError(f"{what}: {exc}") from None
    if data.shape[0] < 2 or data.shape[1] != len(header):
        raise ValueError(f"{what} needs at least two rows of {len(header)} numbers")
    return header, data
