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


@pytest.mark.parametrize("options", [
    ["wood", "--variant", "linear", "--format", "555"],
    ["marble", "--perspective", "quadratic", "--lighting", "2", "--zbuffer"],
    ["fbm", "--lighting", "1", "--octaves", "4"],
    ["noise", "--zbuffer", "--format", "555", "--perspective", "quadratic"],
])
def test_render_command_draws_the_same_png_on_both_engines(tmp_path, capsys, options):
    import argparse

    from pentsim.render import command

    pngs = {}
    for engine in ("batched", "scalar"):
        parser = argparse.ArgumentParser(prog="pentsim")
        command.add_parser(parser.add_subparsers(dest="command", required=True))
        out = tmp_path / f"{engine}.png"
        args = parser.parse_args(["render", *options, "--size", "21x5", "--out", str(out),
                                  "--engine", engine])
        assert args.handler(args) == 0
        text = capsys.readouterr().out
        assert "exact twin: 0 mismatching pixels of 105" in text
        assert f"on the {engine} engine" in text
        pngs[engine] = out.read_bytes()
    assert pngs["batched"] == pngs["scalar"]


def test_a_report_runs_on_the_scalar_engine(tmp_path, capsys):
    import argparse

    from pentsim.render import command

    parser = argparse.ArgumentParser(prog="pentsim")
    command.add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["render", "marble", "--size", "8x2", "--report",
                              "--out", str(tmp_path / "m.png")])
    assert args.handler(args) == 0
    text = capsys.readouterr().out
    assert "on the scalar engine" in text and "clocks:" in text
