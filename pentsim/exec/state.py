"""Machine state of the P55C: GPRs, lazily evaluated EFLAGS, and the shared x87/MMX file.

Nothing here executes instructions; `exec/compile.py` builds the code that changes this state.

EFLAGS are lazy: a flag-setting instruction stores its FlagRule's function, operands and
result in `lazy`, and the bits become real only when something reads them (`eflags()`), so
the common ADD…JNZ loop never pays for PF or AF. `lazy_writes` says which bits the pending
record owns; a new record that owns fewer bits (INC keeps CF) first materialises the old one.

The x87 stack and the MMX registers are one register file, as in the hardware (Intel SDM
Vol. 1, 9.5 "Compatibility with the FPU architecture"): physical register i holds a 64-bit
significand `mant[i]` (which is MMi) and a 16-bit sign/exponent `sexp[i]`. ST(j) is physical
register (TOP + j) mod 8. An MMX write sets the register's sign/exponent to 0xFFFF; every
MMX instruction sets TOP = 0 and all tags valid; EMMS sets all tags empty.
"""

from __future__ import annotations

from pentsim.isa import alu, f80

TAG_VALID, TAG_ZERO, TAG_SPECIAL, TAG_EMPTY = 0, 1, 2, 3
FNINIT_CW = 0x037F
EFLAGS_FIXED = 0x2  # bit 1 always reads as 1


class CpuState:
    """Registers and flags. Fields are plain lists and ints so compiled code can capture them."""

    __slots__ = ("gpr", "flags", "lazy", "lazy_writes", "mant", "sexp", "tags", "top", "cw",
                 "sw", "mmx_since", "warnings")

    def __init__(self) -> None:
        self.gpr: list[int] = [0] * 8
        self.flags = EFLAGS_FIXED  # the materialised bits
        self.lazy: tuple | None = None  # (flags_fn, a, b, result, size, cf)
        self.lazy_writes = 0
        self.mant: list[int] = [0] * 8
        self.sexp: list[int] = [0] * 8
        self.tags: list[int] = [TAG_EMPTY] * 8
        self.top = 0
        self.cw = FNINIT_CW
        self.sw = 0  # status word without TOP (bits 13:11 come from `top`)
        self.mmx_since: int | None = None  # index of the first MMX instruction since EMMS
        self.warnings: list[str] = []

    # ---- EFLAGS -------------------------------------------------------------------------
    def eflags(self) -> int:
        """EFLAGS with every pending bit made real."""
        lazy = self.lazy
        if lazy is not None:
            fn, a, b, r, size, cf = lazy
            self.flags = (self.flags & ~self.lazy_writes) | fn(a, b, r, size, cf)
            self.lazy = None
            self.lazy_writes = 0
        return self.flags

    def set_eflags(self, value: int) -> None:
        self.lazy, self.lazy_writes = None, 0
        self.flags = (value & (alu.STATUS | alu.DF)) | EFLAGS_FIXED

    def carry(self) -> int:
        return self.eflags() & alu.CF

    # ---- x87 ----------------------------------------------------------------------------
    def fpu_reset(self) -> None:
        """FNINIT: CW 0x037F, SW 0, all tags empty (Intel SDM Vol. 2, FINIT/FNINIT)."""
        self.cw, self.sw, self.top = FNINIT_CW, 0, 0
        self.tags[:] = [TAG_EMPTY] * 8

    def status_word(self) -> int:
        return (self.sw & ~0x3800) | (self.top << 11)

    def physical(self, i: int) -> int:
        """Physical register i as an 80-bit value."""
        return (self.sexp[i] << 64) | self.mant[i]

    def st(self, j: int) -> int:
        return self.physical((self.top + j) & 7)

    def tag_word(self) -> int:
        return sum(t << (2 * i) for i, t in enumerate(self.tags))

    def environment(self) -> list[int]:
        """The 28-byte FNSTENV image in the 32-bit protected-mode format, as 7 dwords.

        CW, SW and the tag word with 0xFFFF in their upper halves (what the host stores in
        the reserved bits), then the instruction pointer, the code selector and opcode, the
        operand pointer and the data selector. pentsim does not record the last x87
        instruction and operand, so those are 0 (the data selector's dword keeps its
        reserved 0xFFFF).
        """
        high = 0xFFFF0000
        return [high | self.cw, high | self.status_word(), high | self.tag_word(), 0, 0, 0,
                high]

    def load_environment(self, words: list[int]) -> None:
        """FLDENV: CW (with FLDCW's fixed bits), SW with TOP, and the tags. A register the
        tag word does not call empty gets the tag of its contents, as the host derives it
        (a Pentium keeps the loaded tag as it is; the two differ only for a tag word that
        misdescribes its registers)."""
        self.cw = (words[0] & 0x1F3F) | 0x0040
        sw = words[1] & 0xFFFF
        self.sw, self.top = sw & ~0x3800, sw >> 11 & 7
        tags = words[2]
        for i in range(8):
            empty = tags >> (2 * i) & 3 == TAG_EMPTY
            self.tags[i] = TAG_EMPTY if empty else tag_of(self.physical(i))

    def set_physical(self, i: int, value: int) -> None:
        self.sexp[i] = value >> 64
        self.mant[i] = value & f80.SIG_MASK
        self.tags[i] = tag_of(value)


def tag_of(value: int) -> int:
    """The x87 tag of an 80-bit value: valid, zero, or special (NaN, infinity, denormal)."""
    exp = (value >> 64) & 0x7FFF
    mant = value & f80.SIG_MASK
    if exp == 0:
        return TAG_ZERO if mant == 0 else TAG_SPECIAL
    if exp == 0x7FFF or not mant >> 63:
        return TAG_SPECIAL
    return TAG_VALID
