"""From a Timeline to the numbers every report shows: summaries, regions, per-line rows.

The views (`text.py`, the JSON of `schema.py`) only format what is computed here, once, so
the text and the JSON can never disagree.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

from pentsim.masm.program import Instr
from pentsim.timing.timeline import OWN_REASONS, Issue, Stall, Timeline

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


def _slot(issues: list[Issue], i: int) -> tuple[int, int]:
    """[lo, hi) of the issue slot that issue i belongs to: its U issue and any V partner."""
    lo = i - 1 if issues[i].pipe == "V" else i
    hi = lo + 2 if lo + 1 < len(issues) and issues[lo + 1].pipe == "V" else lo + 1
    return lo, hi


def _span(issues: list[Issue], start: int, end: int, timeline: Timeline
          ) -> tuple[int, list[Stall]]:
    """Clocks of one execution of a region (issues start..end-1) and the stalls inside them.

    The span starts where the region's first issue slot began to wait (its issue clock less
    every stall of that slot) and ends where the first slot after the region issues, less
    that slot's own stalls (`OWN_REASONS`): so every stall that delays the region's first
    instruction, and every wait of the next instruction for the region (a result, a
    mispredicted branch, the FPU), counts inside it.
    """
    lo, hi = _slot(issues, start)
    last = _slot(issues, end - 1)[1]  # the slot after the region's last instruction
    waited = [s for issue in issues[lo:last] for s in issue.stalls]
    begin = issues[lo].clock - sum(s.clocks for issue in issues[lo:hi] for s in issue.stalls)
    if last >= len(issues):
        return timeline.end - begin, waited
    after = issues[last].clock
    for issue in issues[last:_slot(issues, last)[1]]:
        for s in issue.stalls:
            if s.reason in OWN_REASONS:
                after -= s.clocks
            else:
                waited.append(s)
    return after - begin, waited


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
        if name is None:
            span, waited = timeline.end, [s for i in issues for s in i.stalls]
        else:
            span, waited = _span(issues, start, end, timeline)
        clocks += span
        for s in waited:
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
