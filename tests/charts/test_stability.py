"""Where each of the article's methods breaks, as pentsim runs the listings.

Every expected breaking point below is derived by hand in the comment above it (or taken
from the numpy references of the article's C); none is copied from a run. A test fails if
the point moves: one pixel, one dz step or one float32 either way.
"""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.charts import stability as st
from pentsim.reference import ftol as ftol_ref


def f32_bits(bits: int) -> float:
    return float(np.array(bits, np.uint32).view(np.float32))


# ---- fast_ftol ----------------------------------------------------------------------------
def test_ftol_halves_round_to_even_where_c_truncates():
    # FISTP under the default control word rounds to nearest, ties to even (SDM Vol. 1
    # 4.8.4): k + 0.5 goes to whichever of k, k+1 is even. C's cast truncates toward zero.
    halves = [k / 2 for k in range(-8, 9)]  # -4.0, -3.5, ..., 4.0
    nearest = [-4, -4, -3, -2, -2, -2, -1, 0, 0, 0, 1, 2, 2, 2, 3, 4, 4]
    chop = [-4, -3, -3, -2, -2, -1, -1, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4]
    s = st.ftol_sweep(halves)
    assert s.nearest.tolist() == nearest
    assert s.chop.tolist() == chop
    assert not s.nearest_invalid.any() and not s.chop_invalid.any()
    assert np.array_equal(s.nearest, s.reference_nearest)
    assert np.array_equal(s.chop, s.reference_chop)


def test_ftol_first_differs_from_c_just_above_one_half():
    # For 0 <= x < 0.5 both give 0; at 0.5 the tie goes to the even 0, as truncation does;
    # the next float32 up, 0.5 + 2^-24 (0.5 = 2^-1 keeps 23 fraction bits: ulp 2^-24, bits
    # 3F000001h), rounds to 1 and truncates to 0. Scan upward from 16 floats below 0.5.
    below = float(st.float32_neighbours(0.5, 16)[0])
    assert st.ftol_first_difference(below, 32) == f32_bits(0x3F000001)


def test_ftol_int32_range_edges():
    # A float32 in [2^30, 2^31) has ulp 2^(30-23) = 128, so the largest float32 below 2^31
    # is 2^31 - 128 = 2147483520 (4EFFFFFFh): in range. The next is 2^31 itself, above the
    # int32 maximum 2^31 - 1: integer indefinite 80000000h with IE. Going down, -2^31 is
    # exactly int32's minimum, a valid result that has the indefinite's bits (IE clear); the
    # next float32 below is -(2^31 + 256) (ulp 256 in [2^31, 2^32)): indefinite with IE.
    edges = st.ftol_range_edges()
    assert edges == st.FtolEdges(largest_valid=2.0**31 - 128, first_invalid_above=2.0**31,
                                 smallest_valid=-(2.0**31),
                                 first_invalid_below=-(2.0**31) - 256)
    s = st.ftol_sweep([2.0**31 - 128, 2.0**31, -(2.0**31), -(2.0**31) - 256])
    # every float32 this large is an integer, so chop and nearest agree
    for result, invalid in ((s.nearest, s.nearest_invalid), (s.chop, s.chop_invalid)):
        assert result.tolist() == [2**31 - 128, st.INDEFINITE, -(2**31), st.INDEFINITE]
        assert invalid.tolist() == [False, True, False, True]
    assert s.nearest.tolist() == ftol_ref.fast_ftol(s.x).tolist()


def test_ftol_nan_and_infinities_are_indefinite():
    s = st.ftol_sweep([np.nan, np.inf, -np.inf])
    assert s.nearest.tolist() == [st.INDEFINITE] * 3 == s.chop.tolist()
    assert s.nearest_invalid.all() and s.chop_invalid.all()


# ---- Z-buffer: 16.16 Z past 16 bits -------------------------------------------------------
# z_start, dz (16.16 dwords), the surface in the Z-buffer, the first wrong pixel.
#  1. 32704.0 + i/2 behind a surface at 16384: Z reaches 32768.0 = 2^31 in 16.16 when
#     i*8000h = 80000000h - 7FC00000h = 400000h, i = 128. The dword wraps to -32768.0,
#     nearer than anything: the far pixel is drawn.
#  2. 32767.75 + i/16: 7FFFC000h + i*1000h >= 80000000h from i = 4000h/1000h = 4.
#  3. -32704.0 - i/2 in front of a surface at -16384: -32768.0 (80000000h) is still an
#     int32 at i = 128; i = 129 wraps to +32767.5: the near pixel is hidden.
WRAP_SCENES = [(0x7FC00000, 0x8000, 16384, 128), (0x7FFFC000, 0x1000, 16384, 4),
               (0x80400000, -0x8000, -16384, 129)]


@pytest.mark.parametrize(("z_start", "dz", "surface", "first"), WRAP_SCENES)
def test_zbuffer_depth_wraps_instead_of_saturating(z_start, dz, surface, first):
    s = st.zbuffer_wrap_sweep(z_start, dz, 256, surface)
    assert s.first_wrong() == first
    i = np.arange(256)
    assert np.array_equal(s.drawn != s.ideal_drawn, i >= first)  # wrong from there on
    # PSRAD 16 leaves every dword in -32768..32767, so PACKSSDW never saturates: the depth
    # is the wrapped 32-bit Z's integer part, and differs from a saturated one past the wrap.
    wrapped = ((s.z + 2**31) % 2**32 - 2**31) >> 16
    assert np.array_equal(s.depth, wrapped)
    assert np.array_equal(s.depth != s.saturated, i >= first)
    # The article's C z_buffer() (32-bit long) wraps the same way: same depths, same pixels.
    assert np.array_equal(s.depth, s.c_depth)
    assert np.array_equal(s.drawn, s.c_drawn)


# ---- Z-buffer: constant Z over the end pixels ---------------------------------------------
def test_end_pixels_first_disagree_at_half_a_depth_unit_per_pixel():
    # Scene: 7 pixels (one group, three end pixels); the first end pixel (pixel 4) at Z =
    # 99.0, a surface at 100 behind. The template compares all three end pixels at Z = 99:
    # drawn. Per pixel, end pixel j is at 99 + j*dz, drawn while floor(99 + j*dz) < 100,
    # i.e. j*dz < 1.0. The last (j = 2) flips first, at dz = 0.5 = 8000h; j = 1 at 1.0.
    s = st.end_pixel_sweep(range(0, 0x18001, 0x800))
    assert s.template.all()
    assert s.groups_agree.all()
    assert s.first_difference() == (0x8000, 2)
    flips = [int(s.dz[np.flatnonzero(s.template[:, j] != s.per_pixel[:, j])[0]])
             for j in (1, 2)]
    assert flips == [0x10000, 0x8000]
    assert not (s.template[:, 0] != s.per_pixel[:, 0]).any()  # j = 0 is at its own Z


# ---- 10.22 U wrapping ---------------------------------------------------------------------
# (u, du, ddu) in texels, the first tracked pixel (4k+1 or 4k+3) whose U has wrapped.
#  1. U_n = 2n + n(n-1)/128 reaches 512 (2^31 in 10.22) between n = 158 (509.80) and
#     n = 159 (514.27); 159 = 4*39 + 3 is tracked.
#  2. U_n = 500 + n reaches 512 at n = 12, an even pixel the loop does not track; the
#     first tracked one after it is 13.
#  3. U_n = -4n: n = 128 gives -512.0 = 80000000h, still in range; 129 = 4*32 + 1 wraps.
UV_SCENES = [(0.0, 2.0, 1 / 64, 159), (500.0, 1.0, 0.0, 13), (0.0, -4.0, 0.0, 129)]


@pytest.mark.parametrize(("u", "du", "ddu", "first"), UV_SCENES)
def test_uv_wraps_where_it_leaves_the_10_22_range(u, du, ddu, first):
    s = st.uv_wrap_sweep(u, du, ddu)
    assert s.first_wrap() == first
    before, after = s.pixels < first, s.pixels >= first
    assert np.array_equal(s.u[before], s.exact[before])  # exact until then
    # and off by one whole 10.22 range, 2^32 / 2^22 = 1024 texels, after (up to pixel 255)
    assert np.allclose(np.abs(s.u[after] - s.exact[after]), 1024.0)


# ---- perspective ----------------------------------------------------------------------------
# Scene: U(x) = a x / (1 + g x) with a = 1 texel/pixel, g = 0.01 (1/w grows 1% per pixel).
# Writing U = (a/g)(1 - c/(c + x)), c = 1/g, the interpolation error of 1/(c + x) through
# nodes x_i is -prod(x - x_i) / ((c + x) prod(c + x_i)), which gives at pixel x:
#   affine (nodes 0, L):        U - chord = a g x (L - x) / ((1 + g L)(1 + g x))
#   quadratic (nodes 0, L/2, L): |U - q| = a g^2 |x (x - L/2)(x - L)| / ((1+gx)(1+gL/2)(1+gL))
# The asm tracks the odd pixels. Affine: L = 20, x = 9: 0.99 / (1.2 * 1.09) = 0.757;
# L = 24, x = 11: 1.43 / (1.24 * 1.11) = 1.039 > 1 (continuous threshold L = 23.46).
# Quadratic: L = 84, x = 17: 2.8475 / (1.17 * 1.42 * 1.84) = 0.931; L = 88, x = 17:
# 3.2589 / (1.17 * 1.44 * 1.88) = 1.029 > 1.
LENGTHS = range(4, 257, 4)
SCENE = st.SpanScene(a=1.0, g=0.01)


def test_affine_first_exceeds_one_texel_at_24_pixels():
    assert st.breaking_length("affine", SCENE, LENGTHS) == 24
    assert st.max_error("affine", SCENE, 20) == pytest.approx(0.99 / (1.2 * 1.09), abs=1e-4)
    assert st.max_error("affine", SCENE, 24) == pytest.approx(1.43 / (1.24 * 1.11), abs=1e-4)


def test_quadratic_first_exceeds_one_texel_at_88_pixels():
    assert st.breaking_length("quadratic", SCENE, LENGTHS) == 88
    assert st.max_error("quadratic", SCENE, 88) == pytest.approx(
        3.2589 / (1.17 * 1.44 * 1.88), abs=1e-4)


def test_resetup_error_is_the_first_subspans():
    # A sub-span from x_k is the same kind of curve with a_k = a/(1+g x_k)^2 and
    # g_k = g/(1+g x_k), both smaller, so the first sub-span has the largest error: the
    # affine error of an N-pixel span. N = 8, x = 3: 0.15/(1.08*1.03) = 0.135; N = 16, x = 7:
    # 0.63/(1.16*1.07) = 0.508; N = 32, x = 15: 2.55/(1.32*1.15) = 1.680. So every 8 and every
    # 16 pixels stay within a texel at any length; every 32 fails from L = 24, like affine.
    for n, want in ((8, 0.15 / (1.08 * 1.03)), (16, 0.63 / (1.16 * 1.07)),
                    (32, 2.55 / (1.32 * 1.15))):
        assert st.max_error(f"resetup{n}", SCENE, 256) == pytest.approx(want, abs=1e-4)
    assert st.breaking_length("resetup8", SCENE, LENGTHS) is None
    assert st.breaking_length("resetup16", SCENE, LENGTHS) is None
    assert st.breaking_length("resetup32", SCENE, LENGTHS) == 24


def test_resetup_ripple_has_one_arch_per_subspan():
    # Sub-span k (N = 16) has error a_k g_k j (16 - j) / ((1 + 16 g_k)(1 + g_k j)) at local
    # pixel j: zero at both ends, largest at the odd j = 7 (j(16-j) is the same at 7 and 9,
    # and 1 + g_k j is smaller at 7). The arches shrink along the span as a_k, g_k do.
    r = st.ripple(SCENE, 128, 16)
    assert np.all(r.error <= 0)  # the chords lie under the concave U
    for k in range(8):
        inside = (r.pixels >= 16 * k) & (r.pixels < 16 * k + 16)
        peak = np.argmax(np.abs(r.error[inside]))
        assert r.pixels[inside][peak] == 16 * k + 7
        xk = 16 * k
        ak, gk = 1 / (1 + 0.01 * xk) ** 2, 0.01 / (1 + 0.01 * xk)
        want = ak * gk * 7 * 9 / ((1 + 16 * gk) * (1 + 7 * gk))
        assert abs(r.error[inside][peak]) == pytest.approx(want, abs=1e-4)


def test_affine_bound_brackets_the_asm():
    for length in (24, 64, 128, 256):
        bound = st.affine_error_bound(SCENE, length)
        got = st.max_error("affine", SCENE, length)
        assert 0.97 * bound <= got <= bound + 1e-5
    assert st.affine_breaking_length(SCENE) == pytest.approx(1900 / 81)  # (100/81 - 1)/g


def test_unknown_method_and_bad_length_are_user_errors():
    from pentsim.masm.errors import PentsimError

    with pytest.raises(PentsimError, match="unknown perspective method"):
        st.perspective_u("cubic", SCENE, 16)
    with pytest.raises(PentsimError, match="multiples of 4"):
        st.perspective_u("affine", SCENE, 18)


# ---- x87 after MMX --------------------------------------------------------------------------
ONE_AND_HALF = 0x3FC00000  # float32 1.5
REAL_INDEFINITE = 0xFFC00000  # float32 QNaN indefinite: sign 1, exponent FFh, fraction 400000h


def test_x87_after_mmx_without_emms_computes_garbage():
    # Every MMX instruction sets TOP = 0 and all eight tags valid (SDM Vol. 1, 9.5.1), so
    # after one MMX instruction the x87 stack is full: FLD pushes onto physical register 7,
    # a stack overflow whose masked response loads the real indefinite, and FSTP m32 stores
    # FFC00000h. The FSTP pops register 7, leaving it empty, so the second FLD/FSTP works.
    # N = 0 (no MMX code) is fine; any N >= 1 breaks the first pair; EMMS fixes every N.
    for case in st.emms_sweep(range(4)):
        source = st.emms_probe_source(case.n_mmx, case.emms)
        if case.n_mmx == 0 or case.emms:
            assert (case.first, case.second) == (ONE_AND_HALF, ONE_AND_HALF)
            assert case.warnings == () and not case.status & 0x41
            continue
        assert (case.first, case.second) == (REAL_INDEFINITE, ONE_AND_HALF)
        assert case.status & 0x41 == 0x41  # IE and SF: stack fault
        fld = source.splitlines().index(
            "        fld   DWORD PTR x_in        ; the first x87 code after the MMX code") + 1
        mmx = source.splitlines().index("        movq  mm0, q") + 1
        name = f"<emms_probe n={case.n_mmx}>"
        assert any(w.startswith(f"{name}:{fld}:") and f"{name}:{mmx}:" in w and "EMMS" in w
                   for w in case.warnings)
