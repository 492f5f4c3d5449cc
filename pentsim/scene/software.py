"""The software thread on the simulator: `asm/kernels/scene.asm` drawing a frame's spans.

`SoftwareThread` assembles scene.asm once (cached), maps it with the texture tables of
the scene's seed and the lighting constants of its twin, and keeps the frame's screen and
Z-buffer in two buffers at their frame addresses, as a renderer's surfaces would be (so
the data cache sees the real strides). `draw` takes the hardware thread's frame, then for
each triangle writes its span records (the float set-up of `pentsim.scene.geometry`),
calls sceneSetup once (the fast_ftol conversions, x87) and the scene pass once per span
(MMX), and reads the merged frame back. Nothing here computes a pixel.

Each call is one `Machine.call`; an `observer` (the frame budget's timer) receives every
call's result with what it drew. The spans of a frame never share a pixel (the object is
convex and its back faces are culled), and each span's inputs are one record, so a
batched engine can run many span calls as lanes of one batch; the order only matters for
the data cache the timing model sees.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from typing import Protocol

import numpy as np

from pentsim.exec import Machine
from pentsim.exec.machine import CallResult
from pentsim.kernels.tables import tables
from pentsim.listings import listing
from pentsim.masm import Program, assemble
from pentsim.reference.scene import KA_Q8, KDS_Q8
from pentsim.scene.geometry import SPAN, SPAN_FIELDS, Frame, SceneSpec

SCENE_LISTING = "kernels/scene.asm"
SETUP = "sceneSetup"
FORMAT = "565"  # SIMD_Light unpacks RGB565


@cache
def load_scene() -> Program:
    """scene.asm (with passes.asm) assembled, once per process."""
    return assemble(listing(SCENE_LISTING))


@dataclass(frozen=True)
class RecordLayout:
    """The span record of scene.asm, from the listing's equates (one source of truth)."""

    n: int
    screen: int
    zbuf: int
    floats: int
    ints: int
    size: int

    @classmethod
    def of(cls, program: Program) -> RecordLayout:
        value = {s.name.lower(): s.value for s in program.symbols.values()
                 if s.kind == "equate"}
        if value["span_fields"] != len(SPAN_FIELDS):
            raise ValueError(f"scene.asm has {value['span_fields']} span fields, the "
                             f"set-up {len(SPAN_FIELDS)}")
        return cls(value["span_n"], value["span_screen"], value["span_zbuf"],
                   value["span_floats"], value["span_ints"], value["span_bytes"])

    def dtype(self) -> np.dtype:
        k = len(SPAN_FIELDS)
        return np.dtype({"names": ["n", "screen", "zbuf", "floats", "ints"],
                         "formats": [np.uint32, np.uint32, np.uint32, (np.float32, k),
                                     (np.int32, k)],
                         "offsets": [self.n, self.screen, self.zbuf, self.floats, self.ints],
                         "itemsize": self.size})


class CallObserver(Protocol):
    """What the frame budget's timer is told about each call of a frame."""

    def begin_frame(self, frame: Frame) -> None: ...
    def setup(self, result: CallResult, records: int) -> None: ...
    def span(self, result: CallResult, pixels: int) -> None: ...


class SoftwareThread:
    """scene.asm mapped into a Machine for one scene (size, texture, seed)."""

    def __init__(self, spec: SceneSpec, program: Program | None = None, trace: bool = False):
        self.spec = spec
        self.program = program if program is not None else load_scene()
        self.machine = Machine(self.program, trace=trace)
        for name, data in tables(FORMAT, spec.seed).images(self.program).items():
            self.machine.write(name, data)
        self.machine.write("lightKa", np.full(4, KA_Q8, dtype=np.int16))
        self.machine.write("lightKds", np.full(4, KDS_Q8 << 4, dtype=np.int16))
        self.layout = RecordLayout.of(self.program)
        pixels = spec.width * spec.height
        self.screen = self.machine.add_buffer("frameScreen", 2 * pixels)
        self.zbuf = self.machine.add_buffer("frameZ", 2 * pixels)
        most = spec.height * (-(-spec.width // SPAN))  # spans one triangle can have
        self.records = self.machine.add_buffer("spanRecords", self.layout.size * most)
        self.steps = 0

    def _call(self, entry: str, args: list[int]) -> CallResult:
        result = self.machine.call(entry, args)
        self.steps += result.steps
        return result

    def records_of(self, spans: np.ndarray) -> np.ndarray:
        """The span records of one triangle (their integer fields still zero)."""
        rec = np.zeros(len(spans), dtype=self.layout.dtype())
        at = 2 * (spans["y"].astype(np.int64) * self.spec.width + spans["x0"])
        rec["n"] = spans["n"]
        rec["screen"] = self.screen + at
        rec["zbuf"] = self.zbuf + at
        rec["floats"] = spans["floats"]
        return rec

    def draw(self, frame: Frame, screen: np.ndarray, zbuf: np.ndarray,
             observer: CallObserver | None = None,
             progress: Callable[[int, int], None] | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
        """Merge `frame`'s object into the hardware thread's `screen` and `zbuf`; returns
        the new (pixels, Z-buffer). `progress(done, total)` counts span calls."""
        spec = self.spec
        self.machine.write(self.screen, np.ascontiguousarray(screen, dtype=np.uint16))
        self.machine.write(self.zbuf, np.ascontiguousarray(zbuf, dtype=np.int16))
        if observer is not None:
            observer.begin_frame(frame)
        entry, tail = spec.pass_entry, list(spec.pass_args)
        done = 0
        for spans in frame.spans:
            self.machine.write(self.records, self.records_of(spans))
            result = self._call(SETUP, [self.records, len(spans)])
            if observer is not None:
                observer.setup(result, len(spans))
            for i, n in enumerate(spans["n"].tolist()):
                record = self.records + i * self.layout.size
                result = self._call(entry, [record, spec.octaves, spec.lighting, *tail])
                if observer is not None:
                    observer.span(result, n)
                done += 1
                if progress is not None:
                    progress(done, frame.span_count)
        shape = (spec.height, spec.width)
        pixels = self.machine.read(self.screen, 2 * screen.size, dtype=np.uint16)
        depth = self.machine.read(self.zbuf, 2 * zbuf.size, dtype=np.int16)
        return pixels.reshape(shape), depth.reshape(shape)

    def converted(self, spans: np.ndarray) -> np.ndarray:
        """What sceneSetup writes into the records of `spans` (int32, (len, 10)): runs it
        on a scratch copy of the records (for tests)."""
        self.machine.write(self.records, self.records_of(spans))
        self._call(SETUP, [self.records, len(spans)])
        raw = self.machine.read(self.records, self.layout.size * len(spans))
        return np.frombuffer(raw, dtype=self.layout.dtype())["ints"].copy()
