"""Sweep every MMX instruction form against the host CPU, or time pentsim's MMX ops.

    python -m tools.sweep_mmx [--cases N] [--seed S]     # one line per form, then a total
    python -m tools.sweep_mmx --bench                    # ns per call of each op

The sweep is the comparison that tests/oracle/test_mmx_oracle.py runs in CI, with 100,000
cases per form instead of 2,000; it exits with status 1 if any case differs. Run it from the
repository root as a module, because it imports the harness from tests/oracle/.

The benchmark exists because the interpreter calls one op per simulated MMX instruction and
the project targets 10**6 simulated instructions/s; it is a measurement, not a test.
"""

from __future__ import annotations

import argparse
import sys
import time
import timeit

import numpy as np

from pentsim.isa.mmx_ops import MMX_OPS, MMX_SHIFTS, MmxOp
from tests.oracle.jit import IS_X86_64, SKIP_REASON
from tests.oracle.mmx_host import FORMS, compare, inputs


def sweep(cases: int, seed: int) -> int:
    """Compare every form over `cases` cases; print a line per form; return the mismatches."""
    total = 0
    for form in FORMS:
        start = time.perf_counter()
        a, b = inputs(form, cases, seed)
        comparison = compare(form, a, b)
        total += len(comparison.mismatches)
        seconds = time.perf_counter() - start
        print(f"{form.text}: {len(comparison.mismatches)} mismatches  [{seconds:.2f} s]")
        if comparison.mismatches:
            print(comparison.report())
    print(f"total: {total} mismatches in {len(FORMS)} forms x {cases} cases")
    return total


def bench(seed: int) -> None:
    """Print the best-of-25 cost of one call of each op, over the CI test's operand mix (for
    shifts, counts 0..15: the in-range path that real code takes)."""
    forms = {form.text: form for form in FORMS}
    counts = np.random.default_rng(seed).integers(0, 16, size=1_000).tolist()

    def per_call(name: str, op: MmxOp, rounds: int = 5) -> float:
        a, b = inputs(forms[f"{name} mm0, mm1"], len(counts), seed)
        args = list(zip(a.tolist(), counts if name in MMX_SHIFTS else b.tolist(), strict=True))
        runs = timeit.repeat(lambda: [op(x, y) for x, y in args], number=rounds, repeat=25)
        return min(runs) / (rounds * len(args)) * 1e9

    def returns_dst(dst: int, src: int) -> int:
        return dst

    print(f"{'op':10s} {'ns/call':>8s}")
    baseline = per_call("pand", returns_dst)  # pand's inputs; any op's would do
    print(f"{'(call)':10s} {baseline:8.0f}   a function that returns dst")
    for name in sorted(MMX_OPS):
        print(f"{name:10s} {per_call(name, MMX_OPS[name]):8.0f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=100_000, help="cases per form")
    parser.add_argument("--seed", type=int, default=1, help="seed for the inputs")
    parser.add_argument("--bench", action="store_true", help="time the ops instead")
    args = parser.parse_args(argv)
    if args.bench:
        bench(args.seed)
        return 0
    if not IS_X86_64:
        print(SKIP_REASON, file=sys.stderr)
        return 2
    return 1 if sweep(args.cases, args.seed) else 0


if __name__ == "__main__":
    sys.exit(main())
