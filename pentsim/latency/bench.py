"""Microbenchmarks for one instruction form, the way InstLatX86 measures, timed on a model.

Latency L: a chain of copies where each reads what the one before it wrote (the same
registers; a load chases a pointer through its own address register, as `MOV EAX,[EAX]`;
a memory destination is the same address each time). Reciprocal throughput T: independent
copies on different registers and addresses, in rotation. A form that writes nothing but
flags has no L ("no true dependency"). A form that pushes on the x87 stack runs with the FSTP
ST(0) that undoes it, as a pair; PUSHes and POPs run on 4 KB of zeroed stack of their own; a
pair `A + B` is timed as one unit.

Each body is unrolled N and 2N times inside a `; PMMX-BEGIN` region between two CLDs and
timed --warm on the model; the difference of the two region clocks divided by N is the
cost per unit, so the harness, the CLDs and the start-up cancel.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from fractions import Fraction

from pentsim.isa.mnemonics import STRING
from pentsim.isa.table import spec
from pentsim.latency.forms import Form, Token
from pentsim.masm import assemble_text
from pentsim.report.data import summarize
from pentsim.timing import Options, time_call

UNROLL = 24  # copies in the shorter body; the longer has twice as many (a multiple of 2-8)
REGION = "body"
# Registers that rotate through independent copies, by size, and the fixed second register of
# a `r1, r2` form. EAX stays out of the pools (its short accumulator encodings are forms of
# their own, `ADD eax, imm32`); ESI holds the data area's address.
POOL = {4: ("ebx", "ecx", "edx", "edi"), 2: ("bx", "cx", "dx", "di"), 1: ("bl", "cl", "dl")}
SECOND = {4: "ebp", 2: "bp", 1: "al"}
MM_POOL = tuple(f"mm{i}" for i in range(6))
ST_POOL = tuple(range(1, 7))
_FULL = {"al": "eax", "bl": "ebx", "cl": "ecx", "dl": "edx", "ah": "eax", "bh": "ebx",
         "ch": "ecx", "dh": "edx", "ax": "eax", "bx": "ebx", "cx": "ecx", "dx": "edx",
         "si": "esi", "di": "edi", "bp": "ebp", "sp": "esp"}
_IMM = {1: 3, 2: 0x1234, 4: 0x12345678}
# The value a pointer-chasing load's cell holds so that `op reg, [reg]` leaves reg alone.
_IDENTITY = {"add": 0, "sub": 0, "or": 0, "xor": 0, "adc": 0, "sbb": 0, "and": 0xFFFFFFFF,
             "imul": 1}
# forms that write nothing a copy could read (flags, the x87 status, TOP): no chain
_FLAGS_ONLY = {"cmp", "test", "bt", "nop", "fcom", "fcomp", "fcompp", "ftst", "fnop",
               "fucom", "fucomp", "fucompp", "fxam", "fwait", "fincstp", "fdecstp", "ffree",
               "fnclex", "fclex", "ficom", "ficomp"}
_STACK_OPS = {"push", "pop", "pusha", "pushad", "popa", "popad", "pushf", "pushfd", "popf",
              "popfd"}
_X87_PUSHES = {"fld", "fild", "fldz", "fld1", "fldpi", "fldl2e", "fldl2t", "fldlg2", "fldln2",
               "fbld"}
_X87_POPS = {"fstp", "fistp", "fbstp", "faddp", "fsubp", "fsubrp", "fmulp", "fdivp", "fdivrp",
             "fcomp", "fucomp"}


@dataclass(frozen=True)
class Setup:
    """What the harness establishes before the region."""

    # ST(0)..ST(7); a Fraction is an exact value (a dyadic one: any 80-bit number)
    st_values: tuple[float | Fraction, ...] = (1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5, 8.5)
    precision: int | None = None  # x87 precision control (24, 53, 64 bits), else the default
    registers: tuple[tuple[str, int], ...] = ()  # register values (after the defaults)
    stack_room: bool = False  # lower ESP by 1 KB first (a POP without its PUSH)
    prefixes66: int = 0  # 66h bytes written before each copy's first instruction (DB 66h)


@dataclass(frozen=True)
class Bench:
    """A unit of one or more forms, timed as a chain (L) and as independent copies (T)."""

    unit: tuple[Form, ...]
    setup: Setup = field(default_factory=Setup)
    latency: bool = True  # False: there is no true dependency to chain
    throughput: bool = True
    # independent copies of an x87 form that works on ST(0) each swap a fresh register to
    # the top first (`FXCH ST(i)`, paired or hidden); None: the copies are the unit
    independent: tuple[Form, ...] | None = None

    @property
    def name(self) -> str:
        return " + ".join(str(f) for f in self.unit)


@dataclass(frozen=True)
class Result:
    latency: float | None
    throughput: float | None


def bench_for(form: Form, setup: Setup | None = None) -> Bench:
    """The benchmark of one form, with the instruction that balances a stack push or pop."""
    unit: tuple[Form, ...] = (form,)
    m = form.mnemonic
    if m in _X87_PUSHES:
        unit = (form, Form("fstp", (Token("st", 10, text="st"),)))
    elif m in _X87_POPS and m != "fcomp":
        unit = (Form("fld", (Token("st", 10, text="st"),)), form)
    independent = None
    on_top = all(t.kind in ("st", "sti") for t in form.operands) and \
        (not form.operands or form.operands[0].kind == "st")
    if m.startswith("f") and len(unit) == 1 and on_top and m not in _FLAGS_ONLY and \
            m not in ("fxch", "fstsw", "fnstsw"):
        independent = (form, Form("fxch", (Token("sti", 10, text="st(i)"),)))
    setup = setup or Setup()
    if m in _STACK_OPS:  # PUSHes and POPs on a stack of their own, ESP restored after
        setup = replace(setup, stack_room=True)
    return Bench(unit, setup, latency=m not in _FLAGS_ONLY, independent=independent)


# ---- turning forms into instructions ----------------------------------------------------

def _implicit(form: Form) -> set[str]:
    """Full registers the instruction uses besides its operands (kept out of the pools)."""
    row = spec(form.mnemonic)
    regs = set(row.implicit_reads) | set(row.implicit_writes)
    if form.mnemonic in ("mul", "imul", "div", "idiv") and len(form.operands) == 1:
        regs |= {"eax", "edx"}
    for t in form.operands:
        if t.kind == "fixed":
            regs.add(_FULL.get(t.name, t.name))
    return regs


def _pool(size: int, avoid: set[str]) -> tuple[str, ...]:
    pool = tuple(r for r in POOL[size] if _FULL.get(r, r) not in avoid)
    return pool or POOL[size][:1]


def _chase(form: Form) -> bool:
    """A load into a GPR that chains through its own address register (`MOV EAX,[EAX]`)."""
    ops = form.operands
    return len(ops) == 2 and ops[0].kind == "r" and ops[1].kind == "m" and \
        (form.mnemonic == "mov" or form.mnemonic in _IDENTITY)


def _chaser(bench: Bench) -> Form | None:
    """The one load of the unit that chases a pointer (a unit of several instructions
    chains through memory instead)."""
    return bench.unit[0] if len(bench.unit) == 1 and _chase(bench.unit[0]) else None


def _operand(t: Token, form: Form, k: int, chain: bool, pool: tuple[str, ...],
             chase: bool) -> str:
    """Operand `t` of copy k (chain: every copy is copy 0)."""
    if chain:
        k = 0
    if t.kind == "r":
        return SECOND[t.size] if t.which == 2 else pool[k % len(pool)]
    if t.kind == "imm":
        return str(t.value if t.value is not None else _IMM[t.size])
    if t.kind == "m":
        size = {1: "byte", 2: "word", 4: "dword", 8: "qword", 10: "tbyte", 6: "fword"}
        if t.size > 10:  # an FPU environment or state image: no PTR size, a roomy buffer
            return "[esi]"
        ptr = f"{size[t.size]} ptr " if t.size in size else ""
        if chase and chain:
            return f"{ptr}[{_FULL.get(pool[0], pool[0])}]"
        step = max(4, t.size if t.size in (8, 10) else 4)
        disp = t.disp + step * (k % 6)
        return f"{ptr}[esi+{disp}]" if disp else f"{ptr}[esi]"
    if t.kind == "addr":  # LEA's shape `[r+r*8+disp8]`: r is the copy's 32-bit register
        reg = _FULL.get(pool[k % len(pool)], pool[k % len(pool)])
        return re.sub(r"\br(32|16)?\b", reg, t.name.replace("disp8", "8"))
    if t.kind == "mm":
        return MM_POOL[k % len(MM_POOL)]
    if t.kind == "st":
        return "st"
    if t.kind == "sti":
        return f"st({ST_POOL[k % len(ST_POOL)]})"
    return t.name  # a fixed register


def instruction(form: Form, k: int, chain: bool, pools: dict, chase: bool = False) -> str:
    pool = pools.get(form.operands[0].size if form.operands and form.operands[0].kind == "r"
                     else 4, POOL[4])
    ops = []
    for t in form.operands:
        p = pools.get(t.size, POOL[4]) if t.kind == "r" else pool
        ops.append(_operand(t, form, k, chain, p, chase))
    return f"{form.mnemonic} {', '.join(ops)}".strip()


def example(form: Form) -> str:
    """One instruction of the form, as the benchmarks write it (`add ebx, ebx`)."""
    return instruction(form, 0, False, _pools((form,)))


def _pools(unit: tuple[Form, ...]) -> dict[int, tuple[str, ...]]:
    avoid: set[str] = set()
    for form in unit:
        avoid |= _implicit(form)
    return {size: _pool(size, avoid) for size in POOL}


def _copies(bench: Bench, chain: bool, n: int) -> list[str]:
    if not chain and bench.independent is not None:
        bench = replace(bench, unit=bench.independent, independent=None)
    pools = _pools(bench.unit)
    chase = _chaser(bench)
    prefix = ["DB " + ", ".join(["66h"] * bench.setup.prefixes66)] \
        if bench.setup.prefixes66 else []
    lines = []
    for k in range(n):
        for j, form in enumerate(bench.unit):
            lines += (prefix if j == 0 else []) + [
                instruction(form, k, chain, pools, chase=form is chase)]
    return lines


# ---- the listing --------------------------------------------------------------------------

def _listing(bench: Bench, body: list[str], mmx: bool) -> str:
    setup = bench.setup
    pools = _pools(bench.unit)
    x87 = any(f.mnemonic.startswith("f") for f in bench.unit)
    values = ", ".join(_real_text(v) for v in reversed(setup.st_values))
    chase = _chaser(bench)
    cell = "cell" if chase is None or chase.mnemonic == "mov" else \
        str(_IDENTITY[chase.mnemonic])
    lines = [".586", ".MMX" if mmx else "", ".MODEL FLAT", ".DATA", "ALIGN 32",
             "area DB 512 DUP(0)", "area2 DB 512 DUP(0)", "ALIGN 32", f"cell DD {cell}",
             f"stv REAL10 {values}", f"cw DW {_control_word(setup.precision)}",
             "spsave DD 0",
             ".CODE", "bench PROC"]
    # 1 everywhere and EDX 0: every chain stays put (DIV: 1/1, MUL 1*1, shifts by CL = 1)
    regs = {"eax": 1, "ebx": 1, "ecx": 1, "edx": 0, "edi": 1, "ebp": 1}
    regs.update(dict(setup.registers))
    lines += [f"    mov {r}, {v}" for r, v in regs.items()]
    if chase is not None:
        lines.append(f"    mov {_FULL.get(pools[4][0], pools[4][0])}, OFFSET cell")
    lines += ["    mov esi, OFFSET area"]
    if any(f.mnemonic in STRING for f in bench.unit):
        lines.append("    mov edi, OFFSET area2")
    if x87:
        lines += ["    fninit", "    fldcw cw"]
        lines += [f"    fld tbyte ptr stv+{10 * i}" for i in range(8)]
    if setup.stack_room:  # 4 KB of zeroed, cached stack (read after it is written)
        lines += ["    mov [spsave], esp", "    lea edi, [esp-4096]", "    mov ecx, 1024",
                  "    xor eax, eax", "    cld", "    rep stosd", "    lea esi, [esp-4096]",
                  "    mov ecx, 1024", "    rep lodsd", "    sub esp, 2048", "    mov eax, 1",
                  "    mov ecx, 1", "    mov edi, 1", "    mov esi, OFFSET area"]
    lines += ["    cld", f"; PMMX-BEGIN {REGION}", *[f"    {b}" for b in body], "; PMMX-END",
              "    cld"]
    if setup.stack_room:
        lines.append("    mov esp, [spsave]")
    if x87:
        lines.append("    fninit")
    if mmx:
        lines.append("    emms")
    lines += ["    ret", "bench ENDP", "END bench"]
    return "\n".join(line for line in lines if line) + "\n"


def _real_text(value: float | Fraction) -> str:
    """A REAL10 initializer: a float's repr, or a dyadic Fraction's exact decimal (which
    the assembler turns back into exactly that 80-bit number)."""
    if not isinstance(value, Fraction):
        return repr(float(value))
    n = value.denominator.bit_length() - 1
    if value.denominator != 1 << n:
        raise ValueError(f"{value} is not dyadic")
    digits = str(abs(value.numerator) * 5 ** n).rjust(n + 1, "0")
    sign = "-" if value < 0 else ""
    return f"{sign}{digits[:len(digits) - n]}.{digits[len(digits) - n:] or '0'}"


def _control_word(precision: int | None) -> str:
    pc = {24: 0, 53: 2, 64: 3}.get(precision or 64, 3)
    return f"{0x007F | (pc << 8):04X}h"


def _clocks(bench: Bench, chain: bool, n: int, options: Options) -> int:
    mmx = options.description.has_mmx
    text = _listing(bench, _copies(bench, chain, n), mmx)
    program = assemble_text(text, f"<latency {bench.name}>")
    timeline, _ = time_call(program, "bench", options=options, warm=True)
    return summarize(timeline, REGION).clocks


def measure(bench: Bench, options: Options | None = None) -> Result:
    """L and T of the bench's unit on the model (clocks per unit)."""
    options = options or Options()
    n = UNROLL

    def per_unit(chain: bool) -> float:
        return (_clocks(bench, chain, 2 * n, options) - _clocks(bench, chain, n, options)) / n

    latency = per_unit(True) if bench.latency else None
    throughput = per_unit(False) if bench.throughput else None
    return Result(latency, throughput)


def with_setup(bench: Bench, **changes) -> Bench:
    return replace(bench, setup=replace(bench.setup, **changes))
