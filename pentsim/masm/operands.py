"""From operand expressions to resolved operands, the way MASM reads them.

MASM's operand syntax is an expression language: `sym[esi+4]`, `DWORD PTR _d$[esp]`,
`OFFSET buf + 8` and `[ebx][esi*2]` are all sums of registers, symbols and constants with a
type attached. `Linear` is that sum; `evaluate` builds it and `to_operand` decides what the
operand is (register, immediate, memory or branch target). MASM's implied x87 operands
(`FADD` alone means `FADDP ST(1), ST`) are expanded here too, since they are syntax.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from pentsim.isa import registers
from pentsim.isa.registers import Register
from pentsim.masm import ast
from pentsim.masm.errors import MasmError, SourceLoc
from pentsim.masm.program import Imm, Mem, Operand, Reg, Symbol, Target

PTR_SIZES = {
    "byte": 1, "word": 2, "dword": 4, "fword": 6, "qword": 8, "tbyte": 10,
    "real4": 4, "real8": 8, "real10": 10,
}


@dataclass
class Linear:
    """const + sum(reg * scale) [+ a symbol's address], with MASM's type attributes."""

    const: int = 0
    regs: list[tuple[Register, int]] = field(default_factory=list)
    symbol: Symbol | None = None
    memory: bool = False
    size: int | None = None
    segment: str | None = None
    register_only: Register | None = None  # a bare register (or ST(i)) as the whole operand

    def is_constant(self) -> bool:
        return not self.regs and self.symbol is None and not self.memory and \
            self.register_only is None


@dataclass(frozen=True)
class Scope:
    """What names mean at one point of the listing, for `evaluate`."""

    lookup: Callable[[str, SourceLoc], Symbol | int]  # a Symbol, or an equate's value
    here: int  # the value of `$`


def evaluate(expr: ast.Expr, scope: Scope, loc: SourceLoc) -> Linear:
    """The Linear form of `expr`; errors name what is wrong and where.

    The tree is walked with an explicit stack, children before their parent, because a
    listing may nest an expression far deeper than Python recurses (`1+1+…` with thousands
    of terms, hundreds of unary minus signs): each node is combined from its operands'
    values by `_combine`.
    """
    todo: list[tuple[ast.Expr, bool]] = [(expr, False)]
    done: list[Linear] = []
    while todo:
        node, operands_done = todo.pop()
        operands = _operands(node)
        if operands and not operands_done:
            todo.append((node, True))
            todo.extend((o, False) for o in reversed(operands))
            continue
        values = done[len(done) - len(operands):]
        del done[len(done) - len(operands):]
        done.append(_combine(node, values, scope, loc))
    return done[0]


def _operands(node: ast.Expr) -> tuple[ast.Expr, ...]:
    """The sub-expressions `_combine` needs the values of, in order."""
    match node:
        case ast.Bracket(inner) | ast.Ptr(_, inner) | ast.SegOverride(_, inner) | \
                ast.Offset(inner) | ast.UnOp(_, inner):
            return (inner,)
        case ast.Index(left, right) | ast.BinOp(_, left, right):
            return (left, right)
    return ()


def _combine(expr: ast.Expr, values: list[Linear], scope: Scope, loc: SourceLoc) -> Linear:
    """The Linear of one node, given the Linears of its `_operands`."""
    match expr:
        case ast.Num(value):
            return Linear(const=value)
        case ast.Str(text):
            return Linear(const=_char_constant(text, loc))
        case ast.Here():
            return Linear(const=scope.here)
        case ast.StReg(index):
            return Linear(register_only=registers.st(index))
        case ast.Name(name, name_loc):
            reg = registers.lookup(name)
            if reg is not None:
                if reg.kind == "gpr" and reg.size == 4:
                    return Linear(regs=[(reg, 1)], register_only=reg)
                return Linear(register_only=reg)
            found = scope.lookup(name, name_loc)
            if isinstance(found, int):
                return Linear(const=found)
            return Linear(const=found.value, symbol=found, memory=found.kind == "data",
                          size=found.size or None)
        case ast.Bracket():
            lin = _as_address(values[0], loc)
            lin.memory = True
            return lin
        case ast.Index():
            lin = _add(values[0], _as_address(values[1], loc), loc)
            lin.memory = True
            return lin
        case ast.Ptr(size):
            lin = values[0]
            if lin.register_only is not None and not lin.regs:
                raise MasmError(f"{size.upper()} PTR cannot apply to a register", loc)
            lin.memory, lin.size = True, PTR_SIZES[size]
            lin.register_only = None
            return lin
        case ast.SegOverride(segment):
            if segment not in registers.SEGMENT_REGS:
                raise MasmError(f"{segment!r} is not a segment register", loc,
                                "segment overrides are CS:, DS:, ES:, FS:, GS: or SS:")
            lin = values[0]
            lin.memory, lin.segment, lin.register_only = True, segment, None
            return lin
        case ast.Offset():
            lin = values[0]
            if lin.regs or lin.register_only is not None:
                raise MasmError("OFFSET needs a symbol, not a register", loc)
            return Linear(const=lin.const)
        case ast.UnOp(op):
            value = _constant(values[0], op, loc)
            return Linear(const={"-": -value, "+": value, "not": ~value & 0xFFFFFFFF}[op])
        case ast.BinOp(op):
            return _binop(op, values[0], values[1], loc)
        case ast.Real(text):
            raise MasmError(f"real number {text} is only allowed in data definitions", loc)
        case ast.Undefined():
            raise MasmError("'?' is only allowed in data definitions", loc)
    raise MasmError(f"cannot use {expr!r} here", loc)


def constant(expr: ast.Expr, scope: Scope, loc: SourceLoc, what: str = "value") -> int:
    """Evaluate `expr`, which must be a number (an equate, ALIGN, DUP count …)."""
    lin = evaluate(expr, scope, loc)
    if lin.regs or lin.register_only is not None or lin.memory:
        raise MasmError(f"the {what} must be a constant", loc)
    return lin.const


def _char_constant(text: str, loc: SourceLoc) -> int:
    if not 1 <= len(text) <= 4:
        raise MasmError(f"character constant '{text}' must hold 1 to 4 characters", loc)
    return int.from_bytes(text.encode("latin-1"), "big")


def _as_address(lin: Linear, loc: SourceLoc) -> Linear:
    """Inside brackets a bare register is an address term, not a register operand."""
    if lin.register_only is not None and not lin.regs:
        raise MasmError(f"{lin.register_only} cannot be used as an address", loc,
                        "addresses use 32-bit registers such as ESI or EBX")
    lin.register_only = None
    return lin


def _constant(lin: Linear, op: str, loc: SourceLoc) -> int:
    if not lin.is_constant() and not (lin.symbol is not None and not lin.regs):
        raise MasmError(f"operator {op.upper()} needs constant operands", loc)
    return lin.const


def _add(a: Linear, b: Linear, loc: SourceLoc, sign: int = 1) -> Linear:
    for lin in (a, b):
        if lin.register_only is not None and not lin.regs:
            raise MasmError(f"{lin.register_only} cannot be part of an address", loc)
    if sign < 0 and b.regs:
        raise MasmError("a register cannot be subtracted in an address", loc)
    if sign < 0 and b.symbol is not None:
        # `$ - start`, `b - a`: the distance between two addresses is a plain number.
        return Linear(const=a.const - b.const, regs=a.regs)
    if a.symbol is not None and b.symbol is not None:
        raise MasmError("an address can contain only one symbol", loc)
    return Linear(
        const=a.const + sign * b.const, regs=a.regs + b.regs, symbol=a.symbol or b.symbol,
        memory=a.memory or b.memory, size=a.size or b.size, segment=a.segment or b.segment,
    )


def _binop(op: str, a: Linear, b: Linear, loc: SourceLoc) -> Linear:
    if op in "+-":
        return _add(a, b, loc, 1 if op == "+" else -1)
    if op == "*":
        for reg_side, const_side in ((a, b), (b, a)):
            if reg_side.regs and const_side.is_constant() and len(reg_side.regs) == 1 \
                    and reg_side.const == 0 and reg_side.symbol is None:
                reg, scale = reg_side.regs[0]
                return Linear(regs=[(reg, scale * const_side.const)], memory=reg_side.memory)
    x, y = _constant(a, op, loc), _constant(b, op, loc)
    if op in ("/", "mod") and y == 0:
        raise MasmError("division by zero in a constant expression", loc)
    if op in ("shl", "shr") and not 0 <= y < 64:
        raise MasmError(f"shift count {y} is out of range 0..63", loc)
    value = {
        "*": lambda: x * y, "/": lambda: int(x / y), "mod": lambda: x % y,
        "shl": lambda: x << y, "shr": lambda: x >> y, "and": lambda: x & y,
        "or": lambda: x | y, "xor": lambda: x ^ y,
    }[op]()
    return Linear(const=value)


def to_operand(lin: Linear, loc: SourceLoc, branch: bool) -> Operand | Mem:
    """Decide what kind of operand a Linear is. Memory may still lack a size (size 0)."""
    if lin.register_only is not None and not lin.memory:
        return Reg(lin.register_only)
    if branch and lin.symbol is not None and lin.symbol.kind == "code" and not lin.memory \
            and not lin.regs:
        return Target(lin.const & 0xFFFFFFFF, lin.symbol.name)
    if lin.symbol is not None and lin.symbol.kind == "extern":
        raise MasmError(f"{lin.symbol.name} is EXTERN: pentsim runs only what the listing "
                        "defines", loc, "define it in this file or INCLUDE the file that does")
    if lin.memory or (lin.symbol is not None and lin.symbol.kind == "code"):
        return _memory(lin, loc)
    return Imm(_wrap32(lin.const, loc))


def _memory(lin: Linear, loc: SourceLoc) -> Mem:
    base, index, scale = _address_registers(lin.regs, loc)
    disp = lin.const & 0xFFFFFFFF
    segment = lin.segment
    default = "ss" if base is not None and base.name in ("esp", "ebp") else "ds"
    if segment == default:
        segment = None  # MASM emits no prefix for the default segment
    symbol = lin.symbol.name if lin.symbol is not None and lin.symbol.kind != "equate" else None
    addend = lin.const - lin.symbol.value if symbol is not None else 0
    return Mem(lin.size or 0, base, index, scale, disp, segment, symbol, addend)


def _address_registers(regs: list[tuple[Register, int]], loc: SourceLoc):
    for reg, _ in regs:
        if reg.kind != "gpr" or reg.size != 4:
            raise MasmError(f"{reg} cannot be used in an address", loc,
                            "pentsim supports 32-bit addressing: use EAX…EDI")
    merged: dict[str, tuple[Register, int]] = {}
    for reg, scale in regs:
        prev = merged.get(reg.name)
        merged[reg.name] = (reg, scale + (prev[1] if prev else 0))
    terms = list(merged.values())
    if len(terms) == 1 and terms[0][1] in (3, 5, 9):  # [ebx+ebx*2]: base + index*(n-1)
        reg, scale = terms[0]
        return reg, reg, scale - 1
    if len(terms) > 2:
        raise MasmError("an address can use at most two registers", loc)
    if not terms:
        return None, None, 1
    if len(terms) == 1:
        reg, scale = terms[0]
        if scale == 1:
            return reg, None, 1
        terms = [(None, 1), (reg, scale)]
    else:
        terms.sort(key=lambda t: t[1])  # the scaled register (if any) is the index
        if terms[1][1] == 1 and terms[1][0].name == "esp":
            terms.reverse()  # ESP can only be a base
        if terms[0][1] != 1:
            raise MasmError("only one register in an address can be scaled", loc)
    (base, _), (index, scale) = terms[0], terms[1]
    if scale not in (1, 2, 4, 8):
        raise MasmError(f"scale {scale} is not 1, 2, 4 or 8", loc)
    if index is not None and index.name == "esp":
        raise MasmError("ESP cannot be an index register", loc)
    return base, index, scale


def _wrap32(value: int, loc: SourceLoc) -> int:
    if not -(1 << 31) <= value < (1 << 32):
        raise MasmError(f"constant {value} does not fit in 32 bits", loc)
    return value


# ---- MASM's implied operands ---------------------------------------------------------

_ST, _ST1 = Reg(registers.st(0)), Reg(registers.st(1))
_POPPING_FORM = {"fadd": "faddp", "fsub": "fsubp", "fsubr": "fsubrp", "fmul": "fmulp",
                 "fdiv": "fdivp", "fdivr": "fdivrp"}
_ARITH_X87 = set(_POPPING_FORM) | set(_POPPING_FORM.values())


def expand_implied(mnemonic: str, ops: list) -> tuple[str, list]:
    """Make MASM's implied operands explicit, so the encoder and interpreter see them.

    `FADD` alone is `FADDP ST(1), ST` (and likewise FSUB, FSUBR, FMUL, FDIV, FDIVR);
    `FADDP` alone is `FADDP ST(1), ST`; `FADD ST(i)` is `FADD ST, ST(i)`; `FXCH`, `FCOM`
    and `FCOMP` alone mean ST(1). `IMUL r, imm` is `IMUL r, r, imm`; `RET 0` is `RET`
    (MSVC prints `ret 0` for a plain C3).
    """
    if not ops:
        if mnemonic in _POPPING_FORM:
            return _POPPING_FORM[mnemonic], [_ST1, _ST]
        if mnemonic in _ARITH_X87:
            return mnemonic, [_ST1, _ST]
        if mnemonic in ("fxch", "fcom", "fcomp"):
            return mnemonic, [_ST1]  # the encoder adds ST(0), as iced lists it
    if len(ops) == 1 and mnemonic in _POPPING_FORM and isinstance(ops[0], Reg) \
            and ops[0].reg.kind == "st":
        return mnemonic, [_ST, ops[0]]
    if mnemonic == "imul" and len(ops) == 2 and isinstance(ops[1], Imm):
        return mnemonic, [ops[0], ops[0], ops[1]]
    if mnemonic == "ret" and len(ops) == 1 and isinstance(ops[0], Imm) and ops[0].value == 0:
        return mnemonic, []
    return mnemonic, ops


# ---- data initialisers ---------------------------------------------------------------

# (exponent bits, fraction bits after the leading 1, leading 1 stored explicitly)
REAL_FORMATS = {4: (8, 23, False), 8: (11, 52, False), 10: (15, 63, True)}


def real_bytes(text: str, size: int, loc: SourceLoc) -> bytes:
    """Round the decimal `text` once, to nearest even, into an IEEE real of `size` bytes."""
    from fractions import Fraction

    if size not in REAL_FORMATS:
        raise MasmError(f"a real number needs DD, DQ or DT (REAL4/8/10), not {size} bytes", loc)
    exp_bits, frac_bits, explicit = REAL_FORMATS[size]
    value = Fraction(text)
    sign = 1 if text.lstrip().startswith("-") else 0
    value = abs(value)
    bias = (1 << (exp_bits - 1)) - 1
    if value == 0:
        bits = 0
    else:
        exp = value.numerator.bit_length() - value.denominator.bit_length()
        while Fraction(2) ** exp > value:
            exp -= 1
        while Fraction(2) ** (exp + 1) <= value:
            exp += 1
        exp = max(exp, 1 - bias)  # denormals keep the minimum exponent
        scaled = value / Fraction(2) ** exp * (1 << frac_bits)
        mant = round(scaled)  # Fraction rounds half to even
        if mant >> (frac_bits + 1):
            mant >>= 1
            exp += 1
        if exp + bias >= (1 << exp_bits) - 1:
            raise MasmError(f"real number {text} is too large for {size} bytes", loc)
        biased = exp + bias if mant >> frac_bits else 0
        if not explicit:
            mant &= (1 << frac_bits) - 1
        bits = (biased << (frac_bits + (1 if explicit else 0))) | mant
    bits |= sign << (8 * size - 1)
    return bits.to_bytes(size, "little")


def int_bytes(value: int, size: int, loc: SourceLoc) -> bytes:
    """`value` as `size` little-endian bytes; values that do not fit are an error."""
    if not -(1 << (8 * size - 1)) <= value < (1 << (8 * size)):
        raise MasmError(f"value {value} does not fit in {size} byte(s)", loc)
    return (value & ((1 << (8 * size)) - 1)).to_bytes(size, "little")
