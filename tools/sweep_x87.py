"""Sweep every x87 op of pentsim.isa.f80 against the host CPU.

    python -m tools.sweep_x87 [--cases N] [--seed S] [--op NAME ...]

The sweep is the comparison that tests/oracle/test_x87_oracle.py runs in CI, with N cases
per op (default 100,000) instead of 2,000 per control word: each op's N cases are split
evenly over the 16 control words of `x87_host.CONTROL_WORDS`, one native call each (FLDPI,
which has no operands, runs once per control word). It prints a line per op and the total,
and exits with status 1 if any case differs. Run it from the repository root as a module,
because it imports the harness from tests/oracle/.
"""

from __future__ import annotations

import argparse
import sys
import time

from tests.oracle.jit import IS_X86_64, SKIP_REASON
from tests.oracle.x87_host import CASES, CONTROL_WORDS, mismatches


def sweep(cases: int, seed: int, ops: list[str]) -> int:
    """Compare the chosen ops over `cases` cases each; print a line per op; return the total."""
    per_cw = max(1, cases // len(CONTROL_WORDS))
    total = 0
    for case in CASES:
        if ops and case.op not in ops:
            continue
        start = time.perf_counter()
        found = [line for cw in CONTROL_WORDS for line in mismatches(case, cw, per_cw, seed)]
        total += len(found)
        print(f"{case.op}: {len(found)} mismatches  [{time.perf_counter() - start:.2f} s]")
        for line in found[:10]:
            print(f"    {line}")
    print(f"total: {total} mismatches, {per_cw} cases x {len(CONTROL_WORDS)} control words per op")
    return total


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=100_000, help="cases per op")
    parser.add_argument("--seed", type=int, default=1, help="seed for the inputs")
    parser.add_argument(
        "--op",
        action="append",
        default=[],
        choices=[case.op for case in CASES],
        help="sweep only this op (repeatable)",
    )
    args = parser.parse_args(argv)
    if not IS_X86_64:
        print(SKIP_REASON, file=sys.stderr)
        return 2
    return 1 if sweep(args.cases, args.seed, args.op) else 0


if __name__ == "__main__":
    sys.exit(main())
