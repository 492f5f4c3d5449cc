"""Sweep every instruction form through pentsim's interpreter against the host CPU.

    python -m tools.sweep_interp [--cases N] [--seed S] [--family mmx|int|int32|string|x87 ...]

These are the comparisons that tests/oracle/test_interp_{mmx,int,int32,string,x87}.py run
in CI, with N cases per form (default 100,000) instead of 1,500 or 2,000: for MMX, the
values loop and the aliasing check; for integers, one call per case (in 64-bit code, and
in 32-bit code for the forms 64-bit mode lacks and the string instructions); for x87, one
loop with FLDCW per case.
The sweep prints a line per form, the first mismatches of any form that has some, and a
total, and exits with status 1 if any case differs. Run it from the repository root as a
module, because it imports the harness from tests/oracle/.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Iterator

from tests.oracle import int32_forms, string_forms
from tests.oracle import interp_harness as interp
from tests.oracle.jit import IS_X86_64, SKIP_REASON
from tests.oracle.mmx_host import FORMS as MMX_FORMS
from tests.oracle.mmx_host import inputs as mmx_inputs

Check = tuple[str, Callable[[], interp.Comparison]]  # a label, and the comparison to run


def _mmx(cases: int, seed: int) -> Iterator[Check]:
    for form in MMX_FORMS:
        yield "values", lambda form=form: interp.mmx_values(form, *mmx_inputs(form, cases, seed))
        yield "aliasing", lambda form=form: interp.mmx_aliasing(form, cases, seed)


def _int(cases: int, seed: int) -> Iterator[Check]:
    for form in interp.INT_FORMS:
        yield "int", lambda form=form: interp.int_compare(form, form.inputs(cases, seed))


def _int32(cases: int, seed: int) -> Iterator[Check]:
    for form in int32_forms.FORMS:
        yield "int32", lambda form=form: int32_forms.check(form, cases, seed)


def _string(cases: int, seed: int) -> Iterator[Check]:
    for op, suffix, prefix in string_forms.FORMS:
        yield "string", lambda f=(op, suffix, prefix): string_forms.check(*f, cases, seed)


def _x87(cases: int, seed: int) -> Iterator[Check]:
    for form in interp.X87_FORMS:
        yield form.name, lambda form=form: interp.x87_compare(form, cases, seed)


FAMILIES = {"mmx": _mmx, "int": _int, "int32": _int32, "string": _string, "x87": _x87}


def sweep(cases: int, seed: int, families: list[str]) -> int:
    """Run every check of the chosen families; print a line each; return the mismatches."""
    total = checks = 0
    for family in families:
        for label, check in FAMILIES[family](cases, seed):
            start = time.perf_counter()
            comparison = check()
            elapsed = time.perf_counter() - start
            total += comparison.failures
            checks += 1
            status = f"{comparison.failures} mismatches" if comparison.failures else "ok"
            print(f"{family} {label}: {comparison.text}: {status}  "
                  f"[{comparison.cases} cases, {elapsed:.2f} s]", flush=True)
            if comparison.failures:
                print(comparison.report(), flush=True)
    print(f"total: {total} mismatches in {checks} checks x {cases} cases (at least)")
    return total


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=100_000, help="cases per form")
    parser.add_argument("--seed", type=int, default=1, help="seed for the inputs")
    parser.add_argument("--family", action="append", choices=list(FAMILIES), default=[],
                        help="sweep only this family (repeatable; default: all)")
    args = parser.parse_args(argv)
    if not IS_X86_64:
        print(SKIP_REASON, file=sys.stderr)
        return 2
    return 1 if sweep(args.cases, args.seed, args.family or list(FAMILIES)) else 0


if __name__ == "__main__":
    sys.exit(main())
