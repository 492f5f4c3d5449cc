"""The dependence graph of one basic block: which instruction must stay before which.

An edge i -> j (i before j in the listing) says j may not move above i. Every order that
respects the edges computes the same values in every resource that is live after the
block, and the same memory. The edges come from four kinds of conflict:

* Registers and flags, resource by resource (`access.py` names them; AL, AH and the upper
  half of EAX are separate lanes, each flag is separate):
  - RAW: a reader follows the last instruction before it that writes what it reads;
  - WAR: a writer follows every earlier reader of the resource;
  - WAW: a write whose value is live (read later in the block, or live after it) follows
    every earlier write. Two writes that are both dead may swap: nobody reads either.
    A dead write still may not move into another write's live range: the WAR edges from
    that range's readers, and the WAW edge into its live writer, keep it out.
* Memory: two accesses of which one writes conflict unless they are provably disjoint,
  that is both at constant addresses with byte ranges that do not overlap, or both off
  the same base (and index) register, with no write to it between them, at displacements
  whose ranges do not overlap. Stack accesses (ESP or EBP based, PUSH/POP/CALL/RET) and
  anything with a segment override conflict with every access of the other kind.
* The x87/MMX state: every MMX instruction sets TOP = 0 and all tags valid (the same
  value, so MMX instructions commute with each other), while x87 instructions and EMMS
  depend on that state and on the register stack. So an MMX instruction never crosses an
  x87 instruction or EMMS, and x87 instructions and EMMS keep their order among
  themselves (ST(i) names are not renamed; this is the conservative choice).
* A final control transfer stays last.

Each edge keeps a reason (`DepGraph.why`) so that tests and reports can say what held an
instruction in place.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from pentsim.schedule.access import Access, MemRef

M32 = 0xFFFFFFFF


@dataclass
class DepGraph:
    """Edges between positions 0..n-1 of a block (its instructions in listing order)."""

    n: int
    preds: list[set[int]] = field(default_factory=list)
    succs: list[set[int]] = field(default_factory=list)
    why: dict[tuple[int, int], str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.preds:
            self.preds = [set() for _ in range(self.n)]
            self.succs = [set() for _ in range(self.n)]

    def add(self, i: int, j: int, reason: str) -> None:
        if i == j:
            return
        assert i < j, "dependences point forward in listing order"
        self.preds[j].add(i)
        self.succs[i].add(j)
        self.why.setdefault((i, j), reason)

    def legal(self, order: Sequence[int]) -> bool:
        """Whether `order` (a permutation of the positions) keeps every edge."""
        place = {p: k for k, p in enumerate(order)}
        return sorted(order) == list(range(self.n)) and \
            all(place[i] < place[j] for (i, j) in self.why)

    def heights(self) -> list[int]:
        """Longest chain of dependents below each position (1 for a sink)."""
        h = [1] * self.n
        for i in range(self.n - 1, -1, -1):
            if self.succs[i]:
                h[i] = 1 + max(h[j] for j in self.succs[i])
        return h


def may_alias(a: MemRef, a_versions: tuple[int, int], b: MemRef,
              b_versions: tuple[int, int]) -> bool:
    """Whether two accesses may touch a common byte. `*_versions` count the writes to the
    base and index register before each access inside the block."""
    if a.ordered or b.ordered:
        return True
    absolute = a.base is None and a.index is None, b.base is None and b.index is None
    if absolute[0] != absolute[1]:
        return True
    if not absolute[0] and (a.base, a.index, a.scale, a_versions) != \
            (b.base, b.index, b.scale, b_versions):
        return True
    return _overlap(a.disp, a.size, b.disp, b.size)


def _overlap(a: int, a_size: int, b: int, b_size: int) -> bool:
    """Whether [a, a+a_size) and [b, b+b_size) meet, modulo 2^32."""
    return (b - a) & M32 < a_size or (a - b) & M32 < b_size


def _fp_conflict(a: str | None, b: str | None) -> bool:
    return a is not None and b is not None and (a, b) != ("mmx", "mmx")


def build(accesses: Sequence[Access], live_out: frozenset[str], terminated: bool) -> DepGraph:
    """The dependence graph of a block whose instructions have `accesses`, with
    `live_out` live after it; `terminated`: its last instruction is a control transfer."""
    n = len(accesses)
    g = DepGraph(n)
    _register_edges(g, accesses, live_out)
    _memory_edges(g, accesses)
    for i in range(n):
        for j in range(i + 1, n):
            if _fp_conflict(accesses[i].fp, accesses[j].fp):
                g.add(i, j, "x87/MMX state")
    if terminated:
        for i in range(n - 1):
            g.add(i, n - 1, "the control transfer stays last")
    return g


def _register_edges(g: DepGraph, accesses: Sequence[Access], live_out: frozenset[str]) -> None:
    resources = set().union(*(a.touches for a in accesses)) if accesses else set()
    for r in sorted(resources):
        name = r.split(".")[0].upper()
        last_writer: int | None = None
        readers: list[int] = []
        writers: list[int] = []
        for j, a in enumerate(accesses):
            if r in a.reads:
                if last_writer is not None:
                    g.add(last_writer, j, f"RAW {name}")
                readers.append(j)
            if r in a.writes:
                for i in readers:
                    g.add(i, j, f"WAR {name}")
                if _write_live(accesses, j, r, live_out):
                    for i in writers:
                        g.add(i, j, f"WAW {name}")
                writers.append(j)
                last_writer = j


def _write_live(accesses: Sequence[Access], j: int, r: str, live_out: frozenset[str]) -> bool:
    """Whether the value instruction j writes into r is read: later in the block (before
    something surely overwrites it) or after the block."""
    for a in accesses[j + 1:]:
        if r in a.reads:
            return True
        if r in a.kills:
            return False
    return r in live_out


def _memory_edges(g: DepGraph, accesses: Sequence[Access]) -> None:
    versions: dict[str, int] = {}
    refs: list[tuple[int, MemRef, tuple[int, int]]] = []
    for j, a in enumerate(accesses):
        for m in a.memory:
            refs.append((j, m, (versions.get(m.base or "", 0), versions.get(m.index or "", 0))))
        for lane in a.writes:
            if "." in lane:
                reg = lane.split(".")[0]
                versions[reg] = versions.get(reg, 0) + 1
    for x, (i, a, av) in enumerate(refs):
        for j, b, bv in refs[x + 1:]:
            if i != j and (a.write or b.write) and may_alias(a, av, b, bv):
                g.add(i, j, "memory")
