"""The ``mscosim`` command line."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from .errors import SimulationError, UserError


def _cmd_build(args: argparse.Namespace) -> int:
    from . import fmu_build

    out = Path(args.out) if args.out else fmu_build.default_fmu_dir()
    for path in fmu_build.build_all(out, only_stale=args.if_stale):
        print(f"built {path}")
    from fmpy.validation import validate_fmu

    for spec in fmu_build.FMUS:
        problems = validate_fmu(str(out / spec.filename))
        status = "valid" if not problems else "INVALID: " + "; ".join(problems)
        print(f"{spec.filename}: {status}")
        if problems:
            return 1
    return 0


def _cmd_msi(args: argparse.Namespace) -> int:
    from . import fmu_build, head_motion, plots

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    df = head_motion.read_head_motion(Path(args.csv))
    fmu_dir = fmu_build.ensure_fmus(Path(args.fmus) if args.fmus else None, ["SVC"])
    try:
        result = head_motion.msi_from_head_motion(df, fmu_dir / "SVC.fmu")
    except SimulationError as exc:
        if exc.partial is not None and len(exc.partial):
            exc.partial.to_csv(out / "msi_partial.csv", index=False)
            saved = out / "msi_partial.csv"
            raise SimulationError(f"{exc} Rows computed so far: {saved}") from None
        raise
    result.to_csv(out / "msi.csv", index=False)
    summary = head_motion.msi_milestones(result["time"].to_numpy(), result["msi"].to_numpy())
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    plots.plot_panels(result, plots.MSI_PANELS, out / "msi.png", title=Path(args.csv).name)
    for key, value in summary.items():
        print(f"{key}: {value:.3f} %")
    print(f"wrote {out / 'msi.csv'}, {out / 'summary.json'}, {out / 'msi.png'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mscosim",
        description="Motion-sickness prediction by FMI co-simulation "
        "(vehicle -> passenger -> SVC).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("build", help="build every FMU into fmus/ and validate it")
    p.add_argument("--out", help="output folder (default: fmus/ of the checkout)")
    p.add_argument("--if-stale", action="store_true", help="build only missing or stale FMUs")
    p.set_defaults(func=_cmd_build)

    p = sub.add_parser("msi", help="MSI from a recorded head-motion CSV")
    p.add_argument("csv", help="CSV with time, f_x, f_y, f_z, omega_x, omega_y, omega_z (SI)")
    p.add_argument("--out", default="out/msi", help="output folder (default out/msi)")
    p.add_argument("--fmus", help="folder of the FMUs (default: fmus/, built when stale)")
    p.set_defaults(func=_cmd_msi)

    for register in _EXTRA_COMMANDS:
        register(sub)
    return parser


#: Functions that add more sub-commands (kept in the modules that implement them).
_EXTRA_COMMANDS: list[Callable[[argparse._SubParsersAction], None]] = []


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        print(f"mscosim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("mscosim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
