"""Hand-checked ALU cases: each expected value was worked out from the Intel SDM's definition
of the instruction, not from `pentsim.isa.alu`. The host-CPU oracle covers the rest
(tests/oracle/test_int_oracle.py); these pin down the edges with values a reader can verify.
"""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pentsim.isa import alu
from pentsim.isa.alu import AF, CF, OF, PF, SF, ZF

RESULT = {
    "add": lambda a, b, size, cf: alu.add(a, b, size),
    "adc": alu.adc,
    "sub": lambda a, b, size, cf: alu.sub(a, b, size),
    "cmp": lambda a, b, size, cf: alu.sub(a, b, size),
    "sbb": alu.sbb,
    "and": lambda a, b, size, cf: alu.and_(a, b, size),
    "or": lambda a, b, size, cf: alu.or_(a, b, size),
    "xor": lambda a, b, size, cf: alu.xor(a, b, size),
    "inc": lambda a, b, size, cf: alu.inc(a, size),
    "dec": lambda a, b, size, cf: alu.dec(a, size),
    "neg": lambda a, b, size, cf: alu.neg(a, size),
    "shl": lambda a, b, size, cf: alu.shl(a, b, size),
    "shr": lambda a, b, size, cf: alu.shr(a, b, size),
    "sar": lambda a, b, size, cf: alu.sar(a, b, size),
    "rol": lambda a, b, size, cf: alu.rol(a, b, size),
    "ror": lambda a, b, size, cf: alu.ror(a, b, size),
    "rcl": alu.rcl,
    "rcr": alu.rcr,
    "mul": lambda a, b, size, cf: alu.mul(a, b, size),
    "imul_wide": lambda a, b, size, cf: alu.imul_wide(a, b, size),
    "imul": lambda a, b, size, cf: alu.imul(a, b, size),
}

# op, size, a, b (count for shifts), CF in, result, defined flags after
CASES = [
    ("add", 8, 0x7F, 0x01, 0, 0x80, AF | SF | OF),
    ("add", 8, 0xFF, 0x01, 0, 0x00, CF | PF | AF | ZF),
    ("add", 32, 0x80000000, 0x80000000, 0, 0, CF | PF | ZF | OF),
    ("adc", 16, 0xFFFF, 0x0000, 1, 0x0000, CF | PF | AF | ZF),
    ("adc", 8, 0x7F, 0x7F, 1, 0xFF, PF | AF | SF | OF),
    ("sub", 32, 0, 1, 0, 0xFFFFFFFF, CF | PF | AF | SF),
    ("sub", 8, 0x80, 0x01, 0, 0x7F, AF | OF),
    ("cmp", 16, 5, 5, 0, 0, PF | ZF),
    ("sbb", 8, 0x00, 0x00, 1, 0xFF, CF | PF | AF | SF),
    ("sbb", 8, 0x80, 0x7F, 1, 0x00, PF | AF | ZF | OF),
    ("and", 32, 0xF0F0F0F0, 0x0F0F0F0F, 0, 0, PF | ZF),
    ("or", 8, 0x80, 0x01, 0, 0x81, PF | SF),
    ("xor", 16, 0xFFFF, 0x7FFF, 0, 0x8000, PF | SF),
    ("inc", 8, 0x7F, 1, 0, 0x80, AF | SF | OF),
    ("inc", 32, 0xFFFFFFFF, 1, 0, 0, PF | AF | ZF),
    ("dec", 8, 0x80, 1, 0, 0x7F, AF | OF),
    ("dec", 16, 0x0001, 1, 0, 0, PF | ZF),
    ("neg", 8, 0x80, 0, 0, 0x80, CF | SF | OF),
    ("neg", 8, 0x01, 0, 0, 0xFF, CF | PF | AF | SF),
    ("neg", 32, 0, 0, 0, 0, PF | ZF),
    ("shl", 8, 0x81, 1, 0, 0x02, CF | OF),
    ("shl", 32, 0x80000000, 1, 0, 0, CF | PF | ZF | OF),
    ("shl", 16, 0x0001, 16, 0, 0, PF | ZF),  # CF undefined at count = size
    ("shr", 8, 0x81, 1, 0, 0x40, CF | OF),
    ("shr", 32, 0x80000000, 31, 0, 1, 0),
    ("sar", 8, 0x81, 1, 0, 0xC0, CF | PF | SF),
    ("sar", 8, 0x80, 20, 0, 0xFF, CF | PF | SF),  # every bit shifted out is the sign
    ("sar", 16, 0x4000, 33, 0, 0x2000, PF),  # count masked to 1
    ("rol", 8, 0x81, 1, 0, 0x03, CF | OF),
    ("rol", 8, 0x01, 8, 0, 0x01, CF),  # no movement, but CF = LSB is written
    ("rol", 16, 0x8000, 17, 0, 0x0001, CF),
    ("ror", 8, 0x01, 1, 0, 0x80, CF | OF),
    ("ror", 32, 0x12345678, 4, 0, 0x81234567, CF),
    ("rcl", 8, 0x80, 1, 0, 0x00, CF | OF),
    ("rcl", 8, 0x55, 9, 1, 0x55, CF),  # 9 mod 9 = 0: nothing moves, CF stays
    ("rcl", 16, 0x0001, 17, 0, 0x0001, 0),
    ("rcl", 8, 0x01, 8, 1, 0x80, CF),  # 9-bit rotate by 8 = rotate right by 1
    ("rcr", 8, 0x01, 1, 1, 0x80, CF | OF),
    ("rcr", 32, 0, 31, 1, 0x00000002, 0),  # 33-bit rotate right by 31 = left by 2
    ("mul", 8, 0x80, 0x02, 0, 0x0100, CF | OF),
    ("mul", 8, 0x0F, 0x11, 0, 0x00FF, 0),
    ("mul", 32, 0xFFFFFFFF, 0xFFFFFFFF, 0, 0xFFFFFFFE00000001, CF | OF),
    ("imul_wide", 8, 0xFF, 0xFF, 0, 0x0001, 0),
    ("imul_wide", 8, 0x80, 0xFF, 0, 0x0080, CF | OF),  # +128 does not fit in AL
    ("imul_wide", 16, 0x8000, 0x0001, 0, 0xFFFF8000, 0),
    ("imul", 16, 0x8000, 0xFFFF, 0, 0x8000, CF | OF),
    ("imul", 16, 0x0100, 0x0080, 0, 0x8000, CF | OF),
    ("imul", 32, 0xFFFFFFFF, 0xFFFFFFFF, 0, 1, 0),
]


@pytest.mark.parametrize(("op", "size", "a", "b", "cf", "result", "flags"), CASES)
def test_result_and_defined_flags(op, size, a, b, cf, result, flags) -> None:
    rule = alu.FLAG_RULES[op]
    r = RESULT[op](a, b, size, cf)
    assert r == result
    defined = rule.writes_for(b) & ~rule.undefined_for(size, b)
    assert rule.flags(a, b, r, size, cf) & defined == flags


@pytest.mark.parametrize(
    ("op", "dest", "src", "count", "result", "flags"),
    [
        ("shld", 0x1234, 0x5678, 4, 0x2345, CF),  # CF = bit 12 of dest
        ("shld", 0x1234, 0x5678, 16, 0x5678, PF),  # count = size is defined: CF = bit 0
        ("shrd", 0x0001, 0x0000, 1, 0x0000, CF | PF | ZF),
    ],
)
def test_double_shift_16(op, dest, src, count, result, flags) -> None:
    rule = alu.FLAG_RULES[op]
    r = getattr(alu, op)(dest, src, count, 16)
    assert r == result
    assert rule.flags(dest, count, r, 16, 0) & ~rule.undefined_for(16, count) == flags


def test_double_shift_32() -> None:
    assert alu.shld(0x40000000, 0, 1, 32) == 0x80000000
    assert alu.flags_shld(0x40000000, 1, 0x80000000, 32) == PF | SF | OF
    r = alu.shrd(0x12345678, 0x9ABCDEF0, 8, 32)
    assert r == 0xF0123456
    assert alu.flags_shrd(0x12345678, 8, r, 32) & ~alu.OF == PF | SF  # CF = bit 7 = 0


def test_shld_shrd_16_past_size_are_undefined() -> None:
    for op in ("shld", "shrd"):
        assert alu.FLAG_RULES[op].undefined_for(16, 17) == alu.STATUS
        assert alu.FLAG_RULES[op].undefined_for(16, 16) == AF | OF


def test_count_zero_writes_nothing() -> None:
    for op in ("shl", "sal", "shr", "sar", "rol", "ror", "rcl", "rcr", "shld", "shrd"):
        rule = alu.FLAG_RULES[op]
        assert rule.writes_for(0) == rule.writes_for(32) == rule.undefined_for(8, 32) == 0
    assert alu.shl(0x81, 32, 8) == 0x81
    assert alu.rcr(0x81, 32, 8, 1) == 0x81


def test_inc_dec_leave_cf_and_not_writes_no_flags() -> None:
    assert not alu.FLAG_RULES["inc"].writes & CF
    assert not alu.FLAG_RULES["dec"].writes & CF
    assert "not" not in alu.FLAG_RULES
    assert alu.not_(0x0F, 8) == 0xF0


@pytest.mark.parametrize(
    ("fn", "size", "dividend", "divisor", "expected"),
    [
        (alu.div, 8, 0x0100, 0x02, (0x80, 0)),
        (alu.div, 16, 0xFFFEFFFF, 0xFFFF, (0xFFFF, 0xFFFE)),  # the largest quotient
        (alu.idiv, 8, 0xFF00, 0x02, (0x80, 0)),  # -256 / 2 = -128 fits
        (alu.idiv, 8, 0xFFF9, 0x02, (0xFD, 0xFF)),  # -7 / 2 = -3 rem -1
        (alu.idiv, 8, 0x0007, 0xFE, (0xFD, 0x01)),  # 7 / -2 = -3 rem 1
    ],
)
def test_divide(fn, size, dividend, divisor, expected) -> None:
    assert fn(dividend, divisor, size) == expected


@pytest.mark.parametrize(
    ("fn", "size", "dividend", "divisor"),
    [
        (alu.div, 8, 0x0200, 0x02),  # quotient 0x100
        (alu.div, 32, 5, 0),
        (alu.idiv, 8, 0x0100, 0x02),  # +128
        (alu.idiv, 8, 0xFF80, 0xFF),  # -128 / -1
        (alu.idiv, 32, 0x8000000000000000, 0xFFFFFFFF),
        (alu.idiv, 16, 1, 0),
    ],
)
def test_divide_error(fn, size, dividend, divisor) -> None:
    with pytest.raises(alu.DivideError):
        fn(dividend, divisor, size)


def test_sign_extensions() -> None:
    assert (alu.cbw(0x80), alu.cbw(0x7F)) == (0xFF80, 0x007F)
    assert alu.cwde(0x8000) == 0xFFFF8000
    assert (alu.cwd(0x7FFF), alu.cwd(0x8000)) == (0, 0xFFFF)
    assert (alu.cdq(0x80000000), alu.cdq(1)) == (0xFFFFFFFF, 0)
    assert alu.movsx(0x80, 8, 32) == 0xFFFFFF80
    assert alu.movsx(0x7F, 8, 16) == 0x007F
    assert alu.movzx(0x1FF, 8) == 0xFF


# Each condition and its aliases, as the SDM's Jcc table lists them.
ALIASES = {
    "o": "o", "no": "no", "b": "b c nae", "ae": "ae nb nc", "e": "e z", "ne": "ne nz",
    "be": "be na", "a": "a nbe", "s": "s", "ns": "ns", "p": "p pe", "np": "np po",
    "l": "l nge", "ge": "ge nl", "le": "le ng", "g": "g nle",
}  # fmt: skip


def test_condition_names() -> None:
    assert set(alu.CONDITION_CODES) == {n for names in ALIASES.values() for n in names.split()}


@pytest.mark.parametrize(
    ("eflags", "true"),
    [
        (0, "no ae ne a ns np ge g"),
        (SF, "no ae ne a s np l le"),
        (SF | OF, "o ae ne a s np ge g"),
        (ZF | SF | OF, "o ae e be s np ge le"),
        (CF, "no b ne be ns np ge g"),
        (PF, "no ae ne a ns p ge g"),
        (OF, "o ae ne a ns np l le"),
    ],
)
def test_conditions(eflags: int, true: str) -> None:
    holds = {cc for cc in alu.CONDITION_CODES if alu.condition(cc, eflags)}
    assert holds == {name for cc in true.split() for name in ALIASES[cc].split()}


@given(st.sampled_from(sorted(alu.FLAG_RULES)), st.sampled_from([8, 16, 32]), st.data())
def test_flags_stay_inside_their_write_mask(op: str, size: int, data) -> None:
    rule = alu.FLAG_RULES[op]
    width = 2 * size if op in ("mul", "imul_wide") else size
    a, b = data.draw(st.integers(0, 2**size - 1)), data.draw(st.integers(0, 2**size - 1))
    r = data.draw(st.integers(0, 2**width - 1))
    if rule.counted and not b & 31:
        b |= 1
    assert rule.undefined & ~rule.writes == 0
    assert rule.flags(a, b, r, size, data.draw(st.integers(0, 1))) & ~rule.writes == 0
