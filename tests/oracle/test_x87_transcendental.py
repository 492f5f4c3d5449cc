"""The transcendentals' special operands: pentsim.isa.f80 against the host CPU, bit for bit.

Why: for finite operands the host's microcode is no oracle (it rounds its own last bits;
tests/isa/test_f80_transcendental.py checks f80 against an independent decimal
computation instead). What the x87 does with zeros, infinities, NaNs, unsupported
encodings, denormals and out-of-range operands is architectural, and there the host must
agree with f80 exactly, flags included (C2 too, which says "out of range"), under every
control word. Every special operand is crossed with every other for the two-operand forms.

Two finite operands make a finite computation, which belongs to the decimal test; the
host's microcode rounds those its own way (measured by tools/sweep_x87 --transcendental,
the numbers are in f80's docstring). Left out for the same reason: FPTAN of a denormal, which
the host rounds as if tan x were below x.
"""

from __future__ import annotations

import itertools

import pytest

from pentsim.isa import f80
from tests.oracle import x87_host as host
from tests.oracle.jit import IS_X86_64, SKIP_REASON

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)

FLAGS = host.ARITH_FLAGS | f80.C2
NEG = f80.SIGN_BIT

NON_FINITE = (
    0, NEG,  # zeros
    0x7FFF_8000_0000_0000_0000, 0xFFFF_8000_0000_0000_0000,  # infinities
    0x7FFF_C000_0000_0000_1234, 0xFFFF_C000_0000_0000_0000,  # QNaNs (the indefinite)
    0x7FFF_8000_0000_0000_5678, 0xFFFF_A000_0000_0000_0000,  # SNaNs
    0x3FFF_4000_0000_0000_0000, 0x7FFF_0000_0000_0000_0000,  # unnormal, pseudo-infinity
    0x7FFF_4000_0000_0000_0001,  # pseudo-NaN
)
FINITE_EDGES = (
    0x0000_0000_0000_0000_1234, 0x8000_4000_0000_0000_0001,  # denormals
    0x0000_8000_0000_0000_0001,  # a pseudo-denormal
    0x403E_8000_0000_0000_0000, 0xC03E_F000_0000_0000_0000,  # +-2**63 and beyond: FSIN's C2
    0x7FFE_FFFF_FFFF_FFFF_FFFF,  # the largest finite value
    0x4000_8000_0000_0000_0001,  # a little above 2: F2XM1's operand out of range
    f80.ONE, 0x4000_8000_0000_0000_0000, 0xBFFE_8000_0000_0000_0000,  # 1, 2, -0.5
)
DENORMALS = FINITE_EDGES[:3]

UNARY = {
    "fsin": lambda a, cw: f80.sin(a, cw),
    "fcos": lambda a, cw: f80.cos(a, cw),
    "f2xm1": lambda a, cw: f80.f2xm1(a, cw),
    "fptan": lambda a, cw: _pair(f80.ptan(a, cw)),
    "fsincos": lambda a, cw: _pair(f80.sincos(a, cw)),
}
BINARY = {  # (x, y) = (ST(0), ST(1))
    "fpatan": f80.patan,
    "fyl2x": f80.yl2x,
    "fyl2xp1": f80.yl2xp1,
}


def _pair(result: tuple[int, int | None, int]) -> tuple[int | None, int]:
    """FPTAN/FSINCOS as the snippet stores them: the new ST(0) at R, the one below at R2;
    when nothing was pushed, R2 is what the host stores from an empty register."""
    first, pushed, flags = result
    if pushed is None:
        return None, flags  # R is the operand, R2 the empty register's indefinite
    return pushed | first << 80, flags


def _mismatches(op: str, model, operands: list[tuple[int, ...]], cw: int) -> list[str]:
    columns = list(zip(*operands))
    results, status = host.run(op, [cw] * len(operands), *columns)
    found = []
    for args, want, sw in zip(operands, results, status, strict=True):
        got, flags = model(*args, cw)
        if got is None:  # out of range: ST(0) unchanged, R2 the indefinite
            got = args[0] | f80.INDEFINITE << 80
        if got != want or (flags ^ sw) & FLAGS:
            found.append(f"{op} cw={cw:#06x} {[hex(a) for a in args]}: host {want:#x} "
                         f"flags {sw & FLAGS:#06x}, f80 {got:#x} flags {flags & FLAGS:#06x}")
    return found


@pytest.mark.parametrize("cw", host.CONTROL_WORDS, ids=lambda cw: f"cw{cw:04x}")
@pytest.mark.parametrize("op", sorted(UNARY))
def test_unary_specials(op: str, cw: int) -> None:
    """Every special operand and every finite edge (FPTAN's denormals aside: see f80)."""
    operands = NON_FINITE + FINITE_EDGES[:7]
    if op == "fptan":
        operands = tuple(a for a in operands if a not in DENORMALS)
    found = _mismatches(op, UNARY[op], [(a,) for a in operands], cw)
    assert not found, "\n".join(found[:10])


@pytest.mark.parametrize("cw", host.CONTROL_WORDS, ids=lambda cw: f"cw{cw:04x}")
@pytest.mark.parametrize("op", sorted(BINARY))
def test_binary_specials(op: str, cw: int) -> None:
    """Every pair with a zero, an infinity, a NaN or an unsupported encoding in it (two
    finite operands make a finite computation, which the host does its own way).
    FYL2XP1's x beyond -1 is left out: pentsim calls it invalid, the host computes
    something (Intel leaves it undefined)."""
    pairs = [(x, y) for x, y in itertools.product(NON_FINITE + FINITE_EDGES, repeat=2)
             if (x in NON_FINITE or y in NON_FINITE)
             and not (op == "fyl2xp1" and x == 0xC03E_F000_0000_0000_0000)]
    found = _mismatches(op, BINARY[op], pairs, cw)
    assert not found, "\n".join(found[:10])
