"""Which mnemonics pentsim accepts, by family, and the MASM aliases that name the same one.

The assembler rejects anything not listed here (with close matches), so an unknown
mnemonic can never be mistaken for a label. `canonical()` maps an alias (JZ, SAL, SETNAE …)
to the one name the rest of the simulator uses (JE, SHL, SETB …), which is also the name the
encoder knows it by. The string instructions' operand forms (`MOVS DWORD PTR [EDI],
DWORD PTR [ESI]`) take their size from the operands: `SIZED_BY_OPERANDS` names them, and the
assembler turns each into the sized mnemonic (MOVSD). `PREFIXES` are the instruction
prefixes a listing may write before a mnemonic (`REP MOVSD`, `LOCK XADD …`).
"""

from __future__ import annotations

CONDITIONS = (
    "o", "no", "b", "ae", "e", "ne", "be", "a", "s", "ns", "p", "np", "l", "ge", "le", "g",
)

CONDITION_ALIASES = {
    "c": "b", "nae": "b", "nc": "ae", "nb": "ae", "z": "e", "nz": "ne", "na": "be",
    "nbe": "a", "pe": "p", "po": "np", "nge": "l", "nl": "ge", "ng": "le", "nle": "g",
}

STRING_OPS = ("movs", "lods", "stos", "cmps", "scas")
STRING = tuple(f"{op}{suffix}" for op in STRING_OPS for suffix in "bwd")

INTEGER = (
    "mov", "movzx", "movsx", "lea", "xchg", "push", "pop",
    "add", "adc", "sub", "sbb", "inc", "dec", "neg", "not", "and", "or", "xor", "test", "cmp",
    "shl", "shr", "sar", "rol", "ror", "rcl", "rcr", "shld", "shrd",
    "mul", "imul", "div", "idiv", "cbw", "cwde", "cwd", "cdq",
    *(f"set{cc}" for cc in CONDITIONS), *(f"j{cc}" for cc in CONDITIONS),
    "jmp", "call", "ret", "loop", "loope", "loopne", "jecxz", "nop", "clc", "stc", "cmc",
    "cld", "std", *STRING, "xlat", "bswap", "bsf", "bsr", "bt", "bts", "btr", "btc",
    "cmpxchg", "cmpxchg8b", "xadd", "enter", "leave", "pusha", "pushad", "popa", "popad",
    "pushf", "pushfd", "popf", "popfd", "lahf", "sahf", "aaa", "aas", "aam", "aad", "daa",
    "das", "cpuid", "rdtsc", "bound",
)

MMX = (
    "emms", "movd", "movq", "packsswb", "packssdw", "packuswb",
    "paddb", "paddw", "paddd", "paddsb", "paddsw", "paddusb", "paddusw", "pand", "pandn",
    "pcmpeqb", "pcmpeqw", "pcmpeqd", "pcmpgtb", "pcmpgtw", "pcmpgtd",
    "pmaddwd", "pmulhw", "pmullw", "por", "psllw", "pslld", "psllq", "psraw", "psrad",
    "psrlw", "psrld", "psrlq", "psubb", "psubw", "psubd", "psubsb", "psubsw", "psubusb",
    "psubusw", "punpckhbw", "punpckhwd", "punpckhdq", "punpcklbw", "punpcklwd", "punpckldq",
    "pxor",
)

X87 = (
    "fld", "fild", "fst", "fstp", "fist", "fistp", "fldcw", "fnstcw", "fstcw", "fnstsw",
    "fstsw", "fldz", "fld1", "fldpi", "fldl2t", "fldl2e", "fldlg2", "fldln2", "fbld", "fbstp",
    "fadd", "faddp", "fiadd", "fsub", "fsubr", "fsubp", "fsubrp", "fisub", "fisubr", "fmul",
    "fmulp", "fimul", "fdiv", "fdivr", "fdivp", "fdivrp", "fidiv", "fidivr", "fxch", "fchs",
    "fabs", "fsqrt", "fcom", "fcomp", "fcompp", "fucom", "fucomp", "fucompp", "ficom",
    "ficomp", "ftst", "fxam", "frndint", "fprem", "fprem1", "fscale", "fxtract", "fninit",
    "finit", "fwait", "ffree", "fincstp", "fdecstp", "fnop", "fnclex", "fclex", "fnstenv",
    "fstenv", "fldenv", "fnsave", "fsave", "frstor", "fsin", "fcos", "fsincos", "fptan",
    "fpatan", "f2xm1", "fyl2x", "fyl2xp1",
)

ALIASES = {
    **{f"j{a}": f"j{c}" for a, c in CONDITION_ALIASES.items()},
    **{f"set{a}": f"set{c}" for a, c in CONDITION_ALIASES.items()},
    "sal": "shl",
    "retn": "ret",
    "wait": "fwait",
    "loopz": "loope",
    "loopnz": "loopne",
    "xlatb": "xlat",
}

# What a Pentium MMX runs but 32-bit flat user code cannot use, and why: each of these is a
# clear assembly error instead of "unknown mnemonic" (the README lists them).
_SEGMENTS = "segment registers are not modelled: in the flat model every segment is 0..4 GiB"
_SYSTEM = "it needs an operating system (an interrupt, a privilege level, I/O ports, or the " \
    "descriptor tables), which a flat user-mode run has not got"
_P6 = "it is not a Pentium MMX instruction (P6 or later)"
UNSUPPORTED: dict[str, str] = {
    **{m: _SEGMENTS for m in ("lds", "les", "lfs", "lgs", "lss")},
    **{m: "far control transfers change CS, and flat code has one code segment"
       for m in ("retf", "iret", "iretd", "jmpf", "callf")},
    **{m: _SYSTEM for m in (
        "int", "int3", "into", "cli", "sti", "hlt", "in", "out", "ins", "insb", "insw", "insd",
        "outs", "outsb", "outsw", "outsd", "lgdt", "lidt", "lldt", "ltr", "lmsw", "clts",
        "invd", "wbinvd", "invlpg", "rdmsr", "wrmsr", "rsm", "sgdt", "sidt", "sldt", "str",
        "smsw", "lar", "lsl", "verr", "verw", "arpl")},
    **{m: "16-bit addressing (67h: CX, SI, DI) is not supported in flat 32-bit code"
       for m in ("jcxz", "loopw", "loopd")},
    **{m: _P6 for m in (
        "cmova", "cmovae", "cmovb", "cmovbe", "cmove", "cmovne", "cmovg", "cmovge", "cmovl",
        "cmovle", "cmovo", "cmovno", "cmovp", "cmovnp", "cmovs", "cmovns", "cmovz", "cmovnz",
        "cmovc", "cmovnc", "fcomi", "fcomip", "fucomi", "fucomip", "fcmovb", "fcmove",
        "fcmovbe", "fcmovu", "fcmovnb", "fcmovne", "fcmovnbe", "fcmovnu", "rdpmc", "ud2",
        "sysenter", "sysexit", "fxsave", "fxrstor")},
}

FAMILY: dict[str, str] = {
    **{m: "int" for m in INTEGER},
    **{m: "mmx" for m in MMX},
    **{m: "x87" for m in X87},
}

# Mnemonics whose size comes from their operands; the assembler picks the sized one.
SIZED_BY_OPERANDS = frozenset(STRING_OPS)

# Prefix spellings -> the prefix. REP and REPE are one byte (F3h): which one it is depends on
# the instruction (REP on MOVS/LODS/STOS, REPE on CMPS/SCAS), so the assembler decides.
PREFIXES = {"rep": "rep", "repe": "repe", "repz": "repe", "repne": "repne", "repnz": "repne",
            "lock": "lock"}

ALL_SPELLINGS: frozenset[str] = frozenset(FAMILY) | frozenset(ALIASES) | SIZED_BY_OPERANDS


def canonical(mnemonic: str) -> str | None:
    """The simulator's name for `mnemonic` (any case), or None if pentsim does not know it.

    An operand-sized form (MOVS, LODS …) is its own name here; the assembler replaces it
    by the sized mnemonic once it has seen the operands.
    """
    m = mnemonic.lower()
    if m in FAMILY or m in SIZED_BY_OPERANDS:
        return m
    return ALIASES.get(m)
