"""Where the article's methods stop working, measured by running the listings on pentsim.

Each method in the article is right inside a range and wrong outside it: fast_ftol rounds
where C truncates and gives 80000000h past 2^31; the Z-buffer template keeps Z in a 16.16
dword and compares 16-bit words; section #4 keeps Z constant over the last three pixels;
the perspective set-up holds U and V in 10.22 fixed point and steps them affinely or
quadratically; x87 code after MMX code needs EMMS. Each sweep here runs the asm (so the
numbers are what the listing computes, not what we think it computes) and sets it beside
the numpy reference of the article's C or the float ideal. tests/charts/test_stability.py
asserts where each one breaks, with the breaking point derived by hand; the figures in
docs/stability_*.png are drawn from the same functions by tools/stability_figures.py.

Everything is deterministic: fixed scenes, and a fixed seed where scenes are drawn at random.
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pentsim import load
from pentsim.exec.machine import Machine
from pentsim.listings import listing
from pentsim.masm import assemble_text
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program
from pentsim.reference import ftol as ftol_ref
from pentsim.reference import perspective as persp_ref
from pentsim.reference import zbuffer as zbuf_ref

MASK32 = 0xFFFFFFFF


@functools.cache
def _program(path: Path) -> Program:
    return load(path)


def _dword(value: int) -> bytes:
    return struct.pack("<I", int(value) & MASK32)


def _s32(value: int) -> int:
    value = int(value) & MASK32
    return value - (1 << 32) if value & 0x80000000 else value


# ---- fast_ftol ----------------------------------------------------------------------------
IE = 0x0001  # status word: invalid operation
INDEFINITE = -(2**31)  # 80000000h


@dataclass(frozen=True)
class FtolSweep:
    """The article's fast_ftol (asm/article/fast_ftol.asm) beside C's conversion
    (asm/kernels/c_ftol.asm: FNSTCW / FLDCW chop / FISTP / FLDCW, as MSVC's _ftol does it),
    each called cdecl with the float32's bits on a freshly reset FPU.

    `nearest` is fast_ftol's EAX (FISTP under the default control word: round to nearest
    even), `chop` is c_ftol's (truncation). `*_invalid` is the IE flag after the call: it
    tells the integer indefinite apart from a genuine -2^31, which has the same bits.
    """

    x: np.ndarray  # float32
    nearest: np.ndarray  # int64
    nearest_invalid: np.ndarray  # bool
    chop: np.ndarray  # int64
    chop_invalid: np.ndarray  # bool

    @property
    def reference_nearest(self) -> np.ndarray:
        return ftol_ref.fast_ftol(self.x).astype(np.int64)

    @property
    def reference_chop(self) -> np.ndarray:
        return ftol_ref.c_ftol(self.x).astype(np.int64)


def _convert(path: Path, entry: str, xs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    machine = Machine(_program(path))
    result, invalid = np.zeros(len(xs), np.int64), np.zeros(len(xs), bool)
    for i, bits in enumerate(xs.view(np.uint32)):
        machine.state.fpu_reset()  # FNINIT: default control word, the last call's flags gone
        machine.call(entry, args=[int(bits)])
        result[i] = _s32(machine.state.gpr[0])  # EAX
        invalid[i] = bool(machine.state.status_word() & IE)
    return result, invalid


def ftol_sweep(values: Iterable[float] | np.ndarray) -> FtolSweep:
    """Convert each value (taken as float32) with both routines."""
    xs = np.asarray(list(values) if not isinstance(values, np.ndarray) else values,
                    dtype=np.float32)
    return FtolSweep(xs, *_convert(listing("article/fast_ftol.asm"), "_fast_ftol", xs),
                     *_convert(listing("kernels/c_ftol.asm"), "_c_ftol", xs))


def float32_neighbours(x: float, ulps: int) -> np.ndarray:
    """The float32 values from `ulps` steps below float32(x) to `ulps` steps above, in order."""
    f = np.float32(x)
    below = [f]
    above: list[np.float32] = []
    for _ in range(ulps):
        below.append(np.nextafter(below[-1], np.float32(-np.inf)))
        above.append(np.nextafter(above[-1] if above else f, np.float32(np.inf)))
    return np.array(below[::-1] + above, dtype=np.float32)


@dataclass(frozen=True)
class FtolEdges:
    """Where FISTP m32 stops giving a value: the last valid and first invalid float32s."""

    largest_valid: float  # the largest float32 that converts without IE
    first_invalid_above: float  # the next float32 up: 80000000h and IE
    smallest_valid: float  # the most negative float32 that converts without IE
    first_invalid_below: float


def ftol_range_edges(ulps: int = 4) -> FtolEdges:
    """Find the int32 range edges by running fast_ftol on the float32s around +-2^31."""
    up = ftol_sweep(float32_neighbours(2.0**31, ulps))
    down = ftol_sweep(float32_neighbours(-(2.0**31), ulps))
    k = int(np.argmax(up.nearest_invalid))  # the first invalid, going up
    j = len(down.x) - 1 - int(np.argmax(down.nearest_invalid[::-1]))  # the last, going up
    if not up.nearest_invalid[k] or k == 0 or not down.nearest_invalid[j] or j + 1 == len(down.x):
        raise PentsimError(f"the int32 range edge is not within {ulps} ulps of 2^31")
    return FtolEdges(float(up.x[k - 1]), float(up.x[k]), float(down.x[j + 1]),
                     float(down.x[j]))


def ftol_first_difference(start: float, ulps: int) -> float | None:
    """The first float32 at or above `start` (within `ulps` steps) where fast_ftol and C's
    truncation give different integers; None if there is none in the window."""
    xs = float32_neighbours(start, ulps)[ulps:]
    s = ftol_sweep(xs)
    differ = np.flatnonzero(s.nearest != s.chop)
    return float(xs[differ[0]]) if len(differ) else None


# ---- Z-buffer: 16.16 Z past 16 bits (section #2) ------------------------------------------
@dataclass(frozen=True)
class ZWrapSweep:
    """One scanline of the Z-buffer template (asm/article/zbuf_scanline.asm) whose Z runs
    past the 16-bit integer range, beside the article's C z_buffer() and the ideal.

    Pixel i's intended depth is `z[i]` = z_start + i*dz (16.16, as an unbounded integer).
    `depth` is the 16-bit Z the template compares and stores: read from a run over an empty
    Z-buffer (7FFFh), where every pixel with a smaller Z is written and 7FFFh is left only
    where the new Z is 7FFFh itself. `drawn` is where the template draws over a surface at
    `surface` (a second run); `c_drawn` the same for the article's C z_buffer() (32-bit
    `long`, pentsim.reference.zbuffer.c_z_buffer); `ideal_drawn` the depth test on the
    unbounded Z. `saturated` is what the 16-bit depth would be if the pack saturated the
    whole Z (clamped to -32768..32767) rather than wrapping: the behaviour PACKSSDW's name
    suggests, which the template never gets.
    """

    z: np.ndarray  # int64, 16.16
    depth: np.ndarray  # int16
    drawn: np.ndarray  # bool
    c_depth: np.ndarray  # int16: what C's (z_start >> 16) gives, 32-bit long
    c_drawn: np.ndarray  # bool
    ideal_drawn: np.ndarray  # bool
    surface: int

    @property
    def saturated(self) -> np.ndarray:
        return np.clip(self.z >> 16, -32768, 32767).astype(np.int16)

    def first_wrong(self) -> int | None:
        """The first pixel whose drawn/hidden decision differs from the ideal."""
        wrong = np.flatnonzero(self.drawn != self.ideal_drawn)
        return int(wrong[0]) if len(wrong) else None


def _scanline_run(machine: Machine, z_start: int, dz: int, n: int, zbuf: np.ndarray,
                  colors: np.ndarray, screen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    for name, value in (("z_start", z_start), ("dz", dz), ("n_pixels", n), ("x0", 0)):
        machine.write(name, _dword(value))
    machine.write("zbuf", zbuf.astype(np.int16))
    machine.write("colors", colors.astype(np.uint16))
    machine.write("screen", screen.astype(np.uint16))
    machine.call("zbuf_scanline")
    return machine.read("screen", dtype=np.uint16)[:n], machine.read("zbuf", dtype=np.int16)[:n]


MAXPIX = 256  # the scanline wrapper's buffers (zbuf_scanline.asm, MAXPIX)
_NEW, _OLD = 1, 0  # the colour a drawn pixel gets, and the screen's colour before


def zbuffer_wrap_sweep(z_start: int, dz: int, n: int = MAXPIX, surface: int = 16384) -> ZWrapSweep:
    """Run one scanline of `n` pixels from `z_start` in steps of `dz` (both 16.16 dwords)."""
    if not 1 <= n <= MAXPIX:
        raise PentsimError(f"a scanline has 1 .. {MAXPIX} pixels, not {n}")
    machine = Machine(_program(listing("article/zbuf_scanline.asm")))
    colors = np.full(MAXPIX + 4, _NEW, np.uint16)
    screen = np.full(MAXPIX + 4, _OLD, np.uint16)
    z = _s32(z_start) + np.arange(n, dtype=np.int64) * _s32(dz)
    _, depth = _scanline_run(machine, z_start, dz, n, np.full(MAXPIX + 4, 0x7FFF, np.int16),
                             colors, screen)
    scene = np.full(MAXPIX + 4, surface, np.int16)
    drawn_screen, _ = _scanline_run(machine, z_start, dz, n, scene, colors, screen)
    c_screen, c_zbuf = zbuf_ref.c_z_buffer(screen[:n], colors[:n], np.full(n, 0x7FFF, np.int16),
                                           _s32(z_start), _s32(dz), n)
    c_drawn_screen, _ = zbuf_ref.c_z_buffer(screen[:n], colors[:n], scene[:n], _s32(z_start),
                                            _s32(dz), n)
    return ZWrapSweep(z=z, depth=depth, drawn=drawn_screen == _NEW, c_depth=c_zbuf,
                      c_drawn=c_drawn_screen == _NEW, ideal_drawn=(z >> 16) < surface,
                      surface=surface)


# ---- Z-buffer: section #4's constant Z over the end pixels --------------------------------
END_GROUPS = 1  # the documented scene: one group of four, then three end pixels
END_Z = 99 << 16  # 16.16 Z of the first end pixel (pixel 4), an integer depth
END_SURFACE = 100  # the Z-buffer holds a surface one depth unit behind it


@dataclass(frozen=True)
class EndPixelSweep:
    """The three end pixels of a scanline (sections #3/#4) against per-pixel Z, over dz.

    The scene: a span of 4*groups + 3 pixels whose first end pixel has Z = `end_z`
    (z_start = end_z - 4*groups*dz), drawn over a Z-buffer holding a surface at `surface`.
    `template[d, j]` says whether the template (asm/article/zbuf_scanline.asm) draws end
    pixel j at dz = `dz[d]`; `per_pixel[d, j]` whether the article's C z_buffer() does
    (Z stepped for every pixel). `groups_agree[d]` checks the pixels drawn four at a time.
    """

    dz: np.ndarray  # int64, 16.16
    template: np.ndarray  # bool (len(dz), 3)
    per_pixel: np.ndarray  # bool (len(dz), 3)
    groups_agree: np.ndarray  # bool (len(dz),)

    def first_difference(self) -> tuple[int, int] | None:
        """(dz, end pixel j) of the first dz where any end pixel's decision differs."""
        for d in range(len(self.dz)):
            differ = np.flatnonzero(self.template[d] != self.per_pixel[d])
            if len(differ):
                return int(self.dz[d]), int(differ[0])
        return None


def end_pixel_sweep(dzs: Iterable[int], end_z: int = END_Z, surface: int = END_SURFACE,
                    groups: int = END_GROUPS, machine: Machine | None = None) -> EndPixelSweep:
    """Run the end-pixel scene (see `EndPixelSweep`) once per dz, asm beside the C."""
    dz_list = [int(d) for d in dzs]
    machine = machine or Machine(_program(listing("article/zbuf_scanline.asm")))
    n = 4 * groups + 3
    colors = np.full(MAXPIX + 4, _NEW, np.uint16)
    screen = np.full(MAXPIX + 4, _OLD, np.uint16)
    scene = np.full(MAXPIX + 4, surface, np.int16)
    template = np.zeros((len(dz_list), 3), bool)
    per_pixel = np.zeros((len(dz_list), 3), bool)
    groups_agree = np.zeros(len(dz_list), bool)
    for d, dz in enumerate(dz_list):
        z_start = end_z - 4 * groups * dz
        got, _ = _scanline_run(machine, z_start, dz, n, scene, colors, screen)
        want, _ = zbuf_ref.c_z_buffer(screen[:n], colors[:n], scene[:n], _s32(z_start),
                                      _s32(dz), n)
        template[d], per_pixel[d] = got[-3:] == _NEW, want[-3:] == _NEW
        groups_agree[d] = np.array_equal(got[:-3], want[:-3])
    return EndPixelSweep(np.array(dz_list, np.int64), template, per_pixel, groups_agree)


def end_pixel_mismatch_rate(dzs: Sequence[int], scenes: int = 200, seed: int = 1998) -> np.ndarray:
    """The fraction of end-pixel decisions that differ from per-pixel Z, for each dz, over
    random scenes: the first end pixel's Z has a uniform random 16-bit fraction above 1000.0,
    and the surface behind it is 1, 2 or 3 depth units further (uniform)."""
    rng = np.random.default_rng(seed)
    fractions = rng.integers(0, 1 << 16, scenes)
    gaps = rng.integers(1, 4, scenes)
    machine = Machine(_program(listing("article/zbuf_scanline.asm")))
    wrong = np.zeros(len(dzs))
    for frac, gap in zip(fractions, gaps):
        end_z = (1000 << 16) + int(frac)
        s = end_pixel_sweep(dzs, end_z, 1000 + int(gap), machine=machine)
        wrong += (s.template != s.per_pixel).mean(axis=1)
    return wrong / scenes


# ---- 10.22 U, V: leaving the range ---------------------------------------------------------
class _PerspectiveRunner:
    """perspective_setup.asm on one machine: set up U (and V = 0), run, read U per pixel."""

    MAX_ITER = 64  # perspective_setup.asm, MAX_ITER

    def __init__(self) -> None:
        self.machine = Machine(_program(listing("kernels/perspective_setup.asm")))
        for name in ("v", "dv", "ddv"):
            self.machine.write(name, _dword(0))

    def run(self, u: int, du: int, ddu: int, n_iter: int) -> tuple[np.ndarray, np.ndarray]:
        """(pixel numbers, U as int32 10.22) for pixels 1, 3, 5, ..., 4*n_iter - 1."""
        if not 1 <= n_iter <= self.MAX_ITER:
            raise PentsimError(f"perspective_setup runs 1 .. {self.MAX_ITER} iterations "
                               f"(4 .. {4 * self.MAX_ITER} pixels), not {n_iter}")
        m = self.machine
        for name, value in (("u", u), ("du", du), ("ddu", ddu), ("n_iter", n_iter)):
            m.write(name, _dword(value))
        m.call("perspective_setup")
        q = m.read("uv_out", 16 * n_iter, dtype=np.uint64)[0::2]  # the U qword of each k
        high = (q >> np.uint64(32)).astype(np.uint32)  # pixel 4k+1
        low = (q & np.uint64(MASK32)).astype(np.uint32)  # pixel 4k+3
        u_out = np.stack([high, low], axis=1).reshape(-1).view(np.int32)
        return persp_ref.pair_pixels(n_iter).reshape(-1), u_out


@dataclass(frozen=True)
class UVWrapSweep:
    """U of the tracked pixels (4k+1, 4k+3) as the asm steps it, beside the unbounded value
    of the same 10.22 numbers (u + n*du + n(n-1)/2*ddu without the mod 2^32)."""

    pixels: np.ndarray
    u: np.ndarray  # float texels, the asm's dwords read as signed 10.22
    exact: np.ndarray  # float texels, unbounded

    def first_wrap(self) -> int | None:
        """The first tracked pixel whose U is not its unbounded value."""
        off = np.flatnonzero(self.u != self.exact)
        return int(self.pixels[off[0]]) if len(off) else None


def uv_wrap_sweep(u: float, du: float, ddu: float, n_iter: int = 64) -> UVWrapSweep:
    """Step U from `u` texels by `du` per pixel, `du` by `ddu`; V is held at 0."""
    fu, fdu, fddu = (int(persp_ref.to_fixed(x)) for x in (u, du, ddu))
    pixels, got = _PerspectiveRunner().run(fu, fdu, fddu, n_iter)
    n = pixels.astype(object)  # Python ints: no wrap
    exact = np.array([fu + k * fdu + k * (k - 1) // 2 * fddu for k in n], dtype=np.float64)
    return UVWrapSweep(pixels, persp_ref.from_fixed(got), exact / persp_ref.ONE)


# ---- perspective: affine, sub-span re-setup, quadratic -------------------------------------
@dataclass(frozen=True)
class SpanScene:
    """A scanline across a plane in perspective: U(x) = a*x / (1 + g*x) texels at pixel x.

    1/w and U/w are linear in screen x, as for any plane; `a` is the texel step at the
    span's start (texels per pixel) and `g` the depth slope, the relative change of 1/w per
    pixel (1/w(x) = (1 + g*x)/w(0), so the start is 1 + g*L times as far as the end). With
    g > 0 the span runs from its far end towards the viewer and the texel step U'(x) =
    a/(1+g*x)^2 shrinks, so `a` is the densest point: a = 1 means no pixel steps more than
    one texel. Read from its other end the same span has slope -g/(1+g*L) and the same
    errors, so positive slopes cover both directions. V is held at 0: the V dwords are
    stepped by the same instructions and their error is the same function scaled.
    """

    a: float = 1.0
    g: float = 0.01

    def u(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        return self.a * x / (1.0 + self.g * x)


PERSPECTIVE_METHODS = ("affine", "resetup8", "resetup16", "resetup32", "quadratic")
METHOD_LABELS = {"affine": "affine (no ddu)", "resetup8": "affine, exact every 8 px",
                 "resetup16": "affine, exact every 16 px", "resetup32": "affine, exact every 32 px",
                 "quadratic": "quadratic (ddu)"}


def _check_length(length: int) -> None:
    if length % 4 or not 4 <= length <= 4 * _PerspectiveRunner.MAX_ITER:
        raise PentsimError(f"span lengths are multiples of 4 from 4 to "
                           f"{4 * _PerspectiveRunner.MAX_ITER} (four pixels per iteration), "
                           f"not {length}")


def _fixed(x: float) -> int:
    return int(persp_ref.to_fixed(x))


def perspective_u(method: str, scene: SpanScene, length: int,
                  runner: _PerspectiveRunner | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(tracked pixels, U in texels) of an L-pixel span drawn with `method`, run on the asm.

    * affine: U from the exact U(0), du = (U(L) - U(0)) / L, ddu = 0.
    * resetupN: the span cut into N-pixel sub-spans (the last may be shorter), each set up
      affinely from the exact U at its ends (the article's sub-span technique): one asm
      call per sub-span.
    * quadratic: u, du, ddu of the parabola through the exact U at 0, L/2 and L (the
      article does not say how ddu is found; this is the usual three-point choice).
    The asm tracks pixels 1 and 3 of each group of four (the even ones are averaged from
    them), so those are the pixels returned.
    """
    _check_length(length)
    runner = runner or _PerspectiveRunner()
    f = scene.u
    if method == "quadratic":
        h = length // 2
        f0, f1, f2 = (float(f(x)) for x in (0, h, length))
        c = (f2 - 2 * f1 + f0) / (2 * h * h)
        b = (f1 - f0) / h - c * h
        pixels, u = runner.run(_fixed(f0), _fixed(b + c), _fixed(2 * c), length // 4)
        return pixels, persp_ref.from_fixed(u)
    if method == "affine":
        step = length
    elif method.startswith("resetup") and method[7:].isdigit():
        step = int(method[7:])
    else:
        raise PentsimError(f"unknown perspective method {method}",
                           "methods: " + ", ".join(PERSPECTIVE_METHODS))
    pixels, us = [], []
    for start in range(0, length, step):
        n = min(step, length - start)
        u0, u1 = float(f(start)), float(f(start + n))
        p, u = runner.run(_fixed(u0), _fixed((u1 - u0) / n), 0, n // 4)
        pixels.append(p + start)
        us.append(persp_ref.from_fixed(u))
    return np.concatenate(pixels), np.concatenate(us)


def perspective_error(method: str, scene: SpanScene, length: int,
                      runner: _PerspectiveRunner | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(tracked pixels, U - exact U in texels) for one span."""
    pixels, u = perspective_u(method, scene, length, runner)
    return pixels, u - scene.u(pixels)


def max_error(method: str, scene: SpanScene, length: int,
              runner: _PerspectiveRunner | None = None) -> float:
    return float(np.max(np.abs(perspective_error(method, scene, length, runner)[1])))


def breaking_length(method: str, scene: SpanScene, lengths: Sequence[int],
                    limit: float = 1.0, runner: _PerspectiveRunner | None = None) -> int | None:
    """The first span length (of `lengths`, in order) whose max error exceeds `limit`."""
    runner = runner or _PerspectiveRunner()
    for length in lengths:
        if max_error(method, scene, length, runner) > limit:
            return int(length)
    return None


def perspective_grid(lengths: Sequence[int], slopes: Sequence[float],
                     methods: Sequence[str] = PERSPECTIVE_METHODS, a: float = 1.0) -> np.ndarray:
    """Max |U error| in texels, shape (len(methods), len(slopes), len(lengths))."""
    runner = _PerspectiveRunner()
    out = np.zeros((len(methods), len(slopes), len(lengths)))
    for i, method in enumerate(methods):
        for j, g in enumerate(slopes):
            for k, length in enumerate(lengths):
                out[i, j, k] = max_error(method, SpanScene(a, g), length, runner)
    return out


def affine_error_bound(scene: SpanScene, length: float) -> float:
    """The largest affine error over a continuous span, in closed form.

    With s = sqrt(1 + g*L): the chord of U(x) = a*x/(1+g*x) is furthest from it where
    U'(x) equals the chord's slope, at x* = (s - 1)/g, and the gap there is
    (a/g) * (1 - 1/s)^2. Used for the analytic curve on the figure.
    """
    s = np.sqrt(1.0 + scene.g * np.asarray(length, dtype=np.float64))
    return scene.a / scene.g * (1.0 - 1.0 / s) ** 2


def affine_breaking_length(scene: SpanScene, limit: float = 1.0) -> float:
    """The continuous span length at which the affine bound reaches `limit` texels:
    (a/g)(1 - 1/s)^2 = limit gives s = 1/(1 - sqrt(limit*g/a)) and L = (s^2 - 1)/g."""
    r = np.sqrt(limit * scene.g / scene.a)
    return float(np.inf) if r >= 1 else float(((1.0 / (1.0 - r)) ** 2 - 1.0) / scene.g)


@dataclass(frozen=True)
class Ripple:
    """The error and texel step along one span drawn with sub-span re-setup."""

    pixels: np.ndarray  # tracked pixels
    error: np.ndarray  # U - exact, texels
    step: np.ndarray  # (U[p+2] - U[p]) / 2 between consecutive tracked pixels: texels/pixel
    exact_step: np.ndarray  # the same for the exact U
    period: int


def ripple(scene: SpanScene, length: int, period: int) -> Ripple:
    """Sub-span re-setup every `period` pixels over an L-pixel span (the article's ripple)."""
    pixels, u = perspective_u(f"resetup{period}", scene, length)
    exact = scene.u(pixels)
    return Ripple(pixels, u - exact, np.diff(u) / 2, np.diff(exact) / 2, period)


# ---- x87 after MMX without EMMS -------------------------------------------------------------
_EMMS_PROBE = """\
.586
.MMX
.MODEL FLAT
.DATA
q       DQ    0123456789ABCDEFh
x_in    REAL4 1.5
y_out   REAL4 2 DUP(?)
.CODE
emms_probe PROC NEAR
{mmx}
{emms}
        fld   DWORD PTR x_in        ; the first x87 code after the MMX code
        fstp  DWORD PTR y_out
        fld   DWORD PTR x_in        ; and the same again
        fstp  DWORD PTR y_out+4
        ret
emms_probe ENDP
END
"""
X87_VALUE = 1.5


def emms_probe_source(n_mmx: int, emms: bool) -> str:
    """A listing: `n_mmx` MMX instructions, EMMS or not, then FLD x / FSTP y twice."""
    mmx = ["        movq  mm0, q"] + ["        paddd mm0, mm0"] * max(0, n_mmx - 1)
    return _EMMS_PROBE.format(mmx="\n".join(mmx[:n_mmx]),
                              emms="        emms" if emms else "")


@dataclass(frozen=True)
class EmmsCase:
    n_mmx: int
    emms: bool
    first: np.uint32  # the bits FSTP stored from the first FLD/FSTP pair
    second: np.uint32  # and from the second pair
    status: int  # the FPU status word after the run
    warnings: tuple[str, ...]
    clocks: int  # P55C full model, warm call

    @property
    def first_value(self) -> float:
        return float(np.array(self.first, np.uint32).view(np.float32))

    @property
    def second_value(self) -> float:
        return float(np.array(self.second, np.uint32).view(np.float32))


def emms_sweep(counts: Iterable[int]) -> list[EmmsCase]:
    """Run the probe for each count of MMX instructions, without and with EMMS."""
    from pentsim.timing import time_call

    cases = []
    for n in counts:
        for emms in (False, True):
            program = assemble_text(emms_probe_source(n, emms), f"<emms_probe n={n}>")
            run = program.run()
            y = run.array("y_out", np.uint32)
            timeline, _ = time_call(program, warm=True)
            cases.append(EmmsCase(n, emms, y[0], y[1], run.regs["fpu_sw"],
                                  tuple(run.warnings), timeline.clocks))
    return cases


__all__ = [
    "END_GROUPS", "END_SURFACE", "END_Z", "INDEFINITE", "METHOD_LABELS", "PERSPECTIVE_METHODS",
    "X87_VALUE", "EmmsCase", "EndPixelSweep", "FtolEdges", "FtolSweep", "Ripple", "SpanScene",
    "UVWrapSweep", "ZWrapSweep", "affine_breaking_length", "affine_error_bound",
    "breaking_length", "emms_probe_source", "emms_sweep", "end_pixel_mismatch_rate",
    "end_pixel_sweep", "float32_neighbours", "ftol_first_difference", "ftol_range_edges",
    "ftol_sweep", "max_error", "perspective_error", "perspective_grid", "perspective_u",
    "ripple", "uv_wrap_sweep", "zbuffer_wrap_sweep",
]
