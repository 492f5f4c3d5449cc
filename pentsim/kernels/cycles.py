"""Clocks per pixel of the texture routines and passes, measured the way the article did.

The article's second clock table gives, per scanline length (4, 10, 20, 40, 60, 80, 100,
140, 180 and 220 pixels), the clocks per pixel of SIMD_Octave (one octave), the texture
routines and the passes, and says how they were measured: "all measurements of a
procedure start when first called and until (and including) the ret". Its rule for a
whole texture is additive: "start out by adding in the amount of clocks required for the
SIMD_Octave() function. Multiply this by the number of octaves of noise used. Then add in
the appropriate clock value for marble, wood, etc."

This module measures those numbers on pentsim's full P55C model, and the rule beside the
measured pass:

* A measurement is one call of one procedure: the Trace of the call, from its first
  instruction through its RET, timed by a fresh model (cold caches, empty BTB and
  prediction history: a first call). With `warm` the procedure is called twice with the
  same inputs and the second call is timed, the first having warmed the same model.
* Inputs are those a pass gives the procedure: SIMD_Octave gets a zeroed turbulence
  buffer of alignPixNum = (L + 3) & ~3 words and alignPixNum / 4 groups; a texture
  routine gets the turbulence SIMD_Octave leaves for the listings' `num_octaves = 3`
  (with pixel 0 = pixel 1), computed by the asm before the timed call; a pass gets the
  scanline. All use one fixed scanline (`SCANLINE`): u from -1.5 texels, v from 0.6,
  du = 1/80 and dv = 1/320 texel per pixel (so 220 pixels cross about three lattice cells
  and stay inside the sqrt wood's exact domain).
* Clocks per pixel divide by the scanline length L, not alignPixNum: the cost of the up to
  three pixels a pass computes past L is part of drawing L pixels.
* The rule: rule(L, N) = clocks of SIMD_Octave(L, 1 octave) * N + clocks of the texture
  routine(L), beside the measured pass with N octaves. The difference is what the rule
  leaves out (the pass's memset, its copy to the screen, the calls) and what it counts
  too often (the octave routine's entry and exit, and, measured cold, the cache and BTB
  misses of an octave that inside the pass only the first octave pays).

`clocks_table` does the whole table; `ClockBench` the single measurements, for tests and
the methods chart; `article_comparison` puts the routines, cold and warm, for each kernel
set, beside the article's Table 2 (`pentsim.kernels.article`). Numbers come from the
model alone: nothing here is fitted or tuned, and the article's figures are only printed
beside them.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from pentsim.exec.machine import Machine, Trace
from pentsim.kernels import registry
from pentsim.kernels.article import TABLE2
from pentsim.kernels.harness import load_kernels, load_passes
from pentsim.kernels.scene import UV_ONE
from pentsim.kernels.tables import tables
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program
from pentsim.report.data import summarize
from pentsim.timing import Options, make_model
from pentsim.timing.timeline import Timeline

LENGTHS = (4, 10, 20, 40, 60, 80, 100, 140, 180, 220)
MAX_LENGTH = 1024  # turbulenceBuf
OCTAVES = (1, 2, 3, 4, 5)
LISTING_OCTAVES = 3  # Listings 1 and 2: `unsigned long num_octaves = 3;`
# The article's table: the colour routines and flat passes of the registry's clocked rows,
# SIMD_Wood_Linear, SIMD_Wood_Sqrt and SIMD_Marble, with (texture, variant) of each pass.
TEXTURE_ROUTINES = tuple(v.routine for _, v in registry.clocked())
PASS_KINDS = tuple((row.name, v.name) for row, v in registry.clocked())
OCTAVE = "SIMD_Octave"


class Scanline(NamedTuple):
    """A pass's coordinate arguments, 10.22 (unsigned 32-bit values)."""

    u: int
    v: int
    du: int
    dv: int


def _fixed(x: float) -> int:
    return int(round(x * UV_ONE)) & 0xFFFFFFFF


SCANLINE = Scanline(_fixed(-1.5), _fixed(0.6), _fixed(1 / 80), _fixed(1 / 320))


def align(length: int) -> int:
    """alignPixNum of Listings 1 and 2."""
    return (length + 3) & 0xFFFC


def texture_routine(texture: str, variant: str = "") -> str:
    return registry.texture(texture).variant(variant).routine


def pass_entry(texture: str) -> str:
    return registry.texture(texture).pass_entry(perspective=False)


def pass_label(texture: str, variant: str = "") -> str:
    """The flat pass, with the variant's name if the texture has variants."""
    chosen = registry.texture(texture).variant(variant)
    entry = pass_entry(texture)
    return f"{entry} ({chosen.name})" if chosen.name else entry


@dataclass(frozen=True)
class Measurement:
    """One timed call."""

    name: str  # routine, or pass label
    length: int  # scanline pixels L
    octaves: int | None  # SIMD_Octave and the passes
    clocks: int
    instructions: int
    paired: int
    stalls: tuple[tuple[str, int], ...] = ()  # stall clocks by reason code

    @property
    def stall_clocks(self) -> int:
        return sum(c for _, c in self.stalls)

    def stalled(self, *reasons: str) -> int:
        """Stall clocks with any of these reason codes."""
        return sum(c for r, c in self.stalls if r in reasons)

    @property
    def pairing_pct(self) -> float:
        return 100.0 * self.paired / self.instructions if self.instructions else 0.0

    @property
    def cpi(self) -> float:
        return self.clocks / self.instructions if self.instructions else 0.0

    @property
    def per_pixel(self) -> float:
        return self.clocks / self.length if self.length else float(self.clocks)


def measurement(name: str, length: int, octaves: int | None, timeline: Timeline) -> Measurement:
    s = summarize(timeline)
    return Measurement(name, length, octaves, s.clocks, s.instructions, s.paired,
                       tuple(sorted(s.stalls.items())))


class CallTimer:
    """A program on a traced Machine: calls its procedures and times them on the full
    model (any program: the texture passes, fast_ftol, c_ftol)."""

    def __init__(self, program: Program, options: Options | None = None):
        self.program = program
        self.options = options
        self.machine = Machine(program, trace=True)

    def new_model(self):
        """A fresh full model: cold caches, empty BTB."""
        return make_model("full", self.program, self.options)

    def trace(self, entry: str, args: Sequence[int]) -> Trace:
        result = self.machine.call(entry, [int(a) & 0xFFFFFFFF for a in args])
        assert result.trace is not None
        return result.trace

    def time(self, entry: str, args: Sequence[int], setup: Callable[[], None] | None = None,
             warm: bool = False) -> Timeline:
        """The Timeline of a first call of `entry` (cold model), or with `warm` of the
        second of two identical calls (inputs written again by `setup` before each)."""
        model = self.new_model()
        if warm:
            if setup is not None:
                setup()
            model.run(self.trace(entry, args))
        if setup is not None:
            setup()
        return model.run(self.trace(entry, args))


class ClockBench(CallTimer):
    """passes.asm (or a program that INCLUDEs it) with the tables of one pixel format and a
    screen buffer: times the routines and passes as a pass calls them."""

    def __init__(self, program: Program | None = None, fmt: str = "565",
                 options: Options | None = None, scanline: Scanline = SCANLINE):
        super().__init__(program if program is not None else load_passes(), options)
        self.scanline = scanline
        for name, data in tables(fmt).images(self.machine.program).items():
            self.machine.write(name, data)
        self.screen = self.machine.add_buffer("screen", 2 * (MAX_LENGTH + 8))
        self.turbulence_at = self.machine.address("turbulenceBuf")
        self._turbulence: dict[int, np.ndarray] = {}

    # ---- the procedures ----------------------------------------------------------------------
    def _check(self, length: int) -> None:
        if not 0 <= length <= MAX_LENGTH:
            raise PentsimError(f"scanline length {length}: 0..{MAX_LENGTH} pixels "
                               "(turbulenceBuf)")

    def _zero_turbulence(self, length: int) -> None:
        self.machine.write("turbulenceBuf", np.zeros(align(length), dtype=np.uint16))

    def octave(self, length: int, octaves: int = 1, warm: bool = False) -> Measurement:
        """SIMD_Octave as a pass calls it for an L-pixel scanline (zeroed buffer)."""
        self._check(length)
        s = self.scanline
        args = [s.u, s.v, s.du, s.dv, align(length) // 4, self.turbulence_at, octaves]
        tl = self.time(OCTAVE, args, lambda: self._zero_turbulence(length), warm)
        return measurement(OCTAVE, length, octaves, tl)

    def listing_turbulence(self, length: int) -> np.ndarray:
        """turbulenceBuf as the pass leaves it before the texture routine: SIMD_Octave with
        the listings' 3 octaves, then pixel 0 = pixel 1 (computed by the asm, once)."""
        if length not in self._turbulence:
            self._zero_turbulence(length)
            s = self.scanline
            self.trace(OCTAVE, [s.u, s.v, s.du, s.dv, align(length) // 4, self.turbulence_at,
                                LISTING_OCTAVES])
            words = self.machine.read("turbulenceBuf", 2 * align(length), dtype=np.uint16)
            if len(words) > 1:
                words[0] = words[1]
            self._turbulence[length] = words
        return self._turbulence[length]

    def texture(self, routine: str, length: int, warm: bool = False) -> Measurement:
        """SIMD_Wood_Linear, SIMD_Wood_Sqrt or SIMD_Marble on the listings' turbulence."""
        self._check(length)
        if routine not in TEXTURE_ROUTINES:
            raise PentsimError(f"unknown texture routine {routine}",
                               "routines: " + ", ".join(TEXTURE_ROUTINES))
        s, n = self.scanline, align(length)
        row = next(row for row, v in registry.clocked() if v.routine == routine)
        args = [*(getattr(s, c) for c in row.routine_coords), n]
        words = self.listing_turbulence(length)

        def setup() -> None:
            self.machine.write("turbulenceBuf", words)

        return measurement(routine, length, None, self.time(routine, args, setup, warm))

    def pass_args(self, texture: str, variant: str, length: int, octaves: int) -> list[int]:
        s = self.scanline
        return [s.u, s.v, s.du, s.dv, length, self.screen, octaves,
                *registry.texture(texture).variant(variant).pass_args]

    def pass_(self, texture: str, variant: str, length: int, octaves: int,
              warm: bool = False) -> Measurement:
        """woodPassMMX (linear or sqrt) or marblePassMMX for an L-pixel scanline."""
        self._check(length)
        tl = self.time(pass_entry(texture), self.pass_args(texture, variant, length, octaves),
                       None, warm)
        return measurement(pass_label(texture, variant), length, octaves, tl)


# ---- the table ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class RuleRow:
    """One pass at one length and octave count, beside the article's additive rule."""

    measured: Measurement
    octave: Measurement  # SIMD_Octave, one octave, same length
    texture: Measurement

    @property
    def octaves(self) -> int:
        return self.measured.octaves or 0

    @property
    def rule_clocks(self) -> int:
        return self.octave.clocks * self.octaves + self.texture.clocks

    @property
    def difference(self) -> int:
        """Measured pass minus the rule, in clocks."""
        return self.measured.clocks - self.rule_clocks

    @property
    def difference_pct(self) -> float:
        return 100.0 * self.difference / self.rule_clocks if self.rule_clocks else 0.0


@dataclass
class ClocksTable:
    lengths: tuple[int, ...]
    warm: bool
    routines: dict[str, list[Measurement]] = field(default_factory=dict)  # name -> by length
    passes: dict[tuple[str, int], list[RuleRow]] = field(default_factory=dict)  # label, N


def checked_lengths(lengths: Sequence[int]) -> tuple[int, ...]:
    """The scanline lengths to measure, each 1..MAX_LENGTH; a bad one is the user's error."""
    lengths = tuple(int(n) for n in lengths)
    if not lengths:
        raise PentsimError("no scanline lengths to measure")
    for n in lengths:
        if not 1 <= n <= MAX_LENGTH:
            raise PentsimError(f"scanline length {n}: 1..{MAX_LENGTH} pixels")
    return lengths


def clocks_table(lengths: Sequence[int] = LENGTHS, octaves: Sequence[int] = OCTAVES,
                 warm: bool = False, bench: ClockBench | None = None,
                 progress: Callable[[int, int, str], None] | None = None) -> ClocksTable:
    """Measure every routine and pass at every length (see the module docstring)."""
    lengths = checked_lengths(lengths)
    if any(not 1 <= n <= 10 for n in octaves):
        raise PentsimError("octave counts are 1..10")
    bench = bench or ClockBench()
    table = ClocksTable(lengths, warm)
    total = len(lengths) * (1 + len(TEXTURE_ROUTINES) + len(PASS_KINDS) * len(octaves))
    done = 0

    def step(what: str) -> None:
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, total, what)

    octave_name = f"{OCTAVE} (1 octave)"
    table.routines[octave_name] = []
    for n in lengths:
        table.routines[octave_name].append(bench.octave(n, 1, warm))
        step(f"{octave_name}, {n} px")
    for routine in TEXTURE_ROUTINES:
        table.routines[routine] = []
        for n in lengths:
            table.routines[routine].append(bench.texture(routine, n, warm))
            step(f"{routine}, {n} px")
    for texture, variant in PASS_KINDS:
        label = pass_label(texture, variant)
        texture_rows = table.routines[texture_routine(texture, variant)]
        for count in octaves:
            rows = []
            for k, n in enumerate(lengths):
                measured = bench.pass_(texture, variant, n, count, warm)
                rows.append(RuleRow(measured, table.routines[octave_name][k], texture_rows[k]))
                step(f"{label}, {count} octave{'s' * (count > 1)}, {n} px")
            table.passes[(label, count)] = rows
    return table


# ---- output --------------------------------------------------------------------------------
LABEL_WIDTH = 40
CELL = 8


def _line(label: str, cells: Sequence[str]) -> str:
    return f"  {label:<{LABEL_WIDTH - 2}}" + "".join(f"{c:>{CELL}}" for c in cells)


def format_table(table: ClocksTable, options: Options | None = None) -> str:
    """The table as text: one block per routine and pass, one column per length."""
    opts = options or Options()
    how = ("the second of two identical calls (warm)" if table.warm else
           "a first call (cold caches, BTB), as the article measured")
    out = [f"Clocks per pixel on pentsim's full {opts.cpu.upper()} model ({opts.core_mhz} MHz, "
           f"L1 miss {opts.miss_clocks} clocks).",
           f"Each is {how},",
           "timed from the first instruction of the call through its RET.",
           "Clocks per pixel divide by the scanline length L (alignPixNum = L rounded up to "
           "a multiple of 4",
           "is what the routines compute). Scanline: u from -1.5 and v from 0.6 texels, "
           "du = 1/80 and",
           f"dv = 1/320 texel per pixel. The texture routines colour the turbulence of "
           f"SIMD_Octave with {LISTING_OCTAVES}",
           "octaves (the listings' num_octaves). Rule (the article's): SIMD_Octave's clocks "
           "(1 octave) x octaves",
           "+ the texture routine's clocks; measured - rule is the pass's own work (memset, "
           "copy, calls) less",
           "what the rule counts too often (each octave's entry and exit and, cold, its "
           "misses).",
           ""]
    def header(title: str) -> str:
        return f"{title + ', L =':<{LABEL_WIDTH}}" + "".join(f"{n:>{CELL}}"
                                                           for n in table.lengths)

    for name, rows in table.routines.items():
        out += [header(name), *_metric_lines(rows), ""]
    for (label, count), rule_rows in table.passes.items():
        rows = [r.measured for r in rule_rows]
        texture = rule_rows[0].texture.name
        out += [header(f"{label}, {count} octave{'s' * (count > 1)}"),
                *_metric_lines(rows),
                _line(f"rule: {count} x octave + {texture}",
                      [f"{r.rule_clocks / r.measured.length:.1f}" for r in rule_rows]),
                _line("measured - rule", [f"{r.difference / r.measured.length:+.1f}"
                                          for r in rule_rows]),
                _line("measured - rule (% of rule)", [f"{r.difference_pct:+.1f}"
                                                      for r in rule_rows]),
                ""]
    return "\n".join(out).rstrip() + "\n"


def _metric_lines(rows: Sequence[Measurement]) -> list[str]:
    return [_line("clocks", [str(r.clocks) for r in rows]),
            _line("clocks/pixel", [f"{r.per_pixel:.1f}" for r in rows]),
            _line("pairing %", [f"{r.pairing_pct:.1f}" for r in rows]),
            _line("CPI", [f"{r.cpi:.3f}" for r in rows])]


CSV_COLUMNS = ("name", "octaves", "length", "clocks", "instructions", "paired", "pairing_pct",
               "cpi", "clocks_per_pixel", "rule_clocks", "rule_difference",
               "rule_difference_pct", "warm")


def table_csv(table: ClocksTable) -> str:
    """The table as CSV, one row per measurement (the passes with their rule)."""
    buf = io.StringIO()
    out = csv.writer(buf, lineterminator="\n")
    out.writerow(CSV_COLUMNS)
    warm = int(table.warm)
    for rows in table.routines.values():
        for r in rows:
            out.writerow([r.name, r.octaves or "", r.length, r.clocks, r.instructions, r.paired,
                          f"{r.pairing_pct:.3f}", f"{r.cpi:.4f}", f"{r.per_pixel:.3f}",
                          "", "", "", warm])
    for rule_rows in table.passes.values():
        for rr in rule_rows:
            r = rr.measured
            out.writerow([r.name, r.octaves, r.length, r.clocks, r.instructions, r.paired,
                          f"{r.pairing_pct:.3f}", f"{r.cpi:.4f}", f"{r.per_pixel:.3f}",
                          rr.rule_clocks, rr.difference, f"{rr.difference_pct:.3f}", warm])
    return buf.getvalue()


# ---- beside the article ------------------------------------------------------------------------
COMPARED = (OCTAVE, *TEXTURE_ROUTINES)  # the routines of the article's Table 2, in its order
KERNELS = tuple(registry.KERNEL_SETS)  # tuned, first


@dataclass
class ArticleComparison:
    """The Table 2 routines measured cold and warm on each kernel set."""

    lengths: tuple[int, ...]
    kernels: tuple[str, ...]
    ours: dict[tuple[str, str, bool], list[Measurement]] = field(default_factory=dict)

    def row(self, routine: str, kernels: str, warm: bool) -> list[Measurement]:
        return self.ours[(routine, kernels, warm)]


def article_comparison(lengths: Sequence[int] = LENGTHS, kernels: Sequence[str] = KERNELS,
                       benches: dict[str, ClockBench] | None = None,
                       progress: Callable[[int, int, str], None] | None = None
                       ) -> ArticleComparison:
    """SIMD_Octave (1 octave) and the texture routines at every length, cold and warm, for
    each kernel set (`benches`: a ClockBench per set, made here by default)."""
    lengths = checked_lengths(lengths)
    for name in kernels:
        registry.kernel_set(name)
    benches = benches or {}
    out = ArticleComparison(lengths, tuple(kernels))
    total, done = len(COMPARED) * len(kernels) * 2 * len(lengths), 0
    for name in kernels:
        bench = benches.get(name) or ClockBench(load_kernels(name))
        for routine in COMPARED:
            for warm in (False, True):
                rows = []
                for n in lengths:
                    rows.append(bench.octave(n, 1, warm) if routine == OCTAVE
                                else bench.texture(routine, n, warm))
                    done += 1
                    if progress is not None:
                        progress(done, total, f"{routine} ({name}), {n} px")
                out.ours[(routine, name, warm)] = rows
    return out


def format_comparison(cmp: ArticleComparison, options: Options | None = None) -> str:
    """The article's Table 2 with pentsim's figures (cold and warm, each kernel set) and the
    ratio pentsim / article under each cell."""
    opts = options or Options()
    out = ["The article's Table 2 (P55C, measured with VTune \"when first called and until "
           "(and including) the ret\",",
           "SIMD_Octave with one octave) beside pentsim's full "
           f"{opts.cpu.upper()} model ({opts.core_mhz} MHz, L1 miss {opts.miss_clocks} "
           "clocks): clocks per pixel.",
           "cold: a first call (cold caches, empty BTB), as the article measured; warm: the "
           "second of two",
           "identical calls. ratio: pentsim / article (below 1: fewer clocks than the "
           "article's code).",
           "Kernel sets: " + "; ".join(f"{k}: {registry.kernel_set(k).describe}"
                                      for k in cmp.kernels) + ".",
           ""]
    for routine in COMPARED:
        article = TABLE2[routine]
        label = f"{routine} (1 octave)" if routine == OCTAVE else routine
        out.append(f"{label + ', L =':<{LABEL_WIDTH}}" + "".join(f"{n:>{CELL}}"
                                                                for n in cmp.lengths))
        published = [article.at(n) if n in _ARTICLE_LENGTHS else None for n in cmp.lengths]
        out.append(_line(f"article ({article.pairing_pct:.2f} % paired, CPI {article.cpi})",
                         [f"{a:.2f}" if a is not None else "-" for a in published]))
        for name in cmp.kernels:
            for warm in (False, True):
                rows = cmp.row(routine, name, warm)
                out.append(_line(f"{name}, {'warm' if warm else 'cold'}",
                                 [f"{r.per_pixel:.2f}" for r in rows]))
                out.append(_line("  ratio", [f"{r.per_pixel / a:.2f}" if a else "-"
                                             for r, a in zip(rows, published)]))
        fits = [("article", call_and_group(cmp.lengths, [a * n if a is not None else None
                                                          for a, n in zip(published,
                                                                          cmp.lengths)]))]
        fits += [(f"{name}, {'warm' if warm else 'cold'}",
                  call_and_group(cmp.lengths, [r.clocks for r in cmp.row(routine, name, warm)]))
                 for name in cmp.kernels for warm in (False, True)]
        shown = [f"{who} {fit[0]:.0f} + {fit[1]:.1f} g" for who, fit in fits if fit]
        if shown:
            out.append(f"  clocks = per call + per group of four x g (fit over L >= {FIT_FROM}): "
                       + "; ".join(shown))
        first = cmp.lengths[0]
        for name in cmp.kernels:
            cold, warm_ = cmp.row(routine, name, False)[0], cmp.row(routine, name, True)[0]
            misses = cold.stalled("I-cache miss", "D-cache miss")
            out.append(f"  {name} at L = {first}: cold {cold.clocks} = warm {warm_.clocks} + "
                       f"{cold.stalled('I-cache miss')} I-cache + "
                       f"{cold.stalled('D-cache miss')} D-cache miss clocks "
                       f"{cold.clocks - warm_.clocks - misses:+d} (the empty BTB's "
                       "mispredicts, less the stalls the misses hide)")
        last = cmp.lengths[-1]
        for name in cmp.kernels:
            cold, warm_ = cmp.row(routine, name, False)[-1], cmp.row(routine, name, True)[-1]
            out.append(f"  {name} at L = {last}: {cold.pairing_pct:.1f} % paired, CPI "
                       f"{cold.cpi:.2f} cold, {warm_.cpi:.2f} warm")
        out.append("")
    return "\n".join(out).rstrip() + "\n"


_ARTICLE_LENGTHS = frozenset(LENGTHS)
FIT_FROM = 40  # the lengths the per-call / per-group fit uses


def call_and_group(lengths: Sequence[int], clocks: Sequence[float | None]
                   ) -> tuple[float, float] | None:
    """Least-squares clocks = a + b * groups (groups = alignPixNum / 4) over the lengths
    >= FIT_FROM that have a value: a is what a call costs beyond its groups (entry, exit,
    set-up and, cold, the misses), b what one group of four pixels costs. None if fewer
    than two points."""
    points = [(align(n) // 4, c) for n, c in zip(lengths, clocks)
              if n >= FIT_FROM and c is not None]
    if len({g for g, _ in points}) < 2:
        return None
    groups, values = np.array(points, dtype=float).T
    b, a = np.polyfit(groups, values, 1)
    return float(a), float(b)


__all__ = ["ArticleComparison", "article_comparison", "call_and_group", "checked_lengths",
           "format_comparison",
           "LENGTHS", "LISTING_OCTAVES", "OCTAVES", "SCANLINE", "TEXTURE_ROUTINES",
           "CallTimer", "ClockBench", "ClocksTable", "Measurement", "RuleRow", "Scanline", "align",
           "clocks_table", "format_table", "measurement", "pass_entry", "pass_label",
           "table_csv", "texture_routine"]
