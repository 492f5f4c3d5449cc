"""`--sample K`: timing every K-th scanline of a render and extrapolating.

The expected values are derived here: the estimator's algebra on hand-made scanline costs,
K = 1 being the measurement itself, and a bound on the error that follows from the
estimator's form (a weighted mean of sampled rows' clocks per instruction cannot leave the
range of the rows' own). The timed renders are small (a 32x64 marble is about 190,000
instructions; timing it five ways takes about 2 s).
"""

from __future__ import annotations

import argparse
import io
from fractions import Fraction

import numpy as np
import pytest

from pentsim.charts.simulator import ScanlineCost
from pentsim.kernels.harness import load_passes
from pentsim.kernels.scene import Scene
from pentsim.masm.errors import PentsimError
from pentsim.reference import textures
from pentsim.render import sampling

RATES = (1, 2, 4, 8, 16)


@pytest.fixture(scope="module")
def marble() -> sampling.TimedKernelMachine:
    """A 32x64 marble (64 scanlines: 4 to 64 sampled rows for K = 16 .. 1), timed at every
    rate of RATES in one render."""
    scene = Scene("marble", 32, 64)
    machine = sampling.TimedKernelMachine(scene.fmt, load_passes(), RATES, check=True)
    result, _ = machine.render(scene)
    machine.pixels = result.pixels  # type: ignore[attr-defined]
    return machine


def test_timing_does_not_change_the_image(marble):
    exact, _ = textures.render(Scene("marble", 32, 64))
    assert np.array_equal(marble.pixels, exact)
    assert [r.y for r in marble.rows] == list(range(64))
    assert all(r.pixels == 32 for r in marble.rows)


def test_k1_is_the_measurement(marble):
    # Rate 1 times every scanline in order with one model: the estimate is c0 plus
    # (sum of the other rows' clocks / their instructions) * their instructions, computed
    # exactly, i.e. the sum itself.
    e1 = marble.estimates()[0]
    assert e1.k == 1 and e1.timed_rows == 64
    assert e1.clocks == e1.measured == sum(r.clocks[1] for r in marble.rows)
    assert e1.error == 0


def test_sampled_rows_cost_what_they_cost_when_every_row_is_timed(marble):
    # With the other rows' accesses replayed into its data cache, a rate-K model reaches
    # each sampled row with the D-cache the every-scanline model has there; only branch
    # history (the BTB saw fewer rows) may differ: a few clocks, under 1% of a row.
    for k in RATES[1:]:
        for row in marble.rows[::k]:
            assert abs(row.clocks[k] - row.clocks[1]) <= 0.01 * row.clocks[1], (k, row.y)
    assert marble.rows[0].clocks[16] == marble.rows[0].clocks[1]  # both start cold


def test_error_stays_within_the_rows_spread_and_shrinks_with_k(marble):
    # The estimate is c0 + r_s * I, with I the instructions of rows 1.. and r_s the clocks
    # per instruction of the sampled rows among them: a weighted mean of their rates r_y.
    # The measurement is c0 + r * I with r the same mean over all rows 1.. . So had the
    # sampled rows their every-scanline clocks, |estimate - measured| <= I * max|r_y - r|.
    rows = marble.rows
    rest = rows[1:]
    total_instr = sum(r.instructions for r in rest)
    r_all = Fraction(sum(r.clocks[1] for r in rest), total_instr)
    spread = max(abs(Fraction(r.clocks[1], r.instructions) - r_all) for r in rest)
    estimates = {e.k: e for e in marble.estimates()}
    measured = estimates[1].measured
    for k, e in estimates.items():
        ideal = sampling.extrapolate(rows, k, lambda r: r.clocks[1])
        assert abs(ideal - measured) <= spread * total_instr
        # and the sampled rows' own clocks move it by little (previous test): < 0.5%
        assert abs(e.clocks - ideal) <= 0.005 * measured
    # more sampled rows, smaller error: K = 2, 4, 8 (8 or more rows each) all beat K = 16
    assert max(abs(estimates[k].error) for k in (2, 4, 8)) < abs(estimates[16].error)
    assert estimates[16].timed_rows == 4 and estimates[8].timed_rows == 8


def test_a_rates_model_times_fewer_instructions_as_k_grows(marble):
    # Rate K times rows 0, K, 2K, ... of the 64: 64, 32, 16, 8 and 4 rows of 32 pixels.
    estimates = marble.estimates()
    assert [e.timed_rows for e in estimates] == [64, 32, 16, 8, 4]
    timed = [e.timed_instructions for e in estimates]
    assert timed == sorted(timed, reverse=True) and timed[0] == estimates[0].instructions


# ---- the estimator on hand-made costs ---------------------------------------------------
def test_extrapolation_algebra():
    # Rows (clocks, instructions): (100, 10) cold, then (50, 10), (70, 10), (60, 10).
    # K = 1: 100 + 50 + 70 + 60 = 280. K = 2 samples rows 0 and 2: 100 + 70/10 * 30 = 310,
    # +10.714%. K = 4 samples only row 0: its rate 100/10 for the 30 others: 400.
    costs = [ScanlineCost(100, 10, 1.0), ScanlineCost(50, 10, 1.0), ScanlineCost(70, 10, 1.0),
             ScanlineCost(60, 10, 1.0)]
    points = sampling.points_from_costs(costs, [1, 2, 4])
    assert [p.clocks for p in points] == [280, 310, 400]
    assert [p.full_clocks for p in points] == [280] * 3
    assert points[0].error_pct == 0
    assert points[1].error_pct == pytest.approx(100 * 30 / 280)
    assert [p.trace_s for p in points] == [4.0, 2.0, 1.0]  # the timed rows' seconds
    with pytest.raises(PentsimError, match="whole numbers >= 1"):
        sampling.points_from_costs(costs, [0])


def test_chart_points(marble):
    points = sampling.chart_points(marble.estimates(), "marble 32x64")
    assert [p.config.name for p in points] == [f"full, 1 in {k} scanlines" for k in RATES]
    assert points[0].error_pct == 0
    for p, e in zip(points, marble.estimates()):
        assert p.error_pct == pytest.approx(100 * abs(e.error))
        assert p.us_per_instr > 0 and p.instructions == e.instructions
    assert sampling.error_points(marble.estimates())[0] == (1, 0.0)


# ---- the command-line surface -------------------------------------------------------------
def _args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    sampling.add_report_options(parser)
    return parser.parse_args(argv)


def _report(argv: list[str], scene: Scene) -> str:
    machine = sampling.report_machine(_args(argv), scene, load_passes())
    assert machine is not None
    machine.render(scene)
    out = io.StringIO()
    sampling.report_render(machine, out)
    return out.getvalue()


def test_no_report_no_model():
    assert sampling.report_machine(_args([]), Scene("wood", 8, 8)) is None


def test_printed_estimate_and_its_error():
    text = _report(["--sample", "2"], Scene("wood", 16, 8))
    assert "1 in 2 scanlines timed (4 of 8;" in text
    assert "estimate: " in text and " per pixel (128 pixels)" in text
    assert "measured: " in text and "error of the estimate: " in text
    estimate = int(text.split("estimate: ")[1].split(" clocks")[0].replace(",", ""))
    measured = int(text.split("measured: ")[1].split(" clocks")[0].replace(",", ""))
    error = float(text.split("error of the estimate: ")[1].split("%")[0])
    assert error == pytest.approx(100 * (estimate - measured) / measured, abs=5e-4)


def test_report_alone_times_every_scanline():
    text = _report(["--report"], Scene("marble", 8, 4))
    assert "measured: " in text and "every scanline timed" in text
    assert "estimate" not in text


def test_sample_at_or_above_the_height_warns():
    text = _report(["--sample", "4"], Scene("wood", 8, 4))
    assert "warning: K = 4 is not below the 4 scanlines" in text


def test_error_is_measured_automatically_only_for_small_renders():
    side = int(sampling.AUTO_CHECK_PIXELS ** 0.5)
    small = sampling.report_machine(_args(["--sample", "4"]), Scene("wood", side, side))
    large = sampling.report_machine(_args(["--sample", "4"]), Scene("wood", side + 1, side))
    forced = sampling.report_machine(_args(["--sample", "4", "--check-sample"]),
                                     Scene("wood", side + 1, side))
    assert small.check and not large.check and forced.check
    assert large.rates == [4] and forced.rates == [1, 4]


def test_unmeasured_estimate_says_how_to_measure_it():
    scene = Scene("wood", 8, 6)
    machine = sampling.TimedKernelMachine(scene.fmt, load_passes(), (3,))
    machine.render(scene)
    text = sampling.report_text(machine)
    assert "estimate: " in text and "error: not measured (not asked for)" in text
    assert "--check-sample" in text


@pytest.mark.parametrize("value", ["0", "-1", "two", "1.5", "5000"])
def test_bad_sample_is_a_user_error(value):
    with pytest.raises(PentsimError, match="--sample"):
        sampling.report_machine(_args(["--sample", value]), Scene("wood", 8, 8))


def test_pentsim_render_sample_prints_the_estimate_and_its_error(tmp_path, capsys):
    from pentsim import cli

    try:
        status = cli.main(["render", "wood", "--size", "16x8", "--sample", "2",
                           "--out", str(tmp_path / "w.png")])
    except SystemExit as e:  # argparse: unrecognised arguments
        status = e.code
    text = capsys.readouterr().out
    assert status == 0
    assert "estimate: " in text and "error of the estimate: " in text
