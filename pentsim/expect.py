"""Regression expectations on pairing stats: `NAME.expect.toml` beside a listing.

A user who keeps pairing regressions writes, next to `loop.asm`, a `loop.expect.toml` with
one `[[runs]]` table per way of running it:

    [[runs]]
    entry = "loop"         # how to run it (all optional)
    warm = true            # report the second call (caches and BTB warm)
    cpu = "p55c"
    model = "full"         # or "pairing", "count"
    args = [0x40200000]
    no = []                # rules switched off
    [runs.regions."(whole run)"]
    instructions = 14
    clocks = 15
    [runs.regions.zbuf_section1]  # a '; PMMX-BEGIN zbuf_section1' region
    clocks = 12
    pairing_pct = 50.0

`check()` runs the listing each way and returns one readable line per difference;
`pentsim check` prints them and exits 1, and `assert_expectations()` fails a test with them.
Any of instructions, clocks, paired, pairing_pct, cpi and executions may be given per region.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from pentsim.masm import assemble
from pentsim.masm.errors import MasmError, PentsimError, SourceLoc, did_you_mean
from pentsim.report.data import summaries
from pentsim.timing import MODELS, RULES, Options, time_call
from pentsim.timing.cpu import CPUS
from pentsim.toml_lines import key_lines, line_of

FIELDS = ("instructions", "clocks", "paired", "pairing_pct", "cpi", "executions")
_TOLERANCE = {"pairing_pct": 0.05, "cpi": 0.0005}
_COUNTS = {"instructions", "clocks", "paired", "executions"}
_RUN_KEYS = ("entry", "warm", "cpu", "model", "args", "no", "regions")
_TOP_KEYS = ("file", "runs")


class ExpectationError(MasmError):
    """A mistake in an expectation file, shown as a listing's are: `file:line:col`, the
    line and a caret under the key, then what was expected."""


class NoExpectations(PentsimError):
    """A listing with no NAME.expect.toml beside it: nothing to check, which is no failure."""


@dataclass(frozen=True)
class RunSpec:
    """One `[[runs]]` table, checked: how to run the listing and what each region should be."""

    number: int  # 1-based, as messages count runs
    entry: str | None = None
    warm: bool = False
    cpu: str = "p55c"
    model: str = "full"
    args: tuple[int, ...] = ()
    no: frozenset[str] = frozenset()
    regions: dict[str, dict[str, float]] = field(default_factory=dict)


def expectation_path(path: str | Path) -> Path:
    """`x.expect.toml` for `x.asm` (or the toml itself)."""
    p = Path(path)
    if p.name.endswith(".expect.toml"):
        return p
    return p.with_name(p.stem + ".expect.toml")


def load(path: str | Path) -> tuple[Path, list[RunSpec]]:
    """The listing an expectation file is about and its runs, checked against the schema
    above; every mistake is a PentsimError `file:line: key: what was expected`."""
    toml_path = expectation_path(path)
    if not toml_path.is_file():
        if toml_path != Path(path) and Path(path).is_file():
            raise NoExpectations(f"{path}: no expectations ({toml_path.name} does not exist)")
        what = "is a directory" if toml_path.is_dir() else "does not exist"
        raise PentsimError(f"cannot read {toml_path}: it {what}")
    text = _text(toml_path)
    try:
        spec = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise _decode_error(toml_path, text, str(e)) from None
    schema = _Schema(toml_path, text)
    schema.keys(spec, (), _TOP_KEYS, "top-level key")
    listing = spec.get("file", toml_path.name.removesuffix(".expect.toml") + ".asm")
    schema.expect(isinstance(listing, str), ("file",), "a file name (a string)", listing)
    runs = spec.get("runs")
    schema.expect(isinstance(runs, list) and bool(runs) and all(isinstance(r, dict)
                                                                for r in runs),
                  ("runs",), "one or more [[runs]] tables", runs)
    return toml_path.with_name(listing), [schema.run(n, run) for n, run in enumerate(runs)]


def _text(path: Path) -> str:
    try:
        data = path.read_bytes()
    except OSError as e:
        raise PentsimError(f"cannot read {path}: {e.strerror}") from None
    try:
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        start = data.rfind(b"\n", 0, e.start) + 1
        source = data[start:data.find(b"\n", e.start) % (len(data) + 1)]
        loc = SourceLoc(str(path), line, e.start - start + 1, source.decode("latin-1"))
        raise ExpectationError(f"byte 0x{data[e.start]:02x} is not UTF-8", loc,
                               "an expectation file is TOML, which is UTF-8 text") from None


def _decode_error(path: Path, text: str, message: str) -> PentsimError:
    """tomllib's 'Invalid value (at line 3, column 9)' at its place in the file."""
    m = re.fullmatch(r"(.*) \(at line (\d+), column (\d+)\)", message)
    if m is None:
        return PentsimError(f"{path}: {message}")
    line, column = int(m.group(2)), int(m.group(3))
    lines = text.splitlines()
    source = lines[line - 1] if line <= len(lines) else ""
    return ExpectationError(m.group(1)[:1].lower() + m.group(1)[1:],
                            SourceLoc(str(path), line, column, source))


class _Schema:
    """Checks one parsed file against what `check` needs, naming the line of each mistake."""

    def __init__(self, path: Path, text: str):
        self.path, self.text, self.lines = path, text.splitlines(), key_lines(text)

    def fail(self, where: tuple, expected: str, got: object = None, hint: str = "") -> None:
        key = ".".join(str(k) for k in where if not isinstance(k, int)) or "file"
        run = next((f" (run {k + 1})" for k in where if isinstance(k, int)), "")
        shown = "" if got is None else f", got {_shown(got)}"
        raise ExpectationError(f"{key}{run}: expected {expected}{shown}", self._loc(where),
                               hint)

    def _loc(self, where: tuple) -> SourceLoc:
        """The line that defines `where` (or its table), the caret under its last key."""
        line = line_of(self.lines, where)
        if line is None:
            return SourceLoc(str(self.path), 1, 1, self.text[0] if self.text else "")
        text = self.text[line - 1]
        name = next((str(k) for k in reversed(where) if isinstance(k, str)), "")
        column = text.find(name) + 1 if name and name in text else 1
        return SourceLoc(str(self.path), line, column, text)

    def expect(self, ok: bool, where: tuple, expected: str, got: object) -> None:
        if not ok:
            self.fail(where, expected, got)

    def keys(self, table: dict, where: tuple, allowed: tuple[str, ...], what: str) -> None:
        for key in table:
            if key not in allowed:
                self.fail(where + (key,), f"a {what}: one of {', '.join(allowed)}",
                          hint=did_you_mean(key, allowed))

    def run(self, n: int, run: dict) -> RunSpec:
        at = ("runs", n)
        self.keys(run, at, _RUN_KEYS, "key of [[runs]]")
        get = run.get
        entry = get("entry")
        self.expect(entry is None or isinstance(entry, str), at + ("entry",),
                    "a procedure or label name (a string)", entry)
        warm = get("warm", False)
        self.expect(isinstance(warm, bool), at + ("warm",), "true or false", warm)
        cpus = sorted(CPUS)
        cpu = get("cpu", "p55c")
        self.expect(cpu in cpus, at + ("cpu",),
                    "one of " + ", ".join(f'"{c}"' for c in cpus), cpu)
        model = get("model", "full")
        self.expect(model in MODELS, at + ("model",),
                    "one of " + ", ".join(f'"{m}"' for m in sorted(MODELS)), model)
        args = get("args", [])
        self.expect(isinstance(args, list) and all(_is_int(a) and -(1 << 31) <= a < 1 << 32
                                                   for a in args),
                    at + ("args",), "a list of 32-bit integers", args)
        no = get("no", [])
        self.expect(isinstance(no, list) and all(isinstance(r, str) for r in no),
                    at + ("no",), "a list of rule names (see pentsim report --list-rules)", no)
        for rule in no:
            if rule not in RULES:
                self.fail(at + ("no",), "rule names from pentsim report --list-rules",
                          rule, did_you_mean(rule, RULES))
        regions = get("regions", {})
        self.expect(isinstance(regions, dict), at + ("regions",),
                    "a table of regions ([runs.regions.NAME])", regions)
        for name, want in regions.items():
            self.region(at + ("regions", name), want)
        return RunSpec(n + 1, entry, warm, cpu, model, tuple(args), frozenset(no), regions)

    def region(self, at: tuple, want: object) -> None:
        if not isinstance(want, dict):
            self.fail(at, "a table of fields (" + ", ".join(FIELDS) + ")", want)
        self.keys(want, at, FIELDS, "field")
        for key, value in want.items():
            if key in _COUNTS:
                self.expect(_is_int(value) and value >= 0, at + (key,),
                            "a whole number, 0 or more", value)
            elif key == "pairing_pct":
                self.expect(_is_number(value) and 0 <= value <= 100, at + (key,),
                            "a percentage, 0 to 100", value)
            else:
                self.expect(_is_number(value) and value >= 0, at + (key,),
                            "a number, 0 or more", value)


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: object) -> bool:
    return (_is_int(value) or isinstance(value, float)) and math.isfinite(value)


def _shown(value: object) -> str:
    text = f'"{value}"' if isinstance(value, str) else repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def check(path: str | Path) -> list[str]:
    """The differences between a listing's expectations and what the model reports."""
    listing, runs = load(path)
    toml_path = expectation_path(path)
    program = assemble(listing)
    diffs = []
    for run in runs:
        diffs += _check_run(toml_path, program, run)
    return diffs


def _check_run(toml_path: Path, program, run: RunSpec) -> list[str]:
    options = Options(cpu=run.cpu, disabled=run.no)
    timeline, _ = time_call(program, run.entry, run.model, options, run.warm, args=run.args)
    got = {s.name: s for s in summaries(timeline)}
    label = f"{toml_path}: run {run.number} ({run.model}, {'warm' if run.warm else 'cold'})"
    diffs = []
    for region, want in run.regions.items():
        if region not in got:
            diffs.append(f"{label}: region {region!r} did not execute "
                         f"(regions: {', '.join(got)})")
            continue
        for key, expected in want.items():
            actual = getattr(got[region], key)
            if abs(actual - expected) > _TOLERANCE.get(key, 0):
                shown = f"{actual:.3f}" if isinstance(actual, float) else str(actual)
                diffs.append(f"{label}: {region}: {key} expected {expected}, got {shown}")
    return diffs


def assert_expectations(path: str | Path) -> None:
    """For pytest: fail with the readable differences, if there are any."""
    diffs = check(path)
    assert not diffs, "\n".join(diffs)
