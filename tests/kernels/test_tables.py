"""The tables: the article's set-ups as reconstructed (pentsim/kernels/tables.py), and the
lattice layouts the asm indexes without masking."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pentsim.kernels import tables as tab
from pentsim.masm.layout import assemble_text
from pentsim.render.image import channels


def test_sqrt_table():
    t = tab.sqrt_table()
    assert t.shape == (2048,) and t.dtype == np.uint16
    i = np.arange(2048)
    assert np.all(t.astype(np.int64) ** 2 <= i << 10)
    assert np.all((t.astype(np.int64) + 1) ** 2 > i << 10)  # floor(sqrt(i << 10))


@pytest.mark.parametrize("fmt", tab.FORMATS)
def test_colour_tables(fmt):
    wood, marble, gray = tab.wood_table(fmt), tab.marble_table(fmt), tab.gray_table(fmt)
    assert (len(wood), len(marble), len(gray)) == (6000, 5000, 512)
    np.testing.assert_array_equal(wood[:128], wood[128:256])  # a ring is 128 entries
    np.testing.assert_array_equal(marble[:512], marble[512:1024])  # a sine period is 512
    np.testing.assert_array_equal(gray[255:], gray[300])  # min(255, 2t) saturates
    codes = channels(gray[:128], fmt)
    assert np.all(np.diff(codes, axis=0) >= 0)  # grey levels only grow


def test_wood_is_black_to_brown_and_keeps_the_printed_green_mask():
    codes = channels(tab.wood_table("565"), "565")
    assert np.all(codes[:, 0] >= codes[:, 1] // 2)  # red dominates (brown)
    assert np.all(codes[:, 1] % 2 == 0)  # 565 green masked with 0xF8, as printed
    darkest, lightest = codes[:, 0].min(), codes[:, 0].max()
    assert (darkest, lightest) == (25 >> 3, 153 >> 3)  # 0.05*2*255 and 0.30*2*255


def test_colour_functions_sample_to_the_tables():
    for fmt in tab.FORMATS:
        np.testing.assert_array_equal(tab.wood_color(np.arange(6000.0), fmt),
                                      tab.wood_table(fmt))
        np.testing.assert_array_equal(tab.marble_color(np.arange(5000.0), fmt),
                                      tab.marble_table(fmt))


def test_lattice():
    lat = tab.lattice()
    assert sorted(lat.perm) == list(range(256))
    length = np.hypot(*lat.gradients.T.astype(float))
    assert np.all(np.abs(length - tab.GRAD_ONE) <= 1.0)  # unit vectors, rounded in Q14
    perm = tab.perm_table(lat)
    assert len(perm) == tab.PERM_ENTRIES and np.all(perm[256:512] == perm[:256])
    grad = tab.grad_table(lat)
    k = np.arange(tab.GRAD_ENTRIES)
    gx = (grad & 0xFFFF).astype(np.uint16).view(np.int16)
    np.testing.assert_array_equal(gx, lat.gradients[lat.perm[k % 256], 0])


def test_tables_are_cached_and_complete():
    t = tab.tables("555")
    assert t is tab.tables("555")
    assert set(t.symbols()) == {"sqrtTable", "sqrt10Table", "woodTable", "MarbleTable",
                                "grayTable", "perm", "octPerm", "gradTable", "gradPairs"}
    with pytest.raises(ValueError):
        tab.tables("888")


def test_sqrt10_is_ten_times_the_wrapped_radius():
    """sqrt10Table[q] = 10 (floor(sqrt(q << 10)) mod 1024), from math.isqrt (exact)."""
    want = [10 * (math.isqrt(q << 10) & 0x3FF) for q in range(tab.SQRT_ENTRIES)]
    np.testing.assert_array_equal(tab.tables("565").symbols()["sqrt10Table"], want)


def _program(text: str):
    return assemble_text(".586\n.MODEL FLAT\n.DATA\n" + text + "\n.CODE\nf PROC\nret\n"
                         "f ENDP\nEND\n")


def test_images_follow_the_declarations():
    """A table declared DD gets its values zero-extended to dwords, DW keeps words; a
    symbol the program does not declare is not written."""
    t = tab.tables("565")
    images = t.images(_program("MarbleTable DD 5000 DUP(0)\ngrayTable DW 512 DUP(0)"))
    assert set(images) == {"MarbleTable", "grayTable"}
    assert images["MarbleTable"].dtype == np.uint32 and images["grayTable"].dtype == np.uint16
    np.testing.assert_array_equal(images["MarbleTable"], t.marble.astype(np.int64))
    with pytest.raises(ValueError, match="holds 20 bytes"):
        t.images(_program("MarbleTable DD 5 DUP(0)"))
    with pytest.raises(ValueError, match="1-byte entries"):
        t.images(_program("grayTable DB 512 DUP(0)"))


def test_grad_pairs_hold_two_adjacent_corners():
    """gradPairs[k] = G[P[k mod 256]] | G[P[(k + 1) mod 256]] << 32 (gx low word), from the
    lattice itself; octPerm is perm."""
    t = tab.tables("565")
    lat = t.lattice
    g = lat.gradients.astype(np.int64) & 0xFFFF
    word = g[:, 0] | (g[:, 1] << 16)
    k = np.arange(tab.GRAD_ENTRIES)
    want = word[lat.perm[k % 256]] | (word[lat.perm[(k + 1) % 256]] << 32)
    np.testing.assert_array_equal(t.symbols()["gradPairs"].astype(np.int64), want)
    np.testing.assert_array_equal(t.symbols()["octPerm"], t.perm)
