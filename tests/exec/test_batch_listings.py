"""Every runnable listing in asm/, its cases as the lanes of one batch, against the scalar
engine lane by lane.

The inputs are those of the unicorn tests, random within each listing's documented
domain: the article's listings and the kernels (tests/oracle/test_listings_unicorn.py),
every pass of passes.asm with its own pixel count, pixel format, octave count and Z-buffer
on or off in each lane (tests/kernels/test_unicorn.py), and the method variants of
variants.asm (tests/kernels/test_variants.py). Lanes of one batch therefore take different
trip counts and branches, and the x87 code (fast_ftol, c_ftol, the division passes, the
scene's set-up) runs lane by lane inside otherwise vectorised calls. The scene of
scene.asm (tests/scene/test_scene_unicorn.py) runs its passes, set-up and lighting.
"""

from __future__ import annotations

import functools
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from pentsim import load
from pentsim.isa.registers import GPR32
from pentsim.kernels.harness import load_kernels
from pentsim.kernels.registry import KERNEL_SETS
from pentsim.scene.software import RecordLayout, load_scene
from tests.exec.lanes_check import Lane, run_both
from tests.kernels import test_unicorn as passes_inputs
from tests.kernels import test_variants as variant_inputs
from tests.oracle import test_listings_unicorn as listings
from tests.scene import test_scene_unicorn as scene_inputs

ROOT = Path(__file__).resolve().parents[2]
LANES = 25


def _regs(rng) -> dict[str, int]:
    return {n: int(rng.integers(0, 1 << 32)) for n in GPR32 if n != "esp"}


def _check(program, entry: str, make, lanes: int = LANES) -> None:
    rng = np.random.default_rng(zlib.crc32(entry.encode()))
    cases = []
    for _ in range(lanes):
        memory, args = make(rng)
        cases.append(Lane(regs=_regs(rng), memory=memory, args=list(args)))
    outcome = run_both(program, entry, cases)
    assert not outcome.differences, outcome.report()


@pytest.mark.parametrize("entry", sorted(listings.LISTINGS))
def test_listing(entry: str) -> None:
    path, inputs = listings.LISTINGS[entry]
    _check(load(ROOT / path), entry.split()[0], inputs)  # "perspective_setup (first)"


@pytest.mark.parametrize("kernels", sorted(KERNEL_SETS))
@pytest.mark.parametrize("entry", passes_inputs.PLAIN + passes_inputs.PERSPECTIVE)
def test_pass(entry: str, kernels: str) -> None:
    program = load_kernels(kernels)
    _check(program, entry, lambda rng: passes_inputs._inputs(rng, entry, program), lanes=16)


@functools.cache
def _variants():
    return load(variant_inputs.VARIANTS)


@pytest.mark.parametrize("entry", variant_inputs.UNICORN_ENTRIES)
def test_variant(entry: str) -> None:
    program = _variants()
    _check(program, entry, lambda rng: variant_inputs._unicorn_inputs(rng, entry, program),
           lanes=8)


def _scene_memory(rng, program, records: bytes) -> dict:
    return scene_inputs._memory(rng, program) | {scene_inputs.RECORDS: records}


@pytest.mark.parametrize("entry", ["marbleScenePassMMX", "woodScenePassMMX"])
def test_scene_pass(entry: str) -> None:
    program = load_scene()
    layout = RecordLayout.of(program)

    def make(rng):
        args = [scene_inputs.RECORDS, int(rng.integers(1, 6)), int(rng.integers(0, 3))]
        if entry.startswith("wood"):
            args.append(int(rng.integers(0, 2)))
        return _scene_memory(rng, program, scene_inputs._record(rng, layout)), args
    _check(program, entry, make, lanes=10)


def test_scene_setup_and_light() -> None:
    program = load_scene()
    layout = RecordLayout.of(program)

    def setup(rng):  # up to four records, the same bytes in every lane's layout
        count = int(rng.integers(0, 5))
        records = b"".join(scene_inputs._record(rng, layout) for _ in range(4))
        return _scene_memory(rng, program, records), [scene_inputs.RECORDS, count]

    def light(rng):
        n = 4 * int(rng.integers(0, 33))
        memory = _scene_memory(rng, program, struct.pack(
            "<ii", int(rng.integers(-2000, 18000)), int(rng.integers(-600, 600))))
        memory["turbulenceBuf"] = rng.integers(0, 1 << 16, 128, dtype=np.uint16).tobytes()
        memory["lightTurb"] = rng.integers(0, 512, 128, dtype=np.uint16).tobytes()
        return memory, [scene_inputs.RECORDS, n, int(rng.integers(1, 3))]
    _check(program, "sceneSetup", setup, lanes=10)
    _check(program, "SIMD_Light", light, lanes=10)


def test_every_runnable_listing_is_run() -> None:
    files = {f for f, _ in listings.LISTINGS.values()} | set(listings.COVERED_ELSEWHERE)
    runnable = {str(p.relative_to(ROOT)) for p in (ROOT / "asm").rglob("*.asm")
                if listings._runnable(p)}
    assert runnable == files
    assert set(listings.COVERED_ELSEWHERE) == {"asm/kernels/passes.asm",
                                               "asm/kernels/first/passes.asm",
                                               "asm/kernels/variants/variants.asm",
                                               "asm/kernels/scene.asm"}
