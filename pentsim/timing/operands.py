"""Operand values that change an instruction's clocks, read just before it runs.

Most clock counts are fixed per form, but the P54C measurements show x87 division and
square root finishing early when the dividend or the radicand is zero (FDIV 6 clocks,
FSQRT 4: docs/timing-rules.md#x87.latency, P54C-M lines 587 and 594), BSF/BSR take about
11 + 2 clocks per bit scanned (A97), FSIN/FCOS take 16 to 90 clocks by their argument
(docs/timing-rules.md#x87.latency, P54C-M 600-622), and CPUID's clocks follow its leaf. A
timed run passes `probes(program)` to the Machine, which records what each probe returns in
`Trace.notes` for that step; the model reads the note (ZERO: the operand is zero; for
FSIN/FCOS also TRIG_REDUCED and TRIG_BIG, as bits). A Trace made without probes times these
instructions by the table, which is the usual case: non-zero data, a small argument.
"""

from __future__ import annotations

from collections.abc import Callable

from pentsim.exec.memory import Memory
from pentsim.exec.state import CpuState
from pentsim.isa import f80
from pentsim.isa.elementary import nearest_half_pi
from pentsim.masm.program import Instr, Mem, Program, Reg

ZERO = 1
TRIG_BIG = 2  # FSIN/FCOS: the reduced argument r has |r| >= 1/4
TRIG_REDUCED = 4  # FSIN/FCOS: |x| > pi/4, so x is reduced to k pi/2 + r first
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
    if m in ("bsf", "bsr"):
        return _bits_scanned(instr.operands[1], reverse=m == "bsr")
    if m == "cpuid":
        return lambda state, memory: state.gpr[0]
    if m == "fsqrt":
        return _st_is_zero(0)
    if m in ("fsin", "fcos"):
        return lambda state, memory: trig_note(state.st(0))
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


def _bits_scanned(src: Reg | Mem, reverse: bool) -> Probe:
    """BSF/BSR: the bits scanned before the one found (-1: the source is zero)."""
    if isinstance(src, Reg):
        reg, size = src.reg, src.reg.size

        def value(state: CpuState, memory: Memory) -> int:
            return (state.gpr[reg.number] >> reg.shift) & ((1 << (8 * size)) - 1)
    else:
        size, address = src.size, _address(src)

        def value(state: CpuState, memory: Memory) -> int:
            return Memory.read(memory, address(state), size)

    def probe(state: CpuState, memory: Memory) -> int:
        v = value(state, memory)
        if v == 0:
            return -1
        return 8 * size - v.bit_length() if reverse else (v & -v).bit_length() - 1
    return probe


def _address(mem: Mem) -> Callable[[CpuState], int]:
    base = mem.base.number if mem.base is not None else None
    index = mem.index.number if mem.index is not None else None

    def address(state: CpuState) -> int:
        g = state.gpr
        return (mem.disp + (g[base] if base is not None else 0) +
                (g[index] * mem.scale if index is not None else 0)) & 0xFFFFFFFF
    return address


def _st_is_zero(j: int) -> Probe:
    def probe(state: CpuState, memory: Memory) -> int:
        return ZERO if state.st(j) & _FLOAT_MAGNITUDE[10] == 0 else 0
    return probe


def trig_note(a: int) -> int:
    """FSIN/FCOS of the 80-bit `a`: ZERO, or TRIG_REDUCED and TRIG_BIG as bits (0: |x| <=
    pi/4 and |x| < 1/4). NaNs, infinities, unnormals and |x| >= 2**63 (which the CPU leaves
    alone) give 0."""
    value = f80.exact(a)
    if value is None:
        return 0
    _, sig, exponent = value  # |x| = sig * 2**exponent
    if sig == 0:
        return ZERO
    if sig.bit_length() + exponent > 63:
        return 0
    k, r = nearest_half_pi(sig, exponent)
    return (TRIG_REDUCED if k else 0) | (TRIG_BIG if r >= 0.25 else 0)


def _memory_is_zero(mem: Mem, integer: bool) -> Probe:
    address = _address(mem)

    def probe(state: CpuState, memory: Memory) -> int:
        value = Memory.read(memory, address(state), mem.size)  # not logged as an access
        magnitude = value if integer else value & _FLOAT_MAGNITUDE[mem.size]
        return ZERO if magnitude == 0 else 0
    return probe
