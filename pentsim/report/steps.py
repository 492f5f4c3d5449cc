"""Registers instruction by instruction, for the step mode of the HTML report.

Recording the registers after every instruction costs time and page size, so it happens only
when a report asks for it (`pentsim report --html`, `Program.report()`), and only for the
first `limit` instructions of the timed call. What is kept is the state when the call starts
and, per instruction, the registers it changed: a page rebuilds any step from those.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pentsim.exec.machine import Machine
from pentsim.exec.run import register_values

DEFAULT_LIMIT = 20_000  # instructions; a few MB of page at most


@dataclass
class StepStates:
    """The registers at the start of a call and what each instruction changed."""

    start: dict[str, int] = field(default_factory=dict)
    changes: list[dict[str, int]] = field(default_factory=list)
    executed: int = 0  # instructions the call executed (more than `changes` when cut off)

    @property
    def complete(self) -> bool:
        return len(self.changes) == self.executed

    def after(self, step: int) -> dict[str, int]:
        """Every register after instruction `step` (-1: before the first)."""
        state = dict(self.start)
        for change in self.changes[:step + 1]:
            state.update(change)
        return state


class StateRecorder:
    """An `observe` hook for `Machine.call`: fills a StepStates, up to `limit` steps."""

    def __init__(self, limit: int = DEFAULT_LIMIT):
        self.limit = limit
        self.states = StepStates()
        self._last: dict[str, int] | None = None

    def __call__(self, machine: Machine) -> None:
        states = self.states
        if self._last is None:  # the call starts
            self._last = register_values(machine)
            states.start = dict(self._last)
            return
        states.executed += 1
        if len(states.changes) >= self.limit:
            return
        now, last = register_values(machine), self._last
        states.changes.append({k: v for k, v in now.items() if last[k] != v})
        self._last = now
