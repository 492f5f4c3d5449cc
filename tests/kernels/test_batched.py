"""The batched render draws what the scalar render and the exact twin draw, pixel for pixel.

Every texture of the registry, each variant, with and without perspective and Z-buffer,
both pixel formats and both lighting effects that need the asm (effect #2 reads the
turbulence the harness runs the asm for). The width is chosen so that the perspective
passes get two spans of different lengths (32 and 5 pixels) and the Z-buffer template has
end pixels (its data-dependent JGE makes the lanes diverge), and the height is more than
one block of lanes in one case, so the padding of a partial block is exercised too.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pentsim.kernels import registry
from pentsim.kernels.batched import BatchKernelMachine
from pentsim.kernels.harness import KernelMachine
from pentsim.kernels.scene import Scene
from pentsim.reference import textures

WIDTH, HEIGHT = 37, 6


def _cases():
    for name in registry.names():
        variants = registry.texture(name).variant_names or ("sqrt",)
        for variant, perspective, zbuffer in itertools.product(variants, (False, True),
                                                               (False, True)):
            yield name, variant, perspective, zbuffer


@pytest.fixture(scope="module")
def machines():
    return {fmt: (KernelMachine(fmt), BatchKernelMachine(fmt)) for fmt in ("565", "555")}


@pytest.mark.parametrize("texture,variant,perspective,zbuffer", list(_cases()))
def test_batched_render_matches_scalar_and_twin(machines, texture, variant, perspective,
                                                zbuffer):
    scene = Scene(texture, WIDTH, HEIGHT, octaves=3, variant=variant,
                  perspective=perspective, zbuffer=zbuffer)
    scalar, batched = machines["565"]
    want, _ = scalar.render(scene)
    got, _ = batched.render(scene)
    exact, exact_z = textures.render(scene)
    assert np.array_equal(got.pixels, want.pixels)
    assert np.array_equal(got.pixels, exact)
    assert got.steps == want.steps
    if zbuffer:
        assert np.array_equal(got.zbuf, want.zbuf) and np.array_equal(got.zbuf, exact_z)


@pytest.mark.parametrize("perspective", [False, True])
def test_turbulence_for_lighting_matches(machines, perspective):
    scene = Scene("marble", WIDTH, HEIGHT, octaves=2, fmt="555", perspective=perspective)
    scalar, batched = machines["555"]
    want, want_turb = scalar.render(scene, with_turbulence=True)
    got, got_turb = batched.render(scene, with_turbulence=True)
    assert np.array_equal(got_turb, want_turb)
    assert np.array_equal(got_turb, textures.render_turbulence(scene))
    assert np.array_equal(got.pixels, want.pixels)


def test_z_buffer_end_pixels_that_diverge(machines):
    """6 pixels: one group and two end pixels, near where the two planes cross, so the
    template's JGE goes both ways among the 40 rows."""
    scene = Scene("wood", 6, 40, octaves=2, zbuffer=True)
    scalar, batched = machines["565"]
    before = batched.batch.divergences if batched.batch is not None else 0
    want, _ = scalar.render(scene)
    got, _ = batched.render(scene)
    assert batched.batch.divergences > before
    assert np.array_equal(got.pixels, want.pixels) and np.array_equal(got.zbuf, want.zbuf)
    assert got.steps == want.steps


def test_rows_beyond_one_block_are_drawn(machines):
    scene = Scene("wood", 12, 7, octaves=2, zbuffer=True)
    scalar, _ = machines["565"]
    small = BatchKernelMachine("565", block=3)  # blocks of 3, 3 and 1 (+2 padding) rows
    want, _ = scalar.render(scene)
    got, _ = small.render(scene)
    assert np.array_equal(got.pixels, want.pixels) and got.steps == want.steps


def test_progress_reaches_every_row(machines):
    seen = []
    _, batched = machines["565"]
    batched.render(Scene("noise", 40, 5, perspective=True), lambda d, t: seen.append((d, t)))
    assert seen and seen[-1] == (5, 5) and all(a <= b for a, b in zip(seen, seen[1:]))
