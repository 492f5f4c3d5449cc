"""Machine state of N slots: `exec/state.py`'s registers with one value per slot.

A slot runs one lane. When the lanes agree on every branch, slot k is lane k for the whole
call; after a divergent branch the engine runs one group of lanes at a time, and a group of
m < N lanes fills the N slots with its lanes and repeats of them (`exec/batch.py`). A
repeated lane computes exactly what its first copy computes, reads the same rows and
writes the same values to them, so the compiled code never needs a mask.

The representation, chosen for the compiled lane code (`exec/lane_compile.py`):

- GPRs: `gpr[n]` is a uint32 array over the slots, and is never changed in place: every
  write puts a new array in the list. So a pending EFLAGS record can hold the operand and
  result arrays themselves, as the scalar core holds ints, without copying them.
- MMX: `mm` is a (10, N) uint64 array changed in place (its `MmxRow` views are made once);
  rows 8 and 9 are scratch registers for memory operands and aliased sources.
- EFLAGS: `flags` (materialised bits, uint32 per slot), `lazy` (flags function, a, b,
  result, size, cf) and `lazy_writes`, as in `CpuState`; a record that writes fewer bits
  than the pending one may carry that one as a seventh element (`defer`).
- x87: sign/exponents `sexp` (8, N), `tags` (N, 8), `top`, `cw`, `sw` per slot, and
  `mmx_since` (the first MMX instruction since EMMS, -1 for none). `mmx_ready` says that
  every slot already has TOP = 0 and every tag valid (what each MMX instruction
  establishes), so a run of MMX instructions tests one Python bool. `sexp_pending` marks
  the MMX registers written since their sign/exponent was last set to 0xFFFF; the bits are
  set when something reads them (`sync_sexp`).

`Home` holds the same state for every lane while groups run; `LaneState.load` and `save`
move a group between the two.
"""

from __future__ import annotations

import numpy as np

from pentsim.exec import lane_flags
from pentsim.exec.lane_mmx import MmxRow
from pentsim.exec.state import EFLAGS_FIXED, FNINIT_CW, TAG_EMPTY, TAG_VALID

MM_ROWS = 10  # MM0..MM7 and two scratch rows
SCRATCH, SCRATCH2 = 8, 9


class Home:
    """Every lane's state, materialised (no lazy EFLAGS), while the lanes run in groups."""

    def __init__(self, state: LaneState):
        state.eflags()
        state.sync_sexp()
        self.gpr = np.array(state.gpr)
        self.flags = state.flags.copy()
        self.mm = state.mm[:8].copy()
        self.sexp = state.sexp.copy()
        self.tags = state.tags.copy()
        self.top = state.top.copy()
        self.cw = state.cw.copy()
        self.sw = state.sw.copy()
        self.mmx_since = state.mmx_since.copy()


class LaneState:
    """Registers, lazy EFLAGS and the x87/MMX file of N slots (see the module docstring)."""

    def __init__(self, slots: int):
        self.n = slots
        self.gpr: list[np.ndarray] = [np.zeros(slots, np.uint32) for _ in range(8)]
        self.flags = np.full(slots, EFLAGS_FIXED, np.uint32)
        self.lazy: tuple | None = None
        self.lazy_writes = 0
        self.mm = np.zeros((MM_ROWS, slots), np.uint64)
        self.rows = [MmxRow(self.mm[i]) for i in range(MM_ROWS)]
        self.sexp = np.zeros((8, slots), np.uint16)
        self.tags = np.full((slots, 8), TAG_EMPTY, np.uint8)
        self.top = np.zeros(slots, np.uint8)
        self.cw = np.full(slots, FNINIT_CW, np.uint16)
        self.sw = np.zeros(slots, np.uint16)
        self.mmx_since = np.full(slots, -1, np.int64)
        self.mmx_ready = False
        self.sexp_pending = 0
        self.flag_fallbacks = 0  # slots whose flags a rule without an array form computed

    # ---- EFLAGS -------------------------------------------------------------------------
    def eflags(self) -> np.ndarray:
        """EFLAGS of every slot with the pending bits made real."""
        self.settle()
        lazy = self.lazy
        if lazy is not None:
            self.flags = self._apply(self.flags, lazy, self.lazy_writes)
            self.lazy = None
            self.lazy_writes = 0
        return self.flags

    def settle(self) -> None:
        """Make the older half of a chained record real (see `defer`)."""
        lazy = self.lazy
        if lazy is not None and len(lazy) == 7:
            older, writes = lazy[6]
            self.flags = self._apply(self.flags, older, writes)
            self.lazy = lazy[:6]

    def defer(self, record: tuple, writes: int) -> None:
        """Leave a record that writes fewer bits than all of EFLAGS (INC and DEC keep CF).
        The scalar core makes a pending record that owns other bits real first; here the
        two are chained and evaluated, older first, only when read, so `add; dec; jnz`
        costs no flag evaluation at all. A record that replaces the newer half of a
        chain keeps the older half; a chain that would grow to three is made real."""
        old = self.lazy
        if old is None:
            self.lazy = record
        elif len(old) == 7 and not self.lazy_writes & ~writes:
            self.lazy = (*record, old[6])
        elif len(old) == 6 and self.lazy_writes & ~writes:
            self.lazy = (*record, (old, self.lazy_writes))
        elif len(old) == 6:
            self.lazy = record
        else:
            self.eflags()
            self.lazy = record
        self.lazy_writes = writes

    def _apply(self, flags: np.ndarray, record: tuple, writes: int) -> np.ndarray:
        fn, a, b, r, size, cf = record
        bits, per_lane = lane_flags.evaluate(fn, a, b, r, size, cf)
        if per_lane:
            self.flag_fallbacks += self.n
        return (flags & np.uint32(~writes & 0xFFFFFFFF)) | bits

    def carry(self) -> np.ndarray:
        return self.eflags() & np.uint32(1)

    # ---- MMX entry, EMMS, sign/exponents ------------------------------------------------
    def enter_mmx(self, index: int) -> None:
        """What an MMX instruction does to the x87 view: TOP = 0, all tags valid."""
        self.top[:] = 0
        self.tags[:] = TAG_VALID
        self.mmx_since[self.mmx_since < 0] = index
        self.mmx_ready = True

    def emms(self) -> None:
        self.tags[:] = TAG_EMPTY
        self.mmx_since[:] = -1
        self.mmx_ready = False

    def sync_sexp(self) -> None:
        """Set the sign/exponent of every MMX register written since to 0xFFFF (an MMX
        write does that, SDM Vol. 1, 9.5.1)."""
        pending = self.sexp_pending
        if pending:
            for i in range(8):
                if pending >> i & 1:
                    self.sexp[i] = 0xFFFF
            self.sexp_pending = 0

    # ---- groups -------------------------------------------------------------------------
    def load(self, home: Home, perm: np.ndarray) -> None:
        """Fill the slots with lanes `perm` (one lane index per slot) from `home`."""
        for n in range(8):
            self.gpr[n] = home.gpr[n][perm]
        self.flags = home.flags[perm]
        self.lazy, self.lazy_writes = None, 0
        np.take(home.mm, perm, axis=1, out=self.mm[:8])
        np.take(home.sexp, perm, axis=1, out=self.sexp)
        np.take(home.tags, perm, axis=0, out=self.tags)
        for name in ("top", "cw", "sw", "mmx_since"):
            np.take(getattr(home, name), perm, out=getattr(self, name))
        self.mmx_ready = False
        self.sexp_pending = 0

    def save(self, home: Home, lanes: np.ndarray) -> None:
        """Store slots 0..len(lanes)-1 into `home` as lanes `lanes`."""
        self.eflags()
        self.sync_sexp()
        k = len(lanes)
        for n in range(8):
            home.gpr[n][lanes] = self.gpr[n][:k]
        home.flags[lanes] = self.flags[:k]
        home.mm[:, lanes] = self.mm[:8, :k]
        home.sexp[:, lanes] = self.sexp[:, :k]
        home.tags[lanes] = self.tags[:k]
        for name in ("top", "cw", "sw", "mmx_since"):
            getattr(home, name)[lanes] = getattr(self, name)[:k]
