"""The half of `tools.bench_versions` that runs inside one revision's tree.

`python3 tools/bench_versions_driver.py SPEC` with PYTHONPATH set to a pentsim tree imports
that tree's pentsim: this script is the only code both revisions run, so it uses only API
that the baseline (40d0a8e) and today's tree both have, and detects the two differences
that matter (whether `Options` has `memo`, and where the first-written kernels live). It
does not import tools.bench_timing: that file changes with the tree and builds today's
default (tuned) kernels.

It records each workload's Traces (untimed), prints one JSON line naming them with their
instruction counts, then reads workload indices from stdin, one per line: for each it times
that workload once per configuration, a fresh model per run and the garbage collector off,
and prints one JSON line of seconds and clocks. Stdout carries those lines alone (anything
else printed goes to stderr). SPEC is a JSON object: `tree`, `rows` (scanlines per texture
pass), `mmx_loop` (the loop's source), `wall` (perf_counter instead of process_time) and
`only` (workload keys, or null for all); with `count` ("record" or "run") it only records,
or records and runs each workload once, for `tools.bench_versions --instructions`.
"""

from __future__ import annotations

import dataclasses
import gc
import json
import struct
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pentsim
from pentsim.exec import Machine
from pentsim.exec.machine import BUFFER_BASE
from pentsim.kernels.tables import tables
from pentsim.masm import assemble, assemble_text
from pentsim.timing import Options, make_model

ROW_V_STEP = (1 << 22) // 40  # 10.22: the next scanline is 1/40 texel further in v
SCANLINE = 220
# the passes' calling convention, the same in both trees: u0, v0, du, dv, count, row
# pointer, octaves, then the variant's arguments (wood: 0 sqrt radius, 1 linear)
PASSES = {"wood_sqrt": ("woodPassMMX sqrt", "woodPassMMX", (0,)),
          "wood_linear": ("woodPassMMX linear", "woodPassMMX", (1,)),
          "marble": ("marblePassMMX", "marblePassMMX", ())}


def first_kernels(tree: Path) -> Path:
    """The listing of the kernels as first written: the registry's "first" set where the
    tree has kernel sets, else asm/kernels/passes.asm (before the tuned kernels, the only
    ones)."""
    try:
        from pentsim.kernels.registry import kernel_set
    except ImportError:
        return tree / "asm/kernels/passes.asm"
    return tree / "asm" / kernel_set("first").listing


def _traces(program, entry: str, memory: dict, calls: tuple = ((),),
            buffers: tuple = ()) -> list:
    """The Traces of `calls` (argument tuples) of `entry` on one machine, in order."""
    machine = Machine(program, trace=True)
    for name, size in buffers:
        machine.add_buffer(name, size)
    for name, data in memory.items():
        machine.write(name, data)
    return [machine.call(entry, args=args).trace for args in calls]


def _table_images(program) -> dict:
    """The tables the program declares, by its own names (the harness's values)."""
    declared = {s.name.lower(): s.name for s in program.symbols.values() if s.kind == "data"}
    return {declared[name.lower()]: values for name, values in tables("565").symbols().items()
            if name.lower() in declared}


def _texture(key: str, listing: Path, rows: int) -> tuple[str, list]:
    label, entry, variant = PASSES[key]
    program = assemble(listing)
    fixed = lambda texels: round(texels * (1 << 22)) & 0xFFFFFFFF  # noqa: E731 - 10.22
    calls = [((fixed(-1.5), (fixed(0.6) + y * ROW_V_STEP) & 0xFFFFFFFF, fixed(1 / 80),
               fixed(1 / 320), SCANLINE, BUFFER_BASE, 3) + variant) for y in range(rows)]
    rows_of = f"{rows} row{'s' if rows != 1 else ''} of {SCANLINE} px"
    return (f"{label} ({rows_of}, 3 oct)",
            _traces(program, entry, _table_images(program), calls, (("screen", 2 * 256),)))


def builders(spec: dict) -> dict[str, Callable[[], tuple[str, list]]]:
    """Workload key -> a function recording its (name, Traces)."""
    tree, rows = Path(spec["tree"]), spec["rows"]
    article = tree / "asm/article"
    out = {
        "zbuf_scanline": lambda: ("zbuf_scanline (256 px)", _traces(
            assemble(article / "zbuf_scanline.asm"), "zbuf_scanline",
            {"n_pixels": struct.pack("<I", 256), "colors": bytes(range(256)) * 2})),
        "zbuf_part2": lambda: ("zbuf_part2 (64 groups)", _traces(
            assemble(article / "zbuf_part2.asm"), "zbuf_part2",
            {"n_groups": struct.pack("<I", 64)})),
        "mmx_loop": lambda: ("MMX loop (20,000 iterations)", _traces(
            assemble_text(spec["mmx_loop"], "mmx_loop.asm"), "mmx_loop",
            {"iterations": struct.pack("<I", 20_000)})),
    }
    for key in PASSES:
        out[key] = lambda key=key: _texture(key, first_kernels(tree), rows)
    return out


def configurations() -> list[tuple[str, Options]]:
    """The full model unmemoized, and memoized where the tree has the memo."""
    if "memo" not in {f.name for f in dataclasses.fields(Options)}:
        return [("full", Options())]
    return [("full", Options(memo=False)), ("full memo", Options())]


def time_round(traces: list, configs: list, clock: Callable[[], float]) -> dict:
    """One run of each configuration over `traces`, a fresh model each: seconds, clocks."""
    seconds, clocks = {}, {}
    for label, options in configs:
        model = make_model("full", traces[0].program, options)
        gc.disable()
        try:
            start = clock()
            timelines = [model.run(t) for t in traces]
            seconds[label] = clock() - start
        finally:
            gc.enable()
        clocks[label] = sum(t.clocks for t in timelines)
    return {"seconds": seconds, "clocks": clocks}


def count(spec: dict) -> None:
    """`spec["count"]` "record": record the workloads and stop; "run": then time each once
    on the unmemoized full model. `tools.bench_versions --instructions` runs both under
    valgrind: the difference is the instructions the model runs executed."""
    recorded = [build()[1] for key, build in builders(spec).items()
                if spec["only"] is None or key in spec["only"]]
    if spec["count"] == "run":
        options = configurations()[0][1]
        for traces in recorded:
            model = make_model("full", traces[0].program, options)
            for trace in traces:
                model.run(trace)
    print(json.dumps({"steps": sum(len(t) for traces in recorded for t in traces)}))


def serve(spec: dict, out) -> None:
    """Record, describe, then time one workload per line of stdin until it ends."""
    tree = Path(spec["tree"]).resolve()
    package = Path(pentsim.__file__).resolve().parent
    if not package.is_relative_to(tree):
        raise SystemExit(f"imported pentsim from {package}, not from {tree}")
    recorded, described = [], []
    for key, build in builders(spec).items():
        if spec["only"] is not None and key not in spec["only"]:
            continue
        try:
            name, traces = build()
        except Exception as e:  # noqa: BLE001 - a workload this tree cannot build is news
            described.append({"key": key, "error": f"{type(e).__name__}: {e}"})
            continue
        recorded.append(traces)
        described.append({"key": key, "name": name, "instructions": sum(map(len, traces))})
    configs = configurations()
    print(json.dumps({"pentsim": str(package), "configs": [c[0] for c in configs],
                      "kernels": str(first_kernels(tree).relative_to(tree)),
                      "workloads": described}), file=out, flush=True)
    clock = time.perf_counter if spec["wall"] else time.process_time
    runnable = [d for d in described if "error" not in d]
    for line in iter(sys.stdin.readline, ""):
        index = int(line)
        result = time_round(recorded[index], configs, clock)
        print(json.dumps({"key": runnable[index]["key"], **result}), file=out, flush=True)


def main() -> int:
    spec = json.loads(sys.argv[1])
    if spec.get("count"):
        count(spec)
        return 0
    out, sys.stdout = sys.stdout, sys.stderr
    try:
        serve(spec, out)
    except KeyboardInterrupt:  # Ctrl-C reaches the whole process group; the parent reports it
        return 130
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
