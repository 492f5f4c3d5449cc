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
the tuned ones, which the baseline does not have). Then the rounds alternate, workload by
workload, between the two processes (baseline, current; in the next round current,
baseline; ...), so that the machine's load falls on both alike. A round times the Traces
with a fresh full model (`make_model("full", ...)`): unmemoized on both sides
(`Options(memo=False)` here; the baseline has no memo), and here also memoized (the
default); a short workload's round repeats its run, a fresh model each time, until a
quarter of a second has passed, and keeps the fastest. Times are the driver process's CPU
time (`--wall`: the wall clock) with the garbage collector off, the fastest of R rounds.

The verdict: the current unmemoized full model is no slower than the baseline's when on
every workload its instructions per second are at least THRESHOLD (0.95) of the
baseline's. The 5 % is the allowance for noise; beside it the run prints how much slower
than the fastest round the second-fastest and the slowest were, so a reader sees whether
the allowance is honest (the verdict says so when the fastest rounds differ by more).
Exit 0 when met, 1 when not, 2 on an error (unknown revision, no git).

    python -m tools.bench_versions [--baseline REV] [--repeat R] [--rows N] [--wall]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from statistics import median

from pentsim.masm.errors import PentsimError
from tools.bench_exec import MMX_LOOP

ROOT = Path(__file__).resolve().parents[1]
DRIVER = Path(__file__).with_name("bench_versions_driver.py")
BASELINE = "40d0a8e"  # main before issue 9 (its first commit, 230b8df, is the next one)
THRESHOLD = 0.95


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

    runs: dict[str, int] = field(default_factory=dict)

    def add(self, round_: dict) -> None:
        for label, s in round_["seconds"].items():
            self.seconds.setdefault(label, []).append(s)
            self.runs[label] = self.runs.get(label, 0) + round_["runs"][label]
        self.clocks = round_["clocks"]

    def rate(self, label: str) -> float:
        return self.instructions / min(self.seconds[label])

    def spread(self, label: str) -> float:
        """The slowest round over the fastest, less one."""
        return max(self.seconds[label]) / min(self.seconds[label]) - 1

    def margin(self, label: str) -> float:
        """The second-fastest round over the fastest, less one: how settled the best is."""
        fastest, second = sorted(self.seconds[label])[:2]
        return second / fastest - 1


def run_rounds(sides: list[Side], repeat: int) -> dict[str, list[Result]]:
    """Every workload both sides built, timed `repeat` times on each side: workload by
    workload, the sides alternate, and which one goes first alternates by round (baseline,
    current; current, baseline; ...), so that neither always runs right after the other."""
    built = [{d["key"]: d for d in s.header["workloads"] if "error" not in d} for s in sides]
    keys = [k for k in built[0] if k in built[1]]
    results = {k: [Result(b[k]["instructions"]) for b in built] for k in keys}
    for round_ in range(repeat):
        order = (0, 1) if round_ % 2 == 0 else (1, 0)
        for key in keys:
            for i in order:
                results[key][i].add(sides[i].time(list(built[i]).index(key)))
    return results


def _rate_line(label: str, result: Result, config: str, against: float | None) -> str:
    rate = result.rate(config)
    ratio = f"x{rate / against:.3f} of baseline" if against else ""
    return (f"  {label:<18} {rate:>11,.0f} instructions/s  {ratio:<18} "
            f"{result.clocks[config]:>9,} clocks  ({result.runs[config]} runs)")


def _workload(name: str, base: Result, cur: Result) -> bool:
    """Print one workload's rates, clocks and noise; False if the memo changed its clocks."""
    counts = (f"{base.instructions:,} instructions on both sides"
              if base.instructions == cur.instructions else
              f"THE TRACES DIFFER: {base.instructions:,} instructions on the baseline, "
              f"{cur.instructions:,} on the current tree (each rate is its own count's)")
    print(f"{name}: {counts}")
    print(_rate_line("baseline full", base, "full", None))
    print(_rate_line("current full", cur, "full", base.rate("full")))
    same = True
    if "full memo" in cur.seconds:
        same = cur.clocks["full memo"] == cur.clocks["full"]
        print(_rate_line("current full memo", cur, "full memo", base.rate("full")) +
              ("" if same else "   MEMO CLOCKS DIFFER FROM full"))
    if len(base.seconds["full"]) > 1:
        print("  full model's rounds beyond the fastest (second, slowest): " + ", ".join(
            f"{label} +{r.margin('full'):.1%} +{r.spread('full'):.1%}"
            for label, r in (("baseline", base), ("current", cur))))
    print()
    return same


def _noise(names: dict[str, str], results: dict[str, list[Result]]) -> float:
    """Print how far the rounds spread; return the largest margin of a fastest round."""
    margins, spreads = [], []
    for key, pair in results.items():
        for label, r in zip(("baseline", "current"), pair, strict=True):
            margins.append((r.margin("full"), names[key], label))
            spreads.append(r.spread("full"))
    worst = max(margins)
    print(f"noise, full model: the second-fastest round is median "
          f"{median(m for m, _, _ in margins):.1%} and at most {worst[0]:.1%} ({worst[1]}, "
          f"{worst[2]}) slower than the fastest; the slowest, median {median(spreads):.1%} "
          f"and at most {max(spreads):.1%}")
    return worst[0]


def report(sides: list[Side], results: dict[str, list[Result]]) -> bool:
    """Print the table and the verdict; True when the verdict is met."""
    names = {d["key"]: d.get("name") for s in sides for d in s.header["workloads"]}
    ok = bool(results)
    for side in sides:
        for d in side.header["workloads"]:
            if "error" in d:
                print(f"{d['key']}: the {side.label} tree cannot build it: {d['error']}\n")
                ok &= side.label != "current"  # the baseline's gaps are its own
    ratios = []
    for key, (base, cur) in results.items():
        ok &= _workload(names[key], base, cur)
        ratios.append(cur.rate("full") / base.rate("full"))
    noisy = ""
    if ratios:
        if len(next(iter(results.values()))[0].seconds["full"]) > 1:
            if _noise(names, results) > 1 - THRESHOLD:
                noisy = "; the fastest rounds are noisier than the allowance: rerun with " \
                        "a larger --repeat"
        print(f"current / baseline, unmemoized full model: {min(ratios):.3f} to "
              f"{max(ratios):.3f}, geometric mean "
              f"{math.exp(sum(map(math.log, ratios)) / len(ratios)):.3f}")
        ok &= min(ratios) >= THRESHOLD
    print(f"verdict: the current unmemoized full model is no slower than the baseline "
          f"(on every workload, best of the rounds, at least {THRESHOLD:g}x the baseline's "
          f"instructions/s: {1 - THRESHOLD:.0%} allowed for noise{noisy}) -> "
          f"{'met' if ok else 'NOT MET'}")
    return ok


def _describe(commit: str, sides: list[Side], args: argparse.Namespace) -> None:
    dirty = git("status", "--porcelain")
    print(f"baseline {git('log', '-1', '--format=%h %ad %s', '--date=short', commit)[:100]}")
    print(f"current  {ROOT} (HEAD {git('rev-parse', '--short', 'HEAD')}"
          f"{', with uncommitted changes' if dirty else ''})")
    print("texture passes on the kernels as first written: " + ", ".join(
        f"{s.label} {s.header['kernels']}" for s in sides))
    clock = "wall clock" if args.wall else "CPU time"
    print(f"{clock} of each side's process, best of {args.repeat} interleaved rounds, "
          f"garbage collector off while timing\n")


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
                        help="rounds per side; the fastest counts (default 3)")
    parser.add_argument("--rows", type=int, default=16, metavar="N",
                        help="scanlines per texture pass (default 16)")
    parser.add_argument("--wall", action="store_true",
                        help="time with the wall clock instead of the processes' CPU time")
    args = parser.parse_args(argv)
    if args.repeat < 1 or args.rows < 1:
        parser.error("--repeat and --rows take a whole number from 1")
    signal.signal(signal.SIGTERM, _terminated)
    try:
        commit = resolve(args.baseline)
        with ExitStack() as stack:
            tree = stack.enter_context(worktree(commit))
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
