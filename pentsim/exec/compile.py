"""Decode once: turn each laid-out instruction into a Python closure over the machine state.

Why closures: the interpreter's budget is about a microsecond per simulated instruction. A
loop that re-inspected operands on every step (is it a register? which size? is there an
index?) would spend that budget before computing anything. Here every operand becomes a
small getter or setter specialised to its shape, chosen once, and every instruction becomes
one closure that reads its operands, calls the row's pure semantic function
(`isa/alu.py`, `isa/mmx_ops.py`, `isa/f80.py`) and returns the index of the next
instruction. `BUILDERS` maps each table `kind` (`isa/table.py`) to the function that builds
its closure, so the instruction table stays data and each template is written once.
"""

from __future__ import annotations

from collections.abc import Callable

from pentsim.exec.faults import ExecFault, Halt, RanPastEnd
from pentsim.exec.memory import Memory
from pentsim.exec.state import TAG_EMPTY, TAG_VALID, CpuState
from pentsim.isa import alu, f80
from pentsim.isa.table import Spec, spec
from pentsim.masm.program import Imm, Instr, Mem, Program, Reg, Target

M32 = 0xFFFFFFFF
RETURN_SENTINEL = 0xFFFFFFF0  # the return address of the entry call: returning there ends a run
Op = Callable[[], int]


class Context:
    """What the builders need: the state, the memory, the program and where code lives."""

    def __init__(self, program: Program, state: CpuState, memory: Memory):
        self.program = program
        self.state = state
        self.memory = memory
        self.index_of = {i.address: i.index for i in program.instructions}
        if program.instructions:  # a jump to a label after the last instruction runs off
            self.index_of.setdefault(program.instructions[-1].next_address,
                                     len(program.instructions))
        self.warned: set[int] = set()
        self.tsc = [0]  # RDTSC's counter, shared by every RDTSC of the program

    def index(self, address: int) -> int:
        """The instruction index at `address`; a jump anywhere else is a fault."""
        i = self.index_of.get(address)
        if i is None:
            if address == RETURN_SENTINEL:
                raise Halt
            raise ExecFault(f"jump to {address:#010x} ({self.program.nearest_symbol(address)}),"
                            " which is not the start of an instruction")
        return i


def compile_program(program: Program, state: CpuState, memory: Memory) -> list[Op]:
    """One closure per instruction of `program`, in index order, and one more after the
    last: reaching it means the code ran past its end without returning (a PROC with no
    RET, the most likely beginner mistake), which is a fault and not an IndexError."""
    ctx = Context(program, state, memory)
    return [build(instr, ctx) for instr in program.instructions] + [_past_the_end(program)]


def _past_the_end(program: Program) -> Op:
    last = program.instructions[-1] if program.instructions else None
    where = (f"{last.proc}" if last is not None and last.proc else "the code")

    def past_the_end() -> int:
        raise RanPastEnd(f"execution ran past the end of {where} (no RET?)")
    return past_the_end


def build(instr: Instr, ctx: Context) -> Op:
    row = spec(instr.mnemonic)
    return BUILDERS[row.kind](instr, row, ctx)


# ---- operands --------------------------------------------------------------------------


def bits_of(op) -> int:
    if isinstance(op, Reg):
        return op.reg.size * 8
    if isinstance(op, Mem):
        return op.size * 8
    raise ValueError(f"{op} has no size")


def address_fn(m: Mem, g: list[int]) -> Callable[[], int]:
    """The effective address of `m` as a closure specialised to its shape."""
    disp = m.disp
    b = m.base.number if m.base is not None else None
    x = m.index.number if m.index is not None else None
    s = m.scale
    if b is None and x is None:
        return lambda: disp
    if x is None:
        return (lambda: g[b]) if disp == 0 else (lambda: (g[b] + disp) & M32)
    if b is None:
        return lambda: (g[x] * s + disp) & M32
    return lambda: (g[b] + g[x] * s + disp) & M32


def reader(op, ctx: Context) -> Callable[[], int]:
    """A closure returning the operand's current value (unsigned, operand-sized)."""
    st = ctx.state
    if isinstance(op, Imm):
        value = op.value & M32
        return lambda: value
    if isinstance(op, Reg):
        r, g = op.reg, st.gpr
        n = r.number
        if r.kind == "mmx":
            mant = st.mant
            return lambda: mant[n]
        if r.size == 4:
            return lambda: g[n]
        if r.size == 2:
            return lambda: g[n] & 0xFFFF
        full = r.number & 3
        if r.shift:
            return lambda: (g[full] >> 8) & 0xFF
        return lambda: g[full] & 0xFF
    if isinstance(op, Mem):
        ea, rd, size = address_fn(op, st.gpr), ctx.memory.read, op.size
        return lambda: rd(ea(), size)
    raise ValueError(f"cannot read {op}")


def writer(op, ctx: Context) -> Callable[[int], None]:
    """A closure storing an operand-sized value into the operand."""
    st = ctx.state
    if isinstance(op, Reg):
        r, g = op.reg, st.gpr
        n = r.number
        if r.kind == "mmx":
            return _mmx_writer(n, st)
        if r.size == 4:
            def w32(v: int) -> None:
                g[n] = v
            return w32
        if r.size == 2:
            def w16(v: int) -> None:
                g[n] = (g[n] & 0xFFFF0000) | v
            return w16
        full = n & 3
        if r.shift:
            def w8h(v: int) -> None:
                g[full] = (g[full] & 0xFFFF00FF) | (v << 8)
            return w8h

        def w8(v: int) -> None:
            g[full] = (g[full] & 0xFFFFFF00) | v
        return w8
    if isinstance(op, Mem):
        ea, wr, size = address_fn(op, st.gpr), ctx.memory.write, op.size

        def wm(v: int) -> None:
            wr(ea(), size, v)
        return wm
    raise ValueError(f"cannot write {op}")


def _mmx_writer(n: int, st: CpuState) -> Callable[[int], None]:
    mant, sexp = st.mant, st.sexp

    def w(v: int) -> None:
        mant[n] = v
        sexp[n] = 0xFFFF  # an MMX write sets bits 79:64 to all ones (SDM Vol. 1, 9.5.1)
    return w


def _next(instr: Instr) -> int:
    return instr.index + 1


# ---- integer templates -----------------------------------------------------------------


def _build_mov(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    nxt = _next(instr)
    if isinstance(dst, Reg) and dst.reg.size == 4 and isinstance(src, Reg) and src.reg.size == 4:
        g, d, s = ctx.state.gpr, dst.reg.number, src.reg.number

        def mov_rr() -> int:
            g[d] = g[s]
            return nxt
        return mov_rr
    get, put = reader(src, ctx), writer(dst, ctx)
    mask = (1 << bits_of(dst)) - 1

    def mov() -> int:
        put(get() & mask)
        return nxt
    return mov


def _build_movx(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    get, put, nxt = reader(src, ctx), writer(dst, ctx), _next(instr)
    fn, src_bits, dst_bits = row.fn, bits_of(src), bits_of(dst)
    if row.mnemonic == "movzx":
        def movzx() -> int:
            put(fn(get(), src_bits))
            return nxt
        return movzx

    def movsx() -> int:
        put(fn(get(), src_bits, dst_bits))
        return nxt
    return movsx


def _build_lea(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    ea, put, nxt = address_fn(src, ctx.state.gpr), writer(dst, ctx), _next(instr)
    mask = (1 << bits_of(dst)) - 1

    def lea() -> int:
        put(ea() & mask)
        return nxt
    return lea


def _build_xchg(instr: Instr, row: Spec, ctx: Context) -> Op:
    a, b = instr.operands
    get_a, get_b, put_a, put_b = reader(a, ctx), reader(b, ctx), writer(a, ctx), writer(b, ctx)
    nxt = _next(instr)

    def xchg() -> int:
        x, y = get_a(), get_b()
        put_a(y)
        put_b(x)
        return nxt
    return xchg


def _build_push(instr: Instr, row: Spec, ctx: Context) -> Op:
    (src,) = instr.operands
    size = 4 if isinstance(src, Imm) else bits_of(src) // 8
    get, g, wr, nxt = reader(src, ctx), ctx.state.gpr, ctx.memory.write, _next(instr)

    def push() -> int:
        v = get()  # read first: PUSH ESP pushes the old value
        esp = (g[4] - size) & M32
        wr(esp, size, v & ((1 << (8 * size)) - 1))
        g[4] = esp
        return nxt
    return push


def _build_pop(instr: Instr, row: Spec, ctx: Context) -> Op:
    (dst,) = instr.operands
    size = bits_of(dst) // 8
    put, g, rd, nxt = writer(dst, ctx), ctx.state.gpr, ctx.memory.read, _next(instr)

    def pop() -> int:
        v = rd(g[4], size)
        g[4] = (g[4] + size) & M32  # before the store: POP [ESP] addresses the new ESP
        put(v)
        return nxt
    return pop


def _flag_recorder(rule: alu.FlagRule, st: CpuState):
    """What every flag-setting template does after computing: leave a lazy record.

    A rule that writes fewer bits than the pending record owns (INC and DEC keep CF) makes
    the old record real first, so the bits it does not write keep their values.
    """
    fn, writes = rule.flags, rule.writes
    partial = writes != alu.STATUS

    def record(a: int, b: int, r: int, bits: int, cf: int = 0) -> None:
        if partial and st.lazy_writes & ~writes:
            st.eflags()
        st.lazy = (fn, a, b, r, bits, cf)
        st.lazy_writes = writes
    return record


def _build_alu(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    st, nxt, fn = ctx.state, _next(instr), row.fn
    bits = bits_of(dst)
    flags_fn, writes = row.flags.flags, row.flags.writes
    if isinstance(dst, Reg) and bits == 32 and isinstance(src, Reg | Imm):
        g, d = st.gpr, dst.reg.number
        if isinstance(src, Imm):
            b = src.value & M32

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
    get_d, get_s, put = reader(dst, ctx), reader(src, ctx), writer(dst, ctx)
    mask = (1 << bits) - 1

    def alu_op() -> int:
        a, b = get_d(), get_s() & mask
        r = fn(a, b, bits)
        put(r)
        st.lazy = (flags_fn, a, b, r, bits, 0)
        st.lazy_writes = writes
        return nxt
    return alu_op


def _build_alu_cf(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    st, nxt, fn, bits = ctx.state, _next(instr), row.fn, bits_of(dst)
    get_d, get_s, put = reader(dst, ctx), reader(src, ctx), writer(dst, ctx)
    flags_fn, writes, mask = row.flags.flags, row.flags.writes, (1 << bits) - 1

    def alu_cf() -> int:
        cf = st.eflags() & 1
        a, b = get_d(), get_s() & mask
        r = fn(a, b, bits, cf)
        put(r)
        st.lazy = (flags_fn, a, b, r, bits, cf)
        st.lazy_writes = writes
        return nxt
    return alu_cf


def _build_compare(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    st, nxt, fn, bits = ctx.state, _next(instr), row.fn, bits_of(dst)
    get_d, get_s = reader(dst, ctx), reader(src, ctx)
    flags_fn, writes, mask = row.flags.flags, row.flags.writes, (1 << bits) - 1

    def compare() -> int:
        a, b = get_d(), get_s() & mask
        st.lazy = (flags_fn, a, b, fn(a, b, bits), bits, 0)
        st.lazy_writes = writes
        return nxt
    return compare


def _build_unary(instr: Instr, row: Spec, ctx: Context) -> Op:
    (dst,) = instr.operands
    nxt, fn, bits = _next(instr), row.fn, bits_of(dst)
    get, put = reader(dst, ctx), writer(dst, ctx)
    if row.flags is None:  # NOT
        def unary_noflags() -> int:
            put(fn(get(), bits))
            return nxt
        return unary_noflags
    record = _flag_recorder(row.flags, ctx.state)

    def unary() -> int:
        a = get()
        r = fn(a, bits)
        put(r)
        record(a, 0, r, bits)
        return nxt
    return unary


def _build_shift(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, count = instr.operands
    st, nxt, fn, bits = ctx.state, _next(instr), row.fn, bits_of(dst)
    get, get_n, put = reader(dst, ctx), reader(count, ctx), writer(dst, ctx)
    record = _flag_recorder(row.flags, st)
    with_cf = row.kind == "shift_cf"

    def shift() -> int:
        n = get_n() & 0xFF
        if not n & 31:
            return nxt  # a masked count of 0 changes neither the operand nor the flags
        cf = st.eflags() & 1 if with_cf else 0
        a = get()
        r = fn(a, n, bits, cf) if with_cf else fn(a, n, bits)
        put(r)
        record(a, n, r, bits, cf)
        return nxt
    return shift


def _build_double_shift(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src, count = instr.operands
    nxt, fn, bits = _next(instr), row.fn, bits_of(dst)
    get, get_s, get_n, put = reader(dst, ctx), reader(src, ctx), reader(count, ctx), \
        writer(dst, ctx)
    record = _flag_recorder(row.flags, ctx.state)

    def double_shift() -> int:
        n = get_n() & 0xFF
        if not n & 31:
            return nxt
        a = get()
        r = fn(a, get_s(), n, bits)
        put(r)
        record(a, n, r, bits)
        return nxt
    return double_shift


def _accumulator(bits: int, ctx: Context):
    """Readers/writers of AL/AX/EAX and the high half (AH, DX, EDX) for MUL/DIV."""
    g = ctx.state.gpr
    if bits == 8:
        def get_acc() -> int:
            return g[0] & 0xFFFF  # AX, the 16-bit dividend; MUL masks it to AL

        def put_pair(lo: int, hi: int) -> None:
            g[0] = (g[0] & 0xFFFF0000) | (hi << 8) | lo
        return get_acc, put_pair
    if bits == 16:
        def get_acc16() -> int:
            return ((g[2] & 0xFFFF) << 16) | (g[0] & 0xFFFF)

        def put_pair16(lo: int, hi: int) -> None:
            g[0] = (g[0] & 0xFFFF0000) | lo
            g[2] = (g[2] & 0xFFFF0000) | hi
        return get_acc16, put_pair16

    def get_acc32() -> int:
        return (g[2] << 32) | g[0]

    def put_pair32(lo: int, hi: int) -> None:
        g[0], g[2] = lo, hi
    return get_acc32, put_pair32


def _build_multiply(instr: Instr, row: Spec, ctx: Context, fn=None, rule=None) -> Op:
    (src,) = instr.operands
    bits, nxt, get = bits_of(src), _next(instr), reader(src, ctx)
    fn, rule = fn or row.fn, rule or row.flags
    get_acc, put_pair = _accumulator(bits, ctx)
    record, mask = _flag_recorder(rule, ctx.state), (1 << bits) - 1

    def multiply() -> int:
        a, b = get_acc() & mask, get()
        r = fn(a, b, bits)
        put_pair(r & mask, r >> bits)
        record(a, b, r, bits)
        return nxt
    return multiply


def _build_imul(instr: Instr, row: Spec, ctx: Context) -> Op:
    ops = instr.operands
    if len(ops) == 1:
        return _build_multiply(instr, row, ctx, row.extra["wide"], row.extra["wide_flags"])
    dst = ops[0]
    src1, src2 = (ops[0], ops[1]) if len(ops) == 2 else (ops[1], ops[2])
    bits, nxt, fn = bits_of(dst), _next(instr), row.fn
    get1, get2, put = reader(src1, ctx), reader(src2, ctx), writer(dst, ctx)
    record, mask = _flag_recorder(row.flags, ctx.state), (1 << bits) - 1

    def imul() -> int:
        a, b = get1(), get2() & mask
        r = fn(a, b, bits)
        put(r)
        record(a, b, r, bits)
        return nxt
    return imul


def _build_divide(instr: Instr, row: Spec, ctx: Context) -> Op:
    (src,) = instr.operands
    bits, nxt, fn, get = bits_of(src), _next(instr), row.fn, reader(src, ctx)
    get_acc, put_pair = _accumulator(bits, ctx)
    name = row.mnemonic.upper()

    def divide() -> int:
        try:
            q, r = fn(get_acc(), get(), bits)
        except alu.DivideError as e:
            raise ExecFault(f"#DE divide error: {name} {e}") from None
        put_pair(q, r)
        return nxt
    return divide


def _build_convert(instr: Instr, row: Spec, ctx: Context) -> Op:
    g, nxt, fn = ctx.state.gpr, _next(instr), row.fn
    source_mask = (1 << (8 * row.extra["from"])) - 1
    to = row.extra["to"]
    store = {"ax": lambda v: g.__setitem__(0, (g[0] & 0xFFFF0000) | v),
             "eax": lambda v: g.__setitem__(0, v),
             "dx": lambda v: g.__setitem__(2, (g[2] & 0xFFFF0000) | v),
             "edx": lambda v: g.__setitem__(2, v)}[to]

    def convert() -> int:
        store(fn(g[0] & source_mask))
        return nxt
    return convert


def _build_setcc(instr: Instr, row: Spec, ctx: Context) -> Op:
    (dst,) = instr.operands
    st, put, nxt = ctx.state, writer(dst, ctx), _next(instr)
    test = alu.CONDITION_TESTS[row.extra["cc"]]

    def setcc() -> int:
        put(1 if test(st.eflags()) else 0)
        return nxt
    return setcc


def _build_flag(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt = ctx.state, _next(instr)
    keep, set_ = ~row.extra["clear"], row.extra["set"]

    def flag() -> int:
        st.flags = (st.eflags() & keep) | set_
        return nxt
    return flag


def _build_cmc(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt = ctx.state, _next(instr)

    def cmc() -> int:
        st.flags = st.eflags() ^ alu.CF
        return nxt
    return cmc


# ---- string instructions ---------------------------------------------------------------
# One iteration of each string instruction, as a closure over the state that takes the step
# (+size, or -size when DF is set). CMPS and SCAS return the two values they compared, in
# CMP's order (the flags are those of CMP first, second). ESI is g[6], EDI g[7], ECX g[1].


def _string_step(op: str, size: int, ctx: Context) -> Callable[[int], tuple[int, int] | None]:
    g, rd, wr = ctx.state.gpr, ctx.memory.read, ctx.memory.write
    keep = M32 ^ ((1 << (8 * size)) - 1)  # the bits of EAX above AL/AX
    mask = M32 ^ keep

    def movs(d: int) -> None:
        wr(g[7], size, rd(g[6], size))
        g[6] = (g[6] + d) & M32
        g[7] = (g[7] + d) & M32

    def lods(d: int) -> None:
        g[0] = (g[0] & keep) | rd(g[6], size)
        g[6] = (g[6] + d) & M32

    def stos(d: int) -> None:
        wr(g[7], size, g[0] & mask)
        g[7] = (g[7] + d) & M32

    def cmps(d: int) -> tuple[int, int]:
        a, b = rd(g[6], size), rd(g[7], size)
        g[6] = (g[6] + d) & M32
        g[7] = (g[7] + d) & M32
        return a, b

    def scas(d: int) -> tuple[int, int]:
        b = rd(g[7], size)
        g[7] = (g[7] + d) & M32
        return g[0] & mask, b

    return {"movs": movs, "lods": lods, "stos": stos, "cmps": cmps, "scas": scas}[op]


def _build_string(instr: Instr, row: Spec, ctx: Context) -> Op:
    """MOVS, LODS, STOS, CMPS, SCAS, alone or repeated (Intel SDM Vol. 2, "REP/REPE/REPNE").

    REP runs the instruction ECX times, decrementing ECX after each iteration (0 runs it
    never). REPE/REPNE also stop after an iteration whose compare left ZF clear/set. The
    registers are updated per iteration, so a fault part way leaves them where the CPU
    leaves them. CMPS and SCAS leave the flags of their last compare (none if ECX was 0).
    """
    op, size = row.extra["op"], row.extra["size"]
    st, g, nxt = ctx.state, ctx.state.gpr, _next(instr)
    step = _string_step(op, size, ctx)
    bits, compares = 8 * size, row.flags is not None
    flags_fn, writes, DF = alu.flags_sub, alu.STATUS, alu.DF  # noqa: N806
    mask = (1 << bits) - 1
    if instr.rep is None:
        if not compares:
            def string() -> int:
                step(-size if st.flags & DF else size)
                return nxt
            return string

        def compare() -> int:
            a, b = step(-size if st.flags & DF else size)
            st.lazy = (flags_fn, a, b, (a - b) & mask, bits, 0)
            st.lazy_writes = writes
            return nxt
        return compare
    if not compares:
        def rep() -> int:
            d = -size if st.flags & DF else size
            while g[1]:
                step(d)
                g[1] = (g[1] - 1) & M32
            return nxt
        return rep
    while_equal = instr.rep == "repe"

    def rep_compare() -> int:
        if not g[1]:
            return nxt
        d = -size if st.flags & DF else size
        while True:
            a, b = step(d)
            g[1] = (g[1] - 1) & M32
            if not g[1] or (a == b) != while_equal:
                break
        st.lazy = (flags_fn, a, b, (a - b) & mask, bits, 0)
        st.lazy_writes = writes
        return nxt
    return rep_compare


# ---- the rest of the integer set ------------------------------------------------------


def _set_status(st: CpuState, bits: int, writes: int = alu.STATUS) -> None:
    """Write the flags in `writes` directly (for instructions that are rare enough not to
    need a lazy record)."""
    st.flags = (st.eflags() & ~writes) | bits


def _build_loopcc(instr: Instr, row: Spec, ctx: Context) -> Op:
    """LOOPE/LOOPNE: ECX -= 1 (no flags), then jump if ECX != 0 and ZF is set/clear."""
    st, g, nxt = ctx.state, ctx.state.gpr, _next(instr)
    target, want = _target(instr.operands[0], ctx), row.extra["zf"]

    def loopcc() -> int:
        g[1] = (g[1] - 1) & M32
        return target if g[1] and bool(st.eflags() & alu.ZF) == want else nxt
    return loopcc


def _build_xlat(instr: Instr, row: Spec, ctx: Context) -> Op:
    g, rd, nxt = ctx.state.gpr, ctx.memory.read, _next(instr)

    def xlat() -> int:
        g[0] = (g[0] & 0xFFFFFF00) | rd((g[3] + (g[0] & 0xFF)) & M32, 1)
        return nxt
    return xlat


def _build_bswap(instr: Instr, row: Spec, ctx: Context) -> Op:
    g, n, fn, nxt = ctx.state.gpr, instr.operands[0].reg.number, row.fn, _next(instr)

    def bswap() -> int:
        g[n] = fn(g[n])
        return nxt
    return bswap


def _build_bitscan(instr: Instr, row: Spec, ctx: Context) -> Op:
    """BSF/BSR: a zero source sets ZF and leaves the destination as it was."""
    dst, src = instr.operands
    get, put, fn, nxt = reader(src, ctx), writer(dst, ctx), row.fn, _next(instr)
    record, bits = _flag_recorder(row.flags, ctx.state), bits_of(dst)

    def bitscan() -> int:
        a = get()
        if a:
            put(fn(a))
        record(a, 0, 0, bits)
        return nxt
    return bitscan


_BIT_OPS = {None: lambda v, m: v, "set": lambda v, m: v | m, "reset": lambda v, m: v & ~m,
            "complement": lambda v, m: v ^ m}


def _build_bittest(instr: Instr, row: Spec, ctx: Context) -> Op:
    """BT, BTS, BTR, BTC: CF = the selected bit, which BTS/BTR/BTC then set, clear or flip.

    A memory destination with a register offset reaches beyond the addressed word, as the
    CPU does (`alu.bit_offset`).
    """
    dst, offset = instr.operands
    bits, nxt, op = bits_of(dst), _next(instr), row.extra["op"]
    change, record = _BIT_OPS[op], _flag_recorder(row.flags, ctx.state)
    get_off = reader(offset, ctx)
    size = bits // 8
    if isinstance(dst, Reg) or isinstance(offset, Imm):
        get, put = reader(dst, ctx), writer(dst, ctx)

        def bittest() -> int:
            n = get_off() & (bits - 1)
            v = get()
            if op is not None:
                put(change(v, 1 << n))
            record(0, 0, (v >> n) & 1, bits)
            return nxt
        return bittest
    ea, rd, wr = address_fn(dst, ctx.state.gpr), ctx.memory.read, ctx.memory.write
    bit_offset = alu.bit_offset

    def bittest_far() -> int:
        disp, n = bit_offset(get_off(), bits, False)
        address = (ea() + disp) & M32
        v = rd(address, size)
        if op is not None:
            wr(address, size, change(v, 1 << n))
        record(0, 0, (v >> n) & 1, bits)
        return nxt
    return bittest_far


def _accumulator_access(bits: int, g: list[int]):
    """AL/AX/EAX as a getter and a setter."""
    mask = (1 << bits) - 1

    def get() -> int:
        return g[0] & mask

    def put(v: int) -> None:
        g[0] = (g[0] & (M32 ^ mask)) | v
    return get, put


def _build_cmpxchg(instr: Instr, row: Spec, ctx: Context) -> Op:
    """CMPXCHG: flags of CMP accumulator, destination; if equal the destination takes the
    source, else the accumulator takes the destination. The destination is written either
    way (with its own value when not equal), as the locked read-modify-write does."""
    dst, src = instr.operands
    bits, nxt, st = bits_of(dst), _next(instr), ctx.state
    get_d, put_d, get_s = reader(dst, ctx), writer(dst, ctx), reader(src, ctx)
    get_acc, put_acc = _accumulator_access(bits, st.gpr)
    flags_fn, mask = row.flags.flags, (1 << bits) - 1

    def cmpxchg() -> int:
        a, d = get_acc(), get_d()
        st.lazy = (flags_fn, a, d, (a - d) & mask, bits, 0)
        st.lazy_writes = alu.STATUS
        if a == d:
            put_d(get_s())
        else:
            put_d(d)
            put_acc(d)
        return nxt
    return cmpxchg


def _build_cmpxchg8b(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, g, nxt = ctx.state, ctx.state.gpr, _next(instr)
    ea, rd, wr = address_fn(instr.operands[0], g), ctx.memory.read, ctx.memory.write

    def cmpxchg8b() -> int:
        address = ea()
        v = rd(address, 8)
        if v == (g[2] << 32 | g[0]):
            wr(address, 8, g[1] << 32 | g[3])
            _set_status(st, alu.ZF, alu.ZF)
        else:
            wr(address, 8, v)
            g[0], g[2] = v & M32, v >> 32
            _set_status(st, 0, alu.ZF)
        return nxt
    return cmpxchg8b


def _build_xadd(instr: Instr, row: Spec, ctx: Context) -> Op:
    """XADD: TEMP = SRC + DEST; SRC = DEST; DEST = TEMP (so `xadd eax, eax` doubles)."""
    dst, src = instr.operands
    bits, nxt, st, fn = bits_of(dst), _next(instr), ctx.state, row.fn
    get_d, put_d, get_s, put_s = reader(dst, ctx), writer(dst, ctx), reader(src, ctx), \
        writer(src, ctx)
    flags_fn = row.flags.flags

    def xadd() -> int:
        d, s = get_d(), get_s()
        r = fn(d, s, bits)
        put_s(d)
        put_d(r)
        st.lazy = (flags_fn, d, s, r, bits, 0)
        st.lazy_writes = alu.STATUS
        return nxt
    return xadd


def _build_enter(instr: Instr, row: Spec, ctx: Context) -> Op:
    """ENTER size, level (32-bit): push EBP, copy level-1 frame pointers from the old frame,
    push the new frame pointer, EBP = it, ESP -= size. The level is taken modulo 32
    (Intel SDM Vol. 2, "ENTER")."""
    size_op, level_op = instr.operands
    frame_size, level = size_op.value & 0xFFFF, level_op.value & 31
    g, rd, wr, nxt = ctx.state.gpr, ctx.memory.read, ctx.memory.write, _next(instr)

    def push(v: int) -> None:
        g[4] = (g[4] - 4) & M32
        wr(g[4], 4, v)

    def enter() -> int:
        push(g[5])
        frame = g[4]
        if level:
            ebp = g[5]
            for _ in range(level - 1):
                ebp = (ebp - 4) & M32
                push(rd(ebp, 4))
            push(frame)
        g[5] = frame
        g[4] = (g[4] - frame_size) & M32
        return nxt
    return enter


def _build_leave(instr: Instr, row: Spec, ctx: Context) -> Op:
    g, rd, nxt = ctx.state.gpr, ctx.memory.read, _next(instr)

    def leave() -> int:
        g[4] = g[5]
        g[5] = rd(g[4], 4)
        g[4] = (g[4] + 4) & M32
        return nxt
    return leave


def _build_pusha(instr: Instr, row: Spec, ctx: Context) -> Op:
    """PUSHA(D): EAX, ECX, EDX, EBX, the original ESP, EBP, ESI, EDI (or their low words)."""
    size, g, wr, nxt = row.extra["size"], ctx.state.gpr, ctx.memory.write, _next(instr)
    mask = (1 << (8 * size)) - 1

    def pusha() -> int:
        values = [v & mask for v in g]
        esp = g[4]
        for v in values:
            esp = (esp - size) & M32
            wr(esp, size, v)
        g[4] = esp
        return nxt
    return pusha


def _build_popa(instr: Instr, row: Spec, ctx: Context) -> Op:
    """POPA(D): EDI, ESI, EBP, (the saved ESP is skipped), EBX, EDX, ECX, EAX."""
    size, g, rd, nxt = row.extra["size"], ctx.state.gpr, ctx.memory.read, _next(instr)
    keep = M32 ^ ((1 << (8 * size)) - 1)

    def popa() -> int:
        esp = g[4]
        for n in (7, 6, 5, 4, 3, 2, 1, 0):
            v = rd(esp, size)
            esp = (esp + size) & M32
            if n != 4:
                g[n] = (g[n] & keep) | v
        g[4] = esp
        return nxt
    return popa


# EFLAGS as user code sees it: IF is set and IOPL is 0 (a user-mode process), bit 1 is 1.
# POPF in user mode changes CF PF AF ZF SF DF OF and AC, NT, ID; IF and IOPL stay as they
# are (Intel SDM Vol. 2, "POPF", CPL 3 > IOPL 0). TF would start single-stepping: a fault.
_IF, _TF, _NT, _AC, _ID = 0x200, 0x100, 0x4000, 0x40000, 0x200000
_POPF_WRITES = alu.STATUS | alu.DF | _NT | _AC | _ID


def _build_pushf(instr: Instr, row: Spec, ctx: Context) -> Op:
    size, st, g, wr, nxt = row.extra["size"], ctx.state, ctx.state.gpr, ctx.memory.write, \
        _next(instr)
    mask = (1 << (8 * size)) - 1

    def pushf() -> int:
        g[4] = (g[4] - size) & M32
        wr(g[4], size, (st.eflags() | _IF) & mask)
        return nxt
    return pushf


def _build_popf(instr: Instr, row: Spec, ctx: Context) -> Op:
    size, st, g, rd, nxt = row.extra["size"], ctx.state, ctx.state.gpr, ctx.memory.read, \
        _next(instr)
    writes = _POPF_WRITES & ((1 << (8 * size)) - 1)

    def popf() -> int:
        v = rd(g[4], size)
        if v & _TF:
            raise ExecFault(f"{instr.mnemonic.upper()} sets TF (single-step trap), which "
                            "pentsim does not model")
        g[4] = (g[4] + size) & M32
        st.flags = (st.eflags() & ~writes) | (v & writes)
        return nxt
    return popf


_LAHF_BITS = alu.SF | alu.ZF | alu.AF | alu.PF | alu.CF


def _build_lahf(instr: Instr, row: Spec, ctx: Context) -> Op:
    """AH = SF ZF 0 AF 0 PF 1 CF."""
    st, g, nxt = ctx.state, ctx.state.gpr, _next(instr)

    def lahf() -> int:
        g[0] = (g[0] & 0xFFFF00FF) | ((st.eflags() & _LAHF_BITS) | 2) << 8
        return nxt
    return lahf


def _build_sahf(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, g, nxt = ctx.state, ctx.state.gpr, _next(instr)

    def sahf() -> int:
        _set_status(st, (g[0] >> 8) & _LAHF_BITS, _LAHF_BITS)
        return nxt
    return sahf


def _build_bcd(instr: Instr, row: Spec, ctx: Context) -> Op:
    """AAA, AAS, DAA, DAS (`alu`): AX and the six status flags."""
    st, g, fn, nxt = ctx.state, ctx.state.gpr, row.fn, _next(instr)

    def bcd() -> int:
        ax, flags = fn(g[0] & 0xFFFF, st.eflags())
        g[0] = (g[0] & 0xFFFF0000) | ax
        _set_status(st, flags)
        return nxt
    return bcd


def _build_bcd_base(instr: Instr, row: Spec, ctx: Context) -> Op:
    """AAM and AAD with their base (10 unless the listing gives one); AAM 0 is #DE."""
    st, g, fn, nxt = ctx.state, ctx.state.gpr, row.fn, _next(instr)
    base, name = instr.operands[0].value & 0xFF, row.mnemonic.upper()

    def bcd_base() -> int:
        try:
            ax, flags = fn(g[0] & 0xFFFF, base)
        except alu.DivideError as e:
            raise ExecFault(f"#DE divide error: {name} {e}") from None
        g[0] = (g[0] & 0xFFFF0000) | ax
        _set_status(st, flags)
        return nxt
    return bcd_base


# CPUID as a Pentium MMX answers it: leaf 0 gives the highest leaf (1) and "GenuineIntel";
# leaf 1 family 5, model 4, stepping 3 (the P55C) and its features: FPU VME DE PSE TSC MSR
# MCE CX8 MMX (EDX 008001BFh; the on-chip APIC disabled, as on a uniprocessor board). Higher
# leaves return leaf 1, as Intel documents for inputs above the highest leaf. Fixed values:
# a run's output must not depend on the machine that simulates it.
_CPUID = {0: (1, 0x756E6547, 0x6C65746E, 0x49656E69), 1: (0x543, 0, 0, 0x008001BF)}


def _build_cpuid(instr: Instr, row: Spec, ctx: Context) -> Op:
    g, nxt = ctx.state.gpr, _next(instr)

    def cpuid() -> int:
        g[0], g[3], g[1], g[2] = _CPUID.get(g[0], _CPUID[1])
        return nxt
    return cpuid


def _build_rdtsc(instr: Instr, row: Spec, ctx: Context) -> Op:
    """RDTSC: EDX:EAX = a counter of the RDTSCs this machine has run (1, 2, 3, …).

    Why not clocks: a functional run has no clock (cycles are the timing model's, and
    `pentsim report` is how to time code), and a run's output must be deterministic. A
    counter that grows by one per read is both, and still lets code that waits for the TSC
    to move, or subtracts two readings, run to the end.
    """
    g, nxt, tsc = ctx.state.gpr, _next(instr), ctx.tsc

    def rdtsc() -> int:
        tsc[0] += 1
        g[0], g[2] = tsc[0] & M32, tsc[0] >> 32
        return nxt
    return rdtsc


def _build_bound(instr: Instr, row: Spec, ctx: Context) -> Op:
    """BOUND r, m: the signed index in r must lie in [m, m+size]; else #BR, a fault here."""
    reg, mem = instr.operands
    bits, nxt = bits_of(reg), _next(instr)
    size = bits // 8
    get, ea, rd = reader(reg, ctx), address_fn(mem, ctx.state.gpr), ctx.memory.read
    signed = alu.to_signed

    def bound() -> int:
        address = ea()
        index = signed(get(), bits)
        low, high = signed(rd(address, size), bits), signed(rd(address + size, size), bits)
        if not low <= index <= high:
            raise ExecFault(f"#BR bound range exceeded: BOUND {reg} = {index} is outside "
                            f"[{low}, {high}]")
        return nxt
    return bound


def _build_nop(instr: Instr, row: Spec, ctx: Context) -> Op:
    nxt = _next(instr)
    return lambda: nxt


# ---- control flow ----------------------------------------------------------------------


def _target(op, ctx: Context) -> Callable[[], int] | int:
    """A direct target as an index, or an indirect one as a closure computing the index."""
    if isinstance(op, Target):
        return ctx.index(op.address)
    get = reader(op, ctx)
    return lambda: ctx.index(get())


_ZF_FROM_RESULT = frozenset({alu.flags_add, alu.flags_adc, alu.flags_sub, alu.flags_sbb,
                             alu.flags_logic, alu.flags_inc, alu.flags_dec, alu.flags_neg})


def _build_jcc(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt, target = ctx.state, _next(instr), _target(instr.operands[0], ctx)
    cc = row.extra["cc"]
    if cc in (4, 5):  # JE/JNE: ZF is `result == 0` for the common pending records
        want_zero = cc == 4

        def jz() -> int:
            lazy = st.lazy
            if lazy is not None and lazy[0] in _ZF_FROM_RESULT:
                return target if (lazy[3] == 0) == want_zero else nxt
            return target if bool(st.eflags() & alu.ZF) == want_zero else nxt
        return jz
    test = alu.CONDITION_TESTS[cc]

    def jcc() -> int:
        return target if test(st.eflags()) else nxt
    return jcc


def _build_jmp(instr: Instr, row: Spec, ctx: Context) -> Op:
    target = _target(instr.operands[0], ctx)
    if isinstance(target, int):
        return lambda: target
    return target


def _build_call(instr: Instr, row: Spec, ctx: Context) -> Op:
    target = _target(instr.operands[0], ctx)
    g, wr, ret = ctx.state.gpr, ctx.memory.write, instr.next_address
    direct = isinstance(target, int)

    def call() -> int:
        to = target if direct else target()
        esp = (g[4] - 4) & M32
        wr(esp, 4, ret)
        g[4] = esp
        return to
    return call


def _build_ret(instr: Instr, row: Spec, ctx: Context) -> Op:
    g, rd = ctx.state.gpr, ctx.memory.read
    extra = 4 + (instr.operands[0].value if instr.operands else 0)
    index = ctx.index

    def ret() -> int:
        address = rd(g[4], 4)
        g[4] = (g[4] + extra) & M32
        return index(address)
    return ret


def _build_loop(instr: Instr, row: Spec, ctx: Context) -> Op:
    g, nxt, target = ctx.state.gpr, _next(instr), _target(instr.operands[0], ctx)

    def loop() -> int:
        g[1] = (g[1] - 1) & M32
        return target if g[1] else nxt
    return loop


def _build_jecxz(instr: Instr, row: Spec, ctx: Context) -> Op:
    g, nxt, target = ctx.state.gpr, _next(instr), _target(instr.operands[0], ctx)
    return lambda: nxt if g[1] else target


# ---- MMX -------------------------------------------------------------------------------


def _mmx_entry(instr: Instr, ctx: Context) -> Callable[[], None]:
    """What every MMX instruction does to the x87 view: TOP = 0, all tags valid.

    The MMX templates call it only when the x87 view is not already in that state (no MMX
    since EMMS, or x87 code moved TOP or emptied a register since), so a run of MMX
    instructions pays one test each.
    """
    st, index = ctx.state, instr.index

    def enter() -> None:
        st.top = 0
        st.tags[:] = [TAG_VALID] * 8
        if st.mmx_since is None:
            st.mmx_since = index
    return enter


def _build_mmx(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    st, nxt, fn, enter = ctx.state, _next(instr), row.fn, _mmx_entry(instr, ctx)
    mant, sexp, d = st.mant, st.sexp, dst.reg.number
    if isinstance(src, Reg):
        s = src.reg.number

        def mmx_rr() -> int:
            if st.mmx_since is None or st.top or st.tags[7]:
                enter()
            mant[d] = fn(mant[d], mant[s])
            sexp[d] = 0xFFFF
            return nxt
        return mmx_rr
    get = reader(src, ctx)

    def mmx() -> int:
        if st.mmx_since is None or st.top or st.tags[7]:
            enter()
        mant[d] = fn(mant[d], get())
        sexp[d] = 0xFFFF
        return nxt
    return mmx


def _build_movd(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    st, nxt, enter = ctx.state, _next(instr), _mmx_entry(instr, ctx)
    get, put = reader(src, ctx), writer(dst, ctx)

    def movd() -> int:
        if st.mmx_since is None or st.top or st.tags[7]:
            enter()
        put(get() & M32)  # to MMX: zero-extended; from MMX: the low dword
        return nxt
    return movd


def _build_movq(instr: Instr, row: Spec, ctx: Context) -> Op:
    dst, src = instr.operands
    st, nxt, enter = ctx.state, _next(instr), _mmx_entry(instr, ctx)
    get, put = reader(src, ctx), writer(dst, ctx)

    def movq() -> int:
        if st.mmx_since is None or st.top or st.tags[7]:
            enter()
        put(get())
        return nxt
    return movq


def _build_emms(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt = ctx.state, _next(instr)

    def emms() -> int:
        st.tags[:] = [TAG_EMPTY] * 8
        st.mmx_since = None
        return nxt
    return emms


# ---- x87 -------------------------------------------------------------------------------

_IE, _SF, _C1 = f80.IE, 0x40, f80.C1
_CC = f80.C0 | f80.C1 | f80.C2 | f80.C3


class _Fpu:
    """The stack discipline shared by the x87 templates: push, pop, ST(i), status flags."""

    def __init__(self, instr: Instr, ctx: Context):
        self.st = ctx.state
        self.ctx = ctx
        self.instr = instr

    def check_mmx(self) -> None:
        """Warn when x87 code runs on a stack that MMX code left full (no EMMS between)."""
        st = self.st
        if st.mmx_since is not None and st.mmx_since not in self.ctx.warned:
            self.ctx.warned.add(st.mmx_since)  # once per stretch of MMX code
            first = self.ctx.program.instructions[st.mmx_since]
            st.warnings.append(
                f"{self.instr.loc}: {self.instr.text} runs after MMX code (from {first.loc}: "
                f"{first.text}) without EMMS; the x87 stack is full, so it computes garbage")

    def get(self, j: int) -> int:
        st = self.st
        p = (st.top + j) & 7
        if st.tags[p] == TAG_EMPTY:
            st.sw = (st.sw | _IE | _SF) & ~_C1  # stack underflow (SDM Vol. 1, 8.5.1.1)
            self._stack_warning("underflow")
            return f80.INDEFINITE
        return (st.sexp[p] << 64) | st.mant[p]

    def put(self, j: int, value: int) -> None:
        self.st.set_physical((self.st.top + j) & 7, value)

    def push(self, value: int) -> bool:
        """Push `value`; False (and the indefinite pushed) when the stack overflows."""
        st = self.st
        top = (st.top - 1) & 7
        ok = st.tags[top] == TAG_EMPTY
        if ok:
            st.sw &= ~_C1
        else:
            st.sw |= _IE | _SF | _C1  # stack overflow: the masked response loads indefinite
            self._stack_warning("overflow")
            value = f80.INDEFINITE
        st.top = top
        st.set_physical(top, value)
        return ok

    def pop(self) -> None:
        st = self.st
        st.tags[st.top] = TAG_EMPTY
        st.top = (st.top + 1) & 7

    def flags(self, flags: int) -> None:
        """OR the exception flags into SW and set C1 as the operation reported it."""
        st = self.st
        st.sw = (st.sw & ~_C1) | flags

    def _stack_warning(self, what: str) -> None:
        key = -1 - self.instr.index
        if key not in self.ctx.warned:
            self.ctx.warned.add(key)
            self.st.warnings.append(f"{self.instr.loc}: x87 stack {what} at {self.instr.text} "
                                    "(IE and SF set, as the CPU flags it)")


def _float_reader(op, fpu: _Fpu, ctx: Context) -> Callable[[], int]:
    """FLD's source as an 80-bit value: ST(i), m80 as is, m32/m64 widened (FLD's flags)."""
    if isinstance(op, Reg):
        j = op.reg.number
        return lambda: fpu.get(j)
    get = reader(op, ctx)
    if op.size == 10:
        return get
    convert = f80.from_f32 if op.size == 4 else f80.from_f64

    def read_real() -> int:
        value, flags = convert(get())
        fpu.flags(flags)
        return value
    return read_real


def _source_reader(op, fpu: _Fpu, ctx: Context) -> Callable[[], tuple[int, bool]]:
    """An arithmetic or compare source: (80-bit value, was a denormal m32/m64).

    A memory source is widened without FLD's side effects (`f80.memory_operand`): the
    operation decides the NaN and the exceptions, as the CPU does.
    """
    if isinstance(op, Reg):
        j = op.reg.number
        return lambda: (fpu.get(j), False)
    get, size = reader(op, ctx), op.size
    return lambda: f80.memory_operand(get(), size)


def _int_reader(op, ctx: Context) -> Callable[[], int]:
    get, bits = reader(op, ctx), op.size * 8
    sign = 1 << (bits - 1)
    return lambda: f80.from_int((get() ^ sign) - sign)[0]


def _build_fld(instr: Instr, row: Spec, ctx: Context) -> Op:
    fpu, nxt = _Fpu(instr, ctx), _next(instr)
    get = _float_reader(instr.operands[0], fpu, ctx)

    def fld() -> int:
        fpu.check_mmx()
        fpu.push(get())
        return nxt
    return fld


def _build_fild(instr: Instr, row: Spec, ctx: Context) -> Op:
    fpu, nxt, get = _Fpu(instr, ctx), _next(instr), _int_reader(instr.operands[0], ctx)

    def fild() -> int:
        fpu.check_mmx()
        fpu.push(get())
        return nxt
    return fild


def _build_fst(instr: Instr, row: Spec, ctx: Context) -> Op:
    (dst,) = instr.operands
    fpu, nxt, pop, st = _Fpu(instr, ctx), _next(instr), row.extra["pop"], ctx.state
    if isinstance(dst, Reg):
        j = dst.reg.number

        def fst_reg() -> int:
            fpu.check_mmx()
            fpu.put(j, fpu.get(0))
            if pop:
                fpu.pop()
            return nxt
        return fst_reg
    put = writer(dst, ctx)
    convert = {4: f80.to_f32, 8: f80.to_f64, 10: None}[dst.size]

    def fst() -> int:
        fpu.check_mmx()
        value = fpu.get(0)
        if convert is None:
            put(value)
        else:
            bits, flags = convert(value, st.cw)
            fpu.flags(flags)
            put(bits)
        if pop:
            fpu.pop()
        return nxt
    return fst


def _build_fist(instr: Instr, row: Spec, ctx: Context) -> Op:
    (dst,) = instr.operands
    fpu, nxt, pop, st = _Fpu(instr, ctx), _next(instr), row.extra["pop"], ctx.state
    put, bits = writer(dst, ctx), dst.size * 8

    def fist() -> int:
        fpu.check_mmx()
        value, flags = f80.to_int(fpu.get(0), st.cw, bits)
        fpu.flags(flags)
        put(value)
        if pop:
            fpu.pop()
        return nxt
    return fist


def _build_fldcw(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt, get = ctx.state, _next(instr), reader(instr.operands[0], ctx)
    loads = _cw_log(ctx)  # a traced run tells timing the new CW

    def fldcw() -> int:
        st.cw = (get() & 0x1F3F) | 0x0040  # reserved bits: 6 reads as 1, 15:13 and 7 as 0
        if loads is not None:
            loads.append(st.cw)
        return nxt
    return fldcw


def _build_fstcw(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt, put = ctx.state, _next(instr), writer(instr.operands[0], ctx)

    def fstcw() -> int:
        put(st.cw)
        return nxt
    return fstcw


def _build_fstsw(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt, put = ctx.state, _next(instr), writer(instr.operands[0], ctx)

    def fstsw() -> int:
        put(st.status_word())
        return nxt
    return fstsw


def _build_fconst(instr: Instr, row: Spec, ctx: Context) -> Op:
    fpu, nxt, value, st = _Fpu(instr, ctx), _next(instr), row.extra["value"], ctx.state

    def fconst() -> int:
        fpu.check_mmx()
        fpu.push(value(st.cw))
        return nxt
    return fconst


def _build_fxch(instr: Instr, row: Spec, ctx: Context) -> Op:
    fpu, nxt = _Fpu(instr, ctx), _next(instr)
    j = instr.operands[-1].reg.number

    def fxch() -> int:
        fpu.check_mmx()
        a, b = fpu.get(0), fpu.get(j)
        fpu.put(0, b)
        fpu.put(j, a)
        fpu.st.sw &= ~_C1
        return nxt
    return fxch


def _build_funary(instr: Instr, row: Spec, ctx: Context) -> Op:
    """ST(0) = fn(ST(0)); the status bits the op defines (C1, or C1 and C2) are replaced."""
    fpu, nxt, fn, st = _Fpu(instr, ctx), _next(instr), row.fn, ctx.state
    with_cw, keep = row.kind == "funary_cw", ~row.extra.get("cc", _C1)

    def funary() -> int:
        fpu.check_mmx()
        value, flags = fn(fpu.get(0), st.cw) if with_cw else fn(fpu.get(0))
        st.sw = (st.sw & keep) | flags
        fpu.put(0, value)
        return nxt
    return funary


def _build_ftst(instr: Instr, row: Spec, ctx: Context) -> Op:
    fpu, nxt, st = _Fpu(instr, ctx), _next(instr), ctx.state

    def ftst() -> int:
        fpu.check_mmx()
        cc, flags = f80.test(fpu.get(0))
        st.sw = (st.sw & ~_CC) | cc | flags
        return nxt
    return ftst


def _build_fcom(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FCOM, FUCOM and FICOM in all forms (and popping): compare ST(0) with ST(i), an
    m32/m64 real or (FICOM) an m16/m32 integer, which is exact and never a denormal."""
    fpu, nxt, st, pops = _Fpu(instr, ctx), _next(instr), ctx.state, row.extra["pops"]
    ops = instr.operands
    if row.kind == "ficom":
        integer = _int_reader(ops[0], ctx)
        get = lambda: (integer(), False)  # noqa: E731 - a closure, as the other readers
    else:
        get = _source_reader(ops[-1], fpu, ctx) if ops else (lambda: (fpu.get(1), False))
    compare = row.fn

    def fcom() -> int:
        fpu.check_mmx()
        a, (b, denormal) = fpu.get(0), get()
        cc, flags = compare(a, b)
        if denormal:
            flags = f80.with_source_denormal(flags, a, b)
        st.sw = (st.sw & ~_CC) | cc | flags
        for _ in range(pops):
            fpu.pop()
        return nxt
    return fcom


def _build_farith(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FADD … FDIVR in all forms: ST0 op= m32/m64, ST0 op= ST(i), ST(i) op= ST0 [and pop]."""
    fpu, nxt, st, fn = _Fpu(instr, ctx), _next(instr), ctx.state, row.fn
    reverse, pop = row.extra["reverse"], row.extra["pop"]
    ops = instr.operands
    if len(ops) == 1:  # memory source
        dst_j, get_other = 0, _source_reader(ops[0], fpu, ctx)
    else:
        a, b = ops
        dst_j = a.reg.number
        get_other = _source_reader(b, fpu, ctx)

    def farith() -> int:
        fpu.check_mmx()
        x, (y, denormal) = fpu.get(dst_j), get_other()
        value, flags = fn(y, x, st.cw) if reverse else fn(x, y, st.cw)
        if denormal:
            flags = f80.with_source_denormal(flags, x, y)
        fpu.flags(flags)
        fpu.put(dst_j, value)
        if pop:
            fpu.pop()
        return nxt
    return farith


def _build_fiarith(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FIADD … FIDIVR: ST(0) op= m16/m32 integer (reversed: ST(0) = integer op ST(0))."""
    fpu, nxt, st, fn = _Fpu(instr, ctx), _next(instr), ctx.state, row.fn
    get = _int_reader(instr.operands[0], ctx)
    if row.extra["reverse"]:
        def fiarith_reversed() -> int:
            fpu.check_mmx()
            value, flags = fn(get(), fpu.get(0), st.cw)
            fpu.flags(flags)
            fpu.put(0, value)
            return nxt
        return fiarith_reversed

    def fiarith() -> int:
        fpu.check_mmx()
        value, flags = fn(fpu.get(0), get(), st.cw)
        fpu.flags(flags)
        fpu.put(0, value)
        return nxt
    return fiarith


def _build_fxam(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FXAM: ST(0)'s class in C3 C2 C0 and its sign in C1; an empty register is 101."""
    fpu, nxt, st, examine = _Fpu(instr, ctx), _next(instr), ctx.state, row.fn

    def fxam() -> int:
        fpu.check_mmx()
        p = st.top
        if st.tags[p] == TAG_EMPTY:
            cc = f80.C3 | f80.C0 | (_C1 if st.sexp[p] & 0x8000 else 0)
        else:
            cc = examine(st.physical(p))
        st.sw = (st.sw & ~_CC) | cc
        return nxt
    return fxam


def _build_fbinary(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FPREM, FPREM1, FSCALE: ST(0) = fn(ST(0), ST(1)); the status bits the op defines
    (`cc`) are replaced, the exception flags ORed in."""
    fpu, nxt, st, fn = _Fpu(instr, ctx), _next(instr), ctx.state, row.fn
    with_cw, keep = row.extra["cw"], ~row.extra["cc"]

    def fbinary() -> int:
        fpu.check_mmx()
        a, b = fpu.get(0), fpu.get(1)
        value, flags = fn(a, b, st.cw) if with_cw else fn(a, b)
        st.sw = (st.sw & keep) | flags
        fpu.put(0, value)
        return nxt
    return fbinary


def _build_fbinary_pop(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FPATAN, FYL2X, FYL2XP1: ST(1) = fn(ST(0), ST(1)), then pop."""
    fpu, nxt, st, fn = _Fpu(instr, ctx), _next(instr), ctx.state, row.fn

    def fbinary_pop() -> int:
        fpu.check_mmx()
        value, flags = fn(fpu.get(0), fpu.get(1), st.cw)
        fpu.flags(flags)
        fpu.put(1, value)
        fpu.pop()
        return nxt
    return fbinary_pop


def _build_fpush(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FXTRACT, FPTAN, FSINCOS: ST(0) = the first value, then the second is pushed (unless
    it is None: FPTAN and FSINCOS out of range push nothing and set C2). C1 and C2 come
    from the op, after the push, unless the push overflowed the stack."""
    fpu, nxt, st, fn = _Fpu(instr, ctx), _next(instr), ctx.state, row.fn
    with_cw = row.extra["cw"]
    keep = ~(_C1 | f80.C2)

    def fpush() -> int:
        fpu.check_mmx()
        a = fpu.get(0)
        value, pushed, flags = fn(a, st.cw) if with_cw else fn(a)
        fpu.put(0, value)
        if pushed is not None and not fpu.push(pushed):
            return nxt
        st.sw = (st.sw & keep) | flags
        return nxt
    return fpush


def _build_fbld(instr: Instr, row: Spec, ctx: Context) -> Op:
    fpu, nxt, get, from_bcd = _Fpu(instr, ctx), _next(instr), reader(instr.operands[0], ctx), row.fn

    def fbld() -> int:
        fpu.check_mmx()
        fpu.push(from_bcd(get())[0])
        return nxt
    return fbld


def _build_fbstp(instr: Instr, row: Spec, ctx: Context) -> Op:
    fpu, nxt, st, to_bcd = _Fpu(instr, ctx), _next(instr), ctx.state, row.fn
    put = writer(instr.operands[0], ctx)

    def fbstp() -> int:
        fpu.check_mmx()
        bits, flags = to_bcd(fpu.get(0), st.cw)
        fpu.flags(flags)
        put(bits)
        fpu.pop()
        return nxt
    return fbstp


def _build_finit(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt = ctx.state, _next(instr)

    def finit() -> int:
        st.fpu_reset()
        st.mmx_since = None
        return nxt
    return finit


def _build_ffree(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FFREE ST(i): tag the register empty; TOP and the value stay, C1 is cleared (Intel
    leaves C0-C3 undefined; the host clears C1 and keeps the others)."""
    st, nxt, j = ctx.state, _next(instr), instr.operands[0].reg.number

    def ffree() -> int:
        st.tags[(st.top + j) & 7] = TAG_EMPTY
        st.sw &= ~_C1
        return nxt
    return ffree


def _build_fstack(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FINCSTP, FDECSTP: move TOP by one without touching tags or values; C1 = 0."""
    st, nxt, step = ctx.state, _next(instr), row.extra["step"]

    def fstack() -> int:
        st.top = (st.top + step) & 7
        st.sw &= ~_C1
        return nxt
    return fstack


_CLEARED_BY_FCLEX = 0x80FF  # B, ES, SF and the six exception flags; C0-C3 and TOP stay


def _build_fclex(instr: Instr, row: Spec, ctx: Context) -> Op:
    st, nxt = ctx.state, _next(instr)

    def fclex() -> int:
        st.sw &= ~_CLEARED_BY_FCLEX
        return nxt
    return fclex


def _cw_log(ctx: Context):
    """Where a traced run records control words an instruction loads (FDIV's timing)."""
    return getattr(ctx.memory, "cw_loads", None)


def _build_fstenv(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FNSTENV/FSTENV (28 bytes) and FNSAVE/FSAVE (the 28 plus ST(0)..ST(7), 108 bytes).

    After storing, FNSTENV masks every exception (CW |= 3Fh) and FNSAVE initialises the
    FPU as FNINIT does (Intel SDM Vol. 2, FSTENV and FSAVE)."""
    st, nxt, write = ctx.state, _next(instr), ctx.memory.write
    ea, save, loads = address_fn(instr.operands[0], st.gpr), row.extra["registers"], _cw_log(ctx)

    def fstenv() -> int:
        base = ea()
        for k, word in enumerate(st.environment()):
            write((base + 4 * k) & M32, 4, word)
        if save:
            for j in range(8):
                write((base + 28 + 10 * j) & M32, 10, st.st(j))
            st.fpu_reset()
            st.mmx_since = None
        else:
            st.cw |= 0x3F
        if loads is not None:
            loads.append(st.cw)
        return nxt
    return fstenv


def _build_fldenv(instr: Instr, row: Spec, ctx: Context) -> Op:
    """FLDENV (28 bytes) and FRSTOR (108 bytes): the inverse of FNSTENV and FNSAVE."""
    st, nxt, read = ctx.state, _next(instr), ctx.memory.read
    ea, restore, loads = address_fn(instr.operands[0], st.gpr), row.extra["registers"], \
        _cw_log(ctx)

    def fldenv() -> int:
        base = ea()
        words = [read((base + 4 * k) & M32, 4) for k in range(7)]
        if restore:
            top = words[1] >> 11 & 7
            for j in range(8):
                value = read((base + 28 + 10 * j) & M32, 10)
                p = (top + j) & 7
                st.sexp[p], st.mant[p] = value >> 64, value & f80.SIG_MASK
        st.load_environment(words)
        if loads is not None:
            loads.append(st.cw)
        return nxt
    return fldenv


BUILDERS: dict[str, Callable[[Instr, Spec, Context], Op]] = {
    "mov": _build_mov, "movx": _build_movx, "lea": _build_lea, "xchg": _build_xchg,
    "push": _build_push, "pop": _build_pop, "alu": _build_alu, "alu_cf": _build_alu_cf,
    "compare": _build_compare, "unary": _build_unary, "shift": _build_shift,
    "shift_cf": _build_shift, "double_shift": _build_double_shift,
    "multiply": _build_multiply, "imul": _build_imul, "divide": _build_divide,
    "convert": _build_convert, "setcc": _build_setcc, "flag": _build_flag, "cmc": _build_cmc,
    "string": _build_string, "nop": _build_nop, "loopcc": _build_loopcc, "xlat": _build_xlat,
    "bswap": _build_bswap, "bitscan": _build_bitscan, "bittest": _build_bittest,
    "cmpxchg": _build_cmpxchg, "cmpxchg8b": _build_cmpxchg8b, "xadd": _build_xadd,
    "enter": _build_enter, "leave": _build_leave, "pusha": _build_pusha, "popa": _build_popa,
    "pushf": _build_pushf, "popf": _build_popf, "lahf": _build_lahf, "sahf": _build_sahf,
    "bcd": _build_bcd, "bcd_base": _build_bcd_base, "cpuid": _build_cpuid,
    "rdtsc": _build_rdtsc, "bound": _build_bound,
    "jcc": _build_jcc, "jmp": _build_jmp, "call": _build_call, "ret": _build_ret,
    "loop": _build_loop, "jecxz": _build_jecxz,
    "mmx": _build_mmx, "mmx_shift": _build_mmx, "movd": _build_movd, "movq": _build_movq,
    "emms": _build_emms,
    "fld": _build_fld, "fild": _build_fild, "fst": _build_fst, "fist": _build_fist,
    "fldcw": _build_fldcw, "fstcw": _build_fstcw, "fstsw": _build_fstsw,
    "fconst": _build_fconst, "fxch": _build_fxch, "funary": _build_funary,
    "funary_cw": _build_funary, "ftst": _build_ftst, "fcom": _build_fcom,
    "farith": _build_farith, "fiarith": _build_fiarith, "finit": _build_finit,
    "ficom": _build_fcom, "fxam": _build_fxam, "fbinary": _build_fbinary,
    "fpush": _build_fpush, "fbld": _build_fbld, "fbstp": _build_fbstp,
    "fbinary_pop": _build_fbinary_pop,
    "ffree": _build_ffree, "fstack": _build_fstack, "fclex": _build_fclex,
    "fstenv": _build_fstenv, "fldenv": _build_fldenv,
}

