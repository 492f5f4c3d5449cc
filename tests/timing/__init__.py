"""Tests of the P55C/P54C timing model against the documented rules, and shared helpers.

Every expected value in this package is worked out by hand from the rules of
docs/timing-rules.md and their sources (A00 = Agner Fog, GPBB = Abrash, IDB = Intel data
book, VT = VTune, P54C-M = the measured P54C table), never copied from the model's output.
"§n" cites a section of the research notes the rules were compiled from; the section map
at the end of docs/timing-rules.md says which rule each section is.

The helpers build the smallest listing that shows a rule: `run(body)` wraps `body` in a
function `f` (followed by `ret`, then `tail`, which may hold subroutines reached by CALL),
times one call and returns a `Run` whose `r[i]` is the Issue of the i-th executed
instruction. Registers that address memory point into a zeroed 32-byte aligned buffer `buf`
so that no setup instruction precedes the sequence under test (a setup MOV would itself
pair, stall or cause an AGI).

Unless a test is about them, the rules that only matter on a first call are switched off
with `QUIET` (data cache, code cache, branch prediction): the micro-checks and the pairing
tables assume "a warm L1 (code and data cached, aligned, branch predicted)" (§0 conventions),
and switching the rules off is exactly that state while keeping register contents those of a
single call. (`warm=True` would also warm them, but it runs the body twice, so registers the
body changes differ in the call that is timed.)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from pentsim.masm import assemble_text
from pentsim.masm.program import Program
from pentsim.timing import Issue, Options, Stall, Timeline, time_call

# buf is first in .DATA, so it starts on a page (and cache line) boundary; 24 KB is enough
# for the cache-set tests (addresses 4096 apart share a set, §4). val (8-aligned) is an x87
# operand; cw64/cw24 are x87 control words with precision control 64 and 24 bits.
HEAD = (".586\n.MMX\n.MODEL FLAT\n.DATA\nbuf DB 24576 DUP(0)\nval REAL8 1.5\n"
        "cw64 DW 037Fh\ncw24 DW 007Fh\nmydata DD 0\n.CODE\nf PROC\n")
HEAD_LINES = HEAD.count("\n")
QUIET = frozenset({"cache.data", "cache.code", "branch.predict"})
CACHES = frozenset({"cache.data", "cache.code"})


def listing(body: str, tail: str = "") -> str:
    """`body` as the function f, then `ret`, then `tail` (labels reached only by CALL/JMP)."""
    return f"{HEAD}{body.strip(chr(10))}\n    ret\n{tail.strip(chr(10))}\nf ENDP\nEND f\n"


def build(body: str, tail: str = "") -> Program:
    return assemble_text(listing(body, tail), "t.asm")


def body_line(n: int) -> int:
    """The source line of the n-th line (0-based) of a body."""
    return HEAD_LINES + 1 + n


@dataclass(repr=False)
class Run:
    """One timed call: the Timeline, and the Issue of each executed instruction by step."""

    timeline: Timeline
    program: Program

    def __repr__(self) -> str:  # what a failing assertion shows: the issue record
        rows = [f"{i.step}:{i.instr.text}@{i.clock}{i.pipe}"
                + (f"+{i.partner}" if i.partner is not None else "")
                + "".join(f" [{s.reason} {s.clocks}]" for s in i.stalls) for i in self.issues]
        return f"Run(end={self.end}: " + "; ".join(rows) + ")"

    @property
    def issues(self) -> list[Issue]:
        return self.timeline.issues

    def __getitem__(self, step: int) -> Issue:
        return self.issues[step]

    def __len__(self) -> int:
        return len(self.issues)

    @property
    def end(self) -> int:
        return self.timeline.end

    def gap(self, a: int, b: int) -> int:
        """Clocks from the issue of step a to the issue of step b."""
        return self[b].clock - self[a].clock

    def stalls(self, reason: str | None = None) -> list[Stall]:
        return [s for i in self.issues for s in i.stalls if reason in (None, s.reason)]

    def body_stalls(self, reason: str | None = None) -> list[Stall]:
        """Stalls of every instruction but f's final RET (its stack read misses a cold data
        cache, which is not what a body-level test is about)."""
        return [s for i in self.issues[:-1] for s in i.stalls if reason in (None, s.reason)]

    def stall_clocks(self, reason: str) -> int:
        return sum(s.clocks for s in self.stalls(reason))

    def paired(self) -> int:
        return sum(1 for i in self.issues if i.partner is not None)

    def step_of(self, text: str, nth: int = 0) -> int:
        """The step of the nth execution of the instruction whose text starts with `text`."""
        found = [k for k, i in enumerate(self.issues) if i.instr.text.startswith(text)]
        return found[nth]

    def layout(self) -> list[tuple]:
        """What a test compares between two runs: every observable field of every Issue."""
        return [(i.step, i.pipe, i.clock, i.duration, i.partner, i.stalls, i.unpaired)
                for i in self.issues]


def buffer_regs(program: Program) -> dict[str, int]:
    """ESI, EBX and EDI point into buf (0, 2 KB and 4 KB in: no common cache bank problems
    arise because tests choose their displacements explicitly)."""
    base = program.symbols["buf"].value
    return {"esi": base, "ebx": base + 0x800, "edi": base + 0x1000}


def run(body: str, *, tail: str = "", cpu: str = "p55c",
        disabled: Iterable[str] = QUIET, also: Iterable[str] = (), warm: bool = False,
        regs: Mapping[str, int] | None = None, args: tuple[int, ...] = (0, 0, 0, 0),
        options: Mapping | None = None) -> Run:
    """Time one call of `body` (see the module docstring). `also` adds disabled rules to
    `disabled`; `regs` are set on top of `buffer_regs`; `options` are other Options fields.
    Four dummy arguments are pushed so that [ESP+4…16] are readable."""
    program = build(body, tail)
    opts = Options(cpu=cpu, disabled=frozenset(disabled) | frozenset(also), **(options or {}))
    all_regs = {**buffer_regs(program), **(regs or {})}
    timeline, _ = time_call(program, "f", "full", opts, warm=warm, regs=all_regs, args=args)
    return Run(timeline, program)


def assert_pair(r: Run, u: int) -> None:
    """Steps u and u+1 issued together, u in U and u+1 in V, in the same clock."""
    a, b = r[u], r[u + 1]
    assert (a.pipe, b.pipe) == ("U", "V"), \
        f"{a.instr.text} / {b.instr.text}: pipes {a.pipe}/{b.pipe}, alone because {a.unpaired}"
    assert a.partner == u + 1 and b.partner == u, (a.partner, b.partner)
    assert a.clock == b.clock


def assert_alone(r: Run, u: int, *because: str) -> None:
    """Step u issued alone in U, the next instruction starts a new slot in U, and the reason
    recorded for step u mentions every word in `because` (e.g. "RAW", "EAX")."""
    a, b = r[u], r[u + 1]
    assert a.pipe == "U" and a.partner is None, f"{a.instr.text} paired with {a.partner}"
    assert b.pipe == "U", f"{b.instr.text} went to {b.pipe}"
    assert b.clock > a.clock
    reason = a.unpaired or ""
    for word in because:
        assert word.lower() in reason.lower(), f"{word!r} not in unpaired reason {reason!r}"


def agi_register(issue: Issue) -> str:
    """The register named by the single AGI stall of `issue` ("EBX forms this one's address,
    which line 12 (ADD) wrote in the clock before")."""
    detail = only_stall(issue, "AGI").detail
    assert detail.endswith("in the clock before"), detail
    return detail.split()[0]


def only_stall(issue: Issue, reason: str) -> Stall:
    """The single stall of `issue`, which must have `reason`."""
    assert len(issue.stalls) == 1, issue.stalls
    assert issue.stalls[0].reason == reason, issue.stalls
    return issue.stalls[0]
