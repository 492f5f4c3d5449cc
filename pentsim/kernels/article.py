"""The article's published clock tables, as data: what pentsim's kernels are compared with.

"Real-Time Procedural Texturing Techniques Using MMX" (Barad, Atkins, Gerlitz, Goehring;
Gamasutra, 1 May 1998) closes with two tables measured on a Pentium with MMX technology
(P55C) "through Intel's VTune profiler utility", and says how: "all measurements of a
procedure start when first called and until (and including) the ret". The copy this
project was built from withheld them, so that pentsim's timing model would be built from
the documented rules and not fitted to them; they were released with issue 12 as a
target for the *code*, not for the model (nothing in pentsim.timing reads this module).

Table 1: routines called outside the rasterisation loop, the clocks "to calculate four
pixel values" ("because these routines are called far less than others, memory stalls
occur more often"). Table 2: routines inside the loop, clocks per pixel as a function of
the scanline length, SIMD_Octave with one octave.
"""

from __future__ import annotations

from dataclasses import dataclass

TABLE2_LENGTHS = (4, 10, 20, 40, 60, 80, 100, 140, 180, 220)


@dataclass(frozen=True)
class Table2Row:
    """One routine of Table 2: its pairing and CPI (one figure each), and clocks per pixel
    at each of TABLE2_LENGTHS."""

    routine: str
    pairing_pct: float
    cpi: float
    per_pixel: tuple[float, ...]

    def at(self, length: int) -> float:
        return self.per_pixel[TABLE2_LENGTHS.index(length)]


TABLE2 = {r.routine: r for r in (
    Table2Row("SIMD_Octave", 68.80, 0.72,
              (39.50, 30.30, 32.10, 31.18, 31.04, 30.71, 30.62, 30.51, 30.46, 30.42)),
    Table2Row("SIMD_Wood_Linear", 65.35, 0.72,
              (17.00, 14.20, 10.80, 10.03, 9.77, 9.64, 9.56, 9.47, 9.42, 9.39)),
    Table2Row("SIMD_Wood_Sqrt", 61.82, 0.74,
              (21.25, 19.10, 14.85, 14.05, 13.78, 13.65, 13.57, 13.48, 13.43, 13.40)),
    Table2Row("SIMD_Marble", 64.63, 0.74,
              (11.25, 9.10, 6.85, 6.30, 6.12, 6.03, 5.97, 5.91, 5.87, 5.85)),
)}


@dataclass(frozen=True)
class Table1Row:
    """One code segment of Table 1: pairing, CPI and clocks for four pixels."""

    code: str
    pairing_pct: float
    cpi: float
    clocks: int

    @property
    def instructions(self) -> float:
        """The instruction count the figures imply (clocks / CPI)."""
        return self.clocks / self.cpi


TABLE1 = {r.code: r for r in (
    Table1Row("Perspective correct code", 84.21, 0.83, 48),
    Table1Row("Z-buffering integration, part I", 50.00, 2.0, 22),
    Table1Row("Z-buffering integration, part II", 92.86, 1.21, 34),
    Table1Row("Z-buffering integration, part IV", 80.0, 2.90, 29),
)}
