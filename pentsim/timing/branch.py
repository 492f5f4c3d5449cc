"""Branch prediction as Agner Fog reverse-engineered it (docs/timing-rules.md#branch.predict).

`PmmxPredictor`: 256-entry BTB, 16 sets x 16 ways, indexed by bits 2-5 and tagged by the
address of the branch's LAST byte; an entry is allocated the first time the branch is taken
and kept; without an entry a branch is predicted not taken. Each entry has a 4-bit local
history selecting one of 16 two-bit counters (two-level adaptive, Yeh & Patt). LOOP and
JECXZ have no pattern recognition (predicted as last time). Indirect jumps and calls go to
their last target. RET uses a 4-entry return stack; when it is empty RET is predicted like
an indirect jump. [A00 §22.2]

`P5Predictor`: 256 entries, 64 sets x 4 ways, 2-bit saturating counter per entry, state 0 =
no entry (predicted not taken), a newly taken branch enters state 3; tagged by the branch
address (Agner's "U instruction of the preceding pair" refinement is not modelled: it needs
the pairing outcome before prediction, and the reference calls its effects second-order).
[A00 §22.1]
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class _Entry:
    target: int
    history: int = 0
    counters: list[int] = field(default_factory=lambda: [2] * 16)  # weakly taken

    def predict(self) -> bool:
        return self.counters[self.history] >= 2

    def update(self, taken: bool) -> None:
        c = self.counters[self.history]
        self.counters[self.history] = min(3, c + 1) if taken else max(0, c - 1)
        self.history = ((self.history << 1) | taken) & 0xF


class PmmxPredictor:
    SETS, WAYS, RSB = 16, 16, 4

    def __init__(self) -> None:
        self.sets: list[dict[int, _Entry]] = [{} for _ in range(self.SETS)]
        self.lru: list[list[int]] = [[] for _ in range(self.SETS)]
        self.rsb: list[int] = []

    def _lookup(self, last_byte: int) -> _Entry | None:
        s = (last_byte >> 2) & 0xF
        entry = self.sets[s].get(last_byte >> 2)
        if entry is not None:
            self.lru[s].remove(last_byte >> 2)
            self.lru[s].append(last_byte >> 2)
        return entry

    def _allocate(self, last_byte: int, target: int) -> _Entry:
        s, tag = (last_byte >> 2) & 0xF, last_byte >> 2
        if len(self.sets[s]) >= self.WAYS:
            del self.sets[s][self.lru[s].pop(0)]
        entry = _Entry(target, counters=[3] * 16)  # first taken: strongly taken
        self.sets[s][tag] = entry
        self.lru[s].append(tag)
        return entry

    def conditional(self, last_byte: int, taken: bool, target: int, patterned: bool) -> bool:
        """Predict and update a conditional branch; True when the prediction was right."""
        entry = self._lookup(last_byte)
        if entry is None:
            if taken:
                self._allocate(last_byte, target)
            return not taken
        if patterned:
            right = entry.predict() == taken and (not taken or entry.target == target)
            entry.update(taken)
        else:  # LOOP / JECXZ: predicted as last time
            right = bool(entry.history & 1) == taken
            entry.history = int(taken)
        if taken:  # a not-taken execution leaves the stored target alone
            entry.target = target
        return right

    def unconditional(self, last_byte: int, target: int) -> bool:
        """Direct or indirect JMP/CALL: right when the BTB holds this target."""
        entry = self._lookup(last_byte)
        if entry is None:
            self._allocate(last_byte, target)
            return False
        right = entry.target == target
        entry.target = target
        return right

    def call(self, return_address: int) -> None:
        self.rsb.append(return_address)
        if len(self.rsb) > self.RSB:
            self.rsb.pop(0)

    def ret(self, last_byte: int, target: int) -> bool:
        if self.rsb:
            return self.rsb.pop() == target
        return self.unconditional(last_byte, target)


class P5Predictor:
    SETS, WAYS = 64, 4

    def __init__(self) -> None:
        self.state: list[dict[int, list[int]]] = [{} for _ in range(self.SETS)]  # tag->[st,tgt]

    def _entry(self, address: int) -> list[int] | None:
        return self.state[(address >> 2) % self.SETS].get(address)

    def _put(self, address: int, target: int) -> None:
        s = self.state[(address >> 2) % self.SETS]
        if len(s) >= self.WAYS:
            s.pop(next(iter(s)))
        s[address] = [3, target]

    def conditional(self, address: int, taken: bool, target: int, patterned: bool) -> bool:
        entry = self._entry(address)
        if entry is None:
            if taken:
                self._put(address, target)
            return not taken
        predicted = entry[0] >= 2
        entry[0] = min(3, entry[0] + 1) if taken else entry[0] - 1
        if entry[0] == 0:  # state 0 is "no entry" (the asymmetry flaw, [A00 §22.1])
            self.state[(address >> 2) % self.SETS].pop(address)
        right = predicted == taken and (not taken or entry[1] == target)
        if taken:
            entry[1] = target
        return right

    def unconditional(self, address: int, target: int) -> bool:
        entry = self._entry(address)
        if entry is None:
            self._put(address, target)
            return False
        right = entry[1] == target
        entry[1] = target
        return right

    def call(self, return_address: int) -> None:
        pass  # no return stack on the P54C: RET is predicted through the BTB

    def ret(self, address: int, target: int) -> bool:
        return self.unconditional(address, target)
