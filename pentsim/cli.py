"""The `pentsim` command: a thin layer over the API that turns user mistakes into messages.

Every subcommand calls library functions and prints what they return. An error that is the
user's to fix (a bad listing, a missing file, a fault in their program) is a `PentsimError`:
it is printed as `file:line:col: error: …` with the line and a caret, and the exit status
is 2. Only a bug in pentsim itself may show a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from pentsim.masm import assemble
from pentsim.masm.errors import PentsimError
from pentsim.masm.listing import listing, to_json, to_source

EXIT_USER_ERROR = 2


def _parse(args: argparse.Namespace) -> int:
    for path in args.files:
        program = assemble(path)
        if args.json:
            print(json.dumps(to_json(program), indent=2))
        elif args.source:
            sys.stdout.write(to_source(program))
        else:
            sys.stdout.write(listing(program))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pentsim",
        description="A cycle-approximate Pentium MMX (P55C) simulator for MASM listings.",
        epilog="Run 'pentsim COMMAND --help' for the options of one command.",
    )
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    p = commands.add_parser(
        "parse", help="assemble a listing and print addresses, encodings and sizes",
        description="Parse and lay out MASM listings (following INCLUDEs) and print each "
                    "instruction and data item with its address, bytes and size beside the "
                    "source line it came from.")
    p.add_argument("files", nargs="+", metavar="FILE", help="MASM listing(s) to assemble")
    shown = p.add_mutually_exclusive_group()
    shown.add_argument("--json", action="store_true", help="print the program as JSON")
    shown.add_argument("--source", action="store_true",
                       help="print normalised MASM source that assembles to the same bytes")
    p.set_defaults(handler=_parse)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except PentsimError as e:
        print(e.render() if hasattr(e, "render") else f"error: {e}", file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # `pentsim parse … | head`
        return 0


if __name__ == "__main__":
    sys.exit(main())
