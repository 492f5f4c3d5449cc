"""Whole frames: the asm's pixels and Z-buffer equal the twin's (0 pixels may differ), and
what is drawn agrees with an independent ray cast of the cube: its silhouette (the
rasteriser, clipping) and, with the cube dipping into the floor, which of the two is in
front (the Z-buffer). Every test runs on both engines (the span calls as batch lanes, and
one call per span), and the frames over the kernels as first written too."""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.inputs import ENGINES
from pentsim.scene import geometry, hardware, twin
from pentsim.scene.batched import software_thread
from pentsim.scene.software import load_scene

from .scenes import ray_cast, small


@pytest.fixture(params=ENGINES)
def engine(request) -> str:
    return request.param


def _drawer(spec: geometry.SceneSpec, program, engine: str):
    """draw(index) -> (asm pixels, asm Z-buffer, the hardware frame's Z-buffer) of frame
    `index`, every frame on one software thread (as `pentsim scene` draws them)."""
    cam = geometry.camera(spec)
    screen, zbuf = hardware.draw(cam, geometry.object_centre(spec, cam))
    thread = software_thread(spec, engine, program)

    def draw(index: int) -> tuple[np.ndarray, ...]:
        pixels, depth = thread.draw(geometry.frame(spec, index, cam), screen, zbuf)
        return pixels, depth, zbuf
    return draw


def _assert_twin(spec, index, pixels, depth) -> None:
    want_pixels, want_depth = twin.render(spec, index)
    assert np.count_nonzero(pixels != want_pixels) == 0
    assert np.array_equal(depth, want_depth)


@pytest.mark.parametrize("texture, lighting, octaves", [
    ("marble", 1, 3), ("marble", 2, 1), ("wood", 0, 2), ("wood", 2, 4)])
def test_small_frames_match_the_twin(program, engine, texture, lighting, octaves):
    spec = small(texture=texture, lighting=lighting, octaves=octaves)
    draw = _drawer(spec, program, engine)
    for index in (0, 1):
        pixels, depth, _ = draw(index)
        _assert_twin(spec, index, pixels, depth)


@pytest.mark.parametrize("texture", ["marble", "wood"])
def test_the_first_written_kernels_draw_the_same_frames(engine, texture):
    """first/scene.asm: the same thread over the kernels as first written, the same twin."""
    spec = small(texture=texture, lighting=2)
    pixels, depth, _ = _drawer(spec, load_scene("first"), engine)(1)
    _assert_twin(spec, 1, pixels, depth)


def test_the_object_covers_its_ray_cast_silhouette(program, engine):
    spec = small(object_size=40)
    draw = _drawer(spec, program, engine)
    for index in range(spec.frames):
        _, depth, before = draw(index)
        hit, _ = ray_cast(spec, index)
        drawn = depth != before
        assert hit.sum() > 500
        assert np.count_nonzero(drawn != hit) == 0, index


def _spans(spec: geometry.SceneSpec, index: int) -> np.ndarray:
    return np.concatenate(geometry.frame(spec, index).spans)


def test_an_object_partly_off_screen_is_clipped(program, engine):
    """Centre near the left edge, then the bottom-right corner: spans stay on the screen,
    some are cut at x = 0 or at the right edge, some are 0 and 1 pixels long (the end-pixel
    cases), and the frame still matches the twin and the ray cast."""
    lengths = set()
    for offset in ((-1.0, 0.1), (0.9, 0.8)):
        spec = small(object_size=40, offset=offset, elevation=3.0)  # clear of the floor
        draw = _drawer(spec, program, engine)
        for index in range(spec.frames):
            spans = _spans(spec, index)
            assert (spans["x0"] >= 0).all() and (spans["x0"] + spans["n"] <= spec.width).all()
            assert ((spans["y"] >= 0) & (spans["y"] < spec.height)).all()
            lengths |= set(spans["n"].tolist())
            pixels, depth, before = draw(index)
            _assert_twin(spec, index, pixels, depth)
            hit, _ = ray_cast(spec, index)
            assert np.count_nonzero((depth != before) != hit) == 0
        last = _spans(spec, 0)
        clipped = (last["x0"] == 0) if offset[0] < 0 else \
            (last["x0"] + last["n"] == spec.width)
        assert clipped.any()
    assert {0, 1, 2, 3} <= lengths


def test_an_object_partly_behind_the_floor(program, engine):
    """The cube's centre on the floor (half of it below): where the exact cube is clearly nearer
    than the floor the object is drawn, where it is clearly farther the floor stays.
    "Clearly": by more than the template's error, 3 dz (the end pixels keep one Z) plus
    the flooring of both depths."""
    spec = small(object_size=40, elevation=0.0)
    tested = np.zeros(2, dtype=int)
    draw = _drawer(spec, program, engine)
    for index in range(spec.frames):
        pixels, depth, before = draw(index)
        _assert_twin(spec, index, pixels, depth)
        hit, z = ray_cast(spec, index)
        margin = np.full(hit.shape, np.inf)  # pixels outside every span: never drawn
        for s in _spans(spec, index):
            margin[s["y"], s["x0"]:s["x0"] + s["n"]] = 3 * abs(s["floats"][7]) / 65536 + 2
        front = hit & (z < before - margin)
        behind = hit & (z > before + margin)
        tested += front.sum(), behind.sum()
        drawn = depth != before
        assert drawn[front].all()
        assert not drawn[behind].any()
        assert not drawn[~hit].any()
    assert tested[0] > 1000 and tested[1] > 400  # the frames test both sides
