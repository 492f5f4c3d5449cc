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

import tomllib
from pathlib import Path

from pentsim.masm import assemble
from pentsim.masm.errors import PentsimError
from pentsim.report.data import summaries
from pentsim.timing import MODELS, Options, time_call

FIELDS = ("instructions", "clocks", "paired", "pairing_pct", "cpi", "executions")
_TOLERANCE = {"pairing_pct": 0.05, "cpi": 0.0005}


def expectation_path(path: str | Path) -> Path:
    """`x.expect.toml` for `x.asm` (or the toml itself)."""
    p = Path(path)
    if p.name.endswith(".expect.toml"):
        return p
    return p.with_name(p.stem + ".expect.toml")


def _load(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text())
    except OSError as e:
        raise PentsimError(f"cannot read {path}: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise PentsimError(f"{path}: {e}") from None


def check(path: str | Path) -> list[str]:
    """The differences between a listing's expectations and what the model reports."""
    toml_path = expectation_path(path)
    spec = _load(toml_path)
    listing = toml_path.with_name(spec.get("file") or
                                  toml_path.name.removesuffix(".expect.toml") + ".asm")
    program = assemble(listing)
    runs = spec.get("runs")
    if not isinstance(runs, list) or not runs:
        raise PentsimError(f"{toml_path}: expected one or more [[runs]] tables")
    diffs = []
    for n, run in enumerate(runs, 1):
        diffs += _check_run(toml_path, program, n, run)
    return diffs


_RUN_KEYS = {"entry", "warm", "cpu", "model", "args", "no", "regions"}


def _check_run(toml_path: Path, program, n: int, run: dict) -> list[str]:
    unknown = set(run) - _RUN_KEYS
    if unknown:
        raise PentsimError(f"{toml_path}: run {n}: unknown keys {sorted(unknown)}")
    model = run.get("model", "full")
    if model not in MODELS:
        raise PentsimError(f"{toml_path}: run {n}: model {model!r} is not one of "
                           f"{sorted(MODELS)}")
    options = Options(cpu=run.get("cpu", "p55c"), disabled=frozenset(run.get("no", [])))
    warm = bool(run.get("warm", False))
    timeline, _ = time_call(program, run.get("entry"), model, options, warm,
                            args=run.get("args", []))
    got = {s.name: s for s in summaries(timeline)}
    label = f"{toml_path}: run {n} ({model}, {'warm' if warm else 'cold'})"
    diffs = []
    for region, want in run.get("regions", {}).items():
        if region not in got:
            diffs.append(f"{label}: region {region!r} did not execute "
                         f"(regions: {', '.join(got)})")
            continue
        for key, expected in want.items():
            if key not in FIELDS:
                raise PentsimError(f"{toml_path}: [{region}] {key} is not one of {FIELDS}")
            actual = getattr(got[region], key)
            if abs(actual - expected) > _TOLERANCE.get(key, 0):
                shown = f"{actual:.3f}" if isinstance(actual, float) else str(actual)
                diffs.append(f"{label}: {region}: {key} expected {expected}, got {shown}")
    return diffs


def assert_expectations(path: str | Path) -> None:
    """For pytest: fail with the readable differences, if there are any."""
    diffs = check(path)
    assert not diffs, "\n".join(diffs)
