"""The memory accesses of one batch call, lane by lane: what each lane's Trace would list.

Why: a sampled timing (`pentsim scene`'s frame budget) times 1 in K calls on the P55C
model and replays the other calls' memory accesses into its data cache (functional
warming, `pentsim.render.sampling.warm_accesses`), so it needs every access of every call
in order. The scalar engine lists them in its Trace; a batch records no Trace, but with an
`AccessLog` attached (`Batch.call(..., log_accesses=True)`) it lists the same accesses for
each lane, and the calls that are not timed can run as lanes.

How: while the log is attached to the batch's `LaneMemory`, every `MemSite.read` and
`write` (every memory operand of the lane code) adds one entry: each slot's address (its
offset into its row plus the region's base, the address a scalar Machine would use), the
access size, whether it writes, and which lane each slot held (`LaneMemory.slot_lane`).
Lane k's accesses are the entries whose slots held lane k, in order: a lane runs its
instructions in program order whichever group it is in, and the lane code touches an
instruction's operands in the order the scalar code does (tests/exec/test_batch_accesses.py
holds the two engines to the same lists). A step run lane by lane through the scalar
fallback is not logged, so `lane(k)` is None for a lane that took one.
"""

from __future__ import annotations

import numpy as np


class AccessLog:
    """The accesses of one call of a batch of `lanes` lanes (see the module docstring)."""

    def __init__(self, lanes: int):
        self.lanes = lanes
        self.unlogged: set[int] = set()  # lanes that ran a step through the scalar fallback
        self._addresses: list[np.ndarray] = []  # per entry: every slot's address
        self._sizes: list[int] = []
        self._writes: list[bool] = []
        self._groups: list[tuple[int, np.ndarray]] = []  # (first entry, slot -> lane)
        self._table: np.ndarray | None = None

    def add(self, region, view: np.ndarray, index: np.ndarray, parts: int, size: int,
            write: bool, slot_lane: np.ndarray) -> None:
        """One access of every slot: `index` into `view` (a MemSite location) of `region`,
        while slot s holds lane slot_lane[s]."""
        first = index if parts == 1 else index[:, 0]
        shift = view.itemsize.bit_length() - 1
        self._addresses.append((first.astype(np.int64) << shift) - region.slot_base
                               + region.base)
        self._sizes.append(size)
        self._writes.append(write)
        if not self._groups or self._groups[-1][1] is not slot_lane:
            self._groups.append((len(self._addresses) - 1, slot_lane))
        self._table = None

    def __len__(self) -> int:
        return len(self._addresses)

    def lane(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Lane k's accesses in order: (addresses int64, sizes, writes bool), or None if
        the lane took a step through the scalar fallback."""
        if k in self.unlogged:
            return None
        table = self._lane_table()
        mine = table[:, k] >= 0
        return (table[mine, k], np.asarray(self._sizes, np.int64)[mine],
                np.asarray(self._writes, bool)[mine])

    def _lane_table(self) -> np.ndarray:
        """(entries, lanes): the address each lane accessed at each entry, -1 where the
        lane was not in the running group. Slots that repeat a lane hold its address."""
        if self._table is None:
            table = np.full((len(self._addresses), self.lanes), -1, np.int64)
            ends = [start for start, _ in self._groups[1:]] + [len(self._addresses)]
            for (start, slot_lane), end in zip(self._groups, ends, strict=True):
                if end > start:
                    rows = np.arange(start, end)[:, None]
                    table[rows, slot_lane[None, :]] = np.stack(self._addresses[start:end])
            self._table = table
        return self._table


__all__ = ["AccessLog"]
