"""Every vector MMX operation agrees with its scalar definition in `isa/mmx_ops.py`.

The lanes of one call are the cases: random 64-bit values, values built from lane edge
patterns (0, 1, the sign bit, all ones, the largest positive ...) in every lane width, and
every shift count from 0 past the lane width, as immediates and as per-lane counts.
"""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.exec.lane_mmx import LANE_OPS, LANE_SHIFTS, MmxRow
from pentsim.isa import mmx_ops

CASES = 4000
_EDGES = {8: [0, 1, 0x7F, 0x80, 0x81, 0xFE, 0xFF],
          16: [0, 1, 0x7FFF, 0x8000, 0x8001, 0xFFFE, 0xFFFF, 0x00FF, 0xFF00],
          32: [0, 1, 0x7FFFFFFF, 0x80000000, 0x80000001, 0xFFFFFFFF, 0xFFFF, 0x8000]}


def _values(rng: np.random.Generator, n: int) -> np.ndarray:
    """n qwords: a third random, the rest edge patterns in 8-, 16- or 32-bit lanes."""
    out = rng.integers(0, 1 << 64, n, dtype=np.uint64, endpoint=False)
    for k in range(n // 3, n):
        width = (8, 16, 32)[k % 3]
        picks = rng.choice(_EDGES[width], 64 // width)
        out[k] = sum(int(p) << (width * i) for i, p in enumerate(picks))
    return out


def _rows(values: np.ndarray) -> MmxRow:
    return MmxRow(values.copy())


@pytest.mark.parametrize("name", sorted(LANE_OPS))
def test_lane_op_matches_scalar(name: str) -> None:
    rng = np.random.default_rng(sum(map(ord, name)))
    a, b = _values(rng, CASES), _values(rng, CASES)
    b[: CASES // 4] = a[: CASES // 4]  # equal operands: compares, saturation at 0
    d, s = _rows(a), _rows(b)
    LANE_OPS[name](d, s)()
    scalar = getattr(mmx_ops, name)
    want = np.array([scalar(int(x), int(y)) for x, y in zip(a, b)], dtype=np.uint64)
    bad = np.flatnonzero(d.u64 != want)
    assert not len(bad), (f"{name}: {len(bad)} of {CASES} differ, first a={int(a[bad[0]]):#x} "
                          f"b={int(b[bad[0]]):#x}: lanes {int(d.u64[bad[0]]):#x}, "
                          f"scalar {int(want[bad[0]]):#x}")
    assert np.array_equal(s.u64, b), f"{name} changed its source"


@pytest.mark.parametrize("name", sorted(LANE_SHIFTS))
def test_lane_shift_matches_scalar(name: str) -> None:
    rng = np.random.default_rng(sum(map(ord, name)))
    a = _values(rng, 600)
    scalar = getattr(mmx_ops, name)
    for count in [*range(0, 66), 127, 255]:
        d = _rows(a)
        LANE_SHIFTS[name](d)(count)
        want = np.array([scalar(int(x), count) for x in a], dtype=np.uint64)
        assert np.array_equal(d.u64, want), f"{name} by immediate {count}"
    counts = rng.integers(0, 70, len(a)).astype(np.uint64)
    counts[:50] = rng.integers(0, 1 << 64, 50, dtype=np.uint64, endpoint=False)  # huge
    d = _rows(a)
    LANE_SHIFTS[name](d)(counts)
    want = np.array([scalar(int(x), int(c)) for x, c in zip(a, counts)], dtype=np.uint64)
    assert np.array_equal(d.u64, want), f"{name} by per-lane counts"


def test_every_mmx_data_op_has_a_lane_form() -> None:
    assert set(LANE_OPS) | set(LANE_SHIFTS) == set(mmx_ops.MMX_OPS)
