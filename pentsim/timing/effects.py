"""What an instruction reads and writes: registers, flags, address registers, memory.

The pairing rules are dependency rules ("I2 neither reads nor writes a register that I1
writes"), so they need, per instruction, the registers it reads and writes with partial
registers folded into whole ones (AL is EAX: "partial register = whole register",
docs/timing-rules.md#pair.deps), the flags it reads and writes, and the registers its address
uses (for AGI). This module derives those facts from the instruction table row and the
concrete operands, once per static instruction.
"""

from __future__ import annotations

from dataclasses import dataclass

from pentsim.isa.table import spec
from pentsim.masm.program import Instr, Mem, Reg

FLAGS = "flags"


@dataclass(frozen=True, slots=True)
class Effects:
    reads: frozenset[str]
    writes: frozenset[str]
    address_regs: frozenset[str]
    flags_read: int
    flags_written: int
    mem_read: bool
    mem_write: bool


def _name(reg) -> str | None:
    if reg.kind == "gpr":
        return reg.full
    if reg.kind == "mmx":
        return reg.name
    return None  # x87 stack registers are tracked by the timing model through TOP


def effects(instr: Instr) -> Effects:
    row = spec(instr.mnemonic)
    reads: set[str] = set(row.implicit_reads)
    writes: set[str] = set(row.implicit_writes)
    address: set[str] = set()
    mem_read = mem_write = False
    for position, op in enumerate(instr.operands):
        mode = row.dst if position == 0 else "r"
        if isinstance(op, Reg):
            name = _name(op.reg)
            if name is None:
                continue
            if mode in ("r", "rw"):
                reads.add(name)
            if mode in ("w", "rw"):
                writes.add(name)
        elif isinstance(op, Mem):
            regs = {r.name for r in (op.base, op.index) if r is not None}
            if row.kind != "lea":
                address |= regs
                mem_read |= mode in ("r", "rw")
                mem_write |= mode in ("w", "rw")
            reads |= regs
    _implied(instr, reads, writes)
    flags_written = row.flags.writes if row.flags is not None else 0
    if row.kind == "flag":
        flags_written = row.extra["clear"] | row.extra["set"]
    if row.kind in ("push", "call"):
        mem_write = True
    if row.kind in ("pop", "ret"):
        mem_read = True
    return Effects(frozenset(reads), frozenset(writes), frozenset(address), row.flags_read,
                   flags_written, mem_read, mem_write)


def _implied(instr: Instr, reads: set[str], writes: set[str]) -> None:
    """Implicit operands that depend on the form: one-operand MUL/IMUL/DIV, XCHG, the
    short MOV moffs,accumulator store, which the pairing logic treats as writing the
    accumulator (docs/timing-rules.md#pair.classes, [A00 §26.13]), ECX,
    which a REP/REPE/REPNE prefix reads and counts down, and XADD's source register."""
    m, ops = instr.mnemonic, instr.operands
    if instr.rep is not None:
        reads.add("ecx")
        writes.add("ecx")
    if m in ("mul", "imul", "div", "idiv") and len(ops) == 1:
        small = isinstance(ops[0], Reg) and ops[0].reg.size == 1 or \
            isinstance(ops[0], Mem) and ops[0].size == 1
        reads.add("eax")
        writes.add("eax")
        if not small:
            writes.add("edx")
            if m in ("div", "idiv"):
                reads.add("edx")
    if m == "xadd" and isinstance(ops[1], Reg) and _name(ops[1].reg):
        writes.add(_name(ops[1].reg))  # XADD's source takes the old destination
    if m == "xchg":
        for op in ops:
            if isinstance(op, Reg) and _name(op.reg):
                reads.add(_name(op.reg))
                writes.add(_name(op.reg))
    if m == "mov" and instr.encoding.lstrip(_PREFIXES)[:1] in (b"\xa2", b"\xa3"):
        writes.add("eax")


_PREFIXES = bytes([0x66, 0x67, 0x26, 0x2E, 0x36, 0x3E, 0x64, 0x65, 0xF2, 0xF3, 0xF0])
