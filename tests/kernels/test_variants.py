"""The method variants of asm/kernels/variants/variants.asm against their numpy twins
(pentsim/reference/variants.py), bit for bit; against unicorn; and the check can fail.

Also the pentsim bugs found while writing them (xfail, strict: they pass when fixed)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pentsim.kernels.harness import KernelMachine
from pentsim.kernels.scene import Scene
from pentsim.kernels.tables import FORMATS, tables
from pentsim.masm import assemble, assemble_text
from pentsim.reference import noise
from pentsim.reference import textures as tx
from pentsim.reference import variants as tw
from pentsim.timing import time_call
from tests.oracle.jit import IS_X86_64, SKIP_REASON

ROOT = Path(__file__).resolve().parents[2]
VARIANTS = ROOT / "asm" / "kernels" / "variants" / "variants.asm"
ONE = 1 << 22
TWINS = {"wood": tx.wood, "marble": tx.marble_twin}  # the exact twin of each texture


@pytest.fixture(scope="module")
def program():
    return assemble(VARIANTS)


@pytest.fixture(scope="module")
def kms(program) -> dict[str, KernelMachine]:
    return {fmt: KernelMachine(fmt, program) for fmt in FORMATS}


def _coord(rng, spread: float) -> int:
    return int(round(rng.uniform(-spread, spread) * ONE)) & 0xFFFFFFFF


def _octave_every(km: KernelMachine, u, v, du, dv, quads, octaves) -> np.ndarray:
    km.machine.write("turbulenceBuf", np.zeros(4 * quads, dtype=np.uint16))
    base = km.machine.address("turbulenceBuf")
    km.call("SIMD_Octave_Every", [u, v, du, dv, quads, base, octaves])
    return km.machine.read("turbulenceBuf", 8 * quads, dtype=np.uint16)


# ---- SIMD_Octave_Every -------------------------------------------------------------------------
def test_the_noise_block_is_octave_quads_own():
    """octave_every_noise.inc is a verbatim copy of the first part of octave_quad.inc as
    first written (its instructions, whatever the comments say), so the two routines compute
    the same noise; the tuned octave_quad.inc computes the same bits as the first one (the
    twin tests of both kernel sets in test_routines.py)."""
    def instructions(path: Path) -> list[str]:
        lines = (line.split(";")[0].strip() for line in path.read_text().splitlines())
        return [re.sub(r"\s+", " ", line) for line in lines if line]

    block = instructions(VARIANTS.parent / "octave_every_noise.inc")
    full = instructions(ROOT / "asm" / "kernels" / "first" / "octave_quad.inc")
    assert len(block) > 50 and full[:len(block)] == block
    assert full[len(block)].startswith("pslld mm2, 16")  # octave_quad.inc's averaging starts


def test_octave_every_matches_its_twin(kms):
    km, t = kms["565"], tables("565")
    rng = np.random.default_rng(5)
    for case in range(24):
        u, v = _coord(rng, 300), _coord(rng, 300)  # anywhere, wrapping included
        du, dv = _coord(rng, 0.3), _coord(rng, 0.3)
        quads, octaves = int(rng.integers(0, 24)), int(rng.integers(0, 6))
        got = _octave_every(km, u, v, du, dv, quads, octaves)
        want = tw.simd_octave_every(t, u, v, du, dv, quads, octaves)
        assert np.array_equal(got, want), f"case {case}: {u=:#x} {v=:#x} {du=:#x} {dv=:#x}"


def test_octave_every_odd_pixels_are_simd_octaves(kms):
    """Only the even pixels differ from SIMD_Octave's: the odd ones are bit for bit its."""
    km, t = kms["565"], tables("565")
    u, v, du, dv = _coord(np.random.default_rng(1), 2), 3 * ONE // 7, ONE // 9, -ONE // 31
    got = _octave_every(km, u, v, du, dv, 16, 4)
    assert np.array_equal(got[1::2], noise.simd_octave(t, u, v, du, dv, 16, 4)[1::2])
    assert not np.array_equal(got[0::2], noise.simd_octave(t, u, v, du, dv, 16, 4)[0::2])


def _screen(km: KernelMachine, n: int) -> np.ndarray:
    return km.machine.read(km.screen, 2 * n, dtype=np.uint16)


@pytest.mark.parametrize("fmt", FORMATS)
def test_every_pixel_passes_match_their_twin(kms, fmt):
    km, t = kms[fmt], tables(fmt)
    rng = np.random.default_rng(len(fmt) + int(fmt))
    for case in range(10):
        n = int(rng.choice([0, 1, 2, 3, 4, 5, 13, 64, 101]))
        span = Scene("wood", max(n, 1), 1).row_spans(0)[0]
        coords = [_coord(rng, 2), _coord(rng, 2), _coord(rng, 0.05), _coord(rng, 0.05)]
        span = type(span)(0, 0, n, *coords, 0, 0, 0, 0)
        octaves = int(rng.integers(1, 6))
        for texture, variant in (("wood", "linear"), ("wood", "sqrt"), ("marble", "")):
            entry = "woodPassEveryMMX" if texture == "wood" else "marblePassEveryMMX"
            args = [*coords, n, km.screen, octaves] + \
                ([int(variant == "linear")] if texture == "wood" else [])
            km.call(entry, args)
            want = tw.scanline_every(TWINS[texture], variant, span, octaves, t)
            assert np.array_equal(_screen(km, n), want), f"{fmt} case {case}: {entry} {n=}"


# ---- perspDivide ---------------------------------------------------------------------------------
def test_divide_params_are_the_scenes_exact_coordinates():
    scene = Scene("marble", 80, 6, perspective=True, angle=0.4, centre=(0.3, -1.2))
    p = np.arange(40, dtype=np.float64)
    for y in range(scene.height):
        au, bu, av, bv, c, d = tw.divide_params(scene, y, 40)
        u, v = scene.uv_at(40 + p, y)
        assert np.allclose((au * p + bu) / (c * p + d) / ONE, u, rtol=0, atol=1e-12)
        assert np.allclose((av * p + bv) / (c * p + d) / ONE, v, rtol=0, atol=1e-12)


def test_x87_round_is_round_to_nearest_even():
    from fractions import Fraction as F

    assert tw.x87_round(F(1, 3), 4) == F(11, 32)  # 0.0101|0101... -> 0.01011
    assert tw.x87_round(F(17, 16), 4) == F(1)  # a tie: to the even significand 1000
    assert tw.x87_round(F(19, 16), 4) == F(5, 4)  # a tie: 1.0011 -> 1.010
    assert tw.x87_round(F(-19, 16), 4) == F(-5, 4)
    assert tw.x87_round(F(2**70 + 1), 64) == F(2**70)
    assert tw.fistp(F(5, 2)) == 2 and tw.fistp(F(-7, 2)) == -4 and tw.fistp(F(2**31)) == -2**31


def test_persp_divide_matches_its_twin(kms):
    """uv_out after perspDivide, for scenes with strong and no perspective."""
    km = kms["565"]
    block = km.machine.add_buffer("testParams", 48)
    for alpha, angle in ((0.8, 0.0), (1.6, 0.7), (0.0, 2.0)):
        scene = Scene("wood", 256, 5, perspective=alpha > 0, alpha=alpha, angle=angle)
        for y in (0, 4):
            params = tw.divide_params(scene, y, 0)
            km.machine.write(block, tw.params_block(params))
            km.call("perspDivide", [block, 64])
            rows = km.machine.read("uv_out", 16 * 64, dtype=np.int32).reshape(64, 4)
            pu, pv = tw.persp_divide(params, 64)
            assert np.array_equal(rows[:, [1, 0]], pu), (alpha, angle, y)
            assert np.array_equal(rows[:, [3, 2]], pv), (alpha, angle, y)
            exact_u, exact_v = scene.uv_at(np.arange(1, 256, 2, dtype=np.float64), y)
            assert np.abs(pu.reshape(-1) / ONE - exact_u).max() <= 1 / ONE  # exact, rounded
            assert np.abs(pv.reshape(-1) / ONE - exact_v).max() <= 1 / ONE


@pytest.mark.parametrize("fmt", FORMATS)
def test_divide_passes_match_their_twin(kms, fmt):
    km, t = kms[fmt], tables(fmt)
    block = km.machine.add_buffer(f"passParams{fmt}", 48)
    scene = Scene("marble", 200, 3, perspective=True, alpha=1.2, angle=0.3, fmt=fmt)
    for y, n, octaves in ((0, 0, 3), (1, 1, 1), (1, 7, 5), (2, 200, 3), (0, 61, 2)):
        params = tw.divide_params(scene, y, 0)
        km.machine.write(block, tw.params_block(params))
        for texture, variant in (("marble", ""), ("wood", "sqrt"), ("wood", "linear")):
            entry = "marblePassDivideMMX" if texture == "marble" else "woodPassDivideMMX"
            args = [block, n, km.screen, octaves] + \
                ([int(variant == "linear")] if texture == "wood" else [])
            km.call(entry, args)
            want = tw.scanline_divide(TWINS[texture], variant, params, n, octaves, t)
            assert np.array_equal(_screen(km, n), want), f"{entry} {y=} {n=}"


def test_affine_spans_restart_from_the_exact_coordinates():
    scene = Scene("marble", 50, 4, perspective=True)
    spans = tw.affine_spans(scene, 2, 16)
    assert [(s.x0, s.n) for s in spans] == [(0, 16), (16, 16), (32, 16), (48, 2)]
    for s in spans:
        (u0, u1), _ = scene.uv_at(np.array([s.x0, s.x0 + s.n], dtype=np.float64), 2)
        start = ((s.u + 2**31) % 2**32 - 2**31) / ONE
        step = ((s.du + 2**31) % 2**32 - 2**31) / ONE
        assert abs(start - u0) <= 1 / ONE and abs(start + s.n * step - u1) < s.n / ONE
    assert [(s.x0, s.n) for s in tw.affine_spans(scene, 0, None)] == [(0, 50)]


# ---- the check can fail ----------------------------------------------------------------------
MUTANTS = {  # anchor in variants.asm -> replacement
    "even pair not stepped to the odd": (
        "        paddd mm6, evStep1U         ; the odd pair: U + du", "        nop"),
    "FDIV by two": ("        fdivr pdOne                     ; q",
                    "        fdivr pdTwo                     ; q"),
}


@pytest.mark.parametrize("name", sorted(MUTANTS))
def test_a_changed_variant_is_caught(tmp_path, name):
    old, new = MUTANTS[name]
    asm = tmp_path / "asm"
    shutil.copytree(ROOT / "asm" / "kernels", asm / "kernels")
    shutil.copytree(ROOT / "asm" / "article", asm / "article")
    path = asm / "kernels" / "variants" / "variants.asm"
    text = path.read_text()
    assert text.count(old) == 1
    path.write_text(text.replace(old, new))
    km, t = KernelMachine("565", assemble(path)), tables("565")
    if "FDIV" in name:
        block = km.machine.add_buffer("mutantParams", 48)
        params = tw.divide_params(Scene("marble", 64, 2, perspective=True), 1, 0)
        km.machine.write(block, tw.params_block(params))
        km.call("marblePassDivideMMX", [block, 64, km.screen, 3])
        want = tw.scanline_divide(tx.marble_twin, "", params, 64, 3, t)
    else:
        span = Scene("marble", 64, 2).row_spans(1)[0]
        km.call("marblePassEveryMMX", [*span.args(False), 64, km.screen, 3])
        want = tw.scanline_every(tx.marble_twin, "", span, 3, t)
    assert np.count_nonzero(_screen(km, 64) != want) > 0


def test_the_twins_do_not_import_the_simulator():
    code = ("import sys, pentsim.reference.variants; "
            "bad = [m for m in sys.modules if m.startswith(('pentsim.exec', 'pentsim.isa.alu', "
            "'pentsim.isa.mmx_ops', 'pentsim.isa.f80', 'pentsim.timing', "
            "'pentsim.kernels.harness'))]; print(bad); sys.exit(1 if bad else 0)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


# ---- unicorn -----------------------------------------------------------------------------------
UNICORN_ENTRIES = ("SIMD_Octave_Every", "perspDivide", "woodPassEveryMMX", "marblePassEveryMMX",
                   "woodPassDivideMMX", "marblePassDivideMMX")


def _unicorn_inputs(rng, entry: str, program) -> tuple[dict, list[int]]:
    from pentsim.exec.machine import STACK_SIZE, STACK_TOP

    base = STACK_TOP - STACK_SIZE + 0x100  # screen and parameters at the stack's bottom
    screen, block = base, base + 0x400
    fmt = "565" if rng.random() < 0.5 else "555"
    memory = {name: data.tobytes() for name, data in tables(fmt).images(program).items()}
    memory[screen] = rng.integers(0, 1 << 16, 300, dtype=np.uint16).tobytes()
    octaves, linear = int(rng.integers(1, 6)), int(rng.integers(0, 2))
    if "Divide" in entry or entry == "perspDivide":
        scene = Scene("marble", 256, 4, perspective=True, alpha=float(rng.uniform(0, 1.5)),
                      angle=float(rng.uniform(0, 6.3)))
        memory[block] = tw.params_block(tw.divide_params(scene, int(rng.integers(0, 4)),
                                                         0)).tobytes()
        n = int(rng.integers(0, 257))
        if entry == "perspDivide":
            return memory, [block, (n + 3) // 4]
        return memory, [block, n, screen, octaves] + ([linear] if "wood" in entry else [])
    coords = [_coord(rng, 3), _coord(rng, 3), _coord(rng, 0.1), _coord(rng, 0.1)]
    n = int(rng.integers(0, 257))
    if entry == "SIMD_Octave_Every":
        turb = program.symbols["turbulenceBuf"].value
        return memory, [*coords, (n + 3) // 4, turb, octaves]
    return memory, [*coords, n, screen, octaves] + ([linear] if "wood" in entry else [])


@pytest.mark.skipif(not IS_X86_64, reason=SKIP_REASON)
@pytest.mark.parametrize("entry", UNICORN_ENTRIES)
def test_variant_agrees_with_unicorn(program, entry):
    from pentsim.isa.registers import GPR32
    from tests.oracle.unicorn_run import assert_agrees_with_unicorn

    rng = np.random.default_rng(sum(map(ord, entry)))
    for case in range(4):
        memory, args = _unicorn_inputs(rng, entry, program)
        regs = {n: int(rng.integers(0, 1 << 32)) for n in GPR32 if n != "esp"}
        assert_agrees_with_unicorn(program, entry, regs, memory, args,
                                   f"{entry} case {case}: args {args}")


# ---- pentsim bugs found here -----------------------------------------------------------------
LEA = """.586
.MODEL FLAT
.CODE
f PROC NEAR
        lea   ecx, [ebx+ebx*2]
        ret
f ENDP
END
"""


def test_lea_with_the_same_register_as_base_and_index():
    program = assemble_text(LEA, "lea3.asm")
    assert bytes(program.instructions[0].encoding) == bytes.fromhex("8d0c5b")


FDIV = """.586
.MODEL FLAT
.DATA
cw    DW  {cw}
pad   DW  0
x     REAL8 3.0
y     REAL8 7.0
r     REAL8 ?
.CODE
f PROC NEAR
        fldcw cw
        fld   x
        fdiv  y
        fstp  r
        ret
f ENDP
END
"""


def test_fdiv_latency_follows_the_precision_control():
    clocks = {}
    for cw, bits in (("037Fh", 64), ("027Fh", 53), ("007Fh", 24)):
        timeline, _ = time_call(assemble_text(FDIV.format(cw=cw), f"fdiv{bits}.asm"), "f",
                                warm=True)
        clocks[bits] = timeline.clocks
    assert clocks[64] - clocks[53] == 39 - 33
    assert clocks[64] - clocks[24] == 39 - 19
