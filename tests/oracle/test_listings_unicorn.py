"""Every runnable listing in asm/, with random inputs, agrees with unicorn (32-bit mode).

Compared after the entry returns: all eight GPRs, the MMX registers (the physical x87
registers' significands, which is what MMi is), every data segment and the stack. Inputs are
random within each wrapper's documented domain (its header comment), so a difference is a
difference in semantics, not a wrapper driven out of its contract.
"""

from __future__ import annotations

import re
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from pentsim import load
from pentsim.isa.registers import GPR32
from pentsim.masm.listing import includers
from tests.oracle.jit import IS_X86_64, SKIP_REASON
from tests.oracle.unicorn_run import assert_agrees_with_unicorn

ROOT = Path(__file__).resolve().parents[2]
CASES = 25
pytestmark = pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)


def _words(rng, n):
    return rng.integers(-0x8000, 0x8000, n, dtype=np.int16).tobytes()


def _dword(v: int) -> bytes:
    return struct.pack("<I", v & 0xFFFFFFFF)


def _qword(rng) -> bytes:
    return rng.integers(0, 1 << 63, dtype=np.uint64).tobytes()


def _float_bits(rng) -> int:
    """A REAL4 bit pattern; never a signalling NaN, which unicorn loads without quieting
    (oracles.md, x87 disagreement 8; the host-CPU tests cover that case)."""
    bits = _any_float_bits(rng)
    if bits & 0x7F800000 == 0x7F800000 and bits & 0x007FFFFF and not bits & 0x00400000:
        bits |= 0x00400000
    return bits


def _any_float_bits(rng) -> int:
    pick = rng.integers(0, 4)
    if pick == 0:  # halves and their neighbours: the rounding cases
        return struct.unpack("<I", struct.pack("<f", rng.integers(-1000, 1000) + 0.5))[0]
    if pick == 1:  # beyond the int32 range, infinities, NaNs
        return int(rng.choice([0x4F000000, 0xCF000001, 0x7F800000, 0xFF800000, 0x7FC00000,
                               0x4F7FFFFF, 0x00000001]))
    return int(rng.integers(0, 1 << 32))



def _part2_inputs(r) -> tuple[dict, tuple]:
    return ({"low_z": _qword(r), "high_z": _qword(r), "z_inc": _qword(r),
             "n_groups": _dword(r.integers(0, 65)), "x0": _dword(r.integers(0, 4)),
             "colors": _words(r, 256), "screen": _words(r, 260), "zbuf": _words(r, 260)}, ())


def _perspective_inputs(r) -> tuple[dict, tuple]:
    return ({k: _dword(r.integers(0, 1 << 32)) for k in ("u", "v", "du", "dv", "ddu", "ddv")}
            | {"n_iter": _dword(r.integers(1, 65))}, ())

# entry -> (file, inputs(rng) -> (memory, args))
LISTINGS = {
    "zbuf_part1": ("asm/article/zbuf_part1.asm",
                   lambda r: ({"z_start": _dword(r.integers(0, 1 << 32)),
                               "dz": _dword(r.integers(0, 1 << 32))}, ())),
    "zbuf_part2": ("asm/article/zbuf_part2.asm", _part2_inputs),
    "zbuf_part2 (tuned)": ("asm/kernels/zbuf_part2_tuned.asm", _part2_inputs),
    "zbuf_part34": ("asm/article/zbuf_part34.asm",
                    lambda r: ({"low_z": _qword(r), "n_end": _dword(r.integers(0, 4)),
                                "x0": _dword(r.integers(0, 4)), "colors": _words(r, 4),
                                "screen": _words(r, 8), "zbuf": _words(r, 8)}, ())),
    "zbuf_scanline": ("asm/article/zbuf_scanline.asm",
                      lambda r: ({"z_start": _dword(r.integers(0, 1 << 32)),
                                  "dz": _dword(r.integers(-1 << 20, 1 << 20)),
                                  "n_pixels": _dword(r.integers(0, 257)),
                                  "x0": _dword(r.integers(0, 4)), "colors": _words(r, 256),
                                  "screen": _words(r, 260), "zbuf": _words(r, 260)}, ())),
    "fast_ftol_call": ("asm/article/fast_ftol_call.asm",
                       lambda r: ({"ftol_in": _dword(_float_bits(r))}, ())),
    "_fast_ftol": ("asm/article/fast_ftol.asm", lambda r: ({}, (_float_bits(r),))),
    "_c_ftol": ("asm/kernels/c_ftol.asm", lambda r: ({}, (_float_bits(r),))),
    "perspective_setup": ("asm/kernels/perspective_setup.asm", _perspective_inputs),
    "perspective_setup (first)": ("asm/kernels/first/perspective_setup.asm",
                                  _perspective_inputs),
}


# Programs with their own unicorn comparison, and modules INCLUDEd by one (no END).
COVERED_ELSEWHERE = {"asm/kernels/passes.asm": "tests/kernels/test_unicorn.py",
                     "asm/kernels/first/passes.asm": "tests/kernels/test_unicorn.py",
                     "asm/kernels/variants/variants.asm": "tests/kernels/test_variants.py",
                     "asm/kernels/scene.asm": "tests/scene/test_scene_unicorn.py"}


def _ends(path: Path, seen: tuple[Path, ...] = ()) -> bool:
    """The file has an END, or INCLUDEs (at any depth) a file that has one."""
    text = path.read_text(encoding="latin-1")
    if re.search(r"^\s*END(\s|;|$)", text, re.IGNORECASE | re.MULTILINE):
        return True
    for name in re.findall(r"^\s*INCLUDE\s+(\S+)", text, re.IGNORECASE | re.MULTILINE):
        inc = (path.parent / name).resolve()
        if inc not in seen and inc.is_file() and _ends(inc, (*seen, inc)):
            return True
    return False


def _runnable(path: Path) -> bool:
    """A program ends (itself or through what it INCLUDEs) or is INCLUDEd by nothing; a
    module meant for INCLUDE does neither."""
    return _ends(path) or not includers(path)


def test_every_runnable_listing_is_covered():
    runnable = {str(p.relative_to(ROOT)) for p in (ROOT / "asm").rglob("*.asm") if _runnable(p)}
    assert runnable == {f for f, _ in LISTINGS.values()} | set(COVERED_ELSEWHERE)
    for test in COVERED_ELSEWHERE.values():
        assert (ROOT / test).is_file()


@pytest.mark.parametrize("entry", sorted(LISTINGS))
def test_listing_agrees_with_unicorn(entry):
    path, inputs = LISTINGS[entry]
    program = load(ROOT / path)
    rng = np.random.default_rng(zlib.crc32(entry.encode()))
    for case in range(CASES):
        memory, args = inputs(rng)
        regs = {n: int(rng.integers(0, 1 << 32)) for n in GPR32 if n != "esp"}
        where = f"{entry} case {case}: inputs {memory} args {args} regs {regs}"
        assert_agrees_with_unicorn(program, entry.split()[0], regs, memory, args, where)
