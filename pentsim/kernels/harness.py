"""Run the texture kernels of `asm/kernels/passes.asm` on the simulator, scanline by scanline.

One `KernelMachine` assembles the program once, maps it with its tables written (for one
pixel format) and keeps screen and Z-buffer row buffers; every pass call reuses it, as a
renderer would. The routine-level methods (`octave`, `octave_uv`, `texture`) call one
asm routine with its inputs laid out in memory and return what it wrote, for tests;
`render` draws a whole `Scene` through the passes and returns the pixels.

Nothing here computes a pixel: the asm does, and `pentsim.reference.textures` says what
it should have computed.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from pentsim.exec import Machine
from pentsim.kernels.registry import DEFAULT_KERNELS, kernel_set
from pentsim.kernels.scene import MAX_SIZE, Scene, Span, SpanColumn
from pentsim.kernels.tables import tables
from pentsim.listings import listing
from pentsim.masm import Program, assemble

TURB_WORDS = 1024
ROW_WORDS = MAX_SIZE + 8  # a scanline, plus the template's reads past the end


@cache
def load_kernels(name: str = DEFAULT_KERNELS) -> Program:
    """The program of a kernel set (`registry.KERNEL_SETS`: "tuned" or "first"),
    assembled once per process (it takes about a second)."""
    return assemble(listing(kernel_set(name).listing))


@cache
def load_passes(path: Path | None = None) -> Program:
    """passes.asm assembled: the default (tuned) kernels, or the listing at `path`."""
    return assemble(path) if path is not None else load_kernels()


@dataclass
class RenderResult:
    pixels: np.ndarray  # (height, width) uint16, 565 or 555
    zbuf: np.ndarray | None  # (height, width) int16 after the render, with --zbuffer
    steps: int  # instructions executed
    seconds: float


class KernelMachine:
    """passes.asm mapped into a Machine with the tables of one pixel format."""

    def __init__(self, fmt: str = "565", program: Program | None = None):
        self.fmt = fmt
        self.machine = Machine(program if program is not None else load_passes())
        for name, data in tables(fmt).images(self.machine.program).items():
            self.machine.write(name, data)
        self.screen = self.machine.add_buffer("screen", 2 * ROW_WORDS)
        self.zrow = self.machine.add_buffer("zrow", 2 * ROW_WORDS)
        self.uv = self.machine.add_buffer("uvTable", 16 * (TURB_WORDS // 4))
        self.params = self.machine.add_buffer("perspParams", 4 * 6)
        self.steps = 0

    def call(self, entry: str, args: Sequence[int]) -> None:
        self.steps += self.machine.call(entry, [int(a) & 0xFFFFFFFF for a in args]).steps

    # ---- routine level (tests) -------------------------------------------------------
    def _turbulence(self, words: np.ndarray | None, n: int) -> None:
        data = np.zeros(n, dtype=np.uint16) if words is None else np.asarray(words, np.uint16)
        self.machine.write("turbulenceBuf", data)

    def _read_turbulence(self, n: int) -> np.ndarray:
        return self.machine.read("turbulenceBuf", 2 * n, dtype=np.uint16)

    def octave(self, u: int, v: int, du: int, dv: int, quads: int, octaves: int,
               buf: np.ndarray | None = None) -> np.ndarray:
        """SIMD_Octave into turbulenceBuf (holding `buf`, or zeros): the 4*quads words."""
        self._turbulence(buf, 4 * quads)
        base = self.machine.address("turbulenceBuf")
        self.call("SIMD_Octave", [u, v, du, dv, quads, base, octaves])
        return self._read_turbulence(4 * quads)

    def octave_uv(self, pairs_u: np.ndarray, pairs_v: np.ndarray, octaves: int,
                  buf: np.ndarray | None = None) -> np.ndarray:
        """SIMD_Octave_UV from a table of [U(4k+1), U(4k+3)] pairs (and V's)."""
        quads = len(pairs_u)
        self._write_uv(pairs_u, pairs_v)
        self._turbulence(buf, 4 * quads)
        base = self.machine.address("turbulenceBuf")
        self.call("SIMD_Octave_UV", [self.uv, quads, base, octaves])
        return self._read_turbulence(4 * quads)

    def _write_uv(self, pairs_u: np.ndarray, pairs_v: np.ndarray) -> None:
        """The uv_out layout: per group U(4k+3), U(4k+1), V(4k+3), V(4k+1) as dwords."""
        pu = np.asarray(pairs_u, dtype=np.int64) & 0xFFFFFFFF
        pv = np.asarray(pairs_v, dtype=np.int64) & 0xFFFFFFFF
        rows = np.stack([pu[:, 1], pu[:, 0], pv[:, 1], pv[:, 0]], axis=1).astype(np.uint32)
        self.machine.write(self.uv, rows)

    def write_uv(self, pairs_u: np.ndarray, pairs_v: np.ndarray) -> int:
        """Lay out a coordinate table ([U(4k+1), U(4k+3)] pairs, and V's) for the _UV
        routines; returns its address, their first argument."""
        self._write_uv(pairs_u, pairs_v)
        return self.uv

    def texture(self, entry: str, args: Sequence[int], turbulence: np.ndarray) -> np.ndarray:
        """Run a texture routine (SIMD_Wood_*, SIMD_Marble*, SIMD_Gray) with `turbulence`
        in turbulenceBuf; its last argument is the pixel count. Returns the colours."""
        n = int(args[-1])
        self._turbulence(turbulence, n)
        self.call(entry, args)
        return self._read_turbulence(n)

    # ---- pass level --------------------------------------------------------------------
    def pass_span(self, scene: Scene, span: Span, screen: int, zbuf: int = 0) -> None:
        """One pass call for `span`, writing to `screen` (through `zbuf` if nonzero): the
        entry and the variant's arguments come from the scene's registry row."""
        for name, value in pass_memory(span, zbuf).items():
            self.machine.write(name, _dword(value))
        self.call(*pass_call(scene, span, screen))

    def span_turbulence(self, scene: Scene, span: Span) -> np.ndarray:
        """What the pass's SIMD_Octave[_UV] leaves in turbulenceBuf for `span`, run by the
        asm alone (for lighting effect #2, which needs the turbulence the pass overwrote),
        with the pass's pixel-0 copy; Num_Pix words."""
        quads = (span.n + 3) // 4
        self._turbulence(None, 4 * quads)
        params, calls = turbulence_calls(scene, span, self.params, self.machine)
        if params is not None:
            self.machine.write(self.params, params)
        for entry, args in calls:
            self.call(entry, args)
        words = self._read_turbulence(4 * quads)
        words[0] = words[1]
        return words[:span.n]

    def render(self, scene: Scene, progress: Callable[[int, int], None] | None = None,
               with_turbulence: bool = False) -> tuple[RenderResult, np.ndarray | None]:
        """Draw `scene` row by row; returns the result and (if asked) the turbulence."""
        pixels, zbuf, turb = render_buffers(scene, self.fmt, with_turbulence)
        start, steps0 = time.perf_counter(), self.steps
        for y in range(scene.height):
            self._render_row(scene, y, pixels, zbuf, turb)
            if progress is not None:
                progress(y + 1, scene.height)
        result = RenderResult(pixels, zbuf, self.steps - steps0, time.perf_counter() - start)
        return result, turb

    def _render_row(self, scene: Scene, y: int, pixels: np.ndarray, zbuf: np.ndarray | None,
                    turb: np.ndarray | None) -> None:
        w = scene.width
        self.machine.write(self.screen, pixels[y])
        if zbuf is not None:
            self.machine.write(self.zrow, zbuf[y])
        for span in scene.row_spans(y):
            z = self.zrow + 2 * span.x0 if zbuf is not None else 0
            self.pass_span(scene, span, self.screen + 2 * span.x0, z)
            if turb is not None:
                turb[y, span.x0:span.x0 + span.n] = self.span_turbulence(scene, span)
        pixels[y] = self.machine.read(self.screen, 2 * w, dtype=np.uint16)
        if zbuf is not None:
            zbuf[y] = self.machine.read(self.zrow, 2 * w, dtype=np.int16)


def render_buffers(scene: Scene, fmt: str, with_turbulence: bool
                   ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """What a render on a machine with `fmt` tables starts from: the screen (the
    background with a Z-buffer, else 0), the Z-buffer (with one) and room for the
    turbulence (if asked). A scene in another format is a ValueError."""
    if scene.fmt != fmt:
        raise ValueError(f"this machine holds {fmt} tables, the scene wants {scene.fmt}")
    pixels = scene.background() if scene.zbuffer else np.zeros(
        (scene.height, scene.width), dtype=np.uint16)
    zbuf = scene.initial_zbuf() if scene.zbuffer else None
    turb = np.zeros((scene.height, scene.width), dtype=np.uint16) if with_turbulence \
        else None
    return pixels, zbuf, turb


def pass_memory(span: Span | SpanColumn, zbuf: int) -> dict[str, int]:
    """The variables a pass reads besides its arguments (passes.asm's scanlineOut): the
    Z-buffer pointer (0: none) and the span's 16.16 Z start and step (per row, from a
    SpanColumn)."""
    return {"z_buffer": zbuf, "z_start": span.z_start, "dz": span.dz}


def pass_call(scene: Scene, span: Span | SpanColumn, screen: int) -> tuple[str, list]:
    """The pass entry for `span` and its arguments, writing to `screen`: the entry and the
    variant's arguments come from the scene's registry row (a SpanColumn gives the
    coordinates as arrays, one per row)."""
    kind = scene.kind
    args = [*span.args(scene.perspective), span.n, screen, scene.pass_octaves,
            *kind.variant(scene.variant).pass_args]
    return kind.pass_entry(scene.perspective), args


def turbulence_calls(scene: Scene, span: Span | SpanColumn, params: int, machine
                     ) -> tuple[np.ndarray | None, list[tuple[str, list]]]:
    """The calls that leave a span's turbulence in turbulenceBuf (`span_turbulence`): the
    six perspective parameters to write at `params` first (None without perspective; a
    SpanColumn gives (6, rows)) and the (entry, arguments) to call. `machine` resolves
    symbols (a Machine or a Batch)."""
    quads = (span.n + 3) // 4
    base = machine.address("turbulenceBuf")
    if not scene.perspective:
        return None, [("SIMD_Octave", [span.u, span.v, span.du, span.dv, quads, base,
                                       scene.pass_octaves])]
    values = np.array([span.u, span.v, span.du, span.dv, span.ddu, span.ddv],
                      np.int64).astype(np.uint32)
    uv_out = machine.address("uv_out")
    return values, [("perspSetup", [params, 4 * quads]),
                    ("SIMD_Octave_UV", [uv_out, quads, base, scene.pass_octaves])]


def _dword(value: int) -> np.ndarray:
    return np.array([int(value) & 0xFFFFFFFF], dtype=np.uint32)
