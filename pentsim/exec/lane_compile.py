"""Decode once for a batch: each instruction becomes a closure over the arrays of N slots.

The same idea as `exec/compile.py`, one level up: a closure reads its operands as arrays
(one value per slot), calls the row's semantics on the arrays, writes the result and
returns the index of the next instruction. The semantics come from the same places:
`isa/alu.py`'s result functions take uint32 arrays as they are (`(a + b) & mask` is the
same expression on an array), MMX operations come from `exec/lane_mmx.py` and flags from
`exec/lane_flags.py`, the array forms of `mmx_ops` and the flags functions, each tested
against them.

What a closure may do besides returning the next index:

- raise `NeedsScalar` *before it changes anything*, when it cannot do the step for every
  slot at once: a memory operand whose slots are not all inside one region (a fault, or
  two buffers), a shift by CL that is 0 in some slots only, an instruction or operand
  form this module does not build (every x87 instruction, DIV, ...). The engine then runs
  that one instruction lane by lane through the scalar closures, which also raise the
  faults exactly as a scalar run does.
- raise `Diverge` with one next index per slot, after the step, when the slots disagree on
  where to go (a conditional branch, a RET to different addresses); `HALTED` marks slots
  whose RET returned to the harness.
- raise `Halt` (as the scalar code does) when every slot returned to the harness.

`build_lanes` returns None for an instruction it does not vectorise; the engine gives it a
closure that asks for the scalar path, so new instructions in the table work at once.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pentsim.exec.compile import _ZF_FROM_RESULT, RETURN_SENTINEL, bits_of
from pentsim.exec.faults import Halt
from pentsim.exec.lane_flags import condition
from pentsim.exec.lane_memory import LaneMemory, LaneRegion
from pentsim.exec.lane_mmx import LANE_OPS, LANE_SHIFTS
from pentsim.exec.lane_state import SCRATCH, SCRATCH2, LaneState
from pentsim.isa import alu
from pentsim.isa.mmx_ops import MMX_OPS
from pentsim.isa.mnemonics import CONDITIONS
from pentsim.isa.table import Spec, spec
from pentsim.masm.program import Imm, Instr, Mem, Program, Reg, Target

M32 = 0xFFFFFFFF
HALTED = -1  # a slot whose RET returned to the harness
LaneOp = Callable[[], int]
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


def build_lanes(instr: Instr, ctx: LaneContext) -> LaneOp | None:
    """The lane closure of `instr`, or None when only the scalar path can run it."""
    row = spec(instr.mnemonic)
    builder = BUILDERS.get(row.kind)
    if builder is None or row.mnemonic not in LANE_MNEMONICS:
        return None
    return builder(instr, row, ctx)


def _go(nxt: int | np.ndarray) -> int:
    """Continue at `nxt`: one index for every slot, HALTED, or one per slot."""
    if isinstance(nxt, int):
        if nxt == HALTED:
            raise Halt
        return nxt
    raise Diverge(nxt)


def _branch(cond: np.ndarray, target: int, nxt: int, n: int) -> int:
    taken = np.count_nonzero(cond)
    if taken == n:
        return target
    if not taken:
        return nxt
    raise Diverge(np.where(cond, target, nxt))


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
        self.address = _offset_fn(m, ctx.state.gpr)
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


def _offset_fn(m: Mem, g: list[np.ndarray]) -> Callable[[np.uint32], np.ndarray]:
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
            self.get = _reg_reader(op, g)
            self.put = _reg_writer(op, g)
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


def _reg_reader(op: Reg, g: list[np.ndarray]) -> Callable[[object], np.ndarray]:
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


def _reg_writer(op: Reg, g: list[np.ndarray]) -> Callable[[object, np.ndarray], None]:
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


def _is_r32(op) -> bool:
    return isinstance(op, Reg) and op.reg.kind == "gpr" and op.reg.size == 4


# ---- integer templates -------------------------------------------------------------------


def _build_mov(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, src = instr.operands
    nxt, g = instr.index + 1, ctx.state.gpr
    if _is_r32(dst) and _is_r32(src):
        d, s = dst.reg.number, src.reg.number

        def mov_rr() -> int:
            g[d] = g[s]
            return nxt
        return mov_rr
    if _is_r32(dst) and isinstance(src, Imm):
        d, value = dst.reg.number, ctx.constant(src.value)

        def mov_ri() -> int:
            g[d] = value
            return nxt
        return mov_ri
    if _is_r32(dst) and isinstance(src, Mem) and src.size == 4:
        d, site = dst.reg.number, MemSite(src, 4, False, ctx)

        def mov_rm() -> int:
            g[d] = site.read(site.locate())
            return nxt
        return mov_rm
    if isinstance(dst, Mem) and _is_r32(src) and dst.size == 4:
        s, site = src.reg.number, MemSite(dst, 4, True, ctx)

        def mov_mr() -> int:
            site.write(site.locate(), g[s])
            return nxt
        return mov_mr
    d_op, s_op = Operand(dst, ctx, write=True), Operand(src, ctx)
    mask = _U32((1 << bits_of(dst)) - 1)

    def mov() -> int:
        where_s = s_op.locate()
        where_d = d_op.locate()
        d_op.put(where_d, s_op.get(where_s) & mask)
        return nxt
    return mov


def _build_movx(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, src = instr.operands
    d_op, s_op, nxt = Operand(dst, ctx, write=True), Operand(src, ctx), instr.index + 1
    fn, src_bits, dst_bits = row.fn, bits_of(src), bits_of(dst)
    if row.mnemonic == "movzx" and _is_r32(dst) and isinstance(src, Mem):
        # a load of the source's width, widened to uint32, is the zero extension itself
        g, d, site = ctx.state.gpr, dst.reg.number, MemSite(src, src.size, False, ctx)

        def movzx_load() -> int:
            g[d] = site.read(site.locate()).astype(np.uint32)
            return nxt
        return movzx_load
    if row.mnemonic == "movzx":
        def movzx() -> int:
            d_op.put(None, fn(s_op.get(s_op.locate()), src_bits))
            return nxt
        return movzx

    def movsx() -> int:
        d_op.put(None, fn(s_op.get(s_op.locate()), src_bits, dst_bits))
        return nxt
    return movsx


def _build_lea(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, src = instr.operands
    address, k = _offset_fn(src, ctx.state.gpr), _U32(src.disp & M32)
    d_op, nxt = Operand(dst, ctx, write=True), instr.index + 1
    if src.base is None and src.index is None:
        value = ctx.constant(src.disp)
        address = lambda k: value  # noqa: E731 - a constant address is one shared array
    mask = _U32((1 << bits_of(dst)) - 1)

    def lea() -> int:
        d_op.put(None, address(k) & mask)
        return nxt
    return lea


def _build_xchg(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    a, b = instr.operands
    x, y, nxt = Operand(a, ctx, write=True), Operand(b, ctx, write=True), instr.index + 1

    def xchg() -> int:
        wx, wy = x.locate(), y.locate()
        vx, vy = x.get(wx), y.get(wy)
        x.put(wx, vy)
        y.put(wy, vx)
        return nxt
    return xchg


def _stack_site(ctx: LaneContext, disp: int, size: int, write: bool) -> MemSite:
    from pentsim.isa import registers

    return MemSite(Mem(size, base=registers.lookup("esp"), disp=disp & M32), size, write, ctx)


def _build_push(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    (src,) = instr.operands
    size = 4 if isinstance(src, Imm) else bits_of(src) // 8
    s_op, g, nxt = Operand(src, ctx), ctx.state.gpr, instr.index + 1
    site, step = _stack_site(ctx, -size, size, True), _U32(size)

    def push() -> int:
        value = s_op.get(s_op.locate())  # first: PUSH ESP pushes the old value
        site.write(site.locate(), value)
        g[4] = g[4] - step
        return nxt
    return push


def _build_pop(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    (dst,) = instr.operands
    if isinstance(dst, Mem):
        return None  # POP m addresses with the new ESP: left to the scalar path
    size = bits_of(dst) // 8
    d_op, g, nxt = Operand(dst, ctx, write=True), ctx.state.gpr, instr.index + 1
    site, step = _stack_site(ctx, 0, size, False), _U32(size)

    def pop() -> int:
        v = site.read(site.locate())
        g[4] = g[4] + step  # before the write: POP ESP loads the popped value
        d_op.put(None, v.astype(np.uint32, copy=False))
        return nxt
    return pop


def _recorder(rule: alu.FlagRule, st: LaneState):
    """The lazy EFLAGS record, as `compile._flag_recorder` leaves it (a partial one is
    chained to the pending one instead of making that real: `LaneState.defer`)."""
    fn, writes = rule.flags, rule.writes
    partial = writes != alu.STATUS

    def record(a, b, r, bits: int, cf=0) -> None:
        if partial:
            st.defer((fn, a, b, r, bits, cf), writes)
            return
        st.lazy = (fn, a, b, r, bits, cf)
        st.lazy_writes = writes
    return record


# For 32-bit operands uint32 arithmetic wraps exactly as the 32-bit mask does, so the ufunc
# alone is the result function; other sizes call alu's function on the arrays.
_UFUNC_32 = {alu.add: np.add, alu.sub: np.subtract, alu.and_: np.bitwise_and,
             alu.or_: np.bitwise_or, alu.xor: np.bitwise_xor}
_VECTOR_RESULTS = {alu.add, alu.sub, alu.and_, alu.or_, alu.xor, alu.adc, alu.sbb, alu.inc,
                   alu.dec, alu.neg, alu.not_, alu.shl, alu.shr, alu.rol, alu.ror,
                   alu.imul, alu.movzx, alu.movsx}


def _result_fn(fn, bits: int):
    if bits == 32 and fn in _UFUNC_32:
        ufunc = _UFUNC_32[fn]
        return lambda a, b, size: ufunc(a, b)
    return fn if fn in _VECTOR_RESULTS else None


def _build_alu(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, src = instr.operands
    st, nxt, bits = ctx.state, instr.index + 1, bits_of(dst)
    fn = _result_fn(row.fn, bits)
    if fn is None:
        return None
    flags_fn, writes = row.flags.flags, row.flags.writes
    if _is_r32(dst) and (_is_r32(src) or isinstance(src, Imm)):
        g, d = st.gpr, dst.reg.number
        if isinstance(src, Imm):
            b = _U32(src.value & M32)

            def alu_ri() -> int:
                a = g[d]
                r = g[d] = fn(a, b, 32)
                st.lazy = (flags_fn, a, b, r, 32, 0)
                st.lazy_writes = writes
                return nxt
            return alu_ri
        s = src.reg.number

        def alu_rr() -> int:
            a, b = g[d], g[s]
            r = g[d] = fn(a, b, 32)
            st.lazy = (flags_fn, a, b, r, 32, 0)
            st.lazy_writes = writes
            return nxt
        return alu_rr
    d_op, s_op = Operand(dst, ctx, write=True), Operand(src, ctx)
    mask = _U32((1 << bits) - 1)

    def alu_op() -> int:
        wd, ws = d_op.locate(), s_op.locate()
        a, b = d_op.get(wd), s_op.get(ws) & mask
        r = fn(a, b, bits)
        d_op.put(wd, r)
        st.lazy = (flags_fn, a, b, r, bits, 0)
        st.lazy_writes = writes
        return nxt
    return alu_op


def _build_alu_cf(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, src = instr.operands
    st, nxt, bits, fn = ctx.state, instr.index + 1, bits_of(dst), row.fn
    if fn not in _VECTOR_RESULTS:
        return None
    d_op, s_op = Operand(dst, ctx, write=True), Operand(src, ctx)
    flags_fn, writes, mask = row.flags.flags, row.flags.writes, _U32((1 << bits) - 1)

    def alu_cf() -> int:
        wd, ws = d_op.locate(), s_op.locate()
        cf = st.carry()
        a, b = d_op.get(wd), s_op.get(ws) & mask
        r = fn(a, b, bits, cf)
        d_op.put(wd, r)
        st.lazy = (flags_fn, a, b, r, bits, cf)
        st.lazy_writes = writes
        return nxt
    return alu_cf


def _build_compare(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, src = instr.operands
    st, nxt, bits = ctx.state, instr.index + 1, bits_of(dst)
    fn = _result_fn(row.fn, bits)
    if fn is None:
        return None
    d_op, s_op = Operand(dst, ctx), Operand(src, ctx)
    flags_fn, writes, mask = row.flags.flags, row.flags.writes, _U32((1 << bits) - 1)
    if isinstance(src, Imm):
        b = _U32(src.value & ((1 << bits) - 1))

        def compare_i() -> int:
            a = d_op.get(d_op.locate())
            st.lazy = (flags_fn, a, b, fn(a, b, bits), bits, 0)
            st.lazy_writes = writes
            return nxt
        return compare_i

    def compare() -> int:
        wd, ws = d_op.locate(), s_op.locate()
        a, b = d_op.get(wd), s_op.get(ws) & mask
        st.lazy = (flags_fn, a, b, fn(a, b, bits), bits, 0)
        st.lazy_writes = writes
        return nxt
    return compare


def _build_unary(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    (dst,) = instr.operands
    nxt, fn, bits = instr.index + 1, row.fn, bits_of(dst)
    if fn not in _VECTOR_RESULTS:
        return None
    d_op = Operand(dst, ctx, write=True)
    if row.flags is None:  # NOT
        def unary_noflags() -> int:
            where = d_op.locate()
            d_op.put(where, fn(d_op.get(where), bits))
            return nxt
        return unary_noflags
    record = _recorder(row.flags, ctx.state)

    def unary() -> int:
        where = d_op.locate()
        a = d_op.get(where)
        r = fn(a, bits)
        d_op.put(where, r)
        record(a, 0, r, bits)
        return nxt
    return unary


def _sar(a: np.ndarray, count, size: int) -> np.ndarray:
    """SAR on uint32 arrays: alu.sar's sign extension, then an arithmetic shift in int32."""
    s = _U32(1 << (size - 1))
    wide = ((a ^ s) - s).view(np.int32)
    return (wide >> (np.asarray(count, np.uint32) & _U32(31)).astype(np.int32)).view(
        np.uint32) & _U32((1 << size) - 1)


def _build_shift(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, count = instr.operands
    st, nxt, bits = ctx.state, instr.index + 1, bits_of(dst)
    if row.kind == "shift_cf":
        return None  # RCL/RCR rotate through 33 bits: left to the scalar path
    fn = _sar if row.fn is alu.sar else row.fn if row.fn in _VECTOR_RESULTS else None
    if fn is None:
        return None
    d_op, record = Operand(dst, ctx, write=True), _recorder(row.flags, st)

    def apply(n) -> int:
        where = d_op.locate()
        a = d_op.get(where)
        r = fn(a, n, bits)
        d_op.put(where, r)
        record(a, n, r, bits)
        return nxt
    if isinstance(count, Imm):
        n = count.value & 0xFF
        if not n & 31:
            return lambda: nxt  # a masked count of 0 changes neither operand nor flags
        return lambda: apply(n)
    c_op = Operand(count, ctx)
    m8, m5 = _U32(0xFF), _U32(31)

    def shift_cl() -> int:
        n = c_op.get(None) & m8
        moved = np.count_nonzero(n & m5)
        if not moved:
            return nxt
        if moved != len(n):
            raise NeedsScalar  # some slots shift, some do not
        return apply(n)
    return shift_cl


def _accumulator(bits: int, g: list[np.ndarray]):
    """AL/AX/EAX (with AH, DX, EDX for the high half) of MUL as arrays."""
    if bits == 8:
        def get8() -> np.ndarray:
            return g[0] & _U32(0xFF)

        def put8(lo, hi) -> None:
            g[0] = (g[0] & _U32(0xFFFF0000)) | (hi << _U32(8)) | lo
        return get8, put8
    if bits == 16:
        def get16() -> np.ndarray:
            return g[0] & _U32(0xFFFF)

        def put16(lo, hi) -> None:
            g[0] = (g[0] & _U32(0xFFFF0000)) | lo
            g[2] = (g[2] & _U32(0xFFFF0000)) | hi
        return get16, put16

    def get32() -> np.ndarray:
        return g[0]

    def put32(lo, hi) -> None:
        g[0], g[2] = lo, hi
    return get32, put32


def _wide_product(signed: bool, bits: int):
    """MUL's or one-operand IMUL's 2*bits-bit product as uint64, alu.mul / imul_wide."""
    mask = np.uint64((1 << 2 * bits) - 1)
    s = 1 << (bits - 1)
    if not signed:
        return lambda a, b: a.astype(np.uint64) * b.astype(np.uint64)

    def product(a, b) -> np.ndarray:
        sa = (a.astype(np.int64) ^ s) - s
        sb = (b.astype(np.int64) ^ s) - s
        return (sa * sb).view(np.uint64) & mask
    return product


def _build_multiply(instr: Instr, row: Spec, ctx: LaneContext, signed: bool = False,
                    rule=None) -> LaneOp | None:
    (src,) = instr.operands
    bits, nxt = bits_of(src), instr.index + 1
    s_op = Operand(src, ctx)
    get_acc, put_pair = _accumulator(bits, ctx.state.gpr)
    record = _recorder(rule or row.flags, ctx.state)
    product, mask = _wide_product(signed, bits), (1 << bits) - 1
    m, sh = np.uint64(mask), np.uint64(bits)

    def multiply() -> int:
        b = s_op.get(s_op.locate())
        a = get_acc()
        r = product(a, b)
        put_pair((r & m).astype(np.uint32), (r >> sh).astype(np.uint32))
        record(a, b, r, bits)
        return nxt
    return multiply


def _build_imul(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    ops = instr.operands
    if len(ops) == 1:
        return _build_multiply(instr, row, ctx, True, row.extra["wide_flags"])
    dst = ops[0]
    src1, src2 = (ops[0], ops[1]) if len(ops) == 2 else (ops[1], ops[2])
    bits, nxt = bits_of(dst), instr.index + 1
    x, y, d_op = Operand(src1, ctx), Operand(src2, ctx), Operand(dst, ctx, write=True)
    record, mask = _recorder(row.flags, ctx.state), _U32((1 << bits) - 1)

    def imul() -> int:
        wx, wy = x.locate(), y.locate()
        a, b = x.get(wx), y.get(wy) & mask
        r = alu.imul(a, b, bits)
        d_op.put(None, r)
        record(a, b, r, bits)
        return nxt
    return imul


def _build_multiply_unsigned(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    return _build_multiply(instr, row, ctx, False)


def _build_convert(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    g, nxt, fn = ctx.state.gpr, instr.index + 1, row.fn
    frm, to = row.extra["from"], row.extra["to"]
    source_mask, sign = _U32((1 << (8 * frm)) - 1), _U32(1 << (8 * frm - 1))
    if to in ("dx", "edx"):
        # CWD and CDQ depend on the sign bit only: alu's function of each sign
        negative, positive = _U32(fn(int(sign))), _U32(fn(0))

        def compute(x):
            return np.where((x & sign) != 0, negative, positive).astype(np.uint32)
    else:
        def compute(x):
            return fn(x)
    put = _reg_writer(Reg(_register(to)), g)

    def convert() -> int:
        put(None, compute(g[0] & source_mask))
        return nxt
    return convert


def _register(name: str):
    from pentsim.isa import registers

    return registers.lookup(name)


def _build_setcc(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    (dst,) = instr.operands
    st, d_op, nxt, cc = ctx.state, Operand(dst, ctx, write=True), instr.index + 1, \
        row.extra["cc"]

    def setcc() -> int:
        where = d_op.locate()
        d_op.put(where, condition(cc, st.eflags()).astype(np.uint32))
        return nxt
    return setcc


def _build_flag(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    st, nxt = ctx.state, instr.index + 1
    keep, set_ = _U32(~row.extra["clear"] & M32), _U32(row.extra["set"])

    def flag() -> int:
        st.flags = (st.eflags() & keep) | set_
        return nxt
    return flag


def _build_nop(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    nxt = instr.index + 1
    return lambda: nxt


# ---- control flow ------------------------------------------------------------------------


def _direct(op, ctx: LaneContext) -> int | None:
    """A direct target's index (None when the target is not an instruction: the scalar
    path faults there)."""
    return ctx.index_of.get(op.address) if isinstance(op, Target) else None


def _build_jcc(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    target = _direct(instr.operands[0], ctx)
    if target is None:
        return None
    st, nxt, n, cc = ctx.state, instr.index + 1, ctx.n, row.extra["cc"]
    if cc in (4, 5):  # JE/JNE: ZF is `result == 0` for the common records, as in compile.py
        zero = np.equal if cc == 4 else np.not_equal

        def jz() -> int:
            lazy = st.lazy
            if lazy is not None and lazy[0] in _ZF_FROM_RESULT:
                return _branch(zero(lazy[3], 0), target, nxt, n)
            return _branch(condition(cc, st.eflags()), target, nxt, n)
        return jz
    if cc in (2, 3):  # JB/JAE: CF of a pending SUB or CMP is a < b
        below = np.less if cc == 2 else np.greater_equal

        def jb() -> int:
            lazy = st.lazy
            if lazy is not None and lazy[0] is alu.flags_sub:
                return _branch(below(lazy[1], lazy[2]), target, nxt, n)
            return _branch(condition(cc, st.eflags()), target, nxt, n)
        return jb

    def jcc() -> int:
        return _branch(condition(cc, st.eflags()), target, nxt, n)
    return jcc


def _build_jmp(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    (op,) = instr.operands
    if isinstance(op, Target):
        target = _direct(op, ctx)
        return None if target is None else (lambda: target)
    where = Operand(op, ctx)

    def jmp() -> int:
        return _go(ctx.targets(where.get(where.locate())))
    return jmp


def _build_call(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    (op,) = instr.operands
    g, ret = ctx.state.gpr, ctx.constant(instr.next_address)
    site, four = _stack_site(ctx, -4, 4, True), _U32(4)
    if isinstance(op, Target):
        target = _direct(op, ctx)
        if target is None:
            return None

        def call() -> int:
            site.write(site.locate(), ret)
            g[4] = g[4] - four
            return target
        return call
    where = Operand(op, ctx)

    def call_indirect() -> int:
        to = ctx.targets(where.get(where.locate()))
        site.write(site.locate(), ret)
        g[4] = g[4] - four
        return _go(to)
    return call_indirect


def _build_ret(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    g, site = ctx.state.gpr, _stack_site(ctx, 0, 4, False)
    extra = _U32(4 + (instr.operands[0].value if instr.operands else 0))

    def ret() -> int:
        to = ctx.targets(site.read(site.locate()))
        g[4] = g[4] + extra
        return _go(to)
    return ret


def _build_loop(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    target = _direct(instr.operands[0], ctx)
    if target is None:
        return None
    g, nxt, n, one = ctx.state.gpr, instr.index + 1, ctx.n, _U32(1)

    def loop() -> int:
        ecx = g[1] = g[1] - one
        return _branch(ecx != 0, target, nxt, n)
    return loop


def _build_jecxz(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    target = _direct(instr.operands[0], ctx)
    if target is None:
        return None
    g, nxt, n = ctx.state.gpr, instr.index + 1, ctx.n
    return lambda: _branch(g[1] == 0, target, nxt, n)


# ---- MMX ---------------------------------------------------------------------------------


def _mmx_step(st: LaneState, index: int, bit: int, nxt: int, work: Callable[[], None],
              before: Callable[[], object] | None = None) -> LaneOp:
    """An MMX instruction: `before` (locate and load a memory source: may raise
    NeedsScalar, so it comes first), the MMX entry when the x87 view needs it, `work`, and
    the destination's sign/exponent marked for 0xFFFF (LaneState.sync_sexp)."""
    if before is None:
        def mmx() -> int:
            if not st.mmx_ready:
                st.enter_mmx(index)
            work()
            st.sexp_pending |= bit
            return nxt
        return mmx

    def mmx_load() -> int:
        before()
        if not st.mmx_ready:
            st.enter_mmx(index)
        work()
        st.sexp_pending |= bit
        return nxt
    return mmx_load


def _build_mmx(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, src = instr.operands
    st, nxt, index = ctx.state, instr.index + 1, instr.index
    d = dst.reg.number
    dest, bit = st.rows[d], 1 << d
    scratch = st.rows[SCRATCH]
    if row.kind == "mmx_shift":
        make_shift = LANE_SHIFTS.get(row.mnemonic)
        if make_shift is None:
            return None
        shift = make_shift(dest)
        if isinstance(src, Imm):
            count = src.value & M32
            return _mmx_step(st, index, bit, nxt, lambda: shift(count))
        if isinstance(src, Reg):
            counts = st.rows[src.reg.number].u64  # read before the shift writes
            return _mmx_step(st, index, bit, nxt, lambda: shift(counts))
        site = MemSite(src, src.size, False, ctx)
        loaded = scratch.u64
        return _mmx_step(st, index, bit, nxt, lambda: shift(loaded),
                         lambda: np.copyto(loaded, site.read(site.locate())))
    make = LANE_OPS.get(row.mnemonic)
    if make is None:
        return None
    if isinstance(src, Reg) and src.reg.number != d:
        return _mmx_step(st, index, bit, nxt, make(dest, st.rows[src.reg.number]))
    if isinstance(src, Reg):  # the same register: the operations want distinct rows
        copy, source = st.rows[SCRATCH2].u64, dest.u64
        return _mmx_step(st, index, bit, nxt, make(dest, st.rows[SCRATCH2]),
                         lambda: np.copyto(copy, source))
    site = MemSite(src, src.size, False, ctx)
    loaded = scratch.u64  # zero-extended from an m32 source
    return _mmx_step(st, index, bit, nxt, make(dest, scratch),
                     lambda: np.copyto(loaded, site.read(site.locate())))


def _build_mmx_move(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    """MOVD and MOVQ in every direction."""
    dst, src = instr.operands
    st, nxt, index, g = ctx.state, instr.index + 1, instr.index, ctx.state.gpr
    to_mmx = isinstance(dst, Reg) and dst.reg.kind == "mmx"
    if to_mmx:
        d = dst.reg.number
        dest, bit = st.rows[d], 1 << d
        if isinstance(src, Reg) and src.reg.kind == "mmx":
            source = st.rows[src.reg.number]

            def move_rr() -> int:
                if not st.mmx_ready:
                    st.enter_mmx(index)
                np.copyto(dest.u64, source.u64)
                st.sexp_pending |= bit
                return nxt
            return move_rr
        if isinstance(src, Reg):
            n = src.reg.number

            def movd_from_gpr() -> int:
                if not st.mmx_ready:
                    st.enter_mmx(index)
                np.copyto(dest.u64, g[n])
                st.sexp_pending |= bit
                return nxt
            return movd_from_gpr
        site = MemSite(src, src.size, False, ctx)

        def move_load() -> int:
            value = site.read(site.locate())
            if not st.mmx_ready:
                st.enter_mmx(index)
            np.copyto(dest.u64, value)
            st.sexp_pending |= bit
            return nxt
        return move_load
    source = st.rows[src.reg.number]
    wide = row.kind == "movq"
    if isinstance(dst, Reg):  # MOVD r32, mm
        n = dst.reg.number

        def movd_to_gpr() -> int:
            if not st.mmx_ready:
                st.enter_mmx(index)
            g[n] = source.lo32.copy()
            return nxt
        return movd_to_gpr
    site = MemSite(dst, dst.size, True, ctx)

    def move_store() -> int:
        where = site.locate()
        if not st.mmx_ready:
            st.enter_mmx(index)
        site.write(where, source.u64 if wide else source.lo32)
        return nxt
    return move_store


def _build_emms(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    st, nxt = ctx.state, instr.index + 1

    def emms() -> int:
        st.emms()
        return nxt
    return emms


# The mnemonics these templates were written for. A row added to the table later, even of
# a kind listed below (LOOPE beside LOOP, PUSHFD beside PUSH), runs on the scalar path
# until a lane template is written and tested for it.
LANE_MNEMONICS = frozenset({
    "mov", "movzx", "movsx", "lea", "xchg", "push", "pop", "add", "adc", "sub", "sbb", "and",
    "or", "xor", "cmp", "test", "inc", "dec", "neg", "not", "shl", "shr", "sar", "rol", "ror",
    "mul", "imul", "cbw", "cwde", "cwd", "cdq", "jmp", "call", "ret", "loop", "jecxz", "nop",
    "clc", "stc", "cld", "std", "movd", "movq", "emms",
    *(f"j{cc}" for cc in CONDITIONS), *(f"set{cc}" for cc in CONDITIONS), *MMX_OPS,
})

BUILDERS: dict[str, Callable[[Instr, Spec, LaneContext], LaneOp | None]] = {
    "mov": _build_mov, "movx": _build_movx, "lea": _build_lea, "xchg": _build_xchg,
    "push": _build_push, "pop": _build_pop, "alu": _build_alu, "alu_cf": _build_alu_cf,
    "compare": _build_compare, "unary": _build_unary, "shift": _build_shift,
    "shift_cf": _build_shift, "multiply": _build_multiply_unsigned, "imul": _build_imul,
    "convert": _build_convert, "setcc": _build_setcc, "flag": _build_flag,
    "nop": _build_nop, "jcc": _build_jcc, "jmp": _build_jmp, "call": _build_call,
    "ret": _build_ret, "loop": _build_loop, "jecxz": _build_jecxz,
    "mmx": _build_mmx, "mmx_shift": _build_mmx, "movd": _build_mmx_move,
    "movq": _build_mmx_move, "emms": _build_emms,
}
