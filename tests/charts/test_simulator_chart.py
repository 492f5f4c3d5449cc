"""`pentsim chart simulator` on a tiny workload: the CSV's shape and the PNG, not timings."""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import pytest

from pentsim import load
from pentsim.charts import simulator as sim
from pentsim.masm.errors import PentsimError
from pentsim.timing import RULES

ROOT = Path(__file__).resolve().parents[2]
COLUMNS = ["config", "model", "disabled", "workload", "instructions", "clocks", "full_clocks",
           "error_pct", "run_s", "trace_s", "model_s", "seconds", "us_per_instr", "pareto"]


@pytest.fixture(scope="module")
def chart(tmp_path_factory):
    out = tmp_path_factory.mktemp("chart")
    tiny = [sim.Workload("zbuf_part1", load(ROOT / "asm/article/zbuf_part1.asm"), "zbuf_part1")]
    png, csv_path = sim.chart_simulator(out, tiny, repeat=1)
    with csv_path.open() as f:
        rows = list(csv.reader(f))
    return png, csv_path, rows


def test_writes_png_and_csv(chart):
    png, csv_path, _ = chart
    assert png.name == "simulator_chart.png" and png.stat().st_size > 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert csv_path.name == "simulator_chart.csv"


def test_csv_has_one_row_per_config_and_workload(chart):
    _, _, rows = chart
    header, body = rows[0], [dict(zip(rows[0], r)) for r in rows[1:]]
    assert header == COLUMNS
    configs = ["functional", "count", "pairing", "full", "full memo"] + \
        [f"full --no {r}" for r in RULES]
    for workload in ("zbuf_part1", "(all)"):
        assert [r["config"] for r in body if r["workload"] == workload] == configs
    assert len(body) == 2 * len(configs)


def test_csv_values_are_consistent(chart):
    _, _, rows = chart
    body = [dict(zip(rows[0], r)) for r in rows[1:]]
    by = {(r["config"], r["workload"]): r for r in body}
    functional = by[("functional", "zbuf_part1")]
    assert functional["error_pct"] == "n/a" and functional["clocks"] == ""
    assert functional["model"] == "" and float(functional["run_s"]) > 0
    assert by[("full", "(all)")]["error_pct"] == "0"
    assert by[("full memo", "(all)")]["error_pct"] == "0"  # memoized: the same clocks
    for r in body:
        assert int(r["instructions"]) == int(by[("full", r["workload"])]["instructions"]) > 0
        if r["config"] != "functional":
            clocks, full = int(r["clocks"]), int(r["full_clocks"])
            assert float(r["error_pct"]) == pytest.approx(100 * abs(clocks - full) / full,
                                                         rel=1e-5)  # 6 digits
            assert float(r["seconds"]) == pytest.approx(float(r["trace_s"]) +
                                                         float(r["model_s"]))
        assert r["pareto"] in (("0", "1") if r["workload"] == "(all)" else ("",))
    # count charges one clock per instruction
    assert by[("count", "zbuf_part1")]["clocks"] == by[("count", "zbuf_part1")]["instructions"]
    # the fastest configuration is always on the front
    totals = [r for r in body if r["workload"] == "(all)"]
    assert min(totals, key=lambda r: float(r["us_per_instr"]))["pareto"] == "1"


def test_pareto_front_keeps_only_undominated_points():
    def point(name: str, us: float, err: float | None) -> sim.Measurement:
        m = sim.Measurement(sim.Config(name, None if err is None else "full"), sim.ALL, 1, 1)
        m.run_s, m.trace_s, m.model_s, m.error_pct = us * 1e-6, 0.0, us * 1e-6, err
        return m

    points = [point("fast", 1, None), point("mid", 2, 40.0), point("worse", 3, 50.0),
              point("exact", 5, 0.0), point("slow exact", 6, 0.0)]
    assert [p.config.name for p in sim.pareto_front(points)] == ["fast", "mid", "exact"]


def test_command_registers_chart_simulator_and_room_for_more(tmp_path):
    parser = argparse.ArgumentParser(prog="pentsim")
    commands = parser.add_subparsers(dest="command", required=True)
    charts = sim.add_parser(commands, lambda c: c.add_parser("methods"))
    assert isinstance(charts, argparse._SubParsersAction)
    args = parser.parse_args(["chart", "simulator", "--out", str(tmp_path), "--repeat", "2"])
    assert args.handler is sim._simulator_command and args.repeat == 2
    assert parser.parse_args(["chart", "methods"]).chart == "methods"
    with pytest.raises(SystemExit):
        parser.parse_args(["chart"])


def test_user_mistakes_are_pentsim_errors(tmp_path):
    tiny = [sim.Workload("zbuf_part1", load(ROOT / "asm/article/zbuf_part1.asm"), "zbuf_part1")]
    with pytest.raises(PentsimError, match="--repeat"):
        sim.measure(tiny, repeat=0)
    with pytest.raises(PentsimError, match="at least one workload"):
        sim.measure([])
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(PentsimError, match="cannot create"):
        sim.chart_simulator(blocker / "sub", tiny, repeat=1)


def test_sample_points_extrapolate_from_every_kth_scanline():
    # Identical scanlines: any rate extrapolates exactly; K = 1 is the measurement itself.
    costs = [sim.ScanlineCost(100, 50, 1e-3)] * 8
    points = sim.sample_points(costs, [1, 2, 4])
    assert [round(p.error_pct, 9) for p in points] == [0.0, 0.0, 0.0]


def test_texture_pass_workloads_draw_their_scanline():
    # Each pass writes its 220 pixels into the screen buffer the workload maps first.
    for w in sim.texture_workloads():
        machine = sim._machine(w, trace=False)
        assert machine.call(w.entry, args=w.args).steps > 10_000
        pixels = machine.read("screen", 2 * 220)
        assert any(pixels), w.name
