"""Hand-checked MMX results, worked out from the Intel definitions rather than from the code.

The host-CPU oracle (tests/oracle/test_mmx_oracle.py) is the thorough check; these cases
name the rules one at a time (saturation limits, operand order, lane borders, huge shift
counts), so a failure says which rule broke, and they run on any host.
"""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from pentsim.isa.mmx_ops import M64, MMX_OPS, MMX_SHIFTS, movd, movq

CASES = [
    # Wrap-around: no carry or borrow crosses into the next lane.
    ("paddb", 0x00000000000000FF, 0x0000000000000001, 0x0000000000000000),
    ("paddw", 0x000000000000FFFF, 0x0000000000000001, 0x0000000000000000),
    ("paddd", 0x00000000FFFFFFFF, 0x0000000000000001, 0x0000000000000000),
    ("psubb", 0x0000000000000000, 0x0000000000000001, 0x00000000000000FF),
    ("psubw", 0x0000000000000000, 0x0000000000000001, 0x000000000000FFFF),
    ("psubd", 0x0000000100000000, 0x0000000000000001, 0x00000001FFFFFFFF),
    # Signed saturation: 127 + 1 = 127, -128 + -1 = -128, 127 - (-1) = 127, -128 - 1 = -128.
    ("paddsb", 0x000000000000807F, 0x000000000000FF01, 0x000000000000807F),
    ("paddsw", 0x0000000080007FFF, 0x0000000080007FFF, 0x0000000080007FFF),
    ("psubsb", 0x000000000000807F, 0x00000000000001FF, 0x000000000000807F),
    ("psubsw", 0x0000000080007FFF, 0x000000000001FFFF, 0x0000000080007FFF),
    ("paddsb", 0x0000000000000005, 0x00000000000000FD, 0x0000000000000002),  # 5 + -3
    # Unsigned saturation: 255 + 1 = 255, 65534 + 3 = 65535, 1 - 2 = 0, 5 - 3 = 2.
    ("paddusb", 0x00000000000000FF, 0x0000000000000001, 0x00000000000000FF),
    ("paddusw", 0x000000000000FFFE, 0x0000000000000003, 0x000000000000FFFF),
    ("psubusb", 0x0000000000000001, 0x0000000000000002, 0x0000000000000000),
    ("psubusw", 0x0000000000000005, 0x0000000000000003, 0x0000000000000002),
    # Compares: signed, dst > src; all-ones lanes.
    ("pcmpgtb", 0x000000000000FF01, 0x00000000000001FF, 0x00000000000000FF),  # 1 > -1
    ("pcmpgtw", 0x0000000000007FFF, 0x0000000000008000, 0x000000000000FFFF),
    ("pcmpgtd", 0x0000000080000000, 0x000000007FFFFFFF, 0x0000000000000000),
    ("pcmpeqb", 0x1234567800000000, 0x1234567800000001, 0xFFFFFFFFFFFFFF00),
    ("pcmpeqw", 0x0000000000000001, 0x0000000000000000, 0xFFFFFFFFFFFF0000),
    ("pcmpeqd", 0xFFFFFFFF00000000, 0xFFFFFFFF00010000, 0xFFFFFFFF00000000),
    # Multiplies: (-32768)**2 = 2**30, high word 0x4000; -1 * 1 = -1; 65535**2 = 0xFFFE0001.
    ("pmulhw", 0x00000000FFFF8000, 0x0000000000018000, 0x00000000FFFF4000),
    ("pmullw", 0x000000000000FFFF, 0x000000000000FFFF, 0x0000000000000001),
    ("pmaddwd", 0x0000000000020003, 0x0000000000040005, 0x0000000000000017),  # 3*5 + 2*4
    ("pmaddwd", 0x0000000080008000, 0x0000000080008000, 0x0000000080000000),  # 2**31 wraps
    # Packs: dst lanes fill the low half.
    # words 1, 128, -129, -1 | 32767, -32768, 0, 0 -> bytes 1, 127, -128, -1 | 127, -128, 0, 0
    ("packsswb", 0xFFFFFF7F00800001, 0x0000000080007FFF, 0x0000807FFF807F01),
    # words 256, -1, 255, 128 | 0 ... -> bytes 255, 0, 255, 128 | 0 ...
    ("packuswb", 0x008000FFFFFF0100, 0x0000000000000000, 0x0000000080FF00FF),
    # dwords 32768, -32769 | 1, -1 -> words 32767, -32768 | 1, -1
    ("packssdw", 0xFFFF7FFF00008000, 0xFFFFFFFF00000001, 0xFFFF000180007FFF),
    # Unpacks: dst lane first (lower), src lane above it.
    ("punpcklbw", 0xAAAAAAAA03020100, 0xBBBBBBBB13121110, 0x1303120211011000),
    ("punpckhbw", 0x07060504AAAAAAAA, 0x17161514BBBBBBBB, 0x1707160615051404),
    ("punpcklwd", 0xAAAAAAAA11110000, 0xBBBBBBBB33332222, 0x3333111122220000),
    ("punpckhwd", 0x55554444AAAAAAAA, 0x77776666BBBBBBBB, 0x7777555566664444),
    ("punpckldq", 0xAAAAAAAA11111111, 0xBBBBBBBB22222222, 0x2222222211111111),
    ("punpckhdq", 0xAAAAAAAA11111111, 0xBBBBBBBB22222222, 0xBBBBBBBBAAAAAAAA),
    # Logic: pandn inverts dst, not src.
    ("pandn", 0x000000000000FF00, 0x0000000000000FF0, 0x00000000000000F0),
    ("pand", 0x000000000000FF00, 0x0000000000000FF0, 0x0000000000000F00),
    ("por", 0x000000000000FF00, 0x0000000000000FF0, 0x000000000000FFF0),
    ("pxor", 0x000000000000FF00, 0x0000000000000FF0, 0x000000000000F0F0),
    # Shifts: bits do not cross lanes; counts >= the lane width are not masked.
    ("psllw", 0x0000000000008001, 1, 0x0000000000000002),
    ("psllw", 0xFFFFFFFFFFFFFFFF, 16, 0x0000000000000000),
    ("psllw", 0x0000000000000001, (1 << 32) + 1, 0x0000000000000000),
    ("pslld", 0x0000000080000001, 1, 0x0000000000000002),
    ("psllq", 0x0000000000000001, 63, 0x8000000000000000),
    ("psllq", 0x0000000000000001, 64, 0x0000000000000000),
    ("psrlw", 0x0000000000018000, 15, 0x0000000000000001),
    ("psrld", 0xFFFFFFFFFFFFFFFF, 31, 0x0000000100000001),
    ("psrlq", 0x8000000000000000, 63, 0x0000000000000001),
    ("psrlq", 0x8000000000000000, M64, 0x0000000000000000),
    ("psraw", 0x0000000040008000, 15, 0x000000000000FFFF),
    ("psraw", 0x0000000040008000, 1 << 63, 0x000000000000FFFF),
    ("psraw", 0x000000000000F000, 4, 0x000000000000FF00),
    ("psrad", 0x8000000000000000, (1 << 32) + 3, 0xFFFFFFFF00000000),
    ("psrad", 0x0000000080000000, 255, 0x00000000FFFFFFFF),
]


@pytest.mark.parametrize(("mnemonic", "dst", "src", "expected"), CASES,
                         ids=[f"{case[0]}-{i}" for i, case in enumerate(CASES)])
def test_hand_checked(mnemonic: str, dst: int, src: int, expected: int) -> None:
    result = MMX_OPS[mnemonic](dst, src)
    assert result == expected, f"{mnemonic}({dst:#018x}, {src:#x}) = {result:#018x}"


def test_moves() -> None:
    assert movd(0x1111111122222222, 0x3333333344444444) == 0x0000000044444444
    assert movq(0x1111111122222222, 0x3333333344444444) == 0x3333333344444444


def test_tables() -> None:
    assert len(MMX_OPS) == 44
    assert MMX_SHIFTS <= MMX_OPS.keys()
    assert all(op.__name__ == name for name, op in MMX_OPS.items())


@given(st.integers(0, M64), st.integers(0, M64))
def test_results_are_unsigned_64_bit(dst: int, src: int) -> None:
    for name, op in MMX_OPS.items():
        assert 0 <= op(dst, src) <= M64, name
