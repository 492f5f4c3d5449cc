"""Time a render's scanlines on the P55C model: every one, or every K-th and extrapolate.

Why sample: running a render's asm costs about 0.6 µs per simulated instruction, recording
its Trace about 0.7 µs more, and the full P55C model about 3 µs more unmemoized (a fraction
of that memoized, `pentsim.timing.memo`), so timing a long render costs several times what
drawing it does. (`--error E`, `pentsim.render.accuracy`, chooses the scanlines for an
asked accuracy instead of a fixed K, and traces only those.) A texture's scanlines cost
nearly the same (the same loops over the same tables; only the lattice cells and, with a
Z-buffer, the end pixels differ), so timing every K-th scanline and scaling up gives nearly
the same total for 1/K of the model's time.

What the model remembers between scanlines matters: timed alone, every K-th scanline finds
the data cache holding the table lines of a scanline K rows back, not those of the row just
above (its neighbour in v, which reads nearly the same perm, gradTable and colour entries),
and the estimate comes out high, by 6% at K = 8 and 11% at K = 16 on a 32x64 marble. So the
unsampled scanlines still run with a Trace and their memory accesses are replayed into the
sampling model's L1 data cache in order (about 0.2 µs per instruction: "functional warming").
The model's D-cache state depends only on that order, so each timed scanline starts with
exactly the data cache the every-scanline timing has there; the code (4.7 KB) stays in the
code cache after the first scanline. The error left is the sample's own (a few rows that
cross a lattice cell cost more); see tests/render/test_sampling.py and docs/tradeoffs.md.

The estimator (`extrapolate`): the first scanline is always timed and counted once: it pays
for the cold start (empty caches and BTB, as `pentsim report` times a first call), which
no later scanline pays again. Scanlines K, 2K, ... give the clocks per instruction of the
rest, which multiply the instructions of every later scanline (known exactly: every
scanline runs). With K = 1 every scanline is timed and the estimate is the measurement.

Its error is measured by timing every scanline with a second model as well (`check`), which
costs the full timing the sample was meant to save; `pentsim render --sample K` does that
for renders up to `AUTO_CHECK_PIXELS` pixels, or when asked with `--check-sample`.

Only the pass calls are timed (what the article's clock counts cover); the harness's extra
SIMD_Octave calls for lighting effect #2 run but are not timed.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from itertools import chain
from typing import TextIO

from pentsim.charts.simulator import Config, Measurement, ScanlineCost
from pentsim.exec import Machine, Trace
from pentsim.kernels.harness import KernelMachine, RenderResult
from pentsim.kernels.scene import MAX_SIZE, Scene, Span
from pentsim.masm import Program
from pentsim.masm.errors import PentsimError
from pentsim.timing import Options, make_model

MODEL = "full"
AUTO_CHECK_PIXELS = 128 * 128  # measure the error without being asked up to this size


@dataclass
class RowTiming:
    """One scanline's pass calls: what ran, how long it took, and what each model said.

    `clocks[k]` is the clocks of the model that times every k-th scanline (k = 1: every
    one), present for the rows that model timed; `model_s[k]` its wall time on this row
    (timing it, or warming its data cache). `run_s` is the wall time of running the row's
    pass calls with a Trace.
    """

    y: int
    pixels: int
    instructions: int = 0
    run_s: float = 0.0
    clocks: dict[int, int] = field(default_factory=dict)
    model_s: dict[int, float] = field(default_factory=dict)


def extrapolate(rows: Sequence[RowTiming], k: int,
                clocks: Callable[[RowTiming], int] | None = None) -> int:
    """The total clocks estimated from every k-th row (see the module docstring).

    `clocks(row)` gives a sampled row's clocks (default: `row.clocks[k]`). The first row
    counts once; the later sampled rows' clocks per instruction scale the instructions of
    all later rows. Exact arithmetic, rounded once, so k = 1 returns the measured sum.
    """
    if not rows:
        return 0
    get = clocks or (lambda r: r.clocks[k])
    first, rest = rows[0], rows[1:]
    timed = [r for r in rest if r.y % k == 0]
    timed_instr = sum(r.instructions for r in timed)
    all_instr = sum(r.instructions for r in rest)
    if timed_instr:
        rate = Fraction(sum(get(r) for r in timed), timed_instr)
    elif first.instructions:  # only the first (cold) row was timed: its rate for all
        rate = Fraction(get(first), first.instructions)
    else:
        rate = Fraction(0)
    return get(first) + round(rate * all_instr)


@dataclass(frozen=True)
class Estimate:
    """Rate-K timing of one render: the extrapolated clocks, and the measured ones."""

    k: int
    rows: int
    timed_rows: int
    pixels: int
    instructions: int
    timed_instructions: int
    clocks: int  # estimated (the measurement itself when k = 1)
    measured: int | None  # every scanline timed; None when not checked
    model_s: float  # wall time of this rate's model: timing its rows, warming on the others
    run_s: float  # wall time of this rate's way: every row's traced run, plus model_s

    @property
    def clocks_per_pixel(self) -> float:
        return self.clocks / self.pixels if self.pixels else 0.0

    @property
    def error(self) -> float | None:
        """(estimate - measured) / measured, or None when not measured."""
        if self.measured is None:
            return None
        return (self.clocks - self.measured) / self.measured if self.measured else 0.0


class TimedKernelMachine(KernelMachine):
    """A KernelMachine whose renders are timed on the P55C model, row by row.

    `rates` are the sample rates to time at, one model each (1 = every scanline); with
    `check` every scanline is timed as well (rate 1 is added). Every row runs with a Trace;
    a rate's model times the rows it samples and replays the others' memory accesses into
    its data cache (`warm_data_cache`). `rows` and `estimates()` describe the last render.
    """

    def __init__(self, fmt: str = "565", program: Program | None = None,
                 rates: Sequence[int] = (1,), check: bool = False, model: str = MODEL,
                 options: Options | None = None):
        super().__init__(fmt, program)
        bad = [k for k in rates if int(k) < 1]
        if bad or not rates:
            raise PentsimError(f"sample rates are whole numbers >= 1, not {bad or 'none'}")
        self.rates = sorted({int(k) for k in rates} | ({1} if check else set()))
        self.check = check
        self.model_name, self.options = model, options
        self.machine = traced_twin(self.machine)
        self.rows: list[RowTiming] = []
        self._models: dict[int, object] = {}
        self._row: RowTiming | None = None
        self._in_pass = False

    def render(self, scene: Scene, progress: Callable[[int, int], None] | None = None,
               with_turbulence: bool = False) -> tuple[RenderResult, object]:
        """Draw `scene` as KernelMachine.render does, timing the passes of the rows."""
        program = self.machine.program
        self._models = {k: make_model(self.model_name, program, self.options)
                        for k in self.rates}  # cold: a render starts from a first call
        self.rows = []
        try:
            return super().render(scene, progress, with_turbulence)
        finally:
            self._row = None

    def pass_span(self, scene: Scene, span: Span, screen: int, zbuf: int = 0) -> None:
        if self._row is None or self._row.y != span.y:
            self._row = RowTiming(span.y, 0)
            self.rows.append(self._row)
        self._row.pixels += span.n
        self._in_pass = True  # the pass call is timed; the harness's other calls are not
        try:
            super().pass_span(scene, span, screen, zbuf)
        finally:
            self._in_pass = False

    def call(self, entry: str, args: Sequence[int]) -> None:
        row = self._row
        if row is None or not self._in_pass:
            super().call(entry, args)
            return
        start = time.perf_counter()
        result = self.machine.call(entry, [int(a) & 0xFFFFFFFF for a in args])
        row.run_s += time.perf_counter() - start
        self.steps += result.steps
        row.instructions += result.steps
        for k, model in self._models.items():
            start = time.perf_counter()
            if row.y % k == 0:
                row.clocks[k] = row.clocks.get(k, 0) + \
                    model.run(result.trace).clocks  # type: ignore[attr-defined]
            else:
                warm_data_cache(model, result.trace)
            row.model_s[k] = row.model_s.get(k, 0.0) + time.perf_counter() - start

    # ---- results --------------------------------------------------------------------------
    def estimates(self) -> list[Estimate]:
        """One Estimate per rate of the last render (measured from rate 1 when checked).
        A rate's `model_s` includes its cache warming; `run_s` is every row's traced run
        plus that."""
        measured = sum(r.clocks[1] for r in self.rows) if 1 in self.rates else None
        run_s = sum(r.run_s for r in self.rows)
        out = []
        for k in self.rates:
            timed = [r for r in self.rows if r.y % k == 0]
            model_s = sum(r.model_s.get(k, 0.0) for r in self.rows)
            out.append(Estimate(
                k=k, rows=len(self.rows), timed_rows=len(timed),
                pixels=sum(r.pixels for r in self.rows),
                instructions=sum(r.instructions for r in self.rows),
                timed_instructions=sum(r.instructions for r in timed),
                clocks=extrapolate(self.rows, k), measured=measured, model_s=model_s,
                run_s=run_s + model_s))
        return out


def warm_data_cache(model: object, trace: Trace) -> None:
    """Replay a Trace's memory accesses into a model's L1 data cache, in order, as the
    model's own run would touch it (reads allocate, writes do not), without timing them.
    Models without a data cache (count, pairing) or with `cache.data` off ignore it."""
    warm_accesses(model, chain.from_iterable(step for _, step, _ in trace.steps))


def warm_accesses(model: object, accesses: Iterable[tuple[int, int, bool]]) -> None:
    """`warm_data_cache` from the accesses themselves, (address, size, is_write) in order:
    a call that ran without a Trace but listed them (a batch lane's `AccessLog`)."""
    dcache = getattr(model, "dcache", None)
    if dcache is None or not getattr(model, "on", {}).get("cache.data", False):
        return
    read, write = dcache.read, dcache.write
    for address, size, is_write in accesses:
        if is_write:
            write(address, size)
        else:
            read(address, size)


def traced_twin(machine: Machine) -> Machine:
    """A Machine with a Trace over the same program, holding a copy of every region (the
    tables and buffers KernelMachine mapped), at the same addresses."""
    twin = Machine(machine.program, trace=True)
    for region in machine.memory.regions:
        mine = twin.memory.region_named(region.name)
        if mine is None:
            twin.memory.add_region(region.name, region.base, bytes(region.data),
                                   region.writable)
        else:
            mine.data[:] = region.data
    return twin


# ---- the sweep behind the simulator chart ---------------------------------------------------
def sample_sweep(scene: Scene, rates: Sequence[int], program: Program | None = None,
                 options: Options | None = None) -> list[Estimate]:
    """Every rate's estimate of one render and its measured error: one traced render feeds
    every row to each rate's model (timing it or warming the data cache) and to the rate-1
    model, so the wall times are measured side by side in this process."""
    timed = TimedKernelMachine(scene.fmt, program, rates, check=True, options=options)
    timed.render(scene)
    return timed.estimates()


def error_points(estimates: Sequence[Estimate]) -> list[tuple[int, float]]:
    """(sample rate K, relative error of the estimate) for each measured estimate."""
    return [(e.k, e.error) for e in estimates if e.error is not None]


def chart_points(estimates: Sequence[Estimate], workload: str) -> list[Measurement]:
    """The estimates as simulator-chart points (`pentsim.charts.simulator.draw(extra=...)`):
    x = wall time per instruction of the rate's way (every row traced, its model on the
    sampled rows, cache warming on the others), y = |estimate - measured| / measured in %."""
    out = []
    for e in estimates:
        if e.measured is None:
            continue
        m = Measurement(Config(f"full, 1 in {e.k} scanlines", MODEL), workload,
                        e.instructions, e.measured, clocks=e.clocks)
        m.trace_s = e.run_s - e.model_s
        m.model_s = e.model_s
        m.error_pct = 100.0 * abs(e.clocks - e.measured) / e.measured if e.measured else 0.0
        out.append(m)
    return out


def points_from_costs(per_scanline: Sequence[ScanlineCost],
                      rates: Sequence[int]) -> list[Measurement]:
    """`pentsim.charts.simulator.sample_points`' signature: scanlines timed one by one by a
    model that saw every scanline (ScanlineCost), extrapolated at each rate.

    This isolates the extrapolation error (the sampled rows' clocks are those of a model
    that also saw the rows between them); `sample_sweep` measures the real thing. A rate's
    time counts only its sampled rows' `seconds` (ScanlineCost has no functional time).
    """
    rows = [RowTiming(y, 0, c.instructions, clocks={1: c.clocks})
            for y, c in enumerate(per_scanline)]
    measured = sum(c.clocks for c in per_scanline)
    out = []
    for k in rates:
        if int(k) < 1:
            raise PentsimError(f"sample rates are whole numbers >= 1, not {k}")
        clocks = extrapolate(rows, int(k), lambda r: r.clocks[1])
        m = Measurement(Config(f"full, 1 in {k} scanlines", MODEL), "(scanlines)",
                        sum(c.instructions for c in per_scanline), measured, clocks=clocks)
        m.trace_s = sum(c.seconds for y, c in enumerate(per_scanline) if y % int(k) == 0)
        m.model_s = 0.0
        m.error_pct = 100.0 * abs(clocks - measured) / measured if measured else 0.0
        out.append(m)
    return out


# ---- the command-line surface (`pentsim render ... --report [--sample K]`) ------------------
def add_report_options(parser: argparse.ArgumentParser) -> None:
    """Add --report, --sample K and --check-sample to `pentsim render`'s parser."""
    g = parser.add_argument_group(
        "cycle report", "time the passes on the P55C model (full); without these options no "
                        "timing model runs")
    g.add_argument("--report", action="store_true",
                   help="time every scanline's pass calls and print the clocks and clocks "
                        "per pixel")
    g.add_argument("--sample", metavar="K",
                   help="time only scanlines 0, K, 2K, ... and extrapolate (implies "
                        f"--report); the error is measured too for renders up to "
                        f"{AUTO_CHECK_PIXELS:,} pixels")
    g.add_argument("--error", metavar="E",
                   help="time only as many scanlines, chosen by stratum, as keep the "
                        "estimate within E (e.g. 1%%) at 99%% confidence, and print its "
                        "bound (implies --report); the error is measured too for renders "
                        f"up to {AUTO_CHECK_PIXELS:,} pixels")
    g.add_argument("--no-memo", action="store_true",
                   help="time without memoization (the same clocks, slower: to compare)")
    g.add_argument("--check-sample", action="store_true",
                   help="with --sample or --error, also time every scanline and print the "
                        "estimate's measured error, whatever the size")


def parse_sample(text: str | None) -> int | None:
    if text is None:
        return None
    if not text.strip().isdigit() or not 1 <= int(text) <= MAX_SIZE:
        raise PentsimError(f"--sample {text!r}: a whole number of scanlines 1..{MAX_SIZE} "
                           "(1 times every scanline)")
    return int(text)


def report_machine(args: argparse.Namespace, scene: Scene,
                   program: Program | None = None) -> TimedKernelMachine | None:
    """The machine `pentsim render` should draw with: a TimedKernelMachine when a report is
    asked for (--report, --sample or --check-sample), else None (draw with the plain
    KernelMachine: no Trace, no model). A bad --sample is a PentsimError."""
    k = parse_sample(getattr(args, "sample", None))
    check = bool(getattr(args, "check_sample", False))
    if check and k is None:
        raise PentsimError("--check-sample measures the error of --sample K: give --sample too",
                           "without --sample every scanline is timed: there is no estimate")
    if not (getattr(args, "report", False) or k is not None or check):
        return None
    k = k or 1
    check = check or (k > 1 and scene.width * scene.height <= AUTO_CHECK_PIXELS)
    return TimedKernelMachine(scene.fmt, program, (k,), check=check, options=options(args))


def options(args: argparse.Namespace) -> Options:
    """The timing options `pentsim render` asks for (--no-memo)."""
    return Options(memo=not getattr(args, "no_memo", False))


def report_text(machine: TimedKernelMachine) -> str:
    """What `pentsim render --report/--sample` prints after the render."""
    estimates = {e.k: e for e in machine.estimates()}
    k = max(estimates)  # the sample rate asked for (1 when every scanline is timed)
    e = estimates[k]
    lines = [f"clocks: P55C {machine.model_name} model, the pass calls of every scanline run "
             "with a Trace; the first scanline starts from cold caches and an empty BTB"]
    if k == 1:
        lines.append(f"  measured: {e.clocks:,} clocks = {e.clocks_per_pixel:.2f} per pixel "
                     f"({e.pixels:,} pixels, every scanline timed; model {e.model_s:.1f} s)")
        return "\n".join(lines)
    lines.append(f"  sampled: 1 in {k} scanlines timed ({e.timed_rows} of {e.rows}; "
                 f"{e.timed_instructions:,} of {e.instructions:,} instructions), the others "
                 f"warming the data cache; model {e.model_s:.1f} s")
    if e.timed_rows == 1 and e.rows > 1:
        lines.append(f"  warning: K = {k} is not below the {e.rows} scanlines: only the "
                     "first, cold scanline was timed and its rate stands for all of them")
    lines.append(f"  estimate: {e.clocks:,} clocks = {e.clocks_per_pixel:.2f} per pixel "
                 f"({e.pixels:,} pixels)")
    if e.measured is None:
        why = (f"renders over {AUTO_CHECK_PIXELS:,} pixels are checked only when asked"
               if e.pixels > AUTO_CHECK_PIXELS else "not asked for")
        lines.append(f"  error: not measured ({why}); --check-sample times every scanline "
                     "too and prints it")
        return "\n".join(lines)
    full = estimates[1]
    lines.append(f"  measured: {e.measured:,} clocks = {e.measured / e.pixels:.2f} per pixel "
                 f"(every scanline timed; model {full.model_s:.1f} s)")
    lines.append(f"  error of the estimate: {100 * e.error:+.3f}% "
                 f"({e.clocks - e.measured:+,} clocks)")
    return "\n".join(lines)


def report_render(machine: TimedKernelMachine | None, out: TextIO | None = None) -> None:
    """Print the report of a render drawn with the machine `report_machine` returned
    (nothing when it returned None). The timing happens during the render, so this only
    prints; it needs the machine, not the render's result."""
    if machine is not None:
        print(report_text(machine), file=out or sys.stdout)


__all__ = ["AUTO_CHECK_PIXELS", "Estimate", "RowTiming", "TimedKernelMachine",
           "add_report_options", "chart_points", "error_points", "extrapolate",
           "options", "parse_sample", "points_from_costs", "report_machine", "report_render",
           "report_text", "sample_sweep", "warm_accesses", "warm_data_cache"]
