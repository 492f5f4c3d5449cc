"""Every mnemonic pentsim accepts assembles in its usual forms, exactly as keystone does."""

from __future__ import annotations

from pentsim.isa import mnemonics
from pentsim.masm import assemble_text
from tests.masm.keystone_check import mismatch

MMX_SHIFTS = ("psllw", "pslld", "psllq", "psraw", "psrad", "psrlw", "psrld", "psrlq")

# Forms written the way a MASM listing writes them; `buf` is a QWORD, `w` a DWORD.
SAMPLES = {
    "mov": ["eax, ebx", "al, [esi]", "[edi+4], cx", "eax, w", "w, eax", "dword ptr [esi], 1",
            "eax, OFFSET buf", "bl, 0FFh"],
    "movzx": ["eax, byte ptr [esi]", "eax, cx"], "movsx": ["eax, word ptr [esi]", "ecx, bl"],
    "lea": ["eax, [esi+ecx*4+8]", "edi, buf[ebx]"], "xchg": ["eax, ecx", "[esi], bl"],
    "push": ["eax", "dword ptr [esi]", "8", "100000"], "pop": ["eax", "dword ptr [esi]"],
    "test": ["eax, ebx", "al, 1", "dword ptr [esi], 80000000h"],
    "inc": ["eax", "cl", "dword ptr [esi]"], "dec": ["ecx", "word ptr [esi]"],
    "neg": ["eax"], "not": ["dword ptr [esi]"],
    "shld": ["eax, ebx, 4", "eax, ebx, cl"], "shrd": ["[esi], ebx, cl"],
    "mul": ["ecx", "dword ptr [esi]"], "div": ["ecx"], "idiv": ["cl"],
    "imul": ["ecx", "eax, ebx", "eax, ebx, 10", "eax, [esi], 1000", "eax, 7"],
    "jmp": ["near_label", "eax"], "call": ["near_label", "dword ptr [esi]"],
    "ret": ["", "8"], "loop": ["short_label"], "jecxz": ["short_label"],
    "fld": ["dword ptr [esi]", "qword ptr [esi]", "tbyte ptr [esi]", "st(3)"],
    "fild": ["word ptr [esi]", "dword ptr [esi]", "qword ptr [esi]"],
    "fst": ["dword ptr [esi]", "qword ptr [esi]", "st(2)"],
    "fstp": ["dword ptr [esi]", "tbyte ptr [esi]", "st(1)"],
    "fist": ["word ptr [esi]", "dword ptr [esi]"],
    "fistp": ["word ptr [esi]", "dword ptr [esi]", "qword ptr [esi]"],
    "fldcw": ["word ptr [esi]"], "fnstcw": ["word ptr [esi]"], "fstcw": ["word ptr [esi]"],
    "fnstsw": ["ax", "word ptr [esi]"], "fstsw": ["ax", "word ptr [esi]"],
    "fiadd": ["dword ptr [esi]", "word ptr [esi]"], "fisub": ["dword ptr [esi]"],
    "fimul": ["word ptr [esi]"],
    "fxch": ["", "st(2)"], "fcom": ["", "st(2)", "dword ptr [esi]", "qword ptr [esi]"],
    "fcomp": ["", "st(1)", "qword ptr [esi]"],
    "movd": ["mm0, eax", "eax, mm7", "mm1, dword ptr [esi]", "dword ptr [edi+8], mm2",
             "mm3, w"],
    "movq": ["mm0, mm1", "mm2, qword ptr [esi]", "qword ptr [edi], mm3", "buf, mm4",
             "mm5, buf"],
}
SAMPLES |= {
    "movs": ["dword ptr [edi], dword ptr [esi]", "byte ptr es:[edi], byte ptr ds:[esi]"],
    "cmps": ["word ptr [esi], word ptr [edi]"], "lods": ["byte ptr [esi]", "dword ptr [esi]"],
    "stos": ["word ptr es:[edi]", "dword ptr [edi]"], "scas": ["byte ptr [edi]"],
}
SAMPLES |= {
    "bswap": ["eax", "edi"], "bsf": ["eax, ecx", "ax, word ptr [esi]"],
    "bsr": ["edx, dword ptr [esi]"], "cmpxchg": ["ecx, edx", "byte ptr [esi], al"],
    "cmpxchg8b": ["qword ptr [esi]", "buf"], "xadd": ["eax, ecx", "word ptr [esi], dx"],
    "enter": ["16, 0", "1000, 3"], "aam": ["", "16"], "aad": ["", "7"],
    "bound": ["eax, qword ptr [esi]", "eax, w"], "loope": ["short_label"],
    "loopne": ["short_label"], "loopz": ["short_label"], "loopnz": ["short_label"],
    "xlat": ["", "byte ptr [ebx]"],
}
SAMPLES |= {
    "fucom": ["", "st(2)"], "fucomp": ["", "st(1)"], "ffree": ["st(0)", "st(6)"],
    "fbld": ["tbyte ptr [esi]"], "fbstp": ["tbyte ptr [edi+10]"],
}
for _m in ("fisubr", "fidiv", "fidivr", "ficom", "ficomp"):
    SAMPLES[_m] = ["word ptr [esi]", "dword ptr [esi+4]"]
for _m in ("fnstenv", "fstenv", "fldenv", "fnsave", "fsave", "frstor"):
    SAMPLES[_m] = ["[esi]", "buf"]  # the 32-bit images; a variable's type does not matter
for _m in ("bt", "bts", "btr", "btc"):
    SAMPLES[_m] = ["eax, ecx", "ax, 5", "dword ptr [esi], 31", "word ptr [esi], cx"]
# Prefixed forms: every prefix spelling, and REP before CMPS (the same byte as REPE).
PREFIXED = [
    "rep movsb", "rep movsw", "rep movsd", "rep lodsb", "rep stosw", "rep stosd",
    "repe cmpsb", "repz cmpsd", "repne scasb", "repnz scasw", "rep cmpsw", "repe scasd",
    "rep movs dword ptr [edi], dword ptr [esi]", "lock add dword ptr [esi], eax",
    "lock inc byte ptr [esi]", "lock xor word ptr [esi+8], 5", "lock not dword ptr [esi]",
]
for _m in ("add", "adc", "sub", "sbb", "and", "or", "xor", "cmp"):
    SAMPLES[_m] = ["eax, ebx", "cx, [esi]", "[esi], al", "eax, 1", "eax, 1000",
                   "dword ptr [esi+8], 8", "w, 12345678h", "al, 7"]
for _m in ("shl", "sal", "shr", "sar", "rol", "ror", "rcl", "rcr"):
    SAMPLES[_m] = ["eax, 1", "eax, 5", "bl, cl", "dword ptr [esi], 3"]
for _m in ("fadd", "fsub", "fsubr", "fmul", "fdiv", "fdivr"):
    SAMPLES[_m] = ["", "st, st(1)", "st(2), st", "st(3)", "dword ptr [esi]", "qword ptr [esi]"]
for _m in ("faddp", "fsubp", "fsubrp", "fmulp", "fdivp", "fdivrp"):
    SAMPLES[_m] = ["", "st(1), st"]
for _m in mnemonics.MMX:
    if _m in MMX_SHIFTS:
        SAMPLES[_m] = ["mm0, mm1", "mm2, qword ptr [esi]", "mm3, 0", "mm4, 16", "mm5, 255"]
    elif _m.startswith("punpckl"):  # mm, mm/m32 (Intel SDM); a QWORD variable needs PTR
        SAMPLES[_m] = ["mm0, mm1", "mm6, dword ptr buf", "mm7, [esi+ecx*8]"]
    elif _m not in SAMPLES:
        SAMPLES[_m] = [""] if _m == "emms" else ["mm0, mm1", "mm6, buf", "mm7, [esi+ecx*8]"]


def _listing() -> str:
    lines = [".586", ".MMX", ".MODEL FLAT", ".DATA", "buf DQ 0", "w DD 0", ".CODE", "near_label:"]
    for spelling in sorted(mnemonics.ALL_SPELLINGS):
        for ops in SAMPLES.get(spelling, SAMPLES.get(mnemonics.canonical(spelling), [""])):
            if spelling.startswith(("j", "set")) and spelling not in SAMPLES:
                ops = "near_label" if spelling.startswith("j") else "al"
            if ops == "short_label":  # LOOP and JECXZ reach only 127 bytes back
                ops = f"back_{len(lines)}"
                lines.append(f"{ops}:")
            lines.append(f"    {spelling} {ops}")
    lines += [f"    {text}" for text in PREFIXED]
    return "\n".join(lines + ["END"]) + "\n"


def test_every_mnemonic_has_samples_or_takes_no_operands():
    program = assemble_text(_listing())
    assembled = {i.written for i in program.instructions}
    assert assembled == set(mnemonics.ALL_SPELLINGS)


def test_prefixes_are_on_the_instruction_and_first_in_its_bytes():
    program = assemble_text(_listing())
    prefixed = program.instructions[-len(PREFIXED):]
    assert [i.rep or ("lock" if i.lock else None) for i in prefixed] == [
        "rep", "rep", "rep", "rep", "rep", "rep", "repe", "repe", "repne", "repne", "repe",
        "repe", "rep", "lock", "lock", "lock", "lock"]
    first = {"rep": 0xF3, "repe": 0xF3, "repne": 0xF2, None: 0xF0}
    assert all(i.encoding[0] == first[i.rep] for i in prefixed)


def test_every_sample_encodes_as_keystone_does():
    program = assemble_text(_listing())
    problems = [m for i in program.instructions if (m := mismatch(i))]
    assert not problems, "\n".join(problems)
