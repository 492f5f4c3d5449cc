"""Operands for every slot at once: memory sites, integer operands, the lane context.

What the lane templates of `exec/lane_compile.py` read and write through. A memory operand
is a `MemSite`: one per operand of one instruction, which finds every slot's access in one
region (or asks for the scalar path, `NeedsScalar`, before anything changes). An integer
operand (register, immediate or memory) is an `Operand` with `locate`, `get` and `put`.
`LaneContext` holds what the builders share: the slots' state and memory, the program's
code addresses, constants as shared arrays.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pentsim.exec.compile import RETURN_SENTINEL, bits_of
from pentsim.exec.lane_memory import LaneMemory, LaneRegion
from pentsim.exec.lane_state import LaneState
from pentsim.isa import registers
from pentsim.masm.program import Imm, Mem, Program, Reg

M32 = 0xFFFFFFFF
HALTED = -1  # a slot whose RET returned to the harness
_U32 = np.uint32
_OR = np.bitwise_or.reduce


class NeedsScalar(Exception):  # noqa: N818 - control flow
    """This step cannot be done for all slots at once; run it lane by lane."""


class Diverge(Exception):  # noqa: N818 - control flow
    """The slots go to different places: `next` holds one instruction index per slot."""

    def __init__(self, nxt: np.ndarray):
        super().__init__()
        self.next = nxt


class LaneContext:
    """What the builders need: the slots' state and memory, the program, code addresses."""

    def __init__(self, program: Program, state: LaneState, memory: LaneMemory):
        self.program = program
        self.state = state
        self.memory = memory
        self.n = state.n
        self.index_of = {i.address: i.index for i in program.instructions}
        self._constants: dict[int, np.ndarray] = {}

    def constant(self, value: int) -> np.ndarray:
        """The same uint32 in every slot, as one shared array (arrays are never changed)."""
        value &= M32
        c = self._constants.get(value)
        if c is None:
            c = self._constants[value] = np.full(self.n, value, np.uint32)
            c.flags.writeable = False
        return c

    def targets(self, addresses: np.ndarray) -> int | np.ndarray:
        """Instruction indices of per-slot code addresses: one index when they agree
        (HALTED for the harness's return address), else an array. An address that is
        not an instruction is the scalar code's fault to report."""
        first = int(addresses[0])
        if not (addresses != first).any():
            if first == RETURN_SENTINEL:
                return HALTED
            i = self.index_of.get(first)
            if i is None:
                raise NeedsScalar
            return i
        out = np.empty(self.n, np.int64)
        for a in np.unique(addresses).tolist():
            i = HALTED if a == RETURN_SENTINEL else self.index_of.get(a)
            if i is None:
                raise NeedsScalar
            out[addresses == a] = i
        return out


# ---- memory operands ---------------------------------------------------------------------


class MemSite:
    """One memory operand of one instruction, for every slot at once.

    `locate()` finds where each slot's access falls, or raises NeedsScalar; `read` and
    `write` then access it. The region is guessed from the last execution (the scalar
    Memory's one-entry cache, per instruction), and the offset into it computed with the
    region base folded into the displacement. One OR over the offsets checks that every
    slot is inside the region and aligned (the OR is at least every offset, and its low
    bits are zero only if every offset's are); only when that fails are the bounds
    checked exactly. A location is (view, index, parts): an aligned access is one element
    of the region's view of its own size; a misaligned one is `parts` elements of the
    widest granule every slot's offset is aligned to (an 8-byte read at offsets that are
    multiples of 4 is two dwords), gathered as a row and viewed as one value. An operand
    without registers has one offset, its location cached per slot mapping.
    """

    __slots__ = ("mem", "size", "write_access", "memory", "region", "k", "limit", "amask",
                 "shift", "view", "address", "fixed", "cached", "version", "dtype")

    def __init__(self, m: Mem, size: int, write: bool, ctx: LaneContext):
        self.mem, self.size, self.write_access = m, size, write
        self.memory = ctx.memory
        self.region: LaneRegion | None = None
        self.view: np.ndarray | None = None
        self.k = _U32(0)
        self.limit = -1
        self.shift = _LOG2[size]
        self.amask = size - 1
        self.dtype = _DTYPES[size]
        self.fixed = m.base is None and m.index is None
        self.address = offset_fn(m, ctx.state.gpr)
        self.cached: tuple | None = None
        self.version = -1

    def _resolve(self, address: int) -> bool:
        r = self.memory.find(address, self.size, self.write_access)
        if r is None:
            return False
        self.region, self.view = r, r.views[self.size]
        self.k = _U32((self.mem.disp - r.base) & M32)
        self.limit = r.size - self.size
        return True

    def locate(self) -> tuple[np.ndarray, np.ndarray, int]:
        """(view, index, parts) of every slot's access; NeedsScalar when the slots are not
        all inside one region."""
        if self.fixed:
            if self.version == self.memory.version:
                return self.cached  # type: ignore[return-value]
            return self._locate_fixed()
        off = self.address(self.k)
        o = _OR(off)
        if o <= self.limit:
            if not o & self.amask:
                if self.shift:
                    return self.view, (off + self.region.slot_base) >> self.shift, 1  # type: ignore
                return self.view, off + self.region.slot_base, 1  # type: ignore[union-attr]
            return self._where(off, int(o))
        return self._locate_slow(off)

    def _locate_fixed(self) -> tuple[np.ndarray, np.ndarray, int]:
        address = self.mem.disp & M32
        if self.region is None and not self._resolve(address):
            raise NeedsScalar
        r = self.region
        off = np.full(len(r.slot_base), address - r.base, np.uint32)  # type: ignore
        self.cached = self._where(off, address - r.base)  # type: ignore[union-attr]
        self.version = self.memory.version
        return self.cached

    def _locate_slow(self, off: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
        if self.region is None or int(off.max()) > self.limit:
            base = self.region.base if self.region is not None else 0
            first = (int(off[0]) + base - int(self.k) + self.mem.disp) & M32
            if not self._resolve(first):
                raise NeedsScalar
            off = self.address(self.k)
            if int(off.max()) > self.limit:
                raise NeedsScalar
        return self._where(off, int(_OR(off)))

    def _where(self, off: np.ndarray, bits: int) -> tuple[np.ndarray, np.ndarray, int]:
        """The location of in-bounds offsets whose OR is `bits`."""
        r = self.region
        idx = off + r.slot_base  # type: ignore[union-attr]
        if not bits & self.amask:
            return self.view, idx >> self.shift, 1  # type: ignore[return-value]
        granule = min(bits & -bits, self.size // 2)
        parts = self.size // granule
        rows = (idx >> _LOG2[granule])[:, None] + _PARTS[parts]
        return r.views[granule], rows, parts  # type: ignore[union-attr]

    def read(self, where: tuple[np.ndarray, np.ndarray, int]) -> np.ndarray:
        view, idx, parts = where
        if parts == 1:
            return view[idx]
        return view[idx].view(self.dtype).reshape(-1)

    def write(self, where: tuple[np.ndarray, np.ndarray, int], value) -> None:
        view, idx, parts = where
        if parts == 1:
            view[idx] = value
            return
        value = np.ascontiguousarray(np.broadcast_to(value, (len(idx),)), self.dtype)
        view[idx] = value.view(view.dtype).reshape(len(idx), parts)


_LOG2 = {1: 0, 2: 1, 4: 2, 8: 3}
_DTYPES = {1: np.uint8, 2: np.uint16, 4: np.uint32, 8: np.uint64}
_PARTS = {n: np.arange(n) for n in (2, 4, 8)}


def offset_fn(m: Mem, g: list[np.ndarray]) -> Callable[[np.uint32], np.ndarray]:
    """The effective address of `m` plus k - disp for every slot (k folds in the
    displacement and whatever the caller subtracts), specialised to its shape."""
    b = m.base.number if m.base is not None else None
    x = m.index.number if m.index is not None else None
    sh = _U32(_LOG2[m.scale])
    if b is None and x is None:
        return lambda k: k
    if x is None:
        return lambda k: g[b] + k
    if b is None:
        return lambda k: (g[x] << sh) + k
    if m.scale == 1:
        return lambda k: g[b] + g[x] + k
    return lambda k: g[b] + (g[x] << sh) + k


# ---- integer operands --------------------------------------------------------------------


class Operand:
    """A register, immediate or memory operand holding an integer, for every slot.

    `locate()` is None for registers and immediates and a memory location otherwise; `get`
    and `put` take what it returned. Values are uint32 arrays masked to the operand size.
    """

    __slots__ = ("get", "put", "locate", "bits")

    def __init__(self, op, ctx: LaneContext, write: bool = False):
        g = ctx.state.gpr
        self.bits = bits_of(op) if not isinstance(op, Imm) else 32
        self.locate = _no_location
        if isinstance(op, Imm):
            c = ctx.constant(op.value)
            self.get = lambda where: c
            self.put = None
        elif isinstance(op, Reg):
            self.get = reg_reader(op, g)
            self.put = reg_writer(op, g)
        elif isinstance(op, Mem):
            site = MemSite(op, op.size, write, ctx)
            self.locate = site.locate
            if op.size == 4:
                self.get = site.read
            else:
                self.get = lambda where: site.read(where).astype(np.uint32)
            self.put = site.write
        else:
            raise ValueError(f"cannot read {op}")


def _no_location() -> None:
    return None


def reg_reader(op: Reg, g: list[np.ndarray]) -> Callable[[object], np.ndarray]:
    r = op.reg
    n = r.number
    if r.size == 4:
        return lambda where: g[n]
    if r.size == 2:
        m16 = _U32(0xFFFF)
        return lambda where: g[n] & m16
    full, m8 = n & 3, _U32(0xFF)
    if r.shift:
        s8 = _U32(8)
        return lambda where: (g[full] >> s8) & m8
    return lambda where: g[full] & m8


def reg_writer(op: Reg, g: list[np.ndarray]) -> Callable[[object, np.ndarray], None]:
    r = op.reg
    n = r.number
    if r.size == 4:
        def w32(where, v: np.ndarray) -> None:
            g[n] = v
        return w32
    if r.size == 2:
        keep16 = _U32(0xFFFF0000)

        def w16(where, v: np.ndarray) -> None:
            g[n] = (g[n] & keep16) | v
        return w16
    full = n & 3
    if r.shift:
        keep_h, s8 = _U32(0xFFFF00FF), _U32(8)

        def w8h(where, v: np.ndarray) -> None:
            g[full] = (g[full] & keep_h) | (v << s8)
        return w8h
    keep_l = _U32(0xFFFFFF00)

    def w8(where, v: np.ndarray) -> None:
        g[full] = (g[full] & keep_l) | v
    return w8


def is_r32(op) -> bool:
    return isinstance(op, Reg) and op.reg.kind == "gpr" and op.reg.size == 4


def stack_site(ctx: LaneContext, disp: int, size: int, write: bool) -> MemSite:
    """[ESP + disp] (PUSH, POP, CALL, RET)."""
    return MemSite(Mem(size, base=registers.lookup("esp"), disp=disp & M32), size, write, ctx)
