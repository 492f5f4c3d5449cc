"""InstLatX86 measurement files: read them, turn each line into a benchmark, compare.

A line names what the tool measured in its own notation (`ADD r32, imm8`, `IMUL r8 (ah)`,
`MOV r8,[m8]+MOV [m8],r8`, `FDIV80 (0.0l/x)`, ` 3x 0x66 NOP`). `benchmark()` reads that
notation into a `Bench` (forms, operand values, x87 precision) or says why the line is not
compared: a line whose cost is the test board's rather than the core's (stores and PUSHes to
memory, LOCKed and implicitly locked forms, REP bandwidths), one whose benchmark the file
does not describe, or one with an instruction pentsim does not have. `compare()` runs every
compared line on a model and `report()` prints model against measured with the share within
0.1 clock (or 5 % above 2 clocks) and the mean absolute percentage error.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, replace
from fractions import Fraction
from pathlib import Path

from pentsim.exec.state import FNINIT_CW
from pentsim.isa import f80
from pentsim.latency.bench import Bench, Result, Setup, bench_for, measure
from pentsim.latency.forms import Form, parse_form
from pentsim.masm.errors import PentsimError
from pentsim.timing import Options

_LINE = re.compile(r"^\s*(\d+)\s+(\w+)\s*:(.*?)\s+(?:L:\s*(.*?)\s+T:\s*(.*?)|(BW in L1D:.*))\s*$")
_CLOCKS = re.compile(r"=\s*([\d.]+)c")
TOLERANCE, RELATIVE, RELATIVE_ABOVE = 0.1, 0.05, 2.0


@dataclass(frozen=True)
class Measured:
    index: int
    name: str  # as the file writes it
    latency: float | None  # clocks; None where the file has no latency ([no true dep.] …)
    throughput: float | None
    note: str = ""  # what the file says instead of a number


@dataclass(frozen=True)
class Line:
    """One measured line and what pentsim does with it."""

    measured: Measured
    bench: Bench | None  # None: not compared
    reason: str = ""  # why not compared ("excluded: …" or "not supported: …")
    result: Result | None = None


def read(path: str | Path) -> list[Measured]:
    """The measured lines of an InstLatX86 file (header and footer lines are skipped)."""
    try:
        text = Path(path).read_text(encoding="latin-1")
    except OSError as e:
        raise PentsimError(f"cannot read {path}: {e.strerror}") from None
    out = []
    for raw in text.splitlines():
        m = _LINE.match(raw)
        if not m:
            continue
        index, name = int(m[1]), m[3].strip()
        if m[6]:
            out.append(Measured(index, name, None, None, m[6].strip()))
            continue
        lat, thr = _clocks(m[4]), _clocks(m[5])
        note = "; ".join(x.strip("[] ") for x in (m[4], m[5]) if x.startswith("["))
        out.append(Measured(index, name, lat, thr, note))
    if not out:
        raise PentsimError(f"{path}: no InstLatX86 measurement lines found",
                           "a line looks like '  72 X86   :ADD r32, r32   L: 5.99ns= 1.0c  "
                           "T: 2.99ns= 0.50c'")
    return out


def _clocks(field: str) -> float | None:
    m = _CLOCKS.search(field)
    return float(m[1]) if m else None


# ---- what each line measured --------------------------------------------------------------

_STORE = re.compile(r"^(MOV \[m\d+( \+ \d+)?\], ?r\d+|PUSH\w*( .*)?|STOS[BWD]|MOVS[BWD]|"
                    r"POP \[m\d+\])$")
_IMPLICIT = re.compile(r"^(I?MUL|I?DIV) (r\d+)\s*\((\w+)\)$")
_DIVIDE = re.compile(r"^(I?DIV) (r\d+) (.*)$")
_X87_PRECISION = re.compile(r"^(FDIV|FSQRT)(32|64|80)\s*(.*)$")
_PREFIX_NOP = re.compile(r"^(?:(\d+)x )?0x66 NOP$")
_POPS = {"pop", "popa", "popad", "popf", "popfd"}
# Single string reads and POPA/POPAD without PUSHA: each copy reads memory the one before
# did not, and the measured excess is the board's L2 fill time (timing-rules.md finding 10).
_STREAMS = re.compile(r"^(LODS|SCAS|CMPS)[BWD]$|^POPAD?$")
# FSIN/FCOS lines: the function, its argument, and whether an FADD restores the argument
TRIG_LINE = re.compile(r"^(FSIN|FCOS)80 \(([^)]*)\)\s*(\+\s*FADD)?$")


def benchmark(name: str) -> tuple[Bench | None, str]:
    """The benchmark a line's name describes, or None and why it is not compared."""
    n = " ".join(name.split())
    if n.startswith("LOCK ") or re.match(r"XCHG r\d+, \[m\d+\]", n):
        return None, "excluded: LOCKed (XCHG with memory is implicitly locked): ~30 clocks " \
                     "of the test machine's bus"
    parts = [p.strip() for p in re.split(r"\s*\+\s*(?![^\[]*\])|,\s*(?=FXCH)", n) if p.strip()]
    if _STORE.match(n) and len(parts) == 1:
        return None, "excluded: a store to memory (~7.6 clocks there: the board's write path)"
    if _STREAMS.match(n):
        return None, "excluded: streams through more memory than L1 holds (the excess over " \
                     "the table is about one 27-clock L2 line fill per 32 bytes read: the " \
                     "board's L2; docs/timing-rules.md finding 10)"
    if m := _PREFIX_NOP.match(n):
        return Bench((parse_form("NOP"),), Setup(prefixes66=int(m[1] or 1)),
                     latency=False), ""
    if m := _IMPLICIT.match(n):  # IMUL r8 (ah): the operand is AH
        return bench_for(parse_form(f"{m[1]} {m[3]}")), ""
    if m := _DIVIDE.match(n):
        return _divide(m[1], m[2], m[3])
    if m := _X87_PRECISION.match(n):
        return _x87_precision(m[1], int(m[2]), m[3])
    if m := TRIG_LINE.match(n):
        return _trig(m[1], m[2], bool(m[3]))
    if n == "FMUL st(2i) FADD st(2i+1)":
        return None, "not compared: the file does not give the register pattern of its " \
                     "two interleaved chains"
    if n.startswith("CPUID"):  # CPUID overwrites EAX: each copy sets the leaf first
        eax = int(re.search(r"EAX = (\d+)", n)[1])
        return Bench((parse_form(f"MOV eax, {eax}"), parse_form("CPUID")), Setup()), ""
    if n == "CMPXCHG8B":
        return _plain("CMPXCHG8B m64")
    if n.endswith("(st = 0.0)"):
        return _plain(n.removesuffix("(st = 0.0)"), Setup(st_values=(0.0,) + (1.5,) * 7))
    if len(parts) > 1:
        return _pair(parts)
    return _plain(n)


def _plain(text: str, setup: Setup | None = None) -> tuple[Bench | None, str]:
    try:
        form = parse_form(text)
    except PentsimError as e:
        return None, f"not supported: {e.message}"
    return bench_for(form, setup or Setup()), ""


def _pair(parts: list[str]) -> tuple[Bench | None, str]:
    """`A + B`: the pair is the unit; a bare mnemonic takes the other part's operands."""
    forms: list[Form] = []
    for part in parts:
        if " " not in part and forms and forms[-1].operands:
            part = part + " " + str(forms[-1]).split(" ", 1)[1]
        try:
            forms.append(parse_form(part))
        except PentsimError as e:
            return None, f"not supported: {e.message}"
    if " " not in parts[0] and len(forms) > 1 and forms[1].operands:  # FMUL + FADD st, st(i)
        forms[0] = parse_form(parts[0] + " " + str(forms[1]).split(" ", 1)[1])
    stack = forms[0].mnemonic in _POPS
    return Bench(tuple(forms), Setup(stack_room=stack)), ""


def _divide(mnemonic: str, operand: str, detail: str) -> tuple[Bench | None, str]:
    """DIV/IDIV lines: `14/ 7b (full)` (dividend / divisor bits), `0 rem.`, `1/1`. Lines
    whose chain also updates AX/DX ('upd') time instructions the file does not name."""
    if "upd" in detail or "/dx" in detail or "/edx" in detail:
        return None, "not compared: the chain also updates the dividend with instructions " \
                     "the file does not name"
    form = parse_form(f"{mnemonic} {operand}")
    if re.match(r"0/", detail.strip()):  # a zero dividend: no chain (T only)
        return Bench((form,), Setup(registers=(("eax", 0),)), latency=False), ""
    return bench_for(form), ""


def _x87_precision(op: str, bits: int, detail: str) -> tuple[Bench | None, str]:
    """FDIV32/64/80 and FSQRT32/64/80: the precision control, and the operands' values."""
    precision = {32: 24, 64: 53, 80: 64}[bits]
    values = list(Setup().st_values)
    text = "FDIV st(i), st" if op == "FDIV" else "FSQRT"
    detail = detail.strip()
    if m := re.fullmatch(r"\((\d+\.\d+)l/x\)", detail):  # the dividend: every ST(i)
        values = [values[0]] + [float(m[1])] * 7
    elif m := re.fullmatch(r"\(x/(\d+\.\d+)l\)", detail):  # the divisor ST(0)
        values[0] = float(m[1])
    elif m := re.fullmatch(r"\((\d+\.\d+)l\)", detail):  # FSQRT's operand: every ST(i)
        values = [float(m[1])] * 8
    return bench_for(parse_form(text), Setup(st_values=tuple(values),
                                             precision=precision)), ""


def _trig(op: str, argument: str, fadd: bool) -> tuple[Bench | None, str]:
    try:
        form = parse_form(op)
    except PentsimError as e:
        return None, f"not supported: {e.message}"
    try:
        x = trig_argument(argument)
    except ValueError as e:
        return None, f"not compared: {e}"
    if not fadd:  # alone only where the result is the argument again: sin 0 = 0, cos x = x
        return Bench((form,), Setup(st_values=(_exact(x),) * 8)), ""
    # "+ FADD" puts the argument back for the next copy: FADD ST, ST(1) with ST(1) holding
    # an r that gives x again (`_restore`), so every copy computes f of the same x
    f = f80.sin if op == "FSIN" else f80.cos
    restore = _restore(x, f(x, FNINIT_CW)[0])
    unit = (form, parse_form("FADD st, st(1)"))
    return Bench(unit, Setup(st_values=(_exact(x), _exact(restore)) + (_exact(x),) * 6)), ""


def trig_argument(text: str) -> int:
    """The argument as an 80-bit number: "Pi/8" or "4Pi" is FLDPI's value times 4 or over 8,
    rounded as the x87 would (exact for powers of two), as a test that loads pi computes it;
    a decimal is the nearest double. ValueError for anything else."""
    t = text.replace("...", "").strip()
    if "Pi" not in t:
        try:
            value = float(t)
        except ValueError:
            raise ValueError(f"the argument {text} is neither a number nor a multiple of Pi") \
                from None
        return f80.from_float(value)
    k, _, d = t.partition("Pi")
    if not re.fullmatch(r"\d*", k) or not re.fullmatch(r"(/\d+)?", d) or d == "/0":
        raise ValueError(f"the argument {text} is not kPi or kPi/d")
    x = f80.pi(FNINIT_CW)[0]
    if k:
        x = f80.mul(x, f80.from_int(int(k))[0], FNINIT_CW)[0]
    if d:
        x = f80.div(x, f80.from_int(int(d[1:]))[0], FNINIT_CW)[0]
    return x


def _restore(x: int, fx: int) -> int:
    """An 80-bit r near x - fx with FADD(fx, r) = x exactly where the addends' precision
    allows it (it does at pi/4, where the argument's class would change), else x - fx."""
    r = f80.sub(x, fx, FNINIT_CW)[0]
    for step in (0, 1, -1, 2, -2, 3, -3):
        if f80.add(fx, r + step, FNINIT_CW)[0] == x:
            return r + step
    return r


def _exact(a: int) -> Fraction:
    """The value of a finite 80-bit encoding."""
    sign, sig, exp = f80.exact(a)
    value = Fraction(sig) * Fraction(2) ** exp
    return -value if sign else value


# ---- comparing ------------------------------------------------------------------------------

def within(model: float, measured: float) -> bool:
    """Within 0.1 clock, or within 5 % when the measurement is above 2 clocks."""
    diff = abs(model - measured)
    return diff <= TOLERANCE + 1e-9 or (measured > RELATIVE_ABOVE and
                                        diff <= RELATIVE * measured + 1e-9)


def compare(lines: Iterable[Measured], options: Options) -> list[Line]:
    out = []
    for m in lines:
        if m.note.startswith("BW in L1D"):
            out.append(Line(m, None, "excluded: a REP string bandwidth, not a per-"
                                     "instruction cost"))
            continue
        bench, reason = benchmark(m.name)
        if bench is None:
            out.append(Line(m, None, reason))
            continue
        bench = _as_measured(bench, m)
        try:
            result = measure(bench, options)
        except PentsimError as e:
            out.append(Line(m, None, f"not supported: {e.message.splitlines()[0]}"))
            continue
        out.append(Line(m, bench, result=result))
    return out


def _as_measured(bench: Bench, m: Measured) -> Bench:
    """Measure only what the file measured (no L where it has none)."""
    return replace(bench, latency=bench.latency and m.latency is not None,
                   throughput=m.throughput is not None)


@dataclass(frozen=True)
class Summary:
    compared: int
    latency_within: int
    latency_count: int
    throughput_within: int
    throughput_count: int
    both_within: int
    latency_mape: float
    throughput_mape: float


def summarize(lines: list[Line]) -> Summary:
    done = [x for x in lines if x.result is not None]
    lat = [(x.result.latency, x.measured.latency) for x in done
           if x.result.latency is not None and x.measured.latency]
    thr = [(x.result.throughput, x.measured.throughput) for x in done
           if x.result.throughput is not None and x.measured.throughput]
    both = sum(1 for x in done if line_ok(x))
    return Summary(len(done), sum(within(a, b) for a, b in lat), len(lat),
                   sum(within(a, b) for a, b in thr), len(thr), both,
                   _mape(lat), _mape(thr))


def line_ok(x: Line) -> bool:
    """Both of the line's measured values (L, T) are matched within the tolerance."""
    r, m = x.result, x.measured
    ok_l = m.latency is None or (r.latency is not None and within(r.latency, m.latency))
    ok_t = m.throughput is None or (r.throughput is not None and
                                    within(r.throughput, m.throughput))
    return ok_l and ok_t


def _mape(pairs: list[tuple[float, float]]) -> float:
    return 100.0 * sum(abs(a - b) / b for a, b in pairs) / len(pairs) if pairs else 0.0


def _num(x: float | None) -> str:
    return f"{x:7.2f}" if x is not None else "      -"


def report(lines: list[Line], cpu: str) -> str:
    """Model against measured, line by line, then the summary and the lines not compared."""
    out = [f"{'#':>4}  {'form':<34} {'measured L':>10} {'T':>7}   {'model L':>7} {'T':>7}  ok"]
    for x in lines:
        if x.result is None:
            continue
        m, r = x.measured, x.result
        out.append(f"{m.index:>4}  {m.name:<34.34} {_num(m.latency):>10} {_num(m.throughput)}"
                   f"   {_num(r.latency)} {_num(r.throughput)}  "
                   f"{'yes' if line_ok(x) else 'NO'}")
    s = summarize(lines)
    out += ["", f"{cpu.upper()} model against the measurements: {s.compared} forms compared",
            f"  both L and T within 0.1 clock (or 5 % above 2 clocks): {s.both_within} "
            f"({_pct(s.both_within, s.compared)})",
            f"  L within: {s.latency_within} of {s.latency_count} "
            f"({_pct(s.latency_within, s.latency_count)}), MAPE {s.latency_mape:.1f} %",
            f"  T within: {s.throughput_within} of {s.throughput_count} "
            f"({_pct(s.throughput_within, s.throughput_count)}), MAPE "
            f"{s.throughput_mape:.1f} %"]
    skipped = [x for x in lines if x.result is None]
    if skipped:
        out += ["", f"not compared ({len(skipped)}):"]
        out += [f"{x.measured.index:>4}  {x.measured.name:<34.34} {x.reason}" for x in skipped]
    return "\n".join(out)


def _pct(a: int, b: int) -> str:
    return f"{100.0 * a / b:.1f} %" if b else "-"
