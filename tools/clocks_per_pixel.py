"""Print the article's per-pixel clock table for the texture routines and passes.

First the article's Table 2 beside ours: SIMD_Octave (one octave), SIMD_Wood_Linear,
SIMD_Wood_Sqrt and SIMD_Marble, clocks per pixel at each scanline length, the article's
figure, then ours for each kernel set (tuned, as first written), measured cold (a first
call, from its first instruction through its RET, as the article measured) and warm (the
second of two identical calls), each with the ratio ours / article.

Then the full table for one kernel set (--kernels, default tuned), cold or --warm: for
the routines and the whole wood (linear and sqrt) and marble passes with 1-5 octaves,
pairing %, CPI and clocks per pixel, with the article's additive rule (octave clocks x
octaves + texture clocks) beside each measured pass and the difference. The measuring is
pentsim.kernels.cycles; this is its command line.

    python -m tools.clocks_per_pixel [--lengths 4,10,...] [--kernels tuned|first] [--warm]
                                     [--csv FILE]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from pentsim.kernels import cycles, registry
from pentsim.kernels.harness import load_kernels
from pentsim.masm.errors import PentsimError

PROGRESS_AFTER = 1.0  # seconds before the progress line appears


def _lengths(text: str) -> list[int]:
    items = [t for t in text.replace(",", " ").split() if t]
    if not items or not all(t.isdigit() for t in items):
        raise PentsimError(f"--lengths {text!r}: write pixel counts like 4,10,20")
    return [int(t) for t in items]


class _Progress:
    """A progress line on stderr once a run has taken a second: rewritten in place on a
    terminal, otherwise a plain line at most every PLAIN_EVERY seconds (for logs)."""

    PLAIN_EVERY = 10.0

    def __init__(self, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.start = self.last = time.perf_counter()
        self.shown = False
        self.tty = self.stream.isatty()

    def __call__(self, done: int, total: int, what: str) -> None:
        now = time.perf_counter()
        if now - self.start < PROGRESS_AFTER or done >= total:
            return
        if self.tty:
            self.stream.write(f"\r\033[Kmeasuring {done}/{total}: {what}")
        elif now - self.last >= self.PLAIN_EVERY:
            self.stream.write(f"measuring {done}/{total}: {what}\n")
        else:
            return
        self.last, self.shown = now, True
        self.stream.flush()

    def finish(self) -> None:
        if self.shown and self.tty:
            self.stream.write("\r\033[K")
            self.stream.flush()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tools.clocks_per_pixel",
        description="Clocks per pixel of the texture routines and passes on the full P55C "
                    "model beside the article's Table 2 (cold and warm, both kernel sets, "
                    "with the ratio), then the full table measured the article's way "
                    "(first call through RET) with its additive rule beside each pass.")
    parser.add_argument("--lengths", default=",".join(map(str, cycles.LENGTHS)),
                        metavar="N,N,...", help="scanline lengths in pixels (default: the "
                        "article's 4,10,20,40,60,80,100,140,180,220)")
    parser.add_argument("--kernels", default=registry.DEFAULT_KERNELS,
                        choices=tuple(registry.KERNEL_SETS),
                        help="the kernel set of the full table (default tuned; the "
                        "comparison with the article shows both)")
    parser.add_argument("--warm", action="store_true",
                        help="full table: time the second of two identical calls instead of "
                        "the first (the comparison shows both)")
    parser.add_argument("--csv", metavar="FILE", help="also write the measurements as CSV")
    args = parser.parse_args(argv)
    progress = _Progress()
    try:
        lengths = _lengths(args.lengths)
        benches = {k: cycles.ClockBench(load_kernels(k)) for k in registry.KERNEL_SETS}
        comparison = cycles.article_comparison(lengths, benches=benches, progress=progress)
        table = cycles.clocks_table(lengths, warm=args.warm, bench=benches[args.kernels],
                                    progress=progress)
        progress.finish()
        sys.stdout.write(cycles.format_comparison(comparison) + "\n")
        sys.stdout.write(f"The full table, {args.kernels} kernels.\n")
        sys.stdout.write(cycles.format_table(table))
        if args.csv:
            try:
                Path(args.csv).write_text(cycles.table_csv(table))
            except OSError as e:
                raise PentsimError(f"cannot write {args.csv}: {e.strerror}") from None
            print(f"wrote {args.csv}", file=sys.stderr)
    except PentsimError as e:
        progress.finish()
        print(e.render(), file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
