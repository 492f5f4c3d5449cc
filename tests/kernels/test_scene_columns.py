"""Scene.span_columns gives every row the integers the per-span formula gives it alone.

The reference below is the per-span computation on one row at a time (one `uv_at` call on
two or three points, a 1-D `polyfit`), as the harness did it before the columns; the
columns compute all rows at once. Random views: sizes, angles, centres, perspective
strengths and span lengths.
"""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.kernels.scene import UV_ONE, Z_ONE, Z_SLOPE, Scene, Span


def _fixed(x: float, one: int) -> int:
    return int(np.rint(float(x) * one)) & 0xFFFFFFFF


def _steps(scene: Scene, axis: int, x0: int, n: int, y: int) -> tuple[int, int, int]:
    if not scene.perspective:
        a, b = scene.uv_at(np.array([x0, x0 + 1]), y)[axis]
        return _fixed(a, UV_ONE), _fixed(b - a, UV_ONE), 0
    last = max(n - 1, 1)
    p = np.array([0.0, last / 2, last])
    c2, c1, c0 = np.polyfit(p, scene.uv_at(x0 + p, y)[axis], 2)
    return _fixed(c0, UV_ONE), _fixed(c1 + c2, UV_ONE), _fixed(2 * c2, UV_ONE)


def _alone(scene: Scene, y: int) -> list[Span]:
    out = []
    for x0 in range(0, scene.width, scene.max_span):
        n = min(scene.max_span, scene.width - x0)
        u, du, ddu = _steps(scene, 0, x0, n, y)
        v, dv, ddv = _steps(scene, 1, x0, n, y)
        z0 = float(scene.z_at(x0, y))
        out.append(Span(y, x0, n, u, v, du, dv, ddu, ddv, _fixed(z0, Z_ONE),
                        _fixed(Z_SLOPE / scene.width, Z_ONE)))
    return out


@pytest.mark.parametrize("seed", range(12))
def test_columns_match_each_row_alone(seed):
    rng = np.random.default_rng(seed)
    scene = Scene(("wood", "marble", "noise", "fbm")[seed % 4], int(rng.integers(1, 700)),
                  int(rng.integers(1, 30)), perspective=bool(seed % 2),
                  angle=float(rng.uniform(0, 6.3)), alpha=float(rng.uniform(0, 1.5)),
                  centre=(float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3))),
                  perspective_span=int(rng.integers(1, 257)))
    columns = scene.span_columns(range(scene.height))
    for y in range(scene.height):
        want = _alone(scene, y)
        assert [c.row(y) for c in columns] == want
        assert scene.row_spans(y) == want
