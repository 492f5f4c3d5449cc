"""`pentsim chart simulator`: what each level of timing detail costs and what it gets right.

pentsim separates the functional run from the timing models (DESIGN.md), so a user can pay
for only the detail a question needs. This chart puts a number on that choice: for each
simulator configuration, the wall-clock time per simulated instruction (x) against its
cycle error relative to the full P55C model (y, |clocks - full| / full, in %). The
configurations are the functional run alone (no Trace, no clocks: its error is undefined
and it is drawn at 100%, as the legend says), `count`, `pairing`, `full`, and `full` with
each timing rule switched off in turn.

Measurement, in one process and side by side: per workload, the functional run is timed
on its own machine; a second machine records the Trace once (timed: a timed configuration
pays for it); then every model runs over that same Trace (timed). Each number is the
fastest of `repeat` rounds, with the garbage collector off while timing. Set-up that is
paid once per call, not per instruction, is not counted: compiling the listing into a
Machine and building a model (about 1 ms for `full`). The CSV the chart is drawn from
is written beside it, one row per configuration and workload plus an `(all)` row per
configuration: `seconds` is what the chart plots (the functional run's time; Trace +
model for the others), `model_s` the model's share alone.

Workloads are (name, program, entry, args, memory) tuples. `full memo` is the full model
memoized (`pentsim.timing.memo`: the same clocks; these single cold calls replay less
than a render's scanlines do). With `samples` the chart also draws scanline sampling
(`--sample K`, `pentsim.render.sampling`) and scanlines chosen for an asked error
(`--error E`, `pentsim.render.accuracy`) on a 64x64 marble, each point at its measured
error against every scanline timed.
"""

from __future__ import annotations

import argparse
import csv
import gc
import struct
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from pentsim import load
from pentsim.exec.machine import BUFFER_BASE, Machine
from pentsim.listings import asm_root
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program
from pentsim.timing import RULES, Options, make_model

ALL = "(all)"
ERRORS = (1.0, 0.3, 0.1, 0.03)  # the --error points (%) of the chart
FUNCTIONAL = "functional"
FUNCTIONAL_ERROR = 100.0  # where the functional run is drawn: it computes no clocks
CSV_COLUMNS = ("config", "model", "disabled", "workload", "instructions", "clocks",
               "full_clocks", "error_pct", "run_s", "trace_s", "model_s", "seconds",
               "us_per_instr", "pareto")


class Workload(NamedTuple):
    """One call to time: `program`'s `entry` with cdecl `args`, after writing `memory`,
    with `buffers` (name, bytes) mapped first, in order, from `BUFFER_BASE` page by page
    (so an argument can point into the first one at BUFFER_BASE)."""

    name: str
    program: Program
    entry: str | None = None
    args: tuple[int, ...] = ()
    memory: Mapping[str, bytes] = {}
    buffers: tuple[tuple[str, int], ...] = ()


def _dword(value: int) -> bytes:
    return struct.pack("<I", value & 0xFFFFFFFF)


def article_workloads(root: Path | None = None) -> list[Workload]:
    """The article's runnable listings (and the perspective set-up) with inputs large enough
    for the model's time to dominate: 256-pixel scanline, 64 groups, 64 iterations."""
    asm = root / "asm" if root is not None else asm_root()
    article, kernels = asm / "article", asm / "kernels"
    rng = np.random.default_rng(1998)
    colors = rng.integers(0, 1 << 16, 260, dtype=np.uint16).tobytes()
    zbuf = rng.integers(-(1 << 15), 1 << 15, 260, dtype=np.int16).tobytes()
    return [
        Workload("zbuf_scanline (256 px)", load(article / "zbuf_scanline.asm"), "zbuf_scanline",
                 memory={"n_pixels": _dword(256), "z_start": _dword(0x00100000),
                         "dz": _dword(0x00000100), "colors": colors, "zbuf": zbuf}),
        Workload("zbuf_scanline (255 px, x0=1)", load(article / "zbuf_scanline.asm"),
                 "zbuf_scanline", memory={"n_pixels": _dword(255), "x0": _dword(1),
                                          "colors": colors, "zbuf": zbuf}),
        Workload("zbuf_part2 (64 groups)", load(article / "zbuf_part2.asm"), "zbuf_part2",
                 memory={"n_groups": _dword(64), "colors": colors[:512]}),
        Workload("zbuf_part1", load(article / "zbuf_part1.asm"), "zbuf_part1"),
        Workload("zbuf_part34 (3 px)", load(article / "zbuf_part34.asm"), "zbuf_part34"),
        Workload("fast_ftol_call", load(article / "fast_ftol_call.asm"), "fast_ftol_call"),
        Workload("perspective_setup (64 iter)", load(kernels / "perspective_setup.asm"),
                 "perspective_setup", memory={"n_iter": _dword(64)}),
    ]


def texture_workloads() -> list[Workload]:
    """The texture passes of Listings 1-2 on one 220-pixel scanline, 3 octaves, 565 tables,
    the screen row a harness buffer (the first, at BUFFER_BASE)."""
    from pentsim.kernels import registry
    from pentsim.kernels.harness import load_passes
    from pentsim.kernels.tables import tables

    program = load_passes()
    table_bytes = tables("565").images(program)
    fixed = lambda texels: round(texels * (1 << 22)) & 0xFFFFFFFF  # noqa: E731 - 10.22
    common = (fixed(-1.5), fixed(0.6), fixed(1 / 80), fixed(1 / 320), 220, BUFFER_BASE, 3)
    screen = (("screen", 2 * 256),)
    out = []
    for texture, variant in (("wood", "sqrt"), ("wood", "linear"), ("marble", "")):
        row = registry.texture(texture)
        entry, chosen = row.pass_entry(perspective=False), row.variant(variant)
        name = " ".join(filter(None, (entry, chosen.name)))
        out.append(Workload(f"{name} (220 px, 3 oct)", program, entry,
                            (*common, *chosen.pass_args), table_bytes, screen))
    return out


@dataclass(frozen=True)
class Config:
    """A simulator configuration: a timing model (None: the functional run alone), the
    rules switched off, and whether the full model is memoized (`pentsim.timing.memo`:
    the same clocks, faster)."""

    name: str
    model: str | None
    disabled: frozenset[str] = frozenset()
    memo: bool = False


def configurations(rules: Sequence[str] = tuple(RULES)) -> list[Config]:
    return ([Config(FUNCTIONAL, None), Config("count", "count"), Config("pairing", "pairing"),
             Config("full", "full"), Config("full memo", "full", memo=True)] +
            [Config(f"full --no {r}", "full", frozenset({r})) for r in rules])


@dataclass
class Measurement:
    """One configuration on one workload (or on all of them, workload = ALL)."""

    config: Config
    workload: str
    instructions: int
    full_clocks: int
    clocks: int | None = None  # None for the functional run
    run_s: float | None = None  # functional run
    trace_s: float | None = None  # recording the Trace (timed configurations)
    model_s: float | None = None
    error_pct: float | None = None  # None for the functional run
    pareto: bool = False

    @property
    def seconds(self) -> float:
        return self.run_s if self.config.model is None else \
            (self.trace_s or 0.0) + (self.model_s or 0.0)

    @property
    def us_per_instr(self) -> float:
        return 1e6 * self.seconds / self.instructions if self.instructions else 0.0

    @property
    def plotted_error(self) -> float:
        return FUNCTIONAL_ERROR if self.error_pct is None else self.error_pct


def _timed(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> tuple[float, Any]:
    start = time.perf_counter()
    result = fn(*args, **kwargs)
    return time.perf_counter() - start, result


def _machine(w: Workload, trace: bool) -> Machine:
    machine = Machine(w.program, trace=trace)
    for name, size in w.buffers:
        machine.add_buffer(name, size)
    for where, data in w.memory.items():
        machine.write(where, data)
    return machine


@dataclass
class _Best:
    """The fastest time seen for each key over the rounds, and the clocks of each model."""

    times: dict[tuple, float] = field(default_factory=dict)
    clocks: dict[tuple, int] = field(default_factory=dict)
    steps: dict[str, int] = field(default_factory=dict)

    def keep(self, key: tuple, seconds: float) -> None:
        self.times[key] = min(seconds, self.times.get(key, float("inf")))


def _round(workloads: Sequence[Workload], configs: Sequence[Config], best: _Best) -> None:
    for w in workloads:
        seconds, _ = _timed(_machine(w, trace=False).call, w.entry, args=w.args)
        best.keep((w.name, FUNCTIONAL), seconds)
        seconds, result = _timed(_machine(w, trace=True).call, w.entry, args=w.args)
        best.keep((w.name, "trace"), seconds)
        best.steps[w.name] = result.steps
        for c in configs:
            if c.model is None:
                continue
            model = make_model(c.model, w.program, Options(disabled=c.disabled, memo=c.memo))
            seconds, timeline = _timed(model.run, result.trace)
            best.keep((w.name, c.name), seconds)
            best.clocks[(w.name, c.name)] = timeline.clocks


def measure(workloads: Sequence[Workload], configs: Sequence[Config] | None = None,
            repeat: int = 3) -> list[Measurement]:
    """Time every configuration on every workload; rows per workload, then ALL rows."""
    if not workloads:
        raise PentsimError("the simulator chart needs at least one workload")
    if repeat < 1:
        raise PentsimError(f"--repeat wants a positive count, not {repeat}")
    configs = list(configs or configurations())
    if not any(c.name == "full" for c in configs):
        configs.append(Config("full", "full"))  # the reference every error is measured from
    best = _Best()
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeat):
            _round(workloads, configs, best)
    finally:
        if enabled:
            gc.enable()
    rows = [_row(c, w.name, best) for c in configs for w in workloads]
    totals = [_total(c, [r for r in rows if r.config == c]) for c in configs]
    on_front = {id(r) for r in pareto_front(totals)}
    for r in totals:
        r.pareto = id(r) in on_front
    return rows + totals


def _row(c: Config, name: str, best: _Best) -> Measurement:
    full = best.clocks[(name, "full")]
    m = Measurement(c, name, best.steps[name], full)
    if c.model is None:
        m.run_s = best.times[(name, FUNCTIONAL)]
        return m
    m.clocks = best.clocks[(name, c.name)]
    m.trace_s, m.model_s = best.times[(name, "trace")], best.times[(name, c.name)]
    m.error_pct = 100.0 * abs(m.clocks - full) / full if full else 0.0
    return m


def _total(c: Config, rows: Sequence[Measurement]) -> Measurement:
    """All workloads together: summed times and instructions; error = sum |c - full| / sum
    full, so a workload that is over cannot cancel one that is under."""
    full = sum(r.full_clocks for r in rows)
    m = Measurement(c, ALL, sum(r.instructions for r in rows), full)
    if c.model is None:
        m.run_s = sum(r.run_s or 0.0 for r in rows)
        return m
    m.clocks = sum(r.clocks or 0 for r in rows)
    m.trace_s = sum(r.trace_s or 0.0 for r in rows)
    m.model_s = sum(r.model_s or 0.0 for r in rows)
    m.error_pct = 100.0 * sum(abs((r.clocks or 0) - r.full_clocks) for r in rows) / full \
        if full else 0.0
    return m


def pareto_front(points: Sequence[Measurement]) -> list[Measurement]:
    """The points no other point beats on both time and error (the functional run at its
    drawn error), fastest first."""
    front: list[Measurement] = []
    for p in sorted(points, key=lambda p: (p.us_per_instr, p.plotted_error)):
        if not front or p.plotted_error < front[-1].plotted_error:
            front.append(p)
    return front


# ---- the --sample hook ----------------------------------------------------------------------
class ScanlineCost(NamedTuple):
    """One scanline of a long render, timed by the full model: what `--sample K` samples."""

    clocks: int
    instructions: int
    seconds: float


def sample_points(per_scanline: Sequence[ScanlineCost],
                  rates: Sequence[int]) -> list[Measurement]:
    """For each rate K, the time of timing every K-th scanline and the error of the clocks
    extrapolated from them against timing every scanline, as points the simulator chart
    draws beside the others (`pentsim render --sample K` is the command that samples)."""
    from pentsim.render import sampling  # sampling imports this module

    return sampling.points_from_costs(per_scanline, rates)


# ---- output -----------------------------------------------------------------------------------
def _cell(value: float | int | None, digits: int = 9) -> str:
    if value is None:
        return ""
    return str(value) if isinstance(value, int) else f"{value:.{digits}g}"


def write_csv(rows: Sequence[Measurement], path: Path) -> None:
    with path.open("w", newline="") as f:
        out = csv.writer(f)
        out.writerow(CSV_COLUMNS)
        for r in rows:
            out.writerow([r.config.name, r.config.model or "", " ".join(sorted(r.config.disabled)),
                          r.workload, r.instructions, _cell(r.clocks), r.full_clocks,
                          "n/a" if r.error_pct is None else _cell(r.error_pct, 6),
                          _cell(r.run_s), _cell(r.trace_s), _cell(r.model_s), _cell(r.seconds),
                          _cell(r.us_per_instr, 6), int(r.pareto) if r.workload == ALL else ""])


def draw(rows: Sequence[Measurement], path: Path,
         extra: Sequence[Measurement] = (), extra_label: str = "",
         more: Sequence[tuple[Sequence[Measurement], str]] = ()) -> None:
    """The chart: one point per configuration (its ALL row), the Pareto front joined; beside
    it, the error each rule's ablation causes (the purple points, labelled). `extra` is for
    further points, such as `sample_points`."""
    from pentsim.charts import pyplot

    plt = pyplot()
    from matplotlib.ticker import FuncFormatter

    totals = [r for r in rows if r.workload == ALL]
    fig, (ax, bars) = plt.subplots(1, 2, figsize=(15, 7), width_ratios=(1.6, 1))
    _draw_points(ax, totals)
    if extra:
        ax.plot([r.us_per_instr for r in extra], [r.plotted_error for r in extra], "o-",
                label=extra_label or "sampled")
    for points, label in more:  # further series, each joined
        ax.plot([r.us_per_instr for r in points], [r.plotted_error for r in points], "s-",
                label=label)
    names = {r.workload for r in rows} - {ALL}
    instructions = totals[0].instructions if totals else 0
    ax.set(xscale="log", xlabel="wall-clock time per simulated instruction (µs; timed "
           "configurations include recording the Trace)",
           ylabel="cycle error vs the full P55C model (%, symlog)",
           title=f"pentsim configurations: speed against cycle accuracy\n({instructions:,} "
                 f"instructions over {len(names)} workloads, one process)")
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_ylim(0, 300)
    plain = FuncFormatter(lambda value, _: f"{value:g}")
    ax.xaxis.set_major_formatter(plain)
    ax.xaxis.set_minor_formatter(plain)
    ax.tick_params(axis="x", which="minor", labelsize=7)
    ax.grid(alpha=0.3, which="both")
    same = [r.us_per_instr for r in totals if r.config.model == "full" and r.error_pct == 0]
    if len(same) > 1:  # configurations doing the same work: their spread is the noise
        ax.annotate(f"timing noise: the {len(same)} full configurations with 0% error do the "
                    f"same work\nand take {min(same):.2f}-{max(same):.2f} µs per instruction",
                    (0.02, 0.03), xycoords="axes fraction", fontsize=8)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
    _draw_ablations(bars, totals)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


_STYLES = {FUNCTIONAL: ("D", "#7f7f7f", f"functional run only (no clocks: error n/a, drawn "
                                        f"at {FUNCTIONAL_ERROR:.0f}%)"),
           "count": ("s", "#1f77b4", "count model (1 clock per instruction)"),
           "pairing": ("^", "#2ca02c", "pairing model (pairing rules only)"),
           "full": ("*", "#d62728", "full P55C model (the reference: 0%)"),
           "full memo": ("P", "#ff7f0e", "full model, memoized (the same clocks)")}
_ABLATION = "#9467bd"


def _draw_points(ax, totals: Sequence[Measurement]) -> None:
    ablations = [r for r in totals if r.config.name not in _STYLES]
    ax.scatter([r.us_per_instr for r in ablations], [r.plotted_error for r in ablations],
               marker="o", s=22, color=_ABLATION, alpha=0.7,
               label="full with one rule off (each; see the right panel)")
    for r in totals:
        if r.config.name in _STYLES:
            marker, color, label = _STYLES[r.config.name]
            ax.scatter([r.us_per_instr], [r.plotted_error], marker=marker, s=90, color=color,
                       label=label, zorder=3)
    front = pareto_front(totals)
    ax.plot([r.us_per_instr for r in front], [r.plotted_error for r in front], color="k",
            lw=1, ls="--", drawstyle="steps-post", zorder=2,
            label=f"Pareto front ({len(front)} configurations; names in the CSV)")


def _draw_ablations(ax, totals: Sequence[Measurement]) -> None:
    ablations = sorted((r for r in totals if r.config.disabled), key=lambda r: r.plotted_error)
    y = np.arange(len(ablations))
    ax.barh(y, [r.plotted_error for r in ablations], color=_ABLATION, alpha=0.8)
    ax.set_yticks(y, [", ".join(sorted(r.config.disabled)) for r in ablations], fontsize=7)
    for k, r in enumerate(ablations):
        ax.text(r.plotted_error, k, f" {r.plotted_error:.3g}%  {r.us_per_instr:.2f} µs",
                va="center", fontsize=6.5)
    top = max((r.plotted_error for r in ablations), default=1.0)
    ax.set(xlim=(0, 1.35 * top or 1), xlabel="cycle error vs full (%)",
           title="full with one rule switched off")
    ax.grid(alpha=0.3, axis="x")


def chart_simulator(out: Path, workloads: Sequence[Workload] | None = None,
                    configs: Sequence[Config] | None = None,
                    repeat: int = 3, samples: bool = False) -> tuple[Path, Path]:
    """Measure, write simulator_chart.csv and draw simulator_chart.png in `out`; with
    `samples`, also the scanline-sampling points of a 64x64 marble render (time per
    instruction and error of `pentsim render --sample K` for K = 1, 2, 4, 8, 16, and of
    `--error E` for each E in ERRORS)."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise PentsimError(f"cannot create the output directory {out}: {e.strerror}") from None
    rows = measure(workloads if workloads is not None else
                   article_workloads() + texture_workloads(), configs, repeat)
    extra: list[Measurement] = []
    chosen: list[Measurement] = []
    if samples:
        from pentsim.kernels.scene import Scene
        from pentsim.render import accuracy, sampling  # sampling imports this module

        scene = Scene("marble", 64, 64)
        extra = sampling.chart_points(sampling.sample_sweep(scene, (1, 2, 4, 8, 16)),
                                      "marble 64x64")
        chosen = accuracy.chart_points(scene, ERRORS, "marble 64x64")
    csv_path, png_path = out / "simulator_chart.csv", out / "simulator_chart.png"
    try:
        write_csv(rows + extra + chosen, csv_path)
        draw(rows, png_path, extra=extra,
             extra_label="full, 1 in K scanlines timed (marble 64x64, K = 1-16)",
             more=[(chosen, "full, --error E: scanlines chosen for E (marble 64x64, E = "
                            + ", ".join(f"{e:g}%" for e in ERRORS) + ")")] if chosen else ())
    except OSError as e:
        raise PentsimError(f"cannot write in {out}: {e.strerror}") from None
    return png_path, csv_path


# ---- the command ------------------------------------------------------------------------------
def _simulator_command(args: argparse.Namespace) -> int:
    png, csv_path = chart_simulator(Path(args.out), repeat=args.repeat, samples=True)
    print(f"wrote {png}")
    print(f"wrote {csv_path} (the data the chart is drawn from)")
    return 0


def add_simulator_parser(charts: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `simulator` under `pentsim chart`."""
    p = charts.add_parser(
        "simulator", help="wall time per instruction against cycle error, per configuration",
        description="Time every simulator configuration (functional run, count, pairing, "
                    "full, and full with each timing rule off) on the article's listings "
                    "in one process, and chart wall-clock time per simulated instruction "
                    "against cycle error relative to the full P55C model, with the Pareto "
                    "front marked. Writes simulator_chart.png and the CSV it is drawn from.")
    p.add_argument("--out", default="docs", metavar="DIR",
                   help="directory for simulator_chart.png and .csv (default docs/)")
    p.add_argument("--repeat", type=int, default=5, metavar="R",
                   help="rounds to time; each number is the fastest (default 5)")
    p.set_defaults(handler=_simulator_command)
    return p


def add_parser(subparsers: argparse._SubParsersAction,
               *more: Callable[[argparse._SubParsersAction], object]
               ) -> argparse._SubParsersAction:
    """Register `pentsim chart` with its `simulator` subcommand, and any further chart
    subcommands (`more`: functions that add a parser to the chart subcommands, as
    `add_simulator_parser` does). Returns the chart subcommands, so one can also be added
    afterwards."""
    chart = subparsers.add_parser(
        "chart", help="draw a chart (PNG plus the CSV it is drawn from)",
        description="Draw a chart from runs on the simulator, with the CSV it is drawn from.")
    charts = chart.add_subparsers(dest="chart", metavar="CHART", required=True)
    add_simulator_parser(charts)
    for register in more:
        register(charts)
    return charts


__all__ = ["ALL", "CSV_COLUMNS", "Config", "Measurement", "ScanlineCost", "Workload",
           "add_parser", "add_simulator_parser", "article_workloads", "chart_simulator",
           "configurations", "draw", "measure", "pareto_front", "sample_points", "write_csv"]
