"""The CPU as data: descriptions in a registry, read by a model that has no CPU branches.

A new variant is one new description: here a P55C-200 (a 3x multiplier on a 66 MHz bus
instead of the P55C-233's 3.5x), whose only change is the core clock, so its memory costs
in clocks follow from the same nanoseconds (docs/timing-rules.md#cache.data).
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from pentsim.cli import main
from pentsim.masm.errors import PentsimError
from pentsim.timing import Options, P55CModel
from pentsim.timing.cpu import CPUS, P54C, P55C, register
from tests.timing import build, run

DCACHE_ONLY = frozenset({"cache.code", "branch.predict"})
# `cpu == …`, `"p54c" in …`, `opt.p55c`: what a CPU branch looks like
_CPU_BRANCH = re.compile(r"""cpu\s*==|["']p5[45]c["']\s*(==|!=|in)|(opt|self|options)\.p5[45]c\b""")


@pytest.fixture
def p55c_200():
    description = register(dataclasses.replace(P55C, name="p55c-200",
                                               title="Pentium MMX (P55C), 200 MHz",
                                               core_mhz=200))
    yield description
    del CPUS["p55c-200"]


def test_registry_holds_both_chips_and_rejects_unknown_names():
    assert CPUS["p55c"] is P55C and CPUS["p54c"] is P54C
    with pytest.raises(PentsimError, match="unknown CPU p56c"):
        Options(cpu="p56c")


def test_memory_costs_follow_the_core_clock():
    # 86 ns to L2 and 100 ns per write miss [A00 §7]: 20 and 23 clocks at 233 MHz, 14 and 17
    # at 166 MHz.
    assert (Options().miss_clocks, Options().write_clocks) == (20, 23)
    assert (Options(cpu="p54c").miss_clocks, Options(cpu="p54c").write_clocks) == (14, 17)
    assert Options(miss_clocks=7).miss_clocks == 7  # an explicit value wins


def test_a_new_variant_is_one_description(p55c_200, capsys):
    # The same cold read of [ESI] misses L1 on both; on the 200 MHz part 86 ns is 17 clocks.
    body = "    neg ecx\n    mov eax, [esi]"
    for name, clocks in (("p55c", 20), ("p55c-200", 17)):
        r = run(body, cpu=name, disabled=DCACHE_ONLY)
        assert [s.clocks for s in r[1].stalls if s.reason == "D-cache miss"] == [clocks]
    # The model reads everything else from the description it was given.
    model = P55CModel(build("    nop"), Options(cpu="p55c-200"))
    assert (model.dcache.ways, model.fifo) == (4, 4)
    # --cpu offers every registered description.
    listing = Path(__file__).resolve().parents[2] / "asm/article/fast_ftol.asm"
    assert main(["report", str(listing), "--cpu", "p55c-200", "--arg", "0x40200000"]) == 0
    assert "P55C-200 full model" in capsys.readouterr().out


def test_the_model_has_no_cpu_branches():
    # Deliver 4: the model reads the description; no comparison with a CPU's name.
    timing = Path(__file__).resolve().parents[2] / "pentsim/timing"
    for path in timing.glob("*.py"):
        if path.name == "cpu.py":
            continue
        text = path.read_text()
        assert not _CPU_BRANCH.search(text), path.name
