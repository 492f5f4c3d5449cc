"""The instruction table: one row per mnemonic, as data that tests, docs and models iterate.

A row says what family the instruction belongs to, which semantic template executes it
(`kind`: the interpreter has one builder per kind, see `exec/compile.py`), the pure function
that computes its result (from `alu`, `mmx_ops` or `f80`), how it treats its operands
(`dst`: read-write, write-only or read-only), and which registers and flags it touches
besides its operands. How it behaves in the pipes (pairing class, unit, latency) is the
timing model's business: `pentsim/timing/classes.py`.

A new instruction is one row here (plus its pure function if it computes something new).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal

from pentsim.isa import alu, f80, mmx_ops
from pentsim.isa.mnemonics import CONDITIONS, FAMILY, canonical

Family = Literal["int", "mmx", "x87"]
DstMode = Literal["rw", "w", "r", "none"]

CF, PF, AF, ZF, SF, OF, DF = alu.CF, alu.PF, alu.AF, alu.ZF, alu.SF, alu.OF, alu.DF
STATUS = alu.STATUS
GPRS = ("eax", "ecx", "edx", "ebx", "esp", "ebp", "esi", "edi")

# The flags each condition reads (Intel SDM Vol. 2, "Jcc").
_COND_FLAGS = {
    "o": OF, "no": OF, "b": CF, "ae": CF, "e": ZF, "ne": ZF, "be": CF | ZF, "a": CF | ZF,
    "s": SF, "ns": SF, "p": PF, "np": PF, "l": SF | OF, "ge": SF | OF, "le": ZF | SF | OF,
    "g": ZF | SF | OF,
}


@dataclass(frozen=True, slots=True)
class Spec:
    """One mnemonic's row."""

    mnemonic: str
    kind: str
    fn: Callable | None = None
    dst: DstMode = "rw"
    flags: alu.FlagRule | None = None  # how it writes EFLAGS (integer instructions)
    flags_read: int = 0
    implicit_reads: tuple[str, ...] = ()
    implicit_writes: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)  # kind-specific constants (a condition, a size)

    @property
    def family(self) -> Family:
        return FAMILY[self.mnemonic]  # type: ignore[return-value]


def _int_rows() -> list[Spec]:
    rules = alu.FLAG_RULES
    rows = [
        Spec("mov", "mov", dst="w"),
        Spec("movzx", "movx", alu.movzx, dst="w"),
        Spec("movsx", "movx", alu.movsx, dst="w"),
        Spec("lea", "lea", dst="w"),
        Spec("xchg", "xchg"),
        Spec("push", "push", dst="r", implicit_reads=("esp",), implicit_writes=("esp",)),
        Spec("pop", "pop", dst="w", implicit_reads=("esp",), implicit_writes=("esp",)),
        Spec("add", "alu", alu.add, flags=rules["add"]),
        Spec("adc", "alu_cf", alu.adc, flags=rules["adc"], flags_read=CF),
        Spec("sub", "alu", alu.sub, flags=rules["sub"]),
        Spec("sbb", "alu_cf", alu.sbb, flags=rules["sbb"], flags_read=CF),
        Spec("and", "alu", alu.and_, flags=rules["and"]),
        Spec("or", "alu", alu.or_, flags=rules["or"]),
        Spec("xor", "alu", alu.xor, flags=rules["xor"]),
        Spec("cmp", "compare", alu.sub, dst="r", flags=rules["cmp"]),
        Spec("test", "compare", alu.and_, dst="r", flags=rules["test"]),
        Spec("inc", "unary", alu.inc, flags=rules["inc"]),
        Spec("dec", "unary", alu.dec, flags=rules["dec"]),
        Spec("neg", "unary", alu.neg, flags=rules["neg"]),
        Spec("not", "unary", alu.not_),
        Spec("shl", "shift", alu.shl, flags=rules["shl"]),
        Spec("shr", "shift", alu.shr, flags=rules["shr"]),
        Spec("sar", "shift", alu.sar, flags=rules["sar"]),
        Spec("rol", "shift", alu.rol, flags=rules["rol"]),
        Spec("ror", "shift", alu.ror, flags=rules["ror"]),
        Spec("rcl", "shift_cf", alu.rcl, flags=rules["rcl"], flags_read=CF),
        Spec("rcr", "shift_cf", alu.rcr, flags=rules["rcr"], flags_read=CF),
        Spec("shld", "double_shift", alu.shld, flags=rules["shld"]),
        Spec("shrd", "double_shift", alu.shrd, flags=rules["shrd"]),
        Spec("mul", "multiply", alu.mul, dst="r", flags=rules["mul"],
             implicit_reads=("eax",), implicit_writes=("eax", "edx")),
        Spec("imul", "imul", alu.imul, flags=rules["imul"],
             extra={"wide": alu.imul_wide, "wide_flags": rules["imul_wide"]}),
        Spec("div", "divide", alu.div, dst="r", implicit_reads=("eax", "edx"),
             implicit_writes=("eax", "edx")),
        Spec("idiv", "divide", alu.idiv, dst="r", implicit_reads=("eax", "edx"),
             implicit_writes=("eax", "edx")),
        Spec("cbw", "convert", alu.cbw, dst="none", implicit_reads=("eax",),
             implicit_writes=("eax",), extra={"from": 1, "to": "ax"}),
        Spec("cwde", "convert", alu.cwde, dst="none", implicit_reads=("eax",),
             implicit_writes=("eax",), extra={"from": 2, "to": "eax"}),
        Spec("cwd", "convert", alu.cwd, dst="none", implicit_reads=("eax",),
             implicit_writes=("edx",), extra={"from": 2, "to": "dx"}),
        Spec("cdq", "convert", alu.cdq, dst="none", implicit_reads=("eax",),
             implicit_writes=("edx",), extra={"from": 4, "to": "edx"}),
        Spec("jmp", "jmp", dst="r"),
        Spec("call", "call", dst="r", implicit_reads=("esp",), implicit_writes=("esp",)),
        Spec("ret", "ret", dst="r", implicit_reads=("esp",), implicit_writes=("esp",)),
        Spec("loop", "loop", dst="r", implicit_reads=("ecx",), implicit_writes=("ecx",)),
        Spec("jecxz", "jecxz", dst="r", implicit_reads=("ecx",)),
        Spec("nop", "nop", dst="none"),
        Spec("clc", "flag", dst="none", extra={"clear": CF, "set": 0}),
        Spec("stc", "flag", dst="none", extra={"clear": 0, "set": CF}),
        Spec("cmc", "cmc", dst="none", flags_read=CF),
        Spec("loope", "loopcc", dst="r", flags_read=ZF, implicit_reads=("ecx",),
             implicit_writes=("ecx",), extra={"zf": True}),
        Spec("loopne", "loopcc", dst="r", flags_read=ZF, implicit_reads=("ecx",),
             implicit_writes=("ecx",), extra={"zf": False}),
        Spec("xlat", "xlat", dst="r", implicit_reads=("ebx", "eax"), implicit_writes=("eax",)),
        Spec("bswap", "bswap", alu.bswap),
        Spec("bsf", "bitscan", alu.bsf, flags=rules["bsf"]),
        Spec("bsr", "bitscan", alu.bsr, flags=rules["bsf"]),
        Spec("bt", "bittest", dst="r", flags=rules["bt"], extra={"op": None}),
        Spec("bts", "bittest", flags=rules["bt"], extra={"op": "set"}),
        Spec("btr", "bittest", flags=rules["bt"], extra={"op": "reset"}),
        Spec("btc", "bittest", flags=rules["bt"], extra={"op": "complement"}),
        Spec("cmpxchg", "cmpxchg", alu.sub, flags=rules["cmp"], implicit_reads=("eax",),
             implicit_writes=("eax",)),
        Spec("cmpxchg8b", "cmpxchg8b", implicit_reads=("eax", "edx", "ebx", "ecx"),
             implicit_writes=("eax", "edx")),
        Spec("xadd", "xadd", alu.add, flags=rules["add"]),
        Spec("enter", "enter", dst="r", implicit_reads=("esp", "ebp"),
             implicit_writes=("esp", "ebp")),
        Spec("leave", "leave", dst="none", implicit_reads=("ebp",),
             implicit_writes=("esp", "ebp")),
        *(Spec(m, "pusha", dst="none", implicit_reads=GPRS, implicit_writes=("esp",),
               extra={"size": size}) for m, size in (("pusha", 2), ("pushad", 4))),
        *(Spec(m, "popa", dst="none", implicit_reads=("esp",), implicit_writes=GPRS,
               extra={"size": size}) for m, size in (("popa", 2), ("popad", 4))),
        *(Spec(m, "pushf", dst="none", flags_read=STATUS | DF, implicit_reads=("esp",),
               implicit_writes=("esp",), extra={"size": size})
          for m, size in (("pushf", 2), ("pushfd", 4))),
        *(Spec(m, "popf", dst="none", implicit_reads=("esp",), implicit_writes=("esp",),
               extra={"size": size}) for m, size in (("popf", 2), ("popfd", 4))),
        Spec("lahf", "lahf", dst="none", flags_read=STATUS & ~OF, implicit_reads=("eax",),
             implicit_writes=("eax",)),
        Spec("sahf", "sahf", dst="none", implicit_reads=("eax",)),
        *(Spec(m, "bcd", fn, dst="none", flags_read=AF | CF, implicit_reads=("eax",),
               implicit_writes=("eax",)) for m, fn in (("aaa", alu.aaa), ("aas", alu.aas),
                                                      ("daa", alu.daa), ("das", alu.das))),
        *(Spec(m, "bcd_base", fn, dst="r", implicit_reads=("eax",), implicit_writes=("eax",))
          for m, fn in (("aam", alu.aam), ("aad", alu.aad))),
        Spec("cpuid", "cpuid", dst="none", implicit_reads=("eax",),
             implicit_writes=("eax", "ebx", "ecx", "edx")),
        Spec("rdtsc", "rdtsc", dst="none", implicit_writes=("eax", "edx")),
        Spec("bound", "bound", dst="r"),
        Spec("cld", "flag", dst="none", extra={"clear": DF, "set": 0}),
        Spec("std", "flag", dst="none", extra={"clear": 0, "set": DF}),
    ]
    rows += _string_rows()
    for cc in CONDITIONS:
        rows.append(Spec(f"j{cc}", "jcc", dst="r", flags_read=_COND_FLAGS[cc],
                         extra={"cc": alu.CONDITION_CODES[cc]}))
        rows.append(Spec(f"set{cc}", "setcc", dst="w", flags_read=_COND_FLAGS[cc],
                         extra={"cc": alu.CONDITION_CODES[cc]}))
    return rows


# The string instructions: how each treats its first memory operand, the flags it writes,
# and the registers it uses besides the ESI/EDI of its operands. ECX (with a REP prefix) is
# form-dependent: see `timing/effects.py`. All read DF, which says whether ESI/EDI step up
# or down.
_STRING_ROWS = {  # op: (dst mode, flag rule, implicit reads, implicit writes)
    "movs": ("w", None, ("esi", "edi"), ("esi", "edi")),
    "lods": ("r", None, ("esi",), ("esi", "eax")),
    "stos": ("w", None, ("edi", "eax"), ("edi",)),
    "cmps": ("r", "cmp", ("esi", "edi"), ("esi", "edi")),
    "scas": ("r", "cmp", ("edi", "eax"), ("edi",)),
}


def _string_rows() -> list[Spec]:
    rows = []
    for op, (dst, rule, reads, writes) in _STRING_ROWS.items():
        for suffix, size in (("b", 1), ("w", 2), ("d", 4)):
            rows.append(Spec(f"{op}{suffix}", "string", alu.sub if rule else None, dst=dst,
                             flags=alu.FLAG_RULES[rule] if rule else None, flags_read=DF,
                             implicit_reads=reads, implicit_writes=writes,
                             extra={"op": op, "size": size}))
    return rows


def _mmx_rows() -> list[Spec]:
    rows = [Spec("emms", "emms", dst="none"), Spec("movd", "movd", dst="w"),
            Spec("movq", "movq", dst="w")]
    for name, fn in mmx_ops.MMX_OPS.items():
        kind = "mmx_shift" if name in mmx_ops.MMX_SHIFTS else "mmx"
        rows.append(Spec(name, kind, fn))
    return rows


_CC = f80.C0 | f80.C1 | f80.C2 | f80.C3


def _x87_rows() -> list[Spec]:
    arith = {"fadd": (f80.add, False), "fsub": (f80.sub, False), "fsubr": (f80.sub, True),
             "fmul": (f80.mul, False), "fdiv": (f80.div, False), "fdivr": (f80.div, True)}
    rows = [
        Spec("fld", "fld", dst="r"), Spec("fild", "fild", dst="r"),
        Spec("fst", "fst", dst="w", extra={"pop": False}),
        Spec("fstp", "fst", dst="w", extra={"pop": True}),
        Spec("fist", "fist", dst="w", extra={"pop": False}),
        Spec("fistp", "fist", dst="w", extra={"pop": True}),
        Spec("fldcw", "fldcw", dst="r"), Spec("fnstcw", "fstcw", dst="w"),
        Spec("fstcw", "fstcw", dst="w"), Spec("fnstsw", "fstsw", dst="w"),
        Spec("fstsw", "fstsw", dst="w"),
        Spec("fldz", "fconst", dst="none", extra={"value": lambda cw: f80.ZERO}),
        Spec("fld1", "fconst", dst="none", extra={"value": lambda cw: f80.ONE}),
        *(Spec(f"fld{name}", "fconst", dst="none",
               extra={"value": lambda cw, name=name: f80.constant(name, cw)[0]})
          for name in ("pi", "l2t", "l2e", "lg2", "ln2")),
        Spec("fbld", "fbld", f80.from_bcd, dst="r"),
        Spec("fbstp", "fbstp", f80.to_bcd, dst="w"),
        Spec("fxch", "fxch", dst="rw"),
        Spec("fchs", "funary", f80.chs, dst="none"),
        Spec("fabs", "funary", f80.abs_, dst="none"),
        Spec("fsqrt", "funary_cw", f80.sqrt, dst="none"),
        Spec("frndint", "funary_cw", f80.rndint, dst="none"),
        Spec("ftst", "ftst", f80.test, dst="none"),
        Spec("fcom", "fcom", f80.compare, dst="r", extra={"pops": 0}),
        Spec("fcomp", "fcom", f80.compare, dst="r", extra={"pops": 1}),
        Spec("fcompp", "fcom", f80.compare, dst="none", extra={"pops": 2}),
        Spec("fucom", "fcom", f80.compare_unordered, dst="r", extra={"pops": 0}),
        Spec("fucomp", "fcom", f80.compare_unordered, dst="r", extra={"pops": 1}),
        Spec("fucompp", "fcom", f80.compare_unordered, dst="none", extra={"pops": 2}),
        Spec("ficom", "ficom", f80.compare, dst="r", extra={"pops": 0}),
        Spec("ficomp", "ficom", f80.compare, dst="r", extra={"pops": 1}),
        Spec("fxam", "fxam", f80.examine, dst="none"),
        # ST(0) = fn(ST(0), ST(1)); `cc` is the status bits the op defines (the rest stay)
        Spec("fprem", "fbinary", f80.prem, dst="none", extra={"cw": False, "cc": _CC}),
        Spec("fprem1", "fbinary", f80.prem1, dst="none", extra={"cw": False, "cc": _CC}),
        Spec("fscale", "fbinary", f80.scale, dst="none", extra={"cw": True, "cc": f80.C1}),
        # ST(0) = the first value, then the second (if any) is pushed
        Spec("fxtract", "fpush", f80.extract, dst="none", extra={"cw": False}),
        Spec("fptan", "fpush", f80.ptan, dst="none", extra={"cw": True}),
        Spec("fsincos", "fpush", f80.sincos, dst="none", extra={"cw": True}),
        # ST(0) = fn(ST(0)): C2 says "out of range" (FSIN, FCOS), so it is defined too
        *(Spec(m, "funary_cw", fn, dst="none", extra={"cc": f80.C1 | f80.C2})
          for m, fn in (("fsin", f80.sin), ("fcos", f80.cos), ("f2xm1", f80.f2xm1))),
        # ST(1) = fn(ST(0), ST(1)), then pop
        *(Spec(m, "fbinary_pop", fn, dst="none")
          for m, fn in (("fpatan", f80.patan), ("fyl2x", f80.yl2x), ("fyl2xp1", f80.yl2xp1))),
        Spec("fninit", "finit", dst="none"), Spec("finit", "finit", dst="none"),
        Spec("fwait", "nop", dst="none"), Spec("fnop", "nop", dst="none"),
        Spec("ffree", "ffree", dst="none"),
        Spec("fincstp", "fstack", dst="none", extra={"step": 1}),
        Spec("fdecstp", "fstack", dst="none", extra={"step": -1}),
        Spec("fnclex", "fclex", dst="none"), Spec("fclex", "fclex", dst="none"),
        # the 28-byte environment (CW, SW, tags, pointers), and with the registers the
        # 108-byte state; FNSAVE then initialises the FPU, FNSTENV masks every exception
        *(Spec(m, "fstenv", dst="w", extra={"registers": regs})
          for m, regs in (("fnstenv", False), ("fstenv", False), ("fnsave", True),
                          ("fsave", True))),
        *(Spec(m, "fldenv", dst="r", extra={"registers": regs})
          for m, regs in (("fldenv", False), ("frstor", True))),
    ]
    for name, (fn, reverse) in arith.items():
        rows.append(Spec(name, "farith", fn, extra={"reverse": reverse, "pop": False}))
        rows.append(Spec(name + "p", "farith", fn, extra={"reverse": reverse, "pop": True}))
    for name, fn, reverse in (("fiadd", f80.add, False), ("fisub", f80.sub, False),
                              ("fisubr", f80.sub, True), ("fimul", f80.mul, False),
                              ("fidiv", f80.div, False), ("fidivr", f80.div, True)):
        rows.append(Spec(name, "fiarith", fn, dst="r", extra={"reverse": reverse}))
    return [r for r in rows if r.mnemonic in FAMILY]


TABLE: dict[str, Spec] = {s.mnemonic: s for s in _int_rows() + _mmx_rows() + _x87_rows()}


def spec(mnemonic: str) -> Spec:
    """The row for `mnemonic` (any accepted spelling)."""
    return TABLE[canonical(mnemonic) or mnemonic]
