"""Timing-model throughput: Trace steps timed per second, for each model, side by side.

One process, one Trace per workload (recorded once, untimed), then each model times it:
`count`, `pairing`, `full` and `full` on the P54C configuration. Workloads: the article's
Z-buffer scanline (256 pixels), section #2 over 64 groups, and a long MMX loop. The project
target for the `full` model is 300,000 instructions per second.

    python -m tools.bench_timing [--repeat R]
"""

from __future__ import annotations

import argparse
import struct
import time
from pathlib import Path

from pentsim.exec import Machine
from pentsim.masm import assemble, assemble_text
from pentsim.timing import Options, make_model
from tools.bench_exec import MMX_LOOP

ROOT = Path(__file__).resolve().parents[1]
TARGET = 300_000


def _trace(program, entry: str, memory: dict):
    machine = Machine(program, trace=True)
    for name, data in memory.items():
        machine.write(name, data)
    return machine.call(entry).trace


def workloads():
    scanline = assemble(ROOT / "asm/article/zbuf_scanline.asm")
    yield "zbuf_scanline (256 px)", _trace(scanline, "zbuf_scanline", {
        "n_pixels": struct.pack("<I", 256), "colors": bytes(range(256)) * 2})
    part2 = assemble(ROOT / "asm/article/zbuf_part2.asm")
    yield "zbuf_part2 (64 groups)", _trace(part2, "zbuf_part2",
                                           {"n_groups": struct.pack("<I", 64)})
    loop = assemble_text(MMX_LOOP, "mmx_loop.asm")
    yield "MMX loop (20,000 iterations)", _trace(loop, "mmx_loop",
                                                 {"iterations": struct.pack("<I", 20_000)})


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="take the best of R runs")
    args = parser.parse_args()
    configs = [("count", Options()), ("pairing", Options()), ("full", Options())]
    ok = True
    for name, trace in workloads():
        print(f"{name}: {len(trace):,} instructions")
        for model, options in configs:
            best = float("inf")
            for _ in range(args.repeat):
                timer = make_model(model, trace.program, options)
                t0 = time.perf_counter()
                timeline = timer.run(trace)
                best = min(best, time.perf_counter() - t0)
            rate = len(trace) / best
            print(f"  {model:<8} {rate:>12,.0f} instructions/s   {timeline.end:>9,} clocks")
            if model == "full":
                ok &= rate >= TARGET
        print()
    print(f"target for the full model: {TARGET:,} instructions/s -> {'met' if ok else 'MISSED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
