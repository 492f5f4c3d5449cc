"""The step mode's register record: checked instruction by instruction against unicorn.

unicorn runs the same listing in 32-bit mode; a code hook reads its GPRs and MMX registers
before each instruction, which is the state after the one before. The record must give the
same values after every step, and the final state must be what `pentsim run` reports.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import pentsim
from pentsim.exec.run import run
from pentsim.isa.registers import GPR32
from pentsim.report.steps import StateRecorder
from pentsim.timing import time_call
from tests.oracle.unicorn_run import run_unicorn

ROOT = Path(__file__).resolve().parents[2]


def _unicorn_states(program) -> list[dict[str, int]]:
    """GPRs and MM0-7 before each instruction, then after the last."""
    from unicorn import x86_const as X

    ids = {n: getattr(X, f"UC_X86_REG_{n.upper()}") for n in GPR32}
    seen: list[dict[str, int]] = []

    def before(mu, address):
        state = {n: mu.reg_read(i) for n, i in ids.items()}
        state.update({f"mm{i}": mu.reg_read(getattr(X, f"UC_X86_REG_FP{i}"))[0]
                      for i in range(8)})
        seen.append(state)

    final = run_unicorn(program, program.entry, {}, {}, (), before_each=before)
    seen.append({**final.gpr, **{f"mm{i}": v for i, v in enumerate(final.mm)}})
    return seen


@pytest.mark.parametrize("name", ["zbuf_part2", "zbuf_scanline", "zbuf_part34"])
def test_every_step_matches_unicorn(name):
    program = pentsim.load(ROOT / f"asm/article/{name}.asm")
    recorder = StateRecorder()
    _, call = time_call(program, observe=recorder)
    states = recorder.states
    expected = _unicorn_states(program)
    assert states.executed == call.steps == len(states.changes) == len(expected) - 1
    assert states.complete
    for step in range(-1, states.executed):
        mine = states.after(step)
        theirs = expected[step + 1]
        assert {k: mine[k] for k in theirs} == theirs, f"{name}: after step {step}"


def test_final_state_is_what_run_reports():
    program = pentsim.load(ROOT / "asm/article/zbuf_part2.asm")
    recorder = StateRecorder()
    time_call(program, observe=recorder)
    assert recorder.states.after(recorder.states.executed - 1) == run(program).regs


def test_the_record_is_bounded_and_only_warm_call_is_recorded():
    program = pentsim.load(ROOT / "asm/article/zbuf_part2.asm")
    recorder = StateRecorder(limit=10)
    _, call = time_call(program, warm=True, observe=recorder)
    assert recorder.states.executed == call.steps  # one call's steps, not two
    assert len(recorder.states.changes) == 10 and not recorder.states.complete
