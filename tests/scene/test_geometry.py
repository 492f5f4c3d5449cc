"""The scene's geometry against independent computations: the object's screen size, the
spans' perspective set-up and depths against a ray cast of the cube, and the animation's
loop."""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.scene import geometry

from .scenes import ray_cast, ray_cast_uv, small


@pytest.mark.parametrize("size, width", [(36, 64), (120, 320), (400, 640)])
def test_object_size_is_the_bounding_sphere_s_screen_diameter(size, width):
    spec = geometry.SceneSpec(width=width, height=width * 3 // 4, object_size=size)
    cam = geometry.camera(spec)
    rng = np.random.default_rng(1)
    p = rng.normal(size=(200_000, 3))
    p = geometry.object_centre(spec, cam) + geometry.RADIUS * p / np.linalg.norm(
        p, axis=1, keepdims=True)
    x, y, _ = cam.project(p)
    radius = np.hypot(x - width / 2, y - spec.height / 2).max()
    assert abs(2 * radius - size) < 0.01 * size


def test_the_turn_loops():
    spec = small(frames=6)
    assert np.allclose(geometry.orientation(spec, 6), geometry.orientation(spec, 0))
    assert not np.allclose(geometry.orientation(spec, 3), geometry.orientation(spec, 0))


def _pixels_of(spans: np.ndarray):
    for s in spans:
        for p in range(int(s["n"])):
            yield s, p


def test_span_setup_follows_the_exact_perspective_and_depth():
    """At every pixel of every span: Table 1's U_p = u + p du + p(p-1)/2 ddu (and V_p)
    from the span's floats is within a third of a pixel's step of the ray cast's exact
    u (v): the quadratic's own error over 32 pixels of a close cube in strong
    perspective; and z + p dz is within 0.05 of the exact depth."""
    spec = geometry.SceneSpec(width=160, height=120, object_size=100, frames=5)
    worst_uv = worst_z = 0.0
    for index in range(spec.frames):
        u_exact, v_exact = ray_cast_uv(spec, index)
        _, z_exact = ray_cast(spec, index)
        for spans in geometry.frame(spec, index).spans:
            for s, p in _pixels_of(spans):
                f = s["floats"].astype(np.float64) / geometry.FIELD_UNITS
                y, x = int(s["y"]), int(s["x0"]) + p
                u = f[0] + p * f[2] + p * (p - 1) / 2 * f[4]
                v = f[1] + p * f[3] + p * (p - 1) / 2 * f[5]
                step = np.hypot(f[2], f[3])  # texels per pixel along the row
                off = max(abs(u - u_exact[y, x]), abs(v - v_exact[y, x]))
                worst_uv = max(worst_uv, off / step)
                worst_z = max(worst_z, abs(f[6] + p * f[7] - z_exact[y, x]))
    assert 0.01 < worst_uv < 1 / 3
    assert worst_z < 0.05


def test_spans_cover_each_pixel_at_most_once():
    spec = small(object_size=44, offset=(0.4, -0.3))
    for index in range(spec.frames):
        count = np.zeros((spec.height, spec.width), dtype=int)
        work = geometry.frame(spec, index)
        for spans in work.spans:
            for s in spans:
                count[s["y"], s["x0"]:s["x0"] + s["n"]] += 1
            assert (spans["n"] <= geometry.SPAN).all()
        assert count.max() == 1 and count.sum() == work.pixels


@pytest.mark.parametrize("bad, message", [
    ({"texture": "brick"}, "texture"), ({"object_size": 2}, "object size"),
    ({"object_size": 400}, "reach the camera"), ({"lighting": 3}, "lighting"),
    ({"octaves": 0}, "octaves"), ({"frames": 0}, "frames"), ({"width": 2}, "size")])
def test_bad_specs_are_refused(bad, message):
    with pytest.raises(ValueError, match=message):
        small(**bad)
