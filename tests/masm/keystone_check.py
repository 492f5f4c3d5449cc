"""Check our encodings against keystone, an encoder that shares no code with iced-x86.

The instruction is rendered from its resolved operands (numbers, not symbols) in the Intel
syntax keystone reads, assembled at the same address, and compared byte for byte. Where
x86 has two equally long encodings of one instruction (`mov eax, ebx` is 89 D8 or 8B C3),
both decodings are compared with capstone instead.
"""

from __future__ import annotations

from functools import cache

from pentsim.isa.mnemonics import STRING
from pentsim.masm.program import SIZE_NAMES, Imm, Instr, Mem, Reg, Target


@cache
def _ks():
    from keystone import KS_ARCH_X86, KS_MODE_32, Ks

    return Ks(KS_ARCH_X86, KS_MODE_32)


@cache
def _cs():
    from capstone import CS_ARCH_X86, CS_MODE_32, Cs

    return Cs(CS_ARCH_X86, CS_MODE_32)


def keystone_text(instr: Instr) -> str:
    """The instruction with every operand as a number, in keystone's Intel syntax."""
    ops = []
    for op in instr.operands:
        if isinstance(op, Reg):
            ops.append(f"st({op.reg.number})" if op.reg.kind == "st" else op.reg.name)
        elif isinstance(op, Imm):
            ops.append(hex(op.value))
        elif isinstance(op, Target):
            ops.append(hex(op.address))
        elif isinstance(op, Mem):
            terms = [t for t in (op.base and op.base.name,
                                 op.index and f"{op.index.name}*{op.scale}") if t]
            terms.append(hex(op.disp) if not terms else
                         hex(op.disp - (1 << 32) if op.disp >> 31 else op.disp))
            seg = f"{op.segment}:" if op.segment else ""
            ptr = f"{SIZE_NAMES[op.size]} ptr " if op.size in SIZE_NAMES else ""  # not images
            ops.append(f"{ptr}{seg}[{' + '.join(terms)}]".replace("+ -", "- "))
    # keystone's names: PUSHA/POPA are 16-bit in MASM (66h) but 32-bit in keystone, which
    # names the 16-bit ones PUSHAW/POPAW; XLAT is XLATB
    mnemonic = {"fwait": "wait", "pusha": "pushaw", "popa": "popaw",
                "xlat": "xlatb"}.get(instr.mnemonic, instr.mnemonic)
    if instr.mnemonic == "xlat":
        ops = []
    if instr.mnemonic in STRING:
        mnemonic = instr.mnemonic[:-1]  # keystone knows MOVSD only as SSE2: say MOVS + operands
    prefix = f"{instr.rep} " if instr.rep else "lock " if instr.lock else ""
    return f"{prefix}{mnemonic} {', '.join(ops)}".strip()


def disassemble(code: bytes, address: int) -> str:
    return "; ".join(f"{i.mnemonic} {i.op_str}".strip() for i in _cs().disasm(code, address))


def mismatch(instr: Instr) -> str | None:
    """None when keystone agrees with our encoding, else a description of the difference."""
    text = keystone_text(instr)
    if instr.mnemonic.startswith("punpckl"):
        # The SDM form is mm, mm/m32; keystone (LLVM) spells its memory operand qword ptr.
        text = text.replace("dword ptr", "qword ptr")
    try:
        theirs = bytes(_ks().asm(text, instr.address)[0] or b"")
    except Exception as e:  # keystone raises its own KsError
        return f"keystone rejects {text!r}: {e}"
    ours = instr.encoding
    if theirs == ours:
        return None
    if len(theirs) == len(ours) and \
            disassemble(theirs, instr.address) == disassemble(ours, instr.address):
        return None
    return (f"{instr.loc}: {instr.text!r} ours {ours.hex()} ({disassemble(ours, instr.address)})"
            f" keystone {theirs.hex()} ({disassemble(theirs, instr.address)}) for {text!r}")
