"""Sweep every x87 op of pentsim.isa.f80 against the host CPU, and the transcendentals
against the decimal reference, measuring how far the host's microcode is from them.

    python -m tools.sweep_x87 [--cases N] [--seed S] [--op NAME ...]

The sweep is the comparison that tests/oracle/test_x87_oracle.py runs in CI, with N cases
per op (default 100,000) instead of 2,000 per control word: each op's N cases are split
evenly over the 16 control words of `x87_host.CONTROL_WORDS`, one native call each (the
constants, which have no operands, run once per control word).

The transcendentals (FSIN … FYL2XP1) are defined as the exactly rounded result, which the
host does not compute, so for them the sweep runs tests/isa/test_f80_transcendental.py's
comparison with N cases per form (f80 against tests/isa/decimal_reference.py, every RC in
turn; a mismatch fails the sweep), and then measures the host on the same operands: the
share of results equal to f80's bit for bit (value; value and status flags) and the
largest difference in units in the last place. Those numbers are in f80's docstring.

It prints a line per op and the total, and exits with status 1 if any case differs where
it must not. Run it from the repository root as a module, because it imports the harness
from tests/.
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from fractions import Fraction

from pentsim.isa import f80
from tests.isa import transcendental_forms as forms
from tests.isa.decimal_reference import value_of
from tests.oracle import x87_host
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


def sweep_transcendentals(cases: int, seed: int, ops: list[str]) -> int:
    """f80 against the decimal reference, then the host against f80; returns the mismatches."""
    total = 0
    for form in forms.FORMS:
        if ops and form.name not in ops:
            continue
        start = time.perf_counter()
        found = forms.mismatches(form, cases, seed)
        total += len(found)
        print(f"{form.name}: {len(found)} mismatches against the decimal reference  "
              f"[{time.perf_counter() - start:.1f} s]")
        for line in found[:10]:
            print(f"    {line}")
        rng = random.Random(f"{seed}:{form.name}")
        for label, operands in (("plain random operands", form.plain_operands(rng, cases)),
                                ("the sweep's operands", form.operands(rng, cases))):
            equal, with_flags, worst, results = measure_host(form, operands)
            print(f"    host on {label}: {100 * equal / results:.2f}% of results bit-equal "
                  f"({100 * with_flags / results:.2f}% with the status flags), at most "
                  f"{worst:.3g} ulp apart")
    print(f"total: {total} mismatches against the decimal reference, {cases} cases per form")
    return total


def measure_host(form: forms.TranscendentalForm, operands: forms.Operands
                 ) -> tuple[int, int, int, int]:
    """`operands` on the host, RC in turn: (results bit-equal to f80's, equal with the
    status flags too, the largest distance in ulps, results)."""
    cws = [forms.cw_of(i % 4) for i in range(len(operands))]
    columns = list(zip(*operands))
    host, status = x87_host.run(form.name, cws, *columns)
    equal = with_flags = worst = results = 0
    flags_compared = forms.ROUNDING & ~f80.C2
    for args, cw, packed, sw in zip(operands, cws, host, status, strict=True):
        ours, flags = form.model(*args, cw)
        theirs = [packed & (1 << 80) - 1, packed >> 80][: len(ours)]
        same_flags = not (flags ^ sw) & flags_compared
        for k in form.computed:
            mine, other = ours[k], theirs[k]
            results += 1
            if mine == other:
                equal += 1
                with_flags += same_flags
            else:
                worst = max(worst, ulps_apart(mine, other))
    return equal, with_flags, worst, results


def ulps_apart(a: int, b: int) -> int:
    """|a - b| in units in the last place of a (both finite)."""
    top = (a >> 64 & 0x7FFF) - 16383 if a >> 64 & 0x7FFF else -16382
    ulp = Fraction(2) ** (top - 63)
    return round(abs(value_of(a) - value_of(b)) / ulp)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=100_000, help="cases per op")
    parser.add_argument("--seed", type=int, default=1, help="seed for the inputs")
    parser.add_argument(
        "--op",
        action="append",
        default=[],
        choices=[case.op for case in CASES] + [form.name for form in forms.FORMS],
        help="sweep only this op (repeatable)",
    )
    args = parser.parse_args(argv)
    if not IS_X86_64:
        print(SKIP_REASON, file=sys.stderr)
        return 2
    exact_ops = [op for op in args.op if op in {case.op for case in CASES}]
    transcendental_ops = [op for op in args.op if op not in exact_ops]
    failures = 0
    if exact_ops or not args.op:
        failures += sweep(args.cases, args.seed, exact_ops)
    if transcendental_ops or not args.op:
        failures += sweep_transcendentals(args.cases, args.seed, transcendental_ops)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
