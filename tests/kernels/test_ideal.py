"""The method's own error: the exact twin (which the asm matches bit for bit, see
test_passes.py) against the float ideal, held above floors, and shown to catch a bug.

Two kinds of floor:

* Bounds derived from the formats, where the asm computes a value outright (no
  averaging): the noise at any coordinate, and the turbulence at the odd pixels.
  Noise (Q13 words): the fade s is exact to 2^-12 (Q12 before its << 2), and it
  multiplies |b - a| <= 2.84 in each of the two lerp stages: 2 x 2.84 x 2^-12 = 1.4e-3;
  each lerp's PMULHW floors and its << 2 loses up to 4 Q13 units: 2 x 4 x 2^-13 = 1.0e-3;
  the corners' PSRAD 16 floors: 2^-13 = 1.2e-4. Total 2.5e-3 -> NOISE_BOUND 2.6e-3.
  Turbulence (Q8): per octave the >> (5 + o) floors (< 1 unit) and the noise error
  (256 x 2.6e-3 / 2^o = 0.67 / 2^o): over any number of octaves < octaves + 1.34.
* Image floors, measured on the test scenes below at 64x64 and set about 2 dB under the
  measurement, so a regression of the method shows while the rounding of these exact
  tables and formats cannot trip them. What dominates (measured, not assumed): at the
  even pixels the average of |noise| misses the crease of |.| and the curvature over two
  pixels (64 px across 4 noise cells makes those pixels coarse: at 256x256 the same
  scenes measure 8-12 dB better); the wood's steep colour edge (22 of the 128 entries
  of a ring) turns index errors of a few entries into 16 red codes; the quadratic
  perspective is exact only to 0.08 pixel over a 32-pixel span. A gross bug lands far
  below: the broken twins at the end measure 8 dB (fade off by a factor 2) and 11.5 dB
  (no even-pixel average) on the scenes whose floors are 24.5 and 25 dB.
"""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.kernels.scene import Scene
from pentsim.kernels.tables import tables
from pentsim.reference import noise
from pentsim.reference import textures as tx
from pentsim.render.metrics import compare

NOISE_BOUND = 2.6e-3
T = tables("565")
ONE = 1 << 22

# (texture, variant, perspective, zbuffer, octaves) -> (PSNR floor dB, max code error)
FLOORS = {
    ("noise", "sqrt", False, False, 1): (31.0, 10),
    ("fbm", "sqrt", False, False, 3): (24.5, 19),
    ("fbm", "sqrt", False, False, 5): (22.5, 24),
    ("fbm", "sqrt", True, False, 3): (21.0, 39),
    ("wood", "sqrt", False, False, 3): (20.0, 16),
    ("wood", "linear", False, False, 3): (21.5, 16),
    ("wood", "sqrt", True, False, 3): (16.5, 16),
    ("wood", "sqrt", False, True, 3): (22.5, 16),
    ("marble", "sqrt", False, False, 3): (25.0, 24),
    ("marble", "sqrt", True, False, 3): (21.0, 42),
    ("marble", "sqrt", False, True, 3): (28.0, 21),
}


def _coords(rng, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Random reals, half of them within 2^-14 of a lattice line (where seams would be)."""
    u = rng.uniform(-300, 300, n)
    v = rng.uniform(-300, 300, n)
    near = rng.random(n) < 0.5
    u[near] = np.round(u[near]) + rng.uniform(-2**-14, 2**-14, int(near.sum()))
    return u, v


def _fixed(x: np.ndarray) -> np.ndarray:
    return np.rint(np.asarray(x) * ONE).astype(np.int64) & 0xFFFFFFFF


def test_noise_error_is_bounded_everywhere():
    rng = np.random.default_rng(5)
    u, v = _coords(rng, 200_000)
    u = _fixed(u) / ONE  # the ideal at the very coordinates the fixed point sees
    v = _fixed(v) / ONE
    u[u >= 512] -= 1024  # 10.22 is signed: what _fixed wrapped, wrap back
    v[v >= 512] -= 1024
    exact = noise.octave_noise(T, _fixed(u), _fixed(v)) / 8192.0
    err = np.abs(exact - noise.noise(T, u, v))
    assert err.max() <= NOISE_BOUND, f"max noise error {err.max():.2e}"


@pytest.mark.parametrize("octaves", [1, 3, 5])
def test_turbulence_error_at_computed_pixels(octaves):
    scene = Scene("fbm", 64, 16, octaves=octaves, angle=0.2)
    err = tx.render_turbulence(scene).astype(float) - tx.ideal_turbulence(scene)
    odd = np.abs(err[:, 1::2]).max()
    assert odd < octaves + 1.34, f"{octaves} octaves: odd-pixel error {odd:.2f} Q8 units"


@pytest.mark.parametrize("key", sorted(FLOORS), ids=lambda k: "-".join(map(str, k)))
def test_image_error_floor(key):
    texture, variant, perspective, zbuffer, octaves = key
    floor, max_code = FLOORS[key]
    scene = Scene(texture, 64, 64, variant=variant, perspective=perspective, zbuffer=zbuffer,
                  octaves=octaves)
    c = compare(tx.render(scene)[0], tx.ideal_render(scene), scene.fmt)
    print(f"{key}: {c.summary()}")
    assert c.psnr >= floor, c.summary()
    assert max(c.max_error) <= max_code, c.summary()


def test_floors_catch_a_broken_fade(monkeypatch):
    """A fade off by a factor 2 (PSLLW 3 for PSLLW 2) is a gross bug: far under the floor."""
    monkeypatch.setattr(noise, "_fade", _double_fade)
    scene = Scene("fbm", 64, 64)
    c = compare(tx.render(scene)[0], tx.ideal_render(scene), scene.fmt)
    assert c.psnr < FLOORS["fbm", "sqrt", False, False, 3][0] - 6, c.summary()


def test_floors_catch_a_missing_average(monkeypatch):
    """Even pixels left at 0 for each octave instead of averaged: under the floor."""
    original = noise._add_octave

    def no_evens(buf, n_a, n_b, octave):
        original(buf, n_a, n_b, octave)
        buf[..., 0::2] = 0

    monkeypatch.setattr(noise, "_add_octave", no_evens)
    scene = Scene("marble", 64, 64)
    c = compare(tx.render(scene)[0], tx.ideal_render(scene), scene.fmt)
    assert c.psnr < FLOORS["marble", "sqrt", False, False, 3][0] - 6, c.summary()


def _double_fade(f: np.ndarray) -> np.ndarray:
    from pentsim.reference.lanes import pmulhw, s16
    t2 = s16(pmulhw(f, f) << 1)
    w = s16(noise.FADE_ONE_AND_HALF - (f >> 1))
    return s16(pmulhw(t2, w) << 3)
