"""Real x86 encodings for laid-out instructions, from the iced-x86 encoder.

The timing model needs true lengths and prefixes (decode, code cache and pairing rules
depend on them), so every instruction is encoded with iced-x86 rather than estimated. We
pick the encoding by matching our operands against every iced `Code` of the mnemonic that
is valid in 32-bit mode, and take the shortest that encodes, as MASM does (short jumps, sign-
extended imm8, the accumulator forms). Among equal lengths the first iced Code wins, so the
choice is deterministic. An operand size that no register or PTR fixes and that more than
one form would accept (`MOV [ESI], 1`) is an error, as in MASM.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cache

import iced_x86 as iced
from iced_x86 import OpCodeOperandKind as K

from pentsim.isa.mnemonics import STRING
from pentsim.isa.registers import st
from pentsim.masm.errors import MasmError, SourceLoc
from pentsim.masm.program import SIZE_NAMES, Imm, Mem, Operand, Reg, Target

# iced names a few of our canonical mnemonics differently.
_ICED_MNEMONIC = {"fwait": "WAIT", "ret": "RET"}

_REG_KINDS = {
    K.R32_REG: ("gpr", 4), K.R32_RM: ("gpr", 4), K.R32_OPCODE: ("gpr", 4),
    K.R32_OR_MEM: ("gpr", 4),
    K.R16_REG: ("gpr", 2), K.R16_RM: ("gpr", 2), K.R16_OPCODE: ("gpr", 2),
    K.R16_OR_MEM: ("gpr", 2),
    K.R8_REG: ("gpr", 1), K.R8_OPCODE: ("gpr", 1), K.R8_OR_MEM: ("gpr", 1),
    K.MM_REG: ("mmx", 8), K.MM_RM: ("mmx", 8), K.MM_OR_MEM: ("mmx", 8),
    K.STI_OPCODE: ("st", 10),
}
_FIXED_REGS = {K.AL: "al", K.AX: "ax", K.EAX: "eax", K.CL: "cl", K.DX: "dx", K.ST0: "st0"}
_RM_KINDS = {K.R32_OR_MEM, K.R16_OR_MEM, K.R8_OR_MEM, K.MM_OR_MEM}  # a register or memory
_MEM_KINDS = {K.MEM, K.MEM_OFFS}
_BRANCH_KINDS = {K.BR32_1, K.BR32_4}


# FNSTENV/FLDENV/FNSAVE/FRSTOR in the 16-bit formats (14 and 94 bytes, a 66h prefix): a
# listing in a 32-bit segment means the 32-bit ones (28 and 108 bytes), as MASM assembles it.
_FPU_16BIT_IMAGES = frozenset({iced.MemorySize.FPU_ENV14, iced.MemorySize.FPU_STATE94})


@dataclass(frozen=True)
class Form:
    """One iced encoding of a mnemonic: its Code, operand kinds and memory operand size."""

    code: int
    kinds: tuple[int, ...]
    mem_size: int  # bytes; 0 when the form has no memory operand or ignores its size


def forms(mnemonic: str) -> tuple[Form, ...]:
    """Every 32-bit-mode encoding iced knows for `mnemonic`, in iced's Code order."""
    target = getattr(iced.Mnemonic, _ICED_MNEMONIC.get(mnemonic, mnemonic.upper()), None)
    return _index().get(target, ())


@cache
def _index() -> dict[int, tuple[Form, ...]]:
    """All legacy-encoded, 32-bit-mode iced Codes grouped by mnemonic (built once)."""
    # CMPXCHG486_*: the 486 A-step's CMPXCHG opcodes (0F A6/A7), invalid on a Pentium
    codes = sorted(v for k, v in vars(iced.Code).items()
                   if not k.startswith("_") and isinstance(v, int) and "486" not in k)
    table: dict[int, list[Form]] = {}
    for code in codes:
        if code == iced.Code.INVALID:
            continue
        info = iced.OpCodeInfo(code)
        if not info.mode32 or info.address_size == 16 or \
                info.encoding != iced.EncodingKind.LEGACY or not info.is_instruction:
            continue
        if info.memory_size in _FPU_16BIT_IMAGES:
            continue
        kinds = tuple(info.op_kind(i) for i in range(info.op_count))
        size = iced.MemorySizeInfo(info.memory_size).size if info.memory_size else 0
        table.setdefault(info.mnemonic, []).append(Form(code, kinds, size))
    return {m: tuple(f) for m, f in table.items()}


def _accepts(kind: int, op: Operand, form: Form) -> bool:
    if isinstance(op, Reg):
        if kind in _FIXED_REGS:
            return op.reg.name == _FIXED_REGS[kind]
        want = _REG_KINDS.get(kind)
        return want is not None and (op.reg.kind, op.reg.size) == want
    if isinstance(op, Mem):
        if kind == K.MEM_OFFS and (op.base or op.index or op.segment):
            return False
        if kind not in _MEM_KINDS and kind not in _RM_KINDS:
            return False
        return not op.size or not form.mem_size or op.size == form.mem_size
    if isinstance(op, Imm):
        return _imm_fits(kind, op.value, form)
    if isinstance(op, Target):
        if op.distance == "short":
            return kind == K.BR32_1
        if op.distance == "near":
            return kind == K.BR32_4
        return kind in _BRANCH_KINDS
    return False


def _imm_fits(kind: int, value: int, form: Form) -> bool:
    if kind == K.IMM8_CONST_1:
        return value == 1
    if kind == K.IMM8:
        return -128 <= value <= 255
    if kind == K.IMM16:
        return -(1 << 15) <= value < (1 << 16)
    if kind == K.IMM32:
        return -(1 << 31) <= value < (1 << 32)
    if kind in (K.IMM8SEX16, K.IMM8SEX32):
        bits = 16 if kind == K.IMM8SEX16 else 32
        v = value & ((1 << bits) - 1)
        signed = v - (1 << bits) if v >> (bits - 1) else v
        return -128 <= signed <= 127 and (bits == 32 or -(1 << 15) <= value < (1 << 16))
    return False


def candidates(mnemonic: str, ops: tuple[Operand, ...]) -> list[Form]:
    """The forms of `mnemonic` that accept these operands."""
    return [f for f in forms(mnemonic) if _matches(f, ops)]


def accepted(mnemonic: str, ops: tuple[Operand, ...]) -> bool:
    """Some form of `mnemonic` accepts these operands (`candidates`, stopping at the first)."""
    return any(_matches(f, ops) for f in forms(mnemonic))


def _matches(form: Form, ops: tuple[Operand, ...]) -> bool:
    ops = _with_implicit_st0(form, ops)
    return len(form.kinds) == len(ops) and all(_accepts(k, o, form)
                                               for k, o in zip(form.kinds, ops))


_ST0 = Reg(st(0))


def _with_implicit_st0(form: Form, ops: tuple[Operand, ...]) -> tuple[Operand, ...]:
    """MASM writes `FXCH ST(i)`, `FCOM ST(i)`; iced lists ST(0) as their first operand."""
    if len(form.kinds) == len(ops) + 1 and form.kinds[0] == K.ST0 and len(ops) == 1:
        return (_ST0, *ops)
    return ops


def _sized(ops: tuple[Operand, ...], form: Form) -> tuple[Operand, ...]:
    """The operands with the memory size the form implies filled in."""
    return tuple(replace(o, size=form.mem_size) if isinstance(o, Mem) and not o.size
                 and form.mem_size else o for o in ops)


def _iced_reg(name: str) -> int:
    return getattr(iced.Register, name.upper())


def _iced_mem(mem: Mem) -> iced.MemoryOperand:
    base = _iced_reg(mem.base.name) if mem.base else iced.Register.NONE
    index = _iced_reg(mem.index.name) if mem.index else iced.Register.NONE
    seg = _iced_reg(mem.segment) if mem.segment else iced.Register.NONE
    if mem.base or mem.index:
        disp = mem.disp - (1 << 32) if mem.disp & 0x80000000 else mem.disp
        return iced.MemoryOperand(base, index, mem.scale, disp, 1 if disp else 0, False, seg)
    return iced.MemoryOperand(base, index, 1, mem.disp, 4, False, seg)


def _imm_arg(kind: int, value: int) -> tuple[str, int]:
    """iced's create_* helpers take i32 or u32; give each immediate kind what it checks."""
    if kind in (K.IMM8SEX16, K.IMM8SEX32):
        v = value & 0xFF
        return "i32", v - 256 if v & 0x80 else v
    width = {K.IMM8: 8, K.IMM8_CONST_1: 8, K.IMM16: 16}.get(kind, 32)
    return "u32", value & ((1 << width) - 1)


def build(form: Form, ops: tuple[Operand, ...]) -> iced.Instruction:
    """The iced Instruction for `form` with our operands."""
    args: list = []
    shape = ""
    for kind, op in zip(form.kinds, _with_implicit_st0(form, ops)):
        if isinstance(op, Reg):
            args.append(_iced_reg(op.reg.name))
            shape += "_reg"
        elif isinstance(op, Mem):
            args.append(_iced_mem(op))
            shape += "_mem"
        elif isinstance(op, Imm):
            flavour, value = _imm_arg(kind, op.value)
            args.append(value)
            shape += "_" + flavour
        elif isinstance(op, Target):
            return iced.Instruction.create_branch(form.code, op.address)
    factory = getattr(iced.Instruction, "create" + shape)
    return factory(form.code, *args)


def encode_one(form: Form, ops: tuple[Operand, ...], address: int) -> bytes | None:
    """The bytes of `form` at `address`, or None if it cannot encode (a branch too far)."""
    try:
        return encode_one_instruction(build(form, ops), address)
    except ValueError:
        return None


_PREFIX_BYTES = {None: b"", "rep": b"\xf3", "repe": b"\xf3", "repne": b"\xf2", "lock": b"\xf0"}


def encode(mnemonic: str, ops: tuple[Operand, ...], address: int, loc: SourceLoc,
           prefix: str | None = None) -> tuple[bytes, tuple[Operand, ...]]:
    """The shortest encoding of the instruction at `address`, and its sized operands.

    A REP/REPE/REPNE or LOCK prefix comes first, before an operand-size prefix (`rep
    movsw` is F3 66 A5), as MASM emits a prefix the listing writes before the mnemonic.
    """
    head = _PREFIX_BYTES[prefix]
    if mnemonic == "xlat":
        return head + b"\xd7", ops  # XLAT m8: iced's operand kind (seg:[EBX+AL]) is its own
    if mnemonic in STRING:
        code = encode_one_instruction(getattr(iced.Instruction, f"create_{mnemonic}")(32),
                                      address + len(head))
        return head + code, ops
    code, sized = _encode_matching(mnemonic, ops, address + len(head), loc)
    return head + code, sized


def encode_one_instruction(instruction: iced.Instruction, address: int) -> bytes:
    encoder = iced.Encoder(32)
    encoder.encode(instruction, address)
    return bytes(encoder.take_buffer())


def _encode_matching(mnemonic: str, ops: tuple[Operand, ...], address: int,
                     loc: SourceLoc) -> tuple[bytes, tuple[Operand, ...]]:
    found = candidates(mnemonic, ops)
    if not found and mnemonic in _SYMMETRIC:
        found = candidates(mnemonic, ops[::-1])  # `test eax, [esi]` is TEST r/m32, r32
        if found:
            ops = ops[::-1]
    if not found:
        raise MasmError(f"invalid operands for {mnemonic.upper()}: "
                        + ", ".join(_describe(o) for o in ops) if ops else
                        f"{mnemonic.upper()} needs operands", loc, _usage(mnemonic))
    sizes = {f.mem_size for f in found if f.mem_size}
    unsized = any(isinstance(o, Mem) and not o.size for o in ops)
    if unsized and len(sizes) > 1:
        names = " or ".join(SIZE_NAMES[s].upper() for s in sorted(sizes))
        raise MasmError(f"ambiguous operand size for {mnemonic.upper()}", loc,
                        f"say {names} PTR")
    best: tuple[bytes, tuple[Operand, ...]] | None = None
    tries = [(f, ops) for f in found]
    if mnemonic in _SYMMETRIC:  # `xchg eax, ecx` may use 91 (XCHG ECX, EAX)
        tries += [(f, ops[::-1]) for f in candidates(mnemonic, ops[::-1])]
    for form, order in tries:
        code = encode_one(form, _sized(order, form), address)
        if code is not None and (best is None or len(code) < len(best[0])):
            best = (code, _sized(ops, form))
    if best is None:
        forced = any(isinstance(o, Target) and o.distance == "short" for o in ops)
        raise MasmError(f"{mnemonic.upper()} target is out of range", loc,
                        "SHORT reaches only -128..127 bytes: drop SHORT" if forced else
                        "LOOP, LOOPcc and JECXZ reach only -128..127 bytes")
    return best


_SYMMETRIC = frozenset({"xchg", "test"})  # operand order does not matter to the CPU


def _describe(op: Operand) -> str:
    if isinstance(op, Reg):
        return f"{op.reg} ({op.reg.size * 8 if op.reg.kind == 'gpr' else op.reg.kind})"
    if isinstance(op, Mem):
        return f"{SIZE_NAMES.get(op.size, f'{op.size}-byte')} memory" if op.size else "memory"
    if isinstance(op, Imm):
        return f"immediate {op.value}"
    return f"label {op}"


def _usage(mnemonic: str) -> str:
    shown = sorted({iced.OpCodeInfo(f.code).instruction_string for f in forms(mnemonic)})
    if not shown:
        return ""
    return "forms: " + "; ".join(shown[:8]) + ("; …" if len(shown) > 8 else "")
