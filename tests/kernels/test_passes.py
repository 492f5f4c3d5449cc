"""Whole passes (Listings 1-2, the perspective and Z-buffered forms) drawing scenes: the
asm's pixels equal the exact twin's, for every texture, format, wood variant, octave count,
view offset and angle, with and without perspective and Z-buffer.

Sizes are small (CI), but cover the shapes that matter: widths that are not a multiple
of 4 (the Z-buffer template's end pixels, the memcpy tail), 1-pixel scanlines, spans cut
by the 32-pixel perspective subdivision, and one long perspective span (n_iter = 55).
The options and the wood variants are drawn by both kernel sets (tuned, first).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pentsim.kernels import registry
from pentsim.kernels.harness import KernelMachine, load_kernels
from pentsim.kernels.scene import Scene
from pentsim.kernels.tables import FORMATS
from pentsim.reference import textures as tx

TEXTURES = ("noise", "fbm", "wood", "marble")


@pytest.fixture(scope="module", params=sorted(registry.KERNEL_SETS))
def each_kernels(request) -> dict[str, KernelMachine]:
    """A machine per pixel format of each kernel set."""
    program = load_kernels(request.param)
    return {fmt: KernelMachine(fmt, program) for fmt in FORMATS}


def _check(machines, scene: Scene) -> None:
    result, _ = machines[scene.fmt].render(scene)
    pixels, zbuf = tx.render(scene)
    bad = np.argwhere(result.pixels != pixels)
    assert bad.size == 0, f"{scene}: {len(bad)} pixels differ, first at (y, x) = {bad[0]}"
    if scene.zbuffer:
        np.testing.assert_array_equal(result.zbuf, zbuf)


@pytest.mark.parametrize("fmt", ["565", "555"])
@pytest.mark.parametrize("zbuffer", [False, True])
@pytest.mark.parametrize("perspective", [False, True])
@pytest.mark.parametrize("texture", TEXTURES)
def test_options(each_kernels, texture, perspective, zbuffer, fmt):
    _check(each_kernels, Scene(texture, 16, 8, fmt=fmt, perspective=perspective, zbuffer=zbuffer))


@pytest.mark.parametrize("variant,perspective,zbuffer",
                         list(itertools.product(["linear", "sqrt"], [False, True],
                                                [False, True])))
def test_wood_variants(each_kernels, variant, perspective, zbuffer):
    _check(each_kernels, Scene("wood", 37, 5, variant=variant, perspective=perspective,
                           zbuffer=zbuffer, angle=0.4, centre=(0.3, -0.6)))


@pytest.mark.parametrize("octaves", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("texture", ["fbm", "marble"])
def test_octaves(machines, texture, octaves):
    _check(machines, Scene(texture, 22, 3, octaves=octaves, zbuffer=octaves % 2 == 0))


@pytest.mark.parametrize("width,height", [(1, 2), (2, 1), (3, 3), (5, 2), (4, 1), (61, 2)])
def test_sizes(machines, width, height):
    for texture in ("wood", "marble"):
        _check(machines, Scene(texture, width, height, zbuffer=True))
        _check(machines, Scene(texture, width, height, perspective=True))


@pytest.mark.parametrize("centre,angle", [((0.0, 0.0), 0.0), ((-37.25, 12.5), 1.0),
                                          ((250.0, -300.0), -2.5), ((3.0, 3.0), 3.1)])
def test_offsets_and_angles(machines, centre, angle):
    """Offsets far from the origin (negative cells, sqrt and marble wraps), any direction."""
    for texture, variant in (("wood", "sqrt"), ("wood", "linear"), ("marble", "sqrt")):
        _check(machines, Scene(texture, 13, 3, variant=variant, centre=centre, angle=angle,
                               span_texels=9.0))


def test_long_perspective_spans(machines):
    """One pass call per 220-pixel scanline: perspective_setup's loop runs 55 times."""
    _check(machines, Scene("marble", 220, 2, perspective=True, perspective_span=220))
    _check(machines, Scene("wood", 220, 1, perspective=True, perspective_span=256,
                           zbuffer=True))


def test_scanlines_longer_than_the_buffer(machines):
    """1030 pixels: two spans of the plain pass (turbulenceBuf holds 1024)."""
    _check(machines, Scene("fbm", 1030, 1, octaves=1))


def test_turbulence_for_lighting(km):
    """span_turbulence (SIMD_Octave run alone) gives the turbulence the twin computes."""
    for perspective in (False, True):
        scene = Scene("marble", 19, 3, perspective=perspective)
        _, turb = km.render(scene, with_turbulence=True)
        np.testing.assert_array_equal(turb, tx.render_turbulence(scene))


def test_one_machine_serves_many_scenes(km):
    """Nothing a pass leaves behind (turbulenceBuf, z_buffer, uv_out) leaks into the next."""
    scenes = [Scene("wood", 40, 2, zbuffer=True), Scene("marble", 7, 2, perspective=True),
              Scene("noise", 9, 2), Scene("wood", 40, 2, zbuffer=True)]
    for scene in scenes:
        result, _ = km.render(scene)
        np.testing.assert_array_equal(result.pixels, tx.render(scene)[0])
