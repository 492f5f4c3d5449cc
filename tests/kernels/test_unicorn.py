"""The texture listings under unicorn (32-bit mode) agree with pentsim: registers, MMX
registers, every data segment and the stack after each call, for every pass and routine.

This checks the simulator's semantics on these listings (the twins check the listings'
arithmetic). The screen and Z-buffer rows live at the bottom of the stack region, which
both machines map, so the comparison of the stack covers them. Inputs stay in each entry's
documented domain (passes.asm, simd_*.asm headers). Both kernel sets (tuned, first).
"""

from __future__ import annotations

import numpy as np
import pytest

from pentsim.exec.machine import STACK_SIZE, STACK_TOP
from pentsim.isa.registers import GPR32
from pentsim.kernels import registry
from pentsim.kernels.harness import load_kernels
from pentsim.kernels.tables import tables
from tests.oracle.jit import IS_X86_64, SKIP_REASON
from tests.oracle.unicorn_run import assert_agrees_with_unicorn

pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)
SCREEN = STACK_TOP - STACK_SIZE + 0x100  # 600 bytes; the stack in use is at the top
ZROW = STACK_TOP - STACK_SIZE + 0x400
PLAIN = ("woodPassMMX", "marblePassMMX", "turbulencePassMMX")
PERSPECTIVE = ("woodPassPerspMMX", "marblePassPerspMMX", "turbulencePassPerspMMX")
CASES = 6


def _dword(x) -> bytes:
    return (int(x) & 0xFFFFFFFF).to_bytes(4, "little")


def _coord(rng, spread: float) -> int:
    return int(round(rng.uniform(-spread, spread) * (1 << 22)))


def _inputs(rng, entry: str, program) -> tuple[dict, list[int]]:
    fmt = "565" if rng.random() < 0.5 else "555"
    memory = {name: data.tobytes() for name, data in tables(fmt).images(program).items()}
    n = int(rng.integers(0, 65))
    zbuffer = rng.random() < 0.5
    memory |= {"z_buffer": _dword(ZROW if zbuffer else 0),
               "z_start": _dword(rng.integers(0, 1 << 32)),
               "dz": _dword(rng.integers(-1 << 18, 1 << 18)),
               ZROW: rng.integers(-0x8000, 0x8000, 72, dtype=np.int16).tobytes(),
               SCREEN: rng.integers(0, 1 << 16, 72, dtype=np.uint16).tobytes()}
    coords = [_coord(rng, 3), _coord(rng, 3), _coord(rng, 0.1), _coord(rng, 0.1)]
    if entry in PERSPECTIVE:
        coords += [_coord(rng, 0.001), _coord(rng, 0.001)]
    args = [*coords, n, SCREEN, int(rng.integers(1, 6))]
    if entry.startswith("wood"):
        args.append(int(rng.integers(0, 2)))
    return memory, args


@pytest.mark.parametrize("kernels", sorted(registry.KERNEL_SETS))
@pytest.mark.parametrize("entry", PLAIN + PERSPECTIVE)
def test_pass_agrees_with_unicorn(entry, kernels):
    program = load_kernels(kernels)
    rng = np.random.default_rng(sum(map(ord, entry)))
    for case in range(CASES):
        memory, args = _inputs(rng, entry, program)
        regs = {n: int(rng.integers(0, 1 << 32)) for n in GPR32 if n != "esp"}
        where = f"{entry} ({kernels}) case {case}: args {args}"
        assert_agrees_with_unicorn(program, entry, regs, memory, args, where)
