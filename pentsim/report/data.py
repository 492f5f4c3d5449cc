"""From a Timeline to the numbers every report shows: summaries, regions, per-line rows.

The views (`text.py`, the JSON of `schema.py`) only format what is computed here, once, so
the text and the JSON can never disagree.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from pentsim.masm.program import Instr
from pentsim.timing.timeline import Issue, Timeline

WHOLE_RUN = "(whole run)"


@dataclass
class Row:
    """One static instruction: totals over its executions, and its last execution."""

    instr: Instr
    executions: int = 0
    u: int = 0
    v: int = 0
    paired: int = 0
    stall_clocks: int = 0
    reasons: Counter = field(default_factory=Counter)
    last: Issue | None = None
    partner_line: int | None = None
    partner: Instr | None = None  # the instruction it last paired with


@dataclass
class Summary:
    name: str
    executions: int
    instructions: int
    clocks: int
    paired: int
    slots_2: int  # clocks in which two instructions issued
    slots_1: int
    slots_0: int
    stalls: Counter
    rows: list[Row]

    @property
    def cpi(self) -> float:
        return self.clocks / self.instructions if self.instructions else 0.0

    @property
    def ipc(self) -> float:
        return self.instructions / self.clocks if self.clocks else 0.0

    @property
    def pairing_pct(self) -> float:
        return 100.0 * self.paired / self.instructions if self.instructions else 0.0


def executions(issues: list[Issue], name: str | None) -> list[tuple[int, int]]:
    """[start, end) index ranges of consecutive issues inside region `name` (None: all)."""
    if name is None:
        return [(0, len(issues))] if issues else []
    spans, start = [], None
    for i, issue in enumerate(issues):
        inside = name in issue.instr.regions
        if inside and start is None:
            start = i
        elif not inside and start is not None:
            spans.append((start, i))
            start = None
    if start is not None:
        spans.append((start, len(issues)))
    return spans


def summarize(timeline: Timeline, name: str | None = None,
              spans: list[tuple[int, int]] | None = None) -> Summary:
    """The summary of region `name` (or of the whole run), over all its executions, or over
    the given `spans` of them (`executions()`: one loop iteration, say)."""
    issues = timeline.issues
    if spans is None:
        spans = executions(issues, name)
    rows: dict[int, Row] = {}
    instructions = paired = clocks = slots2 = slots1 = 0
    stalls: Counter = Counter()
    partners = {i.step: i.instr for i in issues}
    for start, end in spans:
        first = issues[start].clock if name is not None else 0
        after = issues[end].clock if end < len(issues) else timeline.end
        clocks += after - first
        # The stalls inside [first, after): those of every issue after the first, and of
        # the issue that ends the span (it waited inside the region's clocks).
        waited = issues[start + (name is not None):min(end + (name is not None), len(issues))]
        for issue in waited:
            for s in issue.stalls:
                stalls[s.reason] += s.clocks
        for issue in issues[start:end]:
            instructions += 1
            row = rows.setdefault(issue.instr.index, Row(issue.instr))
            row.executions += 1
            row.last = issue
            if issue.pipe == "U":
                row.u += 1
                if issue.partner is None:
                    slots1 += 1
                else:
                    slots2 += 1
            else:
                row.v += 1
            if issue.partner is not None:
                paired += 1
                row.paired += 1
                row.partner = partners.get(issue.partner)
                row.partner_line = row.partner.loc.line if row.partner else None
            else:
                row.partner_line = row.partner = None
            for s in issue.stalls:
                row.stall_clocks += s.clocks
                row.reasons[f"waited {s.clocks}: {s.reason}: {s.detail}"] += 1
            if issue.unpaired:
                row.reasons[f"alone: {issue.unpaired}"] += 1
    ordered = sorted(rows.values(), key=lambda r: r.instr.index)
    return Summary(name or WHOLE_RUN, len(spans), instructions, clocks, paired, slots2, slots1,
                   max(0, clocks - slots1 - slots2), stalls, ordered)


def region_names(timeline: Timeline) -> list[str]:
    """The regions that executed, in order of first execution."""
    seen: dict[str, None] = {}
    for issue in timeline.issues:
        for r in issue.instr.regions:
            seen.setdefault(r, None)
    return list(seen)


def summaries(timeline: Timeline) -> list[Summary]:
    """The whole run first, then each region that executed."""
    return [summarize(timeline)] + [summarize(timeline, r) for r in region_names(timeline)]
