"""The P55C's architectural registers: names, sizes and how the small ones alias the big ones.

One table serves the assembler (which needs names, sizes and encoding numbers), the
interpreter (which needs to know that AH is bits 15:8 of EAX) and the timing model (for which
a write to AL is a write to EAX: "partial register = whole register").
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

RegKind = Literal["gpr", "mmx", "st", "seg"]


@dataclass(frozen=True, slots=True)
class Register:
    """One register name as a listing writes it.

    `number` is the 3-bit encoding (EAX=0 … EDI=7; AL=0 … BH=7), `full` the 32-bit (or MMx,
    ST(i)) register it is part of, and `shift` where its bits start inside `full`, so AH is
    (full="eax", size=1, shift=8).
    """

    name: str
    kind: RegKind
    size: int  # bytes; 10 for ST(i)
    number: int
    full: str
    shift: int = 0

    @property
    def mask(self) -> int:
        """The bits of `full` that this name covers."""
        return ((1 << (8 * self.size)) - 1) << self.shift

    def __str__(self) -> str:
        return f"st({self.number})" if self.kind == "st" else self.name


GPR32 = ("eax", "ecx", "edx", "ebx", "esp", "ebp", "esi", "edi")
GPR16 = ("ax", "cx", "dx", "bx", "sp", "bp", "si", "di")
GPR8 = ("al", "cl", "dl", "bl", "ah", "ch", "dh", "bh")
SEGMENT_REGS = ("es", "cs", "ss", "ds", "fs", "gs")


def _build() -> dict[str, Register]:
    table: dict[str, Register] = {}
    for n, name in enumerate(GPR32):
        table[name] = Register(name, "gpr", 4, n, name)
    for n, name in enumerate(GPR16):
        table[name] = Register(name, "gpr", 2, n, GPR32[n])
    for n, name in enumerate(GPR8):
        table[name] = Register(name, "gpr", 1, n, GPR32[n % 4], 8 if n >= 4 else 0)
    for n in range(8):
        table[f"mm{n}"] = Register(f"mm{n}", "mmx", 8, n, f"mm{n}")
        table[f"st{n}"] = Register(f"st{n}", "st", 10, n, f"st{n}")
    for n, name in enumerate(SEGMENT_REGS):
        table[name] = Register(name, "seg", 2, n, name)
    table["st"] = table["st0"]
    return table


REGISTERS: dict[str, Register] = _build()


def lookup(name: str) -> Register | None:
    """The register called `name` (any case), or None when it is not a register name."""
    return REGISTERS.get(name.lower())


def st(i: int) -> Register:
    """ST(i), the i-th register from the top of the x87 stack."""
    return REGISTERS[f"st{i}"]
