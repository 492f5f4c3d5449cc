"""The cycle report as one self-contained HTML page: source, table, U/V timeline, step mode.

The page is the run's data as one JSON blob (`page_data`) plus the CSS and JavaScript in
`assets/`, inlined, so it opens from a file:// URL with no network. The script draws only the
clocks that are on screen, so a run of any length stays fast. Every word the page says about
a stall (reason code, detail, rule name, summary, citation) comes from the timing model's
data: the Timeline's Stall records, `STALL_RULES` and `RULES`; the page code holds none.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import TYPE_CHECKING

from pentsim.isa import f80
from pentsim.masm.program import Program
from pentsim.report.data import Summary, executions, region_names, summarize
from pentsim.report.steps import StepStates
from pentsim.timing.options import RULES
from pentsim.timing.static import StaticInfo, static_table
from pentsim.timing.timeline import STALL_RULES, Issue, Stall, Timeline

ASSETS = Path(__file__).with_name("assets")
# One colour per stall reason code, in STALL_RULES order; codes beyond it share the last.
PALETTE = ["#d62728", "#8c564b", "#bcbd22", "#e6a03c", "#1f77b4", "#9467bd", "#17becf",
           "#e377c2", "#ff7f0e", "#7f7f7f", "#2ca02c", "#393b79", "#637939"]
_BRANCH_KINDS = {"jcc", "jmp", "call", "ret", "loop", "jecxz"}
_LOOKBACK = 256  # steps searched backwards for the instruction a stall waited on

if TYPE_CHECKING:
    from pentsim.report.report import Report


def html_page(run: Report, title: str | None = None) -> str:
    """The whole page, ready to write to a file."""
    return _page(page_data(run), title or run.program.path, "report")


def diff_page(a: Report, b: Report, title: str | None = None) -> str:
    """Two runs' timelines aligned clock by clock, pairs gained and lost marked. For
    `pentsim diff A B --html`: A is the baseline, B the changed code or configuration."""
    data = {"a": page_data(a), "b": page_data(b), "pairs": pair_changes(a.timeline, b.timeline)}
    return _page(data, title or f"{a.program.path} vs {b.program.path}", "diff")


def iframe(page: str, height: int = 900) -> str:
    """The page inside an iframe (for Jupyter, where it must not touch the notebook's own
    styles and ids)."""
    return (f'<iframe srcdoc="{html.escape(page, quote=True)}" style="width:100%;'
            f'height:{height}px;border:1px solid #ccc" sandbox="allow-scripts"></iframe>')


def _page(data: dict, title: str, mode: str) -> str:
    template = (ASSETS / "report.html").read_text()
    # "<" only occurs inside JSON strings; as \u003c no "</script>" or "<!--" in a source
    # comment can end the script element early
    blob = json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")
    return (template.replace("{{title}}", html.escape(title))
            .replace("{{mode}}", mode)
            .replace("/*{{css}}*/", (ASSETS / "report.css").read_text())
            .replace("/*{{js}}*/", (ASSETS / "report.js").read_text())
            .replace("{{data}}", blob))


# ---- the data ---------------------------------------------------------------------------


def page_data(run: Report) -> dict:
    """Everything the page shows, as plain JSON: compact arrays for the per-step data."""
    program, timeline = run.program, run.timeline
    issues = timeline.issues
    info = static_table(program, run.options)
    strings = _Strings()
    codes = _codes(issues)
    return {
        "title": program.path,
        "run": {"cpu": timeline.cpu, "model": timeline.model, "warm": run.warm,
                "disabled": sorted(run.options.disabled), "entry": run.entry,
                "clocks": timeline.end, "instructions": len(issues),
                "warnings": list(run.warnings)},
        "files": [_file(path) for path in program.files],
        "instrs": [[i.address, _file_index(program, i.loc.path), i.loc.line, i.text]
                   for i in program.instructions],
        "issues": [_issue(k, issues, info, strings) for k in range(len(issues))],
        "codes": {code: {"color": PALETTE[min(n, len(PALETTE) - 1)],
                         "rules": list(STALL_RULES.get(code, ()))}
                  for n, code in enumerate(codes)},
        "rules": {name: {"summary": r.summary, "source": r.source} for name, r in RULES.items()},
        "regions": _regions(timeline),
        "states": _states(run.states),
        "strings": strings.items,
    }


class _Strings:
    """Stall details and pairing reasons repeat across executions: each is stored once."""

    def __init__(self) -> None:
        self.items: list[str] = []
        self._index: dict[str, int] = {}

    def __call__(self, text: str) -> int:
        n = self._index.get(text)
        if n is None:
            n = self._index[text] = len(self.items)
            self.items.append(text)
        return n


def _file(path: str) -> dict:
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError:  # an in-memory listing (assemble_text): the instructions' own lines
        lines = []
    return {"path": path, "name": Path(path).name, "lines": lines}


def _file_index(program: Program, path: str) -> int:
    return program.files.index(path) if path in program.files else 0


def _codes(issues: list[Issue]) -> list[str]:
    """The reason codes in STALL_RULES order, then any other code the run shows."""
    seen = {s.reason for i in issues for s in i.stalls}
    return list(STALL_RULES) + sorted(seen - set(STALL_RULES))


def _issue(k: int, issues: list[Issue], info: list[StaticInfo], strings: _Strings) -> list:
    """[instruction, pipe, clock, duration, partner step, stalls, why alone]; a stall is
    [code, clocks, detail, step it waited on]; -1 for none."""
    issue = issues[k]
    stalls = [[s.reason, s.clocks, strings(s.detail), _waited_on(k, s, issues, info)]
              for s in issue.stalls]
    return [issue.instr.index, issue.pipe, issue.clock, issue.duration,
            -1 if issue.partner is None else issue.partner, stalls,
            -1 if issue.unpaired is None else strings(issue.unpaired)]


def _waited_on(k: int, stall: Stall, issues: list[Issue], info: list[StaticInfo]) -> int:
    """The step whose instruction the stalled one waited for, or -1: the last writer of the
    register it needed (latency, store data, AGI), the branch that was mispredicted, the
    x87 (or MMX) instruction that kept the unit busy, the partner of a bank conflict."""
    me = info[issues[k].instr.index]
    code = stall.reason
    if code == "bank conflict":
        return -1 if issues[k].partner is None else issues[k].partner
    if code in ("latency", "store data not ready") and me.family != "x87":
        regs = {me.store_source} if code == "store data not ready" else set(me.reads)
        return _latest(k, issues, info, lambda s: bool(s.writes & regs))
    if code == "AGI":
        return _latest(k, issues, info, lambda s: bool(s.writes & me.address_regs))
    if code == "mispredict":
        return _latest(k, issues, info, lambda s: s.kind in _BRANCH_KINDS)
    if code in ("latency", "store data not ready", "FPU busy"):
        return _latest(k, issues, info, lambda s: s.family == "x87")
    if code == "transition":
        return _latest(k, issues, info, lambda s: s.family in ("mmx", "x87") and
                       (s.family != me.family or s.kind == "emms"))
    return -1


def _latest(k: int, issues: list[Issue], info: list[StaticInfo], match) -> int:
    for j in range(k - 1, max(-1, k - 1 - _LOOKBACK), -1):
        if match(info[issues[j].instr.index]):
            return j
    return -1


def _summary(s: Summary) -> dict:
    return {"executions": s.executions, "instructions": s.instructions, "clocks": s.clocks,
            "paired": s.paired, "cpi": round(s.cpi, 4), "pairing_pct": round(s.pairing_pct, 1),
            "slots": [s.slots_2, s.slots_1, s.slots_0], "stalls": dict(s.stalls.most_common())}


def _regions(timeline: Timeline) -> list[dict]:
    """The whole run, then each region: totals with their rows, and every execution's span
    and summary (the page builds an execution's rows from the issues in its span)."""
    out = []
    for name in [None, *region_names(timeline)]:
        total = summarize(timeline, name)
        spans = executions(timeline.issues, name)
        out.append({
            "name": total.name,
            "total": _summary(total),
            "rows": [[r.instr.index, r.executions, r.u, r.v, r.paired, r.stall_clocks,
                      r.partner_line, dict(r.reasons.most_common()), r.last.step]
                     for r in total.rows],
            "executions": [{"span": list(span),
                            **_summary(summarize(timeline, name, [span]))} for span in spans],
        })
    return out


def _states(states: StepStates | None) -> dict | None:
    """Register values as the page shows them: hex, and ST(i) with its value as a float."""
    if states is None:
        return None
    return {"start": _shown(states.start), "changes": [_shown(c) for c in states.changes],
            "executed": states.executed}


def _shown(values: dict[str, int]) -> dict[str, str]:
    out = {}
    for name, v in values.items():
        if name.startswith("mm"):
            out[name] = f"{v:016x}"
        elif name.startswith("st"):
            out[name] = f"{v:020x} {f80.to_float(v)!r}"
        elif name in ("fpu_cw", "fpu_sw", "fpu_tags"):
            out[name] = f"{v:04x}"
        else:
            out[name] = f"{v:08x}"
    return out


# ---- diff -------------------------------------------------------------------------------


def pair_changes(a: Timeline, b: Timeline) -> dict[str, list[int]]:
    """The steps of B's U halves whose pair A does not have ("gained") and the steps of A's
    U halves whose pair B does not have ("lost"). A pair is named by its two instructions'
    text, so the runs may come from different listings (a rescheduled loop, say); each pair
    counts as many times as it occurs."""
    def pairs(t: Timeline) -> list[tuple[int, tuple[str, str]]]:
        iss = t.issues
        return [(k, (iss[k].instr.text, iss[k + 1].instr.text)) for k in range(len(iss) - 1)
                if iss[k].pipe == "U" and iss[k].partner == k + 1]

    def unmatched(mine, theirs) -> list[int]:
        left: dict[tuple[str, str], int] = {}
        for _, key in theirs:
            left[key] = left.get(key, 0) + 1
        out = []
        for k, key in mine:
            if left.get(key, 0):
                left[key] -= 1
            else:
                out.append(k)
        return out

    pa, pb = pairs(a), pairs(b)
    return {"gained": unmatched(pb, pa), "lost": unmatched(pa, pb)}
