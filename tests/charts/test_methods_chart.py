"""`pentsim chart methods` on a tiny image: the CSV's shape, the PNG, and what the methods
imply about the points (never the model's clock counts themselves).

The size is 48x4: small enough to run in seconds, wide enough that perspective errors are
not swamped by the even-pixel averaging every perspective method shares (the view spans
4.4 texels whatever the width, so a narrow image steps further per pixel)."""

from __future__ import annotations

import argparse
import csv

import pytest

from pentsim.charts import methods as mc
from pentsim.charts import simulator as sim
from pentsim.masm.errors import PentsimError

SIZE = (48, 4)
COLUMNS = ["variant", "family", "method", "texture", "wood", "octaves", "perspective", "width",
           "height", "timed_row", "units", "clocks", "clocks_per_unit", "unit", "psnr_db",
           "max_error", "max_error_r", "max_error_g", "max_error_b", "mean_abs_error",
           "psnr_8oct_db", "max_error_8oct", "twin_mismatches", "pareto_psnr",
           "pareto_max_error"]


@pytest.fixture(scope="module")
def chart(tmp_path_factory):
    out = tmp_path_factory.mktemp("methods")
    png, csv_path, points = mc.chart_methods(out, SIZE)
    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    return png, csv_path, points, rows


def test_writes_png_and_csv(chart):
    png, csv_path, _, _ = chart
    assert png.name == "methods_chart.png" and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert csv_path.name == "methods_chart.csv"
    assert csv_path.read_text().splitlines()[0].split(",") == COLUMNS


def test_one_row_per_variant(chart):
    _, _, _, rows = chart
    names = [v.name for v in mc.variants()]
    assert [r["variant"] for r in rows] == names and len(set(names)) == len(names)
    families = {r["family"] for r in rows}
    assert families == {"marble", "wood sqrt", "wood linear", mc.PERSPECTIVE_FAMILY,
                        mc.FTOL_FAMILY}
    for family in ("marble", "wood sqrt", "wood linear"):
        assert sorted(int(r["octaves"]) for r in rows
                      if r["family"] == family and r["method"] == "average") == [1, 2, 3, 4, 5]
    for family in ("marble", "wood sqrt"):
        assert sum(r["method"] == "every" for r in rows if r["family"] == family) == 5
    for family in ("marble", "wood sqrt", "wood linear"):
        assert sum(r["method"] == "first" for r in rows if r["family"] == family) == 5
    assert {r["method"] for r in rows if r["family"] == mc.PERSPECTIVE_FAMILY} == \
        {"affine", "resetup8", "resetup16", "resetup32", "quadratic", "divide"}


def test_every_image_is_its_twins(chart):
    _, _, _, rows = chart
    assert all(r["twin_mismatches"] == "0" for r in rows)


def test_values_are_consistent(chart):
    _, _, _, rows = chart
    for r in rows:
        assert int(r["clocks"]) > 0 and int(r["units"]) > 0
        assert float(r["clocks_per_unit"]) == pytest.approx(int(r["clocks"]) / int(r["units"]),
                                                            rel=1e-5)
        if r["family"] != mc.FTOL_FAMILY:
            assert r["unit"] == "pixel" and int(r["units"]) == SIZE[0]
            assert int(r["max_error"]) == max(int(r[f"max_error_{c}"]) for c in "rgb")
        else:
            assert r["unit"] == "conversion" and r["psnr_db"] == ""


def _by(rows, family):
    return [r for r in rows if r["family"] == family]


def test_exact_division_is_the_most_accurate_and_the_dearest_perspective(chart):
    """Dividing per pixel gives the exact coordinates of the pixels the pass computes, and
    costs an FDIV each; the others approximate them from per-span set-up."""
    _, _, _, rows = chart
    persp = {r["method"]: r for r in _by(rows, mc.PERSPECTIVE_FAMILY)}
    divide = persp.pop("divide")
    assert all(float(divide["psnr_db"]) > float(r["psnr_db"]) for r in persp.values())
    assert all(float(divide["clocks_per_unit"]) > float(r["clocks_per_unit"])
               for r in persp.values())
    # more frequent exact re-set-up: the error can only shrink, the calls only add up
    steps = [persp[m] for m in ("resetup32", "resetup16", "resetup8")]
    assert [float(r["psnr_db"]) for r in steps] == sorted(float(r["psnr_db"]) for r in steps)
    assert float(persp["resetup8"]["clocks_per_unit"]) > \
        float(persp["resetup16"]["clocks_per_unit"]) > float(persp["affine"]["clocks_per_unit"])


def test_more_octaves_never_cost_fewer_clocks(chart):
    _, _, _, rows = chart
    for family in ("marble", "wood sqrt", "wood linear"):
        for method in ("average", "first", "every"):
            series = sorted((int(r["octaves"]), float(r["clocks_per_unit"]))
                             for r in _by(rows, family) if r["method"] == method)
            clocks = [c for _, c in series]
            assert clocks == sorted(clocks), (family, method, clocks)


def test_every_pixel_costs_more_than_averaging(chart):
    """Computing the even pixels runs the noise block twice as often, on top of the rest."""
    _, _, _, rows = chart
    for family in ("marble", "wood sqrt"):
        cost = {(r["method"], r["octaves"]): float(r["clocks_per_unit"])
                for r in _by(rows, family)}
        for n in "12345":
            assert cost[("every", n)] > cost[("average", n)]


def test_the_first_kernels_draw_the_same_images_at_more_clocks(chart):
    """The kernels as first written compute the same pixels (so the same errors) as the
    tuned ones; the tuning is what the clocks differ by (asm/kernels/first/ has no software
    pipelining, word tables with 66h-prefixed lookups and MOVZX: more clocks per pixel)."""
    _, _, points, rows = chart
    for family in ("marble", "wood sqrt", "wood linear"):
        got = {(r["method"], r["octaves"]): r for r in _by(rows, family)}
        for n in "12345":
            tuned, first = got[("average", n)], got[("first", n)]
            assert tuned["psnr_db"] == first["psnr_db"]
            assert tuned["max_error"] == first["max_error"]
            assert float(first["clocks_per_unit"]) > float(tuned["clocks_per_unit"])
    images = {(p.variant.family, p.variant.method, p.variant.octaves): p.image for p in points}
    for (family, method, n), image in images.items():
        if method == "first":
            assert (image == images[(family, "average", n)]).all()


def test_fast_ftol_rounds_and_is_cheaper_than_the_c_cast(chart):
    """fast_ftol rounds to nearest (error at most 0.5); C truncates (error below 1, and
    above 0.5 somewhere); c_ftol runs fast_ftol's FLD/FISTP plus two FLDCWs and more."""
    _, _, _, rows = chart
    fast, c = (next(r for r in _by(rows, mc.FTOL_FAMILY) if r["method"] == m)
               for m in ("fast_ftol", "c_ftol"))
    assert float(fast["max_error"]) == 0.5 and 0.5 < float(c["max_error"]) < 1
    assert float(fast["mean_abs_error"]) < float(c["mean_abs_error"])
    assert float(fast["clocks_per_unit"]) < float(c["clocks_per_unit"])


def test_pareto_fronts(chart):
    """Per family: the cheapest variant is on both fronts, and no front point is beaten on
    both clocks and error by another variant of its family."""
    _, _, points, _ = chart
    for family in {p.variant.family for p in points}:
        members = [p for p in points if p.variant.family == family]
        cheapest = min(members, key=lambda p: (p.per_unit, p.worst))
        assert cheapest.pareto_max_error
        for p in members:
            if p.pareto_max_error:
                assert not any(q.per_unit <= p.per_unit and q.worst < p.worst for q in members)
            if p.pareto_psnr:
                assert not any(q.per_unit <= p.per_unit and q.psnr > p.psnr for q in members)
        if family != mc.FTOL_FAMILY:
            assert cheapest.pareto_psnr or any(
                q.per_unit == cheapest.per_unit and q.pareto_psnr for q in members)


def _chart_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="pentsim")
    sim.add_parser(parser.add_subparsers(dest="command"), mc.add_methods_parser)
    return parser


def test_the_command_registers_under_chart():
    args = _chart_parser().parse_args(["chart", "methods", "--size", "16x2", "--out", "x"])
    assert args.handler.__name__ == "_methods_command" and args.size == "16x2"


@pytest.mark.parametrize("size", ["tiny", "2x2", "4096x4", "16x"])
def test_a_bad_size_is_a_user_error(tmp_path, size):
    args = _chart_parser().parse_args(["chart", "methods", "--size", size,
                                       "--out", str(tmp_path)])
    with pytest.raises(PentsimError, match="--size"):
        args.handler(args)
