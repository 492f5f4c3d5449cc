"""Derive the FSIN/FCOS argument rule from the measured P54C lines, and check it by leaving
each line out.

The rule (docs/timing-rules.md, finding 17; the constants in pentsim/timing/classes.py):
Agner's 65 clocks [A00 §28.2], plus REDUCED when |x| > pi/4 (x = k pi/2 + r), plus BIG
when |r| >= 1/4; a zero argument is its own class. This tool reads the non-zero lines of
docs/data/'s P54C table (600-622), takes each line's clocks for the function (L, less the
FADD's 3 on "+ FADD" lines), classes each argument as `pentsim latency` builds it, and
prints the two medians: REDUCED over the reduced lines with a small r, BIG over the lines
with a large r (the reduced ones net of REDUCED). Then, for each line, it fits the two
medians without that line and says whether the line's L and T would still be within 5 %,
so the share says how the rule does on a line it was not read from.

    python3 -m tools.fit_trig
"""

from __future__ import annotations

import re
import statistics
from pathlib import Path

from pentsim.latency import instlat
from pentsim.timing.classes import _TRIG_BASE, _TRIG_BIG, _TRIG_REDUCED
from pentsim.timing.operands import TRIG_BIG, TRIG_REDUCED, ZERO, trig_note

ROOT = Path(__file__).resolve().parents[1]
MEASURED = ROOT / "docs/data/GenuineIntel000052C_P54C_InstLatX86.txt"
FADD = 3  # the FADD's latency [A00 §28.2]
_NAME = re.compile(r"F(SIN|COS)80 \((.*?)\)\s*(\+\s*FADD)?")


def trig_lines(path: Path = MEASURED) -> list[tuple[instlat.Measured, int, float]]:
    """(line, note of its argument, clocks of the function) for each non-zero line."""
    out = []
    for m in instlat.read(path):
        match = _NAME.fullmatch(m.name.strip())
        if match is None or m.latency is None:
            continue
        note = trig_note(instlat.trig_argument(match[2]))
        if note != ZERO:
            out.append((m, note, m.latency - (FADD if match[3] else 0)))
    return out


def fit(lines: list[tuple[instlat.Measured, int, float]]) -> tuple[float, float]:
    """(REDUCED, BIG): the medians over the lines of each kind."""
    reduced = statistics.median(c - _TRIG_BASE for _, n, c in lines if n == TRIG_REDUCED)
    big = statistics.median(c - _TRIG_BASE - (reduced if n & TRIG_REDUCED else 0)
                            for _, n, c in lines if n & TRIG_BIG)
    return reduced, big


def predict(m: instlat.Measured, note: int, reduced: float, big: float) -> float:
    fadd = FADD if "FADD" in m.name else 0
    return _TRIG_BASE + (reduced if note & TRIG_REDUCED else 0) + \
        (big if note & TRIG_BIG else 0) + fadd


def main() -> int:
    lines = trig_lines()
    reduced, big = fit(lines)
    print(f"{len(lines)} non-zero FSIN/FCOS lines; base {_TRIG_BASE} (A00 §28.2)")
    print(f"medians: REDUCED {reduced:g} (classes.py: {_TRIG_REDUCED}), "
          f"BIG {big:g} (classes.py: {_TRIG_BIG})")
    held = 0
    for i, (m, note, _) in enumerate(lines):
        r, b = fit(lines[:i] + lines[i + 1:])
        p = predict(m, note, round(r), round(b))
        ok = instlat.within(p, m.latency) and instlat.within(p, m.throughput)
        held += ok
        print(f"  {m.index:4}  {m.name:32} L {m.latency:6.2f}  left out: {p:3.0f} "
              f"(REDUCED {r:g}, BIG {b:g})  {'yes' if ok else 'NO'}")
    print(f"left out, within 0.1 clock or 5 %: {held} of {len(lines)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
