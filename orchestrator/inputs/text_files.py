"""Reading the text files users give (scenarios, sweeps, CSV tables, logs), with the mistakes
named: a folder given as a file, a binary file (an FMU, a picture), a file not in UTF-8, an
empty or unparsable CSV."""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING, Any

from orchestrator.errors import UserError

if TYPE_CHECKING:
    import pandas as pd

#: Leading bytes of binary files users give by mistake, and what they are.
_SIGNATURES: tuple[tuple[bytes, str], ...] = (
    (b"PK\x03\x04", "a zip archive (an .fmu or .ssp is one)"),
    (b"\x89PNG", "a PNG picture"),
    (b"%PDF", "a PDF document"),
    (b"PAR1", "a Parquet table"),
    (b"\x7fELF", "a program"),
    (b"\x1f\x8b", "a gzip archive"),
)


def _binary_kind(head: bytes) -> str | None:
    for magic, kind in _SIGNATURES:
        if head.startswith(magic):
            return kind
    return "a binary file" if b"\x00" in head else None


def read_text(path: Path, what: str, empty_ok: bool = True) -> str:
    """The text of ``path`` (UTF-8, a BOM allowed); UserError naming the file, what it is
    instead and the fix (also when it is empty, unless ``empty_ok``)."""
    path = Path(path)
    if path.is_dir():
        raise UserError(f"{what} {path} is a folder; give the file in it")
    if not path.is_file():
        raise UserError(f"{what} {path} does not exist")
    data = path.read_bytes()
    kind = _binary_kind(data[:4096])
    if kind is not None:
        raise UserError(f"{what} {path} is {kind}, not a text file; give the {what} itself")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise UserError(
            f"{what} {path} is not UTF-8: byte 0x{data[exc.start]:02x} on line {line} "
            "(Latin-1 or Windows-1252?); save it as UTF-8") from None
    if not empty_ok and not text.strip():
        raise UserError(f"{what} {path} is empty; it needs a header line and rows")
    return text


def read_csv(path: Path, what: str, **options: Any) -> pd.DataFrame:
    """``pandas.read_csv`` of a text file checked by :func:`read_text`; an empty file or one
    pandas cannot split into columns is a UserError naming it."""
    import pandas as pd

    text = read_text(path, what, empty_ok=False)
    try:
        return pd.read_csv(io.StringIO(text), **options)
    except (pd.errors.EmptyDataError, pd.errors.ParserError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise UserError(f"{what} {path} is not a readable CSV table ({first}); give "
                        "comma-separated columns with a header line") from None
