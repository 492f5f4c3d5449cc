"""Scoring candidate orders of one block on the timing model itself.

The search tries thousands of orders, so it cannot re-run the whole listing for each.
Instead the block's instructions become a small Program of their own, with one execution
of the block (the memory accesses each instruction made, from the real run's Trace) as
its Trace, and the same timing model (`pentsim.timing.make_model`, the chosen CPU and
rules) times any order of them: an order is just that Trace with its steps permuted.

The model is warmed by one run of the block as written, so caches and the BTB hold what
they would in a loop; the model's pipeline state starts afresh at every run. What this
leaves out (how the block pairs with its neighbours, cold misses, the branch at its end
seen from the next block) is why the scheduler keeps a block's new order only if the
whole listing, re-run and timed in full, gets faster.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from pentsim.exec.machine import Trace
from pentsim.masm.program import Instr, Program
from pentsim.timing import Options, make_model

Accesses = tuple[tuple[int, int, bool], ...]


class BlockTimer:
    """Clocks of orders of one block, on model `model` with `options`."""

    def __init__(self, instrs: Sequence[Instr], accesses: Sequence[Accesses],
                 options: Options, model: str = "full"):
        self.program = Program("<block>", [replace(i, index=k) for k, i in enumerate(instrs)],
                               [], {}, {}, [])
        self.accesses = list(accesses)
        self.model = make_model(model, self.program, options)
        self.evaluations = 0
        self.clocks(range(len(instrs)))  # warm caches and predictors

    def trace(self, order: Sequence[int]) -> Trace:
        steps = [(p, self.accesses[p], p + 1) for p in order]
        if steps:
            last = steps[-1]
            steps[-1] = (last[0], last[1], -1)
        return Trace(self.program, steps)

    def clocks(self, order: Sequence[int]) -> int:
        """Clocks from the first issue until every slot of `order` has finished."""
        self.evaluations += 1
        return self.model.run(self.trace(order)).end
