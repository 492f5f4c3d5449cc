"""`pentsim chart methods`: what each of the article's method choices costs in clocks and
what it gets wrong, one point per method variant.

x is simulated clocks per pixel on the full P55C model; y is the error of the image the asm
draws against the float ideal of the same scene (`pentsim.reference.textures.ideal_render`:
float turbulence at every pixel, exact perspective division, the colour formulas at the
real-valued index; the same octave count), as `pentsim render` reports it: PSNR in dB (one
panel) and the largest per-channel error in colour code units (another). That is each
method's own error, and it grows with the octave count (every octave adds its fixed-point
and averaging error). What more octaves buy is drawn beside it, faintly: the PSNR of the
same images against the ideal with REFERENCE_OCTAVES = 8 octaves, the texture they
converge to (CSV columns `psnr_8oct_db`, `max_error_8oct`). A third panel puts fast_ftol
beside C's truncation: clocks per conversion against the error from the exact real value,
in integer units. In each family the Pareto front (no other variant of the family is both
cheaper and more accurate) is marked.

The scenes are those of `pentsim render` (pentsim.kernels.scene) with the view stretched by
VIEW_STRETCH and centred at VIEW_CENTRE: at the render's defaults and a power-of-two width
one octave's pixel step is exactly one lattice cell, so that octave samples the noise only
at lattice points, where gradient noise is 0, and adds nothing (64 pixels across 4 texels:
5 octaves draw the same image as 4).

The variants:

* marble, wood (sqrt) and wood (linear) with 1-5 octaves, as Listings 1 and 2 draw them
  (`woodPassMMX`, `marblePassMMX`) on a flat, affine view. Each is measured against its own
  ideal: the linear wood against |u - v| rings, so its error is the fixed-point method's,
  not the difference between |u - v| and sqrt(u^2 + v^2) (a different picture, which the
  article calls "almost identical" once wrapped on an object).
* the same three with the kernels as first written (`asm/kernels/first/`, registry
  kernel set "first"): the same pixels, the clocks before the routines were scheduled for
  the U/V pipes, so the horizontal distance to the tuned points is what the tuning
  bought.
* marble and wood (sqrt) with 1-5 octaves computing the turbulence at every pixel
  (`asm/kernels/variants/variants.asm`: SIMD_Octave_Every) instead of averaging the even
  pixels from their odd neighbours.
* marble with 3 octaves on a plane in perspective (the scene of `pentsim render
  --perspective quadratic`), drawn six ways: affine over the whole scanline (u, du from the
  exact coordinates at its ends, no ddu); affine re-set up exactly every 8, 16 and 32
  pixels (one pass call per sub-span, the article's "sub-divide each long scanline into
  shorter segments"); quadratic ddu/ddv over the whole scanline (`marblePassPerspMMX`, the
  parabola through the exact coordinates at its first, middle and last pixel); and the
  exact division per computed pixel (`marblePassDivideMMX`: x87 FDIV, see variants.asm).
* fast_ftol (asm/article/fast_ftol.asm) and C-style truncation (asm/kernels/c_ftol.asm).

How the clocks are measured: the middle row of the image is drawn by the same pass calls
as the image, on a model that has just drawn the row above it (warm caches and BTB: the
steady state of a render, not the article's first call; `tools/clocks_per_pixel.py` has
that), and the clocks of its calls are summed and divided by the row's width. What each
caller computes before a pass (the exact coordinates at a span's ends, the parabola's
coefficients, the division parameters) is float set-up outside the passes and is not
timed for any method: only the passes are. That favours the re-set-up variants, whose
real cost includes one perspective division per sub-span; the division variant's
divisions are inside its pass, per pixel, and are timed. fast_ftol and c_ftol are timed
the same way: a call through its RET, after a first call warmed the model, averaged over
the conversions timed.

Every image is also checked against its exact numpy twin (`twin_mismatches` in the CSV,
which must be 0). Deterministic: fixed scenes, fixed ftol inputs.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np

from pentsim.inputs import ENGINES
from pentsim.kernels import registry
from pentsim.kernels.batched import BatchKernelMachine
from pentsim.kernels.cycles import CallTimer, ClockBench
from pentsim.kernels.harness import KernelMachine, load_kernels, load_passes
from pentsim.kernels.scene import MAX_PERSPECTIVE_SPAN, Scene, Span
from pentsim.kernels.tables import FORMATS, tables
from pentsim.listings import listing
from pentsim.masm import assemble
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program
from pentsim.reference import textures
from pentsim.reference import variants as twin
from pentsim.render.metrics import compare

DEFAULT_SIZE = (64, 48)
# The view (see the module docstring): the texture's own texel span times VIEW_STRETCH,
# centred off the lattice, so that no octave samples the noise only at lattice points.
VIEW_STRETCH = 1.1
VIEW_CENTRE = (0.13, 0.29)
REFERENCE_OCTAVES = 8  # the "converged" ideal: octave 8 adds at most 181 / 2^7 < 1.5 (Q8)
MAX_SIZE = 512
OCTAVE_RANGE = (1, 2, 3, 4, 5)
PERSPECTIVE_OCTAVES = 3
RESETUP_SPANS = (8, 16, 32)
FTOL_VALUES = 2000  # conversions whose error is measured
FTOL_RANGE = 1000.0  # |x| < this
FTOL_TIMED = 8  # calls timed per routine (after one warming call)
FTOL_SEED = 1998
CSV_NAME, PNG_NAME = "methods_chart.csv", "methods_chart.png"
CSV_COLUMNS = ("variant", "family", "method", "texture", "wood", "octaves", "perspective",
               "width", "height", "timed_row", "units", "clocks", "clocks_per_unit", "unit",
               "psnr_db", "max_error", "max_error_r", "max_error_g", "max_error_b",
               "mean_abs_error", "psnr_8oct_db", "max_error_8oct", "twin_mismatches",
               "pareto_psnr", "pareto_max_error")

FLAT_FAMILIES = {"marble": "marble", "wood sqrt": "wood", "wood linear": "wood"}
PERSPECTIVE_FAMILY = "marble in perspective"
FTOL_FAMILY = "float to int"
PERSPECTIVE_METHODS = ("affine", *(f"resetup{n}" for n in RESETUP_SPANS), "quadratic",
                       "divide")
METHOD_LABELS = {
    "average": "even pixels averaged (the article's)",
    "first": "the same, kernels as first written (before tuning)",
    "every": "every pixel computed",
    "affine": "affine (no ddu/ddv)",
    **{f"resetup{n}": f"affine, exact re-set-up every {n} px" for n in RESETUP_SPANS},
    "quadratic": "quadratic ddu/ddv",
    "divide": "exact division per pixel (x87 FDIV)",
    "fast_ftol": "fast_ftol (FISTP, round to nearest)",
    "c_ftol": "C cast (FNSTCW/FLDCW/FISTP/FLDCW)",
}


# ---- the variants -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Variant:
    """One point of the chart."""

    family: str
    method: str  # average, first, every, affine, resetupN, quadratic, divide, fast_ftol, c_ftol
    texture: str = ""  # wood, marble ("" for ftol)
    wood: str = ""  # linear or sqrt for wood
    octaves: int = 0

    @property
    def name(self) -> str:
        if self.family == FTOL_FAMILY:
            return self.method
        tex = f"{self.texture}-{self.wood}" if self.wood else self.texture
        return f"{tex}-{self.method}-{self.octaves}oct"

    @property
    def perspective(self) -> bool:
        return self.family == PERSPECTIVE_FAMILY

    @property
    def label(self) -> str:
        return METHOD_LABELS[self.method]


def variants() -> list[Variant]:
    """Every variant the chart draws, in the CSV's order."""
    out = [Variant(family, method, FLAT_FAMILIES[family], family.split()[1] if " " in family
                   else "", n)
           for family in FLAT_FAMILIES for method in ("average", "first", "every")
           if not (method == "every" and family == "wood linear")
           for n in OCTAVE_RANGE]
    out += [Variant(PERSPECTIVE_FAMILY, m, "marble", "", PERSPECTIVE_OCTAVES)
            for m in PERSPECTIVE_METHODS]
    out += [Variant(FTOL_FAMILY, m) for m in ("fast_ftol", "c_ftol")]
    return out


# ---- one pass call ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Call:
    """A pass call for the span x0 .. x0+n-1: the entry, its leading arguments (coordinates,
    or None for the division pass, whose first argument is its parameter block), and the
    division parameters."""

    entry: str
    program: str  # "passes", "first" (the kernels as first written) or "variants"
    coords: tuple[int, ...] | None
    x0: int
    n: int
    params: tuple[float, ...] | None = None


def _scene(v: Variant, width: int, height: int, fmt: str, octaves: int | None = None) -> Scene:
    base = Scene(v.texture, 4, 4)
    return Scene(v.texture, width, height, octaves=octaves or v.octaves, fmt=fmt,
                 variant=v.wood or "sqrt", perspective=v.perspective, centre=VIEW_CENTRE,
                 span_texels=VIEW_STRETCH * base.view_texels,
                 perspective_span=min(width, MAX_PERSPECTIVE_SPAN))


@cache
def _converged(texture: str, wood: str, perspective: bool, width: int, height: int,
               fmt: str) -> np.ndarray:
    """The float ideal with REFERENCE_OCTAVES octaves: what more octaves converge to."""
    v = Variant(PERSPECTIVE_FAMILY if perspective else "marble", "average", texture, wood, 1)
    return textures.ideal_render(_scene(v, width, height, fmt, REFERENCE_OCTAVES))


def row_calls(v: Variant, scene: Scene, y: int) -> list[Call]:
    """The pass calls that draw row y of `scene` with variant `v` (the entries: the
    scene's registry row)."""
    passes = scene.kind.passes
    if v.method in ("average", "first", "every"):
        mode, program = {"average": (registry.FLAT, "passes"),
                         "first": (registry.FLAT, "first"),
                         "every": (registry.EVERY, "variants")}[v.method]
        return [Call(passes[mode], program, tuple(s.args(False)), s.x0, s.n)
                for s in scene.row_spans(y)]
    if v.method == "affine" or v.method.startswith("resetup"):
        length = None if v.method == "affine" else int(v.method[len("resetup"):])
        return [Call(passes[registry.FLAT], "passes", tuple(s.args(False)), s.x0, s.n)
                for s in twin.affine_spans(scene, y, length)]
    if v.method == "quadratic":
        return [Call(passes[registry.PERSPECTIVE], "passes", tuple(s.args(True)), s.x0, s.n)
                for s in scene.row_spans(y)]
    if v.method == "divide":
        step = MAX_PERSPECTIVE_SPAN
        return [Call(passes[registry.DIVIDE], "variants", None, x0,
                     min(step, scene.width - x0), twin.divide_params(scene, y, x0))
                for x0 in range(0, scene.width, step)]
    raise PentsimError(f"unknown method {v.method}")


def _span(scene: Scene, call: Call, y: int) -> Span:
    c = call.coords or (0, 0, 0, 0)
    ddu, ddv = (c[4], c[5]) if len(c) == 6 else (0, 0)
    return Span(y, call.x0, call.n, c[0], c[1], c[2], c[3], ddu, ddv, 0, 0)


def twin_row(v: Variant, scene: Scene, y: int, t) -> np.ndarray:
    """The row the exact numpy twins say the asm draws."""
    row = np.zeros(scene.width, dtype=np.uint16)
    for call in row_calls(v, scene, y):
        span = _span(scene, call, y)
        if v.method == "every":
            words = twin.scanline_every(scene.kind.twin, v.wood, span, v.octaves, t)
        elif v.method == "divide":
            words = twin.scanline_divide(scene.kind.twin, v.wood, call.params, call.n,
                                         v.octaves, t)
        elif v.method == "quadratic":
            words = textures.scanline(scene, span, t)
        else:
            words = twin.scanline_affine(scene, span, t)
        row[call.x0:call.x0 + call.n] = words
    return row


# ---- running the calls --------------------------------------------------------------------
@cache
def variants_program() -> Program:
    """asm/kernels/variants/variants.asm assembled (once per process)."""
    return assemble(listing("kernels/variants/variants.asm"))


class _Runner:
    """An untraced KernelMachine per program for drawing (or a BatchKernelMachine: every
    row a lane), a ClockBench per program for timing; all with the tables of one format and
    a buffer for the division parameters."""

    def __init__(self, fmt: str, engine: str = "batched"):
        self.fmt = fmt
        programs = {"passes": load_passes(), "first": load_kernels("first"),
                    "variants": variants_program()}
        self.draw = {k: KernelMachine(fmt, p) for k, p in programs.items()}
        self.batched = {k: BatchKernelMachine(fmt, p, buffers={"divideParams": 48})
                        for k, p in programs.items()} if engine == "batched" else None
        self.bench = {k: ClockBench(p, fmt) for k, p in programs.items()}
        self.params = {id(m): m.add_buffer("divideParams", 48)
                       for m in [k.machine for k in self.draw.values()] +
                       [b.machine for b in self.bench.values()]}

    def _args(self, call: Call, v: Variant, machine, screen: int) -> list[int]:
        if call.params is not None:
            address = self.params[id(machine)]
            machine.write(address, twin.params_block(call.params))
            lead = [address]
        else:
            lead = list(call.coords or ())
        chosen = registry.texture(v.texture).variant(v.wood)
        return [*lead, call.n, screen + 2 * call.x0, v.octaves, *chosen.pass_args]

    def draw_row(self, v: Variant, calls: Sequence[Call], width: int) -> np.ndarray:
        km = self.draw[calls[0].program]
        km.machine.write(km.screen, np.zeros(width, dtype=np.uint16))
        for call in calls:
            km.call(call.entry, self._args(call, v, km.machine, km.screen))
        return km.machine.read(km.screen, 2 * width, dtype=np.uint16)

    def draw_image(self, v: Variant, scene: Scene) -> np.ndarray:
        """Every row of `scene` drawn with variant `v`: row by row, or all rows as the
        lanes of one batch (row y's j-th call is lane y's j-th call)."""
        rows = [row_calls(v, scene, y) for y in range(scene.height)]
        if self.batched is None:
            return np.array([self.draw_row(v, calls, scene.width) for calls in rows],
                            dtype=np.uint16).reshape(scene.height, scene.width)
        bk = self.batched[rows[0][0].program]
        b = bk.prepare(scene.height)
        b.write(bk.screen, np.zeros(scene.width, dtype=np.uint16))
        chosen = registry.texture(v.texture).variant(v.wood)
        for column in zip(*rows):
            first = column[0]
            if first.params is not None:
                block = bk.buffers["divideParams"]
                b.write_lanes(block, np.array([twin.params_block(c.params) for c in column]))
                lead: list = [block]
            else:
                lead = list(np.array([c.coords for c in column], dtype=np.int64).T)
            bk.call(first.entry, [*lead, first.n, bk.screen + 2 * first.x0, v.octaves,
                                  *chosen.pass_args], range(scene.height))
        return b.read(bk.screen, 2 * scene.width, dtype=np.uint16).copy()

    def time_rows(self, v: Variant, warmup: Sequence[Call], timed: Sequence[Call]) -> int:
        """Clocks of the `timed` calls on a model that has just run the `warmup` calls."""
        bench = self.bench[timed[0].program]
        model = bench.new_model()
        clocks = 0
        for k, call in enumerate([*warmup, *timed]):
            args = self._args(call, v, bench.machine, bench.screen)
            timeline = model.run(bench.trace(call.entry, args))
            if k >= len(warmup):
                clocks += timeline.clocks
        return clocks


# ---- the points ------------------------------------------------------------------------------
@dataclass
class Point:
    variant: Variant
    width: int = 0
    height: int = 0
    timed_row: int | None = None
    units: int = 0  # pixels of the timed row, or conversions timed
    clocks: int = 0
    psnr: float | None = None
    max_error: tuple[int, ...] | None = None  # per channel (textures) or (max,) for ftol
    mean_abs_error: float | None = None  # ftol
    psnr_converged: float | None = None  # against the REFERENCE_OCTAVES ideal
    max_error_converged: int | None = None
    twin_mismatches: int = 0
    pareto_psnr: bool = False
    pareto_max_error: bool = False
    image: np.ndarray | None = field(default=None, repr=False)

    @property
    def per_unit(self) -> float:
        return self.clocks / self.units if self.units else 0.0

    @property
    def worst(self) -> float:
        return float(max(self.max_error)) if self.max_error else 0.0

    @property
    def unit(self) -> str:
        return "conversion" if self.variant.family == FTOL_FAMILY else "pixel"


def texture_point(v: Variant, width: int, height: int, runner: _Runner) -> Point:
    scene = _scene(v, width, height, runner.fmt)
    t = tables(runner.fmt)
    image = runner.draw_image(v, scene)
    mismatches = sum(int(np.count_nonzero(image[y] != twin_row(v, scene, y, t)))
                     for y in range(height))
    ideal = textures.ideal_render(scene)
    cmp = compare(image, ideal, runner.fmt)
    mid = height // 2
    warm_row = mid - 1 if mid > 0 else mid
    clocks = runner.time_rows(v, row_calls(v, scene, warm_row), row_calls(v, scene, mid))
    conv = compare(image, _converged(v.texture, v.wood, v.perspective, width, height,
                                     runner.fmt), runner.fmt)
    return Point(v, width, height, mid, width, clocks, cmp.psnr, cmp.max_error, None,
                 conv.psnr, max(conv.max_error), mismatches, image=image)


def ftol_values(count: int = FTOL_VALUES, seed: int = FTOL_SEED) -> np.ndarray:
    """The conversions measured: float32s uniform in (-1000, 1000), and every half in it
    from -8 to 8 (the rounding cases)."""
    rng = np.random.default_rng(seed)
    xs = rng.uniform(-FTOL_RANGE, FTOL_RANGE, count).astype(np.float32)
    return np.concatenate([xs, (np.arange(-16, 17) / 2).astype(np.float32)])


def ftol_points(values: np.ndarray | None = None, timed: int = FTOL_TIMED) -> list[Point]:
    """fast_ftol and c_ftol: error against the exact value of each float32, and clocks per
    call (warm: after one call warmed the model; the mean over `timed` calls)."""
    from pentsim.charts.stability import ftol_sweep

    xs = ftol_values() if values is None else np.asarray(values, dtype=np.float32)
    sweep = ftol_sweep(xs)
    exact = xs.astype(np.float64)
    out = []
    for method, result, path, entry in (
            ("fast_ftol", sweep.nearest, "article/fast_ftol.asm", "_fast_ftol"),
            ("c_ftol", sweep.chop, "kernels/c_ftol.asm", "_c_ftol")):
        err = np.abs(result.astype(np.float64) - exact)
        bench = CallTimer(assemble(listing(path)))
        model = bench.new_model()
        bits = xs.view(np.uint32)
        model.run(bench.trace(entry, [int(bits[0])]))
        clocks = sum(model.run(bench.trace(entry, [int(b)])).clocks
                     for b in bits[1:timed + 1])
        n = min(timed, len(bits) - 1)
        out.append(Point(Variant(FTOL_FAMILY, method), units=n, clocks=clocks,
                         max_error=(float(err.max()),), mean_abs_error=float(err.mean())))
    return out


def pareto(points: Sequence[Point], key: Callable[[Point], float]) -> list[Point]:
    """The points of one family that no other beats on both clocks and `key` (smaller is
    better), cheapest first."""
    front: list[Point] = []
    for p in sorted(points, key=lambda p: (p.per_unit, key(p))):
        if not front or key(p) < key(front[-1]):
            front.append(p)
    return front


def mark_pareto(points: Sequence[Point]) -> None:
    for family in dict.fromkeys(p.variant.family for p in points):
        members = [p for p in points if p.variant.family == family]
        if family != FTOL_FAMILY:
            for p in pareto(members, lambda p: -p.psnr if p.psnr is not None else 0.0):
                p.pareto_psnr = True
        for p in pareto(members, lambda p: p.worst):
            p.pareto_max_error = True


def measure(size: tuple[int, int] = DEFAULT_SIZE, fmt: str = "565",
            selected: Sequence[Variant] | None = None,
            progress: Callable[[int, int, str], None] | None = None,
            engine: str = "batched") -> list[Point]:
    """Every variant's point (or those `selected`), with the Pareto fronts marked; the
    images drawn on `engine` (batched or scalar: the same pixels), the clocks always
    timed from the scalar engine's Trace."""
    width, height = size
    if not (4 <= width <= MAX_SIZE and 2 <= height <= MAX_SIZE):
        raise PentsimError(f"--size {width}x{height}: width 4..{MAX_SIZE}, height "
                           f"2..{MAX_SIZE}")
    if fmt not in FORMATS:
        raise PentsimError(f"format {fmt!r}: expected one of {', '.join(FORMATS)}")
    chosen = list(selected) if selected is not None else variants()
    runner = _Runner(fmt, engine)
    points: list[Point] = []
    textures_ = [v for v in chosen if v.family != FTOL_FAMILY]
    for k, v in enumerate(textures_):
        if progress is not None:
            progress(k, len(chosen), v.name)
        points.append(texture_point(v, width, height, runner))
    if any(v.family == FTOL_FAMILY for v in chosen):
        if progress is not None:
            progress(len(textures_), len(chosen), "fast_ftol, c_ftol")
        wanted = {v.method for v in chosen if v.family == FTOL_FAMILY}
        points += [p for p in ftol_points() if p.variant.method in wanted]
    if progress is not None:
        progress(len(chosen), len(chosen), "done")
    mark_pareto(points)
    return points


# ---- output ------------------------------------------------------------------------------------
def _cell(x: float | int | None, digits: int = 6) -> str:
    if x is None:
        return ""
    if isinstance(x, float) and np.isinf(x):
        return "inf"
    return str(x) if isinstance(x, int) else f"{x:.{digits}g}"


def write_csv(points: Sequence[Point], path: Path) -> None:
    with path.open("w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(CSV_COLUMNS)
        for p in points:
            v = p.variant
            rgb = list(p.max_error) if p.max_error and len(p.max_error) == 3 else ["", "", ""]
            out.writerow([v.name, v.family, v.method, v.texture, v.wood, v.octaves or "",
                          int(v.perspective), p.width or "", p.height or "",
                          "" if p.timed_row is None else p.timed_row, p.units, p.clocks,
                          _cell(p.per_unit), p.unit, _cell(p.psnr), _cell(p.worst),
                          *rgb, _cell(p.mean_abs_error), _cell(p.psnr_converged),
                          _cell(p.max_error_converged), p.twin_mismatches,
                          int(p.pareto_psnr), int(p.pareto_max_error)])


_COLORS = {"marble": "#1f77b4", "wood sqrt": "#8c564b", "wood linear": "#ff7f0e",
           PERSPECTIVE_FAMILY: "#2ca02c", FTOL_FAMILY: "#9467bd"}
_SHORT = {"affine": "affine", **{f"resetup{n}": f"every {n}" for n in RESETUP_SPANS},
          "quadratic": "quadratic", "divide": "FDIV"}
_PERSPECTIVE_MARKERS = {"affine": "v", "resetup8": "s", "resetup16": "D", "resetup32": "p",
                        "quadratic": "^", "divide": "*"}


def _series(points: Sequence[Point]) -> dict[tuple[str, str], list[Point]]:
    out: dict[tuple[str, str], list[Point]] = {}
    for p in points:
        out.setdefault((p.variant.family, p.variant.method), []).append(p)
    return out


def _panel(ax, points: Sequence[Point], value: Callable[[Point], float], flag: str,
           better_low: bool, converged: Callable[[Point], float | None] | None = None) -> None:
    for (family, method), members in _series(points).items():
        color = _COLORS.get(family, "k")
        xs = [p.per_unit for p in members]
        ys = [value(p) for p in members]
        if family == PERSPECTIVE_FAMILY:
            ax.scatter(xs, ys, marker=_PERSPECTIVE_MARKERS.get(method, "o"), s=70,
                       color=color, label=f"{family}: {METHOD_LABELS[method]}", zorder=3)
            for x, y in zip(xs, ys):
                ax.annotate(_SHORT.get(method, method), (x, y), textcoords="offset points",
                            xytext=(7, -3), fontsize=7, color=color)
            continue
        every, first = method == "every", method == "first"
        ax.plot(xs, ys, ls="--" if every else ":" if first else "-",
                marker="s" if first else "o", ms=6, color=color,
                mfc="white" if every or first else color, lw=1.2,
                label=f"{family}: {METHOD_LABELS[method]}, 1-5 octaves", zorder=3)
        for p, x, y in zip(members, xs, ys):
            ax.annotate(str(p.variant.octaves), (x, y), textcoords="offset points",
                        xytext=(4, 4), fontsize=7, color=color)
    for family in dict.fromkeys(p.variant.family for p in points):
        front = sorted((p for p in points if p.variant.family == family and getattr(p, flag)),
                       key=lambda p: p.per_unit)
        if not front:
            continue
        ax.plot([p.per_unit for p in front], [value(p) for p in front], color="k", lw=0.8,
                ls=":", drawstyle="steps-post", zorder=2)
        ax.scatter([p.per_unit for p in front], [value(p) for p in front], s=140,
                   facecolors="none", edgecolors="k", lw=1.0, zorder=4)
    ax.scatter([], [], s=140, facecolors="none", edgecolors="k",
               label="Pareto front of its family (dotted)")
    if converged is not None:
        for (family, method), members in _series(points).items():
            if method != "average" or family == PERSPECTIVE_FAMILY:
                continue
            ys = [converged(p) for p in members]
            if any(y is None for y in ys):
                continue
            ax.plot([p.per_unit for p in members], ys, ls="-.", marker="x", ms=5, lw=0.8,
                    alpha=0.6, color=_COLORS.get(family, "k"),
                    label=f"{family}, averaged: against the {REFERENCE_OCTAVES}-octave ideal "
                          "(what more octaves buy)", zorder=2)
    ax.set_xscale("log")
    ax.grid(alpha=0.3, which="both")
    if better_low:
        ax.set_ylim(bottom=0)


def draw(points: Sequence[Point], path: Path) -> None:
    """Three panels: PSNR and max error against clocks per pixel, and the ftol pair."""
    from matplotlib.ticker import FuncFormatter

    from pentsim.charts import pyplot

    plt = pyplot()
    tex = [p for p in points if p.variant.family != FTOL_FAMILY]
    ftol = [p for p in points if p.variant.family == FTOL_FAMILY]
    fig, axes = plt.subplots(1, 3, figsize=(19, 7.5), width_ratios=(1.3, 1.3, 0.8))
    plain = FuncFormatter(lambda value, _: f"{value:g}")
    size = f"{tex[0].width}x{tex[0].height}" if tex else ""
    if tex:
        finite = [p.psnr for p in tex if p.psnr is not None and np.isfinite(p.psnr)]
        _panel(axes[0], tex, lambda p: p.psnr if p.psnr is not None and np.isfinite(p.psnr)
               else max(finite, default=0.0) + 5, "pareto_psnr", False,
               lambda p: p.psnr_converged)
        axes[0].set(xlabel="P55C clocks per pixel (full model, warm, log scale)",
                    ylabel="PSNR against the float ideal (dB; higher is better)",
                    title=f"speed against accuracy: PSNR ({size} images)")
        _panel(axes[1], tex, lambda p: p.worst, "pareto_max_error", True)
        axes[1].set(xlabel="P55C clocks per pixel (full model, warm, log scale)",
                    ylabel="max error against the float ideal (colour code units, worst "
                           "channel; lower is better)",
                    title="speed against accuracy: largest error")
        for ax in axes[:2]:
            ax.xaxis.set_major_formatter(plain)
            ax.xaxis.set_minor_formatter(plain)
            ax.tick_params(axis="x", which="minor", labelsize=7)
        handles, labels = axes[0].get_legend_handles_labels()
        fig.legend(handles, labels, fontsize=7.5, loc="lower left", ncol=3,
                   bbox_to_anchor=(0.01, 0.0), frameon=False)
    ax = axes[2]
    for p in ftol:
        ax.scatter([p.per_unit], [p.worst], s=90, marker="o", color=_COLORS[FTOL_FAMILY],
                   edgecolors="k" if p.pareto_max_error else "none", lw=1.5, zorder=3)
        ax.scatter([p.per_unit], [p.mean_abs_error], s=60, marker="o", facecolors="white",
                   edgecolors=_COLORS[FTOL_FAMILY], zorder=3)
        ax.annotate(f"{METHOD_LABELS[p.variant.method]}\n{p.per_unit:.1f} clocks, max "
                    f"{p.worst:.3g}, mean {p.mean_abs_error:.3g}", (p.per_unit, p.worst),
                    textcoords="offset points", xytext=(6, -28), fontsize=7)
    ax.scatter([], [], s=90, color=_COLORS[FTOL_FAMILY], label="max |result - x|")
    ax.scatter([], [], s=60, facecolors="white", edgecolors=_COLORS[FTOL_FAMILY],
               label="mean |result - x|")
    ax.scatter([], [], s=90, facecolors="none", edgecolors="k", lw=1.5,
               label="Pareto front (max error)")
    if ftol:
        top = max(p.per_unit for p in ftol)
        ax.set_xlim(0, 1.6 * top)
    ax.set_ylim(0, 1.2)
    ax.set(xlabel="P55C clocks per conversion (call through RET, warm)",
           ylabel="error against the exact value (integer units)",
           title=f"float to int ({FTOL_VALUES} float32s in (-1000, 1000),\n"
                 "and the halves from -8 to 8)")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout(rect=(0, 0.17, 1, 1))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def chart_methods(out: Path, size: tuple[int, int] = DEFAULT_SIZE, fmt: str = "565",
                  selected: Sequence[Variant] | None = None,
                  progress: Callable[[int, int, str], None] | None = None,
                  engine: str = "batched") -> tuple[Path, Path, list[Point]]:
    """Measure, write methods_chart.csv and draw methods_chart.png in `out`."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise PentsimError(f"cannot create the output directory {out}: {e.strerror}") from None
    points = measure(size, fmt, selected, progress, engine)
    csv_path, png_path = out / CSV_NAME, out / PNG_NAME
    try:
        write_csv(points, csv_path)
        draw(points, png_path)
    except OSError as e:
        raise PentsimError(f"cannot write in {out}: {e.strerror}") from None
    return png_path, csv_path, points


# ---- the command -------------------------------------------------------------------------------
class _Progress:
    """A progress line on stderr (a terminal only), once the run has taken a second."""

    def __init__(self) -> None:
        self.start, self.shown = time.perf_counter(), False

    def __call__(self, done: int, total: int, what: str) -> None:
        if not sys.stderr.isatty() or time.perf_counter() - self.start < 1.0:
            return
        self.shown = True
        sys.stderr.write(f"\r\033[Kmethods chart {done}/{total}: {what}")
        sys.stderr.flush()

    def finish(self) -> None:
        if self.shown:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def parse_size(text: str) -> tuple[int, int]:
    w, sep, h = text.lower().partition("x")
    if not sep or not w.strip().isdigit() or not h.strip().isdigit():
        raise PentsimError(f"--size {text!r}: write WIDTHxHEIGHT, e.g. 64x48")
    return int(w), int(h)


def _methods_command(args: argparse.Namespace) -> int:
    progress = _Progress()
    try:
        png, csv_path, points = chart_methods(Path(args.out), parse_size(args.size),
                                              args.format, progress=progress,
                                              engine=args.engine)
    finally:
        progress.finish()
    bad = [p.variant.name for p in points if p.twin_mismatches]
    print(f"wrote {png}")
    print(f"wrote {csv_path} (the data the chart is drawn from)")
    if bad:
        print("error: the asm and its exact twin differ for " + ", ".join(bad),
              file=sys.stderr)
        return 1
    return 0


def add_methods_parser(charts: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `methods` under `pentsim chart` (pass this to
    `pentsim.charts.simulator.add_parser` as one of its `more`)."""
    p = charts.add_parser(
        "methods", help="clocks per pixel against error, per texture method variant",
        description="Draw every texture method variant (marble and wood with 1-5 octaves, "
                    "wood linear and sqrt, even-pixel averaging or every pixel, six "
                    "perspective methods) with the asm on the simulator, and chart P55C "
                    "clocks per pixel (full model) against PSNR and max error from the float "
                    "ideal, with fast_ftol beside C's truncation and each family's Pareto "
                    "front. Writes methods_chart.png and the CSV it is drawn from.")
    p.add_argument("--out", default="docs", metavar="DIR",
                   help="directory for methods_chart.png and .csv (default docs/)")
    p.add_argument("--size", default=f"{DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]}", metavar="WxH",
                   help=f"image drawn per variant (default {DEFAULT_SIZE[0]}x"
                        f"{DEFAULT_SIZE[1]}; width 4..{MAX_SIZE})")
    p.add_argument("--format", default="565", choices=FORMATS,
                   help="16-bit pixel format (default 565)")
    p.add_argument("--engine", default="batched", choices=ENGINES,
                   help="draw the images with every row a lane of one batch (default) or "
                        "row by row on the scalar interpreter: the same pixels; the clocks "
                        "are timed from the scalar engine's Trace either way")
    p.set_defaults(handler=_methods_command)
    return p


__all__ = ["CSV_COLUMNS", "Call", "Point", "Variant", "add_methods_parser", "chart_methods",
           "draw", "ftol_points", "ftol_values", "mark_pareto", "measure", "pareto",
           "row_calls", "twin_row", "variants", "variants_program", "write_csv"]
