"""Twins of the method variants in `asm/kernels/variants/variants.asm`, and the geometry
the chart gives them.

* `simd_octave_every`: SIMD_Octave_Every, the turbulence at every pixel (no even-pixel
  averaging). Each pixel's noise is `noise.octave_noise` (the same block of
  instructions, `octave_every_noise.inc`, as octave_quad.inc's), then |n| >> (5 + o) and
  a wrapping PADDW into the buffer.
* `persp_divide`: perspDivide, the coordinates of pixels 4k+1, 4k+3 by x87 division.
  Every x87 operation rounds its exact result once to a 64-bit significand, to nearest
  even (the FNINIT control word 037Fh that the harness leaves in force); `x87_round`
  does that on exact rationals (`fractions.Fraction`), so the twin does not depend on the
  host's floating point. FISTP rounds to an integer, ties to even, and stores the integer
  indefinite 80000000h outside the int32 range.
* `scanline_every`, `scanline_divide`: what the passes woodPassEveryMMX /
  marblePassEveryMMX and woodPassDivideMMX / marblePassDivideMMX write to the screen,
  given the texture's twin (its registry row's `twin`: this module does not import the
  registry, which points at the twins).
* `divide_params`: the (au, bu, av, bv, c, d) of a span of a `Scene` in perspective, so
  that (au p + bu) / (c p + d) is the scene's exact U at the span's pixel p, in 10.22
  units; `affine_spans`: the scene's rows cut into N-pixel spans stepped affinely from
  the exact coordinates at their ends (the article's sub-span re-setup).

Like the rest of `pentsim.reference`, this never imports the simulator.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction

import numpy as np

from pentsim.kernels import tables as tab
from pentsim.kernels.scene import UV_ONE, Scene, Span
from pentsim.reference import lanes, noise, textures
from pentsim.reference.lanes import u32

SIGNIFICAND_BITS = 64  # precision control 11b (FNINIT)
INDEFINITE = -(2**31)


# ---- SIMD_Octave_Every --------------------------------------------------------------------
def simd_octave_every(t: tab.Tables, u: int, v: int, du: int, dv: int, quads: int,
                      octaves: int, buf: np.ndarray | None = None) -> np.ndarray:
    """SIMD_Octave_Every(u_init, v_init, du, dv, quads, buf, num_octaves): the buffer after.

    Octave o: pixel p at (u << o) + p (du << o), mod 2^32 (the asm's PADDD steps), and
    buf[p] += |n| >> (5 + o) with n the Q13 noise there.
    """
    out = np.zeros(4 * quads, dtype=np.int64) if buf is None else \
        np.asarray(buf, dtype=np.int64).copy()
    p = np.arange(4 * quads, dtype=np.int64)
    for o in range(octaves):
        uo, vo, duo, dvo = (u32(int(x) << o) for x in (u, v, du, dv))
        n = noise.octave_noise(t, u32(uo + p * duo), u32(vo + p * dvo))
        out = lanes.u16(out + lanes.psrlw(lanes.abs16(n), noise.TURB_SHIFT + o))
    return out.astype(np.uint16)


def scanline_every(twin: textures.Twin, variant: str, span: Span, octaves: int,
                   t: tab.Tables) -> np.ndarray:
    """The Num_Pix words woodPassEveryMMX / marblePassEveryMMX write (no pixel-0 copy)."""
    n = textures.align(span.n)
    if n == 0:
        return np.zeros(0, dtype=np.uint16)
    turb = simd_octave_every(t, span.u, span.v, span.du, span.dv, n // 4,
                             octaves).astype(np.int64)
    u = textures.linear_coords(span.u, span.du, n)
    v = textures.linear_coords(span.v, span.dv, n)
    colours = twin(u, v, turb, variant, t)
    return colours[:span.n].astype(np.uint16)


# ---- perspDivide ----------------------------------------------------------------------------
def x87_round(x: Fraction, bits: int = SIGNIFICAND_BITS) -> Fraction:
    """`x` rounded to a `bits`-bit significand, to nearest, ties to even (no exponent limit:
    the values here are far inside the extended range)."""
    if x == 0:
        return Fraction(0)
    a = abs(x)
    e = a.numerator.bit_length() - a.denominator.bit_length()  # 2^e <= a < 2^(e+2)
    if Fraction(2) ** e > a:
        e -= 1
    scale = Fraction(2) ** (e - bits + 1)  # the weight of the last significand bit
    m = round(a / scale)  # Fraction.__round__: ties to even
    r = m * scale
    return r if x > 0 else -r


def fistp(x: Fraction) -> int:
    """FISTP m32 under round-to-nearest: the int32, or the integer indefinite."""
    r = round(x)
    return r if -(2**31) <= r < 2**31 else INDEFINITE


def persp_divide(params: tuple[float, ...], quads: int) -> tuple[np.ndarray, np.ndarray]:
    """perspDivide(params, quads): [U(4k+1), U(4k+3)] and [V(...)] pairs, (quads, 2) int64.

    The asm's operations in its order, each rounded by `x87_round`:
    nu = (au p) + bu, nv = (av p) + bv, den = (c p) + d, q = 1 / den, U = nu q, V = nv q;
    p = 1, 3, 5, ... (exact).
    """
    au, bu, av, bv, c, d = (Fraction(float(x)) for x in params)
    rnd = x87_round
    pu = np.zeros((quads, 2), dtype=np.int64)
    pv = np.zeros((quads, 2), dtype=np.int64)
    for k in range(quads):
        for j in range(2):
            p = Fraction(4 * k + 2 * j + 1)
            nu = rnd(rnd(au * p) + bu)
            nv = rnd(rnd(av * p) + bv)
            q = rnd(1 / rnd(rnd(c * p) + d))
            pu[k, j] = fistp(rnd(nu * q))
            pv[k, j] = fistp(rnd(nv * q))
    return pu, pv


def params_block(params: tuple[float, ...]) -> np.ndarray:
    """The six REAL8s perspDivide reads, in its order."""
    return np.array([float(x) for x in params], dtype=np.float64)


def divide_params(scene: Scene, y: int, x0: int) -> tuple[float, ...]:
    """(au, bu, av, bv, c, d) for the span of row y starting at x0.

    The scene's view (pentsim.kernels.scene): u = uc + s (X cos a - Y sin a) / w with
    X = x - W/2, Y = y - H/2 and w = 1 + alpha (x / W - 1/2). With x = x0 + p,
    w = c p + d, c = alpha / W, d = 1 + alpha (x0 / W - 1/2), and
    u w = p (uc c + s cos a) + uc d + s ((x0 - W/2) cos a - Y sin a): U/w and 1/w are
    linear in p. au, bu, av, bv are scaled by 2^22 (10.22); without perspective
    (alpha = 0, w = 1) the division is by 1.
    """
    alpha = scene.alpha if scene.perspective else 0.0
    s, ang = scene.scale, scene.angle
    cos, sin = np.cos(ang), np.sin(ang)
    big_x0, big_y = x0 - scene.width / 2, y - scene.height / 2
    c = alpha / scene.width
    d = 1.0 + alpha * (x0 / scene.width - 0.5)
    uc, vc = scene.centre
    au = (uc * c + s * cos) * UV_ONE
    bu = (uc * d + s * (big_x0 * cos - big_y * sin)) * UV_ONE
    av = (vc * c + s * sin) * UV_ONE
    bv = (vc * d + s * (big_x0 * sin + big_y * cos)) * UV_ONE
    return float(au), float(bu), float(av), float(bv), float(c), float(d)


def scanline_divide(twin: textures.Twin, variant: str, params: tuple[float, ...], n_pix: int,
                    octaves: int, t: tab.Tables) -> np.ndarray:
    """The Num_Pix words woodPassDivideMMX / marblePassDivideMMX write."""
    n = textures.align(n_pix)
    if n == 0:
        return np.zeros(0, dtype=np.uint16)
    pu, pv = persp_divide(params, n // 4)
    buf = noise.simd_octave_uv(t, pu, pv, octaves)
    buf[0] = buf[1]
    u, v = textures.table_coords(pu), textures.table_coords(pv)
    turb = buf.astype(np.int64)
    colours = twin(u, v, turb, variant, t)
    return colours[:n_pix].astype(np.uint16)


# ---- affine spans over a perspective view -----------------------------------------------------
def affine_spans(scene: Scene, y: int, length: int | None) -> list[Span]:
    """Row y of `scene` cut into `length`-pixel spans (None: one span per row, up to the
    1024 of turbulenceBuf), each stepped affinely: u = the exact U at the span's first
    pixel, du = (exact U at x0 + n - exact U at x0) / n, ddu = 0 (the article's "at the
    start of each sub-scanline, the du, dv parameters are recalculated"). Without
    perspective these are the scene's own spans."""
    step = min(length or scene.width, 1024)
    spans = []
    for x0 in range(0, scene.width, step):
        n = min(step, scene.width - x0)
        (u0, u1), (v0, v1) = scene.uv_at(np.array([x0, x0 + n], dtype=np.float64), y)
        spans.append(Span(y, x0, n, _fixed(u0), _fixed(v0), _fixed((u1 - u0) / n),
                          _fixed((v1 - v0) / n), 0, 0, 0, 0))
    return spans


def scanline_affine(scene: Scene, span: Span, t: tab.Tables) -> np.ndarray:
    """What woodPassMMX / marblePassMMX write for an affine span of a perspective scene."""
    return textures.scanline(replace(scene, perspective=False), span, t)


def _fixed(x: float) -> int:
    return int(np.rint(float(x) * UV_ONE)) & 0xFFFFFFFF
