"""Sweep every integer instruction form against the host CPU, or time pentsim's ALU functions.

    python -m tools.sweep_int [--cases N] [--seed S]     # one line per form, then a total
    python -m tools.sweep_int --bench                    # ns per call, result and flags

The sweep is the comparison that tests/oracle/test_int_oracle.py runs in CI, with 100,000
cases per (form, size) instead of 2,000; it exits with status 1 if any case differs. Run it
from the repository root as a module, because it imports the harness from tests/oracle/.

The benchmark exists because the interpreter calls a result function per simulated
instruction, and a flags function whenever EFLAGS are read, against a project target of
10**6 simulated instructions/s. It is a measurement, not a test.
"""

from __future__ import annotations

import argparse
import sys
import time
import timeit
from collections.abc import Callable

from pentsim.isa import alu
from tests.oracle.int_host import SPECS, check_random
from tests.oracle.jit import IS_X86_64, SKIP_REASON


def sweep(cases: int, seed: int) -> int:
    """Compare every (form, size) over `cases` cases; print a line each; return the mismatches."""
    total = forms = 0
    for spec in SPECS.values():
        for size in spec.sizes:
            start = time.perf_counter()
            result = check_random(spec, size, cases, seed)
            total += result.failures
            forms += 1
            status = f"{result.failures} mismatches" if result.failures else "ok"
            elapsed = time.perf_counter() - start
            print(f"{spec.snippet(size)}: {status}  [{result.cases} cases, {elapsed:.2f} s]")
            for mismatch in result.examples:
                print(f"    {mismatch}")
    print(f"total: {total} mismatches in {forms} forms x {cases} cases (at least)")
    return total


A, B = 0x89ABCDEF, 0x12345679  # 32-bit operands that take the general path everywhere
# name, result function, its arguments, flags function (None: writes no flags), flags' (a, b)
_BENCH: list[tuple[str, Callable[..., object], tuple, Callable[..., int] | None, tuple]] = [
    ("add", alu.add, (A, B, 32), alu.flags_add, (A, B)),
    ("adc", alu.adc, (A, B, 32, 1), alu.flags_adc, (A, B)),
    ("sub", alu.sub, (A, B, 32), alu.flags_sub, (A, B)),
    ("sbb", alu.sbb, (A, B, 32, 1), alu.flags_sbb, (A, B)),
    ("and", alu.and_, (A, B, 32), alu.flags_logic, (A, B)),
    ("xor", alu.xor, (A, B, 32), alu.flags_logic, (A, B)),
    ("inc", alu.inc, (A, 32), alu.flags_inc, (A, 1)),
    ("dec", alu.dec, (A, 32), alu.flags_dec, (A, 1)),
    ("neg", alu.neg, (A, 32), alu.flags_neg, (A, 0)),
    ("not", alu.not_, (A, 32), None, ()),
    ("shl", alu.shl, (A, 5, 32), alu.flags_shl, (A, 5)),
    ("shr", alu.shr, (A, 5, 32), alu.flags_shr, (A, 5)),
    ("sar", alu.sar, (A, 5, 32), alu.flags_sar, (A, 5)),
    ("rol", alu.rol, (A, 5, 32), alu.flags_rol, (A, 5)),
    ("ror", alu.ror, (A, 5, 32), alu.flags_ror, (A, 5)),
    ("rcl", alu.rcl, (A, 5, 32, 1), alu.flags_rcl, (A, 5)),
    ("rcr", alu.rcr, (A, 5, 32, 1), alu.flags_rcr, (A, 5)),
    ("shld", alu.shld, (A, B, 5, 32), alu.flags_shld, (A, 5)),
    ("shrd", alu.shrd, (A, B, 5, 32), alu.flags_shrd, (A, 5)),
    ("mul", alu.mul, (A, B, 32), alu.flags_mul, (A, B)),
    ("imul_wide", alu.imul_wide, (A, B, 32), alu.flags_imul_wide, (A, B)),
    ("imul", alu.imul, (A, B, 32), alu.flags_imul, (A, B)),
    ("div", alu.div, (A, B, 32), None, ()),
    ("idiv", alu.idiv, (0x0123_4567_89AB_CDEF, B, 32), None, ()),
    ("cdq", alu.cdq, (A,), None, ()),
    ("movsx", alu.movsx, (0x80, 8, 32), None, ()),
    ("condition", alu.condition, ("g", 0x880), None, ()),
    ("cond. test", alu.CONDITION_TESTS[alu.CONDITION_CODES["g"]], (0x880,), None, ()),
]


def _ns(fn: Callable[..., object], args: tuple) -> float:
    """Best-of-5 ns per call of fn(*args), call overhead included (the interpreter pays it)."""
    timer = timeit.Timer(f"fn({', '.join(map(repr, args))})", globals={"fn": fn})
    number, _ = timer.autorange()
    return min(timer.repeat(5, number)) / number * 1e9


def bench() -> None:
    print(f"{'op':<12}{'result':>8}{'flags':>8}   ns per call, 32-bit operands")
    for name, result, args, flags, ab in _BENCH:
        line = f"{name:<12}{_ns(result, args):8.0f}"
        if flags is not None:
            cf = args[-1] if result in (alu.adc, alu.sbb, alu.rcl, alu.rcr) else 0
            line += f"{_ns(flags, (*ab, result(*args), 32, cf)):8.0f}"
        print(line)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=100_000, help="cases per (form, size)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--bench", action="store_true", help="time the ALU functions instead")
    args = parser.parse_args(argv)
    if args.bench:
        bench()
        return 0
    if not IS_X86_64:
        print(SKIP_REASON, file=sys.stderr)
        return 2
    return 1 if sweep(args.cases, args.seed) else 0


if __name__ == "__main__":
    sys.exit(main())
