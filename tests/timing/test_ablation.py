"""`--no RULE` switches each rule off, and only that rule.

For every rule in RULES there is a case with two sequences:
- `exercise` shows the rule. With the rule on, its own effect is there (a stall with its
  reason, or a pair refused); with `Options(disabled={rule, ...})` that effect is gone, the
  run is exactly `saved` clocks shorter (the rule's documented cost, worked out by hand
  below), `pairs` more instructions pair, and every other rule's stalls are unchanged;
- `control` does not exercise the rule: switching it off changes nothing at all (pipes,
  clocks, durations, partners, stalls).
So a switch that is not wired, that is wired to the wrong rule, or that also turns off
something else, fails here. `test_every_rule_has_an_ablation_case` keeps the list complete.

Base configuration: caches and prediction off (`QUIET`) unless the case is about them.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import pytest

from pentsim.timing import RULES
from tests.timing import CACHES, QUIET, Run, run

DCACHE_ONLY = frozenset({"cache.code", "branch.predict"})
ICACHE_ONLY = frozenset({"cache.data", "branch.predict"})
MMX_LONG = "".join(f"    paddb mm{2 * k}, qword ptr [buf+ebx*4+esi]\n    paddb mm{2 * k + 1}, "
                   f"mm{2 * k + 1}\n" for k in range(3))
MMX_SHORT = MMX_LONG.replace("[buf+ebx*4+esi]", "[buf+ebx]")
STORES = "".join(f"    mov [edi+{36 * k}], eax\n" for k in range(5))


@dataclass(frozen=True)
class Case:
    rule: str
    exercise: str
    control: str
    saved: int  # clocks the rule costs on `exercise` (documented, by hand)
    reason: str | None = None  # the stall reason that disappears with the rule
    pairs: int = 0  # instructions that pair only without the rule
    cpu: str = "p55c"
    base: frozenset[str] = QUIET
    control_warm: bool = False  # time the control's second call
    regs: dict = field(default_factory=dict)


CASES = [
    # NEG (NP) / MOV: alone 0, 1, RET 2 (end 4); without classes a pair at 0, RET 1 (end 3).
    # Control: two MOVs pair either way; ADD ESP,0 keeps RET from pairing (RAW ESP) even
    # when classes are off.
    Case("pair.classes", "neg eax\nmov ebx, 1", "mov eax, 1\nmov ebx, 2\nadd esp, 0",
         saved=1, pairs=2),
    Case("pair.deps", "mov eax, ebx\nmov ecx, eax", "mov ebx, eax\nmov ecx, eax",
         saved=1, pairs=2),
    # NOP 0, CMP m,i 1-2, RET 3 (end 5); paired: reg x RM = 2 clocks, RET 2 (end 4).
    Case("pair.disp_imm", "nop\ncmp byte ptr [ebx+8], 1", "nop\ncmp byte ptr [ebx], 1",
         saved=1, pairs=2),
    # MUL (9 clocks) hides every decode clock; then NOP 9, MOV ES: 10 vs a pair at 9.
    Case("pair.prefix", "mul ebx\nnop\nmov eax, es:[esi]", "mul ebx\nnop\nmov eax, [esi]",
         saved=1, pairs=2),
    Case("pair.first_time", "mov ebx, eax\nmov ecx, eax", "inc ebx\nmov ecx, eax",
         saved=1, pairs=2, cpu="p54c"),
    # P54C, first-time rule off: MOV 0, MOV 1, RET 2 (end 4); paired at 0, RET 1 (end 3).
    # Control: an imm32 beside an imm8 pairs either way.
    Case("pair.imm32", "mov ebx, 12345678h\nmov ecx, 12345678h",
         "mov ebx, 12345678h\nadd ecx, 3", saved=1, pairs=2, cpu="p54c",
         base=QUIET | {"pair.first_time"}),
    Case("mmx.units", "psllw mm0, 2\npunpcklbw mm1, mm2", "psllw mm0, 2\npaddb mm1, mm2",
         saved=1, pairs=2),
    Case("mmx.external", "movq mm0, [esi]\nadd esi, 8", "movq mm0, [esi]\npaddb mm1, mm2",
         saved=1, pairs=2),
    # PADDW waits for the multiply until 3 instead of 1; hidden by two NEGs in the control.
    Case("mmx.multiply_latency", "pmullw mm0, mm1\npaddw mm2, mm0",
         "pmullw mm0, mm1\nneg eax\nneg ecx\npaddw mm2, mm0", saved=2, reason="latency"),
    Case("store.early", "paddb mm0, mm1\nmovq [edi], mm0", "paddb mm0, mm1\nneg eax\n"
         "movq [edi], mm0", saved=1, reason="store data not ready"),
    Case("agi", "add ebx, 4\nmov eax, [ebx]", "add ebx, 4\nmov eax, [esi]", saved=1,
         reason="AGI"),
    # RMW x RMW = 5 clocks; without the matrix the pair lasts as long as its longer half, 3.
    # Control: RM x reg = 2 = the RM half's own 2 clocks.
    Case("imperfect.rm_rmw", "add [esi], eax\nadd [esi+8], ecx",
         "add eax, [esi]\nadd ecx, edx", saved=2),
    Case("imperfect.bank", "mov eax, [esi]\nmov ebx, [esi+32]",
         "mov eax, [esi]\nmov ebx, [esi+4]", saved=1, reason="bank conflict"),
    Case("misaligned", "mov eax, [esi+1]", "mov eax, [esi+4]", saved=3, reason="misaligned"),
    Case("decode.prefix", "neg ecx\nmov ax, bx\nneg edx", "neg ecx\nmov eax, ebx\nneg edx",
         saved=2, reason="prefix decode"),
    # Long: one instruction decoded per clock, pairs at 1, 3, 5, RET 6 (end 8); without the
    # rule two per clock: pairs at 0, 1, 2, RET 3 (end 5).
    Case("decode.long", MMX_LONG, MMX_SHORT, saved=3, reason="decode",
         regs={"ebx": 0, "esi": 0}),
    # MUL 0-8; the FIFO is full with the 4 NOPs by clock 2. They leave at 9 and 10; the two
    # 66h MOVs then take 1 + 2 decode clocks each: ready at 11 and 14, so they pair at 14
    # instead of 11 (an unbounded FIFO decodes them during the MUL).
    Case("decode.fifo", "mul ebx\n" + "nop\n" * 4 + "mov ax, bx\nmov cx, dx",
         "mul ebx\nmov ax, bx", saved=3, reason="prefix decode"),
    # Cold taken JE in V: penalty 5. Control: the JE falls through (static prediction).
    Case("branch.predict", "cmp eax, eax\nje l1\nnop\nl1: nop", "cmp eax, 1\nje l1\nnop\n"
         "l1: nop", saved=5, reason="mispredict", base=CACHES),
    # Cold: the read of [ESI] and the RET's read of the return address both miss (20 each).
    # Control: the second call, everything cached.
    Case("cache.data", "neg ecx\nmov eax, [esi]", "neg ecx\nmov eax, [esi]", saved=40,
         reason="D-cache miss", base=DCACHE_ONLY, control_warm=True),
    Case("cache.code", "nop\nnop", "nop\nnop", saved=20, reason="I-cache miss",
         base=ICACHE_ONLY, control_warm=True),
    # Five write misses: the fifth waits from clock 2 to 23 for a buffer. Control: four.
    Case("write_buffers", STORES, STORES.rsplit("    mov", 1)[0], saved=21,
         reason="write buffers full", base=DCACHE_ONLY),
    # Dependent FADDs: the second waits for the first's result, 3 clocks instead of 1.
    # Control: FLD and FSTP ST(0) are 1-clock instructions whose results are never late.
    Case("x87.latency", "fld val\nfld val\nfadd st, st(1)\nfadd st, st(1)",
         "fld val\nneg ecx\nfstp st(0)", saved=2, reason="latency"),
    # An unpaired FXCH takes 1 clock; without the rule FXCH is free.
    Case("x87.fxch", "fld val\nfld val\nneg eax\nfxch st(1)\nneg ecx", "fld val\n"
         "fadd st, st(0)", saved=1),
    Case("transition.mmx_fp", "emms\nfld val", "paddb mm0, mm1\nemms\npaddb mm2, mm3",
         saved=58, reason="transition"),
]

def _run(case: Case, body: str, off: bool, warm: bool) -> Run:
    disabled = case.base | ({case.rule} if off else set())
    return run(body, cpu=case.cpu, disabled=disabled, warm=warm, regs=case.regs)


def _timing(r: Run) -> list[tuple]:
    """Everything observable but the wording of the unpaired reasons (with a rule off,
    another rule may give the reason for the same refusal)."""
    return [row[:-1] for row in r.layout()] + [("end", r.end)]


def _stall_totals(r: Run, but: str | None) -> Counter:
    return Counter({k: v for k, v in r.timeline.stall_totals().items() if k != but})


def _params():
    return [pytest.param(c, id=c.rule) for c in CASES]


@pytest.mark.parametrize("case", _params())
def test_switching_a_rule_off_removes_its_effect(case: Case):
    on = _run(case, case.exercise, off=False, warm=False)
    off = _run(case, case.exercise, off=True, warm=False)
    if case.reason is not None:
        assert on.stalls(case.reason), f"the exercise shows no {case.reason!r} stall"
        assert not off.stalls(case.reason)
    assert on.end - off.end == case.saved
    assert off.paired() - on.paired() == case.pairs
    assert _stall_totals(off, case.reason) == _stall_totals(on, case.reason)


@pytest.mark.parametrize("case", [pytest.param(c, id=c.rule) for c in CASES])
def test_switching_a_rule_off_changes_nothing_where_it_does_not_apply(case: Case):
    on = _run(case, case.control, off=False, warm=case.control_warm)
    off = _run(case, case.control, off=True, warm=case.control_warm)
    assert _timing(off) == _timing(on)


def test_every_rule_has_an_ablation_case():
    assert sorted(c.rule for c in CASES) == sorted(RULES)
