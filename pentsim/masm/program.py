"""A laid-out program: every instruction with its address, operands, encoding and source.

This is what the assembler hands to the rest of pentsim. Operands are resolved: a `Mem`
knows its base, index, scale, displacement and size; a `Target` is an absolute address. The
interpreter decodes from these once, the timing model reads lengths and prefixes from
`encoding`, and reports print `text` and `loc`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pentsim.isa.registers import Register
from pentsim.masm.errors import SourceLoc

SIZE_NAMES = {1: "byte", 2: "word", 4: "dword", 6: "fword", 8: "qword", 10: "tbyte"}


@dataclass(frozen=True, slots=True)
class Reg:
    reg: Register

    def __str__(self) -> str:
        return str(self.reg)


@dataclass(frozen=True, slots=True)
class Imm:
    value: int  # as written, already reduced to a 32-bit two's complement range

    def __str__(self) -> str:
        return masm_number(self.value)


@dataclass(frozen=True, slots=True)
class Mem:
    """A memory operand: segment:[base + index*scale + disp], `size` bytes.

    When the displacement came from a data symbol, `symbol` names it and `addend` is the
    rest of the displacement, so the operand prints as the listing wrote it (`low_z`,
    `sym[esi+4]`) rather than as a bare address.
    """

    size: int
    base: Register | None = None
    index: Register | None = None
    scale: int = 1
    disp: int = 0  # unsigned 32-bit
    segment: str | None = None  # an explicit override that differs from the default
    symbol: str | None = None
    addend: int = 0

    def __str__(self) -> str:
        regs = [r.name for r in (self.base,) if r is not None]
        if self.index is not None:
            scaled = self.scale != 1 or self.base is None  # [ebx*1]: an index, not a base
            regs.append(self.index.name + (f"*{self.scale}" if scaled else ""))
        inner = "+".join(regs)
        if self.symbol is not None:
            if inner:
                where = f"{self.symbol}[{inner}{self.addend:+d}]" if self.addend else \
                    f"{self.symbol}[{inner}]"
            else:
                where = f"{self.symbol}{self.addend:+d}" if self.addend else self.symbol
        elif inner:
            disp = _signed32(self.disp)
            where = f"[{inner}{disp:+d}]" if disp else f"[{inner}]"
        else:
            where = f"[{masm_number(self.disp)}]"
        prefix = f"{self.segment}:" if self.segment else ""
        # LEA has no size, and an FNSTENV/FNSAVE image (28, 108 bytes) no MASM size name
        name = SIZE_NAMES.get(self.size)
        ptr = f"{name} ptr " if name else ""
        return f"{ptr}{prefix}{where}"


def masm_number(value: int) -> str:
    """A number as MASM writes it: decimal when small, else hex with a leading digit."""
    if -4096 < value < 4096:
        return str(value)
    digits = f"{abs(value):X}"
    return ("-" if value < 0 else "") + ("0" if digits[0] in "ABCDEF" else "") + digits + "h"


def _signed32(value: int) -> int:
    return value - (1 << 32) if value & 0x80000000 else value


@dataclass(frozen=True, slots=True)
class Target:
    """A branch or call destination.

    `distance` is what the listing forced: 'short' (SHORT: the rel8 form, an error if the
    target is out of reach) or 'near' (NEAR PTR: the rel32 form); None lets the assembler
    take the shortest form that reaches, as MASM does.
    """

    address: int
    symbol: str
    distance: str | None = None

    def __str__(self) -> str:
        if self.distance == "short":
            return f"short {self.symbol}"
        if self.distance == "near":
            return f"near ptr {self.symbol}"
        return self.symbol


Operand = Reg | Imm | Mem | Target


@dataclass(frozen=True, slots=True)
class Instr:
    """One laid-out instruction.

    `mnemonic` is the canonical name (JZ becomes JE); `written` is the name in the source.
    `text` is the normalised form printed by `pentsim parse`, which assembles back to the
    same bytes. `rep` is the repeat prefix the instruction carries ('rep', 'repe' or
    'repne'; F3h/F2h is also the first byte of `encoding`), `lock` the LOCK prefix (F0h).
    `from_data` marks an instruction the CPU decodes from bytes the listing wrote as data
    (or ALIGN padding) in a code segment; its `loc` is that data's line.
    """

    index: int
    address: int
    mnemonic: str
    written: str
    operands: tuple[Operand, ...]
    encoding: bytes
    loc: SourceLoc
    text: str
    proc: str | None = None
    regions: tuple[str, ...] = ()
    rep: str | None = None
    lock: bool = False
    from_data: bool = False  # decoded from DB/DW/… bytes or ALIGN padding in code

    @property
    def length(self) -> int:
        return len(self.encoding)

    @property
    def next_address(self) -> int:
        return self.address + len(self.encoding)


@dataclass(frozen=True, slots=True)
class Symbol:
    """A name with a value: a code label, a data variable, an equate or an external."""

    name: str
    kind: str  # 'code', 'data', 'equate', 'extern'
    value: int  # address for code/data, value for equates
    size: int = 0  # element size in bytes for data ('DD' -> 4), 0 otherwise
    length: int = 0  # bytes the definition occupies (data only)
    segment: str | None = None
    loc: SourceLoc | None = None


@dataclass(slots=True)
class SegmentImage:
    """The bytes of one segment at its base address, as the loader maps them."""

    name: str
    base: int
    data: bytearray
    is_code: bool

    @property
    def end(self) -> int:
        return self.base + len(self.data)


@dataclass(frozen=True, slots=True)
class DataItem:
    """One data definition line as laid out, for listings."""

    address: int
    name: str | None
    kind: str
    data: bytes
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Proc:
    name: str
    start: int
    end: int  # address just past the last instruction
    loc: SourceLoc


@dataclass
class Program:
    """The result of assembling one listing and everything it INCLUDEs."""

    path: str
    instructions: list[Instr]
    segments: list[SegmentImage]
    symbols: dict[str, Symbol]
    procs: dict[str, Proc]
    data_items: list[DataItem]
    entry: str | None = None
    files: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)  # `file:line:col: text` for the user

    def run(self, entry: str | None = None, **options):
        """Run `entry` once from a fresh machine; see `pentsim.exec.run` for the options."""
        from pentsim.exec.run import run  # the front end does not depend on the interpreter

        return run(self, entry, **options)

    def report(self, entry: str | None = None, **options):
        """Time one call and keep its report (text, JSON, HTML; shown inline in Jupyter);
        see `pentsim.report.report.timed_report` for the options."""
        from pentsim.report.report import timed_report  # the front end does not time code

        return timed_report(self, entry, **options)

    def at(self, address: int) -> Instr | None:
        """The instruction that starts at `address`, if any."""
        return self._by_address().get(address)

    def _by_address(self) -> dict[int, Instr]:
        cached = getattr(self, "_addr_cache", None)
        if cached is None:
            cached = {i.address: i for i in self.instructions}
            self._addr_cache = cached
        return cached

    def nearest_symbol(self, address: int) -> str:
        """`name+0x10` for the closest code or data symbol at or below `address`."""
        best: Symbol | None = None
        for s in self.symbols.values():
            if s.kind in ("code", "data") and s.value <= address:
                if best is None or s.value > best.value:
                    best = s
        if best is None:
            return hex(address)
        off = address - best.value
        return best.name if off == 0 else f"{best.name}+{off:#x}"
