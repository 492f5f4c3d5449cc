"""What a render shows: texture, size, view, perspective and Z-buffer, as per-span inputs.

A `Scene` is the one description that the asm harness, the exact twin and the float ideal
all read. It turns the view into what each pass call gets (`spans`: per scanline piece the
10.22 `u_init, v_init, du, dv[, ddu, ddv]` and the 16.16 `z_start, dz`) and into the exact
per-pixel coordinates and depths the ideal uses (`exact_uv`, `exact_z`).

The view: texel coordinates u = uc + s (X cos a - Y sin a) / w, v = vc + s (X sin a +
Y cos a) / w with X = x - W/2, Y = y - H/2 (pixel centres at integers), s = `view_texels`
/ W. Without perspective w = 1 and the mapping is affine, so the asm's linear stepping is
exact up to the 10.22 rounding of u_init and du. With perspective the plane recedes along
x, w = 1 + alpha (x / W - 1/2), and each span gets the article's quadratic approximation:
the parabola through the exact u at the span's first, middle and last pixel, written as
Table 1's (u, du, ddu) (U_p = u + p du + p(p-1)/2 ddu).

Spans: a pass handles at most 1024 pixels (turbulenceBuf), a perspective pass at most 256
(perspective_setup.asm's uv_out). Longer scanlines are cut into spans that restart from
the exact coordinates, the article's "sub-divide each long scanline into shorter
segments"; with perspective the cut is every `PERSPECTIVE_SPAN` = 32 pixels, because one
parabola cannot follow a receding plane for long (for the default plane its worst error
is 12 pixels over 256, 0.5 over 64, 0.08 over 32). Each span's pixel 0 copies pixel 1,
so the cuts show faintly: the article's "ripple".

Z-buffer scenes draw the texture plane z = 1000 + 400 X / W (16.16) over a screen that
holds a flat background colour and a Z-buffer that holds a second plane,
1000 - 400 X / W + 300 Y / H, so the texture shows on one side of a diagonal.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from pentsim.kernels import registry
from pentsim.kernels.tables import FORMATS, pack_rgb

UV_ONE = 1 << 22  # 10.22
Z_ONE = 1 << 16  # 16.16
MAX_SPAN = 1024
MAX_PERSPECTIVE_SPAN = 256
PERSPECTIVE_SPAN = 32
MAX_SIZE = 4096
BACKGROUND = (0x20, 0x30, 0x58)  # 8-bit RGB of the Z-buffer scenes' background
Z_CENTRE, Z_SLOPE, ZBUF_SLOPE_X, ZBUF_SLOPE_Y = 1000.0, 400.0, -400.0, 300.0


@dataclass(frozen=True)
class Span:
    """One pass call: pixels x0 .. x0+n-1 of row y, and the pass's fixed-point inputs."""

    y: int
    x0: int
    n: int
    u: int  # 10.22 of pixel x0, as an unsigned 32-bit value
    v: int
    du: int
    dv: int
    ddu: int  # 0 without perspective
    ddv: int
    z_start: int  # 16.16, unsigned 32-bit
    dz: int

    def args(self, perspective: bool) -> list[int]:
        """The pass's coordinate arguments: u, v, du, dv (then ddu, ddv in perspective)."""
        base = [self.u, self.v, self.du, self.dv]
        return base + [self.ddu, self.ddv] if perspective else base


@dataclass(frozen=True, eq=False)
class SpanColumn:
    """The span at x0 of several rows (every row of a scene is cut at the same x0s): the
    Span fields as arrays with one entry per row (int64 holding the unsigned 32-bit
    values), so a batch can give each row's pass call its own coordinates."""

    y: np.ndarray
    x0: int
    n: int
    u: np.ndarray
    v: np.ndarray
    du: np.ndarray
    dv: np.ndarray
    ddu: np.ndarray
    ddv: np.ndarray
    z_start: np.ndarray
    dz: np.ndarray

    def args(self, perspective: bool) -> list[np.ndarray]:
        """Span.args, one array per argument."""
        base = [self.u, self.v, self.du, self.dv]
        return base + [self.ddu, self.ddv] if perspective else base

    def row(self, k: int) -> Span:
        """The k-th row's Span."""
        return Span(int(self.y[k]), self.x0, self.n, *(int(getattr(self, f)[k]) for f in
                                                        ("u", "v", "du", "dv", "ddu", "ddv",
                                                         "z_start", "dz")))


@dataclass(frozen=True)
class Scene:
    texture: str  # a name in pentsim.kernels.registry
    width: int
    height: int
    octaves: int = 3
    fmt: str = "565"
    variant: str = "sqrt"  # for a texture with variants (wood); others ignore it
    perspective: bool = False
    zbuffer: bool = False
    centre: tuple[float, float] = (0.0, 0.0)
    span_texels: float | None = None  # texels across the width (None: the texture's own)
    angle: float = 0.0  # radians
    alpha: float = 0.8  # perspective: depth grows from 1 - alpha/2 to 1 + alpha/2 across
    perspective_span: int = PERSPECTIVE_SPAN  # pixels per perspective pass call

    def __post_init__(self) -> None:
        textures = registry.names()
        if self.texture not in textures:
            raise ValueError(f"texture {self.texture!r}: expected one of {', '.join(textures)}")
        if self.fmt not in FORMATS:
            raise ValueError(f"format {self.fmt!r}: expected one of {', '.join(FORMATS)}")
        variants = self.kind.variant_names or registry.variant_names()
        if self.variant not in variants:
            raise ValueError(f"variant {self.variant!r}: expected one of {', '.join(variants)}")
        if not (1 <= self.width <= MAX_SIZE and 1 <= self.height <= MAX_SIZE):
            raise ValueError(f"size {self.width}x{self.height}: each side must be 1..{MAX_SIZE}")
        if self.octaves < 1:
            raise ValueError(f"octaves {self.octaves}: at least 1")
        if not 1 <= self.perspective_span <= MAX_PERSPECTIVE_SPAN:
            raise ValueError(f"perspective span {self.perspective_span}: "
                             f"1..{MAX_PERSPECTIVE_SPAN} pixels")

    @property
    def kind(self) -> registry.Texture:
        """The texture's registry row: its passes, routines, twin and ideal."""
        return registry.texture(self.texture)

    @property
    def pass_octaves(self) -> int:
        """The octaves the passes run: the texture's own count if it fixes one (`noise`
        is one octave of turbulence whatever `octaves` says)."""
        return self.kind.octaves or self.octaves

    @property
    def view_texels(self) -> float:
        """Texels across the width: `span_texels`, or the texture's own view."""
        if self.span_texels is not None:
            return self.span_texels
        return self.kind.view_texels

    @property
    def scale(self) -> float:
        return self.view_texels / self.width

    # ---- exact geometry -----------------------------------------------------------------
    def _depth(self, x) -> np.ndarray:
        if not self.perspective:
            return np.ones_like(np.asarray(x, dtype=np.float64))
        return 1.0 + self.alpha * (np.asarray(x, dtype=np.float64) / self.width - 0.5)

    def uv_at(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """Exact texel coordinates at pixel positions (floats, broadcast)."""
        big_x = np.asarray(x, dtype=np.float64) - self.width / 2
        big_y = np.asarray(y, dtype=np.float64) - self.height / 2
        c, s, w = np.cos(self.angle), np.sin(self.angle), self._depth(x)
        u = self.centre[0] + self.scale * (big_x * c - big_y * s) / w
        v = self.centre[1] + self.scale * (big_x * s + big_y * c) / w
        return u, v

    def exact_uv(self) -> tuple[np.ndarray, np.ndarray]:
        y, x = np.mgrid[0:self.height, 0:self.width]
        return self.uv_at(x, y)

    def z_at(self, x, y) -> np.ndarray:
        """Depth of the texture plane (16.16 units; it does not vary with y)."""
        big_x, _ = np.broadcast_arrays(np.asarray(x, dtype=np.float64) - self.width / 2, y)
        return Z_CENTRE + Z_SLOPE * big_x / self.width

    def exact_z(self) -> np.ndarray:
        y, x = np.mgrid[0:self.height, 0:self.width]
        return self.z_at(x, y)

    # ---- what the passes get --------------------------------------------------------------
    @property
    def max_span(self) -> int:
        return self.perspective_span if self.perspective else MAX_SPAN

    def row_spans(self, y: int) -> list[Span]:
        return [column.row(0) for column in self.span_columns([y])]

    def spans(self) -> Iterator[Span]:
        columns = self.span_columns(range(self.height))
        for y in range(self.height):
            for column in columns:
                yield column.row(y)

    def span_columns(self, ys) -> list[SpanColumn]:
        """The spans of rows `ys`, one SpanColumn per x0 (in order along the row).

        Computed for all the rows at once, with the same floating-point operations per
        element as for one row (numpy's element-wise arithmetic, and one `polyfit` with a
        column per row, which fits each column as it fits it alone), so every row gets
        the same integers whichever rows it is computed with (tests/kernels/test_scene.py).
        """
        y = np.asarray(list(ys), dtype=np.int64)
        return [self._column(y, x0, min(self.max_span, self.width - x0))
                for x0 in range(0, self.width, self.max_span)]

    def _column(self, y: np.ndarray, x0: int, n: int) -> SpanColumn:
        u, du, ddu = self._steps(0, x0, n, y)
        v, dv, ddv = self._steps(1, x0, n, y)
        z0 = float(self.z_at(x0, 0))  # the plane's Z does not vary with y
        dz = Z_SLOPE / self.width
        rows = np.ones(len(y), np.int64)
        return SpanColumn(y, x0, n, u, v, du, dv, ddu, ddv, rows * _fixed(z0, Z_ONE),
                          rows * _fixed(dz, Z_ONE))

    def _steps(self, axis: int, x0: int, n: int, y: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(value, step, step of the step) of one coordinate along the span, 10.22, for
        each row of `y`."""
        rows = y[:, None]
        if not self.perspective:
            a, b = (self.uv_at(np.array([x0, x0 + 1])[None, :], rows))[axis].T
            return _fixed_rows(a, UV_ONE), _fixed_rows(b - a, UV_ONE), np.zeros(len(y),
                                                                                np.int64)
        last = max(n - 1, 1)
        p = np.array([0.0, last / 2, last])
        f = self.uv_at(x0 + p[None, :], rows)[axis]
        c2, c1, c0 = np.polyfit(p, f.T, 2)  # f(p) = c0 + c1 p + c2 p^2 through the 3 points
        ddu = 2 * c2
        return _fixed_rows(c0, UV_ONE), _fixed_rows(c1 + c2, UV_ONE), _fixed_rows(ddu, UV_ONE)

    # ---- what the screen and Z-buffer hold before the render ---------------------------
    def background(self) -> np.ndarray:
        r, g, b = BACKGROUND
        colour = pack_rgb(r & 0xF8, g & (0xFC if self.fmt == "565" else 0xF8), b & 0xF8,
                          self.fmt)
        return np.full((self.height, self.width), colour, dtype=np.uint16)

    def initial_zbuf(self) -> np.ndarray:
        y, x = np.mgrid[0:self.height, 0:self.width]
        z = (Z_CENTRE + ZBUF_SLOPE_X * (x - self.width / 2) / self.width
             + ZBUF_SLOPE_Y * (y - self.height / 2) / self.height)
        return np.floor(z).astype(np.int16)


def _fixed(x: float, one: int) -> int:
    """A real as fixed point with `one` = 1.0, rounded, as an unsigned 32-bit value."""
    return int(np.rint(float(x) * one)) & 0xFFFFFFFF


def _fixed_rows(x: np.ndarray, one: int) -> np.ndarray:
    """`_fixed` of every element (int64 arrays of the unsigned values)."""
    return np.rint(np.asarray(x, np.float64) * one).astype(np.int64) & 0xFFFFFFFF
