"""The software thread with a frame's span calls as the lanes of a Batch (the default engine).

`SoftwareThread` (pentsim.scene.software) makes one scalar call per span; `BatchedThread`
draws the same spans with the same asm, up to `BLOCK` span calls at a time as the lanes of
one `pentsim.exec.batch.Batch`. The calls of a frame share nothing they write but the
screen and the Z-buffer, and there each span has its own pixels (the object is convex and
its back faces are culled), so each lane gets its span's record, converted by sceneSetup,
and its own copy of the span's screen and Z-buffer words, and the merged words are copied
back into the frame. A lane's words sit at the same address modulo 64 as the span's in the
frame, so whatever depends on a pointer's low bits (alignment, cache lines) is the same.
The triangles' sceneSetup calls (x87, which a batch would run lane by lane) run on a scalar
SoftwareThread, one call per triangle, as in the scalar engine.

The frame budget sees what it sees from SoftwareThread.draw, to the clock
(tests/scene/test_budget.py, "both engines"): the observer (`budget.SoftwareTimer`) is
told about every call in the scalar engine's order, and gets the set-up calls' Traces
(they are timed); for each span call it times or checks (`observer.traced()`) the scalar
thread runs that call again, with a Trace, on the same record and the same screen words (a
span call reads nothing that another span call of its frame writes); for the others it
gets the lane's memory accesses (`Batch.call(log_accesses=True)`), translated from the
lane's record and span words to the addresses the scalar thread uses for them. A lane that
ran a step through the batch's scalar fallback has no access list; its call runs again
with a Trace.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pentsim.exec.batch import Batch
from pentsim.exec.faults import ExecFault
from pentsim.inputs import ENGINES
from pentsim.masm import Program
from pentsim.scene.geometry import SPAN, Frame, SceneSpec
from pentsim.scene.software import SETUP, CallObserver, SoftwareThread, scene_data

BLOCK = 512  # span calls per batch (about 120 KiB a lane)
LANE_STEP = 64  # a batch's lane count is a multiple of this (reused while frames fit)
ALIGN = 64  # a lane's span words sit at the frame's address modulo this
MARGIN = 64  # bytes before and after a lane's span words (reads past either end)
WORDS_BYTES = MARGIN + ALIGN + 2 * SPAN + MARGIN


@dataclass
class _Calls:
    """A frame's span calls, flattened in call order (triangle by triangle)."""

    records: np.ndarray  # the converted records, scalar pointers (RecordLayout dtype)
    triangle: np.ndarray  # each call's triangle
    slot: np.ndarray  # its record's index within the triangle
    pixel: np.ndarray  # its first pixel's index in the frame (y * W + x0)

    @property
    def n(self) -> np.ndarray:
        return self.records["n"].astype(np.int64)


class BatchedThread:
    """scene.asm's span calls as batch lanes; sceneSetup and the traced calls on `scalar`."""

    def __init__(self, spec: SceneSpec, program: Program | None = None, trace: bool = False,
                 block: int = BLOCK):
        self.scalar = SoftwareThread(spec, program, trace)
        self.spec, self.program = spec, self.scalar.program
        self.layout = self.scalar.layout
        self.block = block
        self.batch: Batch | None = None
        self.steps = 0

    # ---- the batch ------------------------------------------------------------------------
    def _prepare(self, calls: int) -> Batch:
        """A batch of enough lanes for `calls` (at most `block`), holding the scene's tables
        and constants; made again only when a frame needs more lanes."""
        want = min(self.block, -(-calls // LANE_STEP) * LANE_STEP)
        if self.batch is None or self.batch.lanes < want:
            b = Batch(self.program, want)
            for name, data in scene_data(self.spec, self.program).items():
                b.write(name, data)
            self.record = b.add_buffer("laneRecord", self.layout.size)
            self.words = b.add_buffer("laneScreen", WORDS_BYTES)
            self.zwords = b.add_buffer("laneZ", WORDS_BYTES)
            self.batch = b
        return self.batch

    def _lane_at(self, scalar_address: np.ndarray, base: int) -> np.ndarray:
        """Where a lane's copy of the span words at `scalar_address` starts in a lane
        buffer at `base`: MARGIN bytes in, then the scalar address modulo ALIGN."""
        return base + MARGIN + (scalar_address - base - MARGIN) % ALIGN

    # ---- drawing --------------------------------------------------------------------------
    def draw(self, frame: Frame, screen: np.ndarray, zbuf: np.ndarray,
             observer: CallObserver | None = None,
             progress: Callable[[int, int], None] | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
        """SoftwareThread.draw with the span calls as lanes (see the module docstring)."""
        scalar = self.scalar
        scalar.machine.write(scalar.screen, np.ascontiguousarray(screen, dtype=np.uint16))
        scalar.machine.write(scalar.zbuf, np.ascontiguousarray(zbuf, dtype=np.int16))
        if observer is not None:
            observer.begin_frame(frame)
        setups, calls = self._set_up(frame)
        pixels = np.ascontiguousarray(screen, dtype=np.uint16).reshape(-1).copy()
        depth = np.ascontiguousarray(zbuf, dtype=np.int16).reshape(-1).copy()
        total = len(calls.records)
        steps = np.zeros(total, np.int64)
        logs: list = [None] * total
        lanes = self._prepare(total).lanes if total else 0
        for start in range(0, total, lanes or 1):
            block = np.arange(start, min(start + lanes, total))
            self._run_block(calls, block, pixels, depth, steps, logs, observer is not None)
            if progress is not None and observer is None:
                progress(int(block[-1]) + 1, total)
        self.steps += int(steps.sum())
        if observer is not None:
            self._tell(observer, setups, calls, steps, logs, progress)
        shape = (self.spec.height, self.spec.width)
        return pixels.reshape(shape), depth.reshape(shape)

    def _set_up(self, frame: Frame) -> tuple[list, _Calls]:
        """sceneSetup of every triangle on the scalar thread: (the calls' results, the
        frame's span calls with their converted records)."""
        scalar, m = self.scalar, self.scalar.machine
        results, records, triangle, slot = [], [], [], []
        for t, spans in enumerate(frame.spans):
            rec = scalar.records_of(spans)
            m.write(scalar.records, rec)
            results.append(scalar._call(SETUP, [scalar.records, len(spans)]))
            raw = m.read(scalar.records, rec.nbytes)
            records.append(np.frombuffer(raw, dtype=rec.dtype).copy())
            triangle.append(np.full(len(spans), t))
            slot.append(np.arange(len(spans)))
        self.steps += sum(r.steps for r in results)
        if not records:
            empty = np.zeros(0, np.int64)
            return results, _Calls(np.zeros(0, scalar.layout.dtype()), empty, empty, empty)
        rec = np.zeros(sum(len(r) for r in records), scalar.layout.dtype())
        rec[:] = np.concatenate(records)  # (concatenate drops the records' padding)
        pixel = (rec["screen"].astype(np.int64) - scalar.screen) // 2
        return results, _Calls(rec, np.concatenate(triangle), np.concatenate(slot), pixel)

    def _run_block(self, calls: _Calls, block: np.ndarray, pixels: np.ndarray,
                   depth: np.ndarray, steps: np.ndarray, logs: list, log: bool) -> None:
        """Span calls `block` as the lanes of the batch (the last lane repeated to fill
        it), their merged words copied back into `pixels` and `depth`."""
        b = self.batch
        assert b is not None
        lanes = np.concatenate([block, np.full(b.lanes - len(block), block[-1])])
        rec = calls.records[lanes].copy()
        scalar_screen = rec["screen"].astype(np.int64)
        scalar_z = rec["zbuf"].astype(np.int64)
        rec["screen"] = self._lane_at(scalar_screen, self.words)
        rec["zbuf"] = self._lane_at(scalar_z, self.zwords)
        n = calls.n[lanes]
        at = np.arange(SPAN)[None, :]
        inside = at < n[:, None]
        frame_at = (calls.pixel[lanes][:, None] + at)[inside]
        word = ((rec["screen"].astype(np.int64) - self.words) // 2)[:, None] + at
        zword = ((rec["zbuf"].astype(np.int64) - self.zwords) // 2)[:, None] + at
        rows = np.broadcast_to(np.arange(b.lanes)[:, None], inside.shape)[inside]
        words = np.zeros((b.lanes, WORDS_BYTES // 2), np.uint16)
        zwords = np.zeros((b.lanes, WORDS_BYTES // 2), np.int16)
        words[rows, word[inside]] = pixels[frame_at]
        zwords[rows, zword[inside]] = depth[frame_at]
        b.write_lanes(self.record, rec.view(np.uint8).reshape(b.lanes, -1))
        b.write_lanes(self.words, words)
        b.write_lanes(self.zwords, zwords)
        spec = self.spec
        result = b.call(spec.pass_entry, [self.record, spec.octaves, spec.lighting,
                                          *spec.pass_args], log_accesses=log)
        if result.faults:
            lane = min(result.faults)
            fault: ExecFault = result.faults[lane]
            call = int(lanes[lane])
            y, x0 = divmod(int(calls.pixel[call]), spec.width)
            where = f"the span of row {y} from x = {x0} ({int(calls.n[call])} pixels)"
            fault.hint = f"{fault.hint}; {where}" if fault.hint else where
            raise fault
        real = len(block)
        steps[block] = result.steps[:real]
        got = b.read(self.words, WORDS_BYTES, dtype=np.uint16)
        zgot = b.read(self.zwords, WORDS_BYTES, dtype=np.int16)
        pixels[frame_at] = got[rows, word[inside]]
        depth[frame_at] = zgot[rows, zword[inside]]
        if log:
            for k, call in enumerate(block.tolist()):
                logs[call] = self._scalar_accesses(result.accesses.lane(k), rec[k],
                                                   scalar_screen[k], scalar_z[k],
                                                   calls.slot[call])

    def _scalar_accesses(self, lane, rec: np.void, screen: int, z: int, slot: int):
        """A lane's accesses at the scalar thread's addresses: its record is the scalar
        thread's record `slot` of the triangle, its span words are the frame's. None for
        a lane the log does not cover."""
        if lane is None:
            return None
        addresses, sizes, writes = lane
        scalar = self.scalar
        moves = ((self.record, self.layout.size, scalar.records + slot * self.layout.size),
                 (self.words, WORDS_BYTES, screen - (int(rec["screen"]) - self.words)),
                 (self.zwords, WORDS_BYTES, z - (int(rec["zbuf"]) - self.zwords)))
        out = addresses.copy()
        for base, size, to in moves:
            mine = (addresses >= base) & (addresses < base + size)
            out[mine] += to - base
        return out, sizes, writes

    # ---- the frame budget -------------------------------------------------------------------
    def _tell(self, observer: CallObserver, setups: list, calls: _Calls, steps: np.ndarray,
              logs: list, progress: Callable[[int, int], None] | None) -> None:
        """Every call to the observer, in the scalar engine's order (module docstring)."""
        scalar, m = self.scalar, self.scalar.machine
        spec, size = self.spec, self.layout.size
        tail = [spec.octaves, spec.lighting, *spec.pass_args]
        total, done = len(calls.records), 0
        for t, result in enumerate(setups):
            observer.setup(result, int((calls.triangle == t).sum()))
            mine = np.flatnonzero(calls.triangle == t)
            records_written = False
            for call in mine.tolist():
                n = int(calls.n[call])
                log = logs[call]
                if observer.traced() or log is None:
                    if not records_written:  # the triangle's records, as sceneSetup left them
                        m.write(scalar.records, calls.records[mine])
                        records_written = True
                    record = scalar.records + int(calls.slot[call]) * size
                    observer.span(m.call(spec.pass_entry, [record, *tail]), n)
                else:
                    addresses, sizes, writes = log
                    observer.span_untraced(int(steps[call]), zip(
                        addresses.tolist(), sizes.tolist(), writes.tolist(), strict=True), n)
                done += 1
                if progress is not None:
                    progress(done, total)


def software_thread(spec: SceneSpec, engine: str = "batched", program: Program | None = None,
                    trace: bool = False) -> BatchedThread | SoftwareThread:
    """The software thread on `engine`: "batched" (BatchedThread, the default) or "scalar"
    (SoftwareThread, a call per span). Both draw the same pixels, and a timer attached to
    either measures the same clocks."""
    if engine not in ENGINES:
        raise ValueError(f"engine {engine!r}: expected one of {', '.join(ENGINES)}")
    cls = BatchedThread if engine == "batched" else SoftwareThread
    return cls(spec, program, trace)


__all__ = ["BLOCK", "BatchedThread", "software_thread"]
