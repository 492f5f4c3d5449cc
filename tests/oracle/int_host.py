"""Run integer instructions on the host CPU and compare them with `pentsim.isa.alu`.

Why: in 64-bit mode the host executes 8-, 16- and 32-bit ALU instructions exactly as a
Pentium does (a 32-bit write zero-extends the 64-bit register, so only the low 32 bits are
read back). Expected values come from the host only, never from our own code.

Each case is a record of input registers and EFLAGS. `run` loads EAX, ECX and EDX, sets
EFLAGS with ``push``/``popfq``, executes the snippet, saves EFLAGS with ``pushfq`` before
anything else can touch it, then stores the registers. A whole batch is one native call.

Record layout (`STRIDE` bytes):

    +0  EAX  +4  ECX  +8  EDX  +16 EFLAGS (qword)     inputs
    +24 EAX  +28 ECX  +32 EDX  +40 EFLAGS (qword)     outputs

Only the six status flags are ever loaded (plus the always-one bit 1): TF would trap, DF
would break the caller's ABI and AC could fault.

The rest of this module is the catalogue both `test_int_oracle.py` and `tools/sweep_int.py`
iterate over. Each `OpSpec` is one instruction form: its assembly text, its operand sizes,
how to draw inputs, and a model that asks `alu` for the expected registers and flags. A
model also says which bits to compare, so undefined flags and unwritten register bits are
left out.
"""

from __future__ import annotations

import functools
import itertools
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from pentsim.isa import alu
from tests.oracle.jit import HostFunction

STRIDE = 48
RECORD = np.dtype(
    {
        "names": ["eax", "ecx", "edx", "eflags", "out_eax", "out_ecx", "out_edx", "out_eflags"],
        "formats": ["<u4", "<u4", "<u4", "<u8", "<u4", "<u4", "<u4", "<u8"],
        "offsets": [0, 4, 8, 16, 24, 28, 32, 40],
        "itemsize": STRIDE,
    }
)
_PROLOGUE = (
    "mov eax, dword ptr [rdi]; mov ecx, dword ptr [rdi+4]; mov edx, dword ptr [rdi+8];"
    "push qword ptr [rdi+16]; popfq"
)
_EPILOGUE = (
    "pushfq; pop qword ptr [rdi+40];"
    "mov dword ptr [rdi+24], eax; mov dword ptr [rdi+28], ecx; mov dword ptr [rdi+32], edx"
)
_ALWAYS_ONE = 0x2
M32 = 0xFFFFFFFF
MASK = {8: 0xFF, 16: 0xFFFF, 32: M32}
REGS = {8: ("al", "cl", "dl"), 16: ("ax", "cx", "dx"), 32: ("eax", "ecx", "edx")}
FLAG_NAMES = {alu.CF: "CF", alu.PF: "PF", alu.AF: "AF", alu.ZF: "ZF", alu.SF: "SF", alu.OF: "OF"}


@functools.cache
def _function(snippet: str) -> HostFunction:
    return HostFunction(_PROLOGUE, snippet, _EPILOGUE, STRIDE)


def run(
    snippet: str, eax: np.ndarray, ecx: np.ndarray, edx: np.ndarray, eflags: np.ndarray
) -> np.ndarray:
    """Execute `snippet` once per input state on the host; return the RECORD array.

    The snippet may use EAX, ECX and EDX (and their 8/16-bit parts) but not RDI or RSI,
    which drive the loop.
    """
    records = np.zeros(len(eax), RECORD)
    records["eax"], records["ecx"], records["edx"] = eax, ecx, edx
    records["eflags"] = (np.asarray(eflags, np.uint64) & alu.STATUS) | _ALWAYS_ONE
    done = _function(snippet)(records.view(np.uint8).reshape(-1, STRIDE))
    return done.reshape(-1).view(RECORD)


# ---------------------------------------------------------------------------------------------
# Inputs


@dataclass(frozen=True)
class Inputs:
    """One batch of input states: uint32 registers, uint64 EFLAGS."""

    eax: np.ndarray
    ecx: np.ndarray
    edx: np.ndarray
    eflags: np.ndarray


_EDGES = (
    0, 1, 2, 0xF, 0x10, 0x7F, 0x80, 0x81, 0xFE, 0xFF, 0x100, 0x7FFF, 0x8000, 0x8001, 0xFFFE,
    0xFFFF, 0x10000, 0x7FFFFFFF, 0x80000000, 0x80000001, 0xFFFFFFFE, 0xFFFFFFFF,
)  # fmt: skip
COUNTS = (*range(34), 63, 64, 255)
_ALL_STATUS = tuple(v for v in range(0x1000) if not v & ~alu.STATUS)  # all 64 combinations
_M64 = (1 << 64) - 1


def edges(size: int) -> list[int]:
    """Boundary values of a `size`-bit operand: 0, 1, 0x7f, 0x80, 0xff, ..., all ones."""
    return sorted({v & MASK[size] for v in _EDGES})


def operands(rng: np.random.Generator, n: int, size: int) -> np.ndarray:
    """n `size`-bit operands (uint64): uniform, boundary values, boundary values nudged by ±3."""
    edge = rng.choice(np.array(edges(size), np.int64), n)
    nudged = edge + rng.integers(-3, 4, n)
    uniform = rng.integers(0, 1 << size, n, dtype=np.int64)
    pick = rng.integers(0, 10, n)
    return (np.where(pick < 4, uniform, np.where(pick < 7, edge, nudged)) & MASK[size]).astype(
        np.uint64
    )


def _junk(rng: np.random.Generator, n: int, size: int = 0) -> np.ndarray:
    """Random register bits above the low `size` bits."""
    return rng.integers(0, 1 << 32, n, dtype=np.uint64) & np.uint64(M32 ^ MASK.get(size, 0))


def _status(rng: np.random.Generator, n: int, size: int = 0) -> np.ndarray:
    return rng.integers(0, 1 << 12, n, dtype=np.uint64) & np.uint64(alu.STATUS)


def _counts(rng: np.random.Generator, n: int, size: int) -> np.ndarray:
    small = rng.integers(0, 41, n, dtype=np.uint64)
    byte = rng.integers(0, 256, n, dtype=np.uint64)
    return np.where(rng.integers(0, 2, n) == 0, small, byte) | _junk(rng, n, 8)


def _defined_double_counts(counts: np.ndarray, size: int) -> np.ndarray:
    """For 16-bit SHLD/SHRD, move masked counts 17..31 (undefined) down to 1..15."""
    if size == 32:
        return counts
    return np.where((counts & np.uint64(31)) > 16, counts - np.uint64(16), counts)


@dataclass(frozen=True)
class Column:
    """How one input (EAX, ECX, EDX or EFLAGS) is drawn.

    A batch starts with every combination of the columns' `grid` values; `sample` draws the
    rest and the bits the grid leaves alone. A grid value sets only the bits in `fixed(size)`,
    so the bits above an 8-bit operand, or the flags beside CF, stay random.
    """

    grid: Callable[[int], Sequence[int]]
    sample: Callable[[np.random.Generator, int, int], np.ndarray]
    fixed: Callable[[int], int]


OPERAND = Column(edges, lambda rng, n, size: operands(rng, n, size) | _junk(rng, n, size), MASK.get)
SOME_OPERAND = Column(  # a smaller grid, for the third operand of SHLD/SHRD
    lambda size: (0, 1 << (size - 1), MASK[size]), OPERAND.sample, MASK.get
)
COUNT = Column(lambda size: COUNTS, _counts, lambda size: 0xFF)
DOUBLE_COUNT = Column(
    lambda size: [int(c) for c in _defined_double_counts(np.array(COUNTS, np.uint64), size)],
    lambda rng, n, size: _defined_double_counts(_counts(rng, n, size), size),
    lambda size: 0xFF,
)
JUNK = Column(lambda size: (0,), _junk, lambda size: 0)
CARRY = Column(lambda size: (0, alu.CF), _status, lambda size: alu.CF)
ANY_FLAGS = Column(lambda size: _ALL_STATUS, _status, lambda size: alu.STATUS)

InputFn = Callable[[np.random.Generator, int, int], Inputs]


def columns(eax: Column, ecx: Column, edx: Column, eflags: Column) -> InputFn:
    """Inputs `(rng, size, n)`: at least n cases, the full grid first, then random ones."""
    cols = (eax, ecx, edx, eflags)

    def inputs(rng: np.random.Generator, size: int, n: int) -> Inputs:
        grid = np.array(list(itertools.product(*(c.grid(size) for c in cols))), np.uint64)
        total = max(n, len(grid))
        drawn = []
        for i, col in enumerate(cols):
            value = col.sample(rng, total, size).astype(np.uint64)
            head = value[: len(grid)] & np.uint64(_M64 ^ col.fixed(size))
            value[: len(grid)] = head | grid[:, i]
            drawn.append(value)
        return Inputs(*(v.astype(np.uint32) for v in drawn[:3]), drawn[3])

    return inputs


def divide_inputs(signed: bool) -> InputFn:
    """Non-faulting DIV/IDIV cases only (a #DE would kill this process).

    Quotient and divisor come first (the grid of boundary values, then random ones), then a
    remainder smaller than the divisor with the dividend's sign; the dividend is built from
    the three, so the quotient always fits.
    """

    def inputs(rng: np.random.Generator, size: int, n: int) -> Inputs:
        pairs = list(itertools.product(edges(size), [e for e in edges(size) if e]))
        extra = max(0, n - len(pairs))
        pairs += zip(
            operands(rng, extra, size).tolist(), operands(rng, extra, size).tolist(), strict=True
        )
        fractions = rng.random(len(pairs)).tolist()
        dividends, divisors = [], []
        for (q, d), f in zip(pairs, fractions, strict=True):
            d = d or 1
            if signed:
                q, d = alu.to_signed(q, size), alu.to_signed(d, size)
            r = min(int(f * abs(d)), abs(d) - 1)
            if signed and (q * d < 0 or (q == 0 and f < 0.5)):
                r = -r
            dividends.append((q * d + r) & ((1 << 2 * size) - 1))
            divisors.append(d & MASK[size])
        return divide_case(rng, size, dividends, divisors)

    return inputs


def divide_case(
    rng: np.random.Generator, size: int, dividends: Sequence[int], divisors: Sequence[int]
) -> Inputs:
    """Registers for `div/idiv C`: the 2*size-bit dividend in AX, DX:AX or EDX:EAX, the divisor
    in CL, CX or ECX, random bits everywhere else. The caller vouches that none faults."""
    n = len(dividends)
    dividend = np.array(dividends, np.uint64)
    wide = 16 if size == 8 else size  # AX holds the whole 8-bit dividend
    low = dividend & np.uint64((1 << wide) - 1)
    high = dividend >> np.uint64(wide) if size > 8 else np.zeros(n, np.uint64)
    return Inputs(
        (low | _junk(rng, n, wide)).astype(np.uint32),
        (np.array(divisors, np.uint64) | _junk(rng, n, size)).astype(np.uint32),
        (high | _junk(rng, n, size if size > 8 else 0)).astype(np.uint32),
        _status(rng, n),
    )


# ---------------------------------------------------------------------------------------------
# Models: (size, eax, ecx, edx, eflags) -> the expected (EAX, ECX, EDX, EFLAGS) and the bits of
# each to compare.


@dataclass(frozen=True)
class Expected:
    values: tuple[int, int, int, int]
    masks: tuple[int, int, int, int]


Model = Callable[[int, int, int, int, int], Expected]


def _flags(
    rule: alu.FlagRule | None, a: int, b: int, r: int, size: int, eflags: int
) -> tuple[int, int]:
    """Expected EFLAGS, and the mask of bits to compare (undefined ones left out)."""
    if rule is None:
        return eflags, alu.STATUS
    writes = rule.writes_for(b)
    value = (eflags & ~writes) | rule.flags(a, b, r, size, eflags & 1) if writes else eflags
    return value, alu.STATUS & ~rule.undefined_for(size, b)


def _into_a(size: int, r: int, flags: tuple[int, int]) -> Expected:
    return Expected((r, 0, 0, flags[0]), (MASK[size], 0, 0, flags[1]))


def binary(name: str, fn: Callable[..., int], keep: bool = False, count: bool = False) -> Model:
    """`op A, C` (or `op A, CL` if `count`): A = fn(a, c, size[, cf]); `keep`: A unchanged."""
    rule = alu.FLAG_RULES[name]
    uses_cf = name in ("adc", "sbb", "rcl", "rcr")

    def model(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
        m = MASK[size]
        a, b = eax & m, ecx & (0xFF if count else m)
        r = fn(a, b, size, eflags & 1) if uses_cf else fn(a, b, size)
        return _into_a(size, a if keep else r, _flags(rule, a, b, r, size, eflags))

    return model


def unary(name: str, fn: Callable[[int, int], int]) -> Model:
    """`op A`: A = fn(a, size). NOT has no flag rule: EFLAGS must not change."""
    rule = alu.FLAG_RULES.get(name)

    def model(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
        a = eax & MASK[size]
        r = fn(a, size)
        return _into_a(size, r, _flags(rule, a, 1, r, size, eflags))

    return model


def double_shift(name: str, fn: Callable[[int, int, int, int], int]) -> Model:
    """`shld/shrd A, D, CL`."""
    rule = alu.FLAG_RULES[name]

    def model(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
        m = MASK[size]
        a, count = eax & m, ecx & 0xFF
        r = fn(a, edx & m, count, size)
        return _into_a(size, r, _flags(rule, a, count, r, size, eflags))

    return model


def widening(name: str, fn: Callable[[int, int, int], int]) -> Model:
    """`mul C` / `imul C`: AX = AL*CL, DX:AX = AX*CX, EDX:EAX = EAX*ECX."""
    rule = alu.FLAG_RULES[name]

    def model(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
        m = MASK[size]
        a, b = eax & m, ecx & m
        p = fn(a, b, size)
        f, fm = _flags(rule, a, b, p, size, eflags)
        if size == 8:
            return Expected((p, 0, 0, f), (0xFFFF, 0, 0, fm))
        return Expected((p & m, 0, p >> size, f), (m, 0, m, fm))

    return model


def imul3(imm: int) -> Model:
    """`imul A, C, imm`: A = C * imm (the immediate sign-extended to the operand size)."""
    rule = alu.FLAG_RULES["imul"]

    def model(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
        a, b = ecx & MASK[size], imm & MASK[size]
        r = alu.imul(a, b, size)
        return _into_a(size, r, _flags(rule, a, b, r, size, eflags))

    return model


def divide(fn: Callable[[int, int, int], tuple[int, int]]) -> Model:
    """`div C` / `idiv C`: AL, AH = AX / CL; AX, DX = DX:AX / CX; EAX, EDX = EDX:EAX / ECX.

    All six status flags are undefined (`alu.DIV_UNDEFINED`), so none are compared.
    """
    fmask = alu.STATUS & ~alu.DIV_UNDEFINED

    def model(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
        m = MASK[size]
        dividend = eax & 0xFFFF if size == 8 else (edx & m) << size | (eax & m)
        q, r = fn(dividend, ecx & m, size)
        if size == 8:
            return Expected((r << 8 | q, 0, 0, eflags), (0xFFFF, 0, 0, fmask))
        return Expected((q, 0, r, eflags), (m, 0, m, fmask))

    return model


def flagless(reg: int, mask: int | None, fn: Callable[[int, int, int, int, int], int]) -> Model:
    """An instruction that writes one register (0 = A, 1 = C, 2 = D) and no flags: the bits
    in `mask` (None: the operand size) become fn(size, eax, ecx, edx, eflags)."""

    def model(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
        values, masks = [0, 0, 0, eflags], [0, 0, 0, alu.STATUS]
        values[reg] = fn(size, eax, ecx, edx, eflags)
        masks[reg] = MASK[size] if mask is None else mask
        return Expected((*values,), (*masks,))  # type: ignore[arg-type]

    return model


# ---------------------------------------------------------------------------------------------
# The catalogue


@dataclass(frozen=True)
class OpSpec:
    """One instruction form under test. `asm` names the A, C and D registers at the operand
    size as {a}, {c}, {d} (al/ax/eax, ...)."""

    name: str
    asm: str
    sizes: tuple[int, ...]
    model: Model
    inputs: InputFn

    def snippet(self, size: int) -> str:
        return self.asm.format(**dict(zip("acd", REGS[size], strict=True)))


ALL = (8, 16, 32)
_TWO = columns(OPERAND, OPERAND, JUNK, CARRY)
_ONE = columns(OPERAND, JUNK, JUNK, CARRY)
_SHIFT = columns(OPERAND, COUNT, JUNK, CARRY)
_DOUBLE = columns(OPERAND, DOUBLE_COUNT, SOME_OPERAND, CARRY)
_FLAGS = columns(JUNK, JUNK, JUNK, ANY_FLAGS)
_BINARY = {"add": alu.add, "adc": alu.adc, "sub": alu.sub, "sbb": alu.sbb}
_BINARY |= {"and": alu.and_, "or": alu.or_, "xor": alu.xor, "imul": alu.imul}
_UNARY = {"inc": alu.inc, "dec": alu.dec, "neg": alu.neg, "not": alu.not_}
_SHIFTS = {"shl": alu.shl, "sal": alu.shl, "shr": alu.shr, "sar": alu.sar}
_SHIFTS |= {"rol": alu.rol, "ror": alu.ror, "rcl": alu.rcl, "rcr": alu.rcr}
IMUL3_IMMEDIATES = {16: (-32768, -129, -128, -1, 0, 1, 3, 127, 128, 0x7FFF)}
IMUL3_IMMEDIATES[32] = (*IMUL3_IMMEDIATES[16], 0x12345678, -0x80000000, 0x7FFFFFFF)
_EXTENSIONS = (  # name, asm, sizes, written register, its compared bits, value
    ("cbw", "cbw", (16,), 0, None, lambda s, a, c, d, f: alu.cbw(a & 0xFF)),
    ("cwde", "cwde", (32,), 0, None, lambda s, a, c, d, f: alu.cwde(a & 0xFFFF)),
    ("cwd", "cwd", (16,), 2, None, lambda s, a, c, d, f: alu.cwd(a & 0xFFFF)),
    ("cdq", "cdq", (32,), 2, None, lambda s, a, c, d, f: alu.cdq(a)),
    ("movzx8", "movzx {a}, cl", (16, 32), 0, None, lambda s, a, c, d, f: alu.movzx(c, 8)),
    ("movzx16", "movzx eax, cx", (32,), 0, None, lambda s, a, c, d, f: alu.movzx(c, 16)),
    ("movsx8", "movsx {a}, cl", (16, 32), 0, None, lambda s, a, c, d, f: alu.movsx(c, 8, s)),
    ("movsx16", "movsx eax, cx", (32,), 0, None, lambda s, a, c, d, f: alu.movsx(c, 16, 32)),
)


def _cmc(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
    """CMC: CF complemented, every other flag kept (Intel SDM Vol. 2, "CMC")."""
    return Expected((0, 0, 0, eflags ^ alu.CF), (0, 0, 0, alu.STATUS))


def _bt(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
    """`bt A, C`: CF = bit (C mod size) of A (`alu.bit_offset`, `alu.flags_bt`); A kept."""
    _, n = alu.bit_offset(ecx, size, True)
    bit = (eax & MASK[size]) >> n & 1
    f, fm = _flags(alu.FLAG_RULES["bt"], 0, 0, bit, size, eflags)
    return Expected((eax, 0, 0, f), (MASK[size], 0, 0, alu.CF))


def _bitscan(fn: Callable[[int], int]) -> Model:
    """`bsf/bsr A, C`: A = the index of C's lowest/highest set bit; C = 0: ZF, A kept."""

    def model(size: int, eax: int, ecx: int, edx: int, eflags: int) -> Expected:
        c = ecx & MASK[size]
        r = fn(c) if c else eax & MASK[size]
        f, _ = _flags(alu.FLAG_RULES["bsf"], c, 0, 0, size, eflags)
        return Expected((r, 0, 0, f), (MASK[size], 0, 0, alu.ZF))

    return model


def _setcc(cc: str) -> Model:
    return flagless(0, 0xFF, lambda s, a, c, d, f: int(alu.condition(cc, f)))


def _catalogue() -> list[OpSpec]:
    specs = [OpSpec(n, f"{n} {{a}}, {{c}}", ALL, binary(n, f), _TWO) for n, f in _BINARY.items()]
    specs[-1] = OpSpec("imul", "imul {a}, {c}", (16, 32), binary("imul", alu.imul), _TWO)
    specs += [
        OpSpec("cmp", "cmp {a}, {c}", ALL, binary("cmp", alu.sub, keep=True), _TWO),
        OpSpec("test", "test {a}, {c}", ALL, binary("test", alu.and_, keep=True), _TWO),
    ]
    specs += [OpSpec(n, f"{n} {{a}}", ALL, unary(n, f), _ONE) for n, f in _UNARY.items()]
    specs += [
        OpSpec(n, f"{n} {{a}}, cl", ALL, binary(n, f, count=True), _SHIFT)
        for n, f in _SHIFTS.items()
    ]
    specs += [
        OpSpec(n, f"{n} {{a}}, {{d}}, cl", (16, 32), double_shift(n, f), _DOUBLE)
        for n, f in (("shld", alu.shld), ("shrd", alu.shrd))
    ]
    specs += [
        OpSpec("mul", "mul {c}", ALL, widening("mul", alu.mul), _TWO),
        OpSpec("imul_wide", "imul {c}", ALL, widening("imul_wide", alu.imul_wide), _TWO),
    ]
    for imm in IMUL3_IMMEDIATES[32]:
        sizes = (16, 32) if imm in IMUL3_IMMEDIATES[16] else (32,)
        specs.append(OpSpec(f"imul3 {imm}", f"imul {{a}}, {{c}}, {imm}", sizes, imul3(imm), _TWO))
    specs += [
        OpSpec("div", "div {c}", ALL, divide(alu.div), divide_inputs(signed=False)),
        OpSpec("idiv", "idiv {c}", ALL, divide(alu.idiv), divide_inputs(signed=True)),
    ]
    specs += [
        OpSpec(name, asm, sizes, flagless(reg, mask, fn), _TWO)
        for name, asm, sizes, reg, mask, fn in _EXTENSIONS
    ]
    specs.append(OpSpec("cmc", "cmc", (32,), _cmc, _FLAGS))
    specs.append(OpSpec("bt", "bt {a}, {c}", (16, 32), _bt, _SHIFT))
    specs += [OpSpec(n, f"{n} {{a}}, {{c}}", (16, 32), _bitscan(f), _TWO)
              for n, f in (("bsf", alu.bsf), ("bsr", alu.bsr))]
    for cc in alu.CONDITION_CODES:
        jump = f"mov eax, 1; j{cc} jcc_taken; mov eax, 0; jcc_taken:"
        specs.append(OpSpec(f"set{cc}", f"set{cc} al", (8,), _setcc(cc), _FLAGS))
        specs.append(OpSpec(f"j{cc}", jump, (32,), _setcc(cc), _FLAGS))
    return specs


SPECS: dict[str, OpSpec] = {spec.name: spec for spec in _catalogue()}


# ---------------------------------------------------------------------------------------------
# Checking


def _flag_names(bits: int) -> str:
    return " ".join(name for bit, name in FLAG_NAMES.items() if bits & bit) or "-"


@dataclass(frozen=True)
class Mismatch:
    """One case where the host and the model disagree on a compared bit."""

    snippet: str
    inputs: tuple[int, int, int, int]
    got: tuple[int, int, int, int]
    expected: Expected | str  # a string: the model raised where the host did not

    def __str__(self) -> str:
        eax, ecx, edx, fl = self.inputs
        head = f"{self.snippet}: eax={eax:#010x} ecx={ecx:#010x} edx={edx:#010x}"
        head += f" [{_flag_names(fl)}]"
        if isinstance(self.expected, str):
            return f"{head}: model raised {self.expected}"
        diffs = []
        for reg, got, want, mask in zip(
            ("eax", "ecx", "edx"), self.got, self.expected.values, self.expected.masks, strict=False
        ):
            if (got ^ want) & mask:
                diffs.append(f"{reg} host {got & mask:#x} model {want & mask:#x}")
        fmask = self.expected.masks[3]
        if (self.got[3] ^ self.expected.values[3]) & fmask:
            host, model = self.got[3] & fmask, self.expected.values[3] & fmask
            diffs.append(f"flags host [{_flag_names(host)}] model [{_flag_names(model)}]")
        return f"{head}: " + "; ".join(diffs)


@dataclass(frozen=True)
class Result:
    spec: str
    size: int
    cases: int
    failures: int
    examples: tuple[Mismatch, ...]  # the first few


def check(spec: OpSpec, size: int, inputs: Inputs, keep: int = 5) -> Result:
    """Run `inputs` on the host and through the model; count the cases that disagree."""
    snippet = spec.snippet(size)
    rec = run(snippet, inputs.eax, inputs.ecx, inputs.edx, inputs.eflags)
    ins = zip(*(rec[k].tolist() for k in ("eax", "ecx", "edx", "eflags")), strict=True)
    outs = zip(
        *(rec[k].tolist() for k in ("out_eax", "out_ecx", "out_edx", "out_eflags")), strict=True
    )
    failures, examples = 0, []
    for i, o in zip(ins, outs, strict=True):
        try:
            want: Expected | str = spec.model(size, *i)
        except alu.DivideError as error:
            want = repr(error)
        if isinstance(want, str) or any(
            (g ^ v) & m for g, v, m in zip(o, want.values, want.masks, strict=True)
        ):
            failures += 1
            if len(examples) < keep:
                examples.append(Mismatch(snippet, i, o, want))
    return Result(spec.name, size, len(rec), failures, tuple(examples))


def check_random(spec: OpSpec, size: int, n: int, seed: int) -> Result:
    """`check` on at least n inputs drawn for (spec, size) from a fixed seed."""
    rng = np.random.default_rng([seed, zlib.crc32(spec.name.encode()), size])
    return check(spec, size, spec.inputs(rng, size, n))
