"""Bytes in a code segment, decoded into instructions: what the CPU runs when it gets there.

Real listings emit opcodes and prefixes as data (`DB 66h` before an instruction, `DB 0Fh,
31h` for RDTSC on an assembler that lacks it), and ALIGN pads code with NOPs. The CPU
executes those bytes like any others, so pentsim decodes them with iced-x86 and runs them
as instructions; the timing model then sees their real bytes and prefixes (a `DB 66h`
before `mov eax, ebx` is the CPU's `mov ax, bx` with a 66h prefix). Bytes that do not
decode into an instruction pentsim runs are an assembly error, never skipped.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import iced_x86 as iced
from iced_x86 import OpKind

from pentsim.isa import mnemonics, registers
from pentsim.masm.encode import accepted
from pentsim.masm.errors import MasmError, SourceLoc
from pentsim.masm.operands import string_operands
from pentsim.masm.program import Imm, Mem, Operand, Reg, Target

# iced's names for what pentsim calls otherwise: PAUSE (F3 90) is a NOP on the P55C.
MAX_LENGTH = 15  # bytes: the longest x86 instruction (the CPU faults on a longer one)
_RENAMED = {"pause": "nop", "retnd": "ret"}
_IMMEDIATES = {OpKind.IMMEDIATE8, OpKind.IMMEDIATE8_2ND, OpKind.IMMEDIATE16,
               OpKind.IMMEDIATE32, OpKind.IMMEDIATE8TO16, OpKind.IMMEDIATE8TO32}


@dataclass(frozen=True)
class Decoded:
    """One instruction decoded from bytes: what the layout needs to make it an `Instr`."""

    mnemonic: str
    operands: tuple[Operand, ...]
    length: int
    rep: str | None
    lock: bool


@cache
def _mnemonic_names() -> dict[int, str]:
    return {v: k.lower() for k, v in vars(iced.Mnemonic).items()
            if not k.startswith("_") and isinstance(v, int)}


def _register(reg: int) -> Reg:
    name = _register_names()[reg]
    found = registers.lookup(name)
    if found is None:
        raise ValueError(name)
    return Reg(found)


@cache
def _register_names() -> dict[int, str]:
    return {v: k.lower() for k, v in vars(iced.Register).items()
            if not k.startswith("_") and isinstance(v, int)}


def _memory(instr: iced.Instruction) -> Mem:
    names = _register_names()
    base = registers.lookup(names[instr.memory_base]) if instr.memory_base else None
    index = registers.lookup(names[instr.memory_index]) if instr.memory_index else None
    segment = names[instr.segment_prefix] if instr.segment_prefix else None
    default = "ss" if base is not None and base.name in ("esp", "ebp") else "ds"
    size = iced.MemorySizeInfo(instr.memory_size).size if instr.memory_size else 0
    return Mem(size, base, index, instr.memory_index_scale,
               instr.memory_displacement & 0xFFFFFFFF, None if segment == default else segment)


def decode(code: bytes, address: int, loc: SourceLoc,
           label_at: dict[int, str]) -> Decoded:
    """The instruction that the bytes `code` (which start at `address`) begin with.

    `label_at` names code addresses, for the text of branch targets. Raises MasmError for
    bytes that are no instruction (iced's checks include a LOCK where the CPU raises #UD),
    or one that pentsim does not run.
    """
    instr = iced.Decoder(32, code, ip=address).decode()
    where = f"the bytes at {address:#010x} ({code[:instr.len or 1].hex(' ')})"
    if instr.code == iced.Code.INVALID:
        raise MasmError(f"{where} do not decode into an instruction", loc,
                        "data in a code segment is executed when control reaches it; "
                        "put tables in .DATA or .CONST")
    name = _mnemonic_names()[instr.mnemonic]
    name = _RENAMED.get(name, name)
    mnemonic = mnemonics.canonical(name)
    if mnemonic is None or mnemonic in mnemonics.SIZED_BY_OPERANDS:
        raise MasmError(f"{where} decode into {instr}, which pentsim does not run", loc)
    if 0x67 in _prefix_bytes(code[:instr.len]):
        raise MasmError(f"{where} decode into {instr}, with 16-bit addressing (67h), which "
                        "pentsim does not run", loc)
    if mnemonic in mnemonics.STRING:
        _, ops = string_operands(mnemonic, [], loc)
        rep = ("repne" if instr.has_repne_prefix else "rep" if mnemonic[:-1] in
               ("movs", "lods", "stos") else "repe") if instr.has_rep_prefix or \
            instr.has_repne_prefix else None
        return Decoded(mnemonic, tuple(ops), instr.len, rep, False)
    ops = _operands(instr, label_at)
    if not accepted(mnemonic, ops):
        raise MasmError(f"{where} decode into {instr}, a form pentsim does not run", loc)
    return Decoded(mnemonic, ops, instr.len, None, instr.has_lock_prefix)


_LEGACY_PREFIXES = frozenset((0x26, 0x2E, 0x36, 0x3E, 0x64, 0x65, 0x66, 0x67, 0xF0, 0xF2, 0xF3))


def _prefix_bytes(code: bytes) -> bytes:
    n = 0
    while n < len(code) and code[n] in _LEGACY_PREFIXES:
        n += 1
    return code[:n]


def _operands(instr: iced.Instruction, label_at: dict[int, str]) -> tuple[Operand, ...]:
    ops: list[Operand] = []
    for i in range(instr.op_count):
        kind = instr.op_kind(i)
        if kind == OpKind.REGISTER:
            ops.append(_register(instr.op_register(i)))
        elif kind == OpKind.MEMORY:
            ops.append(_memory(instr))
        elif kind in _IMMEDIATES:
            ops.append(Imm(instr.immediate(i) & 0xFFFFFFFF))
        elif kind == OpKind.NEAR_BRANCH32:
            target = instr.near_branch_target
            ops.append(Target(target, label_at.get(target, f"{target:08X}h")))
        else:
            raise MasmError(f"{instr}: operand kind {kind} is not supported")
    return tuple(ops)
