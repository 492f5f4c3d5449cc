"""`--error E` against the truth: a frame's clocks estimated to E, then measured in full.

For one scene (default: marble 640x480, 3 octaves, as `pentsim render marble --size
640x480 --octaves 3 --report --error 1%` draws it): draw it without a Trace on the batched
engine (the instructions per scanline), then for each asked error time the scanlines it needs
(`pentsim.render.accuracy.time_to_error`, a fresh model each), and once time every
scanline in order on one model (memoized, the same clocks as without). Prints per error:
the estimate, its 99% bound, the measured error and whether the bound held, and the wall
time of each part, side by side in one process.

    python -m tools.bench_accuracy [--size 640x480] [--texture marble] [--octaves 3]
                                   [--errors 2,1,0.5]
"""

from __future__ import annotations

import argparse
import time

from pentsim.kernels.scene import Scene
from pentsim.render import accuracy
from pentsim.render.command import parse_size


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--texture", default="marble")
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--octaves", type=int, default=3)
    parser.add_argument("--errors", default="2,1,0.5", help="asked errors in %%")
    args = parser.parse_args()
    width, height = parse_size(args.size)
    scene = Scene(args.texture, width, height, octaves=args.octaves)
    start = time.perf_counter()
    counter = accuracy.CountingBatchKernelMachine(scene.fmt)
    counter.render(scene)
    image_s = time.perf_counter() - start
    instructions = sum(counter.row_instructions.values())
    print(f"{args.texture} {width}x{height}, {args.octaves} octaves: {instructions:,} pass "
          f"instructions; image without a Trace (batched engine) {image_s:.1f} s")
    results = [accuracy.time_to_error(scene, float(e) / 100, counter.row_instructions)
               for e in args.errors.split(",")]
    start = time.perf_counter()
    accuracy.check(scene, results[0])
    measured, check_s = results[0].measured, time.perf_counter() - start
    print(f"every scanline timed in order: {measured:,} clocks in {check_s:.1f} s\n")
    held = True
    for r in results:
        r.measured = measured
        ok = abs(r.clocks - measured) <= r.bound
        held &= ok
        print(f"  --error {100 * r.target:g}%: {r.timed_rows} of {r.rows} scanlines timed "
              f"({r.traced_rows} traced), estimate {r.clocks:,} +- {100 * r.relative_bound:.3f}%"
              f", measured error {100 * r.error:+.3f}% -> {'held' if ok else 'NOT HELD'}; "
              f"timing {r.seconds:.1f} s, with the image {image_s + r.seconds:.1f} s")
    print(f"\nthe stated bounds {'held' if held else 'DID NOT HOLD'}")
    return 0 if held else 1


if __name__ == "__main__":
    raise SystemExit(main())
