"""`pentsim schedule`: reorder a listing's instructions for fewer clocks, checked, as text.

FILE is the listing to run (or an INCLUDEd `.inc` fragment: then the first listing beside
it that INCLUDEs it is run, and only the fragment's own lines move). The report gives
clocks, pairing and CPI per region before and after, one line per block that changed,
and the result of the random-input check. Where the text goes:

* no `--out`: nowhere; the report shows each changed block as it would be written;
* `--out DIR` (an existing directory, or a path ending in '/'): a copy of every file the
  listing is made of, in the same layout, with the changed ones scheduled, so that
  `DIR/<listing>` assembles and runs on its own (and `pentsim diff` can compare it);
* `--out FILE`: the one file the schedule changed (for a fragment, the fragment); a
  schedule that changes several files needs a directory.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pentsim.inputs import add_cpu_argument, add_input_arguments, workload_from_args
from pentsim.masm.errors import PentsimError
from pentsim.masm.listing import includers
from pentsim.report.diff import compare, region_table
from pentsim.schedule.liveness import CONVENTIONS
from pentsim.schedule.rewrite import read_lines, write_tree
from pentsim.schedule.scheduler import Schedule, ScheduleRefused, Settings, schedule_listing
from pentsim.timing import MODELS, Options

EXIT_REFUSED = 1


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register `schedule` on the `pentsim` command's subparsers."""
    p = subparsers.add_parser(
        "schedule", help="reorder instructions inside basic blocks for fewer clocks (checked)",
        description="Reorder the instructions inside each basic block of a listing so that "
                    "the timing model counts fewer clocks, keeping every register, flag, "
                    "x87/MMX and memory dependence; optionally rename free registers to "
                    "break false dependences. The result is checked by running the listing "
                    "as written and as scheduled on random inputs; a schedule that ends in "
                    "another state is refused. Comments stay with their lines; moved lines "
                    "say where they came from.",
        epilog="--out DIR (an existing directory, or ending in '/') writes a copy of every "
               "file of the listing, the changed ones scheduled, that runs on its own; "
               "--out FILE writes the one file that changed. FILE may be an .inc fragment: "
               "the listing beside it that INCLUDEs it is run and only the fragment's lines "
               "move; --out FILE then writes the fragment. See docs/schedule.md.")
    p.add_argument("file", metavar="FILE", help="MASM listing (or INCLUDEd .inc fragment)")
    add_input_arguments(p)
    p.add_argument("--region", metavar="NAME", help="move only instructions inside the "
                   "'; PMMX-BEGIN NAME' region")
    p.add_argument("--out", metavar="FILE|DIR", help="write the scheduled text (see below; "
                   "default: only show the changed blocks)")
    add_cpu_argument(p, "the model to schedule for")
    p.add_argument("--model", choices=sorted(MODELS), default="full",
                   help="timing model used as the cost (default full)")
    p.add_argument("--no", action="append", default=[], metavar="RULE",
                   help="schedule with a timing rule switched off; repeatable")
    p.add_argument("--warm", action="store_true",
                   help="minimise the second call's clocks (caches and BTB warm)")
    p.add_argument("--rename", action="store_true",
                   help="also rename registers that are free, to break WAR/WAW dependences")
    p.add_argument("--beam", type=int, default=16, metavar="N",
                   help="orders kept per step of the search (default 16; 1 = list scheduling)")
    p.add_argument("--trials", type=int, default=32, metavar="N",
                   help="random inputs the check compares (default 32)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="seed of those inputs")
    p.add_argument("--live-out", choices=CONVENTIONS, default="cdecl",
                   help="what a caller sees after the RET: cdecl (EAX, EDX, callee-saved "
                        "registers, DF, non-empty x87/MMX registers; default) or all "
                        "(every register and flag)")
    p.set_defaults(handler=run)
    return p


def _listing(path: str) -> tuple[str, str | None]:
    """The listing to run and, for a fragment, the fragment whose lines may move."""
    if not path.lower().endswith(".inc"):
        return path, None
    users = includers(path)
    if not users:
        raise PentsimError(f"{path} is a fragment (.inc) and no .asm file beside it "
                           "INCLUDEs it", "schedule the listing that INCLUDEs it")
    return str(users[0]), path


def run(args: argparse.Namespace) -> int:
    listing, fragment = _listing(args.file)
    if args.beam < 1 or args.trials < 1:
        raise PentsimError("--beam and --trials want a number of at least 1")
    settings = Settings(Options(cpu=args.cpu, disabled=frozenset(args.no)), args.model,
                        args.warm, args.region, fragment, args.rename, args.beam,
                        args.live_out, args.trials, args.seed)
    try:
        result = schedule_listing(listing, workload_from_args(args), settings)
    except ScheduleRefused as e:
        if e.schedule is not None:
            print(report_text(e.schedule, settings))
        print(e.render(), file=sys.stderr)
        return EXIT_REFUSED
    print(report_text(result, settings))
    if args.out:
        print(_write(result, args.out, fragment))
    elif result.changes:
        print("\n" + blocks_text(result) + "\n(nothing written: use --out FILE or --out DIR)")
    return 0


def report_text(s: Schedule, settings: Settings) -> str:
    head = (f"{s.program.path}: scheduled for the {settings.options.cpu.upper()} "
            f"{settings.model} model, " + ("warm (second call)" if settings.warm else
                                          "cold (first call)"))
    diff = compare(s.program, s.before, s.scheduled, s.after, settings.warm)
    out = [head, "", region_table(diff, ("before", "after")), ""]
    for c in s.changes:
        b = c.block
        renames = "; ".join(f"{r.old.upper()} to {r.new.upper()} on lines "
                            f"{b.lines[r.positions[0]]}-{b.lines[r.positions[-1]]}"
                            for r in c.renames)
        where = f" ({', '.join(b.regions)})" if b.regions else ""
        copies = f", {len(c.blocks)} copies" if len(c.blocks) > 1 else ""
        out.append(f"block {Path(b.path).name}:{b.lines[0]}-{b.lines[-1]}{where}: "
                   f"{b.size} instructions{copies}, {c.moved} moved"
                   + (f", renamed {renames}" if renames else "")
                   + f"; alone {c.estimate[0]} -> {c.estimate[1]} clocks per execution")
    if not s.changes:
        out.append(f"no order makes the whole run faster ({_count(s.searched, 'block')} "
                   "searched)")
    if s.not_run:
        out.append(f"{_count(s.not_run, 'block')} did not run with these inputs and "
                   f"{'was' if s.not_run == 1 else 'were'} left as written")
    out += s.notes
    if s.verdict is not None:
        out.append(f"check: {s.verdict.summary()}")
    return "\n".join(out)


def _count(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def blocks_text(s: Schedule) -> str:
    """Each changed block as it would be written, with line numbers."""
    out = []
    for c in s.changes:
        b = c.block
        lines = s.texts[b.path].splitlines()
        out.append(f"--- {b.path}, lines {b.lines[0]}-{b.lines[-1]}")
        out += [f"{n:5}  {lines[n - 1]}" for n in range(b.lines[0], b.lines[-1] + 1)]
    return "\n".join(out)


def _write(s: Schedule, out: str, fragment: str | None) -> str:
    target = Path(out)
    if out.endswith(("/", "\\")) or target.is_dir():
        target.mkdir(parents=True, exist_ok=True)
        main = write_tree(s.program, s.texts, target)
        return f"wrote {main} and the files it INCLUDEs"
    changed = list(s.texts) or [fragment or s.program.path]
    if len(changed) > 1:
        raise PentsimError(f"the schedule changes {len(changed)} files "
                           f"({', '.join(Path(p).name for p in changed)})",
                           "give --out a directory to write them all")
    source = changed[0]
    text = s.texts.get(source)
    target.parent.mkdir(parents=True, exist_ok=True)
    with open(target, "w", encoding="latin-1", newline="") as f:
        f.write(text if text is not None else "".join(read_lines(source)))
    return f"wrote {target} (scheduled {Path(source).name})" if text is not None else \
        f"wrote {target} (a copy of {Path(source).name}: nothing changed)"
