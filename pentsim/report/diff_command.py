"""`pentsim diff A.asm B.asm`: two listings' cycle reports side by side (`report/diff.py`)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from pentsim.inputs import add_cpu_argument, add_input_arguments, workload_from_args
from pentsim.masm.errors import PentsimError
from pentsim.report.diff import assemble_pair, diff_json, diff_listings, diff_text
from pentsim.report.html import diff_page
from pentsim.report.report import timed_report
from pentsim.timing import MODELS, Options


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register `diff` on the `pentsim` command's subparsers."""
    p = subparsers.add_parser(
        "diff", help="compare two listings' cycle reports: clocks, pairing, stalls, pairs",
        description="Run two listings with the same entry and inputs, time both, and show "
                    "their reports side by side: per region the clocks, instructions, "
                    "pairing and CPI of each, the stall clocks by reason, and the pairs one "
                    "made and the other did not, each with the reason the other gave. "
                    "Instructions are matched by the '; moved from line N' marks that "
                    "pentsim schedule writes, then by file, line and text, then by text.")
    p.add_argument("a", metavar="A.asm", help="the reference listing")
    p.add_argument("b", metavar="B.asm", help="the listing to compare with it")
    add_input_arguments(p)
    p.add_argument("--warm", action="store_true", help="compare second calls")
    add_cpu_argument(p)
    p.add_argument("--model", choices=sorted(MODELS), default="full",
                   help="timing model (default full)")
    p.add_argument("--json", action="store_true", help="print the pentsim.diff/1 JSON")
    p.add_argument("--html", metavar="OUT.html",
                   help="write the two timelines aligned clock by clock, with the pairs gained "
                        "and lost marked, as one self-contained page (instead of the text)")
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    if args.html:
        return _html(args)
    diff = diff_listings(args.a, args.b, workload_from_args(args), Options(cpu=args.cpu),
                         args.warm, args.model)
    print(json.dumps(diff_json(diff), indent=2) if args.json else diff_text(diff))
    return 0


def _html(args: argparse.Namespace) -> int:
    """Time both listings as `pentsim report --html` would and write the diff page."""
    work = workload_from_args(args)
    options = Options(cpu=args.cpu)
    a, b = (timed_report(program, work.entry, args.model, options, args.warm, work.regs,
                         work.memory, work.args, work.max_steps)
            for program in assemble_pair(args.a, args.b, work.entry))
    out = Path(args.html)
    try:
        out.write_text(diff_page(a, b), encoding="utf-8")
    except OSError as e:
        raise PentsimError(f"cannot write {out}: {e.strerror}") from None
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} KB): open it in a browser")
    return 0
