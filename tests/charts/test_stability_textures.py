"""Where the texture passes break: Num_Pix past turbulenceBuf, and octave sums in 16 bits.

Every breaking point is derived by hand in the comment above its test, from the listings'
arithmetic (alignPixNum, the 2048-byte buffer, the shifts of octave_quad.inc), or taken from
the numpy twin (pentsim.reference), never from a run of the asm.
"""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.charts import stability_textures as st
from pentsim.kernels.harness import KernelMachine, load_passes
from pentsim.kernels.scene import Scene
from pentsim.kernels.tables import tables
from pentsim.masm.errors import PentsimError
from pentsim.reference import noise, textures

# ---- Num_Pix past turbulenceBuf -----------------------------------------------------------
# alignPixNum = (Num_Pix + 3) & 0FFFCh. memset16 clears alignPixNum words, one MOVQ per
# four, from turbulenceBuf (1024 words = 2048 bytes): it stays inside while alignPixNum <=
# 1024, i.e. Num_Pix <= 1024; Num_Pix = 1025 gives alignPixNum = 1028 and the 257th MOVQ
# writes 8 bytes at turbulenceBuf + 256*8 = turbulenceBuf+0x800, the first byte past it.
# That holds up to Num_Pix = 65532 (alignPixNum 65532). From 65533 to 65536, Num_Pix + 3 is
# 65536..65539 and the 16-bit alignPixNum is 0: nothing is cleared, computed or coloured,
# but memcpy16 still copies Num_Pix words, so its 257th MOVQ reads at turbulenceBuf+0x800.
# 65537 gives alignPixNum 4: the same read fault.
SIZES_OK = (1, 1021, 1023, 1024)
SIZES_WRITE = (1025, 1028, 1029, 1100, 4096, 65532)
SIZES_READ = (65533, 65536, 65537)


def _check_overrun(program) -> None:
    assert [st.align_pix(n) for n in (1024, 1025, 65532, 65533, 65536, 65537)] == \
        [1024, 1028, 65532, 0, 0, 4]
    for texture in ("marble", "wood"):
        ok = st.overrun_sweep(SIZES_OK, texture, program)
        assert all(c.fault is None and c.matches_twin and not c.corrupted for c in ok)
    cases = st.overrun_sweep(SIZES_OK + SIZES_WRITE + SIZES_READ, "marble", program)
    assert st.first_fault(cases) == 1025
    for c in cases[len(SIZES_OK):]:
        kind = "read" if c.num_pix in SIZES_READ else "write"
        assert f"{kind} of 8 byte(s)" in c.fault, c.fault
        assert c.nearest.startswith("turbulenceBuf+0x800"), c.fault
        assert c.names_turbulence and c.corrupted == ()  # stopped before anything else
        entry = "mc_quad" if kind == "read" else "ms_quad"  # memcpy16 / memset16's loop
        assert entry in c.fault
    # The harness's own writes into turbulenceBuf are checked too: 257 quads do not fit.
    km = KernelMachine("565", program)
    with pytest.raises(PentsimError, match="do not fit in its region"):
        km.octave(0, 0, 1 << 16, 0, 257, 1)


def test_num_pix_past_1024_faults_naming_turbulence_buf():
    _check_overrun(load_passes())


def test_bad_overrun_inputs_are_user_errors():
    with pytest.raises(PentsimError, match="texture"):
        st.overrun_case(8, "noise")
    with pytest.raises(PentsimError, match="negative"):
        st.overrun_case(-1)


# ---- octave sums --------------------------------------------------------------------------
# octave_quad.inc adds |n| >> (5 + o) (or the even pixel's average of |n| >> 1, no larger)
# with PADDW. |n| <= 5793 (0.707 in Q13), so octave o adds at most 5793 >> (5 + o):
# 181, 90, 45, 22, 11, 5, 2, 1, then 0 from o = 8 (5793 < 2^13). Running totals:
DESIGN_BOUNDS = [181, 271, 316, 338, 349, 354, 356, 357, 357, 357, 357, 357]


def test_more_octaves_never_overflow_the_lanes():
    assert [st.sum_bound(n) for n in range(1, 13)] == DESIGN_BOUNDS
    km = KernelMachine("565")
    sums = {n: st.octave_sums(n, km=km) for n in range(1, 13)}
    span = st.STRIP_SCENE.row_spans(st.STRIP_ROWS[0])[0]
    for n, s in sums.items():
        assert np.array_equal(s.words, s.twin)
        assert np.array_equal(s.words[0], noise.simd_octave(
            tables("565"), span.u, span.v, span.du, span.dv, 64, n))  # the reference itself
        assert s.peak <= DESIGN_BOUNDS[n - 1] < 2**15  # so PADDW never wraps, signed or not
        assert s.clamped == 0  # and the textures' min(t, 255) never acts (twin: peak 160)
    for n in range(9, 13):  # octave 8 and up add 5793 >> 13 = 0
        assert np.array_equal(sums[n].words, sums[8].words)


# Amplitude: octave 0 shifted by s instead of 5 multiplies every octave by 2^(5 - s). Even
# s = 0 (32x) bounds the sum by 5793 + 2896 + 1448 = 10137 for three octaves and by
# sum(5793 >> o) = 11580 for any number: under 2^15, so no wrap at any amplitude the shift
# can express. What the larger amplitude does is pass the textures' clamp at 255: the
# design's three-octave peak on the strip is 151 (twin), so twice it (s = 4) reaches 302
# and the clamp acts; a single octave peaks at 123 at the design, 247 at s = 4: not yet.
def test_larger_amplitude_saturates_at_the_clamp_and_never_wraps():
    assert st.sum_bound(3, 0) == 10137 and st.sum_bound(40, 0) == 11580
    for shift in (4, 0):
        km = KernelMachine("565", st.gain_program(shift))
        for n in (1, 3):
            s = st.octave_sums(n, shift, km=km)
            assert np.array_equal(s.words, s.twin)
            assert s.peak <= s.bound < 2**15
        one, three = st.octave_sums(1, shift, km=km), st.octave_sums(3, shift, km=km)
        if shift == 4:
            assert one.clamped == 0 < three.clamped  # the first amplitude and count it acts
        else:
            assert one.clamped > 0.5  # 32x: most words are clamped even with one octave
    design = st.octave_sums(3)
    assert int(design.twin.max()) == 151
    assert int(st.octave_sums(1).twin.max()) == 123


def test_gain_sources_are_user_checked():
    with pytest.raises(PentsimError, match="PSRLW"):
        st.gain_source("", 16)
    with pytest.raises(PentsimError, match="octShift"):
        st.gain_source("no such line", 3)


# The lanes wrap, from the instruction: PADDW. Preset a buffer word to b and add t: PADDW
# gives (b + t) mod 2^16; PADDUSW would stop at FFFFh, PADDSW at 7FFFh. With three octaves
# on the strip t <= 151, so b = FFFFh - 99 wraps exactly the words with t >= 100, and
# b = 7FFFh - 99 crosses into the sign bit there (which PADDSW would clamp).
@pytest.mark.parametrize("bias", [0xFFFF - 99, 0x7FFF - 99])
def test_paddw_wraps_it_does_not_saturate(bias):
    p = st.wrap_probe(bias)
    assert np.array_equal(p.words, p.as_paddw())
    crossed = p.sums >= 100
    assert crossed.any()
    if bias > 0x8000:
        assert np.array_equal(p.wrapped, crossed)
        assert not np.array_equal(p.words, p.as_paddusw())
        assert (p.words[crossed] < 100).all()  # wrapped to small numbers
    else:
        assert not p.wrapped.any()
        assert not np.array_equal(p.words, p.as_paddsw())
        assert (p.words[crossed] >= 0x8000).all()  # negative as signed words


def test_wrapped_marble_shows_the_wrap():
    # Preset 65436: where t < 100 the word stays >= 65436 and the clamp gives 255; where
    # t >= 100 it wraps to t - 100, a small offset. The asm's colours are the marble table
    # at (2u + 5 min(word, 255)) >> 1 of those words (the twin's marble_index).
    bias = 0xFFFF - 99
    image = st.wrapped_marble(bias, width=64, height=4)
    scene = Scene("marble", 64, 4)
    t = tables("565")
    for y in range(4):
        span = scene.row_spans(y)[0]
        turb = noise.simd_octave(t, span.u, span.v, span.du, span.dv, 16, 3,
                                 np.full(64, bias, np.uint16))
        turb[0] = turb[1]
        u = textures.linear_coords(span.u, span.du, 64)
        assert np.array_equal(image[y], textures.marble(u, turb.astype(np.int64), t))
