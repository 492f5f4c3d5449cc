"""Which registers and flags hold a value someone will still read: liveness over the program.

The scheduler asks two questions that only liveness can answer: may a write whose value
nobody reads change places with another such write (the last writer of a dead resource
does not matter), and is a register free, so that renaming can use it. Both must err
towards "live", and they do:

* A CALL is assumed to read everything: the callee may take any register as input.
* A RET leaves live what the calling convention lets the caller see (`Convention`), plus
  whatever the code after each CALL of that procedure in the listing reads. With cdecl
  that is EAX and EDX (results), EBX, ESI, EDI, EBP, ESP (callee-saved), DF (clear on
  return) and, unless an EMMS or FNINIT surely ran after the last MMX or x87 instruction
  on every path there, the MMX registers (a caller may read them). If the listing calls
  through a register or memory, every RET leaves everything live.
* An indirect JMP, or falling off the end of the code, leaves everything live.

`pentsim/schedule/verify.py` compares exactly the state the convention calls visible, so
the analysis and the check agree about what "the same result" means.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from pentsim.isa.mnemonics import FAMILY
from pentsim.isa.table import spec
from pentsim.masm.program import Program, Target
from pentsim.schedule.access import (
    ALL_RESOURCES,
    MMX_REGS,
    X87_CONTROL,
    Access,
    access,
    lanes_of,
)

Convention = Literal["cdecl", "all"]
CONVENTIONS: tuple[Convention, ...] = ("cdecl", "all")
CDECL_REGISTERS = ("eax", "edx", "ebx", "esi", "edi", "ebp", "esp")

_ORDER = sorted(ALL_RESOURCES)
BIT = {name: 1 << k for k, name in enumerate(_ORDER)}
EVERYTHING = (1 << len(_ORDER)) - 1


def mask(resources) -> int:
    m = 0
    for r in resources:
        m |= BIT[r]
    return m


def names(bits: int) -> frozenset[str]:
    return frozenset(name for name, bit in BIT.items() if bits & bit)


_MMX_MASK = mask(MMX_REGS)


def exit_live(convention: Convention, mmx_live: bool) -> int:
    """What a caller may read after the entry returns, as a mask."""
    if convention == "all":
        return EVERYTHING
    regs = frozenset().union(*(lanes_of(r) for r in CDECL_REGISTERS))
    return mask(regs | {"DF"}) | (_MMX_MASK if mmx_live else 0)


@dataclass
class Liveness:
    """Live resources after every instruction of a program (masks; `live_out` as names)."""

    program: Program
    convention: Convention
    after: list[int]  # per instruction index: what is live just after it

    def live_out(self, index: int) -> frozenset[str]:
        return names(self.after[index])


def _successors(program: Program) -> tuple[list[list[int] | None], list[int]]:
    """Per instruction, the indices control may go to next (None: unknown, anything live),
    and the RETs (whose successors are the return sites, handled apart)."""
    instrs = program.instructions
    succ: list[list[int] | None] = []
    rets = []
    for i, instr in enumerate(instrs):
        kind = spec(instr.mnemonic).kind
        nxt = [i + 1] if i + 1 < len(instrs) and instrs[i + 1].address == instr.next_address \
            else None
        if kind == "ret":
            rets.append(i)
            succ.append([])
            continue
        if kind in ("jmp", "jcc", "loop", "jecxz"):
            target = _target_index(program, instr.operands[0])
            if target is None:
                succ.append(None)
            elif kind == "jmp":
                succ.append([target])
            else:
                succ.append([target] + (nxt or []) if nxt is not None else None)
            continue
        succ.append(nxt)
    return succ, rets


def _target_index(program: Program, op) -> int | None:
    if not isinstance(op, Target):
        return None
    instr = program.at(op.address)
    return instr.index if instr is not None else None


def _proc_of(program: Program, address: int) -> str | None:
    for p in program.procs.values():
        if p.start <= address < p.end:
            return p.name
    return None


def tags_surely_empty(program: Program) -> list[bool]:
    """Per instruction: whether, on every path to it, an EMMS or FNINIT ran after the last
    MMX or x87 instruction that fills the register stack (a forward must-analysis)."""
    instrs = program.instructions
    succ, _ = _successors(program)
    preds: list[list[int]] = [[] for _ in instrs]
    for i, s in enumerate(succ):
        for j in s or ():
            preds[j].append(i)
    entries = {i for i in range(len(instrs)) if not preds[i]}
    entries |= {program.at(p.start).index for p in program.procs.values()
                if program.at(p.start) is not None}
    entries |= {i + 1 for i, instr in enumerate(instrs)
                if spec(instr.mnemonic).kind == "call" and i + 1 < len(instrs)}
    before = [i not in entries for i in range(len(instrs))]  # optimistic, then lowered
    changed = True
    while changed:
        changed = False
        for i in range(len(instrs)):
            if not before[i]:
                continue
            if not all(_after_tags(instrs[p].mnemonic, before[p]) for p in preds[i]):
                before[i], changed = False, True
    return before


def _after_tags(mnemonic: str, empty: bool) -> bool:
    if mnemonic in ("emms", "fninit", "finit"):
        return True
    if FAMILY[mnemonic] in ("mmx", "x87") and mnemonic not in X87_CONTROL:
        return False
    return empty


def analyse(program: Program, convention: Convention = "cdecl",
            accesses: list[Access] | None = None) -> Liveness:
    """Backward liveness to a fixed point over the whole program."""
    instrs = program.instructions
    acc = accesses if accesses is not None else [access(i) for i in instrs]
    succ, rets = _successors(program)
    reads = [mask(a.reads) for a in acc]
    kills = [mask(a.kills) for a in acc]
    calls = {i for i, instr in enumerate(instrs) if spec(instr.mnemonic).kind == "call"}
    indirect = any(not isinstance(instrs[i].operands[0], Target) for i in calls)
    sites: dict[str | None, list[int]] = {}
    for i in sorted(calls):
        proc = _proc_of(program, instrs[i].operands[0].address) \
            if isinstance(instrs[i].operands[0], Target) else None
        if i + 1 < len(instrs):
            sites.setdefault(proc, []).append(i + 1)
    empty = tags_surely_empty(program) if convention == "cdecl" else [False] * len(instrs)
    ret_proc = {i: _proc_of(program, instrs[i].address) for i in rets}
    live_in = [0] * len(instrs)
    after = [0] * len(instrs)
    changed = True
    while changed:
        changed = False
        for i in range(len(instrs) - 1, -1, -1):
            if i in ret_proc:
                if indirect or ret_proc[i] is None:
                    out = EVERYTHING
                else:
                    out = exit_live(convention, not empty[i])
                    for s in sites.get(ret_proc[i], ()):
                        out |= live_in[s]
            elif succ[i] is None:
                out = EVERYTHING
            else:
                out = 0
                for s in succ[i]:
                    out |= live_in[s]
            new_in = EVERYTHING if i in calls else (out & ~kills[i]) | reads[i]
            if out != after[i] or new_in != live_in[i]:
                after[i], live_in[i], changed = out, new_in, True
    return Liveness(program, convention, after)


def local_after(accesses: list[Access], live_out: int) -> list[int]:
    """Inside one block: what is live after each of its instructions, given what is live
    after the last (masks)."""
    out = [0] * len(accesses)
    live = live_out
    for k in range(len(accesses) - 1, -1, -1):
        out[k] = live
        live = (live & ~mask(accesses[k].kills)) | mask(accesses[k].reads)
    return out
