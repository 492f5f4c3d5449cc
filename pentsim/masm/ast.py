"""The syntax tree of a MASM listing: what each line says, before any address is known.

Expressions stay symbolic here (a `Name` may turn out to be a register, a label, a data
variable or an equate); `masm/layout.py` resolves them. Every statement carries the
`SourceLoc` of its first token so that any later error can point at it.
"""

from __future__ import annotations

from dataclasses import dataclass

from pentsim.masm.errors import SourceLoc

# ---- expressions ------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Num:
    value: int


@dataclass(frozen=True, slots=True)
class Real:
    """A real-number literal, kept as text so REAL4/8/10 can each round it exactly once."""

    text: str


@dataclass(frozen=True, slots=True)
class Str:
    """A quoted string: a character constant in an expression, a byte string in DB."""

    text: str


@dataclass(frozen=True, slots=True)
class Name:
    name: str
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class StReg:
    """ST(i) written with its index."""

    index: int


@dataclass(frozen=True, slots=True)
class Here:
    """`$`, the location counter."""


@dataclass(frozen=True, slots=True)
class Undefined:
    """`?` in a data initialiser."""


@dataclass(frozen=True, slots=True)
class BinOp:
    op: str  # '+', '-', '*', '/', 'mod', 'shl', 'shr', 'and', 'or', 'xor'
    left: Expr
    right: Expr


@dataclass(frozen=True, slots=True)
class UnOp:
    op: str  # '-', '+', 'not'
    operand: Expr


@dataclass(frozen=True, slots=True)
class Offset:
    operand: Expr


@dataclass(frozen=True, slots=True)
class Bracket:
    """`[expr]`: the expression is an address."""

    inner: Expr


@dataclass(frozen=True, slots=True)
class Index:
    """`base[inner]`, MASM's other spelling of `base + [inner]` (e.g. `_d$[esp]`)."""

    base: Expr
    inner: Expr


@dataclass(frozen=True, slots=True)
class Ptr:
    """`DWORD PTR x`: x is memory of that size."""

    size: str  # 'byte', 'word', 'dword', 'fword', 'qword', 'tbyte', 'real4', 'real8', 'real10'
    operand: Expr


@dataclass(frozen=True, slots=True)
class SegOverride:
    segment: str
    operand: Expr


@dataclass(frozen=True, slots=True)
class Distance:
    """`SHORT label`, `NEAR PTR label`, `FAR PTR label`: how far a jump reaches."""

    distance: str  # 'short', 'near', 'far'
    operand: Expr


Expr = (
    Num | Real | Str | Name | StReg | Here | Undefined | BinOp | UnOp | Offset | Bracket
    | Index | Ptr | SegOverride | Distance
)

# ---- statements -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Label:
    name: str
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Instruction:
    mnemonic: str  # as written, lower case
    operands: tuple[Expr, ...]
    loc: SourceLoc
    comment: str = ""
    prefix: str | None = None  # 'rep', 'repe', 'repz', 'repne', 'repnz' or 'lock', lower case


@dataclass(frozen=True, slots=True)
class Dup:
    count: Expr
    items: tuple[Expr | Dup, ...]


@dataclass(frozen=True, slots=True)
class DataDef:
    name: str | None
    kind: str  # 'db', 'dw', 'dd', 'df', 'dq', 'dt', 'byte', 'real4', …
    items: tuple[Expr | Dup, ...]
    loc: SourceLoc
    comment: str = ""


@dataclass(frozen=True, slots=True)
class Assign:
    """`name = expr` (redefinable) or `name EQU expr` (fixed)."""

    name: str
    expr: Expr
    fixed: bool
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Proc:
    name: str
    attrs: tuple[str, ...]
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Endp:
    name: str
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Segment:
    name: str
    attrs: tuple[str, ...]
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Ends:
    name: str
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class LabelDirective:
    """`name LABEL NEAR` / `name LABEL DWORD`."""

    name: str
    type: str
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class DotDirective:
    """`.586`, `.MMX`, `.MODEL FLAT`, `.DATA`, `.CODE` …"""

    name: str  # lower case, with the dot
    args: tuple[str, ...]
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Public:
    names: tuple[str, ...]
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Extern:
    names: tuple[tuple[str, str], ...]  # (name, type or '')
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Align:
    expr: Expr
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class Include:
    filename: str
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class End:
    entry: str | None
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class RegionBegin:
    """`; PMMX-BEGIN name`: the start of a region the cycle report totals separately."""

    name: str
    loc: SourceLoc


@dataclass(frozen=True, slots=True)
class RegionEnd:
    loc: SourceLoc


Statement = (
    Label | Instruction | DataDef | Assign | Proc | Endp | Segment | Ends | LabelDirective
    | DotDirective | Public | Extern | Align | Include | End | RegionBegin | RegionEnd
)
