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

import statistics
from pathlib import Path
from typing import NamedTuple

from pentsim.latency import instlat
from pentsim.timing.classes import _TRIG_BASE, _TRIG_BIG, _TRIG_REDUCED
from pentsim.timing.operands import TRIG_BIG, TRIG_REDUCED, ZERO, trig_note

ROOT = Path(__file__).resolve().parents[1]
MEASURED = ROOT / "docs/data/GenuineIntel000052C_P54C_InstLatX86.txt"
FADD = 3  # the FADD's latency [A00 §28.2]


class TrigLine(NamedTuple):
    measured: instlat.Measured
    note: int  # the argument's class (timing/operands.py)
    fadd: bool  # timed with the FADD that restores the argument

    @property
    def clocks(self) -> float:
        """The function's own clocks: L, less the FADD's."""
        return self.measured.latency - (FADD if self.fadd else 0)


def trig_lines(path: Path = MEASURED) -> list[TrigLine]:
    """The non-zero FSIN/FCOS lines, read as `pentsim latency` reads them."""
    out = []
    for m in instlat.read(path):
        match = instlat.TRIG_LINE.match(" ".join(m.name.split()))
        if match is None or m.latency is None:
            continue
        note = trig_note(instlat.trig_argument(match[2]))
        if note != ZERO:
            out.append(TrigLine(m, note, bool(match[3])))
    return out


def fit(lines: list[TrigLine]) -> tuple[float, float]:
    """(REDUCED, BIG): the medians over the lines of each kind."""
    reduced = statistics.median(x.clocks - _TRIG_BASE for x in lines if x.note == TRIG_REDUCED)
    big = statistics.median(x.clocks - _TRIG_BASE - (reduced if x.note & TRIG_REDUCED else 0)
                            for x in lines if x.note & TRIG_BIG)
    return reduced, big


def predict(x: TrigLine, reduced: float, big: float) -> float:
    """L of the line's benchmark under the rule with these two constants."""
    return _TRIG_BASE + (reduced if x.note & TRIG_REDUCED else 0) + \
        (big if x.note & TRIG_BIG else 0) + (FADD if x.fadd else 0)


def main() -> int:
    lines = trig_lines()
    reduced, big = fit(lines)
    print(f"{len(lines)} non-zero FSIN/FCOS lines; base {_TRIG_BASE} (A00 §28.2)")
    print(f"medians: REDUCED {reduced:g} (classes.py: {_TRIG_REDUCED}), "
          f"BIG {big:g} (classes.py: {_TRIG_BIG})")
    held = 0
    for i, x in enumerate(lines):
        r, b = fit(lines[:i] + lines[i + 1:])
        p = predict(x, round(r), round(b))
        m = x.measured
        ok = instlat.within(p, m.latency) and instlat.within(p, m.throughput)
        held += ok
        print(f"  {m.index:4}  {m.name:32} L {m.latency:6.2f}  left out: {p:3.0f} "
              f"(REDUCED {r:g}, BIG {b:g})  {'yes' if ok else 'NO'}")
    print(f"left out, within 0.1 clock or 5 %: {held} of {len(lines)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
