"""What a timing model produces: when and where each executed instruction issued, and why.

One `Issue` per dynamic instruction (per Trace step). Reports read only this; they never
look inside a model. A `Stall` is clocks an instruction waited before issuing, with the rule
that caused it; `unpaired` says why the instruction after a lone U-pipe instruction could not
join it in the V pipe. Reason codes are shared with the reports and documented in the README.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from pentsim.masm.program import Instr

# The rules (`pentsim.timing.options.RULES`) that can cause a stall with each reason code,
# so that a report can name and cite the rule behind a stall. Most codes have one rule; a
# decode stall names the rule that was last to delay the decoder, and "latency" is either an
# MMX multiply's or an x87 result's.
STALL_RULES: dict[str, tuple[str, ...]] = {
    "mispredict": ("branch.predict",),
    "I-cache miss": ("cache.code",),
    "prefix decode": ("decode.prefix", "decode.fifo"),
    "decode": ("decode.long", "decode.fifo"),
    "latency": ("mmx.multiply_latency", "x87.latency"),
    "store data not ready": ("store.early",),
    "FPU busy": ("x87.latency",),
    "transition": ("transition.mmx_fp",),
    "AGI": ("agi",),
    "misaligned": ("misaligned",),
    "D-cache miss": ("cache.data",),
    "write buffers full": ("write_buffers",),
    "bank conflict": ("imperfect.bank",),
}

# Stall codes whose cause is the stalled instruction itself (its fetch, decode, memory
# access or unit switch), as opposed to waits for earlier instructions (latency, store data,
# AGI, FPU busy, write buffers held by earlier stores, a mispredicted branch). A report
# region's span excludes the next instruction's own stalls and includes its waits
# (`pentsim.report.data`).
OWN_REASONS = frozenset({"I-cache miss", "prefix decode", "decode", "misaligned",
                         "D-cache miss", "bank conflict", "transition"})


@dataclass(frozen=True, slots=True)
class Stall:
    reason: str  # a code, e.g. "AGI", "latency", "D-cache miss"
    clocks: int
    detail: str  # for the reader, e.g. "stores MM4, which line 12 (PADDB) writes; …"


@dataclass(slots=True)
class Issue:
    step: int
    instr: Instr
    pipe: str  # "U" or "V"
    clock: int  # the clock it issued in
    duration: int  # clocks its issue slot (alone or as a pair) occupies
    partner: int | None = None  # the step it paired with
    stalls: tuple[Stall, ...] = ()
    unpaired: str | None = None  # why the next instruction did not pair with it

    @property
    def stall_clocks(self) -> int:
        return sum(s.clocks for s in self.stalls)


@dataclass
class Timeline:
    """The issue record of one run under one model.

    Models append plain tuples to `records` (step, instr, pipe, clock, duration, partner,
    stalls, unpaired), which is several times cheaper than building an object per step;
    `issues` turns them into `Issue` objects once, when a report first asks.
    """

    model: str
    cpu: str
    records: list[tuple] = field(default_factory=list)
    end: int = 0  # the clock after the last slot finished
    _issues: list[Issue] | None = field(default=None, repr=False)

    @property
    def issues(self) -> list[Issue]:
        if self._issues is None or len(self._issues) != len(self.records):
            self._issues = [Issue(*r) for r in self.records]
        return self._issues

    @property
    def clocks(self) -> int:
        return self.end

    def stall_totals(self) -> Counter:
        totals: Counter = Counter()
        for issue in self.issues:
            for s in issue.stalls:
                totals[s.reason] += s.clocks
        return totals
