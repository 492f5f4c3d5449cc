"""Cheaper models over the same Trace, for comparison and for speed.

`count`: one clock per instruction, no pipes: the floor any report can be measured from.
`pairing`: the full model's pairing rules only, every slot one clock, no stalls of any
kind: what the code would cost if memory, latency, decode and branches were free.
"""

from __future__ import annotations

from pentsim.exec.machine import Trace
from pentsim.masm.program import Program
from pentsim.timing.options import RULES, Options
from pentsim.timing.p55c import P55CModel
from pentsim.timing.timeline import Timeline

PAIRING_RULES = frozenset(r for r in RULES if r.startswith(("pair.", "mmx.units", "mmx.external",
                                                            "x87.fxch")))


class CountModel:
    name = "count"

    def __init__(self, program: Program, options: Options | None = None):
        self.program = program
        self.opt = options or Options()

    def run(self, trace: Trace) -> Timeline:
        timeline = Timeline(self.name, self.opt.cpu)
        instrs = self.program.instructions
        timeline.records = [(k, instrs[index], "U", k, 1, None, (), None)
                            for k, (index, _, _) in enumerate(trace.steps)]
        timeline.end = len(trace.steps)
        return timeline


class PairingModel(P55CModel):
    """The pairing rules of the full model with every stall and multi-clock cost removed."""

    name = "pairing"

    def __init__(self, program: Program, options: Options | None = None):
        opt = options or Options()
        stalls = frozenset(RULES) - PAIRING_RULES
        super().__init__(program, Options(**{**opt.__dict__, "disabled": opt.disabled | stalls}))

    def _clocks(self, s) -> int:
        return 1

    def _duration(self, members, steps) -> int:
        return 1
