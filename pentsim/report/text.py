"""The cycle report as text: summary, per-instruction table, and the two-lane U/V timeline."""

from __future__ import annotations

from pentsim.report.data import Summary, summaries
from pentsim.timing.timeline import Timeline


def summary_text(s: Summary) -> str:
    per = f" ({s.executions} executions, {s.clocks / s.executions:.1f} clocks each)" \
        if s.executions > 1 else ""
    lines = [
        f"== {s.name}{per}",
        f"instructions {s.instructions:>8}   clocks {s.clocks:>8}   CPI {s.cpi:6.3f}   "
        f"IPC {s.ipc:6.3f}   pairing {s.pairing_pct:5.1f}% ({s.paired} paired)",
        f"clocks issuing 2: {s.slots_2}   1: {s.slots_1}   0: {s.slots_0}",
    ]
    if s.stalls:
        lines.append("stall clocks: " + ", ".join(f"{reason} {clocks}" for reason, clocks
                                                   in s.stalls.most_common()))
    return "\n".join(lines)


def table_text(s: Summary) -> str:
    """One line per static instruction: where its last execution issued and why it waited."""
    files = {row.instr.loc.path for row in s.rows}
    partners = {row.instr.index: _where(row.partner, len(files) > 1) for row in s.rows
                if row.partner is not None}
    width = max([5, *map(len, partners.values())])
    head = f"{'addr':>8} {'source':<22} {'instruction':<34} {'pipe':<4} {'with':>{width}} " \
           f"{'issue':>6} {'stall':>5}  reasons"
    out = [head, "-" * len(head)]
    for row in s.rows:
        last = row.last
        pipe = last.pipe if last else ""
        partner = partners.get(row.instr.index, "")
        counts = f"  [{row.executions} runs: U {row.u}, V {row.v}]" if row.executions > 1 \
            else ""
        reasons = "; ".join(r + (f" (x{n})" if n > 1 else "") for r, n in
                            row.reasons.most_common(3))
        where = f"{row.instr.loc.path.rsplit('/', 1)[-1]}:{row.instr.loc.line}"
        out.append(f"{row.instr.address:08X} {where:<22.22} {row.instr.text:<34.34} "
                   f"{pipe:<4} {partner:>{width}} {last.clock if last else '':>6} "
                   f"{row.stall_clocks:>5}  {reasons}{counts}")
    return "\n".join(out)


def _where(instr, many_files: bool) -> str:
    """The partner column: its line, or `file:line` when the rows span several files."""
    if many_files:
        return f"{instr.loc.path.rsplit('/', 1)[-1]}:{instr.loc.line}"
    return str(instr.loc.line)


def timeline_text(timeline: Timeline, limit: int = 200) -> str:
    """Clock by clock: what issued in U and in V, and the clocks where nothing did."""
    out = [f"{'clock':>6}  {'U pipe':<36} {'V pipe':<36}"]
    issues = timeline.issues
    i = 0
    shown = 0
    while i < len(issues) and shown < limit:
        u = issues[i]
        v = issues[i + 1] if i + 1 < len(issues) and issues[i + 1].pipe == "V" else None
        waited = [st for st in u.stalls + (v.stalls if v else ())]
        if waited:
            why = ", ".join(f"{st.reason}: {st.detail} ({st.clocks})" for st in waited)
            out.append(f"{'':>6}  ... {u.stall_clocks + (v.stall_clocks if v else 0)} stall "
                       f"clock(s): {why}")
        out.append(f"{u.clock:>6}  {u.instr.text:<36.36} {v.instr.text if v else '':<36.36}")
        if u.duration > 1:
            out.append(f"{'':>6}  ... busy {u.duration - 1} more clock(s)")
        i += 2 if v else 1
        shown += 1
    if i < len(issues):
        out.append(f"... {len(issues) - i} more instructions (use --timeline-limit)")
    out.append(f"{timeline.end:>6}  (end)")
    return "\n".join(out)


def report_text(path: str, timeline: Timeline, warm: bool, disabled: list[str],
                timeline_limit: int | None = None) -> str:
    """The whole text report: a heading that says how the run was timed, then the summary
    and table of the whole run and of each region, and the U/V timeline if asked for."""
    heading = f"{path}: {timeline.cpu.upper()} {timeline.model} model, " + \
        ("warm (second call)" if warm else "cold (first call)") + \
        (f", without {', '.join(disabled)}" if disabled else "")
    parts = [heading, "the rules behind every reason, with their sources: docs/timing-rules.md "
             "(pentsim report --list-rules)"]
    for s in summaries(timeline):
        parts += ["", summary_text(s), "", table_text(s)]
    if timeline_limit is not None:
        parts += ["", "U/V timeline:", timeline_text(timeline, timeline_limit)]
    return "\n".join(parts)
