"""Mutation fuzzing: every listing in asm/ and random command lines, in process.

Each case takes a listing (an .asm file, or an .inc fragment inside a file that INCLUDEs
it), applies one to four random mutations (delete, duplicate or swap lines and spans,
insert tokens a listing uses, put edge values in place of numbers, nest expressions
deeply, add raw bytes, a byte-order mark or text after END, cut the file short), and pushes
the result through what a user would do with it: assemble it, print its listing, run it,
time it on the full model and print the report (text and JSON). A case passes when every
step succeeds or stops with a `PentsimError` (the message a user sees); anything else is a
traceback, and a case that runs past its time limit is a hang. Both counts must be 0.

The command-line mode draws `pentsim` command lines instead: a subcommand, a small
listing (or a missing file, a directory, a binary file) and options whose values come from
both the valid and the invalid ranges, run through `pentsim.cli.main`. There, an exit by
argparse (`SystemExit` 2) passes too.

Each case is made from its own seed (`seed`, case number), so a failure is replayed with
`--seed S --only N`. The listing a mutation targets is parsed from its mutated text; the
files it INCLUDEs, unchanged, are parsed once per process (`_CachedIncludes`), and the
encoder's results are remembered (`_remembered`), which is what makes thousands of cases a
minute possible.

    python3 -m tools.fuzz [--cases N] [--seed S] [--mode listings|cli|both] [--all]
    python3 -m tools.fuzz --benchmark     # 100,000 mutated listings over every listing

The test suite runs 10,000 listing cases and 2,000 command lines on the small listings
(tests/tools/test_fuzz.py, marked `fuzz`).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import random
import signal
import sys
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from pentsim import cli
from pentsim.exec.run import run
from pentsim.masm import layout
from pentsim.masm.errors import PentsimError
from pentsim.masm.listing import includers, listing, to_json, to_source
from pentsim.masm.parser import parse_text
from pentsim.masm.source import decode
from pentsim.report.data import summaries
from pentsim.report.schema import report_json, validate
from pentsim.report.state import state_json, state_text
from pentsim.report.text import summary_text, table_text, timeline_text
from pentsim.timing import time_call

ROOT = Path(__file__).resolve().parents[1]
ASM = ROOT / "asm"
STEPS = 3_000  # instructions a mutated listing may run: loops that never end stop here
TIME_LIMIT = 10.0  # seconds per case before it counts as a hang
BENCHMARK_CASES = 100_000
# The listings the test suite fuzzes: each assembles in a few milliseconds.
SMALL = ("article/zbuf_part1.asm", "article/fast_ftol.asm", "article/fast_ftol_call.asm",
         "kernels/c_ftol.asm", "article/zbuf_section1.inc", "article/zbuf_part34.asm")

TOKENS = ("mov", "movq", "movd", "paddd", "psrad", "packssdw", "pand", "por", "emms", "fld",
          "fistp", "fxch", "fldcw", "push", "pop", "call", "ret", "jmp", "jnz", "loop",
          "add", "sub", "imul", "div", "lea", "xor", "test", "shl", "eax", "esp", "ebp",
          "al", "ah", "cx", "mm0", "mm7", "st", "st(1)", "st(7)", "[", "]", "[esi]",
          "[esp+4]", "[ebx+ecx*4+8]", "+", "-", "*", "/", ",", ":", "(", ")", "?", "$",
          "DWORD", "QWORD", "WORD", "BYTE", "PTR", "OFFSET", "DUP", "DB", "DW", "DD", "DQ",
          "DT", "REAL4", "PROC", "ENDP", "NEAR", "SEGMENT", "ENDS", ".DATA", ".CODE",
          ".586", ".MMX", "EQU", "=", "ALIGN", "INCLUDE", "END", "LABEL", "PUBLIC",
          "EXTERN", "NOT", "SHL", "SHR", "MOD", "AND", "OR", "ds:", "es:", "; PMMX-BEGIN r",
          "; PMMX-END", "'a'", "'abcd'", "\"x\"", "2.5", "-1.0e300", "x", "x:", "\t", "\n",
          "INCLUDE " + "x" * 300 + ".inc", "INCLUDE .", "INCLUDE ../article")
EDGE_NUMBERS = ("0", "1", "-1", "7", "8", "16", "31", "32", "63", "64", "255", "256",
                "7FFFh", "8000h", "0FFFFh", "7FFFFFFFh", "80000000h", "0FFFFFFFFh",
                "100000000h", "0FFFFFFFFFFFFFFFFh", "123456789012345678901234567890",
                "1010b", "17o", "0")
RAW = (b"\x00", b"\xff", b"\xef\xbb\xbf", b"\r", b"\x1b[31m", b"\xe9", b"\x7f", b"\xff\xfe")


class _Hang(BaseException):  # noqa: N818 - not an Exception: the code under test may catch those
    """The case ran past its time limit."""


@dataclass
class Outcome:
    """What a fuzz run found: case counts, and the first failures with how to replay them."""

    cases: int = 0
    assembled: int = 0
    ran: int = 0
    tracebacks: int = 0
    hangs: int = 0
    seconds: float = 0.0
    slowest: float = 0.0
    failures: list[str] = field(default_factory=list)

    def add_failure(self, text: str) -> None:
        if len(self.failures) < 10:
            self.failures.append(text)


# ---- listings ----------------------------------------------------------------------------


def listings(small_only: bool = False) -> list[tuple[Path, Path]]:
    """(file to mutate, file to assemble): every .asm in asm/, and every .inc inside the
    first .asm that INCLUDEs it (fragments included by none are skipped)."""
    if small_only:
        paths = [ASM / p for p in SMALL]
    else:
        paths = sorted(ASM.rglob("*.asm")) + sorted(ASM.rglob("*.inc"))
    out = []
    for path in paths:
        if path.suffix == ".inc":
            users = includers(path)
            if users:
                out.append((path, users[0]))
        else:
            out.append((path, path))
    return out


def mutate(data: bytes, rng: random.Random) -> bytes:
    """One to four mutations of a listing's bytes."""
    text = data.decode("latin-1")
    for _ in range(rng.randint(1, 4)):
        text = rng.choice(_MUTATIONS)(text, rng)
    return text.encode("latin-1", errors="replace")


def _span(text: str, rng: random.Random) -> tuple[int, int]:
    at = rng.randrange(len(text) + 1)
    return at, min(len(text), at + rng.randint(0, 16))


def _delete(text: str, rng: random.Random) -> str:
    at, end = _span(text, rng)
    return text[:at] + text[end:]


def _insert_token(text: str, rng: random.Random) -> str:
    at, end = _span(text, rng)
    token = rng.choice(TOKENS + tuple(_words(text, rng)))
    return text[:at] + rng.choice(("", " ")) + token + rng.choice(("", " ")) + \
        text[end if rng.random() < 0.5 else at:]


def _words(text: str, rng: random.Random) -> list[str]:
    """A few words of the listing itself: its own symbols make the likeliest mutations."""
    words = text.split()
    return [rng.choice(words) for _ in range(3)] if words else []


def _edge_number(text: str, rng: random.Random) -> str:
    digits = [k for k in range(len(text)) if text[k].isdigit() and
              (k == 0 or not text[k - 1].isalnum())]
    if not digits:
        return _insert_token(text, rng)
    at = rng.choice(digits)
    end = at
    while end < len(text) and text[end].isalnum():
        end += 1
    return text[:at] + rng.choice(EDGE_NUMBERS) + text[end:]


def _lines(text: str, rng: random.Random) -> str:
    lines = text.splitlines(keepends=True)
    if len(lines) < 2:
        return text + text
    a, b = rng.randrange(len(lines)), rng.randrange(len(lines))
    kind = rng.randrange(4)
    if kind == 0:
        lines.insert(b, lines[a])  # duplicate
    elif kind == 1:
        del lines[a]
    elif kind == 2:
        lines[a], lines[b] = lines[b], lines[a]
    else:
        lines.insert(b, lines.pop(a))
    return "".join(lines)


def _deep(text: str, rng: random.Random) -> str:
    n = rng.choice((20, 150, 1100))  # 1100: past the depth Python recursion allows
    deep = rng.choice(("(" * n + "1" + ")" * n, "-" * n + "1", "+".join(["1"] * n),
                       "[" * n + "esi" + "]" * n, "1 DUP(" * n + "0" + ")" * n))
    return _at_line(text, rng, rng.choice(("    mov eax, ", "x DD ", "A EQU ")) + deep)


def _at_line(text: str, rng: random.Random, line: str) -> str:
    lines = text.splitlines(keepends=True)
    lines.insert(rng.randrange(len(lines) + 1), line + "\n")
    return "".join(lines)


def _raw(text: str, rng: random.Random) -> str:
    at = rng.randrange(len(text) + 1)
    raw = rng.choice(RAW).decode("latin-1")
    return raw + text if rng.random() < 0.2 else text[:at] + raw + text[at:]


def _truncate(text: str, rng: random.Random) -> str:
    if rng.random() < 0.5:
        return text + rng.choice(("garbage after the end\n", "END\n", "mov eax,\n", ""))
    return text[:rng.randrange(len(text) + 1)]


_MUTATIONS: tuple[Callable[[str, random.Random], str], ...] = (
    _delete, _insert_token, _insert_token, _edge_number, _lines, _lines, _deep, _raw,
    _truncate)


class _CachedIncludes:
    """`parse_file` for the duration of a fuzz run: the mutated file is parsed from its
    mutated bytes (through `decode`, as a file on disk would be); every other file, which
    no case changes, is parsed once and its statements reused."""

    def __init__(self) -> None:
        self.cache: dict[Path, list] = {}
        self.target: Path | None = None
        self.data = b""
        self.original = layout.parse_file

    def __call__(self, path, warnings=None):
        resolved = Path(path).resolve()
        if resolved == self.target:
            return parse_text(decode(self.data, str(path)), str(path), warnings)
        if resolved not in self.cache:
            self.cache[resolved] = self.original(path, warnings)
        return list(self.cache[resolved])

    @contextlib.contextmanager
    def installed(self) -> Iterator[_CachedIncludes]:
        encode = layout.encode
        layout.parse_file, layout.encode = self, _remembered(encode)
        try:
            yield self
        finally:
            layout.parse_file, layout.encode = self.original, encode


def _remembered(encode: Callable) -> Callable:
    """`encode`, remembering its results: it is a pure function of the mnemonic, the
    operands, the address and any prefix (the location only goes into an error, which is
    not kept),
    and the unmutated part of a listing asks for the same encodings case after case and
    pass after pass of the layout."""
    results: dict = {}

    def remembered(mnemonic, ops, address, loc, *more, **named):
        key = (mnemonic, ops, address, more, tuple(sorted(named.items())))
        try:
            found = results.get(key)
        except TypeError:  # an operand that cannot be a key: encode it every time
            return encode(mnemonic, ops, address, loc, *more, **named)
        if found is None:
            found = results[key] = encode(mnemonic, ops, address, loc, *more, **named)
            if len(results) > 200_000:
                results.clear()
        return found
    return remembered


def listing_case(top: Path, outcome: Outcome) -> None:
    """Assemble, list, run, time and report one mutated listing; PentsimErrors are fine."""
    try:
        program = layout.assemble(top)
    except PentsimError as e:
        e.render()
        return
    outcome.assembled += 1
    listing(program)
    to_json(program)
    try:
        to_source(program)
    except PentsimError as e:
        e.render()
    try:
        result = run(program, max_steps=STEPS)
        state_text(result)
        state_json(result)
        timeline, _ = time_call(program, max_steps=STEPS)
    except PentsimError as e:
        e.render()
        return
    outcome.ran += 1
    for s in summaries(timeline):
        summary_text(s)
        table_text(s)
    timeline_text(timeline, 50)
    problems = validate(report_json(timeline, False))
    if problems:
        raise AssertionError(f"report JSON does not validate: {problems[:3]}")


def fuzz_listings(cases: int, seed: int, small_only: bool, outcome: Outcome,
                  only: int | None = None, progress: int = 0, first: int = 0) -> None:
    """`cases` mutated listings from case `first` (or case `only`); with `progress`, a line
    every that many. Cases are independent, so a range can run in another process."""
    seeds = listings(small_only)
    originals = {target: target.read_bytes() for target, _ in seeds}
    start = time.perf_counter()
    with _CachedIncludes().installed() as files:
        for n in range(first, first + cases) if only is None else (only,):
            rng = random.Random(f"{seed}:{n}")
            target, top = rng.choice(seeds)
            files.target, files.data = target.resolve(), mutate(originals[target], rng)
            _timed(lambda p=top: listing_case(p, outcome),
                   outcome, f"listing case {n} (seed {seed}): {target.relative_to(ROOT)}")
            if progress and outcome.cases % progress == 0:
                print(f"  {outcome.cases:,} cases, {time.perf_counter() - start:.0f} s: "
                      f"tracebacks {outcome.tracebacks}, hangs {outcome.hangs}", flush=True)


# ---- command lines -----------------------------------------------------------------------


# Option values: (valid, invalid, depends on the listing). A command line with an invalid
# value must fail (exit 2), whatever else it holds: accepting one silently is a failure too.
VALUES = {
    "--set": (("eax=5", "al=255", "al=-128", "mm0=-1", "eflags=2", "eax=2Ah", "bh=0xff"),
              ("al=0x100", "al=-200", "eax=0x1ffffffff", "mm0=0x1ffffffffffffffff",
               "esp=0", "sp=1", "xyz=1", "eax", "=5", "eax=", "fpu_cw=0x10000", "eax=zz"),
              ()),
    "--mem": ((), ("x0=", "nosuch=00", "dz=zz", "dz=0", "=00", "zbuf_part1=90",
                   "low_z=" + "00" * 9, "_fast_ftol=90"),
              ("z_start=00 00 10 00", "result=01 00 00 00", "ftol_in=00 00 20 40")),
    "--arg": (("0", "-1", "0x40200000", "-0x10", "-10h", "4294967295"),
              ("0x1ffffffff", "-0x80000001", "2.5", "x", ""), ()),
    "--max-steps": (("1", "10", "100", "99999999999999999999"),
                    ("0", "-1", "x", "1e3", ""), ()),
    "--entry": ((), ("nosuch",), ("zbuf_part1", "_fast_ftol", "c_ftol", "fast_ftol_call",
                                  "z_start")),
    "--cpu": (("p55c", "p54c"), ("p6", ""), ()),
    "--model": (("full", "pairing", "count"), ("fast",), ()),
    "--no": (("agi", "cache.data", "x87.fxch"), ("nosuch",), ()),
    "--timeline-limit": (("1", "5"), ("0", "-1", "x"), ()),
}
FLAGS = {"run": ("--json",), "report": ("--json", "--warm", "--timeline", "--list-rules"),
         "parse": ("--json", "--source"), "check": ()}
OPTIONS = {"run": ("--set", "--mem", "--arg", "--max-steps", "--entry"),
           "report": ("--set", "--mem", "--arg", "--max-steps", "--entry", "--cpu", "--model",
                      "--no", "--timeline-limit"),
           "parse": (), "check": ()}


def command_line(rng: random.Random, files: dict[str, str]) -> tuple[list[str], bool]:
    """A random `pentsim` command line, and whether it must fail (an invalid value in it)."""
    command = rng.choice(("run", "report", "report", "parse", "check", "version", "bogus"))
    if command == "version":
        return [rng.choice(("--version", "--help", "-h"))], False
    if command == "bogus":
        return [rng.choice(("rnu", "", "--nope", "render"))], True
    argv = [command, rng.choice(list(files.values()))]
    if rng.random() < 0.05:
        argv.pop()
    invalid: set[str] = set()  # the options given an invalid value
    for _ in range(rng.randint(0, 5)):
        if OPTIONS[command] and rng.random() < 0.8:
            option = rng.choice(OPTIONS[command])
            valid, bad, depends = VALUES[option]
            kind = rng.choice([k for k in (valid, bad, depends) if k])
            value = rng.choice(kind)
            if kind is bad:
                invalid.add(option)
            argv += [f"{option}={value}"] if rng.random() < 0.3 else [option, value]
        elif FLAGS[command]:
            argv.append(rng.choice(FLAGS[command]))
    if command in ("run", "report") and not any(a.startswith("--max-steps") for a in argv):
        argv += ["--max-steps", str(STEPS)]
    if "--list-rules" in argv:  # lists the rules: only what argparse checks still counts
        invalid &= {"--cpu", "--model", "--max-steps", "--timeline-limit"}
    return argv, bool(invalid)


def cli_case(argv: list[str], must_fail: bool, outcome: Outcome) -> None:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = cli.main(argv)
        except SystemExit as e:  # argparse: --help, --version, or a usage error
            status = e.code
    if status not in (0, 1, 2, None):
        raise AssertionError(f"exit status {status!r}")
    if "Traceback" in err.getvalue():
        raise AssertionError("a traceback was printed")
    if must_fail and status in (0, None):
        raise AssertionError("an invalid value was accepted without a word")
    outcome.ran += status == 0


def fuzz_command_lines(cases: int, seed: int, outcome: Outcome, folder: Path,
                       only: int | None = None, first: int = 0) -> None:
    files = _cli_files(folder)
    with _CachedIncludes().installed():
        for n in range(first, first + cases) if only is None else (only,):
            rng = random.Random(f"cli:{seed}:{n}")
            argv, must_fail = command_line(rng, files)
            _timed(lambda a=argv, f=must_fail: cli_case(a, f, outcome), outcome,
                   f"command line {n} (seed {seed}): pentsim {' '.join(argv)}")


def _cli_files(folder: Path) -> dict[str, str]:
    """Listings and non-listings the command lines name."""
    binary = folder / "binary.asm"
    binary.write_bytes(bytes(range(256)) * 4)
    (folder / "adir.asm").mkdir(exist_ok=True)
    return {"part1": str(ASM / "article/zbuf_part1.asm"),
            "ftol": str(ASM / "article/fast_ftol.asm"),
            "call": str(ASM / "article/fast_ftol_call.asm"),
            "c_ftol": str(ASM / "kernels/c_ftol.asm"),
            "fragment": str(ASM / "article/zbuf_section1.inc"),
            "toml": str(ASM / "article/zbuf_part1.expect.toml"),
            "missing": str(folder / "missing.asm"), "binary": str(binary),
            "directory": str(folder / "adir.asm")}


# ---- running cases -----------------------------------------------------------------------


def _timed(case: Callable[[], None], outcome: Outcome, label: str) -> None:
    """Run one case under the time limit; count it, and count a traceback or a hang."""
    def expire(_signum, _frame):
        raise _Hang

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, TIME_LIMIT)
    start = time.perf_counter()
    try:
        case()
    except _Hang:
        outcome.hangs += 1
        outcome.add_failure(f"hang (> {TIME_LIMIT:.0f} s): {label}")
    except Exception:  # noqa: BLE001 - counting every traceback is the point
        outcome.tracebacks += 1
        outcome.add_failure(f"traceback: {label}\n{traceback.format_exc()}")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        outcome.cases += 1
        outcome.slowest = max(outcome.slowest, time.perf_counter() - start)


def report(name: str, outcome: Outcome, seed: int) -> str:
    rate = outcome.cases / outcome.seconds if outcome.seconds else 0.0
    lines = [f"{name}: {outcome.cases:,} cases, seed {seed}, {outcome.seconds:.1f} s "
             f"({rate:,.0f} cases/s, slowest {outcome.slowest:.2f} s); assembled "
             f"{outcome.assembled:,}, ran {outcome.ran:,}; tracebacks {outcome.tracebacks}, "
             f"hangs {outcome.hangs}"]
    return "\n".join(lines + outcome.failures)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python3 -m tools.fuzz", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=1998)
    parser.add_argument("--mode", choices=("listings", "cli", "both"), default="listings")
    parser.add_argument("--all", action="store_true",
                        help="fuzz every listing in asm/ (default: the small ones)")
    parser.add_argument("--benchmark", action="store_true",
                        help=f"{BENCHMARK_CASES:,} cases over every listing")
    parser.add_argument("--only", type=int, metavar="N", help="replay case N alone")
    parser.add_argument("--first", type=int, default=0, metavar="N",
                        help="start at case N (a share of a run for another process: "
                        "--first 50000 --cases 50000 --all is the benchmark's second half)")
    args = parser.parse_args(argv)
    if args.first < 0 or args.cases < 1:
        parser.error("--first must be >= 0 and --cases >= 1")
    cases, small = (BENCHMARK_CASES, False) if args.benchmark else (args.cases, not args.all)
    failed = False
    if args.mode in ("listings", "both"):
        outcome = Outcome()
        start = time.perf_counter()
        fuzz_listings(cases, args.seed, small, outcome, args.only,
                      progress=5_000 if args.benchmark or cases >= 20_000 else 0,
                      first=args.first)
        outcome.seconds = time.perf_counter() - start
        print(report("mutated listings" + ("" if small else " (every listing)"), outcome,
                     args.seed), flush=True)
        failed |= bool(outcome.tracebacks or outcome.hangs)
    if args.mode in ("cli", "both"):
        import tempfile

        outcome = Outcome()
        start = time.perf_counter()
        with tempfile.TemporaryDirectory() as folder:
            fuzz_command_lines(cases, args.seed, outcome, Path(folder), args.only,
                               args.first)
        outcome.seconds = time.perf_counter() - start
        print(report("command lines", outcome, args.seed), flush=True)
        failed |= bool(outcome.tracebacks or outcome.hangs)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
