"""Draw a Scene with every scanline at once: the texture passes in a `Batch`, a lane a row.

`KernelMachine.render` runs the passes scanline by scanline on the scalar interpreter;
`BatchKernelMachine.render` makes each scanline a lane of one `pentsim.exec.batch.Batch`
(up to `BLOCK` rows at a time, to bound memory: about 120 KiB a lane) and makes every
pass call once for all of them. A row's spans all have the same x0 and length as every
other row's (`Scene.row_spans` depends only on the width), so span j of every row is one
batch call whose coordinates differ per lane. The calls, their arguments and the variables
they read are `harness.pass_call`, `pass_memory` and `turbulence_calls`, the scalar
harness's own, so the two engines draw from the same description and must give the same
pixels (tests/kernels/test_batched.py compares them with each other and with the twins).

A frame of more than `BLOCK` rows is cut into blocks of nearly equal size; the last block
is padded to the lane count by repeating its last row (a batch's lane count is fixed when
it is built), and the padding's pixels and steps are dropped.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from pentsim.exec.batch import Batch
from pentsim.exec.faults import ExecFault
from pentsim.kernels.harness import (
    ROW_WORDS,
    TURB_WORDS,
    RenderResult,
    load_passes,
    pass_call,
    pass_memory,
    render_buffers,
    turbulence_calls,
)
from pentsim.kernels.scene import Scene, SpanColumn
from pentsim.kernels.tables import tables
from pentsim.masm import Program

BLOCK = 512  # rows per batch


class BatchKernelMachine:
    """passes.asm in a Batch with the tables of one pixel format: one lane per scanline."""

    def __init__(self, fmt: str = "565", program: Program | None = None, block: int = BLOCK,
                 buffers: Mapping[str, int] | None = None):
        self.fmt = fmt
        self.program = program if program is not None else load_passes()
        self.block = block
        self.extra = dict(buffers or {})  # more named buffers: name -> size
        self.buffers: dict[str, int] = {}  # their addresses
        self.batch: Batch | None = None
        self.steps = 0
        self.scalar_steps = 0  # lane-steps the batch ran lane by lane (its fallback)

    def prepare(self, lanes: int) -> Batch:
        """The batch of `lanes` lanes with the harness's tables and buffers (the same names,
        sizes and order as KernelMachine's, so the same addresses), then the extra ones;
        made again only when the lane count changes."""
        if self.batch is None or self.batch.lanes != lanes:
            b = Batch(self.program, lanes)
            for name, data in tables(self.fmt).images(self.program).items():
                b.write(name, data)
            self.screen = b.add_buffer("screen", 2 * ROW_WORDS)
            self.zrow = b.add_buffer("zrow", 2 * ROW_WORDS)
            b.add_buffer("uvTable", 16 * (TURB_WORDS // 4))
            self.params = b.add_buffer("perspParams", 4 * 6)
            self.buffers = {name: b.add_buffer(name, size) for name, size in self.extra.items()}
            self.batch = b
        return self.batch

    def render(self, scene: Scene, progress: Callable[[int, int], None] | None = None,
               with_turbulence: bool = False) -> tuple[RenderResult, np.ndarray | None]:
        """Draw `scene` (as KernelMachine.render) with every row a lane."""
        pixels, zbuf, turb = render_buffers(scene, self.fmt, with_turbulence)
        start, steps0 = time.perf_counter(), self.steps
        blocks = -(-scene.height // self.block)
        lanes = -(-scene.height // blocks)  # blocks of nearly equal size: little padding
        for y0 in range(0, scene.height, lanes):
            rows = list(range(y0, min(y0 + lanes, scene.height)))
            self._render_rows(scene, rows, lanes, pixels, zbuf, turb, progress)
        result = RenderResult(pixels, zbuf, self.steps - steps0, time.perf_counter() - start)
        return result, turb

    def _render_rows(self, scene: Scene, rows: list[int], lanes: int, pixels: np.ndarray,
                     zbuf: np.ndarray | None, turb: np.ndarray | None,
                     progress: Callable[[int, int], None] | None) -> None:
        b = self.prepare(lanes)
        padded = rows + [rows[-1]] * (lanes - len(rows))
        b.write_lanes(self.screen, pixels[padded])
        if zbuf is not None:
            b.write_lanes(self.zrow, zbuf[padded])
        columns = scene.span_columns(padded)
        for j, column in enumerate(columns):
            z = self.zrow + 2 * column.x0 if zbuf is not None else 0
            screen = self.screen + 2 * column.x0
            for name, value in pass_memory(column, z).items():
                self._write(name, value)
            self.call(*pass_call(scene, column, screen), rows)
            if turb is not None:
                words = self._span_turbulence(scene, column, rows)
                turb[rows, column.x0:column.x0 + column.n] = words[:len(rows)]
            if progress is not None:
                progress(rows[0] + len(rows) * (j + 1) // len(columns), scene.height)
        w = scene.width
        pixels[rows] = b.read(self.screen, 2 * w, dtype=np.uint16)[:len(rows)]
        if zbuf is not None:
            zbuf[rows] = b.read(self.zrow, 2 * w, dtype=np.int16)[:len(rows)]

    def _write(self, where: str | int, value: int | np.ndarray) -> None:
        """A dword: the same in every lane, or one per lane."""
        b = self.batch
        assert b is not None
        if isinstance(value, np.ndarray):
            b.write_lanes(where, (value & 0xFFFFFFFF).astype(np.uint32).reshape(-1, 1))
        else:
            b.write(where, np.uint32(value & 0xFFFFFFFF))

    def call(self, entry: str, args: Sequence[int | np.ndarray], rows: Sequence[int]
             ) -> np.ndarray:
        """One call in every lane of the prepared batch (an argument is one value or one per
        lane); lane k draws scanline rows[k] (the lanes past len(rows) are padding), and a
        fault names it. Returns the steps of each of `rows`."""
        b = self.batch
        assert b is not None
        scalar0 = b.scalar_steps
        result = b.call(entry, args)
        self.steps += int(result.steps[:len(rows)].sum())
        self.scalar_steps += b.scalar_steps - scalar0
        if result.faults:
            lane = min(result.faults)
            fault: ExecFault = result.faults[lane]
            where = f"scanline {rows[min(lane, len(rows) - 1)]}"
            fault.hint = f"{fault.hint}; {where}" if fault.hint else where
            raise fault
        return result.steps[:len(rows)]

    def _span_turbulence(self, scene: Scene, column: SpanColumn, rows: list[int]
                         ) -> np.ndarray:
        """KernelMachine.span_turbulence for every lane: (lanes, Num_Pix) words."""
        b = self.batch
        assert b is not None
        quads = (column.n + 3) // 4
        b.write("turbulenceBuf", np.zeros(4 * quads, np.uint16))
        params, calls = turbulence_calls(scene, column, self.params, b)
        if params is not None:
            b.write_lanes(self.params, params.T.copy())
        for entry, args in calls:
            self.call(entry, args, rows)
        words = b.read("turbulenceBuf", 8 * quads, dtype=np.uint16).copy()
        words[:, 0] = words[:, 1]
        return words[:, :column.n]


