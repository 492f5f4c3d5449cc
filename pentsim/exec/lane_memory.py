"""Memory for a batch of lanes: the same named regions as `exec/memory.py`, one copy per lane.

Every lane sees the address space a scalar `Machine` sees: the program's segments, the
stack and the buffers a harness adds, at the same addresses. A region the program may write
(data, stack, buffers) is held once per lane, as rows of one buffer; a code region, which
no instruction may write, is held once and shared. Loads and stores gather and scatter
with one address per lane: the byte of lane k at offset `off` in region r is
`r.buf[r.lane_base[k] + off]`.

Rows are padded to an odd number of 64-byte cache lines: a row starts 8-aligned (an
aligned access is one fancy index into a uint16/32/64 view of the buffer), and the same
offset in consecutive lanes falls into different cache sets (a row of exactly 64 KiB, the
stack's, would put all 480 lanes' stack tops into one set and miss on each).

Slots: the engine runs a group of lanes in N slots (`exec/lane_state.py`); slot s holds lane
`slot_lane[s]`, and `slot_base` is `lane_base[slot_lane]`. Every access goes through
`slot_base`, so a group that holds a subset of the lanes (after a divergent branch) reads
and writes the right rows. `version` counts the changes of the slot mapping; an instruction
that caches its row indices checks it.

The scalar fallback runs one lane through the scalar closures on `Region`s whose data are
memoryviews of that lane's rows (`lane_view`), so it reads and writes the batch's memory
in place.
"""

from __future__ import annotations

import numpy as np

from pentsim.exec.memory import MemoryFault
from pentsim.masm.errors import PentsimError

_DTYPES = {1: np.uint8, 2: np.uint16, 4: np.uint32, 8: np.uint64}


class LaneRegion:
    """One region of every lane (or one shared copy of a code region)."""

    __slots__ = ("name", "base", "size", "writable", "rowsize", "buf", "views", "lane_base",
                 "slot_base", "_lane_views")

    def __init__(self, name: str, base: int, size: int, writable: bool, lanes: int):
        self.name, self.base, self.size, self.writable = name, base, size, writable
        lines = max(1, (size + 63) // 64)
        self.rowsize = 64 * (lines | 1)
        copies = lanes if writable else 1
        self.buf = np.zeros(copies * self.rowsize, np.uint8)
        self.views = {n: self.buf.view(t) for n, t in _DTYPES.items()}
        self.lane_base = (np.arange(lanes, dtype=np.int64) * self.rowsize if writable
                          else np.zeros(lanes, np.int64))
        self.slot_base = self.lane_base.copy()
        self._lane_views: list[memoryview] | None = None

    @property
    def end(self) -> int:
        return self.base + self.size

    def rows(self) -> np.ndarray:
        """(copies, size) bytes: one row per lane, or the one shared row."""
        return self.buf.reshape(-1, self.rowsize)[:, :self.size]

    def lane_view(self, lane: int) -> memoryview:
        """Lane `lane`'s bytes as a writable memoryview (the scalar fallback's Region data)."""
        if self._lane_views is None:
            rows = self.rows()
            self._lane_views = [memoryview(rows[k]) for k in range(len(rows))]
        return self._lane_views[lane if self.writable else 0]


class LaneMemory:
    """The regions of a batch, the slots' mapping to lanes, and whole-range reads and
    writes by lane (the compiled code's per-slot accesses are `lane_operands.MemSite`)."""

    def __init__(self, lanes: int):
        self.lanes = lanes
        self.regions: list[LaneRegion] = []
        self.version = 0

    def add_region(self, name: str, base: int, data: int | bytes, writable: bool = True
                   ) -> LaneRegion:
        size = data if isinstance(data, int) else len(data)
        for other in self.regions:
            if base < other.end and other.base < base + size:
                raise PentsimError(f"region {name} at {base:#x} overlaps {other.name}")
        if base < 0 or base + size > 1 << 32:
            raise PentsimError(f"region {name} does not fit in the 32-bit address space")
        region = LaneRegion(name, base, size, writable, self.lanes)
        if not isinstance(data, int) and size:
            region.rows()[:] = np.frombuffer(bytes(data), np.uint8)
        self.regions.append(region)
        return region

    def region_named(self, name: str) -> LaneRegion | None:
        return next((r for r in self.regions if r.name == name), None)

    def find(self, address: int, size: int, write: bool = False) -> LaneRegion | None:
        """The region holding [address, address+size) (writable, for a write), or None."""
        for r in self.regions:
            if r.base <= address and address + size <= r.end:
                return r if r.writable or not write else None
        return None

    def set_slots(self, slot_lane: np.ndarray) -> None:
        """Point every slot at its lane's rows (see the module docstring)."""
        for r in self.regions:
            np.take(r.lane_base, slot_lane, out=r.slot_base)
        self.version += 1

    # ---- whole-range access by lane (the API's reads and writes) ------------------------
    def _span(self, address: int, size: int, write: bool) -> tuple[LaneRegion, int]:
        r = self.find(address, size, write)
        if r is None:
            raise MemoryFault(address, size, write)
        return r, address - r.base

    def write_bytes(self, address: int, data: np.ndarray) -> None:
        """Write `data`: a 1-D uint8 array (the same bytes in every lane) or (lanes, n)."""
        n = data.shape[-1]
        if not n:
            return
        r, off = self._span(address, n, True)
        r.rows()[:, off:off + n] = data

    def read_bytes(self, address: int, size: int) -> np.ndarray:
        """(lanes, size) uint8: the bytes every lane holds there (a copy)."""
        r, off = self._span(address, size, False)
        rows = r.rows()[:, off:off + size]
        return np.array(np.broadcast_to(rows, (self.lanes, size)))
