"""Two listings' cycle reports side by side: what a change to the code bought, and why.

`compare` takes two timed runs and returns a `ListingDiff` (plain data, for the text view
here, the JSON, or any other view); `diff_listings` assembles, runs and times two files
first. Per region (the whole run, then each `; PMMX-BEGIN` region either one executed):
clocks, instructions, pairing and CPI of each, the stall clocks by reason, and the pairs
gained and lost, each with the reason the other listing gave for not making it.

To say "the same pair" the two listings' instructions must be matched up. A file of B
stands for the file of A with the same name, else for the one in the same place in the
INCLUDE order (so b.asm may be compared with a.asm). Instructions are matched, in this
order of trust:

1. the marks `pentsim schedule` writes: a line marked `; moved from line N` matches the
   instruction on line N of the same file in A, one marked only `; renamed R to S` the
   instruction on its own line, if the mnemonic agrees (renaming changes the text);
2. the same file, the same line and the same instruction text;
3. the same file and the same instruction text, the k-th such in A with the k-th in B;
4. the same text in any file, in the same way.

What stays unmatched (an instruction only one listing has) is listed, and pairs that
involve it count as gained or lost. Pairs are counted per execution: the U-pipe
instruction's region is the pair's region, and the whole run lists the pairs outside
every region.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from pentsim.exec.machine import Machine
from pentsim.masm import assemble
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Instr, Program
from pentsim.report.data import Summary, region_names, summarize
from pentsim.schedule.rewrite import moved_from, renamed_mark
from pentsim.timing import Options
from pentsim.timing.timeline import Timeline
from pentsim.workload import Workload


@dataclass(frozen=True)
class Match:
    a: int | None  # instruction index in A
    b: int | None
    how: str  # "moved", "renamed", "same line", "same text", "same text elsewhere",
    # "only in A", "only in B"


@dataclass(frozen=True)
class PairChange:
    """A pair one listing made and the other did not."""

    u: str  # "file:line text" of the U-pipe instruction
    v: str
    count_a: int  # executions on which A issued the two as a pair
    count_b: int
    why: str  # why the listing that did not pair them did not


@dataclass
class RegionDiff:
    name: str
    a: Summary | None
    b: Summary | None
    stalls: list[tuple[str, int, int]]  # reason, clocks in A, clocks in B
    gained: list[PairChange] = field(default_factory=list)
    lost: list[PairChange] = field(default_factory=list)


@dataclass
class ListingDiff:
    a_path: str
    b_path: str
    cpu: str
    model: str
    warm: bool
    regions: list[RegionDiff]
    matches: list[Match]

    @property
    def unmatched(self) -> list[Match]:
        return [m for m in self.matches if m.a is None or m.b is None]


def file_pairs(a: Program, b: Program) -> dict[str, str]:
    """Which of A's files each of B's files stands for: the one with the same name, else
    the one in the same place in the INCLUDE order (b.asm for a.asm, x_b.inc for x.inc)."""
    names_a = [Path(f).name for f in dict.fromkeys([a.path, *a.files])]
    names_b = [Path(f).name for f in dict.fromkeys([b.path, *b.files])]
    out = {}
    for k, name in enumerate(names_b):
        out[name] = name if name in names_a else names_a[k] if k < len(names_a) else name
    return out


def align(a: Program, b: Program) -> list[Match]:
    """Match B's instructions with A's (see the module docstring)."""
    files = file_pairs(a, b)

    def where(i: Instr) -> str:  # B's file under A's name
        name = Path(i.loc.path).name
        return files.get(name, name)

    by_line = {(Path(i.loc.path).name, i.loc.line): i for i in a.instructions}
    taken: dict[int, int] = {}  # a index -> b index
    how: dict[int, str] = {}

    def take(target: Instr | None, i: Instr, why: str, same) -> None:
        if i.index not in how and target is not None and target.index not in taken \
                and same(target, i):
            taken[target.index] = i.index
            how[i.index] = why

    for i in b.instructions:  # 1: the marks pentsim schedule writes
        line = moved_from(i.loc.text)
        if line is not None:
            take(by_line.get((where(i), line)), i, "moved",
                 lambda x, y: x.mnemonic == y.mnemonic)
        elif renamed_mark(i.loc.text):
            take(by_line.get((where(i), i.loc.line)), i, "renamed",
                 lambda x, y: x.mnemonic == y.mnemonic)
    for i in b.instructions:  # 2: the same line, the same text
        if moved_from(i.loc.text) is None:
            take(by_line.get((where(i), i.loc.line)), i, "same line",
                 lambda x, y: x.text == y.text)
    for scope in ("same text", "same text elsewhere"):  # 3, 4: the same text, in order
        free_a: dict[tuple[str, str], list[int]] = {}
        for i in a.instructions:
            if i.index not in taken:
                file = Path(i.loc.path).name if scope == "same text" else ""
                free_a.setdefault((file, i.text), []).append(i.index)
        for i in b.instructions:
            queue = free_a.get((where(i) if scope == "same text" else "", i.text))
            if i.index not in how and queue:
                taken[queue.pop(0)] = i.index
                how[i.index] = scope
    matches = [Match(ai, bi, how[bi]) for ai, bi in taken.items()]
    matches += [Match(i.index, None, "only in A") for i in a.instructions if i.index not in taken]
    matched_b = set(taken.values())
    matches += [Match(None, i.index, "only in B") for i in b.instructions
                if i.index not in matched_b]
    return sorted(matches, key=lambda m: (m.a if m.a is not None else 1 << 30,
                                          m.b if m.b is not None else -1))


def _pairs(timeline: Timeline, region: str | None) -> Counter:
    """(U index, V index) -> executions issued as that pair, inside `region` (None: outside
    every region, so that each pair is listed once)."""
    issues = timeline.issues
    out: Counter = Counter()
    for issue in issues:
        inside = region in issue.instr.regions if region else not issue.instr.regions
        if issue.pipe == "U" and issue.partner is not None and inside:
            out[issue.instr.index, issues[issue.partner].instr.index] += 1
    return out


class _Reasons:
    """Per static instruction of one run: why it issued alone, or what it paired with."""

    def __init__(self, timeline: Timeline):
        self.alone: dict[int, Counter] = {}
        self.partners: dict[int, Counter] = {}
        issues = timeline.issues
        for issue in issues:
            k = issue.instr.index
            if issue.partner is not None:
                self.partners.setdefault(k, Counter())[issues[issue.partner].instr.text] += 1
            elif issue.unpaired:
                self.alone.setdefault(k, Counter())[issue.unpaired] += 1

    def why(self, index: int | None, listing: str) -> str:
        if index is None:
            return f"{listing} does not have the first instruction"
        if index in self.alone:
            return f"in {listing} the first issued alone: " \
                f"{self.alone[index].most_common(1)[0][0]}"
        if index in self.partners:
            return f"in {listing} the first paired with " \
                f"{self.partners[index].most_common(1)[0][0]} instead"
        return f"in {listing} the first issued alone (the run ended, or it never ran)"


def _where(instr: Instr) -> str:
    return f"{Path(instr.loc.path).name}:{instr.loc.line} {instr.text}"


def compare(a: Program, ta: Timeline, b: Program, tb: Timeline, warm: bool) -> ListingDiff:
    """The side-by-side report of two timed runs (A first, the reference)."""
    matches = align(a, b)
    to_a = {m.b: m.a for m in matches if m.b is not None}
    to_b = {m.a: m.b for m in matches if m.a is not None}
    ran_a, ran_b = region_names(ta), region_names(tb)
    why_a, why_b = _Reasons(ta), _Reasons(tb)
    regions = []
    for name in [None, *dict.fromkeys(ran_a + ran_b)]:
        sa = summarize(ta, name) if name is None or name in ran_a else None
        sb = summarize(tb, name) if name is None or name in ran_b else None
        reasons = sorted(set(sa.stalls if sa else {}) | set(sb.stalls if sb else {}))
        stalls = [(r, sa.stalls.get(r, 0) if sa else 0, sb.stalls.get(r, 0) if sb else 0)
                  for r in reasons]
        diff = RegionDiff((sa or sb).name, sa, sb, stalls)
        pa, pb = _pairs(ta, name), _pairs(tb, name)
        for (u, v), n in sorted(pb.items()):
            if (to_a.get(u), to_a.get(v)) not in pa:
                diff.gained.append(PairChange(_where(b.instructions[u]),
                                              _where(b.instructions[v]),
                                              0, n, why_a.why(to_a.get(u), "A")))
        for (u, v), n in sorted(pa.items()):
            if (to_b.get(u), to_b.get(v)) not in pb:
                diff.lost.append(PairChange(_where(a.instructions[u]), _where(a.instructions[v]),
                                            n, 0, why_b.why(to_b.get(u), "B")))
        regions.append(diff)
    return ListingDiff(a.path, b.path, ta.cpu, ta.model, warm, regions, matches)


def _cell(value, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)


def region_table(diff: ListingDiff, labels: tuple[str, str] = ("A", "B")) -> str:
    """Clocks, instructions, pairing and CPI per region, the two listings side by side."""
    a, b = labels
    w = max([len(r.name) for r in diff.regions] + [6])
    head = (f"{'region':<{w}}  {'clocks':>15}  {'instructions':>13}  {'pairing':>15}  "
            f"{'CPI':>13}")
    sub = (f"{'':<{w}}  {a:>7} {b:>7}  {a:>6} {b:>6}  {a:>7} {b:>7}  {a:>6} {b:>6}")
    out = [head, sub]
    for r in diff.regions:
        sa, sb = r.a, r.b
        pa = f"{sa.pairing_pct:.1f}%" if sa else None
        pb = f"{sb.pairing_pct:.1f}%" if sb else None
        out.append(f"{r.name:<{w}}  {_cell(sa and sa.clocks, '>7')} "
                   f"{_cell(sb and sb.clocks, '>7')}  {_cell(sa and sa.instructions, '>6')} "
                   f"{_cell(sb and sb.instructions, '>6')}  {_cell(pa, '>7')} "
                   f"{_cell(pb, '>7')}  {_cell(sa and sa.cpi, '>6.3f')} "
                   f"{_cell(sb and sb.cpi, '>6.3f')}")
    return "\n".join(out)


_MATCH_WORDS = {"moved": "by 'moved from line' marks", "renamed": "by 'renamed' marks",
                "same line": "on the same line", "same text": "by their text in the file",
                "same text elsewhere": "by their text in another file",
                "only in A": "only in A", "only in B": "only in B"}


def diff_text(diff: ListingDiff) -> str:
    """The whole side-by-side report as text."""
    out = [f"A: {diff.a_path}", f"B: {diff.b_path}",
           f"{diff.cpu.upper()} {diff.model} model, "
           + ("warm (second call)" if diff.warm else "cold (first call)"), "",
           region_table(diff)]
    for r in diff.regions:
        out += ["", f"== {r.name}" + (" (pairs outside the regions)" if r is diff.regions[0]
                                      and len(diff.regions) > 1 else "")]
        if r.stalls:
            out.append("stall clocks   " + "   ".join(f"{reason} {x} -> {y}"
                                                     for reason, x, y in r.stalls))
        else:
            out.append("stall clocks   none in either")
        for title, lines, changes, sign in (("pairs gained", "B", r.gained, "+"),
                                            ("pairs lost", "A", r.lost, "-")):
            if not changes:
                continue
            out.append(f"{title} ({len(changes)}, {lines}'s lines):")
            for c in changes:
                times = c.count_b if sign == "+" else c.count_a
                out.append(f"  {sign} {c.u}  +  {c.v}  (x{times})")
                out.append(f"      {c.why}")
        if not r.gained and not r.lost:
            out.append("pairs: the same in both")
    how = Counter(m.how for m in diff.matches)
    out += ["", "instructions matched: " + ", ".join(
        f"{how[k]} {_MATCH_WORDS[k]}" for k in _MATCH_WORDS if how[k])]
    return "\n".join(out)


def diff_json(diff: ListingDiff) -> dict:
    def side(s: Summary | None) -> dict | None:
        if s is None:
            return None
        return {"executions": s.executions, "instructions": s.instructions, "clocks": s.clocks,
                "paired": s.paired, "pairing_pct": round(s.pairing_pct, 3),
                "cpi": round(s.cpi, 4)}

    def change(c: PairChange) -> dict:
        return {"u": c.u, "v": c.v, "count_a": c.count_a, "count_b": c.count_b, "why": c.why}

    return {
        "schema": "pentsim.diff/1", "a": diff.a_path, "b": diff.b_path, "cpu": diff.cpu,
        "model": diff.model, "warm": diff.warm,
        "regions": [{"name": r.name, "a": side(r.a), "b": side(r.b),
                     "stalls": {reason: [x, y] for reason, x, y in r.stalls},
                     "gained": [change(c) for c in r.gained],
                     "lost": [change(c) for c in r.lost]} for r in diff.regions],
        "matches": [{"a": m.a, "b": m.b, "how": m.how} for m in diff.matches],
    }


def default_entry(program: Program) -> str | None:
    """The entry a run takes when none is named: END's, else the first PROC."""
    return program.entry or next(iter(p.name for p in program.procs.values()), None)


def assemble_pair(a_path: str, b_path: str, entry: str | None) -> tuple[Program, Program]:
    """Both listings assembled, once it is clear that one entry starts both runs."""
    a, b = assemble(a_path), assemble(b_path)
    if entry is None:
        ea, eb = default_entry(a), default_entry(b)
        if (ea or "").lower() != (eb or "").lower():
            raise PentsimError(f"the listings start at different entries: {a_path} at "
                               f"{ea}, {b_path} at {eb}", "name one with --entry")
    else:
        for path, program in ((a_path, a), (b_path, b)):
            try:
                Machine(program).entry_index(entry)
            except PentsimError as e:
                raise PentsimError(f"{path}: {e.message}", e.hint) from None
    return a, b


def diff_listings(a_path: str, b_path: str, workload: Workload, options: Options,
                  warm: bool = False, model: str = "full") -> ListingDiff:
    """Assemble, run and time two listings with the same inputs, and compare them."""
    a, b = assemble_pair(a_path, b_path, workload.entry)
    ta, _ = workload.time(a, options, warm, model)
    tb, _ = workload.time(b, options, warm, model)
    return compare(a, ta, b, tb, warm)
