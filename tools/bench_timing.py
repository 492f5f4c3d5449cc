"""Timing-model throughput: Trace steps timed per second, for each model, side by side.

One process, one set of Traces per workload (recorded once, untimed), then each model
times them in order, a fresh model per round (cold caches, BTB and memo), as a render
times its scanlines: `count`, `pairing`, `full` without memoization (`Options(memo=False)`)
and `full` memoized (the default; `pentsim.timing.memo`). The memoized model's rows are
built when something reads them, so it is timed twice: for the clocks alone (what a
sampled render asks) and with every row built (what a report prints). Its hit rate is the
share of steps replayed from the memo. Every memoized Timeline is checked against the
unmemoized one, row by row. The garbage collector is off while timing.

Workloads: the article's Z-buffer scanline (256 pixels), section #2 over 64 groups, a long
MMX loop, and the texture passes (woodPassMMX sqrt and linear, marblePassMMX) over 16
consecutive scanlines of 220 pixels with 3 octaves. Times are the process's CPU time
(`--wall`: the wall clock), the fastest of R rounds, which go round robin over every
workload and model so that each one's rounds spread over the whole run. Targets: the full
model 300,000 instructions per second; memoized, 1,500,000 on the texture passes and 5x the
unmemoized model in the same run.

    python -m tools.bench_timing [--repeat R] [--rows N]
"""

from __future__ import annotations

import argparse
import gc
import struct
import time
from pathlib import Path

from pentsim.charts.simulator import _machine, texture_workloads
from pentsim.exec import Machine
from pentsim.masm import assemble, assemble_text
from pentsim.timing import Options, make_model
from tools.bench_exec import MMX_LOOP

ROOT = Path(__file__).resolve().parents[1]
# CPU seconds of this process: on a machine shared with other work, wall time also counts
# the time the process waited for a core (--wall measures that instead)
CLOCK = time.process_time
TARGET = 300_000
MEMO_TARGET, MEMO_SPEEDUP = 1_500_000, 5.0
ROW_V_STEP = (1 << 22) // 40  # 10.22: the next scanline is 1/40 texel further in v
CONFIGS = (("count", "count", Options()), ("pairing", "pairing", Options()),
           ("full", "full", Options(memo=False)), ("full memo", "full", Options()),
           ("+ rows", "full", Options()))


def _trace(program, entry: str, memory: dict):
    machine = Machine(program, trace=True)
    for name, data in memory.items():
        machine.write(name, data)
    return machine.call(entry).trace


def workloads(rows: int):
    """(name, traces, is a texture pass) per workload."""
    scanline = assemble(ROOT / "asm/article/zbuf_scanline.asm")
    yield "zbuf_scanline (256 px)", [_trace(scanline, "zbuf_scanline", {
        "n_pixels": struct.pack("<I", 256), "colors": bytes(range(256)) * 2})], False
    part2 = assemble(ROOT / "asm/article/zbuf_part2.asm")
    yield "zbuf_part2 (64 groups)", [_trace(part2, "zbuf_part2",
                                            {"n_groups": struct.pack("<I", 64)})], False
    loop = assemble_text(MMX_LOOP, "mmx_loop.asm")
    yield "MMX loop (20,000 iterations)", [_trace(loop, "mmx_loop", {
        "iterations": struct.pack("<I", 20_000)})], False
    for w in texture_workloads():
        machine = _machine(w, trace=True)
        traces = []
        for y in range(rows):
            args = list(w.args)
            args[1] = (args[1] + y * ROW_V_STEP) & 0xFFFFFFFF
            traces.append(machine.call(w.entry, args=tuple(args)).trace)
        yield f"{w.name.split(' (')[0]} ({rows} rows of 220 px, 3 oct)", traces, True


def _time(config: tuple, traces: list) -> tuple[float, list, object]:
    """One round: a fresh model timing `traces` in order (seconds, Timelines, model)."""
    label, model_name, options = config
    model = make_model(model_name, traces[0].program, options)
    gc.disable()
    try:
        start = CLOCK()
        timelines = [model.run(t) for t in traces]
        if label == "+ rows":
            for timeline in timelines:
                timeline.records  # noqa: B018 - builds the rows
        seconds = CLOCK() - start
    finally:
        gc.enable()
    return seconds, timelines, model


def _rounds(loads: list, repeat: int) -> tuple[dict, dict]:
    """The fastest of `repeat` rounds per (workload, model) and, from the first round,
    what each model's Timelines say: (clocks, memo hit rate or None, whether its rows are
    the unmemoized full model's, None for the simpler models). The rounds go round robin
    over every workload and model, so that each one's rounds spread over the whole run: on
    a shared machine a busy few seconds would otherwise slow every round of whatever was
    timing then."""
    best: dict[tuple[int, str], float] = {}
    facts: dict[tuple[int, str], tuple] = {}
    for r in range(repeat):
        for w, (_, traces, _) in enumerate(loads):
            reference = None
            for config in CONFIGS:
                key = (w, config[0])
                seconds, timelines, model = _time(config, traces)
                best[key] = min(best.get(key, seconds), seconds)
                if r:
                    continue
                memo = getattr(model, "stats", None)  # the memoized models'
                same = None
                if config[1] == "full":  # the memoized rows against the unmemoized ones
                    rows = [(t.records, t.end) for t in timelines]
                    reference = reference or rows
                    same = rows == reference
                facts[key] = (sum(t.clocks for t in timelines),
                              memo.hit_rate if memo is not None else None, same)
    return best, facts


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="take the best of R rounds")
    parser.add_argument("--rows", type=int, default=16, help="scanlines per texture pass")
    parser.add_argument("--wall", action="store_true",
                        help="time with the wall clock instead of the process's CPU time")
    args = parser.parse_args()
    global CLOCK
    if args.wall:
        CLOCK = time.perf_counter
    full_ok, memo_ok = True, True
    loads = list(workloads(args.rows))
    best, facts = _rounds(loads, args.repeat)
    for w, (name, traces, texture) in enumerate(loads):
        n = sum(len(t) for t in traces)
        print(f"{name}: {n:,} instructions")
        rates = {}
        for label, _, _ in CONFIGS:
            rates[label] = rate = n / best[w, label]
            clocks, hit_rate, same = facts[w, label]
            extra = ""
            if label.startswith(("full memo", "+")):
                extra = f"   hit rate {hit_rate:6.1%}" + \
                    ("" if same else "   ROWS DIFFER FROM full")
                memo_ok &= same
            speedup = f"  x{rate / rates['full']:.1f}" if "full" in rates and \
                label != "full" and label not in ("count", "pairing") else ""
            print(f"  {label:<10} {rate:>12,.0f} instructions/s{speedup:<7} "
                  f"{clocks:>10,} clocks{extra}")
        full_ok &= rates["full"] >= TARGET
        if texture:
            memo_ok &= rates["full memo"] >= MEMO_TARGET and \
                rates["full memo"] >= MEMO_SPEEDUP * rates["full"]
        print()
    print(f"target for the full model: {TARGET:,} instructions/s -> "
          f"{'met' if full_ok else 'MISSED'}")
    print(f"target for the memoized full model on the texture passes: {MEMO_TARGET:,} "
          f"instructions/s and {MEMO_SPEEDUP:g}x the full model, rows identical -> "
          f"{'met' if memo_ok else 'MISSED'}")
    return 0 if full_ok and memo_ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
