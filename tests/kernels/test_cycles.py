"""The clocks-per-pixel table (pentsim.kernels.cycles, tools/clocks_per_pixel.py): what the
way it is measured implies, never a clock count copied from the model.

* A measurement is a first call through its RET: it agrees with `pentsim.timing.time_call`,
  the library's own first-call timing, on a fresh machine.
* Per-pixel cost falls with the scanline length: every routine and pass has a fixed cost
  (entry, set-up, cold misses of code and tables) that longer scanlines share out.
* The additive rule holds where it should: with warm caches, one more octave in a pass
  costs what one more octave costs in SIMD_Octave alone, to within the clocks that can
  differ at the octave's boundaries (see `test_one_more_octave_costs_the_same_in_the_pass`).
  Measured cold, the rule charges every octave the cold misses that only the first octave
  of a pass pays, so the rule's excess grows with the octave count.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from pentsim.kernels import cycles
from pentsim.kernels.tables import tables
from pentsim.timing import time_call
from tools import clocks_per_pixel

LENGTHS = (4, 20, 100)
OCTAVES = (1, 3, 5)


@pytest.fixture(scope="module")
def bench() -> cycles.ClockBench:
    return cycles.ClockBench()


@pytest.fixture(scope="module")
def table(bench) -> cycles.ClocksTable:
    return cycles.clocks_table(LENGTHS, OCTAVES, bench=bench)


def test_a_measurement_is_a_first_call_through_ret(bench):
    """The bench's cold measurement of a pass is time_call's first call on a fresh Machine:
    the same instructions and clocks (the bench reuses one functional machine, which must
    not change what is timed)."""
    for texture, variant in (("wood", "sqrt"), ("marble", "")):
        m = bench.pass_(texture, variant, 20, 2)
        memory = {name: data.tobytes()
                  for name, data in tables("565").images(bench.program).items()}
        args = bench.pass_args(texture, variant, 20, 2)
        args[5] = 0x00F00000 - 0x10000 + 0x100  # a screen row inside the stack region
        timeline, call = time_call(bench.program, cycles.pass_entry(texture), memory=memory,
                                   args=args)
        assert (m.clocks, m.instructions) == (timeline.clocks, call.steps)
        last = timeline.issues[-1]
        assert last.instr.mnemonic == "ret" and timeline.end >= last.clock + last.duration


def test_the_table_has_every_routine_and_pass(table):
    assert list(table.routines) == ["SIMD_Octave (1 octave)", *cycles.TEXTURE_ROUTINES]
    labels = [cycles.pass_label(t, v) for t, v in cycles.PASS_KINDS]
    assert list(table.passes) == [(label, n) for label in labels for n in OCTAVES]
    for rows in [*table.routines.values(), *([r.measured for r in rr]
                                             for rr in table.passes.values())]:
        assert [r.length for r in rows] == list(LENGTHS)
        for r in rows:
            assert 0 < r.paired <= r.instructions and r.clocks > 0
            assert r.cpi == pytest.approx(r.clocks / r.instructions)
            assert r.per_pixel == pytest.approx(r.clocks / r.length)


def test_per_pixel_cost_falls_with_scanline_length(table):
    series = {**table.routines, **{k: [r.measured for r in v] for k, v in table.passes.items()}}
    for name, rows in series.items():
        per_pixel = [r.per_pixel for r in rows]
        assert all(a > b for a, b in zip(per_pixel, per_pixel[1:])), (name, per_pixel)
        clocks = [r.clocks for r in rows]  # but a longer scanline never costs fewer clocks
        assert all(a < b for a, b in zip(clocks, clocks[1:])), (name, clocks)


def test_the_rule_is_octave_times_octaves_plus_texture(table):
    for (_label, n), rows in table.passes.items():
        for k, r in enumerate(rows):
            octave = table.routines["SIMD_Octave (1 octave)"][k]
            texture = table.routines[r.texture.name][k]
            assert r.octave == octave and r.texture == texture
            assert r.rule_clocks == n * octave.clocks + texture.clocks
            assert r.difference == r.measured.clocks - r.rule_clocks


def test_cold_the_rule_overcounts_more_with_each_octave(table):
    """Measured cold, the rule charges each octave a first call's cache and BTB misses,
    which inside the pass only its first octave pays; so measured - rule falls with the
    octave count, at every length."""
    for label in {label for label, _ in table.passes}:
        for k, length in enumerate(LENGTHS):
            diffs = [table.passes[(label, n)][k].difference for n in OCTAVES]
            assert all(a > b for a, b in zip(diffs, diffs[1:])), (label, length, diffs)


BOUNDARY_SLACK = 16


@pytest.mark.parametrize("texture, variant", [("marble", ""), ("wood", "sqrt")])
@pytest.mark.parametrize("length", [20, 100])
def test_one_more_octave_costs_the_same_in_the_pass(bench, texture, variant, length):
    """Warm, pass(N) - pass(N-1) = SIMD_Octave(N) - SIMD_Octave(N-1): the extra octave runs
    the same instructions on the same data, with every line cached, inside the pass as
    alone. What can differ is only at the octave's two ends, once per octave and not per
    pixel: whether its first and last instructions pair with their neighbours (the pass's
    code around the call differs from SIMD_Octave's own epilogue), and the state of the
    write buffers and of the loop branch's history when it starts. A mispredict costs at
    most 5 clocks and each lost pairing 1, so the slack is 16 clocks whatever the length
    (the octaves here cost about 600 to 3000)."""
    octave = [bench.octave(length, n, warm=True).clocks for n in range(1, 6)]
    passes = [bench.pass_(texture, variant, length, n, warm=True).clocks for n in range(1, 6)]
    for n in range(1, 5):
        in_pass, alone = passes[n] - passes[n - 1], octave[n] - octave[n - 1]
        assert abs(in_pass - alone) <= BOUNDARY_SLACK, (n + 1, in_pass, alone)


def test_format_and_csv_show_every_measurement(table):
    text = cycles.format_table(table)
    for name in [*table.routines, *(f"{label}, {n} octave" for label, n in table.passes)]:
        assert name in text
    assert "rule: 3 x octave + SIMD_Marble" in text and "measured - rule" in text
    rows = [line.split(",") for line in cycles.table_csv(table).splitlines()]
    assert tuple(rows[0]) == cycles.CSV_COLUMNS
    assert len(rows) - 1 == len(LENGTHS) * (len(table.routines) + len(table.passes))
    body = [dict(zip(rows[0], r)) for r in rows[1:]]
    for r in body:
        if r["rule_clocks"]:
            assert int(r["rule_difference"]) == int(r["clocks"]) - int(r["rule_clocks"])


def test_the_tool_prints_the_table(capsys, tmp_path):
    out = tmp_path / "table.csv"
    assert clocks_per_pixel.main(["--lengths", "4", "--csv", str(out)]) == 0
    text = capsys.readouterr().out
    assert "SIMD_Octave (1 octave)" in text and "marblePassMMX, 5 octaves" in text
    assert out.read_text().startswith(",".join(cycles.CSV_COLUMNS))


@pytest.mark.parametrize("lengths", ["abc", "0", "4,2000", ""])
def test_the_tool_reports_user_mistakes(capsys, lengths):
    assert clocks_per_pixel.main(["--lengths", lengths]) == 2
    err = capsys.readouterr().err
    assert "error" in err and "Traceback" not in err


def test_scanline_stays_in_the_sqrt_woods_exact_domain():
    s = cycles.SCANLINE
    p = np.arange(224)
    u = (np.int64(s.u) - 2**32 * (s.u >= 2**31) + p * s.du) / 2**22
    v = (np.int64(s.v) + p * s.dv) / 2**22
    assert (u * u + v * v).max() < 8


def test_the_comparison_puts_the_article_beside_both_kernel_sets(bench):
    """Each routine's block holds the article's published figure for every length (typed
    here from the article's Table 2, not read from pentsim.kernels.article), our cold and
    warm measurements for each kernel set, and their ratio to the article's."""
    published = {"SIMD_Octave": (39.50, 31.18), "SIMD_Wood_Linear": (17.00, 10.03),
                 "SIMD_Wood_Sqrt": (21.25, 14.05), "SIMD_Marble": (11.25, 6.30)}
    cmp = cycles.article_comparison((4, 40), benches={"tuned": bench})
    assert set(cmp.kernels) == {"tuned", "first"}
    text = cycles.format_comparison(cmp)
    for routine, figures in published.items():
        start = next(m.start() for m in re.finditer(rf"^{routine}\b.*, L =", text, re.M))
        block = text[start:].split("\n\n")[0]
        assert " ".join(f"{f:.2f}" for f in figures) in " ".join(block.split())
        for name in cmp.kernels:
            for warm in (False, True):
                rows = cmp.row(routine, name, warm)
                ours = [f"{r.per_pixel:.2f}" for r in rows]
                ratios = [f"{r.per_pixel / f:.2f}" for r, f in zip(rows, figures)]
                lines = block.splitlines()
                k = next(i for i, line in enumerate(lines)
                         if line.split()[:2] == [f"{name},", "warm" if warm else "cold"])
                assert lines[k].split()[2:] == ours and lines[k + 1].split()[1:] == ratios


def test_the_article_tables_hold_what_was_published():
    from pentsim.kernels import article

    assert article.TABLE2_LENGTHS == cycles.LENGTHS == (4, 10, 20, 40, 60, 80, 100, 140, 180,
                                                        220)
    assert set(article.TABLE2) == set(cycles.COMPARED)
    assert all(len(r.per_pixel) == len(cycles.LENGTHS) for r in article.TABLE2.values())
    assert article.TABLE2["SIMD_Marble"].at(220) == 5.85
    part2 = article.TABLE1["Z-buffering integration, part II"]
    assert (part2.pairing_pct, part2.cpi, part2.clocks) == (92.86, 1.21, 34)
    assert round(part2.instructions) == 28  # 34 clocks at CPI 1.21


def test_a_first_call_pays_the_misses_a_warm_one_does_not(bench):
    """At L = 4 the whole difference between a first and a second call is the cold caches
    and the empty BTB: the warm call has no miss clocks, the cold one both kinds, and
    nothing else differs by more than the branch mispredicts (at most a few per call)."""
    for routine in cycles.COMPARED:
        cold, warm = ((bench.octave(4, 1, w) if routine == cycles.OCTAVE
                       else bench.texture(routine, 4, w)) for w in (False, True))
        assert warm.stalled("I-cache miss", "D-cache miss") == 0
        assert cold.stalled("I-cache miss") > 0 and cold.stalled("D-cache miss") > 0
        rest = cold.clocks - warm.clocks - cold.stalled("I-cache miss", "D-cache miss")
        assert abs(rest) <= 20, (routine, rest)
        assert (cold.instructions, cold.paired) == (warm.instructions, warm.paired)
