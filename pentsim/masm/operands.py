"""From operand expressions to resolved operands, the way MASM reads them.

MASM's operand syntax is an expression language: `sym[esi+4]`, `DWORD PTR _d$[esp]`,
`OFFSET buf + 8` and `[ebx][esi*2]` are all sums of registers, symbols and constants with a
type attached. `Linear` is that sum; `evaluate` builds it and `to_operand` decides what the
operand is (register, immediate, memory or branch target). MASM's implied x87 operands
(`FADD` alone means `FADDP ST(1), ST`) are expanded here too, since they are syntax.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import NamedTuple

from pentsim.isa import mnemonics, registers
from pentsim.isa.registers import Register
from pentsim.masm import ast
from pentsim.masm.errors import MasmError, SourceLoc
from pentsim.masm.program import Imm, Mem, Operand, Reg, Symbol, Target

PTR_SIZES = {
    "byte": 1, "word": 2, "dword": 4, "fword": 6, "qword": 8, "tbyte": 10,
    "real4": 4, "real8": 8, "real10": 10,
}


class Term(NamedTuple):
    """One register of an address and its scale; `scaled` when the listing wrote `*n`
    (even `*1`), which makes it the index, as MASM and keystone read `[ebx*1+8]`."""

    reg: Register
    scale: int = 1
    scaled: bool = False


@dataclass
class Linear:
    """const + sum(reg * scale) [+ a symbol's address], with MASM's type attributes."""

    const: int = 0
    regs: list[Term] = field(default_factory=list)
    symbol: Symbol | None = None
    memory: bool = False
    size: int | None = None
    segment: str | None = None
    register_only: Register | None = None  # a bare register (or ST(i)) as the whole operand
    distance: str | None = None  # SHORT / NEAR PTR / FAR PTR on a jump target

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
                ast.Distance(_, inner) | ast.Offset(inner) | ast.UnOp(_, inner):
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
                    return Linear(regs=[Term(reg)], register_only=reg)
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
        case ast.Distance(distance):
            lin = values[0]
            lin.distance = distance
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
                reg, scale, _ = reg_side.regs[0]
                return Linear(regs=[Term(reg, scale * const_side.const, True)],
                              memory=reg_side.memory)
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
    if lin.distance is not None:
        _check_distance(lin, loc, branch)
    if lin.register_only is not None and not lin.memory:
        return Reg(lin.register_only)
    if branch and lin.symbol is not None and lin.symbol.kind == "code" and not lin.memory \
            and not lin.regs:
        return Target(lin.const & 0xFFFFFFFF, lin.symbol.name, lin.distance)
    if lin.symbol is not None and lin.symbol.kind == "extern":
        raise MasmError(f"{lin.symbol.name} is EXTERN: pentsim runs only what the listing "
                        "defines", loc, "define it in this file or INCLUDE the file that does")
    if lin.memory or (lin.symbol is not None and lin.symbol.kind == "code"):
        return _memory(lin, loc)
    return Imm(_wrap32(lin.const, loc))


def _check_distance(lin: Linear, loc: SourceLoc, branch: bool) -> None:
    """SHORT and NEAR PTR choose a jump's encoding; FAR PTR would leave the flat segment."""
    word = "SHORT" if lin.distance == "short" else f"{lin.distance.upper()} PTR"
    if not branch:
        raise MasmError(f"{word} applies only to a jump or call target", loc)
    if lin.distance == "far":
        raise MasmError("far jumps and calls are not supported in flat user code", loc,
                        "in the flat model every label is near: drop FAR PTR")
    if lin.symbol is None or lin.symbol.kind != "code" or lin.memory or lin.regs:
        raise MasmError(f"{word} needs a code label", loc,
                        "an indirect jump through a register or memory has no distance")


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


def _address_registers(regs: list[Term], loc: SourceLoc):
    """(base, index, scale) of an address, the way MASM assigns them.

    Two registers stay two registers, even the same one twice: `[ebx+ebx]` is base EBX +
    index EBX (8D 04 1B for LEA, 3 bytes), not `[ebx*2]` with a 32-bit displacement. A
    register written with a scale (`*1` included) is the index; of two unscaled ones the
    first is the base, unless it is ESP, which can only be a base. Only a third term of the
    same register is folded into a scale (`[eax+ebx+eax]` is `[ebx+eax*2]`).
    """
    for term in regs:
        if term.reg.kind != "gpr" or term.reg.size != 4:
            raise MasmError(f"{term.reg} cannot be used in an address", loc,
                            "pentsim supports 32-bit addressing: use EAX…EDI")
    terms = list(regs)
    if len(terms) > 2:
        merged: dict[str, Term] = {}
        for term in regs:
            prev = merged.get(term.reg.name)
            merged[term.reg.name] = term if prev is None else \
                Term(term.reg, prev.scale + term.scale, True)
        terms = list(merged.values())
    if len(terms) == 1 and terms[0].scale in (3, 5, 9):  # [ebx*3]: base + index*(n-1)
        reg, scale, _ = terms[0]
        return reg, reg, scale - 1
    if len(terms) > 2:
        raise MasmError("an address can use at most two registers", loc)
    if not terms:
        return None, None, 1
    if len(terms) == 1:
        reg, scale, scaled = terms[0]
        if scale == 1 and not scaled:
            return reg, None, 1
        terms = [Term(None, 1), terms[0]]  # type: ignore[arg-type]
    else:
        # the scaled register (if any) is the index: sort by (scale, written with a scale)
        terms.sort(key=lambda t: (t.scale, t.scaled))
        if not terms[1].scaled and terms[1].reg.name == "esp":
            terms.reverse()  # ESP can only be a base
        if terms[0].scale != 1 or terms[0].scaled and terms[1].scaled:
            raise MasmError("only one register in an address can be scaled", loc)
    (base, _, _), (index, scale, _) = terms[0], terms[1]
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
_FPU_IMAGES = frozenset({"fnstenv", "fstenv", "fldenv", "fnsave", "fsave", "frstor"})
_POPPING_FORM = {"fadd": "faddp", "fsub": "fsubp", "fsubr": "fsubrp", "fmul": "fmulp",
                 "fdiv": "fdivp", "fdivr": "fdivrp"}
_ARITH_X87 = set(_POPPING_FORM) | set(_POPPING_FORM.values())


def expand_implied(mnemonic: str, ops: list, loc: SourceLoc) -> tuple[str, list]:
    """Make MASM's implied operands explicit, so the encoder and interpreter see them.

    `FADD` alone is `FADDP ST(1), ST` (and likewise FSUB, FSUBR, FMUL, FDIV, FDIVR);
    `FADDP` alone is `FADDP ST(1), ST`; `FADD ST(i)` is `FADD ST, ST(i)`; `FXCH`, `FCOM`,
    `FCOMP`, `FUCOM` and `FUCOMP` alone mean ST(1). `IMUL r, imm` is `IMUL r, r, imm`;
    `RET 0` is `RET` (MSVC prints `ret 0` for a plain C3). String instructions: see
    `string_operands`.
    """
    if mnemonic in mnemonics.SIZED_BY_OPERANDS or mnemonic in mnemonics.STRING:
        return string_operands(mnemonic, ops, loc)
    if mnemonic == "xlat":
        return mnemonic, _xlat_operand(ops, loc)
    if mnemonic == "bound" and len(ops) == 2 and isinstance(ops[1], Mem):
        # the operand is a pair of bounds (m32&32): a DWORD variable names the first one
        return mnemonic, [ops[0], replace(ops[1], size=0)]
    if mnemonic in _FPU_IMAGES and len(ops) == 1 and isinstance(ops[0], Mem):
        # a 28- or 108-byte image: whatever the variable's type, it names the first byte
        return mnemonic, [replace(ops[0], size=0)]
    if mnemonic in ("aam", "aad") and not ops:
        return mnemonic, [Imm(10)]  # the decimal base: D4 0A, D5 0A
    if mnemonic == "bswap" and ops and isinstance(ops[0], Reg) and ops[0].reg.size == 2:
        raise MasmError("BSWAP of a 16-bit register is undefined", loc,
                        "BSWAP takes a 32-bit register")
    if not ops:
        if mnemonic in _POPPING_FORM:
            return _POPPING_FORM[mnemonic], [_ST1, _ST]
        if mnemonic in _ARITH_X87:
            return mnemonic, [_ST1, _ST]
        if mnemonic in ("fxch", "fcom", "fcomp", "fucom", "fucomp"):
            return mnemonic, [_ST1]  # the encoder adds ST(0), as iced lists it
    if len(ops) == 1 and mnemonic in _POPPING_FORM and isinstance(ops[0], Reg) \
            and ops[0].reg.kind == "st":
        return mnemonic, [_ST, ops[0]]
    if mnemonic == "imul" and len(ops) == 2 and isinstance(ops[1], Imm):
        return mnemonic, [ops[0], ops[0], ops[1]]
    if mnemonic == "ret" and len(ops) == 1 and isinstance(ops[0], Imm) and ops[0].value == 0:
        return mnemonic, []
    return mnemonic, ops


_XLAT_TABLE = Mem(1, registers.REGISTERS["ebx"])


def _xlat_operand(ops: list, loc: SourceLoc) -> list:
    """XLAT reads the byte at [EBX + AL]; MASM's operand (`XLAT BYTE PTR [EBX]`) only names
    the table. pentsim keeps [EBX] as the operand, so the reader sees a byte load at EBX."""
    if ops and not (len(ops) == 1 and isinstance(ops[0], Mem) and ops[0].base == _XLAT_TABLE.base
                    and ops[0].index is None and not ops[0].disp and ops[0].size in (0, 1)
                    and ops[0].segment is None):
        raise MasmError("XLAT's table is at [EBX]", loc, "write XLAT, XLATB or "
                        "XLAT BYTE PTR [EBX]")
    return [_XLAT_TABLE]


# ---- string instructions --------------------------------------------------------------

_ESI, _EDI = registers.REGISTERS["esi"], registers.REGISTERS["edi"]
# The memory operands of each string instruction, in MASM's operand order: which register
# addresses each, and the segment it may be written with (the default, so no prefix).
STRING_OPERANDS = {
    "movs": ((_EDI, "es"), (_ESI, "ds")), "cmps": ((_ESI, "ds"), (_EDI, "es")),
    "lods": ((_ESI, "ds"),), "stos": ((_EDI, "es"),), "scas": ((_EDI, "es"),),
}
_SUFFIX = {1: "b", 2: "w", 4: "d"}


def string_operands(mnemonic: str, ops: list, loc: SourceLoc) -> tuple[str, list]:
    """A string instruction as its sized mnemonic and its memory operands.

    MASM writes them either sized with no operands (`MOVSD`, `LODSB`) or generic with
    operands that give the size (`MOVS DWORD PTR [EDI], DWORD PTR [ESI]`, `LODS BYTE PTR
    [ESI]`); both become the sized mnemonic with the operands made explicit, so the
    interpreter and the timing model see the memory the instruction touches: MOVSD is
    `movsd` with (dword [EDI], dword [ESI]). The registers are fixed by the instruction, so
    an operand must be exactly [ESI] or [EDI] (ES: on [EDI] and DS: on [ESI] are the
    defaults and may be written); another segment is not supported in flat code.
    """
    if mnemonic in mnemonics.STRING:
        if ops:
            raise MasmError(f"{mnemonic.upper()} takes no operands", loc,
                            f"{mnemonic[:-1].upper()} takes them: "
                            f"{mnemonic[:-1].upper()} {_string_usage(mnemonic[:-1])}")
        op, size = mnemonic[:-1], {"b": 1, "w": 2, "d": 4}[mnemonic[-1]]
        return mnemonic, [Mem(size, reg) for reg, _ in STRING_OPERANDS[op]]
    wanted = STRING_OPERANDS[mnemonic]
    usage = f"{mnemonic.upper()} {_string_usage(mnemonic)}"
    if len(ops) != len(wanted):
        raise MasmError(f"{mnemonic.upper()} needs {len(wanted)} operand(s)", loc, usage)
    for op, (reg, segment) in zip(ops, wanted):
        if not isinstance(op, Mem) or op.base != reg or op.index is not None or op.disp \
                or op.symbol is not None or op.segment not in (None, segment):
            raise MasmError(f"{mnemonic.upper()} addresses memory only at "
                            f"{', '.join(f'[{r.name.upper()}]' for r, _ in wanted)}", loc,
                            usage)
    sizes = {op.size for op in ops if op.size}
    if len(sizes) != 1 or not sizes <= set(_SUFFIX):
        raise MasmError(f"{mnemonic.upper()} needs one operand size: BYTE, WORD or DWORD PTR",
                        loc, usage)
    (size,) = sizes
    return mnemonic + _SUFFIX[size], [Mem(size, reg) for reg, _ in wanted]


# LOCK is allowed only on these, and only with a memory destination (Intel SDM Vol. 2,
# "LOCK"); anything else raises #UD on the CPU.
LOCKABLE = frozenset({"add", "adc", "and", "btc", "btr", "bts", "cmpxchg", "cmpxchg8b", "dec",
                      "inc", "neg", "not", "or", "sbb", "sub", "xor", "xadd", "xchg"})
_REPEATS = {"rep": ("movs", "lods", "stos"), "repe": ("cmps", "scas"), "repne": ("cmps", "scas")}


def prefix_for(written: str | None, mnemonic: str, ops: list, loc: SourceLoc) -> str | None:
    """The prefix a listing wrote, checked against the instruction it precedes.

    REP goes with MOVS, LODS and STOS; REPE/REPZ and REPNE/REPNZ with CMPS and SCAS (REP
    before CMPS or SCAS is the same byte, F3h, so it is REPE there, as the CPU reads it).
    LOCK goes with a read-modify-write of memory (`LOCKABLE`).
    """
    if written is None:
        return None
    prefix = mnemonics.PREFIXES[written]
    op = mnemonic[:-1] if mnemonic in mnemonics.STRING else None
    if prefix == "lock":
        if mnemonic in LOCKABLE and ops and isinstance(ops[0], Mem):
            return prefix
        raise MasmError(f"LOCK cannot precede {mnemonic.upper()} with these operands", loc,
                        "LOCK needs a memory destination: ADD, ADC, AND, BTC, BTR, BTS, "
                        "CMPXCHG, CMPXCHG8B, DEC, INC, NEG, NOT, OR, SBB, SUB, XOR, XADD, XCHG")
    if prefix == "rep" and op in _REPEATS["repe"]:
        return "repe"
    if op in _REPEATS[prefix]:
        return prefix
    hint = "REP goes with MOVS, LODS and STOS; REPE and REPNE with CMPS and SCAS"
    raise MasmError(f"{written.upper()} cannot precede {mnemonic.upper()}", loc, hint)


def _string_usage(op: str) -> str:
    return ", ".join(f"DWORD PTR [{reg.name.upper()}]" for reg, _ in STRING_OPERANDS[op])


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
