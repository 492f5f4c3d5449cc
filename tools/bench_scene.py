"""`pentsim scene` on the batched engine beside the scalar engine, in one process.

Runs the README's command (`pentsim scene --frames 24 --size 320x240 --report`, the GIF
into a temporary directory) through `pentsim.cli.main` once per engine and repeat, the
engines interleaved so that they share the machine's load, and prints each engine's wall
and CPU time (the best of `--repeat`), the ratio, and whether the two runs agree: the
GIFs byte for byte and the printed budget and report line for line (only the line that
names the engine and its seconds may differ). Both engines time the same calls on the
same model (the timed calls run scalar with a Trace either way); the batched one runs the
untimed span calls as the lanes of a batch.

    python -m tools.bench_scene [--repeat R] [--frames N] [--size WxH] [--object-size PX]
        [--kernels tuned|first] [--no-report]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import re
import sys
import tempfile
import time
from pathlib import Path

from pentsim.cli import main
from pentsim.inputs import ENGINES
from pentsim.kernels import registry
from pentsim.scene import geometry

WARM_UP = ("--frames", "1", "--size", "48x36", "--object-size", "26")
ENGINE_LINE = re.compile(r" in [0-9.]+ s on the \w+ engine")


def run_once(argv: list[str], out: Path) -> tuple[float, float, str, bytes]:
    """(wall s, CPU s, stdout without the engine's seconds, the GIF's bytes)."""
    text, err = io.StringIO(), io.StringIO()
    wall, cpu = time.perf_counter(), time.process_time()
    with contextlib.redirect_stdout(text), contextlib.redirect_stderr(err):
        status = main([*argv, "--out", str(out)])
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    if status != 0:
        raise SystemExit(f"pentsim {' '.join(argv)} exited {status}:\n{err.getvalue()}")
    return wall, cpu, ENGINE_LINE.sub("", text.getvalue()), out.read_bytes()


def main_bench(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--frames", default="24")
    p.add_argument("--size", default="320x240")
    p.add_argument("--object-size", default=str(geometry.DEFAULT_OBJECT))
    p.add_argument("--kernels", default=registry.DEFAULT_KERNELS,
                   choices=tuple(registry.KERNEL_SETS))
    p.add_argument("--no-report", action="store_true")
    args = p.parse_args(argv)
    command = ["scene", "--frames", args.frames, "--size", args.size, "--object-size",
               args.object_size, "--kernels", args.kernels,
               *([] if args.no_report else ["--report"])]
    print(f"pentsim {' '.join(command)} --out scene.gif --engine E (best of {args.repeat}; "
          "wall and CPU seconds of the whole command)", flush=True)
    best: dict[str, tuple[float, float]] = {}
    outputs: dict[str, tuple[str, bytes]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "scene.gif"
        warm = ["scene", *WARM_UP, "--kernels", args.kernels]
        for engine in ENGINES:  # scene.asm assembled, the batch compiled: once per process
            wall, cpu, *_ = run_once([*warm, "--engine", engine], out)
            print(f"  warm-up ({' '.join(WARM_UP)}), {engine:<7}: {wall:5.1f} s wall, "
                  f"{cpu:5.1f} s CPU (once per process, not counted below)", flush=True)
        for r in range(args.repeat):
            for engine in ENGINES:
                wall, cpu, text, gif = run_once([*command, "--engine", engine], out)
                print(f"  run {r + 1}, {engine:<7}: {wall:7.1f} s wall, {cpu:7.1f} s CPU",
                      flush=True)
                old = best.get(engine, (float("inf"), float("inf")))
                best[engine] = (min(old[0], wall), min(old[1], cpu))
                outputs.setdefault(engine, (text, gif))
    (bw, bc), (sw, sc) = best["batched"], best["scalar"]
    print(f"batched: {bw:.1f} s wall, {bc:.1f} s CPU")
    print(f"scalar:  {sw:.1f} s wall, {sc:.1f} s CPU")
    print(f"batched is {sw / bw:.2f}x faster (wall), {sc / bc:.2f}x (CPU)")
    (bt, bg), (st, sg) = outputs["batched"], outputs["scalar"]
    same_gif, same_text = bg == sg, bt == st
    print(f"the same GIF: {'yes' if same_gif else 'NO'}; the same budget and report: "
          f"{'yes' if same_text else 'NO'}")
    if not same_text:
        for a, b in zip(bt.splitlines(), st.splitlines(), strict=False):
            if a != b:
                print(f"  batched: {a}\n  scalar:  {b}")
                break
    return 0 if same_gif and same_text else 1


if __name__ == "__main__":
    sys.exit(main_bench())
