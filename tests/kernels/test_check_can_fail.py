"""The asm-vs-twin comparison is not vacuous: a corrupted table, or one changed constant or
line in the asm, makes the pixels differ. Each mutant is a copy of asm/ in a temporary
directory with one edit, assembled and rendered like the real one.

Not every edit is a bug: marble's u wraps at 4096 table entries, but any multiple of the
sine's 512-entry period would give the same pixels (`& 7FFh` is an equivalent mutant), and
a gradient's lowest bit is below what reaches a Q13 noise value in a small image. The
mutants here change what the pixels must be."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from pentsim.kernels import registry
from pentsim.kernels.harness import KernelMachine, load_kernels
from pentsim.kernels.scene import Scene
from pentsim.kernels.tables import tables
from pentsim.masm import assemble
from pentsim.reference import textures as tx

ROOT = Path(__file__).resolve().parents[2]
SCENE = {"wood": Scene("wood", 24, 6, zbuffer=True), "marble": Scene("marble", 24, 6),
         "fbm": Scene("fbm", 24, 6, perspective=True)}

# kernel set, file, text, replacement, scene it must break
MUTANTS = {
    "wood index x16": ("first", "simd_wood.asm", "wood15      DQ  000F000F000F000Fh",
                       "wood15      DQ  0010001000100010h", "wood"),
    "fade constant": ("first", "simd_octave.asm", "octFade     DQ  6000600060006000h",
                      "octFade     DQ  5FFF5FFF5FFF5FFFh", "marble"),
    "turbulence shift": ("first", "simd_octave.asm",
                         "octShift, 5\n        mov   DWORD PTR octShift+4, 0\noct_octave:",
                         "octShift, 4\n        mov   DWORD PTR octShift+4, 0\noct_octave:",
                         "marble"),
    "even pixels not averaged": ("first", "octave_quad.inc", "        paddw mm2, octPrevH",
                                 "        nop", "fbm"),
    "no pixel 0 = pixel 1": ("first", "passes.asm",
                             "        mov   WORD PTR turbulenceBuf, ax    ; pixel 0 = pixel 1",
                             "        nop", "wood"),
    "marble turbulence x12": ("first", "simd_marble.asm", "marble5     DQ  0005000500050005h",
                              "marble5     DQ  0006000600060006h", "marble"),
    # the tuned kernels' own constructs
    "tuned: marble u at half the frequency": ("tuned", "simd_marble.asm",
                                              "        psrld mm5, 20\n        mov   ebx",
                                              "        psrld mm5, 21\n        mov   ebx",
                                              "marble"),
    "tuned: marble turbulence x12": ("tuned", "simd_marble.asm",
                                     "marble5     DQ  0005000500050005h",
                                     "marble5     DQ  0006000600060006h", "marble"),
    "tuned: sqrt wood 16 T": ("tuned", "simd_wood.asm", "wood15Even  DQ  0000000F0000000Fh",
                              "wood15Even  DQ  0000001000000010h", "wood"),
    "tuned: linear wood 11 R": ("tuned", "simd_wood.asm", "wood10x15   DQ  000A000F000A000Fh",
                                "wood10x15   DQ  000B000F000B000Fh", "wood linear"),
    "tuned: the last group's colours": ("tuned", "simd_marble.asm",
                                        "mb_last:\nINCLUDE marble_colours.inc",
                                        "mb_last:", "marble"),
}
SCENE["wood linear"] = Scene("wood", 24, 6, variant="linear")


CORRUPTION = {"perm": 7, "octPerm": 7, "gradTable": 0x01000100,
              "gradPairs": 0x0100010001000100}  # else the lowest bit
TABLE_SCENE = {"woodTable": Scene("wood", 24, 6), "sqrtTable": Scene("wood", 24, 6),
               "sqrt10Table": Scene("wood", 24, 6), "MarbleTable": Scene("marble", 24, 6),
               "grayTable": Scene("noise", 24, 6), "gradTable": Scene("fbm", 24, 6),
               "perm": Scene("fbm", 24, 6), "octPerm": Scene("fbm", 24, 6),
               "gradPairs": Scene("fbm", 24, 6)}


def _differs(machine: KernelMachine, scene: Scene) -> int:
    result, _ = machine.render(scene)
    return int(np.count_nonzero(result.pixels != tx.render(scene)[0]))


@pytest.mark.parametrize("kernels", sorted(registry.KERNEL_SETS))
def test_the_unmutated_copy_matches(tmp_path, kernels):
    program = assemble(_copy(tmp_path) / registry.kernel_set(kernels).listing)
    for scene in SCENE.values():
        assert _differs(KernelMachine(scene.fmt, program), scene) == 0


@pytest.mark.parametrize("name", sorted(MUTANTS))
def test_a_changed_listing_is_caught(tmp_path, name):
    kernels, file, old, new, scene_name = MUTANTS[name]
    asm = _copy(tmp_path)
    passes = asm / registry.kernel_set(kernels).listing
    path = passes.parent / file
    text = path.read_text()
    assert text.count(old) == 1, f"the mutant's anchor must be unique in {file}"
    path.write_text(text.replace(old, new))
    program = assemble(passes)
    assert _differs(KernelMachine("565", program), SCENE[scene_name]) > 0


@pytest.mark.parametrize("kernels,symbol", [
    (k, name) for k in sorted(registry.KERNEL_SETS)
    for name in tables("565").images(load_kernels(k))])
def test_a_corrupted_table_is_caught(kernels, symbol):
    """Every table a kernel set declares is read: corrupt it and the pixels differ."""
    machine = KernelMachine("565", load_kernels(kernels))
    data = tables("565").images(machine.machine.program)[symbol].copy()
    data[1::3] ^= CORRUPTION.get(symbol, 1)  # every third entry
    machine.machine.write(symbol, data)
    assert _differs(machine, TABLE_SCENE[symbol]) > 0


def _copy(tmp_path: Path) -> Path:
    dest = tmp_path / "asm"
    shutil.copytree(ROOT / "asm", dest)
    return dest
