"""Beam search over the legal orders of one block, scored by the timing model.

List scheduling builds an order one instruction at a time, always choosing among the
instructions whose predecessors are all placed (the ready ones). A beam of width W keeps
the W best partial orders of each length instead of one: each is extended by every ready
instruction, the extensions are timed (`timer.BlockTimer`), and the best W survive. Width
1 is plain list scheduling with the model as the priority function.

A partial order's score is, in this order: the clock at which its slots finish (what the
model says it costs so far), then the longest chain of dependents still to place (placing
critical instructions first leaves more to pair them with later), then how far it strays
from the listing's order (so that among equals the result moves the fewest lines). Two
partial orders with the same instructions placed and the same last one are the same
state for what follows; only the better is kept.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from pentsim.schedule.deps import DepGraph

Order = tuple[int, ...]


def displacement(order: Sequence[int]) -> int:
    """How far an order strays from the listing's: the sum of |new place - old place|."""
    return sum(abs(k - p) for k, p in enumerate(order))


def beam_search(graph: DepGraph, clocks: Callable[[Sequence[int]], int],
                width: int = 16) -> list[Order]:
    """Complete legal orders, best first by `clocks` of the whole order; the listing's own
    order is always among the candidates."""
    n = graph.n
    heights = graph.heights()
    beam: list[tuple[tuple, Order, frozenset[int]]] = [((0,), (), frozenset())]
    for _ in range(n):
        found: dict[tuple[frozenset[int], int], tuple[tuple, Order, frozenset[int]]] = {}
        for _, order, done in beam:
            for c in range(n):
                if c in done or not graph.preds[c] <= done:
                    continue
                new_order, new_done = order + (c,), done | {c}
                rest = max((heights[j] for j in range(n) if j not in new_done), default=0)
                score = (clocks(new_order), rest, displacement(new_order))
                key = (new_done, c)
                if key not in found or score < found[key][0]:
                    found[key] = (score, new_order, new_done)
        beam = sorted(found.values(), key=lambda s: s[0])[:width]
    finals = {order for _, order, _ in beam} | {tuple(range(n))}
    ranked = sorted(finals, key=lambda o: (clocks(o), displacement(o)))
    return ranked
