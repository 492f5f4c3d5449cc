"""A batch call's access log (exec/lane_access.py) lists, for every lane, the memory
accesses of that lane's scalar Trace, in the same order: loops of different lengths,
divergent branches, calls and indirect jumps, misaligned and fixed-address operands, and
random programs; a lane that ran a step through the scalar fallback (x87, DIV, a fault)
is reported as not logged rather than listed wrongly."""

from __future__ import annotations

import random

import numpy as np
import pytest

from pentsim.exec.batch import Batch
from tests.exec.lanes_check import Lane, _setup_batch, scalar_runs
from tests.exec.test_batch_control import (
    _R32,
    BRANCHES,
    LOOPS,
    READ,
    _instruction,
    _program,
    random_program,
)


def _logged(program, entry, lanes):
    """(the batch's AccessLog, each lane's scalar accesses)."""
    batch = Batch(program, len(lanes))
    _setup_batch(batch, lanes)
    args = [np.array([lane.args[k] for lane in lanes], np.int64)
            for k in range(len(lanes[0].args))]
    result = batch.call(entry, args, log_accesses=True)
    assert batch.memory.log is None  # detached after the call
    return result.accesses, [run.accesses for run in scalar_runs(program, entry, lanes,
                                                                  trace=True)]


def _as_list(got) -> list[tuple[int, int, bool]]:
    addresses, sizes, writes = got
    return list(zip(addresses.tolist(), sizes.tolist(), writes.tolist(), strict=True))


def _assert_same(log, scalar, logged_lanes) -> None:
    for k, want in enumerate(scalar):
        got = log.lane(k)
        if k in logged_lanes:
            assert got is not None and _as_list(got) == want, k
        else:
            assert got is None, k


def test_divergent_loops_list_each_lane_s_own_accesses():
    lanes = [Lane(args=[n]) for n in [1, 2, 3, 7, 1, 12, 5, 5, 9, 2, 4, 11]]
    log, scalar = _logged(LOOPS, "f", lanes)
    _assert_same(log, scalar, range(len(lanes)))
    assert len({len(a) for a in scalar}) > 5  # the lanes' lists differ in length


def test_branches_calls_and_indirect_jumps():
    lanes = [Lane(args=[v]) for v in range(-12, 20)]
    log, scalar = _logged(BRANCHES, "f", lanes)
    _assert_same(log, scalar, range(len(lanes)))


def test_misaligned_accesses():
    """movq at buf+4 or buf+2 (two dwords or four words a lane) is listed as one 8-byte
    access, as the scalar Trace lists it."""
    buf = READ.symbols["buf"].value
    pointers = [buf, buf + 8, buf + 4, buf, buf + 2, buf + 8]
    log, scalar = _logged(READ, "f", [Lane(args=[p]) for p in pointers])
    assert (buf + 4, 8, False) in scalar[2] and (buf + 2, 8, True) in scalar[4]
    _assert_same(log, scalar, range(len(pointers)))


def test_faulting_lanes_are_not_logged():
    """A step that faults in some lanes runs lane by lane (the scalar fallback) for every
    lane of the group: those lanes are reported as not logged, never listed wrongly."""
    buf = READ.symbols["buf"].value
    pointers = [buf, buf + 8, buf + 12, buf + 4, 0x12345678, buf]
    log, scalar = _logged(READ, "f", [Lane(args=[p]) for p in pointers])
    assert {2, 4} <= log.unlogged
    _assert_same(log, scalar, set(range(len(pointers))) - log.unlogged)


_LANE_BY_LANE = ("fild", "fadd", "fistp", "div", "rcr")  # run through the fallback


def _lockstep_program(seed: int, length: int = 40):
    """A random program of test_batch_control's instruction mix without the x87 and DIV
    blocks: every step runs in the lane code."""
    rng = random.Random(seed)
    labels: list[str] = []
    body: list[str] = []
    while len(body) < length:
        lines = _instruction(rng, labels)
        if not any(line.split()[0] in _LANE_BY_LANE for line in lines):
            body += lines
    code = ("mix PROC\n    xor eax, 9E3779B9h\n    ror eax, 5\n    ret\nmix ENDP\nf PROC\n"
            + "".join(f"    {line}\n" if not line.endswith(":") else f"{line}\n"
                      for line in body) + "    emms\n    ret\nf ENDP")
    return _program("buf DB 264 DUP(0)", code)


def _random_lanes(seed: int, n: int) -> list[Lane]:
    rng = np.random.default_rng(seed)
    return [Lane(regs={r: int(v) for r, v in zip(_R32 + ("ecx", "esi"),
                                                 rng.integers(0, 1 << 32, 6))},
                 memory={"buf": rng.bytes(264)}) for _ in range(n)]


def test_random_programs():
    """Random integer and MMX programs (loads, stores, read-modify-writes, PUSH/POP/CALL,
    divergent branches and loops), 24 lanes each: every logged lane's list against its
    Trace. A step the lanes cannot take together at run time (a rotate by counts that
    differ) still goes lane by lane; most programs have none."""
    whole = 0
    for seed in range(12):
        program = _lockstep_program(seed)
        lanes = _random_lanes(seed, 24)
        log, scalar = _logged(program, "f", lanes)
        assert len(log) > 0
        _assert_same(log, scalar, set(range(len(lanes))) - log.unlogged)
        whole += not log.unlogged
    assert whole >= 9


@pytest.mark.parametrize("seed", range(3))
def test_random_programs_through_the_fallback(seed):
    """With x87 and DIV blocks the lanes that ran them lane by lane are not logged; any
    other lane is listed exactly."""
    program = random_program(seed)
    lanes = _random_lanes(seed, 16)
    log, scalar = _logged(program, "f", lanes)
    assert log.unlogged
    _assert_same(log, scalar, set(range(len(lanes))) - log.unlogged)


def test_a_wrong_address_would_be_caught():
    """The comparison can fail: an access log of one lane shifted by one dword."""
    lanes = [Lane(args=[n]) for n in [3, 5]]
    log, scalar = _logged(LOOPS, "f", lanes)
    addresses, sizes, writes = log.lane(1)
    assert _as_list((addresses + 4, sizes, writes)) != scalar[1]
