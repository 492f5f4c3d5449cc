"""What one instruction touches, at the precision a scheduler needs to move it safely.

`pentsim/timing/effects.py` answers the pairing rules' question, for which a write to AL is
a write to EAX and the flags are one mask. Moving instructions needs more, and needs it to
err on the safe side in two different directions:

* `reads` and `writes` may over-approximate (an extra dependency only costs freedom), so a
  write that may not happen (SHL by CL, which changes nothing when CL is 0) is both a read
  and a write: the old value may pass through.
* `kills` may only under-approximate (liveness lets a value die where it is killed), so it
  holds just what is certainly overwritten, whatever the inputs.

Resources are named strings: a GPR in three lanes (`eax.0` bits 7:0, `eax.1` bits 15:8,
`eax.2` bits 31:16, so AL, AH and AX are exact), the flags one by one (`CF` … `OF`, `DF`),
and `mm0` … `mm7`. The x87 stack and the MMX/x87 tag state are not resources: `fp` says
how the instruction relates to them (see `pentsim/schedule/deps.py`). Since ST(i) is the
register MMj for j = (TOP + i) mod 8, an x87 instruction that uses the stack may read and
write any of `mm0` … `mm7`: so a value an MMX instruction leaves for x87 code (a listing
without EMMS) stays live, and renaming never moves an MMX value into a register that x87
code still reads. Memory accesses are
kept as their address shapes (`MemRef`), since only the block around them can tell whether
two of them may overlap.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pentsim.isa import alu
from pentsim.isa.mnemonics import FAMILY
from pentsim.isa.registers import GPR32, Register
from pentsim.isa.table import spec
from pentsim.masm.program import Imm, Instr, Mem, Reg

FLAG_BITS = {"CF": alu.CF, "PF": alu.PF, "AF": alu.AF, "ZF": alu.ZF, "SF": alu.SF,
             "OF": alu.OF, "DF": alu.DF}
MMX_REGS = tuple(f"mm{i}" for i in range(8))
TERMINATORS = frozenset({"jcc", "jmp", "call", "ret", "loop", "jecxz"})
_STACK_BASES = frozenset({"esp", "ebp"})
# x87 instructions that leave the register stack and its tags alone
X87_CONTROL = frozenset({"fldcw", "fnstcw", "fstcw", "fnstsw", "fstsw", "fwait"})


def lanes_of(full: str, size: int = 4, shift: int = 0) -> frozenset[str]:
    """The lanes of GPR `full` that a `size`-byte name starting at bit `shift` covers."""
    if size == 4:
        return frozenset((f"{full}.0", f"{full}.1", f"{full}.2"))
    if size == 2:
        return frozenset((f"{full}.0", f"{full}.1"))
    return frozenset((f"{full}.1",) if shift == 8 else (f"{full}.0",))


def register_resources(reg: Register) -> frozenset[str]:
    """The resources register name `reg` denotes (none for ST(i) and segment registers)."""
    if reg.kind == "gpr":
        return lanes_of(reg.full, reg.size, reg.shift)
    if reg.kind == "mmx":
        return frozenset((reg.name,))
    return frozenset()


def flag_names(mask: int) -> frozenset[str]:
    return frozenset(name for name, bit in FLAG_BITS.items() if mask & bit)


GPR_RESOURCES = frozenset().union(*(lanes_of(r) for r in GPR32))
ALL_RESOURCES = GPR_RESOURCES | frozenset(FLAG_BITS) | frozenset(MMX_REGS)


@dataclass(frozen=True, slots=True)
class MemRef:
    """One memory access as the code writes it: [base + index*scale + disp], `size` bytes.

    `ordered` marks an access whose place nobody can prove: the stack (ESP or EBP based,
    PUSH/POP/CALL/RET) and segment overrides. It keeps its order with every other access
    that could conflict with it.
    """

    base: str | None
    index: str | None
    scale: int
    disp: int  # unsigned 32-bit
    size: int
    read: bool
    write: bool
    ordered: bool = False


@dataclass(frozen=True, slots=True)
class Access:
    reads: frozenset[str]
    writes: frozenset[str]  # may be written (includes everything in `kills`)
    kills: frozenset[str]  # surely overwritten
    memory: tuple[MemRef, ...]
    fp: str | None  # "mmx": sets TOP = 0 and every tag valid; "x87": x87 stack/control, EMMS
    terminator: bool  # a control transfer: it ends its basic block
    named: frozenset[str]  # 32-bit GPRs and MMX registers named by full-width operands
    fixed: frozenset[str]  # registers used implicitly or through an 8/16-bit name

    @property
    def touches(self) -> frozenset[str]:
        return self.reads | self.writes


@dataclass
class _Builder:
    reads: set[str] = field(default_factory=set)
    writes: set[str] = field(default_factory=set)
    kills: set[str] = field(default_factory=set)
    memory: list[MemRef] = field(default_factory=list)
    named: set[str] = field(default_factory=set)
    fixed: set[str] = field(default_factory=set)

    def read(self, resources) -> None:
        self.reads |= set(resources)

    def write(self, resources, surely: bool = True) -> None:
        self.writes |= set(resources)
        if surely:
            self.kills |= set(resources)
        else:
            self.reads |= set(resources)  # the old value may pass through

    def implicit(self, full: str, reads: frozenset[str] = frozenset(),
                 writes: frozenset[str] = frozenset()) -> None:
        self.fixed.add(full)
        self.read(reads)
        self.write(writes)

    def register(self, reg: Register, mode: str) -> None:
        resources = register_resources(reg)
        if not resources:
            return
        if reg.kind == "mmx" or reg.size == 4:
            self.named.add(reg.full)
        else:
            self.fixed.add(reg.full)
        if "r" in mode:
            self.read(resources)
        if "w" in mode:
            self.write(resources)

    def memory_operand(self, m: Mem, mode: str, lea: bool) -> None:
        for r in (m.base, m.index):
            if r is not None:
                self.read(lanes_of(r.full))
                self.named.add(r.full)
        if lea:
            return
        names = {r.full for r in (m.base, m.index) if r is not None}
        self.memory.append(MemRef(
            m.base.full if m.base else None, m.index.full if m.index else None, m.scale,
            m.disp, m.size, "r" in mode, "w" in mode,
            ordered=bool(names & _STACK_BASES) or m.segment is not None))

    def stack(self, read: bool, write: bool) -> None:
        esp = lanes_of("esp")
        self.implicit("esp", esp, esp)
        self.memory.append(MemRef("esp", None, 1, 0, 4, read, write, ordered=True))


def _modes(instr: Instr) -> list[str]:
    """How each operand is used: 'r', 'w' or 'rw'."""
    row = spec(instr.mnemonic)
    n = len(instr.operands)
    modes = [row.dst if row.dst != "none" else "r"] + ["r"] * (n - 1)
    if row.kind == "xchg":
        return ["rw", "rw"]
    if row.kind == "imul" and n == 3:
        modes[0] = "w"
    if FAMILY[instr.mnemonic] == "x87":  # memory is read unless the row stores to it
        modes = ["w" if row.dst == "w" else "r"] + ["r"] * (n - 1)
    return modes[:n]


def access(instr: Instr) -> Access:
    """Everything `instr` reads, writes and surely overwrites, and how it may move."""
    row = spec(instr.mnemonic)
    kind, family = row.kind, FAMILY[instr.mnemonic]
    b = _Builder()
    for op, mode in zip(instr.operands, _modes(instr)):
        if isinstance(op, Reg):
            b.register(op.reg, mode)
        elif isinstance(op, Mem):
            b.memory_operand(op, mode, lea=kind == "lea")
    _implicit(instr, kind, b)
    _flags(instr, row, b)
    fp = None
    if family == "mmx":
        fp = "x87" if kind == "emms" else "mmx"
    elif family == "x87":
        fp = "x87"
        if instr.mnemonic not in X87_CONTROL:  # ST(i) is some MMj: the same registers
            b.write(MMX_REGS, surely=False)
    return Access(frozenset(b.reads), frozenset(b.writes), frozenset(b.kills),
                  tuple(b.memory), fp, kind in TERMINATORS, frozenset(b.named - b.fixed),
                  frozenset(b.fixed))


def _operand_size(instr: Instr) -> int:
    op = instr.operands[0]
    return op.reg.size if isinstance(op, Reg) else op.size


def _implicit(instr: Instr, kind: str, b: _Builder) -> None:
    """Operands the instruction does not name: the stack, the accumulator, ECX."""
    eax, edx = lanes_of("eax"), lanes_of("edx")
    ax, dx, al = lanes_of("eax", 2), lanes_of("edx", 2), lanes_of("eax", 1)
    if kind == "push":
        b.stack(read=False, write=True)
    elif kind == "pop":
        b.stack(read=True, write=False)
    elif kind in ("call", "ret"):
        b.stack(read=kind == "ret", write=kind == "call")
    elif kind in ("loop", "jecxz"):
        b.implicit("ecx", lanes_of("ecx"), lanes_of("ecx") if kind == "loop" else frozenset())
    elif kind in ("multiply", "divide") or (kind == "imul" and len(instr.operands) == 1):
        size = _operand_size(instr)
        wide = {1: (al if kind != "divide" else ax, ax, frozenset()),
                2: (ax | (dx if kind == "divide" else frozenset()), ax, dx),
                4: (eax | (edx if kind == "divide" else frozenset()), eax, edx)}
        reads, low, high = wide[size]
        b.implicit("eax", reads, low)
        if high:
            b.implicit("edx", frozenset(), high)
    elif kind == "convert":
        source = {1: al, 2: ax, 4: eax}[spec(instr.mnemonic).extra["from"]]
        to = spec(instr.mnemonic).extra["to"]
        target = {"ax": ax, "eax": eax, "dx": dx, "edx": edx}[to]
        b.implicit("eax", source)
        b.implicit("eax" if to in ("ax", "eax") else "edx", frozenset(), target)


def _flags(instr: Instr, row, b: _Builder) -> None:
    b.read(flag_names(row.flags_read))
    if row.kind == "flag":
        b.write(flag_names(row.extra["clear"] | row.extra["set"]))
        return
    rule = row.flags
    if row.kind == "imul" and len(instr.operands) == 1:
        rule = row.extra["wide_flags"]
    if rule is None:
        return
    if rule.counted:  # the count is the last operand; a masked count of 0 writes nothing
        count = instr.operands[-1]
        if isinstance(count, Imm):
            b.write(flag_names(rule.writes_for(count.value)))
        else:
            b.write(flag_names(rule.writes), surely=False)
        return
    b.write(flag_names(rule.writes))
