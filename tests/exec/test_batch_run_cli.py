"""`pentsim run --engine batched` prints what `--engine scalar` prints: registers, memory,
steps, warnings, JSON, faults and the step limit."""

from __future__ import annotations

import pytest

from pentsim.cli import main

CASES = [
    ["asm/article/fast_ftol_call.asm", "--mem", "ftol_in=00 00 20 c0"],
    ["asm/article/zbuf_scanline.asm", "--mem", "n_pixels=07 00 00 00"],
    ["asm/article/zbuf_part2.asm", "--mem", "n_groups=03 00 00 00", "--json"],
    ["asm/kernels/c_ftol.asm", "--arg", "0x40490fdb", "--set", "ebx=7"],
    ["asm/kernels/perspective_setup.asm", "--mem", "n_iter=05 00 00 00", "--set", "mm1=-1"],
    ["asm/kernels/c_ftol.asm"],  # a fault: the argument is missing
    ["asm/article/zbuf_scanline.asm", "--mem", "n_pixels=40 00 00 00", "--max-steps", "90"],
]


@pytest.mark.parametrize("argv", CASES, ids=lambda a: " ".join(a[:2]))
def test_batched_run_prints_what_scalar_prints(capsys, argv):
    status = {}
    output = {}
    for engine in ("scalar", "batched"):
        status[engine] = main(["run", *argv, "--engine", engine])
        output[engine] = capsys.readouterr()
    assert status["batched"] == status["scalar"]
    assert output["batched"].out == output["scalar"].out
    assert output["batched"].err == output["scalar"].err
    assert output["scalar"].out or output["scalar"].err
