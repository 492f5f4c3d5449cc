"""The numpy references against formulas and figures taken independently from the article.

Each test computes its expectation another way than the reference does: closed forms
instead of recurrences, the article's printed tables, Python's own rounding, or the C
z_buffer() loop for the MMX template.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pentsim.reference import ftol, perspective, zbuffer

U32 = st.integers(0, 2**32 - 1)
I32 = st.integers(-(2**31), 2**31 - 1)
I16 = st.integers(-(2**15), 2**15 - 1)
W16 = st.integers(0, 2**16 - 1)


def s32(x: int) -> int:
    x &= 0xFFFFFFFF
    return x - 2**32 if x >= 2**31 else x


def lanes(q: int) -> list[int]:
    return [q & 0xFFFFFFFF, q >> 32]


# ---- Z-buffer, section #1 ---------------------------------------------------------------


def test_section1_printed_example_values():
    # z_start = 16.0, dz = 0.5: the diagram's | z+1dz | z | etc. as QWORDs.
    s = zbuffer.section1(0x00100000, 0x00008000)
    assert s.low_z == 0x00108000_00100000
    assert s.high_z == 0x00118000_00110000
    assert s.z_inc == 0x00020000_00020000


@given(z=U32, dz=U32)
def test_section1_is_the_diagram(z, dz):
    s = zbuffer.section1(z, dz)
    m = 0xFFFFFFFF
    assert lanes(s.low_z) == [z, (z + dz) & m]
    assert lanes(s.high_z) == [(z + 2 * dz) & m, (z + 3 * dz) & m]
    assert lanes(s.z_inc) == [(4 * dz) & m, (4 * dz) & m]


@given(z=I32, dz=I32)
def test_first_group_memory_image_is_z_plus_i_dz(z, dz):
    # "Once the memory write occurs": words 0..3 = integer parts of z_start + 0..3 dz.
    s = zbuffer.section1(z, dz)
    got = zbuffer.new_z(s.low_z, s.high_z)
    assert got.dtype == np.int16
    assert got.tolist() == [s32(z + i * dz) >> 16 for i in range(4)]


# ---- Z-buffer, section #2 ---------------------------------------------------------------


@settings(max_examples=60)
@given(z=I32, dz=I32, k=st.integers(1, 40))
def test_z_stepping_is_z_start_plus_i_dz(z, dz, k):
    s = zbuffer.section1(z, dz)
    low, high = s.low_z, s.high_z
    zeros = np.zeros(4, np.int16)
    for g in range(k):
        grp = zbuffer.section2(low, high, s.z_inc, zeros, zeros, zeros)
        assert grp.new_z.tolist() == [s32(z + (4 * g + i) * dz) >> 16 for i in range(4)]
        low, high = grp.low_z, grp.high_z
    m = 0xFFFFFFFF
    assert lanes(low) == [(z + 4 * k * dz) & m, (z + (4 * k + 1) * dz) & m]
    assert lanes(high) == [(z + (4 * k + 2) * dz) & m, (z + (4 * k + 3) * dz) & m]


def test_packssdw_saturates_but_psrad_16_never_needs_it():
    got = zbuffer.packssdw(np.array([40000, -40000]), np.array([32767, -32768]))
    assert got.tolist() == [32767, -32768, 32767, -32768]
    # the extreme 16.16 values already fit after PSRAD 16
    low = zbuffer.qword(0x7FFFFFFF, 0x80000000)
    high = zbuffer.qword(0xFFFFFFFF, 0x00010000)
    assert zbuffer.new_z(low, high).tolist() == [32767, -32768, -1, 1]


@settings(max_examples=300)
@given(
    z=I32,
    dz=I32,
    old=st.lists(I16, min_size=4, max_size=4),
    screen=st.lists(W16, min_size=4, max_size=4),
    colors=st.lists(W16, min_size=4, max_size=4),
)
def test_four_pixel_merge_equals_the_c_loop(z, dz, old, screen, colors):
    s = zbuffer.section1(z, dz)
    grp = zbuffer.section2(s.low_z, s.high_z, s.z_inc, old, screen, colors)
    c_screen, c_z = zbuffer.c_z_buffer(screen, colors, old, z, dz, 4)
    assert grp.screen.tolist() == c_screen.tolist()
    assert grp.zbuf.tolist() == c_z.tolist()
    drawn = [s32(z + i * dz) >> 16 < old[i] for i in range(4)]
    assert grp.mask.tolist() == [0xFFFF if d else 0 for d in drawn]


def test_compare_is_signed_and_strict():
    # new Z = 5, 5, -3, 7 against old -1 (0xFFFF), 5 (equal), 2, 8
    low = zbuffer.qword(5 << 16, 5 << 16)
    high = zbuffer.qword((-3 << 16) & 0xFFFFFFFF, 7 << 16)
    grp = zbuffer.section2(low, high, 0, [-1, 5, 2, 8], [1, 1, 1, 1], [9, 9, 9, 9])
    assert grp.mask.tolist() == [0, 0, 0xFFFF, 0xFFFF]
    assert grp.screen.tolist() == [1, 1, 9, 9]
    assert grp.zbuf.tolist() == [-1, 5, -3, 7]


# ---- Z-buffer, sections #3 and #4 -------------------------------------------------------


@given(z=I32, high=U32)
def test_section3_cx_is_the_integer_part_despite_psrld(z, high):
    e = zbuffer.section3(zbuffer.qword(z, high))
    assert e.cx == z >> 16  # what PSRAD would give, in 16 bits
    assert e.ecx == (z & 0xFFFFFFFF) >> 16  # PSRLD: upper half of ECX always 0
    if z < 0:  # PSRAD would have filled the upper half with ones
        assert e.ecx != (z >> 16) & 0xFFFFFFFF


def test_section4_signed_strict_compare_and_colour_order():
    scr, zb = zbuffer.section4(-2, [10, 20, 30, 40], [0, 0, 0], [-1, -2, -5], 3)
    # -2 < -1 drawn; -2 == -2 skipped (JGE); -2 >= -5 skipped
    assert scr.tolist() == [10, 0, 0]
    assert zb.tolist() == [-2, -2, -5]
    with pytest.raises(ValueError):
        zbuffer.section4(0, [0], [0], [0], 0)


# ---- Z-buffer, whole scanlines ----------------------------------------------------------


def scan_case(draw):
    n = draw(st.integers(0, 23))
    z = draw(I32)
    dz = draw(st.integers(-(2**20), 2**20))
    old = draw(st.lists(I16, min_size=n, max_size=n))
    screen = draw(st.lists(W16, min_size=n, max_size=n))
    colors = draw(st.lists(W16, min_size=n, max_size=n))
    return n, z, dz, old, screen, colors


@settings(max_examples=200)
@given(data=st.data())
def test_scanline_groups_match_c_and_tail_uses_constant_z(data):
    n, z, dz, old, screen, colors = scan_case(data.draw)
    r = zbuffer.scanline(z, dz, colors, screen, old)
    full = n - n % 4
    c_screen, c_z = zbuffer.c_z_buffer(screen, colors, old, z, dz, full)
    assert r.screen[:full].tolist() == c_screen[:full].tolist()
    assert r.zbuf[:full].tolist() == c_z[:full].tolist()
    # the end pixels: the C loop with Z frozen at the first end pixel's value
    z_tail = s32(z + full * dz)
    t_screen, t_z = zbuffer.c_z_buffer(
        screen[full:], colors[full:], old[full:], z_tail, 0, n - full
    )
    assert r.screen[full:].tolist() == t_screen.tolist()
    assert r.zbuf[full:].tolist() == t_z.tolist()


def test_scanline_tail_differs_from_c_where_z_should_have_stepped():
    # Z = 0, 1, 2, ... (dz = 1.0) against an old Z of 5 everywhere; 7 pixels.
    n, old = 7, [5] * 7
    colors = list(range(100, 107))
    r = zbuffer.scanline(0, 0x10000, colors, [0] * n, old)
    c_screen, c_z = zbuffer.c_z_buffer([0] * n, colors, old, 0, 0x10000, n)
    assert c_screen.tolist() == [100, 101, 102, 103, 104, 0, 0]  # Z 5 and 6 are not < 5
    assert r.screen.tolist() == [100, 101, 102, 103, 104, 105, 106]  # tail all at Z = 4
    assert r.zbuf.tolist() == [0, 1, 2, 3, 4, 4, 4]


@settings(max_examples=100)
@given(z=st.integers(-(2**30), 2**30), dz=st.integers(-(2**16), 2**16), n=st.integers(0, 30))
def test_template_depths_are_what_the_scanline_writes(z, dz, n):
    r = zbuffer.scanline(z, dz, [1] * n, [0] * n, [32767] * n)
    assert r.zbuf.tolist() == zbuffer.template_depths(z, dz, n).tolist()
    full = n - n % 4
    assert r.zbuf[:full].tolist() == [s32(z + i * dz) >> 16 for i in range(full)]


def test_c_z_buffer_small_example():
    # Z = 1.5, 2.5, 3.5, 4.5 -> integer parts 1..4 against 2: only the first is nearer.
    scr, zb = zbuffer.c_z_buffer([7, 7, 7, 7], [1, 2, 3, 4], [2, 2, 2, 2], 0x18000, 0x10000, 4)
    assert scr.tolist() == [1, 7, 7, 7]
    assert zb.tolist() == [1, 2, 2, 2]
    # negative Z: >> is arithmetic (floor), -0.5 -> -1
    scr, zb = zbuffer.c_z_buffer([0], [5], [-1], -0x8000, 0, 1)
    assert zb.tolist() == [-1] and scr.tolist() == [0]


# ---- fast_ftol / C ftol -----------------------------------------------------------------


def test_fast_ftol_rounds_halves_to_even():
    x = [0.5, 1.5, 2.5, -2.5, -0.5, -1.5, 3.5, -0.0, 0.49999997]
    assert ftol.fast_ftol(x).tolist() == [0, 2, 2, -2, 0, -2, 4, 0, 0]
    assert ftol.c_ftol([2.7, -2.7, 2.5, -2.5, 0.99999994]).tolist() == [2, -2, 2, -2, 0]


def test_out_of_range_gives_integer_indefinite():
    bad = [2.0**31, 3e9, -3e9, np.inf, -np.inf, np.nan, 2147483647.0, -2147483904.0]
    indefinite = -(2**31)
    assert ftol.fast_ftol(bad).tolist() == [indefinite] * len(bad)
    assert ftol.c_ftol(bad).tolist() == [indefinite] * len(bad)
    # the extremes that do fit
    assert ftol.fast_ftol([2147483520.0, -(2.0**31)]).tolist() == [2147483520, -(2**31)]
    assert ftol.fast_ftol(np.float32(-2147483520.0)) == -2147483520


def test_ftol_takes_a_float32_argument():
    # 2.5000001 is 2.5 as a float32, so it rounds to 2, not 3
    assert ftol.fast_ftol(2.5000001) == 2
    assert ftol.fast_ftol_bits(0x40200000) == 2  # 2.5
    assert ftol.fast_ftol_bits(0x7FC00000) == -(2**31)  # a NaN
    out = ftol.fast_ftol(np.full((3, 4), 1.5))
    assert out.shape == (3, 4) and out.dtype == np.int32


@settings(max_examples=500)
@given(x=st.floats(width=32, allow_nan=False, allow_infinity=False))
def test_ftol_agree_with_python_rounding(x):
    if abs(x) < 2.0**31:
        assert ftol.fast_ftol(x) == round(x)  # Python rounds half to even
        assert ftol.c_ftol(x) == math.trunc(x)
    else:  # out of range, or exactly -2**31, whose value is the indefinite's bits
        assert ftol.fast_ftol(x) == -(2**31)
        assert ftol.c_ftol(x) == -(2**31)


# ---- perspective ------------------------------------------------------------------------

# Table 1 of the article, pixels 0..15: U = U + n*DU + TABLE1_DDU[n]*DDU, DU = DU + n*DDU
TABLE1_DDU = [0, 0, 1, 3, 6, 10, 15, 21, 28, 36, 45, 55, 66, 78, 91, 105]
# Table 3: U change from pixel n to n+4, n = 1, 3, 5, 7, 9, 11: 4DU + c*DDU
TABLE3_DDU = [10, 18, 26, 34, 42, 50]


def closed_u(u, du, ddu, n):
    return s32(u + n * du + n * (n - 1) // 2 * ddu)


@given(u=I32, du=I32, ddu=I32)
def test_per_pixel_is_table_1(u, du, ddu):
    uu, dd = perspective.per_pixel(u, du, ddu, 16)
    assert uu.tolist() == [s32(u + n * du + TABLE1_DDU[n] * ddu) for n in range(16)]
    assert dd.tolist() == [s32(du + n * ddu) for n in range(16)]


@settings(max_examples=50)
@given(u=I32, du=I32, ddu=I32)
def test_pair_sequence_is_table_2_closed_form(u, du, ddu):
    n_iter = 400
    us, dus = perspective.pair_sequence(u, du, ddu, n_iter)
    pix = perspective.pair_pixels(n_iter)
    assert us.dtype == np.int32 and us.shape == (n_iter, 2)
    expect = [[closed_u(u, du, ddu, int(n)) for n in row] for row in pix]
    assert us.tolist() == expect
    # DU of iteration k is the U change to iteration k+1 (Table 3's definition)
    expect_du = [
        [s32(closed_u(u, du, ddu, int(n) + 4) - closed_u(u, du, ddu, int(n))) for n in row]
        for row in pix
    ]
    assert dus.tolist() == expect_du


@given(u=I32, du=I32, ddu=I32)
def test_setup_registers_are_the_diagrams_and_table_3(u, du, ddu):
    s = perspective.pair_setup(u, du, ddu)
    assert s.u.tolist() == [s32(u + du), s32(u + 3 * du + 3 * ddu)]
    assert s.du.tolist() == [s32(4 * du + 10 * ddu), s32(4 * du + 18 * ddu)]
    assert s.ddu.tolist() == [s32(16 * ddu)] * 2
    uu, _ = perspective.per_pixel(u, du, ddu, 16)
    changes = [s32(int(uu[n + 4]) - int(uu[n])) for n in (1, 3, 5, 7, 9, 11)]
    assert changes == [s32(4 * du + c * ddu) for c in TABLE3_DDU]
    _, dus = perspective.pair_sequence(u, du, ddu, 4)
    steps = (dus[1:].astype(np.int64) - dus[:-1]) & 0xFFFFFFFF
    assert steps.tolist() == [[(16 * ddu) & 0xFFFFFFFF] * 2] * 3


@settings(max_examples=50)
@given(u=I32, du=I32, ddu=I32, n=st.integers(1, 60))
def test_pair_sequence_agrees_with_the_pixel_by_pixel_rule(u, du, ddu, n):
    us, _ = perspective.pair_sequence(u, du, ddu, n)
    uu, _ = perspective.per_pixel(u, du, ddu, 4 * n)
    assert us[:, 0].tolist() == uu[1::4].tolist()
    assert us[:, 1].tolist() == uu[3::4].tolist()


def test_register_and_uv_out_layout():
    one = perspective.ONE
    u, v, du, dv, ddu, ddv = 0, 5 * one, one, -one, 0x1000, 0
    out = perspective.uv_out(u, v, du, dv, ddu, ddv, 2)
    assert out.dtype == np.uint64 and out.shape == (4,)
    # U of iteration 0: pixel 1 (u + du) high dword, pixel 3 (u + 3du + 3ddu) low dword
    assert int(out[0]) == (one << 32) | (3 * one + 3 * 0x1000)
    assert int(out[1]) == ((4 * one) << 32) | (2 * one)
    # iteration 1: pixels 5 and 7
    assert int(out[2]) >> 32 == 5 * one + 10 * 0x1000
    assert int(out[2]) & 0xFFFFFFFF == 7 * one + 21 * 0x1000
    assert perspective.register_qword(np.array([-1, 2], np.int32)) == 0xFFFFFFFF_00000002


def test_fixed_point_helpers():
    assert perspective.to_fixed([1.0, -1.0, 0.5]).tolist() == [0x400000, -0x400000, 0x200000]
    assert perspective.from_fixed(perspective.to_fixed(-3.25)) == -3.25
    assert perspective.to_fixed(512.0) == -(2**31)  # 10 integer bits wrap: 512 is -512


@settings(max_examples=100)
@given(
    u=st.floats(-100, 100),
    du=st.floats(-4, 4),
    ddu=st.floats(-0.01, 0.01),
    n=st.integers(1, 16),
)
def test_fixed_point_error_is_only_the_input_rounding(u, du, ddu, n):
    fu, fdu, fddu = (int(perspective.to_fixed(x)) for x in (u, du, ddu))
    got = perspective.from_fixed(perspective.pair_sequence(fu, fdu, fddu, n)[0])
    exact = perspective.pair_sequence_exact(u, du, ddu, n)
    pix = perspective.pair_pixels(n)
    bound = (1 + pix + pix * (pix - 1) / 2) * 2.0**-23 + 1e-12  # half an LSB per input
    assert (np.abs(got - exact) <= bound).all()
    uu, dd = perspective.per_pixel_exact(u, du, ddu, 4)
    assert np.allclose(uu, [u, u + du, u + 2 * du + ddu, u + 3 * du + 3 * ddu])
    assert np.allclose(dd, [du, du + ddu, du + 2 * ddu, du + 3 * ddu])
