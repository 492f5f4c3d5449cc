"""scene.asm's own routines against their twins, on thousands of random and edge inputs:
sceneSetup (fast_ftol of every field), SIMD_Light (section 7's lighting), and a scene
pass of 0 pixels; and its copy of the article's fast_ftol against the article's."""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.listings import listing
from pentsim.masm import assemble
from pentsim.reference import ftol
from pentsim.reference import scene as twin
from pentsim.scene import geometry
from pentsim.scene.software import SoftwareThread

from .scenes import small

RNG_SEED = 13


def _fast_ftol(program) -> list[tuple[str, bytes]]:
    """_fast_ftol's instructions: text and encoding, the address of `result` zeroed."""
    proc = {k.lower(): v for k, v in program.procs.items()}["_fast_ftol"]
    result = {k.lower(): v for k, v in program.symbols.items()}["result"].value
    where = result.to_bytes(4, "little")
    return [(i.text, i.encoding.replace(where, bytes(4))) for i in program.instructions
            if proc.start <= i.address < proc.end]


def test_fast_ftol_copy_is_the_article_s(program):
    article = _fast_ftol(assemble(listing("article/fast_ftol.asm")))
    ours = _fast_ftol(program)
    assert len(ours) == 4 and ours == article


@pytest.fixture(scope="module")
def thread(program):
    return SoftwareThread(small(), program)


def _spans(floats: np.ndarray) -> np.ndarray:
    spans = np.zeros(len(floats), dtype=geometry.SPAN_DTYPE)
    spans["floats"] = floats
    return spans


def test_scene_setup_is_fast_ftol_on_every_field(thread):
    rng = np.random.default_rng(RNG_SEED)
    edges = np.array([0.0, -0.0, 0.5, 1.5, 2.5, -0.5, -1.5, -2.5, 2**31 - 128, -2**31,
                      2**31, 3e9, -3e9, np.inf, -np.inf, np.nan, 1e-30, 8388607.5,
                      16777217.0, -16777217.0], dtype=np.float32)
    values = np.concatenate([
        edges, rng.uniform(-2e9, 2e9, 3000).astype(np.float32),
        (rng.integers(-2**24, 2**24, 1000) + 0.5).astype(np.float32),  # ties
        rng.normal(0, 50, 960).astype(np.float32)])
    floats = values[: len(values) // 10 * 10].reshape(-1, 10)
    for chunk in np.array_split(floats, 8):  # a triangle's worth of records at a time
        got = thread.converted(_spans(chunk))
        assert np.array_equal(got, ftol.fast_ftol(chunk))


@pytest.fixture(scope="module")
def spec_block(thread) -> int:
    return thread.machine.add_buffer("specBlock", 8)


def _light_asm(thread, block, colours, source, spec, dspec, effect):
    m = thread.machine
    n = len(colours)
    m.write("turbulenceBuf", colours.astype(np.uint16))
    if effect == 2:
        m.write("lightTurb", source.astype(np.uint16))
    m.write(block, (np.array([spec, dspec], dtype=np.int64) & 0xFFFFFFFF).astype(np.uint32))
    m.call("SIMD_Light", [block, n, effect])
    return m.read("turbulenceBuf", 2 * n, dtype=np.uint16)


@pytest.mark.parametrize("effect", [1, 2])
def test_simd_light_matches_its_twin(thread, spec_block, effect):
    rng = np.random.default_rng(RNG_SEED + effect)
    cases = [(0, 0), (16384, 0), (0, 512), (16384, -512), (-300, 40), (20000, -100),
             (32767, 1), (-32768, -1), (2**31 - 1, 1), (123456789, -98765)]
    cases += [(int(rng.integers(-2000, 18000)), int(rng.integers(-600, 600)))
              for _ in range(40)]
    for spec, dspec in cases:
        n = 4 * int(rng.integers(1, 257))
        colours = rng.integers(0, 65536, n)
        colours[:4] = (0, 0xFFFF, 0xF800, 0x07E0)
        source = rng.integers(0, 512, n) if effect == 2 else colours
        got = _light_asm(thread, spec_block, colours, source, spec, dspec, effect)
        want = twin.light(colours, source, spec, dspec, effect)
        assert np.array_equal(got, want), (spec, dspec, n)


def test_simd_light_brightens_with_the_specular_term():
    """Independent of the twin: with spec = 0 the factor is Ka (0.6), and with frac and
    spec near 1 it is Ka + Kds (1.8), clamped at the channel maximum."""
    c = np.array([(20 << 11) | (40 << 5) | 10] * 4)
    dark = twin.light(c, c, 0, 0, 1)
    assert (dark >> 11)[0] == round(20 * 0.6) and ((dark >> 5) & 63)[0] == round(40 * 0.6)
    source = np.full(4, 63)
    bright = twin.light(c, source, 16384, 0, 2)  # frac = 63/64
    assert (bright >> 11)[0] == 31 and ((bright >> 5) & 63)[0] == 63  # clamped
    assert (bright & 31)[0] == round(10 * (0.6 + 1.2 * 63 / 64) - 0.1)


def test_a_span_of_0_pixels_draws_nothing(thread):
    spec = thread.spec
    screen = np.arange(spec.width * spec.height, dtype=np.uint16).reshape(spec.height, -1)
    zbuf = np.full(screen.shape, 32767, dtype=np.int16)
    spans = np.zeros(3, dtype=geometry.SPAN_DTYPE)
    spans["y"], spans["x0"], spans["n"] = (0, 5, 47), (0, 63, 63), 0
    spans["floats"][:, 6] = 100.0 * 65536
    work = geometry.Frame(0, (spans,))
    pixels, depth = thread.draw(work, screen, zbuf)
    assert np.array_equal(pixels, screen) and np.array_equal(depth, zbuf)

