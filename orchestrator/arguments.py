"""The argument types of every ``mscosim`` sub-command, in one place.

Each type checks a flag's text when argparse reads it, before any work, and a refused value
exits with status 2 and a message naming the flag, what is wrong and an example that works.
:func:`audit` walks a parser and refuses an argument that reads a number, a path or an address
with anything but these types, so a new command cannot skip them (``build_parser`` calls it).
"""

from __future__ import annotations

import argparse
import math
import re
import socket
from collections.abc import Callable
from pathlib import Path

from orchestrator.errors import UserError
from orchestrator.exports.output_paths import folder_problem

ArgType = Callable[[str], object]

#: Every type made here carries this attribute; :func:`audit` looks for it.
_MARK = "_mscosim_argument_type"


def _typed(parse: Callable[[str], object], kind: str) -> Callable[[str], object]:
    setattr(parse, _MARK, kind)
    return parse


def seconds(flag: str, example: str) -> ArgType:
    """A finite number of seconds > 0."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and value > 0.0):
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a finite number of seconds > 0; e.g. {flag} {example}")
        return value

    return _typed(parse, "seconds")


def count(flag: str, example: str, minimum: int = 1) -> ArgType:
    """A whole number >= ``minimum`` (workers, trials, seeds with minimum 0)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = minimum - 1
        if value < minimum:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a whole number >= {minimum}; e.g. {flag} {example}")
        return value

    return _typed(parse, "count")


WORKERS = count("--workers", "2")

#: How long a scheduler may take to accept a connection before it is called unreachable (s).
SCHEDULER_CONNECT_S = 5.0
_ADDRESS = re.compile(r"^(?:(?P<scheme>tcp|tls)://)?(?P<host>\[[0-9a-fA-F:]+\]|[\w.-]+)"
                      r":(?P<port>\d{1,5})/?$")


def scheduler(text: str) -> str:
    """A Dask scheduler address, ``tcp://HOST:PORT`` or ``HOST:PORT``, that accepts a
    connection: a refused one is reported at once, not after Dask's 20 s of retries."""
    m = _ADDRESS.match(text.strip())
    if not m or not 0 < int(m["port"]) < 65536:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a scheduler address; give tcp://HOST:PORT, e.g. --scheduler "
            "tcp://127.0.0.1:8786 (or leave the flag out for a local cluster)")
    host, port = m["host"].strip("[]"), int(m["port"])
    try:
        socket.create_connection((host, port), timeout=SCHEDULER_CONNECT_S).close()
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise argparse.ArgumentTypeError(
            f"no Dask scheduler answers at {text} ({reason}); start one (`dask scheduler`) "
            "or leave --scheduler out for a local cluster") from None
    return f"{m['scheme'] or 'tcp'}://{m['host']}:{port}"


_typed(scheduler, "scheduler")


def out_dir(flag: str) -> ArgType:
    """A folder to write into: not a file, not under a file (the write probe comes before the
    work, in :func:`orchestrator.exports.output_paths.check_output_dir`)."""

    def parse(text: str) -> Path:
        problem = folder_problem(Path(text))
        if problem:
            raise argparse.ArgumentTypeError(
                f"{text} {problem}; give a folder path (it is created if missing)")
        return Path(text)

    return _typed(parse, "out_dir")


def out_file(flag: str, suffix: str) -> ArgType:
    """A file to write, ending in ``suffix``: not a folder, not under a file."""

    def parse(text: str) -> Path:
        path = Path(text)
        if path.is_dir():
            raise argparse.ArgumentTypeError(
                f"{text} is a folder; give a file name, e.g. {flag} {path / ('system' + suffix)}")
        if path.suffix.lower() != suffix:
            raise argparse.ArgumentTypeError(
                f"{text} does not end in {suffix}; e.g. {flag} {path.with_suffix(suffix).name}")
        problem = folder_problem(path.parent)
        if problem:
            raise argparse.ArgumentTypeError(
                f"{text}: its folder {path.parent} {problem}; give a path in a folder")
        return path

    return _typed(parse, "out_file")


def input_file(what: str, suffixes: tuple[str, ...] = ()) -> ArgType:
    """An existing file (not a folder), ending in one of ``suffixes`` when given."""

    def parse(text: str) -> Path:
        path = Path(text)
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"{text} is a folder; give the {what} file in it")
        if not path.is_file():
            raise argparse.ArgumentTypeError(f"{what} {text} does not exist")
        if suffixes and path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(
                f"{text} is not a {what} (expected a {' or '.join(suffixes)} file)")
        return path

    return _typed(parse, "input_file")


def input_dir(what: str) -> ArgType:
    """An existing folder."""

    def parse(text: str) -> Path:
        path = Path(text)
        if path.is_file():
            raise argparse.ArgumentTypeError(f"{text} is a file; give the {what} folder")
        if not path.is_dir():
            raise argparse.ArgumentTypeError(f"{what} folder {text} does not exist")
        return path

    return _typed(parse, "input_dir")


SCENARIO = input_file("scenario", (".toml",))
RUNNABLE = input_file("scenario", (".toml", ".ssp"))


def fmu(role: str) -> ArgType:
    """An FMU of ``role``: a path, or a bare name looked up in the FMU folder (resolved and
    checked against the role's ports by :func:`resolve_role_fmu` before the work)."""

    def parse(text: str) -> str:
        if not text.lower().endswith(".fmu"):
            raise argparse.ArgumentTypeError(
                f"{text} is not an FMU file name; give NAME.fmu (in fmus/) or its path")
        if Path(text).is_dir():
            raise argparse.ArgumentTypeError(f"{text} is a folder; give the .fmu file")
        return text

    return _typed(parse, f"fmu:{role}")


def resolve_role_fmu(name: str, role: str, fmu_dir: Path, flag: str,
                     base_dir: Path | None = None) -> Path:
    """The FMU file ``name`` (a path, or a bare name in ``fmu_dir``) checked against the port
    contract of ``role``; a UserError naming ``flag`` otherwise."""
    from orchestrator.cosim.fmu_files import resolve_fmu
    from orchestrator.cosim.port_check import check_fmu

    path = resolve_fmu(name, fmu_dir, base_dir).resolve()
    report = check_fmu(path, role)
    if not report.ok:
        shown = "; ".join(report.problems[:3])
        more = f" and {len(report.problems) - 3} more" if len(report.problems) > 3 else ""
        raise UserError(f"{flag} {name} is not a {role} FMU ({shown}{more}); give a {role} FMU "
                        f"(`mscosim check-fmu {name} --role {role}` lists what it lacks)")
    return path


#: Destinations whose values must come through a type of this module.
_CHECKED_DESTS = {"duration", "step", "steps", "workers", "trials", "seed", "scheduler", "out",
                  "fmus", "passenger", "sickness", "driver", "controller", "scenario",
                  "scenarios", "sweep", "dir", "csv", "fmu"}


def audit(parser: argparse.ArgumentParser) -> None:
    """Raise TypeError for an argument that reads a number, a path or an address without a
    type of this module (a plain ``float``, ``int`` or none)."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                audit(sub)
            continue
        if action.type in (float, int) or (
                action.dest in _CHECKED_DESTS and action.nargs != 0
                and not hasattr(action.type, _MARK) and action.choices is None):
            raise TypeError(f"{parser.prog}: argument {action.dest} must use a type of "
                            "orchestrator.arguments")


# -- the flags several commands share, registered alike -----------------------------------
def add_fmus(p: argparse.ArgumentParser) -> None:
    p.add_argument("--fmus", type=out_dir("--fmus"),
                   help="folder of the FMUs (default: fmus/, built when stale)")


def add_out(p: argparse.ArgumentParser, default: str, what: str) -> None:
    """--out, a folder; ``default`` is a path, or words saying how it is named."""
    is_path = "<" not in default
    p.add_argument("--out", type=out_dir("--out"), default=Path(default) if is_path else None,
                   help=f"{what} (default {default})")


def add_report(p: argparse.ArgumentParser) -> None:
    p.add_argument("--report", action="store_true", help="also write report.html, an "
                   "interactive page of the results that opens from disk (docs/reports.md)")


def add_duration(p: argparse.ArgumentParser, what: str, default: float | None = None) -> None:
    p.add_argument("--duration", type=seconds("--duration", "600"), default=default,
                   help=what + (f" (s, default {default:g})" if default else " (s)"))


def add_step(p: argparse.ArgumentParser, what: str = "override the communication step") -> None:
    p.add_argument("--step", type=seconds("--step", "0.05"), help=f"{what} (s)")


def add_engine(p: argparse.ArgumentParser, workers_help: str) -> None:
    """--workers and --scheduler of the commands that run on the Dask engine."""
    p.add_argument("--workers", type=WORKERS, help=workers_help)
    p.add_argument("--scheduler", type=scheduler, help="address of a running Dask scheduler, "
                   "e.g. tcp://HOST:8786 (default: a local cluster)")


def fmu_dir_of(args: argparse.Namespace) -> Path:
    """The FMU folder a command was given (``--fmus``), else the default build folder."""
    from orchestrator.build import fmu_build

    return Path(args.fmus) if getattr(args, "fmus", None) else fmu_build.default_fmu_dir()
