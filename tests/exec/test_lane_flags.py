"""The array forms of the EFLAGS functions agree with `isa/alu.py`'s, lane for lane.

Operands are random and edge values (0, 1, the sign bit and its neighbours, all ones) of
each size, results come from alu's own result functions, and every shift count 1..31 is
used; the condition predicates are checked on every EFLAGS pattern of the six status bits.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pentsim.exec import lane_flags
from pentsim.isa import alu

CASES = 3000
_RESULT = {  # flags function -> (result function taking (a, b, size, cf), takes a count)
    alu.flags_add: (lambda a, b, n, c: alu.add(a, b, n), False),
    alu.flags_adc: (alu.adc, False),
    alu.flags_sub: (lambda a, b, n, c: alu.sub(a, b, n), False),
    alu.flags_sbb: (alu.sbb, False),
    alu.flags_logic: (lambda a, b, n, c: alu.and_(a, b, n), False),
    alu.flags_inc: (lambda a, b, n, c: alu.inc(a, n), False),
    alu.flags_dec: (lambda a, b, n, c: alu.dec(a, n), False),
    alu.flags_neg: (lambda a, b, n, c: alu.neg(a, n), False),
    alu.flags_shl: (lambda a, b, n, c: alu.shl(a, b, n), True),
    alu.flags_shr: (lambda a, b, n, c: alu.shr(a, b, n), True),
    alu.flags_sar: (lambda a, b, n, c: alu.sar(a, b, n), True),
    alu.flags_mul: (lambda a, b, n, c: alu.mul(a, b, n), False),
    alu.flags_imul: (lambda a, b, n, c: alu.imul(a, b, n), False),
    alu.flags_imul_wide: (lambda a, b, n, c: alu.imul_wide(a, b, n), False),
}


def _operands(rng: np.random.Generator, size: int, n: int) -> np.ndarray:
    top = 1 << size
    s = top >> 1
    edges = np.array([0, 1, 2, 0xF, 0x10, s - 1, s, s + 1, top - 2, top - 1], np.int64)
    out = rng.integers(0, top, n, dtype=np.int64)
    pick = rng.random(n) < 0.5
    out[pick] = rng.choice(edges, int(pick.sum()))
    return out


def test_every_lane_form_is_checked() -> None:
    assert set(_RESULT) == set(lane_flags.LANE_FLAGS)


@pytest.mark.parametrize("size", [8, 16, 32])
@pytest.mark.parametrize("fn", list(_RESULT), ids=lambda f: f.__name__)
def test_lane_flags_match_scalar(fn, size: int) -> None:
    rng = np.random.default_rng([size, len(fn.__name__)])
    result, counted = _RESULT[fn]
    a = _operands(rng, size, CASES)
    b = rng.integers(1, 32, CASES) if counted else _operands(rng, size, CASES)
    cf = rng.integers(0, 2, CASES)
    r = np.array([result(int(x), int(y), size, int(c)) for x, y, c in zip(a, b, cf)],
                 dtype=np.uint64)
    want = np.array([fn(int(x), int(y), int(z), size, int(c))
                     for x, y, z, c in zip(a, b, r, cf)], np.uint32)
    wide = fn in (alu.flags_mul, alu.flags_imul_wide)
    rr = r if wide else r.astype(np.uint32)
    got = lane_flags.LANE_FLAGS[fn](a.astype(np.uint32), b.astype(np.uint32), rr, size,
                                    cf.astype(np.uint32))
    bad = np.flatnonzero(np.asarray(got) != want)
    assert not len(bad), (f"{fn.__name__}/{size}: {len(bad)} differ; a={a[bad[0]]:#x} "
                          f"b={b[bad[0]]:#x} r={int(r[bad[0]]):#x} cf={cf[bad[0]]}: lanes "
                          f"{int(got[bad[0]]):#x}, scalar {int(want[bad[0]]):#x}")


def test_per_lane_evaluates_any_rule() -> None:
    a = np.array([0x80, 0x01, 0xFF], np.uint32)
    b = np.array([1, 7, 3], np.uint32)
    r = np.array([alu.rol(int(x), int(y), 8) for x, y in zip(a, b)], np.uint32)
    got, fell_back = lane_flags.evaluate(alu.flags_rol, a, b, r, 8, 0)
    assert fell_back
    assert got.tolist() == [alu.flags_rol(int(x), int(y), int(z), 8) for x, y, z in
                            zip(a, b, r)]


def test_conditions_match_scalar_on_every_status_pattern() -> None:
    bits = [alu.CF, alu.PF, alu.AF, alu.ZF, alu.SF, alu.OF]
    patterns = [sum(b for b, on in zip(bits, mask) if on) | 2
                for mask in itertools.product((0, 1), repeat=6)]
    f = np.array(patterns, np.uint32)
    for cc, test in enumerate(alu.CONDITION_TESTS):
        assert lane_flags.condition(cc, f).tolist() == [bool(test(p)) for p in patterns], cc
