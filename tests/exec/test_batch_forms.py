"""Every instruction form the oracle tests run, through the batched engine and the scalar
one, with the cases as lanes: the same final state, lane by lane.

The forms and their inputs are the oracle tests' own (tests/oracle/interp_harness.py,
mmx_host, x87_host): every integer form (register, memory, AH/CH/DH, immediate counts,
chains that meet a pending EFLAGS record, moves), every MMX form from a random x87 state
(exponents, empty tags, TOP), every x87 form. So each vector template is checked against
the scalar closure on thousands of inputs, and the x87 forms, which the batch runs lane
by lane, check the fallback.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from pentsim.exec.machine import STACK_SIZE, STACK_TOP
from pentsim.exec.state import TAG_EMPTY, CpuState, tag_of
from pentsim.masm import assemble_text
from tests.exec.lanes_check import Lane, run_both
from tests.oracle import interp_harness as interp
from tests.oracle import mmx_host

SCRATCH = STACK_TOP - STACK_SIZE  # where the forms' memory operand [esi] points
INT_LANES, MMX_LANES, X87_LANES = 48, 64, 32
_HEAD = ".586\n.MMX\n.MODEL FLAT\n.DATA\nrecords DB 64 DUP(0)\n.CODE\n"


@functools.cache
def _program(body: str):
    lines = [s.strip() for s in body.replace(";", "\n").splitlines() if s.strip()]
    source = _HEAD + "f PROC\n" + "".join(f"    {s}\n" for s in lines) + "    ret\nf ENDP\nEND f\n"
    return assemble_text(source, "form.asm")


@pytest.mark.parametrize("form", interp.INT_FORMS, ids=lambda f: f.text)
def test_int_form(form: interp.IntForm) -> None:
    given = form.inputs(INT_LANES, 0xBA7C)  # the grid of edge values first, then random
    pick = np.unique(np.linspace(0, len(given.eax) - 1, INT_LANES).astype(int))
    rng = np.random.default_rng(len(form.text))
    lanes = [Lane(regs={"eax": int(given.eax[k]), "ecx": int(given.ecx[k]),
                        "edx": int(given.edx[k]), "esi": SCRATCH,
                        "eflags": int(given.eflags[k])},
                  memory={SCRATCH: rng.bytes(16)})
             for k in pick.tolist()]
    outcome = run_both(_program(form.text), "f", lanes)
    assert not outcome.differences, outcome.report()


def _x87_state(rng: np.random.Generator, a: int) -> CpuState:
    """MM0 = a over a random x87 state: exponents, empty registers, TOP (as the aliasing
    oracle test draws them)."""
    cpu = CpuState()
    cpu.mant[:] = [int(v) for v in rng.integers(0, 1 << 64, 8, dtype=np.uint64,
                                                endpoint=False)]
    cpu.mant[0] = a
    cpu.sexp[:] = [int(v) for v in rng.choice([0, 0x3FFF, 0x7FFF, 0x8000, 0xFFFF,
                                               int(rng.integers(0, 1 << 16))], 8)]
    free = int(rng.integers(0, 256))
    cpu.tags[:] = [TAG_EMPTY if free >> j & 1 else tag_of((cpu.sexp[j] << 64) | cpu.mant[j])
                   for j in range(8)]
    cpu.top = int(rng.integers(0, 8))
    return cpu


@pytest.mark.parametrize("form", mmx_host.FORMS, ids=lambda f: f.text)
def test_mmx_form(form: mmx_host.MmxForm) -> None:
    a, b = mmx_host.inputs(form, MMX_LANES, 0xBA7C)
    rng = np.random.default_rng(len(form.text))
    prologue, _ = interp._MMX_LOOP[form.operands]
    text = interp.mmx_text(form)
    lanes = []
    for k, (x, y) in enumerate(zip(a.tolist(), b.tolist())):
        cpu = _x87_state(rng, x) if k % 2 else None  # half from FNINIT's state
        memory = {SCRATCH: x.to_bytes(8, "little") + y.to_bytes(8, "little") + bytes(8)}
        lanes.append(Lane(regs={"esi": SCRATCH, "eax": y & 0xFFFFFFFF,
                                "mm1": y if k % 3 else x}, memory=memory, cpu=cpu))
    body = f"{prologue.split(';', 1)[1] if 'movq mm1' in prologue else ''}; {text}"
    outcome = run_both(_program(body), "f", lanes)
    assert not outcome.differences, outcome.report()


@pytest.mark.parametrize("form", interp.X87_FORMS, ids=lambda f: f.name)
def test_x87_form(form: interp.X87Form) -> None:
    records, _ = form.records(X87_LANES, 0xBA7C)
    body = interp.x87_pentsim_body(form.snippet)
    lanes = [Lane(regs={"esi": SCRATCH}, memory={SCRATCH: bytes(row)}) for row in records]
    outcome = run_both(_program(body), "f", lanes)
    assert not outcome.differences, outcome.report()
    assert outcome.batch.scalar_steps > 0  # x87 runs lane by lane


def test_forms_cover_every_lane_template() -> None:
    """Between them the forms reach every template lane_compile builds."""
    from pentsim.exec.lane_compile import BUILDERS
    from pentsim.isa.table import spec

    texts = [f.text for f in interp.INT_FORMS] + [f.text for f in mmx_host.FORMS]
    kinds = set()
    for text in texts:
        for line in text.split(";"):
            word = line.strip().split(" ")[0]
            if word and not word.endswith(":"):
                kinds.add(spec(word).kind)
    missing = set(BUILDERS) - kinds - {"jmp", "call", "ret", "loop", "jecxz", "push", "pop",
                                        "nop", "flag", "emms"}
    assert not missing, missing
