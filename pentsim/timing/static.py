"""Per static instruction, everything the timing rules ask about it, computed once.

The model visits each instruction of a long Trace many times; the facts that do not change
between executions (timing class, register effects, prefixes, length, x87 stack effect) are
gathered here in one `StaticInfo` per instruction so the per-step loop only looks them up.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import iced_x86 as iced

from pentsim.isa.mnemonics import FAMILY
from pentsim.isa.table import spec
from pentsim.masm.program import Imm, Instr, Mem, Program, Reg
from pentsim.timing.classes import TimingClass, timing_class, with_clocks
from pentsim.timing.effects import effects
from pentsim.timing.options import Options

_SEGMENT_PREFIXES = {0x26, 0x2E, 0x36, 0x3E, 0x64, 0x65}
_OTHER_PREFIXES = {0xF0, 0xF2, 0xF3}
_STACK_KINDS = {"push", "pop", "call", "ret", "pusha", "popa", "pushf", "popf"}
# x87 stack effect: pushes (+1) and pops (-1) per mnemonic.
_PUSHES = {"fld", "fild", "fldz", "fld1", "fldpi", "fldl2t", "fldl2e", "fldlg2", "fldln2",
           "fbld", "fxtract"}
_POPS = {"fstp": 1, "fistp": 1, "fcomp": 1, "fcompp": 2, "faddp": 1, "fsubp": 1,
         "fsubrp": 1, "fmulp": 1, "fdivp": 1, "fdivrp": 1, "fbstp": 1, "fucomp": 1,
         "fucompp": 2, "ficomp": 1}
_COMPARES = {"fcom", "fcomp", "fcompp", "fucom", "fucomp", "fucompp", "ficom", "ficomp", "ftst",
             "fxam", "fst", "fstp", "fist", "fistp", "fbstp"}
# x87 instructions that touch no stack register's value
_NO_FP_VALUES = {"fldcw", "fnstcw", "fstcw", "fnstsw", "fstsw", "fninit", "finit", "fwait",
                 "fnop", "fnclex", "fclex", "ffree", "fnstenv", "fstenv", "fldenv", "fnsave",
                 "fsave", "frstor"}


@dataclass(frozen=True, slots=True)
class StaticInfo:
    instr: Instr
    tc: TimingClass
    family: str
    kind: str  # the table template ('jcc', 'call', 'mmx', …)
    reads: frozenset[str]
    writes: frozenset[str]
    address_regs: frozenset[str]  # base/index, plus ESP for implicit stack users
    address_order: tuple[str, ...]  # the same, sorted (reports name the first)
    flags_read: int
    flags_written: int
    stack_op: bool  # PUSH/POP/CALL/RET: implicit ESP, predicted by the hardware
    stack_writer: bool  # writes ESP in the way that causes no AGI (not RET imm)
    # registers it writes without causing an AGI: ESP of PUSH/POP/CALL/RET (predicted,
    # A00 §9) and ESI/EDI of a string instruction (stepped by the string unit: LODS's 2
    # clocks back to back, A00 §28.1, measured 2.1 on a P54C)
    agi_free: frozenset[str]
    op66: int  # 66h/67h prefixes
    seg_prefixes: int  # segment override prefixes
    other_prefixes: int  # REP/LOCK
    has_0f: bool
    # the prefix kinds it carries ('66', 'seg', 'rep', and '0f' except on a near Jcc, whose
    # 0Fh restricts nothing), for the CPU description's pairing rules
    prefix_kinds: frozenset[str]
    length: int
    disp_and_imm: bool
    imm32: bool  # the encoding carries a 32-bit immediate (iced-x86's constant offsets)
    store_source: str | None  # the register a store-early instruction stores
    fp_push: int  # x87 stack effect before the result is written (pushes)
    fp_pop: int
    fp_reads: tuple[int, ...]  # ST(i) indices read (before the push)
    fp_writes: tuple[int, ...]  # ST(i) indices written (after the push, before pops)
    last_byte: int  # address of the instruction's last byte (the PMMX BTB tag)


def _prefixes(encoding: bytes) -> tuple[int, int, int, bool]:
    op66 = seg = other = 0
    i = 0
    while i < len(encoding):
        b = encoding[i]
        if b in (0x66, 0x67):
            op66 += 1
        elif b in _SEGMENT_PREFIXES:
            seg += 1
        elif b in _OTHER_PREFIXES:
            other += 1
        else:
            break
        i += 1
    return op66, seg, other, encoding[i:i + 1] == b"\x0f"


def _disp_and_imm(instr: Instr) -> bool:
    """Both a displacement and an immediate (`CMP BYTE PTR [EBX+8],1`) [A00 §10.1 rule 8]."""
    has_imm = any(isinstance(o, Imm) for o in instr.operands)
    has_disp = any(isinstance(o, Mem) and (o.disp != 0 or (o.base is None and o.index is None))
                   for o in instr.operands)
    return has_imm and has_disp


def _imm32(instr: Instr) -> bool:
    """The encoding carries a 4-byte immediate (`MOV EAX,2`, not `ADD EAX,2`'s imm8)."""
    if not any(isinstance(o, Imm) for o in instr.operands):
        return False
    decoder = iced.Decoder(32, instr.encoding)
    return decoder.get_constant_offsets(decoder.decode()).immediate_size == 4


def _store_source(instr: Instr, tc: TimingClass) -> str | None:
    if not tc.store_early:
        return None
    if FAMILY[instr.mnemonic] == "x87":
        return "st"
    src = instr.operands[-1]
    return src.reg.name if isinstance(src, Reg) and src.reg.kind == "mmx" else None


def _x87_stack(instr: Instr) -> tuple[int, int, tuple[int, ...], tuple[int, ...]]:
    m, ops = instr.mnemonic, instr.operands
    sts = [o.reg.number for o in ops if isinstance(o, Reg) and o.reg.kind == "st"]
    push = 1 if m in _PUSHES else 0
    pop = _POPS.get(m, 0)
    if m in ("fst", "fstp") and sts:
        return 0, pop, (0,), (sts[0],)
    if m == "fxch":
        return 0, 0, (0, sts[-1]), (0, sts[-1])
    if m in ("fsincos", "fptan"):  # ST(0) -> two results, one pushed
        return 1, 0, (0,), (0, 1)
    if m in ("fpatan", "fyl2x", "fyl2xp1"):  # ST(1) op ST(0) -> ST(1), then a pop
        return 0, 1, (0, 1), (1,)
    if m in ("fincstp", "fdecstp"):  # TOP moves; no value is read or written
        return (1, 0, (), ()) if m == "fdecstp" else (0, 1, (), ())
    if m in ("fprem", "fprem1", "fscale"):  # ST(0) op ST(1) -> ST(0)
        return 0, 0, (0, 1), (0,)
    if push:
        return push, 0, tuple(sts), (0,)
    if m in _COMPARES:
        return 0, pop, (0, *sts) if m not in ("fcompp", "fucompp") else (0, 1), ()
    if sts:  # arithmetic: ST(0), ST(i) forms; the destination is the first operand
        return 0, pop, tuple(sts), (sts[0],)
    if FAMILY[m] == "x87" and m not in _NO_FP_VALUES:
        return 0, pop, (0,), (0,)
    return 0, 0, (), ()


def static_info(instr: Instr, options: Options) -> StaticInfo:
    tc = timing_class(instr)
    override = options.description.class_overrides.get(instr.mnemonic)
    if override:  # the CPU's difference to the shared class
        tc = replace(tc, **override)
    if instr.mnemonic == "fldcw":
        tc = with_clocks(tc, options.fldcw_clocks)
    fx = effects(instr)
    row = spec(instr.mnemonic)
    stack = row.kind in _STACK_KINDS
    address = set(fx.address_regs)
    if row.kind == "lea":
        src = instr.operands[1]
        address |= {r.name for r in (src.base, src.index) if r is not None}
    if stack:
        address.add("esp")
    op66, seg, other, has_0f = _prefixes(instr.encoding)
    push, pop, fp_reads, fp_writes = _x87_stack(instr)
    kinds = frozenset(k for k, n in (("66", op66), ("seg", seg), ("rep", other),
                                     ("0f", has_0f and row.kind != "jcc")) if n)
    return StaticInfo(
        instr=instr, tc=tc, family=FAMILY[instr.mnemonic], kind=row.kind, reads=fx.reads,
        writes=fx.writes, address_regs=frozenset(address), address_order=tuple(sorted(address)),
        flags_read=fx.flags_read,
        flags_written=fx.flags_written, stack_op=stack,
        stack_writer=stack and not (row.kind == "ret" and instr.operands),
        agi_free=frozenset({"esp"} if stack and not (row.kind == "ret" and instr.operands)
                           else {"esi", "edi"} if row.kind == "string" else ()),
        op66=op66, seg_prefixes=seg, other_prefixes=other, has_0f=has_0f,
        prefix_kinds=kinds,
        length=instr.length, disp_and_imm=_disp_and_imm(instr), imm32=_imm32(instr),
        store_source=_store_source(instr, tc), fp_push=push, fp_pop=pop, fp_reads=fp_reads,
        fp_writes=fp_writes, last_byte=instr.address + instr.length - 1,
    )


def static_table(program: Program, options: Options) -> list[StaticInfo]:
    return [static_info(i, options) for i in program.instructions]
