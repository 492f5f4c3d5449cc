"""Time a render to the accuracy asked for: `pentsim render ... --report --error 1%`.

The clocks of a whole frame are the sum of its scanlines' clocks. Timing every scanline
costs a traced run of every one; this times as few as the asked error allows and says how
far off the total may be.

1. Draw the image without a Trace (the batched engine, every scanline a lane, or the
   scalar one; each scanline's pass instructions are counted as it goes:
   `CountingBatchKernelMachine`, `CountingKernelMachine`).
2. Group the scanlines after the first into strata by what makes their cost differ: the
   instructions their pass calls run, which follow the span lengths (a perspective
   scanline's cuts, a Z-buffer's visible run where the pass skips work) and the texture's
   work per pixel; then, while there is room, by position down the image (neighbouring
   scanlines cross the same texture features, and the first few still warm the caches).
   Scanlines of one stratum run nearly the same code, so their clocks per instruction are
   close.
3. Time a few scanlines of each stratum (16 in all, at least 2 a stratum, spread evenly
   down the image), each right after
   its upper neighbour, which the model also times (its clocks discarded) so that the data
   cache, code cache and BTB the scanline meets hold what the row above left in them, as
   when every scanline is timed in order. The first scanline is always timed, from cold
   caches, and counts once: it pays the cold start. (`RowTimer`)
4. Estimate each stratum's total as its sampled clocks per instruction times its
   instructions (a ratio estimator), and bound the error from the spread of the sampled
   scanlines about that ratio: the standard error of a stratified ratio estimate, with the
   finite-population correction, times Student's t at 99% confidence for the degrees of
   freedom the strata's samples give (2.576 for many, 9.9 for two). While the bound is
   wider than asked, time more scanlines where the spread is (Neyman allocation) and
   estimate again; a stratum timed whole contributes no error. When the error asked
   needs every scanline, they are all timed in order: the measurement itself. Each round
   times its whole sample again, top to bottom on a fresh model, so that no scanline meets
   caches warmed by scanlines below it.

The bound is statistical: it covers which scanlines were picked, not the warming (a timed
scanline meets the state its upper neighbour left, not exactly that of every scanline
before it: in the first scanlines of an in-order timing, lines and branches seen there
for the first time still miss, which a sample timed later may find already warmed by
scanlines below; that is a few dozen misses, visible in a tiny frame, lost in a large
one). `check` times every scanline in order as well and gives the error measured
against that, so both can be seen; tests/render/test_accuracy.py and
tools/bench_accuracy.py check that the stated bound holds.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TextIO

import numpy as np

from pentsim.kernels.batched import BatchKernelMachine
from pentsim.kernels.harness import KernelMachine, pass_call
from pentsim.kernels.scene import Scene, Span
from pentsim.masm import Program
from pentsim.masm.errors import PentsimError
from pentsim.render import sampling
from pentsim.render.sampling import MODEL, TimedKernelMachine, traced_twin
from pentsim.timing import Options, make_model

CONFIDENCE = "99%"
# Student's t, two-sided 99% (0.995 quantile), by degrees of freedom (any statistics
# table); a df between two entries takes the smaller one's, which is wider
T_995 = ((1, 63.657), (2, 9.925), (3, 5.841), (4, 4.604), (5, 4.032), (6, 3.707),
         (7, 3.499), (8, 3.355), (9, 3.250), (10, 3.169), (12, 3.055), (15, 2.947),
         (20, 2.845), (25, 2.787), (30, 2.750), (40, 2.704), (60, 2.660), (120, 2.617))
Z = 2.576  # the normal quantile, for df beyond the table
MAX_STRATA = 8
PILOT = 2  # scanlines per stratum timed first, at least
PILOT_ROWS = 16  # scanlines timed first in all, shared by the strata's sizes
MAX_ROUNDS = 6
WARMUP = 1  # scanlines above a timed one that the model times first (clocks discarded)


class CountingKernelMachine(KernelMachine):
    """A KernelMachine that counts the instructions of each scanline's pass calls."""

    def __init__(self, fmt: str = "565", program: Program | None = None):
        super().__init__(fmt, program)
        self.row_instructions: dict[int, int] = {}

    def pass_span(self, scene: Scene, span: Span, screen: int, zbuf: int = 0) -> None:
        before = self.steps
        super().pass_span(scene, span, screen, zbuf)
        self.row_instructions[span.y] = self.row_instructions.get(span.y, 0) + \
            self.steps - before


class CountingBatchKernelMachine(BatchKernelMachine):
    """The batched engine (every scanline a lane), counting each scanline's pass
    instructions as CountingKernelMachine does."""

    def __init__(self, fmt: str = "565", program: Program | None = None):
        super().__init__(fmt, program)
        self.row_instructions: dict[int, int] = {}
        self._pass_entry: str | None = None

    def render(self, scene: Scene, progress: Callable[[int, int], None] | None = None,
               with_turbulence: bool = False):
        self._pass_entry = pass_call(scene, scene.row_spans(0)[0], 0)[0]
        return super().render(scene, progress, with_turbulence)

    def call(self, entry: str, args: Sequence, rows: Sequence[int]):
        steps = super().call(entry, args, rows)
        if entry == self._pass_entry:
            for y, n in zip(rows, steps):
                self.row_instructions[y] = self.row_instructions.get(y, 0) + int(n)
        return steps


class RowTimer(KernelMachine):
    """Times single scanlines of a scene on one full model, which persists from row to
    row (caches, BTB, memo): `time(y)` runs scanline y's pass calls with a Trace."""

    def __init__(self, scene: Scene, program: Program | None = None,
                 options: Options | None = None):
        super().__init__(scene.fmt, program)
        self.machine = traced_twin(self.machine)
        self.scene = scene
        self.model = make_model(MODEL, self.machine.program, options)
        self.pixels = scene.background() if scene.zbuffer else np.zeros(
            (scene.height, scene.width), dtype=np.uint16)
        self.zbuf = scene.initial_zbuf() if scene.zbuffer else None
        self._row: list[int] | None = None  # [clocks, instructions] of the row timing
        self.last = -2  # the row timed last
        self.traced = 0  # scanlines run

    def pass_span(self, scene: Scene, span: Span, screen: int, zbuf: int = 0) -> None:
        self._in_pass = True
        try:
            super().pass_span(scene, span, screen, zbuf)
        finally:
            self._in_pass = False

    def call(self, entry: str, args: Sequence[int]) -> None:
        if self._row is None or not getattr(self, "_in_pass", False):
            super().call(entry, args)
            return
        result = self.machine.call(entry, [int(a) & 0xFFFFFFFF for a in args])
        self.steps += result.steps
        self._row[0] += self.model.run(result.trace).clocks  # type: ignore[attr-defined]
        self._row[1] += result.steps

    def time(self, y: int) -> tuple[int, int]:
        """(clocks, instructions) of scanline y's pass calls, timed after the WARMUP
        scanlines above it (those not timed just before)."""
        for above in range(max(0, y - WARMUP), y):
            if above > self.last or self.last >= y:
                self._run(above)
        return self._run(y)

    def _run(self, y: int) -> tuple[int, int]:
        self._row = [0, 0]
        try:
            self._render_row(self.scene, y, self.pixels.copy(),
                             None if self.zbuf is None else self.zbuf.copy(), None)
            clocks, instructions = self._row
        finally:
            self._row = None
        self.last, self.traced = y, self.traced + 1
        return clocks, instructions


@dataclass
class Stratum:
    rows: list[int]  # scanlines, top to bottom
    instructions: int  # of all its rows
    timed: dict[int, int] = field(default_factory=dict)  # row -> clocks

    def ratio(self, counts: dict[int, int]) -> Fraction:
        return Fraction(sum(self.timed.values()), sum(counts[y] for y in self.timed))

    def variance(self, counts: dict[int, int]) -> float:
        """Variance of this stratum's estimated total (stratified ratio estimator)."""
        n, big_n = len(self.timed), len(self.rows)
        if n >= big_n:
            return 0.0
        if n < 2:
            return math.inf
        r = float(self.ratio(counts))
        s2 = sum((c - r * counts[y]) ** 2 for y, c in self.timed.items()) / (n - 1)
        return big_n * big_n * (1 - n / big_n) * s2 / n

    def spread(self, counts: dict[int, int]) -> float:
        """The residual standard deviation per row (Neyman allocation's weight)."""
        n = len(self.timed)
        if n < 2:
            return math.inf
        r = float(self.ratio(counts))
        return math.sqrt(sum((c - r * counts[y]) ** 2 for y, c in self.timed.items())
                         / (n - 1))


@dataclass
class AccuracyEstimate:
    """The clocks of a render estimated to an asked error, and what it took."""

    target: float  # the asked relative error
    rows: int
    pixels: int
    instructions: int
    clocks: int
    bound: float  # clocks: the estimate is within +-bound with CONFIDENCE
    strata: list[Stratum]
    first: int  # clocks of scanline 0
    rounds: int
    timed_rows: int  # scanlines whose clocks count
    traced_rows: int  # scanlines run with a Trace in the last round (with neighbours)
    timed_instructions: int
    seconds: float  # wall time of the timing (traced runs and the model)
    measured: int | None = None  # every scanline timed in order; None: not checked
    check_seconds: float | None = None

    @property
    def relative_bound(self) -> float:
        return self.bound / self.clocks if self.clocks else 0.0

    @property
    def error(self) -> float | None:
        if self.measured is None:
            return None
        return (self.clocks - self.measured) / self.measured if self.measured else 0.0

    @property
    def clocks_per_pixel(self) -> float:
        return self.clocks / self.pixels if self.pixels else 0.0


def strata_of(counts: dict[int, int], rows: int) -> list[Stratum]:
    """The scanlines after the first in up to MAX_STRATA groups by their instruction
    count: cut near the count's quantiles, each cut moved to the nearest place where the
    count changes, so that scanlines of one count share a stratum (each group's rows keep
    their order down the image)."""
    rest = sorted(range(1, rows), key=lambda y: (counts[y], y))
    if not rest:
        return []
    n = min(MAX_STRATA, max(1, len(rest) // (2 * PILOT)))
    changes = [i for i in range(1, len(rest)) if counts[rest[i]] != counts[rest[i - 1]]]
    cuts = sorted({min(changes, key=lambda c: abs(c - q)) for q in
                   (round(j * len(rest) / n) for j in range(1, n))} if changes else set())
    bounds = [0, *cuts, len(rest)]
    groups = [sorted(rest[a:b]) for a, b in zip(bounds, bounds[1:]) if b > a]
    # then by position: the largest group split into its upper and lower half while there
    # is room (neighbouring scanlines cross the same texture features, and the first
    # ones still warm the caches)
    while len(groups) < MAX_STRATA:
        largest = max(groups, key=len)
        if len(largest) < 4 * PILOT:
            break
        groups.remove(largest)
        groups += [largest[:len(largest) // 2], largest[len(largest) // 2:]]
    groups.sort()
    return [Stratum(g, sum(counts[y] for y in g)) for g in groups]


def _spread_pick(candidates: list[int], k: int) -> list[int]:
    """k of `candidates` (in order) spread evenly among them."""
    if k >= len(candidates):
        return list(candidates)
    return [candidates[int((i + 0.5) * len(candidates) / k)] for i in range(k)]


def t_quantile(df: int) -> float:
    """Student's t, 0.995 quantile, for `df` degrees of freedom (conservative between
    the table's entries)."""
    if df < 1:
        return math.inf
    value = Z
    for d, t in T_995:
        if d <= df:
            value = t
    return value if df <= T_995[-1][0] else Z


def estimate(strata: Sequence[Stratum], counts: dict[int, int],
             first: int) -> tuple[int, float]:
    """(the estimated clocks, the bound on its error in clocks at CONFIDENCE): the
    standard error times t for the degrees of freedom of the strata not timed whole."""
    total = Fraction(first)
    variance, df = 0.0, 0
    for s in strata:
        total += s.ratio(counts) * s.instructions if s.timed else 0
        variance += s.variance(counts)
        if len(s.timed) < len(s.rows):
            df += len(s.timed) - 1
    if variance == 0:
        return round(total), 0.0
    return round(total), t_quantile(df) * math.sqrt(variance) \
        if math.isfinite(variance) else math.inf


def time_to_error(scene: Scene, target: float, counts: dict[int, int],
                  program: Program | None = None, options: Options | None = None,
                  progress: Callable[[int, int], None] | None = None) -> AccuracyEstimate:
    """Time scanlines of `scene` until the estimate of its clocks is within `target`
    (relative) at CONFIDENCE, or every scanline is timed. `counts` are the scanlines'
    pass instructions (from CountingKernelMachine)."""
    if not 0 < target < 1:
        raise PentsimError(f"--error {100 * target:g}%: a relative error between 0% and 100%")
    start = time.perf_counter()
    strata = strata_of(counts, scene.height)
    rest = sum(len(s.rows) for s in strata)
    want = {id(s): min(len(s.rows), max(PILOT, round(PILOT_ROWS * len(s.rows) / rest)))
            for s in strata}
    chosen: dict[int, list[int]] = {id(s): [] for s in strata}
    rounds, traced = 0, 0
    while True:
        rounds += 1
        for s in strata:  # add to the sample, spread among the scanlines not in it yet
            mine = chosen[id(s)]
            mine += _spread_pick([r for r in s.rows if r not in mine], want[id(s)] - len(mine))
        # a fresh model times the whole sample top to bottom: no scanline meets caches
        # that a scanline below it warmed, which an in-order timing never shows it
        first, traced = _time_sample(scene, strata, chosen, program, options, progress)
        clocks, bound = estimate(strata, counts, first)
        if bound <= target * clocks or rounds >= MAX_ROUNDS or \
                all(len(s.timed) == len(s.rows) for s in strata):
            break
        want = _allocate(strata, counts, target * clocks)
    timed = [y for s in strata for y in s.timed] + [0]
    return AccuracyEstimate(
        target=target, rows=scene.height, pixels=scene.width * scene.height,
        instructions=sum(counts.values()), clocks=clocks, bound=bound, strata=list(strata),
        first=first, rounds=rounds, timed_rows=len(timed), traced_rows=traced,
        timed_instructions=sum(counts[y] for y in timed),
        seconds=time.perf_counter() - start)


def _time_sample(scene: Scene, strata: Sequence[Stratum], chosen: dict[int, list[int]],
                 program: Program | None, options: Options | None,
                 progress: Callable[[int, int], None] | None) -> tuple[int, int]:
    """Time scanline 0 and the chosen scanlines, top to bottom, on a fresh model (each
    after its upper neighbour), filling the strata's `timed`; returns scanline 0's
    clocks and how many scanlines ran with a Trace."""
    timer = RowTimer(scene, program, options)
    first = timer.time(0)[0]
    where = {y: s for s in strata for y in chosen[id(s)]}
    for s in strata:
        s.timed.clear()
    for n, y in enumerate(sorted(where), 1):
        where[y].timed[y] = timer.time(y)[0]
        if progress is not None:
            progress(n, len(where))
    return first, timer.traced


def _allocate(strata: Sequence[Stratum], counts: dict[int, int], bound: float) -> dict:
    """Rows per stratum for a bound of `bound` clocks: Neyman allocation of the sample
    size that the strata's spreads call for, never fewer than timed, at most all rows."""
    spreads = [s.spread(counts) for s in strata]
    if any(math.isinf(x) for x in spreads):  # a stratum of one timed row: double them
        return {id(s): min(len(s.rows), max(2 * len(s.timed), PILOT)) for s in strata}
    weights = [len(s.rows) * x for s, x in zip(strata, spreads)]
    limit = (bound / t_quantile(sum(len(s.timed) - 1 for s in strata))) ** 2
    total = sum(weights) ** 2 / (limit + sum(len(s.rows) * x * x
                                             for s, x in zip(strata, spreads)))
    out = {}
    for s, w in zip(strata, weights):
        share = math.ceil(total * w / sum(weights)) if sum(weights) else len(s.timed)
        out[id(s)] = min(len(s.rows), max(len(s.timed) + (1 if w else 0), share))
    return out


def check(scene: Scene, result: AccuracyEstimate, program: Program | None = None,
          options: Options | None = None) -> None:
    """Time every scanline in order (one model, as `--sample 1`) and record the measured
    clocks and the time it took in `result`."""
    start = time.perf_counter()
    full = TimedKernelMachine(scene.fmt, program, (1,), options=options)
    full.render(scene)
    result.measured = sum(r.clocks[1] for r in full.rows)
    result.check_seconds = time.perf_counter() - start


def parse_error(text: str | None) -> float | None:
    """--error: '1%' or '0.01' (relative) -> 0.01."""
    if text is None:
        return None
    raw = text.strip()
    try:
        value = float(raw[:-1]) / 100 if raw.endswith("%") else float(raw)
    except ValueError:
        value = -1.0
    if not 0 < value < 1:
        raise PentsimError(f"--error {text!r}: a relative error such as 1% or 0.01, "
                           "above 0 and below 100%")
    return value


def report_text(result: AccuracyEstimate) -> str:
    """What `pentsim render --report --error E` prints after the render."""
    strata = len(result.strata)
    lines = [f"clocks: P55C {MODEL} model; the first scanline starts from cold caches and an "
             "empty BTB",
             f"  chosen for ±{100 * result.target:g}% ({CONFIDENCE} confidence): "
             f"{result.timed_rows} of {result.rows} scanlines timed "
             f"({result.timed_instructions:,} of {result.instructions:,} instructions), in "
             f"{strata} strat{'um' if strata == 1 else 'a'} by instructions per scanline, "
             f"{result.rounds} round{'s' if result.rounds > 1 else ''}; each timed after "
             "its upper neighbour",
             f"  estimate: {result.clocks:,} clocks = {result.clocks_per_pixel:.2f} per pixel "
             f"({result.pixels:,} pixels), error bound ±{100 * result.relative_bound:.3f}% "
             f"(±{result.bound:,.0f} clocks, {CONFIDENCE} confidence)"]
    if result.relative_bound > result.target:
        lines.append(f"  warning: the bound is wider than asked after {result.rounds} "
                     "rounds")
    lines.append(f"  time: timing {result.seconds:.1f} s ({result.traced_rows} scanlines "
                 "run with a Trace)")
    if result.measured is None:
        lines.append("  error: not measured; --check-sample times every scanline too and "
                     "prints it")
    else:
        held = abs(result.clocks - result.measured) <= result.bound
        lines.append(f"  measured: {result.measured:,} clocks (every scanline timed in "
                     f"{result.check_seconds:.1f} s); error of the estimate "
                     f"{100 * result.error:+.3f}% ({result.clocks - result.measured:+,} "
                     f"clocks), {'within' if held else 'OUTSIDE'} the bound")
    return "\n".join(lines)


# ---- the simulator chart's points -----------------------------------------------------------
def chart_points(scene: Scene, errors: Sequence[float], workload: str) -> list:
    """For each asked error E (%), the --error way's cost and its measured error, as
    simulator-chart points: x = wall time per instruction of drawing the image without a
    Trace (the batched engine) plus timing the chosen scanlines, y = |estimate - every
    scanline timed| / that, in %. One image, a fresh model per E, and one timing of every
    scanline in order."""
    from pentsim.charts.simulator import Config, Measurement

    start = time.perf_counter()
    counter = CountingBatchKernelMachine(scene.fmt)
    counter.render(scene)
    image_s = time.perf_counter() - start
    results = [time_to_error(scene, e / 100, counter.row_instructions) for e in errors]
    check(scene, results[0])
    out = []
    for e, r in zip(errors, results):
        measured = results[0].measured or 0
        m = Measurement(Config(f"full, --error {e:g}%", MODEL, memo=True), workload,
                        r.instructions, measured, clocks=r.clocks)
        m.trace_s, m.model_s = image_s, r.seconds  # the image; the chosen scanlines
        m.error_pct = 100.0 * abs(r.clocks - measured) / measured if measured else 0.0
        out.append(m)
    return out


# ---- the command-line surface (`pentsim render ... --report --error E`) -------------------
@dataclass
class ErrorTarget:
    """What `pentsim render --error E` asked, and the machine that draws the image (no
    Trace; the batched engine unless --engine scalar), counting each scanline's pass
    instructions; the timing to E follows the render (`report_render`)."""

    scene: Scene
    target: float
    check: bool
    options: Options
    machine: CountingKernelMachine | CountingBatchKernelMachine
    program: Program | None = None


def report_machine(args: argparse.Namespace, scene: Scene, program: Program | None = None):
    """The machine `pentsim render` should draw with: an ErrorTargetMachine for --error,
    else what `sampling.report_machine` says (a TimedKernelMachine or None)."""
    target = parse_error(getattr(args, "error", None))
    if target is None:
        return sampling.report_machine(args, scene, program)
    if getattr(args, "sample", None) is not None:
        raise PentsimError("--sample K and --error E both choose the scanlines to time: "
                           "give one")
    check = bool(getattr(args, "check_sample", False)) or \
        scene.width * scene.height <= sampling.AUTO_CHECK_PIXELS
    machine = CountingKernelMachine(scene.fmt, program) \
        if getattr(args, "engine", "batched") == "scalar" else \
        CountingBatchKernelMachine(scene.fmt, program)
    return ErrorTarget(scene, target, check, sampling.options(args), machine, program)


def drawing_machine(timed):
    """The machine to draw with for what `report_machine` returned (None: the default)."""
    return timed.machine if isinstance(timed, ErrorTarget) else timed


def report_render(timed, out: TextIO | None = None) -> None:
    """Print the report of a render drawn for what `report_machine` returned; for
    --error, first time the scanlines the asked error needs (and every one, to check)."""
    if not isinstance(timed, ErrorTarget):
        sampling.report_render(timed, out)
        return
    scene = timed.scene
    result = time_to_error(scene, timed.target, timed.machine.row_instructions,
                           timed.program, timed.options)
    if timed.check:
        check(scene, result, timed.program, timed.options)
    print(report_text(result), file=out or sys.stdout)


__all__ = ["AccuracyEstimate", "CountingBatchKernelMachine", "CountingKernelMachine",
           "ErrorTarget", "RowTimer", "chart_points", "check", "drawing_machine", "estimate",
           "parse_error", "report_machine", "report_render", "report_text", "strata_of",
           "time_to_error"]
