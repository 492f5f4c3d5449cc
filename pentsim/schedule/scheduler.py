"""`schedule_listing`: reorder instructions inside basic blocks to take fewer clocks.

The steps, each in its own module:

1. assemble the listing, run it (`workload.Workload`) and time it on the chosen model;
2. find the basic blocks (`blocks`), what each instruction touches (`access`), what is
   live after each (`liveness`) and, per block, the dependence graph (`deps`);
3. search each executed block's legal orders with a beam, scored by the timing model on
   that block (`beam`, `timer`); with `rename`, also try giving a value a free register
   to break a false dependence (`rename`) and keep it if the block gets faster;
4. keep a block's new order only if the whole run, re-run and timed in full, gets faster
   (the block's best few orders are tried in turn; the blocks that promise most go
   first, each on top of those kept);
5. write the new text (`rewrite`), re-assemble it, check it is exactly the program that
   was timed, and run both on random inputs (`verify`): a schedule that ends in another
   state is refused with the reason, never returned.

The objective is the whole run's clocks, then (with `region`) the region's. Only blocks
inside `region` (and, with `only_file`, only blocks whose lines are in that file) move.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pentsim.exec.faults import ExecFault
from pentsim.masm import assemble
from pentsim.masm.errors import PentsimError, did_you_mean
from pentsim.masm.program import Instr, Program
from pentsim.report.data import summarize
from pentsim.schedule import rewrite
from pentsim.schedule.access import Access, access
from pentsim.schedule.beam import beam_search
from pentsim.schedule.blocks import Block, find_blocks, group_instances
from pentsim.schedule.deps import DepGraph, build
from pentsim.schedule.liveness import Convention, analyse, local_after, names
from pentsim.schedule.rename import Rename, free_registers, renamed, webs
from pentsim.schedule.rewrite import BlockChange
from pentsim.schedule.timer import Accesses, BlockTimer
from pentsim.schedule.verify import Verdict, verify
from pentsim.timing import Options
from pentsim.timing.timeline import Timeline
from pentsim.workload import Workload

RENAME_TRIES = 2  # free registers tried per web
CANDIDATES = 3  # orders per block tried on the whole run, best estimate first


class ScheduleRefused(PentsimError):
    """The schedule failed its check; nothing was written. `schedule` holds what was found."""

    def __init__(self, message: str, schedule: Schedule | None = None):
        super().__init__(message, "the listing as written is unchanged")
        self.schedule = schedule


@dataclass(frozen=True)
class Settings:
    options: Options = field(default_factory=Options)  # CPU and rules of the timing model
    model: str = "full"
    warm: bool = False  # time the second call, as `pentsim report --warm`
    region: str | None = None  # move only blocks inside this region
    only_file: str | None = None  # move only blocks whose lines are in this file
    rename: bool = False
    width: int = 16  # beam width
    convention: Convention = "cdecl"  # what a caller sees after the RET
    trials: int = 32  # random inputs for the check
    seed: int = 0


@dataclass
class Schedule:
    program: Program  # as written
    scheduled: Program  # re-assembled from `texts` (in a temporary folder, since removed)
    texts: dict[str, str]  # path -> new text, for each file that changed
    changes: list[BlockChange]
    before: Timeline
    after: Timeline
    verdict: Verdict | None  # None when nothing changed
    searched: int  # blocks searched
    not_run: int  # blocks that could move but did not execute
    notes: list[str] = field(default_factory=list)


def _objective(timeline: Timeline, region: str | None) -> tuple[int, int]:
    whole = summarize(timeline).clocks
    return whole, summarize(timeline, region).clocks if region else whole


@dataclass
class _Context:
    program: Program
    accesses: list[Access]
    after: list[int]  # live mask after each instruction
    first_run: dict[int, int]  # block start index -> trace step of its first execution
    trace_steps: list[tuple]  # the timed call's Trace steps
    settings: Settings


def schedule_listing(path: str | Path, workload: Workload | None = None,
                     settings: Settings | None = None) -> Schedule:
    """Schedule the listing at `path` (see the module docstring); raises ScheduleRefused
    when the result does not pass its check."""
    workload = workload or Workload()
    settings = settings or Settings()
    program = assemble(path)
    _check_region(program, settings.region)
    before, call = workload.time(program, settings.options, settings.warm, settings.model)
    accesses = [access(i) for i in program.instructions]
    live = analyse(program, settings.convention, accesses)
    ctx = _Context(program, accesses, live.after, _first_runs(call.trace.steps),
                   call.trace.steps, settings)
    groups = [g for g in group_instances(find_blocks(program)).values() if _wanted(g[0], ctx)]
    ran = [g for g in groups if any(b.start in ctx.first_run for b in g)]
    found = [c for c in (_search(g, ctx) for g in ran) if c]
    changes, notes = _accept(found, program, before, workload, settings)
    if not changes:
        return Schedule(program, program, {}, [], before, before, None, len(ran),
                        len(groups) - len(ran), notes)
    texts = rewrite.rewrite(changes)
    variant = rewrite.apply(program, changes)
    with tempfile.TemporaryDirectory(prefix="pentsim-schedule-") as folder:
        scheduled = assemble(rewrite.write_tree(program, texts, Path(folder)))
        _same_code(variant, scheduled)
        after, _ = workload.time(scheduled, settings.options, settings.warm, settings.model)
        verdict = verify(program, scheduled, workload, settings.convention, settings.trials,
                         settings.seed)
    result = Schedule(program, scheduled, texts, changes, before, after, verdict, len(ran),
                      len(groups) - len(ran), notes)
    if not verdict.ok:
        raise ScheduleRefused(f"not written: {verdict.summary()}", result)
    return result


def _check_region(program: Program, region: str | None) -> None:
    names = list(dict.fromkeys(r for i in program.instructions for r in i.regions))
    if region is not None and region not in names:
        raise PentsimError(f"{program.path} has no region named {region}",
                           did_you_mean(region, names) or
                           ("regions: " + ", ".join(names) if names else
                            "mark one with '; PMMX-BEGIN name' and '; PMMX-END'"))


def _wanted(block: Block, ctx: _Context) -> bool:
    s = ctx.settings
    if block.movable < 2:
        return False
    if s.region is not None and s.region not in block.regions:
        return False
    return s.only_file is None or Path(block.path).resolve() == Path(s.only_file).resolve()


def _first_runs(steps: list) -> dict[int, int]:
    first: dict[int, int] = {}
    for k, (index, _, _) in enumerate(steps):
        first.setdefault(index, k)
    return first


def _search(group: list[Block], ctx: _Context) -> list[BlockChange]:
    """The best orders (and renames) the beam finds for one block that are better than as
    written, best first."""
    timed = next(b for b in group if b.start in ctx.first_run)
    k0 = ctx.first_run[timed.start]
    steps = ctx.trace_steps[k0:k0 + timed.size]
    if [s[0] for s in steps] != list(range(timed.start, timed.end)):
        return []  # not run straight through (it cannot be, but then there is no timing)
    trace_acc: list[Accesses] = [s[1] for s in steps]
    live_out = 0
    for b in group:
        live_out |= ctx.after[b.end - 1]
    instrs = list(ctx.program.instructions[group[0].start:group[0].end])
    acc = ctx.accesses[group[0].start:group[0].end]
    best = _Best.of(instrs, acc, trace_acc, live_out, group[0].terminated, ctx.settings)
    base = best.timer.clocks(range(len(instrs)))
    renames: list[Rename] = []
    if ctx.settings.rename:
        best, renames = _rename(best, trace_acc, live_out, group, ctx)
    return [BlockChange(tuple(group), order, tuple(renames), tuple(best.instrs), (base, clocks))
            for order, clocks in best.ranked[:CANDIDATES] if clocks < base]


@dataclass
class _Best:
    instrs: list[Instr]
    accesses: list[Access]
    graph: DepGraph
    timer: BlockTimer
    ranked: list[tuple[tuple[int, ...], int]]  # orders and their clocks, best first

    @property
    def clocks(self) -> int:
        return self.ranked[0][1]

    @classmethod
    def of(cls, instrs: list[Instr], acc: list[Access], trace_acc: Sequence[Accesses],
           live_out: int, terminated: bool, settings: Settings) -> _Best:
        graph = build(acc, names(live_out), terminated)
        timer = BlockTimer(instrs, trace_acc, settings.options, settings.model)
        ranked = [(o, timer.clocks(o)) for o in beam_search(graph, timer.clocks, settings.width)]
        return cls(instrs, acc, graph, timer, ranked)


def _rename(best: _Best, trace_acc: Sequence[Accesses], live_out: int, group: list[Block],
            ctx: _Context) -> tuple[_Best, list[Rename]]:
    """Greedy: keep the first rename that makes the block faster, then look again."""
    done: list[Rename] = []
    improved = True
    while improved:
        improved = False
        after = local_after(best.accesses, live_out)
        for web in webs(best.accesses, live_out):
            for new in free_registers(web, best.accesses, after)[:RENAME_TRIES]:
                instrs = list(best.instrs)
                for p in web.positions:
                    r = renamed(instrs[p], web.register, new)
                    if r is None:
                        break
                    instrs[p] = r
                else:
                    acc = [access(i) for i in instrs]
                    trial = _Best.of(instrs, acc, trace_acc, live_out, group[0].terminated,
                                     ctx.settings)
                    if trial.clocks < best.clocks:
                        best, improved = trial, True
                        done.append(Rename(web.register, new, web.positions))
                        break
            if improved:
                break
    return best, done


def _accept(found: list[list[BlockChange]], program: Program, before: Timeline,
            workload: Workload, settings: Settings) -> tuple[list[BlockChange], list[str]]:
    """Per block, the first candidate that makes the whole run faster; the blocks that
    promise most are tried first, each on top of those kept."""
    kept: list[BlockChange] = []
    notes: list[str] = []
    best = _objective(before, settings.region)
    for candidates in sorted(found, key=lambda cs: cs[0].estimate[1] - cs[0].estimate[0]):
        where = f"{Path(candidates[0].block.path).name}:{candidates[0].block.lines[0]}"
        for change in candidates:
            variant = rewrite.apply(program, [*kept, change])
            try:
                timeline, _ = workload.time(variant, settings.options, settings.warm,
                                            settings.model)
            except ExecFault as e:
                notes.append(f"block at {where}: a reordering faults ({e.message}); "
                             "left as written")
                break
            score = _objective(timeline, settings.region)
            if score < best:
                kept.append(change)
                best = score
                break
        else:
            first = candidates[0].estimate
            notes.append(f"block at {where}: faster alone ({first[0]} -> {first[1]} clocks) "
                         "but not in the whole run; left as written")
    return kept, notes


def _same_code(expected: Program, assembled: Program) -> None:
    """The re-assembled text must be the program that was timed, instruction by instruction."""
    a = [(i.address, i.encoding, i.mnemonic) for i in expected.instructions]
    b = [(i.address, i.encoding, i.mnemonic) for i in assembled.instructions]
    if a != b:
        k = next((k for k, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))
        raise ScheduleRefused(f"internal error: the scheduled text assembles to different "
                              f"code at instruction {k} than the schedule that was timed")
