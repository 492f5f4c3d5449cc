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

from pentsim.exec.compile import _ZF_FROM_RESULT, bits_of
from pentsim.exec.faults import Halt
from pentsim.exec.lane_flags import condition
from pentsim.exec.lane_mmx import LANE_OPS, LANE_SHIFTS
from pentsim.exec.lane_operands import (
    HALTED,
    M32,
    Diverge,
    LaneContext,
    MemSite,
    NeedsScalar,
    Operand,
    is_r32,
    offset_fn,
    reg_writer,
    stack_site,
)
from pentsim.exec.lane_state import SCRATCH, SCRATCH2, LaneState
from pentsim.isa import alu, registers
from pentsim.isa.mmx_ops import MMX_OPS
from pentsim.isa.mnemonics import CONDITIONS
from pentsim.isa.table import Spec, spec
from pentsim.masm.program import Imm, Instr, Mem, Reg, Target

LaneOp = Callable[[], int]
_U32 = np.uint32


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


# ---- integer templates -------------------------------------------------------------------


def _build_mov(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    dst, src = instr.operands
    nxt, g = instr.index + 1, ctx.state.gpr
    if is_r32(dst) and is_r32(src):
        d, s = dst.reg.number, src.reg.number

        def mov_rr() -> int:
            g[d] = g[s]
            return nxt
        return mov_rr
    if is_r32(dst) and isinstance(src, Imm):
        d, value = dst.reg.number, ctx.constant(src.value)

        def mov_ri() -> int:
            g[d] = value
            return nxt
        return mov_ri
    if is_r32(dst) and isinstance(src, Mem) and src.size == 4:
        d, site = dst.reg.number, MemSite(src, 4, False, ctx)

        def mov_rm() -> int:
            g[d] = site.read(site.locate())
            return nxt
        return mov_rm
    if isinstance(dst, Mem) and is_r32(src) and dst.size == 4:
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
    if row.mnemonic == "movzx" and is_r32(dst) and isinstance(src, Mem):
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
    address, k = offset_fn(src, ctx.state.gpr), _U32(src.disp & M32)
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


def _build_push(instr: Instr, row: Spec, ctx: LaneContext) -> LaneOp | None:
    (src,) = instr.operands
    size = 4 if isinstance(src, Imm) else bits_of(src) // 8
    s_op, g, nxt = Operand(src, ctx), ctx.state.gpr, instr.index + 1
    site, step = stack_site(ctx, -size, size, True), _U32(size)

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
    site, step = stack_site(ctx, 0, size, False), _U32(size)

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
    if is_r32(dst) and (is_r32(src) or isinstance(src, Imm)):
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
    put = reg_writer(Reg(registers.lookup(to)), g)

    def convert() -> int:
        put(None, compute(g[0] & source_mask))
        return nxt
    return convert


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
    site, four = stack_site(ctx, -4, 4, True), _U32(4)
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
    g, site = ctx.state.gpr, stack_site(ctx, 0, 4, False)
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
