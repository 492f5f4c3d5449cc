"""scene.asm under unicorn (32-bit mode) agrees with pentsim: registers, MMX registers,
every data segment and the stack after each call of sceneSetup, SIMD_Light and the two
scene passes (which run all of passes.asm's perspective path and the Z-buffer template).

The span record, the screen and the Z-buffer row live at the bottom of the stack region,
which both machines map, so the comparison of the stack covers them. Inputs stay in each
entry's documented domain (scene.asm's header).
"""

from __future__ import annotations

import struct

import numpy as np
import pytest

from pentsim.exec.machine import STACK_SIZE, STACK_TOP
from pentsim.isa.registers import GPR32
from pentsim.kernels.tables import tables
from pentsim.reference.scene import KA_Q8, KDS_Q8
from pentsim.scene.software import RecordLayout
from tests.oracle.jit import IS_X86_64, SKIP_REASON
from tests.oracle.unicorn_run import assert_agrees_with_unicorn

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)
BOTTOM = STACK_TOP - STACK_SIZE
SCREEN, ZROW, RECORDS = BOTTOM + 0x100, BOTTOM + 0x400, BOTTOM + 0x800
CASES = 6


def _coord(rng, spread: float) -> int:
    return int(round(rng.uniform(-spread, spread) * (1 << 22))) & 0xFFFFFFFF


def _float(rng) -> float:
    """A REAL4 in the set-up's range, a tie, or out of the int32 range (no NaN: unicorn
    loads signalling NaNs without quieting them, oracles.md)."""
    pick = rng.integers(0, 3)
    if pick == 0:
        return float(rng.integers(-1 << 20, 1 << 20)) + 0.5
    if pick == 1:
        return float(rng.choice([3e9, -3e9, 2.0**31, float("inf"), -float("inf")]))
    return float(rng.uniform(-2e9, 2e9))


def _memory(rng, program) -> dict:
    memory = {name: data.tobytes() for name, data in tables("565").images(program).items()}
    memory["lightKa"] = np.full(4, KA_Q8, dtype=np.int16).tobytes()
    memory["lightKds"] = np.full(4, KDS_Q8 << 4, dtype=np.int16).tobytes()
    memory[ZROW] = rng.integers(-0x8000, 0x8000, 72, dtype=np.int16).tobytes()
    memory[SCREEN] = rng.integers(0, 1 << 16, 72, dtype=np.uint16).tobytes()
    return memory


def _record(rng, layout: RecordLayout) -> bytes:
    rec = np.zeros(1, dtype=layout.dtype())
    rec["n"] = rng.integers(0, 65)
    rec["screen"], rec["zbuf"] = SCREEN, ZROW
    rec["floats"] = [_float(rng) for _ in range(10)]
    ints = [_coord(rng, 3), _coord(rng, 3), _coord(rng, 0.1), _coord(rng, 0.1),
            _coord(rng, 0.001), _coord(rng, 0.001), int(rng.integers(0, 1 << 31)),
            int(rng.integers(-1 << 22, 1 << 22)), int(rng.integers(-2000, 18000)),
            int(rng.integers(-600, 600))]
    rec["ints"] = np.array(ints, dtype=np.int64).astype(np.uint32).view(np.int32)
    return rec.tobytes()


@pytest.mark.parametrize("entry", ["marbleScenePassMMX", "woodScenePassMMX"])
def test_scene_pass_agrees_with_unicorn(program, entry):
    layout = RecordLayout.of(program)
    rng = np.random.default_rng(sum(map(ord, entry)))
    for case in range(CASES):
        memory = _memory(rng, program) | {RECORDS: _record(rng, layout)}
        args = [RECORDS, int(rng.integers(1, 6)), int(rng.integers(0, 3))]
        if entry.startswith("wood"):
            args.append(int(rng.integers(0, 2)))
        regs = {n: int(rng.integers(0, 1 << 32)) for n in GPR32 if n != "esp"}
        assert_agrees_with_unicorn(program, entry, regs, memory, args,
                                   f"{entry} case {case}: args {args}")


def test_scene_setup_agrees_with_unicorn(program):
    layout = RecordLayout.of(program)
    rng = np.random.default_rng(1998)
    for case in range(CASES):
        count = int(rng.integers(0, 5))
        memory = _memory(rng, program) | {
            RECORDS: b"".join(_record(rng, layout) for _ in range(count)) or b"\0"}
        regs = {n: int(rng.integers(0, 1 << 32)) for n in GPR32 if n != "esp"}
        assert_agrees_with_unicorn(program, "sceneSetup", regs, memory, [RECORDS, count],
                                   f"sceneSetup case {case}: {count} records")


def test_simd_light_agrees_with_unicorn(program):
    rng = np.random.default_rng(7)
    for case in range(CASES):
        n = 4 * int(rng.integers(0, 33))
        memory = _memory(rng, program)
        memory["turbulenceBuf"] = rng.integers(0, 1 << 16, n, dtype=np.uint16).tobytes()
        memory["lightTurb"] = rng.integers(0, 512, n, dtype=np.uint16).tobytes()
        memory[RECORDS] = struct.pack("<ii", int(rng.integers(-2000, 18000)),
                                      int(rng.integers(-600, 600)))
        effect = int(rng.integers(1, 3))
        regs = {n: int(rng.integers(0, 1 << 32)) for n in GPR32 if n != "esp"}
        assert_agrees_with_unicorn(program, "SIMD_Light", regs, memory, [RECORDS, n, effect],
                                   f"SIMD_Light case {case}: n {n}, effect {effect}")
