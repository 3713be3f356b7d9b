"""Command line: ``hfcoupled run | check | schema``. It only parses and calls the Python API.

Exit status: 0 success, 1 the simulation failed, 2 bad input (case, --set, output directory).
Under ``mpiexec`` every rank runs this; only rank 0 prints.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mpi4py import MPI

from . import __version__, config
from .io import OutputError


class _Parser(argparse.ArgumentParser):
    def _print_message(self, message, file=None):  # --version, --help: rank 0 only
        if MPI.COMM_WORLD.rank == 0:
            super()._print_message(message, file)

    def error(self, message):  # argparse prints from every rank otherwise
        if MPI.COMM_WORLD.rank == 0:
            self.print_usage(sys.stderr)
            print(f"hfcoupled: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hfcoupled", description="Hydraulic fracturing in poroelastic rock "
                     "(FEniCSx). See docs/case-format.md for the case-file keys.")
    parser.add_argument("--version", action="version", version=f"hfcoupled {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = commands.add_parser("run", help="run a case file")
    run.add_argument("case", type=Path, help="TOML case file")
    run.add_argument("-o", "--output", type=Path,
                     help="output directory (default: out/<case file name>)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="override a case key (TOML value), e.g. --set time.dt=10")
    run.add_argument("--overwrite", action="store_true", help="replace an existing output dir")
    run.add_argument("--restart", action="store_true",
                     help="continue the run in the output directory from its checkpoint (an "
                     "unfinished run's, or a finished one's to a later time.end)")
    run.add_argument("--quiet", action="store_true", help="no progress lines")
    check = commands.add_parser("check", help="validate a case and print it resolved")
    check.add_argument("case", type=Path)
    check.add_argument("--set", dest="overrides", action="append", default=[],
                       metavar="KEY=VALUE")
    schema = commands.add_parser("schema", help="list every case key")
    schema.add_argument("--markdown", action="store_true", help="as docs/case-format.md")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    rank0 = MPI.COMM_WORLD.rank == 0
    try:
        if args.command == "schema":
            if rank0:
                print(config.schema_markdown() if args.markdown else "\n".join(
                    f"{k.name}  [{k.unit}]  default {k.default if not k.derived else 'derived'}"
                    f"  allowed {k.allowed}" for k in config.SCHEMA.values()),
                    end="" if args.markdown else "\n")  # the markdown ends with its newline
            return 0
        case = config.load(args.case, args.overrides)
        if args.command == "check":
            if rank0:
                print(f"# {args.case}: valid\n{case.describe()}")
            return 0
        from .simulation import SimulationError, run

        output = args.output or Path("out") / args.case.stem
        if args.restart and args.overwrite:
            raise config.CaseError("--restart continues the output directory's run: it cannot "
                                   "be combined with --overwrite")
        try:
            result = run(case, output_dir=output, overwrite=args.overwrite, quiet=args.quiet,
                         restart=args.restart)
        except SimulationError as error:
            if rank0:
                print(f"hfcoupled: simulation failed: {error}", file=sys.stderr)
            return 1
        if rank0 and not args.quiet:
            print(f"results in {result.output_dir}")
        passed = result.summary.get("verification", {}).get("passed", True)
        return 0 if passed else 1
    except (config.CaseError, OutputError) as error:
        if rank0:
            print(f"hfcoupled: error: {error}", file=sys.stderr)
        return 2


def entry_point() -> None:
    sys.exit(main())


if __name__ == "__main__":
    entry_point()
