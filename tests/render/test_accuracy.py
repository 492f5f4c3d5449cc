"""`--error E`: timing the scanlines an asked accuracy needs, and saying how far off it is.

Expected values come from outside the code under test: the estimator's algebra on
hand-made scanline costs (a stratified ratio estimate, its variance by the textbook
formula, Student's t from a statistics table), and for real renders the clocks of timing
every scanline in order (the measurement the estimate claims to be within its bound of).
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import pytest

from pentsim.cli import main
from pentsim.kernels.scene import Scene
from pentsim.masm.errors import PentsimError
from pentsim.render import accuracy


def _estimate(scene: Scene, target: float) -> accuracy.AccuracyEstimate:
    counter = accuracy.CountingBatchKernelMachine(scene.fmt)
    counter.render(scene)
    result = accuracy.time_to_error(scene, target, counter.row_instructions)
    accuracy.check(scene, result)
    return result


@pytest.mark.parametrize("scene", [Scene("marble", 48, 40),
                                   Scene("wood", 64, 32, zbuffer=True, perspective=True),
                                   Scene("fbm", 40, 36, octaves=2, zbuffer=True)],
                         ids=["marble", "wood-z-persp", "fbm-z"])
def test_the_stated_bound_holds_against_every_scanline_timed(scene):
    result = _estimate(scene, 0.01)
    assert result.relative_bound <= 0.01
    assert abs(result.clocks - result.measured) <= result.bound
    assert result.timed_rows < scene.height  # it did not need them all
    assert result.traced_rows <= 2 * result.timed_rows


def test_a_tiny_error_times_every_scanline_and_is_the_measurement():
    # Asked for 1e-9, every stratum ends up timed whole: no error is left to bound, and
    # the sum is that of every scanline (each timed after its upper neighbour, in order).
    result = _estimate(Scene("marble", 16, 12), 1e-9)
    assert result.timed_rows == 12 and result.bound == 0
    assert result.clocks == result.measured


# ---- the estimator on hand-made costs ---------------------------------------------------
def test_stratified_ratio_estimate_and_bound():
    # Two strata. A: rows 1-4 with 10 instructions each, rows 1 and 3 timed at 20 and 24
    # clocks: ratio 44/20 = 2.2, total 2.2 * 40 = 88; residuals 20 - 22 = -2 and 24 - 22 =
    # 2, s^2 = 8, variance 4^2 (1 - 2/4) 8 / 2 = 32. B: rows 5-6 with 5 instructions, both
    # timed (15, 16): exactly 31, no variance. First row 50 clocks. Estimate 50 + 88 + 31
    # = 169; df = 1 (only A is sampled): t = 63.657, bound 63.657 * sqrt(32).
    counts = {0: 10, 1: 10, 2: 10, 3: 10, 4: 10, 5: 5, 6: 5}
    a = accuracy.Stratum([1, 2, 3, 4], 40, {1: 20, 3: 24})
    b = accuracy.Stratum([5, 6], 10, {5: 15, 6: 16})
    assert a.ratio(counts) == Fraction(11, 5)
    assert a.variance(counts) == pytest.approx(32)
    assert b.variance(counts) == 0
    clocks, bound = accuracy.estimate([a, b], counts, 50)
    assert clocks == 169
    assert bound == pytest.approx(63.657 * math.sqrt(32))


def test_strata_beat_a_stride_that_aliases_with_the_scanlines_kinds():
    # A Z-buffered frame in miniature: scanlines of two kinds, a long visible span (1000
    # instructions at 1.2 clocks each) and a short one (200 at 3.0: the pass's fixed
    # cost dominates), the short kind every 4th scanline. Every scanline's clocks are
    # known, so the estimators' errors are exact. Total: 16 x 600 + 48 x 1200 = 67,200.
    # Rows 1-63 run 15 x 200 + 48 x 1000 = 51,000 instructions. A stride of 4 sees one
    # kind only, whose clocks per instruction then stand for both: from offsets 1-3,
    # 600 + 1.2 x 51,000 = 61,800 (-8%); from offset 4, 600 + 3 x 51,000 = 153,600
    # (+129%). Strata by instructions hold one kind each, so two timed scanlines per
    # stratum give the total exactly.
    counts = {y: 200 if y % 4 == 0 else 1000 for y in range(64)}
    clocks = {y: 600 if y % 4 == 0 else 1200 for y in range(64)}
    total = sum(clocks.values())
    assert total == 67_200
    for offset, want in ((1, 61_800), (2, 61_800), (3, 61_800), (4, 153_600)):
        rows = list(range(offset, 64, 4))
        rate = Fraction(sum(clocks[y] for y in rows), sum(counts[y] for y in rows))
        assert clocks[0] + rate * sum(counts[y] for y in range(1, 64)) == want
    strata = accuracy.strata_of(counts, 64)
    for s in strata:
        s.timed = {y: clocks[y] for y in s.rows[:2]}
    assert accuracy.estimate(strata, counts, clocks[0]) == (total, 0.0)


def test_students_t_from_the_table():
    assert accuracy.t_quantile(1) == 63.657
    assert accuracy.t_quantile(10) == 3.169
    assert accuracy.t_quantile(11) == 3.169  # between entries: the wider
    assert accuracy.t_quantile(1000) == 2.576
    assert accuracy.t_quantile(0) == math.inf


def test_strata_group_scanlines_by_their_instructions():
    counts = {y: (100 if y % 3 else 200) for y in range(25)}
    strata = accuracy.strata_of(counts, 25)
    assert sorted(y for s in strata for y in s.rows) == list(range(1, 25))
    for s in strata:  # no stratum mixes the two costs but where the groups meet
        assert s.rows == sorted(s.rows)
        assert s.instructions == sum(counts[y] for y in s.rows)
    assert len({counts[y] for y in strata[0].rows}) == 1
    assert len({counts[y] for y in strata[-1].rows}) == 1


@pytest.mark.parametrize("text,value", [("1%", 0.01), ("0.5%", 0.005), ("0.02", 0.02)])
def test_parse_error(text, value):
    assert accuracy.parse_error(text) == pytest.approx(value)


@pytest.mark.parametrize("text", ["0", "0%", "abc", "100%", "-1%", "1.5"])
def test_a_bad_error_is_a_user_error(text):
    with pytest.raises(PentsimError, match="--error"):
        accuracy.parse_error(text)


def test_both_engines_count_the_same_pass_instructions():
    scene = Scene("wood", 40, 6, zbuffer=True, perspective=True)
    scalar, batched = accuracy.CountingKernelMachine(), accuracy.CountingBatchKernelMachine()
    scalar.render(scene)
    batched.render(scene)
    assert scalar.row_instructions == batched.row_instructions
    assert sorted(scalar.row_instructions) == list(range(6))


def test_chart_points_one_per_error():
    points = accuracy.chart_points(Scene("marble", 16, 12), (5.0, 1e-7), "marble 16x12")
    assert [p.config.name for p in points] == ["full, --error 5%", "full, --error 1e-07%"]
    assert points[1].error_pct == 0  # that error needs every scanline: timed in order
    assert all(p.seconds > 0 and p.instructions == points[0].instructions for p in points)


# ---- the command ----------------------------------------------------------------------------
def test_pentsim_render_error_prints_the_estimate_its_bound_and_its_check(tmp_path, capsys):
    out = tmp_path / "m.png"
    assert main(["render", "marble", "--size", "32x24", "--octaves", "2", "--report",
                 "--error", "2%", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "chosen for ±2% (99% confidence)" in text
    assert "error bound ±" in text and "within the bound" in text
    assert "time: timing" in text


def test_report_no_memo_prints_the_same_report(capsys):
    path = str(Path(__file__).resolve().parents[2] / "asm/article/zbuf_part2.asm")
    outputs = []
    for extra in ([], ["--no-memo"]):
        assert main(["report", path, "--warm", "--json", *extra]) == 0
        outputs.append(capsys.readouterr().out)
    assert outputs[0] == outputs[1]


def test_sample_and_error_together_are_a_user_error(tmp_path, capsys):
    assert main(["render", "marble", "--size", "8x8", "--sample", "2", "--error", "1%",
                 "--out", str(tmp_path / "m.png")]) == 2
    assert "give one" in capsys.readouterr().err
