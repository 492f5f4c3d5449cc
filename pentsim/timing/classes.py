"""The documented timing class of every instruction form: pairability, clocks, unit, overlap.

These are the facts the P55C timing model starts from, one `TimingClass` per instruction
form, with the source of each number (docs/timing-rules.md#instruction-timing-classes lists
the sources): [A00 §28.1] is Agner Fog's integer table, [A00 §28.2] his x87 table, [A00
§10.1] his pairing rules, [A00 §28.3] / [A00 §10.1 rule 10] the MMX rules, P54C-M a line of
the measured P54C table in docs/data/. Clocks are Agner's minimums: cached, aligned,
predicted. The timing model adds every stall on top; per-CPU differences are in the CPU's
description (`cpu.py`). Nothing here is tuned to a measured result: a measurement is used
only where it is the one source for a form, or a data-dependent cost no table gives.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

from pentsim.masm.program import Imm, Instr, Mem, Reg
from pentsim.timing.operands import TRIG_BIG, TRIG_REDUCED, ZERO

Pairing = Literal["UV", "PU", "PV", "NP"]
MemKind = Literal["none", "mov", "rm", "rmw"]


@dataclass(frozen=True, slots=True)
class TimingClass:
    """How one instruction form behaves in the pipes when nothing stalls it.

    `clocks`: clocks the instruction occupies its pipe when issued alone. `mem` places it in
    the imperfect-pairing matrix (reg-only and MOV count as one class). `unit` is the MMX
    unit it needs ('shifter', 'multiplier'). `latency`: clocks from issue until a dependent
    instruction may use the result (MMX multiply 3, x87 per table); 0 means `clocks`.
    For x87, `int_overlap`/`fp_overlap` are the trailing clocks that later integer / FP
    instructions may overlap, `fx` marks the FP instructions that pair with a following
    FXCH, and `store_early` the stores that need their data one clock early.
    """

    pairing: Pairing
    clocks: int
    source: str
    mem: MemKind = "none"
    unit: str | None = None
    latency: int = 0
    int_overlap: int = 0
    fp_overlap: int = 0
    fx: bool = False
    store_early: bool = False
    mmx_external: bool = False  # an MMX op that touches memory or a GPR: U only [A00 §10.1]
    # A REP string instruction: `clocks` + `per_iteration` x the iterations it ran, which
    # the model counts from its memory accesses (`accesses` per iteration).
    per_iteration: int = 0
    accesses: int = 0
    # FDIV/FSQRT (unit 'divider'): the clocks of its end a following divide may overlap.
    divide_overlap: int = 0
    # The classes that apply instead for an operand note (timing/operands.py), as (note,
    # class) pairs: FDIV with a zero dividend, FSQRT of zero, FSIN/FCOS by their argument.
    variants: tuple[tuple[int, TimingClass], ...] = ()
    # How the clocks depend on the run: 'rep' (the iterations, from the accesses), 'bitscan'
    # (BSF/BSR: the bits scanned), 'cpuid' (the leaf in EAX), 'stack_alignment' (PUSHA/POPA:
    # SP divisible by 4, from the accesses); None: fixed.
    data: str | None = None

    @property
    def result_latency(self) -> int:
        return self.latency or self.clocks

    def for_note(self, note: int | None) -> TimingClass:
        """The class for an instruction whose operand note is `note` (None: no note)."""
        for value, variant in self.variants:
            if value == note:
                return variant
        return self


_INT = "A00 §28.1"
_INT_NOTES = {"leave": " (not in the table: MOV ESP,EBP + POP EBP with its AGI, 3)",
              "lahf": " (P54C-M: 3, cpu.py)", "sahf": " (P54C-M: 3, cpu.py)"}
# Not in Agner's table: the P54C measurements are the source (docs/data/, line numbers).
# The memory forms of XADD and CMPXCHG take the register forms' clocks (not measured).
_MEASURED = {"xadd": (3, "P54C-M 545-547"), "cmpxchg": (6, "P54C-M 549-551"),
             "cmpxchg8b": (9, "P54C-M 553"), "aaa": (3, "P54C-M 469"),
             "aas": (3, "P54C-M 472"), "daa": (3, "P54C-M 473"), "das": (3, "P54C-M 474"),
             "aam": (9, "P54C-M 471"), "aad": (5, "P54C-M 470")}
# String instructions: clocks alone, and REP's base + per-iteration clocks [A00 §28.1].
_STRING = {"lods": (2, 7, 3), "stos": (3, 10, 1), "movs": (4, 12, 1), "scas": (4, 9, 4),
           "cmps": (5, 8, 4)}
_X87 = "A00 §28.2"
_MMX = "A00 §10.1 rule 10, §28.3"
_ALU = frozenset({"add", "sub", "and", "or", "xor"})
_SHIFTS = frozenset({"shl", "shr", "sar"})
_ROTATES = frozenset({"rol", "ror"})
_CARRY_ROTATES = frozenset({"rcl", "rcr"})
_MMX_MULTIPLY = frozenset({"pmullw", "pmulhw", "pmaddwd"})
_MMX_SHIFTER = frozenset({"psllw", "pslld", "psllq", "psrlw", "psrld", "psrlq", "psraw", "psrad",
                          "packsswb", "packssdw", "packuswb", "punpcklbw", "punpcklwd",
                          "punpckldq", "punpckhbw", "punpckhwd", "punpckhdq"})


def _kinds(instr: Instr) -> tuple[str, ...]:
    """'r', 'm', 'i', 'mm', 'st' or 't' (a branch target) per operand."""
    out = []
    for op in instr.operands:
        if isinstance(op, Reg):
            out.append({"gpr": "r", "mmx": "mm", "st": "st"}.get(op.reg.kind, "r"))
        elif isinstance(op, Mem):
            out.append("m")
        elif isinstance(op, Imm):
            out.append("i")
        else:
            out.append("t")
    return tuple(out)


def _small(instr: Instr) -> bool:
    """An 8- or 16-bit operand: MUL/IMUL r8/r16/m8/m16 take longer [A00 §28.1]."""
    op = instr.operands[0]
    size = op.reg.size if isinstance(op, Reg) else op.size
    return size in (1, 2)


def _integer(instr: Instr) -> TimingClass:
    m, k = instr.mnemonic, _kinds(instr)
    first = k[0] if k else ""
    if m == "mov":
        mem = "mov" if "m" in k else "none"
        return TimingClass("UV", 1, _INT, mem)
    if m in _ALU or m == "cmp":
        if first == "m":
            return TimingClass("UV", 2, _INT, "rm") if m == "cmp" else \
                TimingClass("UV", 3, _INT, "rmw")
        return TimingClass("UV", 2 if "m" in k else 1, _INT, "rm" if "m" in k else "none")
    if m in ("adc", "sbb"):
        clocks, mem = (3, "rmw") if first == "m" else (2, "rm") if "m" in k else (1, "none")
        return TimingClass("PU", clocks, _INT, mem)
    if m == "test":
        if k == ("r", "i"):
            accumulator = instr.operands[0].reg.number == 0
            return TimingClass("UV" if accumulator else "NP", 1,
                               _INT + ", A00 §26.14 (TEST imm pairs only with AL/AX/EAX)")
        if k == ("m", "i"):
            return TimingClass("NP", 2, _INT, "rm")
        return TimingClass("UV", 2 if "m" in k else 1, _INT, "rm" if "m" in k else "none")
    if m in ("inc", "dec"):
        return TimingClass("UV", 3, _INT, "rmw") if first == "m" else TimingClass("UV", 1, _INT)
    if m in ("neg", "not"):
        return TimingClass("NP", 3 if first == "m" else 1, _INT)
    if m in _SHIFTS:
        if k[1] == "r":  # by CL
            return TimingClass("NP", 5 if first == "m" else 4, _INT)
        return TimingClass("PU", 3 if first == "m" else 1, _INT, "rmw" if first == "m" else "none")
    if m in _ROTATES or m in _CARRY_ROTATES:
        by_one = k[1] == "i" and instr.operands[1].value == 1
        if by_one:
            return TimingClass("PU", 3 if first == "m" else 1, _INT,
                               "rmw" if first == "m" else "none")
        if k[1] == "r":
            table = (4, 5) if m in _ROTATES else (7, 9)
        else:
            table = (1, 3) if m in _ROTATES else (8, 10)
        return TimingClass("NP", table[first == "m"], _INT)
    if m in ("shld", "shrd"):
        return TimingClass("NP", 5 if first == "m" else 4, _INT)
    if m in ("mul", "imul"):
        return TimingClass("NP", 11 if len(k) == 1 and _small(instr) else 9, _INT)
    if m in ("div", "idiv"):
        size = instr.operands[0].reg.size if first == "r" else instr.operands[0].size
        table = {1: 17, 2: 25, 4: 41} if m == "div" else {1: 22, 2: 30, 4: 46}
        return TimingClass("NP", table[size], _INT)
    if m[:-1] in _STRING and m[-1] in "bwd":
        alone, base, per = _STRING[m[:-1]]
        accesses = 2 if m[:-1] in ("movs", "cmps") else 1
        if instr.rep is None:
            return TimingClass("NP", alone, _INT, "rm")
        return TimingClass("NP", base, _INT + f" (REP: {base}+{per}n)", "rm",
                           per_iteration=per, accesses=accesses, data="rep")
    fixed = {
        "movzx": ("NP", 3), "movsx": ("NP", 3), "lea": ("UV", 1), "nop": ("UV", 1),
        "cbw": ("NP", 3), "cwde": ("NP", 3), "cwd": ("NP", 2), "cdq": ("NP", 2),
        "clc": ("NP", 2), "stc": ("NP", 2), "cmc": ("NP", 2), "cld": ("NP", 2),
        "std": ("NP", 2),
        "loop": ("NP", 5), "loope": ("NP", 5), "loopne": ("NP", 5), "jecxz": ("NP", 4),
        "xlat": ("NP", 4), "bswap": ("NP", 1), "bound": ("NP", 8), "leave": ("NP", 3),
        "pushad": ("NP", 5), "popad": ("NP", 5), "pushf": ("NP", 3), "pushfd": ("NP", 3),
        "popf": ("NP", 4), "popfd": ("NP", 4), "lahf": ("NP", 2), "sahf": ("NP", 2),
    }
    if m in fixed:
        pairing, clocks = fixed[m]
        return TimingClass(pairing, clocks, _INT + _INT_NOTES.get(m, ""))
    if m in ("pusha", "popa"):  # 16-bit: 9 if SP is divisible by 4, else 5 [A00 §28.1]
        return TimingClass("NP", 5, _INT + " (PUSHA/POPA 5, 9 if SP is divisible by 4)",
                           data="stack_alignment")
    if m in _MEASURED:
        clocks, note = _MEASURED[m]
        return TimingClass("NP", clocks, note)
    if m in ("bt", "bts", "btr", "btc"):  # r,r/i / m,i / m,r [A00 §28.1]
        table = (4, 4, 9) if m == "bt" else (7, 8, 14)
        form = 0 if first == "r" else 1 if k[1] == "i" else 2
        return TimingClass("NP", table[form], _INT, "rm" if first == "m" else "none")
    if m in ("bsf", "bsr"):
        return TimingClass("NP", 11, _INT + " (7-73), A97 (about 11+2n for n bits scanned); "
                           "a zero source: P54C-M 313-317", data="bitscan")
    if m == "enter":  # ENTER imm16, 0: 11; with nesting level L: 15 + 2L [§10.3, MAME]
        level = instr.operands[1].value if len(instr.operands) > 1 else 0
        return TimingClass("NP", 11 if level == 0 else 15 + 2 * level,
                           "MAME's Pentium column (ENTER 11; not in A00's table)")
    if m == "cpuid":  # the measured 15/17 include the MOV that sets EAX before each CPUID
        return TimingClass("NP", 14, "A00 §28.1 (13-16); P54C-M 556-557 (MOV EAX,leaf + "
                           "CPUID: 15 for leaf 0, 17 for leaf 1)", data="cpuid")
    if m == "rdtsc":  # user mode: PPlain 11, PMMX 13 [A00 §28.1 note j]; cpu.py: P54C
        return TimingClass("NP", 13, _INT + " note j (13 in user mode on the PMMX)")
    if m == "xchg":
        if "m" in k:
            return TimingClass("NP", 15, _INT + " (>15: implicit LOCK)")
        eax = any(isinstance(o, Reg) and o.reg.number == 0 and o.reg.size == 4
                  for o in instr.operands)
        return TimingClass("NP", 2 if eax else 3, _INT)
    if m == "push":
        return TimingClass("NP", 2, _INT) if first == "m" else TimingClass("UV", 1, _INT)
    if m == "pop":
        return TimingClass("NP", 3, _INT) if first == "m" else TimingClass("UV", 1, _INT)
    if m.startswith("set"):
        return TimingClass("NP", 2 if first == "m" else 1, _INT)
    if m in ("jmp", "call"):
        return TimingClass("PV", 1, _INT) if first == "t" else TimingClass("NP", 2, _INT)
    if m.startswith("j"):
        return TimingClass("PV", 1, _INT)
    if m == "ret":
        return TimingClass("NP", 3 if k else 2, _INT)
    raise KeyError(f"no timing class for {m}")


def _mmx(instr: Instr) -> TimingClass:
    m, k = instr.mnemonic, _kinds(instr)
    if m == "emms":
        return TimingClass("NP", 1, _MMX)
    unit = "multiplier" if m in _MMX_MULTIPLY else "shifter" if m in _MMX_SHIFTER else None
    external = "m" in k or "r" in k
    return TimingClass("UV", 1, _MMX, "mov" if "m" in k else "none", unit=unit,
                       latency=3 if unit == "multiplier" else 0,
                       store_early=k[0] in ("m", "r"), mmx_external=external)


_X87_NOTES = {
    "fldcw": " (FLDCW: 8 per A00/86Box, 7 per GPBB/MAME; the model's parameter)",
    "fnstsw": " (6 = 2 + a 4-clock wait after any FP instruction that integer instructions "
              "can fill, A00 §26.7: the model adds the wait)",
    "fstsw": " (as FNSTSW: 2 + the 4-clock wait after an FP instruction, A00 §26.7)",
    **{m: " (a range in the table: its minimum)" for m in (
        "fbld", "fbstp", "fprem", "fprem1", "fscale", "fxtract", "fnsave", "fsave", "frstor",
        "fxam", "fsin", "fcos", "fsincos", "f2xm1", "fptan", "fpatan")},
    **{m: " (no figure in the sources: FNSAVE's / FRSTOR's minimum)"
       for m in ("fnstenv", "fstenv", "fldenv")},
}
_FX = frozenset({"fld", "fadd", "fsub", "fsubr", "fmul", "fdiv", "fdivr", "fcom", "fcomp",
                 "fcompp", "fucom", "fucomp", "fucompp", "fchs", "fabs", "faddp", "fsubp",
                 "fsubrp", "fmulp", "fdivp", "fdivrp"})


# Zero operands finish early: FDIV 0/x 6 clocks, not overlapping the next divide; FSQRT(0)
# 4 clocks, the next divide in its last clock (P54C measurements, lines 587 and 594).
_EARLY_FDIV = TimingClass("NP", 6, "P54C-M 587 (FDIV80 0.0/x: L 6, T 6)", unit="divider",
                          int_overlap=5, fp_overlap=2, fx=True)
_EARLY_FSQRT = TimingClass("NP", 4, "P54C-M 594 (FSQRT80 0.0: L 4, T 3)", unit="divider",
                           int_overlap=3, fp_overlap=2, divide_overlap=1)


# FSIN and FCOS by their argument x (docs/timing-rules.md#x87.latency, finding 17). A zero
# finishes early: FSIN 16 clocks (P54C-M 600), FCOS 18 (613: 19 with the FADD after it, one
# clock more, as FSIN's 16 and 17 in lines 600-601 show). Otherwise Agner's minimum, 65, for
# |x| <= pi/4 whose reduced argument r is below 1/4; 7 more when x must be reduced (|x| >
# pi/4, x = k pi/2 + r), 18 more when |r| >= 1/4: the medians over the P54C lines of each
# kind (602-622). Their last 2 clocks overlap later integer and FP instructions [A00 §28.2].
_TRIG_BASE, _TRIG_REDUCED, _TRIG_BIG = 65, 7, 18
_TRIG_SOURCE = "A00 §28.2 (65-100), P54C-M 600-622"


def _trig_class(m: str) -> TimingClass:
    zero = 16 if m == "fsin" else 18
    variants = [(ZERO, TimingClass("NP", zero, "P54C-M 600, 613 (a zero argument)",
                                   int_overlap=2, fp_overlap=2))]
    for note, extra, what in ((TRIG_REDUCED, _TRIG_REDUCED, "reduced"),
                              (TRIG_BIG, _TRIG_BIG, "|r| >= 1/4"),
                              (TRIG_REDUCED | TRIG_BIG, _TRIG_REDUCED + _TRIG_BIG,
                               "reduced, |r| >= 1/4")):
        variants.append((note, TimingClass("NP", _TRIG_BASE + extra,
                                           f"{_TRIG_SOURCE} ({what})", int_overlap=2,
                                           fp_overlap=2)))
    return TimingClass("NP", _TRIG_BASE, _TRIG_SOURCE + " (|x| <= pi/4, |x| < 1/4)",
                       int_overlap=2, fp_overlap=2, variants=tuple(variants))


def _x87(instr: Instr, precision_bits: int = 64) -> TimingClass:
    m, k = instr.mnemonic, _kinds(instr)
    mem = k[0] == "m" if k else False
    size = instr.operands[0].size if mem else 0
    fx = m in _FX
    if m == "fld":
        return TimingClass("NP", 3, _X87) if size == 10 else TimingClass("NP", 1, _X87, fx=True)
    if m in ("fst", "fstp"):
        if not mem:
            return TimingClass("NP", 1, _X87)
        return TimingClass("NP", 3, _X87) if size == 10 else \
            TimingClass("NP", 2, _X87, store_early=True)
    if m in ("fadd", "fsub", "fsubr", "fmul", "faddp", "fsubp", "fsubrp", "fmulp"):
        return TimingClass("NP", 3, _X87, int_overlap=2, fp_overlap=2, fx=True)
    if m in ("fdiv", "fdivr", "fdivp", "fdivrp"):
        clocks = {24: 19, 53: 33, 64: 39}[precision_bits]
        return TimingClass("NP", clocks, _X87 + " (19/33/39 by precision control); the next "
                           "divide may start in its last clock, and a zero dividend takes 6 "
                           "(P54C-M 584-587)", unit="divider", int_overlap=clocks - 1,
                           fp_overlap=2, fx=True, divide_overlap=1,
                           variants=((ZERO, _EARLY_FDIV),))
    if m in ("fsin", "fcos"):
        return _trig_class(m)
    if m in ("fidiv", "fidivr"):  # 22/36/42 by precision, 38 clocks overlap integer code
        clocks = {24: 22, 53: 36, 64: 42}[precision_bits]
        return TimingClass("NP", clocks, _X87 + " (22/36/42 by precision control)",
                           unit="divider", int_overlap=38 * clocks // 42, fp_overlap=2,
                           divide_overlap=1)
    if m == "fsqrt":
        return TimingClass("NP", 70, _X87 + "; the next divide may start in its last clock, and "
                           "a zero operand takes 4 (P54C-M 591-594)", unit="divider",
                           int_overlap=69, fp_overlap=2, divide_overlap=1,
                           variants=((ZERO, _EARLY_FSQRT),))
    fixed = {
        "fild": (3, 2, 2), "fist": (6, 0, 0), "fistp": (6, 0, 0), "fldz": (2, 0, 0),
        "fld1": (2, 0, 0), "fldpi": (5, 2, 2), "fnstsw": (2, 0, 0), "fstsw": (2, 0, 0),
        "fldcw": (8, 0, 0), "fnstcw": (2, 0, 0), "fstcw": (2, 0, 0), "fchs": (1, 0, 0),
        "fabs": (1, 0, 0), "fcom": (1, 0, 0), "fcomp": (1, 0, 0), "fcompp": (1, 0, 0),
        "fiadd": (6, 2, 2), "fisub": (6, 2, 2), "fimul": (6, 2, 2), "ftst": (1, 0, 0),
        "frndint": (9, 0, 0), "fxch": (1, 0, 0), "fninit": (12, 0, 0),
        "finit": (12, 0, 0), "fwait": (1, 0, 0),
        "fldl2t": (5, 2, 2), "fldl2e": (5, 2, 2), "fldlg2": (5, 2, 2), "fldln2": (5, 2, 2),
        "fisubr": (6, 2, 2), "ficom": (4, 0, 0), "ficomp": (4, 0, 0), "fucom": (1, 0, 0),
        "fucomp": (1, 0, 0), "fucompp": (1, 0, 0), "fxam": (17, 4, 0), "fnop": (1, 0, 0),
        "fincstp": (2, 0, 0), "fdecstp": (2, 0, 0), "ffree": (2, 0, 0),
        "fnclex": (6, 0, 0), "fclex": (6, 0, 0),
        # ranges in the table: the minimum (the clocks depend on the operands)
        "fbld": (48, 0, 0), "fbstp": (148, 0, 0), "fprem": (16, 2, 2), "fprem1": (20, 2, 2),
        "fscale": (20, 5, 0), "fxtract": (12, 0, 0), "fnsave": (124, 0, 0),
        "fsave": (124, 0, 0), "frstor": (70, 0, 0),
        "fsincos": (89, 2, 2), "f2xm1": (53, 2, 2),
        "fyl2x": (103, 2, 2), "fyl2xp1": (105, 2, 2), "fptan": (120, 36, 0),
        "fpatan": (112, 2, 2),
        # no figure of their own in the sources: FNSAVE's and FRSTOR's minima
        "fnstenv": (124, 0, 0), "fstenv": (124, 0, 0), "fldenv": (70, 0, 0),
    }
    clocks, int_ov, fp_ov = fixed[m]
    note = _X87_NOTES.get(m, "")
    return TimingClass("NP", clocks, _X87 + note, int_overlap=int_ov, fp_overlap=fp_ov, fx=fx)


def timing_class(instr: Instr, precision_bits: int = 64) -> TimingClass:
    """The documented class of `instr`; `precision_bits` (x87 PC) matters only for FDIV."""
    from pentsim.isa.mnemonics import FAMILY

    family = FAMILY[instr.mnemonic]
    if family == "mmx":
        return _mmx(instr)
    if family == "x87":
        return _x87(instr, precision_bits)
    return _integer(instr)


def with_clocks(tc: TimingClass, clocks: int) -> TimingClass:
    """A copy with other clocks (a model parameter such as FLDCW 7 instead of 8)."""
    return replace(tc, clocks=clocks)
