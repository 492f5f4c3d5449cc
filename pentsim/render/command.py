"""`pentsim render`: draw a texture with the asm passes, write a PNG, check it.

The asm (`asm/kernels/passes.asm`) runs on the simulator, by default every scanline at
once (`--engine batched`: one lane of a `pentsim.exec.batch.Batch` per scanline), or
scanline by scanline on the scalar interpreter (`--engine scalar`); the 16-bit pixels,
the same either way, are decoded to a PNG. Then the image is compared with the exact numpy twin
(`pentsim.reference.textures.render`: every pixel must match; a mismatch is a bug and
makes the exit status 1) and with the float ideal (PSNR and max error in code units: the
method's own error). No timing model runs unless --report or --sample asks for one; a
report needs every scanline's Trace, which only the scalar engine records, so a render
with a report runs on the scalar engine whatever --engine says. `add_parser` registers
the subcommand on the `pentsim` command's subparsers.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from pentsim.inputs import ENGINES, whole_number
from pentsim.kernels import registry
from pentsim.kernels.batched import BatchKernelMachine
from pentsim.kernels.harness import KernelMachine, load_kernels
from pentsim.kernels.scene import MAX_SIZE, Scene
from pentsim.masm.errors import PentsimError
from pentsim.reference import textures
from pentsim.render import accuracy, image, lighting, sampling
from pentsim.render.metrics import compare

MAX_OCTAVES = 10
EXIT_MISMATCH = 1
PROGRESS_AFTER = 1.0  # seconds before the progress line appears


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register `render` on the `pentsim` command's subparsers."""
    p = subparsers.add_parser(
        "render", help="draw noise, fBm, wood or marble with the asm kernels into a PNG",
        description="Run the MMX texture passes of asm/kernels/passes.asm on the simulator, "
                    "every scanline at once, write the 16-bit pixels as a PNG, and compare "
                    "them with the exact numpy twin (must be 0 pixels different) and with "
                    "the float ideal (PSNR, max error in code units). No timing model runs unless "
                    "--report or --sample asks for one.")
    *first, last = registry.names()
    p.add_argument("texture", metavar="TEXTURE", help=f"{', '.join(first)} or {last}")
    p.add_argument("--size", default="256x256", metavar="WxH",
                   help=f"image size, each side 1..{MAX_SIZE} (default 256x256)")
    p.add_argument("--octaves", default="3", metavar="N",
                   help=f"octaves of noise, 1..{MAX_OCTAVES} (default 3; noise is always 1)")
    p.add_argument("--format", default="565", choices=("565", "555"),
                   help="16-bit pixel format (default 565)")
    p.add_argument("--variant", choices=registry.variant_names(),
                   help="for a texture drawn more than one way: wood's radius |u - v| "
                        "(linear, SIMD_Wood_Linear) or sqrtTable (sqrt, the default)")
    p.add_argument("--perspective", default="none", choices=("none", "quadratic"),
                   help="none: a flat, affine view; quadratic: a receding plane drawn "
                        "with the ddu/ddv passes (the ideal divides exactly)")
    p.add_argument("--zbuffer", action="store_true",
                   help="merge each scanline through the article's Z-buffer template "
                        "over a background and a second plane")
    p.add_argument("--lighting", default="none", choices=("none", "1", "2"),
                   help="the article's section 7 lighting, effect #1 (colour) or #2 "
                        "(turbulence), applied to the asm's pixels")
    p.add_argument("--kernels", default=registry.DEFAULT_KERNELS,
                   choices=tuple(registry.KERNEL_SETS),
                   help="the asm kernels: tuned (default, asm/kernels/) or first (as first "
                        "written, asm/kernels/first/); the same pixels, other clocks")
    p.add_argument("--out", metavar="FILE.png", help="the image; its extension chooses the "
                   "format (default TEXTURE.png)")
    p.add_argument("--reference", default="both", choices=("exact", "ideal", "both"),
                   help="compare with the exact twin, the float ideal, or both (default)")
    p.add_argument("--diff", metavar="FILE.png",
                   help=f"write |asm - reference| x{image.DIFF_GAIN} (against the ideal when "
                        "it is computed, else the twin)")
    p.add_argument("--engine", default="batched", choices=ENGINES,
                   help="batched (default): every scanline a lane of one batch, run in "
                        "lockstep; scalar: scanline by scanline on the interpreter. The "
                        "pixels are the same; --report always runs scalar")
    sampling.add_report_options(p)
    p.set_defaults(handler=run)
    return p


def scene_from_args(args: argparse.Namespace) -> Scene:
    """The Scene the options describe; a bad option is a PentsimError."""
    kind = registry.texture(args.texture)
    texture = kind.name
    if args.variant is not None and args.variant not in kind.variant_names:
        raise PentsimError(f"--variant {args.variant} does not apply to {texture}",
                           f"{texture}'s variants: {', '.join(kind.variant_names)}"
                           if kind.variant_names else f"{texture} is drawn one way only")
    chosen = {"variant": args.variant} if args.variant is not None else {}
    width, height = parse_size(args.size)
    return Scene(texture=texture, width=width, height=height, octaves=parse_octaves(args.octaves),
                 fmt=args.format, perspective=args.perspective == "quadratic",
                 zbuffer=args.zbuffer, **chosen)


def parse_size(text: str) -> tuple[int, int]:
    w, sep, h = text.lower().partition("x")
    if not sep or not w.strip().isdigit() or not h.strip().isdigit():
        raise PentsimError(f"--size {text!r}: write WIDTHxHEIGHT, e.g. 256x256")
    width, height = int(w), int(h)
    if not (1 <= width <= MAX_SIZE and 1 <= height <= MAX_SIZE):
        raise PentsimError(f"--size {text}: each side must be 1..{MAX_SIZE}")
    return width, height


def parse_octaves(text: str) -> int:
    return whole_number(text, "--octaves", 1, MAX_OCTAVES)


class Progress:
    """Progress on stderr once a render passes a second: one line redrawn at each percent
    on a terminal, a line per 10% otherwise (logs)."""

    def __init__(self, label: str, stream: TextIO | None = None,
                 after: float = PROGRESS_AFTER):
        # sys.stderr when called, not when defined (a test's capture replaces it)
        self.label, self.stream, self.after = label, stream or sys.stderr, after
        self.start = time.perf_counter()
        self.terminal = self.stream.isatty()
        self.last = -1
        self.shown = False

    def __call__(self, done: int, total: int) -> None:
        percent = 100 * done // total
        step = percent if self.terminal else percent // 10 * 10
        if step == self.last or time.perf_counter() - self.start < self.after:
            return
        self.last = step
        text = f"{self.label}: {percent:3d}% ({done}/{total} rows)"
        self.stream.write(f"\r{text}" if self.terminal else f"{text}\n")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown and self.terminal:
            self.stream.write("\n")


@dataclass
class Rendered:
    """The asm's image, and what the references say it should be."""

    pixels: np.ndarray
    steps: int
    seconds: float
    exact: np.ndarray | None
    ideal: np.ndarray | None
    engine: str = "batched"


def render(scene: Scene, effect: int | None, reference: str,
           progress: Progress | None = None,
           machine: KernelMachine | BatchKernelMachine | None = None,
           engine: str = "batched", kernels: str = registry.DEFAULT_KERNELS) -> Rendered:
    """Draw `scene` with the asm (lit with `effect` if given) and its references, on
    `engine`; a traced `machine` (from `sampling.report_machine`) times it as it draws;
    otherwise a plain one of the kernel set `kernels` draws it."""
    if machine is None:
        program = load_kernels(kernels)
        machine = BatchKernelMachine(scene.fmt, program) if engine == "batched" else \
            KernelMachine(scene.fmt, program)
    result, turb = machine.render(scene, progress, with_turbulence=effect == 2)
    if progress is not None:
        progress.close()
    pixels = result.pixels
    if effect is not None:
        drawn = result.zbuf != scene.initial_zbuf() if scene.zbuffer else None
        pixels = lighting.apply(pixels, scene.fmt, effect, turb, drawn)
    exact = _exact(scene, effect) if reference in ("exact", "both") else None
    ideal = _ideal(scene, effect) if reference in ("ideal", "both") else None
    used = "batched" if isinstance(machine, BatchKernelMachine) else "scalar"
    return Rendered(pixels, result.steps, result.seconds, exact, ideal, used)


def _exact(scene: Scene, effect: int | None) -> np.ndarray:
    pixels, zbuf = textures.render(scene)
    if effect is None:
        return pixels
    turb = textures.render_turbulence(scene) if effect == 2 else None
    drawn = zbuf != scene.initial_zbuf() if scene.zbuffer else None
    return lighting.apply(pixels, scene.fmt, effect, turb, drawn)


def _ideal(scene: Scene, effect: int | None) -> np.ndarray:
    turb = textures.ideal_turbulence(scene)
    colours = textures.ideal_texture(scene, turb)
    if effect is not None:
        colours = lighting.apply_ideal(colours, scene.fmt, effect, turb)
    return textures.ideal_composite(scene, colours)


def run(args: argparse.Namespace) -> int:
    scene = scene_from_args(args)
    out = args.out or f"{scene.texture}.png"
    for path in (out, args.diff):
        if path:
            image.check_writable(path)  # now, not after a render of many seconds
    kernels = getattr(args, "kernels", registry.DEFAULT_KERNELS)
    timed = accuracy.report_machine(args, scene, load_kernels(kernels))  # None: no report
    effect = None if args.lighting == "none" else int(args.lighting)
    label = f"pentsim render {scene.texture} {scene.width}x{scene.height}"
    done = render(scene, effect, args.reference, Progress(label),
                  accuracy.drawing_machine(timed),
                  getattr(args, "engine", "batched"), kernels)
    image.write_image(out, image.to_rgb888(done.pixels, scene.fmt))
    n = scene.width * scene.height
    print(f"{out}: {_describe(scene, effect)}")
    print(f"asm ({kernels} kernels): {done.steps:,} instructions ({done.steps / n:.1f} per "
          f"pixel) in {done.seconds:.2f} s on the {done.engine} engine")
    status = 0
    if done.exact is not None:
        mismatches = int(np.count_nonzero(done.pixels != done.exact))
        print(f"exact twin: {mismatches} mismatching pixels of {n}")
        if mismatches:
            print("error: the asm and its twin disagree: this is a bug in pentsim or the "
                  "kernels", file=sys.stderr)
            status = EXIT_MISMATCH
    if done.ideal is not None:
        print(f"float ideal: {compare(done.pixels, done.ideal, scene.fmt).summary()}")
    if args.diff:
        against = done.ideal if done.ideal is not None else done.exact
        if against is None:
            raise PentsimError("--diff needs a reference (--reference exact, ideal or both)")
        image.write_image(args.diff, image.difference(done.pixels, against, scene.fmt))
    accuracy.report_render(timed)
    return status


def _describe(scene: Scene, effect: int | None) -> str:
    parts = [f"{scene.texture} {scene.width}x{scene.height}", f"{scene.fmt}",
             f"{scene.pass_octaves} octave{'s' if scene.pass_octaves > 1 else ''}"]
    chosen = scene.kind.variant(scene.variant)
    if chosen.describe:
        parts.append(chosen.describe)
    parts.append("quadratic perspective" if scene.perspective else "affine")
    if scene.zbuffer:
        parts.append("Z-buffered")
    if effect is not None:
        parts.append(f"lighting effect #{effect}")
    return ", ".join(parts)
