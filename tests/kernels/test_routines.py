"""Each asm routine against its numpy twin, called directly with its inputs laid out.

Scanline lengths 4..220 (the article's 4, 10, 20, 40, ... 220, rounded up to quads),
octave counts 1..5, coordinates with offsets of both signs and steps of both signs, and
inputs outside the documented domains (to exercise every wrap and clamp) must give the
same words, bit for bit. Every test runs on both kernel sets (tuned and as first written).
"""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.kernels import registry
from pentsim.kernels.harness import KernelMachine, load_kernels
from pentsim.kernels.tables import tables
from pentsim.reference import noise, perspective
from pentsim.reference import textures as tx

ONE = 1 << 22
LENGTHS = (4, 10, 20, 40, 60, 80, 100, 140, 180, 220)
T = tables("565")


@pytest.fixture(scope="module", params=sorted(registry.KERNEL_SETS))
def km(request) -> KernelMachine:
    """A 565 machine of each kernel set (this module's tests run on both)."""
    return KernelMachine("565", load_kernels(request.param))


def _fixed(x: float) -> int:
    return int(round(x * ONE)) & 0xFFFFFFFF


def _coords(rng, spread: float = 300.0) -> tuple[int, int, int, int]:
    """u, v anywhere in the 10.22 range, du, dv up to 2 texels per pixel either way."""
    u, v = (_fixed(rng.uniform(-spread, spread)) for _ in range(2))
    du, dv = (_fixed(rng.uniform(-2.0, 2.0)) for _ in range(2))
    return u, v, du, dv


@pytest.mark.parametrize("octaves", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("n", LENGTHS)
def test_octave(km, n, octaves):
    rng = np.random.default_rng(n * 10 + octaves)
    quads = (n + 3) // 4
    u, v, du, dv = _coords(rng)
    start = rng.integers(0, 1 << 16, 4 * quads).astype(np.uint16)  # it adds, and wraps
    got = km.octave(u, v, du, dv, quads, octaves, start)
    want = noise.simd_octave(T, u, v, du, dv, quads, octaves, start)
    np.testing.assert_array_equal(got, want)


def test_octave_typical_view(km):
    """The renders' own range: small steps near the origin."""
    for k in range(8):
        u, v = _fixed(-2 + 0.3 * k), _fixed(1.5 - 0.4 * k)
        du, dv = _fixed(1 / 64), _fixed(-1 / 256 * k)
        got = km.octave(u, v, du, dv, 16, 3)
        np.testing.assert_array_equal(got, noise.simd_octave(T, u, v, du, dv, 16, 3))


def test_octave_zero_quads_and_octaves(km):
    assert km.octave(0, 0, ONE, 0, 0, 3).size == 0
    start = np.arange(8, dtype=np.uint16)
    np.testing.assert_array_equal(km.octave(0, 0, ONE // 64, 0, 2, 0, start), start)


@pytest.mark.parametrize("octaves", [1, 3, 5])
@pytest.mark.parametrize("n", [4, 40, 220])
def test_octave_uv(km, n, octaves):
    rng = np.random.default_rng(n + 1000 * octaves)
    quads = (n + 3) // 4
    pu = rng.integers(0, 1 << 32, (quads, 2))
    pv = rng.integers(0, 1 << 32, (quads, 2))
    got = km.octave_uv(pu, pv, octaves)
    np.testing.assert_array_equal(got, noise.simd_octave_uv(T, pu, pv, octaves))


def test_octave_uv_matches_octave_on_a_linear_table(km):
    """The two loops share octave_quad.inc: a table of u + n du gives SIMD_Octave's words."""
    u, v, du, dv = _fixed(-1.3), _fixed(0.7), _fixed(0.02), _fixed(-0.011)
    quads = 12
    n = 4 * np.arange(quads)[:, None] + np.array([1, 3])
    pu = (u + n * du) & 0xFFFFFFFF
    pv = (v + n * dv) & 0xFFFFFFFF
    np.testing.assert_array_equal(km.octave_uv(pu, pv, 4), km.octave(u, v, du, dv, quads, 4))


def _turbulence(rng, n: int) -> np.ndarray:
    """Mostly in range, some above the clamps (255, 511) and near the top of a word."""
    t = rng.integers(0, 400, n)
    big = rng.random(n) < 0.1
    t[big] = rng.integers(255, 1 << 16, int(big.sum()))
    return t.astype(np.uint16)


@pytest.mark.parametrize("variant", ["linear", "sqrt"])
@pytest.mark.parametrize("n", LENGTHS)
def test_wood(km, variant, n):
    rng = np.random.default_rng(n + (7 if variant == "sqrt" else 0))
    n4 = (n + 3) // 4 * 4
    u, v, du, dv = _coords(rng, spread=3.0 if n % 20 else 400.0)
    turb = _turbulence(rng, n4)
    entry = "SIMD_Wood_Linear" if variant == "linear" else "SIMD_Wood_Sqrt"
    got = km.texture(entry, [u, v, du, dv, n4], turb)
    want = tx.wood(tx.linear_coords(u, du, n4), tx.linear_coords(v, dv, n4), turb, variant, T)
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("n", LENGTHS)
def test_marble(km, n):
    rng = np.random.default_rng(n + 99)
    n4 = (n + 3) // 4 * 4
    u, _, du, _ = _coords(rng)
    turb = _turbulence(rng, n4)
    got = km.texture("SIMD_Marble", [u, du, n4], turb)
    np.testing.assert_array_equal(got, tx.marble(tx.linear_coords(u, du, n4), turb, T))


def test_gray(km):
    turb = np.arange(0, 1 << 16, 97, dtype=np.uint16)[:512]
    got = km.texture("SIMD_Gray", [512], turb)
    np.testing.assert_array_equal(got, tx.gray(turb.astype(np.int64), T))


@pytest.mark.parametrize("entry,variant", [("SIMD_Wood_Linear_UV", "linear"),
                                           ("SIMD_Wood_Sqrt_UV", "sqrt"),
                                           ("SIMD_Marble_UV", None)])
@pytest.mark.parametrize("n", [4, 20, 100, 220])
def test_texture_uv(km, entry, variant, n):
    """The _UV routines read the perspective table and average the even pixels."""
    rng = np.random.default_rng(n + len(entry))
    n4 = (n + 3) // 4 * 4
    quads = n4 // 4
    spread = 4.0 if n < 100 else 600.0
    pu = np.array([_fixed(x) for x in rng.uniform(-spread, spread, 2 * quads)]).reshape(-1, 2)
    pv = np.array([_fixed(x) for x in rng.uniform(-spread, spread, 2 * quads)]).reshape(-1, 2)
    turb = _turbulence(rng, n4)
    table = km.write_uv(pu, pv)
    got = km.texture(entry, [table, n4], turb)
    u, v = tx.table_coords(pu), tx.table_coords(pv)
    want = tx.marble(u, turb, T) if variant is None else tx.wood(u, v, turb, variant, T)
    np.testing.assert_array_equal(got, want)


def test_zero_pixels_leave_the_buffer_alone(km):
    turb = np.arange(8, dtype=np.uint16)
    for entry, args in [("SIMD_Wood_Linear", [0, 0, 0, 0, 0]), ("SIMD_Marble", [0, 0, 0]),
                        ("SIMD_Gray", [0])]:
        km.machine.write("turbulenceBuf", turb)
        km.call(entry, args)
        np.testing.assert_array_equal(km.machine.read("turbulenceBuf", 16, dtype=np.uint16),
                                      turb)


def test_perspective_table_is_the_setup_listing(km):
    """perspSetup runs perspective_setup.asm as it is; uv_out matches its own twin."""
    span = [_fixed(0.5), _fixed(-0.25), _fixed(0.01), _fixed(0.003), 37, -21]
    km.machine.write(km.params, np.array(span, dtype=np.int64).astype(np.uint32))
    km.call("perspSetup", [km.params, 4 * 16])
    got = km.machine.read("uv_out", 8 * 32, dtype=np.uint64)
    want = perspective.uv_out(*span, n_iter=16)
    np.testing.assert_array_equal(got, want)
