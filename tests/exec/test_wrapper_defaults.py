"""Each wrapper, run as it is (no inputs given), computes what the numpy reference computes
for the inputs its header declares.

The random-input tests beside this one overwrite every input, so they cannot notice a
default that disagrees with its own comment (zbuf_part2's low_z once held 1.03 where the
header said 16.5). Here the declared inputs are typed in again from the headers, the
wrapper's data must hold them, and its outputs must be the reference's for them.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from pentsim import load
from pentsim.reference import ftol, perspective, zbuffer

ROOT = Path(__file__).resolve().parents[2]
ONE = 1 << 16  # 1.0 in 16.16
ONE_22 = 1 << 22  # 1.0 in 10.22
FAR = 0x7FFF  # the Z-buffers' default word
MAXPIX = 256


def _q(run, name: str) -> int:
    return int(run.array(name, np.uint64)[0])


def _d(run, name: str, dtype=np.uint32) -> int:
    return int(run.array(name, dtype)[0])


def _declared_section1():
    """zbuf_part2/34's defaults: section #1's output for z_start = 16.0, dz = 0.5."""
    return zbuffer.section1(16 * ONE, ONE // 2)


def test_zbuf_part1():
    run = load(ROOT / "asm/article/zbuf_part1.asm").run()
    assert (_d(run, "z_start"), _d(run, "dz")) == (16 * ONE, ONE // 2)
    want = zbuffer.section1(16 * ONE, ONE // 2)
    assert (_q(run, "low_z"), _q(run, "high_z"), _q(run, "z_inc")) == \
        (want.low_z, want.high_z, want.z_inc)


def test_zbuf_part2():
    program = load(ROOT / "asm/article/zbuf_part2.asm")
    s1 = _declared_section1()
    run = program.run()
    data = {d.name: d.data for d in program.data_items if d.name}  # as assembled
    assert int.from_bytes(data["low_z"], "little") == s1.low_z
    assert int.from_bytes(data["high_z"], "little") == s1.high_z
    assert int.from_bytes(data["z_inc"], "little") == s1.z_inc
    groups = int.from_bytes(data["n_groups"], "little")
    x0 = int.from_bytes(data["x0"], "little")
    assert (groups, x0) == (4, 0)
    colors = np.frombuffer(data["colors"], np.uint16)
    screen = np.frombuffer(data["screen"], np.uint16).copy()
    zbuf = np.frombuffer(data["zbuf"], np.int16).copy()
    assert not colors.any() and not screen.any() and (zbuf == FAR).all()
    low_z, high_z = s1.low_z, s1.high_z
    for g in range(groups):
        at = slice(x0 + 4 * g, x0 + 4 * g + 4)
        grp = zbuffer.section2(low_z, high_z, s1.z_inc, zbuf[at], screen[at],
                               colors[4 * g:4 * g + 4])
        screen[at], zbuf[at], low_z, high_z = grp.screen, grp.zbuf, grp.low_z, grp.high_z
    assert np.array_equal(run.array("zbuf", np.int16), zbuf)
    assert np.array_equal(run.array("screen", np.uint16), screen)
    assert (_q(run, "low_z"), _q(run, "high_z")) == (low_z, high_z)
    # and by hand: pixel i is at Z = 16 + i/2, so its integer part is 16 + i // 2
    assert list(zbuf[:16]) == [16 + i // 2 for i in range(16)]


def test_zbuf_part34():
    run = load(ROOT / "asm/article/zbuf_part34.asm").run()
    s1 = _declared_section1()
    assert _q(run, "low_z") == s1.low_z  # "16.0 | 16.5", section #1's
    n_end, x0 = _d(run, "n_end"), _d(run, "x0")
    assert (n_end, x0) == (3, 0)
    screen, zbuf = np.zeros(8, np.uint16), np.full(8, FAR, np.int16)
    at = slice(x0, x0 + n_end)
    screen[at], zbuf[at] = zbuffer.section4(zbuffer.section3(s1.low_z).cx, np.zeros(4, np.uint16),
                                            screen[at], zbuf[at], n_end)
    assert np.array_equal(run.array("zbuf", np.int16), zbuf)
    assert np.array_equal(run.array("screen", np.uint16), screen)
    assert list(zbuf[:3]) == [16, 16, 16]  # the end pixels all take the first one's Z


def test_zbuf_scanline():
    run = load(ROOT / "asm/article/zbuf_scanline.asm").run()
    z_start, dz, n, x0 = (_d(run, k) for k in ("z_start", "dz", "n_pixels", "x0"))
    assert (z_start, dz, n, x0) == (16 * ONE, ONE // 2, 15, 0)
    colors = np.zeros(MAXPIX + 4, np.uint16)
    screen, zbuf = np.zeros(MAXPIX + 4, np.uint16), np.full(MAXPIX + 4, FAR, np.int16)
    want = zbuffer.scanline(z_start, dz, colors[:n], screen[x0:x0 + n], zbuf[x0:x0 + n])
    screen[x0:x0 + n], zbuf[x0:x0 + n] = want.screen, want.zbuf
    assert np.array_equal(run.array("zbuf", np.int16), zbuf)
    assert np.array_equal(run.array("screen", np.uint16), screen)
    assert (_q(run, "low_z"), _q(run, "high_z"), _q(run, "z_inc")) == \
        (want.low_z, want.high_z, want.z_inc)


def test_fast_ftol_call():
    run = load(ROOT / "asm/article/fast_ftol_call.asm").run()
    bits = _d(run, "ftol_in")
    assert bits == struct.unpack("<I", struct.pack("<f", 2.5))[0]
    assert _d(run, "ftol_out", np.int32) == int(ftol.fast_ftol_bits(np.uint32(bits))) == 2


def test_perspective_setup():
    run = load(ROOT / "asm/kernels/perspective_setup.asm").run()
    declared = {"u": 0, "v": 0, "du": ONE_22, "dv": ONE_22 // 2, "ddu": ONE_22 // 1024,
                "ddv": -ONE_22 // 1024 & 0xFFFFFFFF}
    assert {k: _d(run, k) for k in declared} == declared
    n_iter = _d(run, "n_iter")
    assert n_iter == 4
    want = perspective.uv_out(n_iter=n_iter, **declared)
    assert np.array_equal(run.array("uv_out", np.uint64)[:2 * n_iter], want)


@pytest.mark.parametrize("path", sorted((ROOT / "asm" / "article").glob("*.asm")),
                         ids=lambda p: p.name)
def test_every_article_wrapper_is_covered_here(path):
    tested = {"zbuf_part1", "zbuf_part2", "zbuf_part34", "zbuf_scanline", "fast_ftol_call",
              "fast_ftol"}  # fast_ftol takes its input as an argument: test_listings_vs_…
    assert path.stem in tested
