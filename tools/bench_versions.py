"""Timing-model throughput of two revisions side by side: a baseline commit and this tree.

Issue 9 asks that the corrected timing model be no slower than the one before it, measured
before and after in the same run. tools/bench_timing times only the tree it lives in, so
this tool checks the baseline (default 40d0a8e, the last main commit before the issue-9
work) out into a temporary detached `git worktree` (removed afterwards, on error and on
Ctrl-C too) and runs tools/bench_versions_driver.py in two processes, one per tree, each
with PYTHONPATH set to its tree so that each imports its own pentsim.

Each side records the same workloads' Traces with its own interpreter from its own
listings (untimed): the article's Z-buffer scanline (256 pixels), section #2 over 64
groups, the MMX loop of tools/bench_exec over 20,000 iterations, and the texture passes
(woodPassMMX sqrt and linear, marblePassMMX) over N consecutive scanlines of 220 pixels
with 3 octaves, on the kernels as first written on both sides (today's default kernels are
the tuned ones, which the baseline does not have). Then come the rounds, workload by
workload: a round is one run on each side, back to back, and the side that goes first
alternates (baseline, current; current, baseline; ...), so that the two runs of a round see
the same load on the machine. A run times the Traces with a fresh full model
(`make_model("full", ...)`): unmemoized on both sides (`Options(memo=False)` here; the
baseline has no memo), and here also memoized (the default). A workload gets R rounds, or
more when it is short: as many as give each side ROUND_SECONDS of runs. Times are the
driver process's CPU time (`--wall`: the wall clock) with the garbage collector off; the
rates printed are the fastest run's.

The verdict: the current unmemoized full model is no slower than the baseline's when on
every workload the median, over the rounds, of the round's ratio (current over baseline
instructions per second) is at least THRESHOLD (0.95): 5 % allowed for noise. The paired
ratio, rather than the ratio of each side's fastest run: on a shared machine the load
changes within seconds, and each side's fastest run may come from a quieter moment than
the other's (on a 2-core machine shared with other work, an earlier version of this tool
that timed each side's runs in separate quarter-second batches gave the 2,000-instruction
scanline fastest-run ratios from 0.70 to 1.26 from one run to the next; paired round by
round, four runs of 80 rounds gave medians within 0.918 to 0.927). The quartiles of the
paired ratios are printed beside the median, and the workloads whose quartiles straddle
the threshold are named, so that a reader sees whether the allowance is honest. Exit 0
when met, 1 when not, 2 on an error (unknown revision, no git).

`--instructions` replaces the times by a count that no load changes: valgrind's callgrind
counts the machine instructions of each side's driver recording every workload and then
running the unmemoized full model over it once, less those of the driver only recording
it. A count is not a time (it sees no memory stall or branch misprediction), so it
complements the paired times rather than replacing them; its verdict is that the current
model executes no more instructions than the baseline's.

    python -m tools.bench_versions [--baseline REV] [--repeat R] [--rows N] [--wall]
    python -m tools.bench_versions --instructions --rows 2
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from statistics import median, quantiles

from pentsim.masm.errors import PentsimError
from tools.bench_exec import MMX_LOOP

ROOT = Path(__file__).resolve().parents[1]
DRIVER = Path(__file__).with_name("bench_versions_driver.py")
VALGRIND = "valgrind"  # --instructions counts with its callgrind tool
BASELINE = "40d0a8e"  # main before issue 9 (its first commit, 230b8df, is the next one)
THRESHOLD = 0.95
ROUND_SECONDS = 2.0  # a short workload gets rounds until each side has run this long
MAX_ROUNDS = 500


def _run_git(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    if shutil.which("git") is None:
        raise PentsimError("git is not on PATH", "bench_versions checks the baseline out "
                           "with `git worktree`; install git")
    return subprocess.run(["git", "-C", str(cwd), *args], capture_output=True, text=True)


def git(*args: str, cwd: Path = ROOT) -> str:
    """Run git; its failure is a PentsimError with git's own message."""
    done = _run_git(*args, cwd=cwd)
    if done.returncode != 0:
        raise PentsimError(f"git {' '.join(args)}: {done.stderr.strip() or 'failed'}")
    return done.stdout.strip()


def resolve(rev: str) -> str:
    """The full hash of commit `rev`; an unknown one is the user's error."""
    done = _run_git("rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}")
    if done.returncode != 0:
        raise PentsimError(f"unknown revision {rev!r}",
                           "give a commit git knows here, e.g. --baseline 40d0a8e")
    return done.stdout.strip()


@contextmanager
def worktree(commit: str) -> Iterator[Path]:
    """A temporary detached worktree of `commit`, removed (and pruned) however we leave."""
    scratch = Path(tempfile.mkdtemp(prefix="pentsim-baseline-"))
    path = scratch / "tree"
    try:
        git("worktree", "add", "--detach", "--quiet", str(path), commit)
        yield path
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(path)],
                       capture_output=True)
        shutil.rmtree(scratch, ignore_errors=True)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "prune"], capture_output=True)


class Side:
    """The driver process of one tree: what it recorded, then one timed round per ask."""

    def __init__(self, label: str, tree: Path, rows: int, wall: bool,
                 only: list[str] | None = None):
        self.label = label
        spec = {"tree": str(tree), "rows": rows, "mmx_loop": MMX_LOOP, "wall": wall,
                "only": only}
        # PYTHONPATH is the tree alone, so no other pentsim (this tree's) comes first
        env = {**os.environ, "PYTHONPATH": str(tree), "PYTHONHASHSEED": "0"}
        self._stderr = tempfile.TemporaryFile("w+")
        self.process = subprocess.Popen([sys.executable, str(DRIVER), json.dumps(spec)],
                                        stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                        stderr=self._stderr, text=True, env=env, cwd=tree)
        self._header: dict | None = None

    @property
    def header(self) -> dict:
        """pentsim's path, the configurations, the kernels' listing and the workloads."""
        if self._header is None:
            self._header = self._read()
        return self._header

    def time(self, index: int) -> dict:
        """One round of workload `index` (among those it built): seconds and clocks."""
        self.header  # noqa: B018 - the header line comes first
        self.process.stdin.write(f"{index}\n")
        self.process.stdin.flush()
        return self._read()

    def _read(self) -> dict:
        line = self.process.stdout.readline()
        if not line:
            self.process.wait()
            self._stderr.seek(0)
            tail = "\n  ".join(self._stderr.read().strip().splitlines()[-8:])
            raise PentsimError(f"the {self.label} driver stopped "
                               f"(exit {self.process.returncode})", tail)
        return json.loads(line)

    def close(self) -> None:
        if self.process.poll() is None:
            self.process.stdin.close()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.process.stdout.close()
        self._stderr.close()


@dataclass
class Result:
    """One workload's rounds on one side: seconds per configuration, and its clocks."""

    instructions: int
    seconds: dict[str, list[float]] = field(default_factory=dict)
    clocks: dict[str, int] = field(default_factory=dict)

    def add(self, round_: dict) -> None:
        for label, s in round_["seconds"].items():
            self.seconds.setdefault(label, []).append(s)
        self.clocks = round_["clocks"]

    def rate(self, label: str) -> float:
        """Instructions per second of the fastest round."""
        return self.instructions / min(self.seconds[label])


@dataclass
class Comparison:
    """One workload on both sides; round i of one side ran right beside round i of the
    other, so their ratio saw the same load."""

    name: str
    base: Result
    cur: Result

    @property
    def paired(self) -> list[float]:
        """Current over baseline instructions/s, round by round (the full models)."""
        return [b / c for b, c in zip(self.base.seconds["full"], self.cur.seconds["full"],
                                      strict=True)]

    def quartiles(self) -> tuple[float, float, float]:
        ratios = self.paired
        if len(ratios) == 1:
            return ratios[0], ratios[0], ratios[0]
        low, mid, high = quantiles(ratios, n=4, method="inclusive")
        return low, mid, high


def run_rounds(sides: list[Side], repeat: int) -> dict[str, list[Result]]:
    """Every workload both sides built, in rounds of one run per side back to back, the
    side that goes first alternating (baseline, current; current, baseline; ...): `repeat`
    rounds, or as many as give each side ROUND_SECONDS of a short workload."""
    built = [{d["key"]: d for d in s.header["workloads"] if "error" not in d} for s in sides]
    keys = [k for k in built[0] if k in built[1]]
    results = {k: [Result(b[k]["instructions"]) for b in built] for k in keys}
    for key in keys:
        rounds, done = repeat, 0
        while done < rounds:
            for i in ((0, 1) if done % 2 == 0 else (1, 0)):
                results[key][i].add(sides[i].time(list(built[i]).index(key)))
            if done == 0:
                first = results[key][0].seconds["full"][0]
                rounds = max(repeat, min(MAX_ROUNDS, math.ceil(ROUND_SECONDS / first)))
            done += 1
    return results


def _rate_line(label: str, result: Result, config: str, against: float | None) -> str:
    rate = result.rate(config)
    ratio = f"x{rate / against:.3f} of baseline" if against else ""
    return (f"  {label:<18} {rate:>11,.0f} instructions/s  {ratio:<18} "
            f"{result.clocks[config]:>9,} clocks")


def _print(c: Comparison) -> bool:
    """Print one workload's rates, clocks and paired ratios; False if the memo changed
    its clocks."""
    base, cur = c.base, c.cur
    counts = (f"{base.instructions:,} instructions on both sides"
              if base.instructions == cur.instructions else
              f"THE TRACES DIFFER: {base.instructions:,} instructions on the baseline, "
              f"{cur.instructions:,} on the current tree (each rate is its own count's)")
    print(f"{c.name}: {counts}")
    print(_rate_line("baseline full", base, "full", None))
    print(_rate_line("current full", cur, "full", base.rate("full")))
    same = True
    if "full memo" in cur.seconds:
        same = cur.clocks["full memo"] == cur.clocks["full"]
        print(_rate_line("current full memo", cur, "full memo", base.rate("full")) +
              ("" if same else "   MEMO CLOCKS DIFFER FROM full"))
    low, mid, high = c.quartiles()
    print(f"  current / baseline over {len(c.paired)} paired rounds: median {mid:.3f}, "
          f"quartiles {low:.3f} to {high:.3f}\n")
    return same


def report(sides: list[Side], results: dict[str, list[Result]]) -> bool:
    """Print the table and the verdict; True when the verdict is met."""
    names = {d["key"]: d.get("name") for s in sides for d in s.header["workloads"]}
    ok = bool(results)
    for side in sides:
        for d in side.header["workloads"]:
            if "error" in d:
                print(f"{d['key']}: the {side.label} tree cannot build it: {d['error']}\n")
                ok &= side.label != "current"  # the baseline's gaps are its own
    comparisons = [Comparison(names[key], *pair) for key, pair in results.items()]
    for c in comparisons:
        ok &= _print(c)
    if comparisons:
        spans = sorted((c.quartiles()[2] - c.quartiles()[0], c.name) for c in comparisons)
        print(f"noise: the paired ratios' quartiles lie {median(s for s, _ in spans):.3f} "
              f"apart (median over the workloads), at most {spans[-1][0]:.3f} "
              f"({spans[-1][1]})")
        medians = [c.quartiles()[1] for c in comparisons]
        ok &= min(medians) >= THRESHOLD
        near = [c.name for c in comparisons if c.quartiles()[0] < THRESHOLD <= c.quartiles()[2]]
        if near:
            print(f"within the noise of {THRESHOLD:g} (its quartiles straddle it): "
                  f"{'; '.join(near)}")
    print(f"verdict: the current unmemoized full model is no slower than the baseline "
          f"(on every workload the median of the paired rounds' ratios >= {THRESHOLD:g}, "
          f"{1 - THRESHOLD:.0%} allowed for noise) -> {'met' if ok else 'NOT MET'}")
    return ok


def _instructions(tree: Path, rows: int, mode: str) -> tuple[int, int]:
    """Machine instructions valgrind counts for the driver in `mode` ("record" or "run"),
    and the Trace steps it recorded."""
    spec = {"tree": str(tree), "rows": rows, "mmx_loop": MMX_LOOP, "wall": False,
            "only": None, "count": mode}
    env = {**os.environ, "PYTHONPATH": str(tree), "PYTHONHASHSEED": "0"}
    done = subprocess.run([VALGRIND, "--tool=callgrind", "--callgrind-out-file=/dev/null",
                           sys.executable, str(DRIVER), json.dumps(spec)],
                          capture_output=True, text=True, env=env, cwd=tree)
    collected = re.search(r"Collected\s*:\s*(\d+)", done.stderr)
    if done.returncode or collected is None:
        tail = "\n  ".join(done.stderr.strip().splitlines()[-8:])
        raise PentsimError(f"valgrind on the {tree} driver failed (exit {done.returncode})",
                           tail)
    return int(collected.group(1)), json.loads(done.stdout)["steps"]


def count_instructions(trees: dict[str, Path], rows: int) -> bool:
    """Print the machine instructions each tree's unmemoized full model executes over every
    workload once (valgrind's count of the driver recording and running them, less its
    count of the driver only recording them) and whether the current tree's are no more.
    A count does not depend on the machine's load, as the times do; it is not the time
    (memory stalls and branch mispredictions count nothing), so it complements them."""
    modes = {(label, mode): None for label in trees for mode in ("record", "run")}
    with ThreadPoolExecutor(max_workers=2) as pool:  # one valgrind per core
        futures = {key: pool.submit(_instructions, trees[key[0]], rows, key[1])
                   for key in modes}
        counts = {key: f.result() for key, f in futures.items()}
    per = {}
    for label in trees:
        (recorded, steps), (total, _) = counts[label, "record"], counts[label, "run"]
        per[label] = total - recorded
        print(f"  {label:<9} {per[label]:>15,} instructions for {steps:,} steps timed "
              f"({per[label] / steps:,.0f} per step)")
    ratio = per["current"] / per["baseline"]
    ok = per["current"] <= per["baseline"]
    print(f"verdict: the current unmemoized full model executes no more machine instructions "
          f"than the baseline's (x{ratio:.3f}) -> {'met' if ok else 'NOT MET'}")
    return ok


def _describe(commit: str, sides: list[Side], args: argparse.Namespace) -> None:
    dirty = git("status", "--porcelain")
    print(f"baseline {git('log', '-1', '--format=%h %ad %s', '--date=short', commit)[:100]}")
    print(f"current  {ROOT} (HEAD {git('rev-parse', '--short', 'HEAD')}"
          f"{', with uncommitted changes' if dirty else ''})")
    print("texture passes on the kernels as first written: " + ", ".join(
        f"{s.label} {s.header['kernels']}" for s in sides))
    clock = "wall clock" if args.wall else "CPU time"
    print(f"{clock} of each side's process, garbage collector off while timing; a round "
          f"is one run per side, back to back;\nat least {args.repeat} rounds per workload, "
          f"{ROUND_SECONDS:g} s of runs per side for a short one; rates of the fastest run\n")


def _terminated(signum: int, _frame) -> None:
    raise SystemExit(128 + signum)  # so that the worktree and the drivers are cleaned up


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(  # the docstring but its usage line
        description=__doc__.rsplit("\n\n", 1)[0],
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", default=BASELINE, metavar="REV",
                        help=f"the commit to compare with (default {BASELINE}: main before "
                             "issue 9)")
    parser.add_argument("--repeat", type=int, default=3, metavar="R",
                        help="rounds per workload at least (default 3); a short one "
                             f"gets more, up to {ROUND_SECONDS:g} s of them per side")
    parser.add_argument("--rows", type=int, default=16, metavar="N",
                        help="scanlines per texture pass (default 16)")
    parser.add_argument("--wall", action="store_true",
                        help="time with the wall clock instead of the processes' CPU time")
    parser.add_argument("--instructions", action="store_true",
                        help="count the machine instructions of each side's model runs "
                             "under valgrind (callgrind) instead of timing them: a figure "
                             "no load changes (minutes; use --rows 2)")
    args = parser.parse_args(argv)
    if args.repeat < 1 or args.rows < 1:
        parser.error("--repeat and --rows take a whole number from 1")
    signal.signal(signal.SIGTERM, _terminated)
    try:
        commit = resolve(args.baseline)
        if args.instructions and shutil.which(VALGRIND) is None:
            raise PentsimError("--instructions needs valgrind (apt-get install valgrind)")
        with ExitStack() as stack:
            tree = stack.enter_context(worktree(commit))
            if args.instructions:
                print(f"machine instructions (valgrind callgrind) of the unmemoized full "
                      f"model over every workload once, {args.rows} row(s) per texture "
                      f"pass:\nbaseline {commit[:7]}, current {ROOT}")
                return 0 if count_instructions({"baseline": tree, "current": ROOT},
                                               args.rows) else 1
            sides = [Side("baseline", tree, args.rows, args.wall),
                     Side("current", ROOT, args.rows, args.wall)]
            for side in sides:
                stack.callback(side.close)
            _describe(commit, sides, args)
            return 0 if report(sides, run_rounds(sides, args.repeat)) else 1
    except PentsimError as e:
        print(e.render(), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted; the baseline's worktree is removed", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
