"""Operand values that change an instruction's clocks, read just before it runs.

Most clock counts are fixed per form, but the P54C measurements show x87 division and
square root finishing early when the dividend or the radicand is zero (FDIV 6 clocks,
FSQRT 4: docs/timing-rules.md#x87.latency, P54C-M lines 587 and 594). A timed run passes
`probes(program)` to the Machine, which records what each probe returns in `Trace.notes`
for that step; the model reads the note (ZERO: the operand is zero). A Trace made without
probes times these instructions by the table, which is the usual case of non-zero data.
"""

from __future__ import annotations

from collections.abc import Callable

from pentsim.exec.memory import Memory
from pentsim.exec.state import CpuState
from pentsim.masm.program import Instr, Mem, Program, Reg

ZERO = 1
_DIVIDES = {"fdiv", "fdivp", "fidiv"}
_REVERSED = {"fdivr", "fdivrp", "fidivr"}
_FLOAT_MAGNITUDE = {4: (1 << 31) - 1, 8: (1 << 63) - 1, 10: (1 << 79) - 1}

Probe = Callable[[CpuState, Memory], int]


def probes(program: Program) -> dict[int, Probe]:
    """A probe for every instruction whose clocks depend on an operand's value."""
    out = {}
    for instr in program.instructions:
        probe = _probe(instr)
        if probe is not None:
            out[instr.index] = probe
    return out


def _probe(instr: Instr) -> Probe | None:
    m = instr.mnemonic
    if m == "fsqrt":
        return _st_is_zero(0)
    if m not in _DIVIDES and m not in _REVERSED:
        return None
    ops = instr.operands
    if len(ops) == 1 and isinstance(ops[0], Mem):  # FDIV m: ST(0) / m; FDIVR m: m / ST(0)
        return _memory_is_zero(ops[0], integer=m.startswith("fi")) if m in _REVERSED \
            else _st_is_zero(0)
    regs = [o.reg.number for o in ops if isinstance(o, Reg) and o.reg.kind == "st"]
    if len(regs) != 2:
        return None
    dst, src = regs  # FDIV dst, src: dst / src; FDIVR dst, src: src / dst
    return _st_is_zero(src if m in _REVERSED else dst)


def _st_is_zero(j: int) -> Probe:
    def probe(state: CpuState, memory: Memory) -> int:
        return ZERO if state.st(j) & _FLOAT_MAGNITUDE[10] == 0 else 0
    return probe


def _memory_is_zero(mem: Mem, integer: bool) -> Probe:
    base = mem.base.number if mem.base is not None else None
    index = mem.index.number if mem.index is not None else None

    def probe(state: CpuState, memory: Memory) -> int:
        g = state.gpr
        address = (mem.disp + (g[base] if base is not None else 0) +
                   (g[index] * mem.scale if index is not None else 0)) & 0xFFFFFFFF
        value = Memory.read(memory, address, mem.size)  # not logged as an access
        magnitude = value if integer else value & _FLOAT_MAGNITUDE[mem.size]
        return ZERO if magnitude == 0 else 0
    return probe
