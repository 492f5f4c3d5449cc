"""Register renaming inside a block: give a value its own register to break false deps.

When an instruction overwrites a register that earlier instructions still read (WAR) or
wrote (WAW), it must wait for them, though it does not need their value. If the value it
writes lives only inside the block, the write and every later use of it can be moved to
a register that is free there, and the false dependence is gone.

A *web* is such a value: a pure definition (it overwrites all of register R and does not
read R) and every instruction after it up to the next pure definition of R. Renaming R
to F in the web is safe when

* every one of its instructions names R only as a full-width operand (not AL, not an
  implicit use such as MUL's EAX, CL as a shift count or ESP for PUSH), so the new name
  can be written into its text;
* R is dead where the web ends (the next pure definition, or R not live after the block),
  so nobody after the web reads the value it no longer leaves in R;
* F is dead just after the definition and no instruction of the web, or between its
  instructions, touches F, so the value F held was not needed and nothing clobbers the
  value it now holds; after the web F is dead again, as it was;
* the renamed instructions encode to the same lengths, so every label and every other
  instruction keeps its address (EAX has short forms; ESP and EBP are never used).

Liveness is `liveness.local_after` over the block, from what `liveness.analyse` says is
live after it, so these conditions are checked in every instance of a repeated block.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, replace

from pentsim.isa.registers import lookup
from pentsim.masm.encode import encode
from pentsim.masm.errors import MasmError
from pentsim.masm.program import Instr, Mem, Reg
from pentsim.schedule.access import MMX_REGS, Access, lanes_of
from pentsim.schedule.liveness import mask

GPR_TARGETS = ("eax", "ebx", "ecx", "edx", "esi", "edi")  # never ESP or EBP


@dataclass(frozen=True, slots=True)
class Web:
    register: str
    positions: tuple[int, ...]  # block positions of the definition and its uses


@dataclass(frozen=True, slots=True)
class Rename:
    old: str
    new: str
    positions: tuple[int, ...]


def resources(register: str) -> frozenset[str]:
    return frozenset((register,)) if register in MMX_REGS else lanes_of(register)


def _references(a: Access, register: str) -> bool:
    return bool(a.touches & resources(register)) or register in a.named | a.fixed


def webs(accesses: Sequence[Access], live_out: int) -> list[Web]:
    """The webs of the block that could be renamed and that follow an earlier use of
    their register (only those have a false dependence to break)."""
    found = []
    for d, a in enumerate(accesses):
        for reg in sorted(a.named):
            res = resources(reg)
            if not res <= a.kills or res & a.reads:
                continue
            if not any(_references(b, reg) for b in accesses[:d]):
                continue
            web = _extent(accesses, d, reg, live_out)
            if web is not None:
                found.append(web)
    return found


def _extent(accesses: Sequence[Access], d: int, reg: str, live_out: int) -> Web | None:
    res = resources(reg)
    positions = [d]
    for k in range(d + 1, len(accesses)):
        b = accesses[k]
        if res <= b.kills and not res & b.reads and reg in b.named:
            return Web(reg, tuple(positions))
        if _references(b, reg):
            if reg in b.fixed or reg not in b.named:
                return None
            positions.append(k)
    if mask(res) & live_out:
        return None
    return Web(reg, tuple(positions))


def free_registers(web: Web, accesses: Sequence[Access], after: Sequence[int]) -> list[str]:
    """Registers the web may move to: dead after its definition, untouched over its span.
    Those the block does not touch at all come first (they add no dependences)."""
    first, last = web.positions[0], web.positions[-1]
    pool = MMX_REGS if web.register in MMX_REGS else GPR_TARGETS
    out = []
    for f in pool:
        if f == web.register or mask(resources(f)) & after[first]:
            continue
        if any(_references(accesses[k], f) for k in range(first, last + 1)):
            continue
        out.append(f)
    return sorted(out, key=lambda f: any(_references(a, f) for a in accesses))


def renamed(instr: Instr, old: str, new: str) -> Instr | None:
    """`instr` with register `old` (full width) replaced by `new`, or None when it cannot
    be: no encoding, a different length, or a source line that does not name `old`."""
    if not _register_token(old).search(code_part(instr.loc.text)):
        return None
    target = lookup(new)
    ops = tuple(_swap(op, old, target) for op in instr.operands)
    try:
        encoding, sized = encode(instr.mnemonic, ops, instr.address, instr.loc)
    except MasmError:
        return None
    if len(encoding) != instr.length:
        return None
    text = f"{instr.mnemonic} {', '.join(str(o) for o in sized)}".rstrip()
    return replace(instr, operands=sized, encoding=encoding, text=text)


def _swap(op, old: str, target):
    if isinstance(op, Reg) and op.reg.full == old:
        return Reg(target)
    if isinstance(op, Mem):
        base = target if op.base is not None and op.base.full == old else op.base
        index = target if op.index is not None and op.index.full == old else op.index
        return replace(op, base=base, index=index)
    return op


def _register_token(name: str) -> re.Pattern[str]:
    return re.compile(rf"(?<![\w$@?]){re.escape(name)}(?![\w$@?])", re.IGNORECASE)


def code_part(line: str) -> str:
    """The line without its comment (a ';' outside quotes starts it)."""
    quote = None
    for k, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == ";":
            return line[:k]
    return line


def rename_text(line: str, old: str, new: str) -> str:
    """The source line with `old` renamed to `new` in its code (not its comment), in the
    case the line wrote it."""
    code = code_part(line)

    def swap(m: re.Match[str]) -> str:
        return new.upper() if m.group(0).isupper() else new
    return _register_token(old).sub(swap, code) + line[len(code):]
