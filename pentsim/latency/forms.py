"""Instruction forms as text (`ADD r32, imm8`, `FADD st, st(i)`), and every form of the table.

A form is a mnemonic and operand tokens: `r8` `r16` `r32` (`r1_32`/`r2_32`: two different
registers), `imm8` `imm16` `imm32` or a number, `m8` … `m80` (or `[m32]`, `[m32 + 8]` with
a displacement, and for LEA an address shape such as `[r+r*8+disp8]`), `mm`, `st`, `st(i)`,
and named registers (`cl`, `eax`, `ah` …). `table_forms()` derives every form of
every mnemonic pentsim accepts from the encodings iced-x86 knows for it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import iced_x86 as iced

from pentsim.isa.mnemonics import FAMILY, STRING, canonical
from pentsim.isa.registers import GPR8, GPR16, GPR32
from pentsim.masm.encode import forms as iced_forms
from pentsim.masm.errors import PentsimError

K = iced.OpCodeOperandKind


@dataclass(frozen=True)
class Token:
    """One operand of a form. `kind`: 'r' (GPR), 'imm', 'm', 'mm', 'st' (ST(0)), 'sti'
    (ST(i)), 'fixed' (a named register), 'addr' (LEA's address shape)."""

    kind: str
    size: int = 0  # bytes (registers, memory, immediates)
    which: int = 1  # r1_/r2_: the first or second register of the form
    value: int | None = None  # a literal immediate
    disp: int = 0  # memory displacement
    name: str = ""  # the fixed register, or the address shape
    text: str = ""  # as written

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class Form:
    mnemonic: str
    operands: tuple[Token, ...]

    def __str__(self) -> str:
        ops = ", ".join(str(t) for t in self.operands)
        return f"{self.mnemonic.upper()} {ops}".strip()


_SIZES = {"8": 1, "16": 2, "32": 4, "64": 8, "80": 10}
_FIXED = {**{r: 4 for r in GPR32}, **{r: 2 for r in GPR16}, **{r: 1 for r in GPR8}}


def parse_token(text: str) -> Token:
    t = text.strip().lower()
    if m := re.fullmatch(r"r(?:([12])_)?(8|16|32)", t):
        return Token("r", _SIZES[m[2]], int(m[1] or 1), text=t)
    if m := re.fullmatch(r"imm(8|16|32)", t):
        return Token("imm", _SIZES[m[1]], text=t)
    if re.fullmatch(r"(0x[0-9a-f]+|\d+|[0-9][0-9a-f]*h)", t):
        value = int(t[:-1], 16) if t.endswith("h") else int(t, 0)
        return Token("imm", 4 if value > 0xFFFF else 2 if value > 0xFF else 1, value=value,
                     text=t)
    if m := re.fullmatch(r"\[?\s*m(\d+)?\s*(?:\+\s*(\d+))?\s*\]?", t):
        return Token("m", int(m[1] or 0) // 8, disp=int(m[2] or 0), text=t)
    if re.fullmatch(r"\[[r0-9+*a-z_ ]+\]", t):  # LEA's address shape
        return Token("addr", name=t.replace(" ", ""), text=t)
    if t == "mm":
        return Token("mm", 8, text=t)
    if t in ("st", "st0", "st(0)"):
        return Token("st", 10, text="st")
    if t in ("st(i)", "sti"):
        return Token("sti", 10, text="st(i)")
    if re.fullmatch(r"st\([1-7]\)", t):  # one named stack register
        return Token("fixed", 10, name=t, text=t)
    if t in _FIXED:
        return Token("fixed", _FIXED[t], name=t, text=t)
    raise PentsimError(f"cannot read the operand {text.strip()!r}",
                       "write r8/r16/r32, imm8/imm16/imm32, m8…m80, mm, st, st(i), cl, al…")


def parse_form(text: str) -> Form:
    """`ADD r32, imm8` as a Form (the mnemonic in any case, any MASM alias)."""
    head, _, rest = text.strip().partition(" ")
    mnemonic = canonical(head)
    if mnemonic is None:
        raise PentsimError(f"unknown instruction {head!r} in the form {text.strip()!r}")
    operands = tuple(parse_token(t) for t in _split(rest)) if rest.strip() else ()
    return Form(mnemonic, operands)


def _split(text: str) -> list[str]:
    """Operands separated by commas outside brackets."""
    out, depth, cur = [], 0, ""
    for ch in text:
        depth += ch == "[" or ch == "("
        depth -= ch == "]" or ch == ")"
        if ch == "," and not depth:
            out.append(cur)
            cur = ""
        else:
            cur += ch
    return [*out, cur]


# ---- every form of the table ----------------------------------------------------------

_REG = {K.R8_REG: 1, K.R8_OPCODE: 1, K.R16_REG: 2, K.R16_OPCODE: 2, K.R16_RM: 2,
        K.R32_REG: 4, K.R32_OPCODE: 4, K.R32_RM: 4}
_RM = {K.R8_OR_MEM: 1, K.R16_OR_MEM: 2, K.R32_OR_MEM: 4}
_IMM = {K.IMM8: 1, K.IMM8SEX16: 1, K.IMM8SEX32: 1, K.IMM16: 2, K.IMM32: 4}
_FIXED_KINDS = {K.AL: "al", K.AX: "ax", K.EAX: "eax", K.CL: "cl", K.DX: "dx"}
_BRANCHES = {K.BR32_1, K.BR32_4, K.BR16_1, K.BR16_2}


def _choices(kind: int, mem_size: int) -> list[str] | None:
    """The operand texts an iced operand kind stands for (None: not a user-mode form)."""
    if kind in _REG:
        return [f"r{8 * _REG[kind]}"]
    if kind in _RM:
        return [f"r{8 * _RM[kind]}", f"m{8 * _RM[kind]}"]
    if kind == K.MM_REG or kind == K.MM_RM:
        return ["mm"]
    if kind == K.MM_OR_MEM:
        return ["mm", f"m{8 * (mem_size or 8)}"]
    if kind in (K.MEM, K.MEM_OFFS):
        return [f"m{8 * mem_size}" if mem_size else "m"]
    if kind in _IMM:
        return [f"imm{8 * _IMM[kind]}"]
    if kind == K.IMM8_CONST_1:
        return ["1"]
    if kind in _FIXED_KINDS:
        return [_FIXED_KINDS[kind]]
    if kind == K.ST0:
        return ["st"]
    if kind == K.STI_OPCODE:
        return ["st(i)"]
    if kind in (K.SEG_RSI, K.ES_RDI):
        return []  # a string instruction's implicit operands: the form is the mnemonic
    return None


def table_forms() -> list[Form]:
    """Every operand form of every mnemonic pentsim accepts, except control transfers
    (their cost is the branch predictor's, not a chain's)."""
    out: dict[str, Form] = {}
    for mnemonic in FAMILY:
        if mnemonic.startswith(("j", "loop")) or mnemonic in ("call", "ret", "jmp"):
            continue
        for form in iced_forms(mnemonic):
            if any(k in _BRANCHES for k in form.kinds):
                continue
            options = [_choices(k, form.mem_size) for k in form.kinds]
            if any(o is None for o in options):
                continue
            options = [o for o in options if o]  # drop implicit string operands
            if mnemonic in STRING and any(o != ["al"] and o != ["ax"] and o != ["eax"]
                                          for o in options):
                continue
            if mnemonic in STRING:
                options = []
            for combo in _product(options):
                text = f"{mnemonic.upper()} {', '.join(combo)}".strip()
                out.setdefault(text, parse_form(text))
    return list(out.values())


def _product(options: list[list[str]]) -> list[tuple[str, ...]]:
    combos: list[tuple[str, ...]] = [()]
    for choice in options:
        combos = [c + (x,) for c in combos for x in choice]
    return combos
