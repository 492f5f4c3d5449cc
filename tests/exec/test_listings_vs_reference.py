"""The article's listings, run by pentsim, compute what the numpy references say they do."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

from pentsim import load
from pentsim.reference import ftol, perspective, zbuffer

ROOT = Path(__file__).resolve().parents[2]
rng = np.random.default_rng(1998)


def _run(path: str, **memory):
    raw = {k: (struct.pack("<I", v & 0xFFFFFFFF) if isinstance(v, int) else
               v.tobytes() if isinstance(v, np.ndarray) else v) for k, v in memory.items()}
    return load(ROOT / path).run(memory=raw)


@pytest.mark.parametrize("case", range(40))
def test_section1_initialisation(case):
    z_start, dz = (int(x) for x in rng.integers(0, 1 << 32, 2))
    run = _run("asm/article/zbuf_part1.asm", z_start=z_start, dz=dz)
    want = zbuffer.section1(z_start, dz)
    got = [int(run.array(n, np.uint64)[0]) for n in ("low_z", "high_z", "z_inc")]
    assert got == [want.low_z, want.high_z, want.z_inc]


@pytest.mark.parametrize("case", range(40))
def test_whole_scanline(case):
    n = int(rng.integers(0, 257)) if case else 15
    x0 = int(rng.integers(0, 4))
    z_start = int(rng.integers(0, 1 << 32))
    dz = int(rng.integers(-(1 << 20), 1 << 20))
    colors = rng.integers(0, 1 << 16, 256, dtype=np.uint16)
    screen = rng.integers(0, 1 << 16, 260, dtype=np.uint16)
    zbuf = rng.integers(-(1 << 15), 1 << 15, 260, dtype=np.int16)
    run = _run("asm/article/zbuf_scanline.asm", z_start=z_start, dz=dz, n_pixels=n, x0=x0,
               colors=colors, screen=screen, zbuf=zbuf)
    want = zbuffer.scanline(z_start, dz, colors[:n], screen[x0:x0 + n], zbuf[x0:x0 + n])
    got_screen, got_zbuf = run.array("screen", np.uint16), run.array("zbuf", np.int16)
    assert np.array_equal(got_screen[x0:x0 + n], want.screen)
    assert np.array_equal(got_zbuf[x0:x0 + n], want.zbuf)
    outside = np.r_[0:x0, x0 + n:260]
    assert np.array_equal(got_screen[outside], screen[outside])  # nothing else written
    assert np.array_equal(got_zbuf[outside], zbuf[outside])


@pytest.mark.parametrize("listing", ["asm/article/zbuf_part2.asm",
                                     "asm/kernels/zbuf_part2_tuned.asm"])
@pytest.mark.parametrize("case", range(20))
def test_section2_groups(case, listing):
    """The printed section #2 and the tuned one (asm/kernels/zbuf_section2_tuned.inc)
    against the reference: screen, Z-buffer and the Z state they leave."""
    groups, x0 = int(rng.integers(0, 65)), int(rng.integers(0, 4))
    low_z, high_z, z_inc = (int(x) for x in rng.integers(0, 1 << 63, 3, dtype=np.uint64))
    colors = rng.integers(0, 1 << 16, 256, dtype=np.uint16)
    screen = rng.integers(0, 1 << 16, 260, dtype=np.uint16)
    zbuf = rng.integers(-(1 << 15), 1 << 15, 260, dtype=np.int16)
    run = _run(listing, n_groups=groups, x0=x0, colors=colors,
               screen=screen, zbuf=zbuf, low_z=struct.pack("<Q", low_z),
               high_z=struct.pack("<Q", high_z), z_inc=struct.pack("<Q", z_inc))
    scr, zb = screen.copy(), zbuf.copy()
    for g in range(groups):
        at = slice(x0 + 4 * g, x0 + 4 * g + 4)
        grp = zbuffer.section2(low_z, high_z, z_inc, zb[at], scr[at], colors[4 * g:4 * g + 4])
        scr[at], zb[at], low_z, high_z = grp.screen, grp.zbuf, grp.low_z, grp.high_z
    assert np.array_equal(run.array("screen", np.uint16), scr)
    assert np.array_equal(run.array("zbuf", np.int16), zb)
    assert int(run.array("low_z", np.uint64)[0]) == low_z
    assert int(run.array("high_z", np.uint64)[0]) == high_z
    z_buffer = run.array("z_buffer", np.uint32)[0]
    assert z_buffer == run.machine.address("zbuf") + 2 * x0 + 8 * groups


@pytest.mark.parametrize("case", range(30))
def test_end_pixels(case):
    count, x0 = int(rng.integers(1, 4)), int(rng.integers(0, 4))
    low_z = int(rng.integers(0, 1 << 63, dtype=np.uint64))
    colors = rng.integers(0, 1 << 16, 4, dtype=np.uint16)
    screen = rng.integers(0, 1 << 16, 8, dtype=np.uint16)
    zbuf = rng.integers(-(1 << 15), 1 << 15, 8, dtype=np.int16)
    run = _run("asm/article/zbuf_part34.asm", n_end=count, x0=x0, colors=colors,
               screen=screen, zbuf=zbuf, low_z=struct.pack("<Q", low_z))
    at = slice(x0, x0 + count)
    scr, zb = screen.copy(), zbuf.copy()
    scr[at], zb[at] = zbuffer.section4(zbuffer.section3(low_z).cx, colors, scr[at], zb[at],
                                       count)
    assert np.array_equal(run.array("screen", np.uint16), scr)
    assert np.array_equal(run.array("zbuf", np.int16), zb)


HALVES = [0.5, 1.5, 2.5, -2.5, 3.5, -0.5, 1e10, -1e10, float("inf"), float("nan"), 2**31,
          -(2**31), 2**31 - 128, 0.49999997]


@pytest.mark.parametrize("x", HALVES + list(rng.normal(0, 1e5, 30)))
def test_fast_ftol(x):
    bits = struct.unpack("<I", struct.pack("<f", x))[0]
    run = _run("asm/article/fast_ftol_call.asm", ftol_in=bits)
    assert run.array("ftol_out", np.int32)[0] == ftol.fast_ftol_bits(np.uint32(bits))


@pytest.mark.parametrize("x", HALVES + list(rng.normal(0, 1e5, 30)))
def test_c_ftol_truncates(x):
    bits = struct.unpack("<I", struct.pack("<f", x))[0]
    run = load(ROOT / "asm/kernels/c_ftol.asm").run(args=[bits])
    assert run.regs["eax"] == int(ftol.c_ftol(np.float32(x))) & 0xFFFFFFFF
    assert run.regs["fpu_cw"] == 0x037F  # the caller's rounding mode is back


@pytest.mark.parametrize("case", range(30))
def test_perspective_setup(case):
    values = {k: int(rng.integers(0, 1 << 32)) for k in ("u", "v", "du", "dv", "ddu", "ddv")}
    n_iter = int(rng.integers(1, 65))
    run = _run("asm/kernels/perspective_setup.asm", n_iter=n_iter, **values)
    want = perspective.uv_out(n_iter=n_iter, **values)
    assert np.array_equal(run.array("uv_out", np.uint64)[:2 * n_iter], want)
