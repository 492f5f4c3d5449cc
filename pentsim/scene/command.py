"""`pentsim scene`: the article's mixed-rendering demo, animated, with its frame budget.

Each frame: the hardware thread (numpy, `pentsim.scene.hardware`) draws the floor and the
sky into the screen and the Z-buffer; the software thread (`asm/kernels/scene.asm` on the
simulator, its span calls as the lanes of a batch or one by one: `--engine`, over the tuned
or the first-written kernels: `--kernels`) draws the rotating cube span by span through the
same Z-buffer; the frame is compared with the numpy twin of the whole scene
(`pentsim.reference.scene`: 0 pixels may differ; a mismatch is a bug and makes the exit
status 1), and the software thread's clocks are estimated on the P55C model
(`pentsim.scene.budget`). The frames are written as an animated GIF or PNG, or a PNG
contact sheet. `add_parser` registers the command.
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
from pentsim.masm.errors import PentsimError, did_you_mean
from pentsim.render.command import parse_octaves, parse_size
from pentsim.render.image import to_rgb888
from pentsim.render.sampling import AUTO_CHECK_PIXELS, parse_sample
from pentsim.scene import animation, geometry, hardware, twin
from pentsim.scene.batched import software_thread
from pentsim.scene.budget import (
    ARTICLE_MHZ,
    ROUTINES,
    TARGETS,
    Budget,
    RuleTable,
    SoftwareTimer,
    budget_share,
    fps,
    how_timed,
    routine_labels,
)
from pentsim.scene.software import SoftwareThread, load_scene
from pentsim.timing import Options

EXIT_MISMATCH = 1
DEFAULT_SAMPLE = 8
DEFAULT_LIGHTING = "1"
MAX_FRAMES = 1000


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Register `scene` on the `pentsim` command's subparsers."""
    p = subparsers.add_parser(
        "scene", help="the article's mixed-rendering scene, animated, with its frame budget",
        description="Render frames of the article's closing demo: a floor and sky drawn by "
                    "a numpy stand-in for the 3-D card (its cost is not the CPU's) and a "
                    "rotating procedurally textured cube drawn span by span by the asm on "
                    "the simulator (perspective ddu/ddv set-up, marble or wood from the MMX "
                    "kernels, the article's lighting, its Z-buffer template, fast_ftol in "
                    "the span set-up), merged through the shared Z-buffer. Every frame is "
                    "checked against the numpy twin of the whole scene, and the software "
                    "thread's clocks per frame on the P55C model give fps at 233 MHz and "
                    "the share of a 30 and a 60 fps frame.")
    p.add_argument("--frames", default="24", metavar="N",
                   help="frames of one full turn (default 24)")
    p.add_argument("--size", default="320x240", metavar="WxH",
                   help="screen size (default 320x240)")
    p.add_argument("--object-size", default=str(geometry.DEFAULT_OBJECT), metavar="PX",
                   help="the object's screen size: diameter of its bounding sphere in "
                        f"pixels (default {geometry.DEFAULT_OBJECT})")
    p.add_argument("--texture", default="marble", metavar="TEXTURE",
                   help="marble (default) or wood (the registry's textures with a scene "
                        "pass)")
    p.add_argument("--variant", default="sqrt", choices=registry.variant_names(),
                   help="wood's radius: sqrtTable (default) or |u - v| (linear)")
    p.add_argument("--octaves", default="3", metavar="N",
                   help="octaves of noise (default 3)")
    p.add_argument("--lighting", default=DEFAULT_LIGHTING, choices=("none", "1", "2"),
                   help="the article's lighting effect #1 (frac from the colour, default) "
                        "or #2 (from the turbulence), or none")
    p.add_argument("--seed", default=str(geometry.SEED), metavar="N",
                   help="seed of the noise lattice and the faces' texture offsets "
                        f"(default {geometry.SEED})")
    p.add_argument("--out", default="scene.gif", metavar="FILE",
                   help="FILE.gif (animated GIF, default scene.gif) or FILE.png (animated "
                        "PNG)")
    p.add_argument("--sheet", action="store_true",
                   help="write the frames as one PNG contact sheet instead")
    p.add_argument("--mhz", default=str(ARTICLE_MHZ), metavar="MHZ",
                   help=f"also show fps at this clock (default {ARTICLE_MHZ}, the article's)")
    p.add_argument("--report", action="store_true",
                   help="print the per-frame table, the clocks by routine and the "
                        "article's additive rule")
    p.add_argument("--sample", default=str(DEFAULT_SAMPLE), metavar="K",
                   help=f"time 1 in K scene-pass calls (default {DEFAULT_SAMPLE}; 1 times "
                        "every call)")
    p.add_argument("--check-sample", action="store_true",
                   help="time every call of every frame too, to measure the sample's error "
                        "on all of them (without it: on the first frame; all frames up to "
                        f"{AUTO_CHECK_PIXELS:,} screen pixels in all)")
    p.add_argument("--engine", default="batched", choices=ENGINES,
                   help="batched (default): a frame's span calls as the lanes of one batch; "
                        "scalar: one call per span. The same pixels and the same clocks (the "
                        "timed calls run scalar with a Trace either way)")
    p.add_argument("--kernels", default=registry.DEFAULT_KERNELS,
                   choices=tuple(registry.KERNEL_SETS),
                   help="the texture kernels under the scene's thread: tuned (default, "
                        "asm/kernels/scene.asm) or first (as first written, "
                        "asm/kernels/first/scene.asm); the same pixels, other clocks")
    p.add_argument("--no-memo", action="store_true",
                   help="time without memoization (the same clocks, slower: to compare)")
    p.set_defaults(handler=run)
    return p


def spec_from_args(args: argparse.Namespace) -> geometry.SceneSpec:
    """The SceneSpec the options describe; a bad option is a PentsimError."""
    texture = args.texture.lower()
    if texture not in geometry.textures():
        raise PentsimError(f"unknown texture {args.texture!r} for the scene",
                           did_you_mean(texture, geometry.textures())
                           or "scene textures: " + ", ".join(geometry.textures()))
    width, height = parse_size(args.size)
    if width < 4:
        raise PentsimError(f"--size {args.size}: at least 4 pixels wide")
    try:
        return geometry.SceneSpec(
            width=width, height=height, frames=whole_number(args.frames, "--frames", 1, MAX_FRAMES),
            object_size=whole_number(args.object_size, "--object-size", 1, geometry.MAX_SIZE),
            texture=texture, variant=args.variant, octaves=parse_octaves(args.octaves),
            lighting=0 if args.lighting == "none" else int(args.lighting),
            seed=whole_number(args.seed, "--seed", 0, 2**32 - 1))
    except ValueError as e:
        raise PentsimError(str(e)) from None


def parse_mhz(text: str) -> float:
    try:
        mhz = float(text)
    except ValueError:
        mhz = 0.0
    if not 1 <= mhz <= 100_000:
        raise PentsimError(f"--mhz {text!r}: a clock in MHz, e.g. 233 or 166")
    return mhz


class FrameProgress:
    """Frames done and the time left, on stderr: one line redrawn as the spans of a frame
    are drawn on a terminal, a line per frame otherwise (logs)."""

    def __init__(self, label: str, frames: int, stream: TextIO | None = None):
        self.label, self.frames = label, frames
        self.stream = stream if stream is not None else sys.stderr  # as it is now
        self.start = time.perf_counter()
        self.terminal = self.stream.isatty()
        self.shown = ""

    def _text(self, frame: int, fraction: float) -> str:
        done = frame + fraction
        elapsed = time.perf_counter() - self.start
        left = elapsed * (self.frames - done) / done if done else 0.0
        bar = "#" * int(20 * done / self.frames)
        return (f"{self.label}: frame {min(frame + 1, self.frames)}/{self.frames} "
                f"[{bar:<20}] {100 * done / self.frames:3.0f}%, {_duration(left)} left")

    def update(self, frame: int, fraction: float) -> None:
        """Frame `frame` (0-based) is `fraction` drawn (redrawn on a terminal only)."""
        if self.terminal:
            text = self._text(frame, fraction)
            if text != self.shown:
                self.stream.write(f"\r{text}")
                self.stream.flush()
                self.shown = text

    def frame_done(self, frame: int) -> None:
        text = self._text(frame, 1.0)
        self.stream.write(f"\r{text}" if self.terminal else text + "\n")
        self.stream.flush()
        self.shown = text

    def close(self) -> None:
        if self.terminal and self.shown:
            self.stream.write("\n")


def _duration(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s"


@dataclass
class SceneRun:
    """What `render_scene` drew and measured."""

    spec: geometry.SceneSpec
    frames: list[np.ndarray]  # (H, W) uint16 RGB565 per frame
    mismatches: list[int]  # pixels differing from the twin, per frame
    budget: Budget
    rule: list[tuple[int, int]] | None  # per frame: octave(1 octave) and texture sums
    steps: int
    seconds: float
    pixels: list[int]  # object pixels per frame (the spans' total)
    engine: str = "batched"
    kernels: str = registry.DEFAULT_KERNELS


def render_scene(spec: geometry.SceneSpec, k: int = DEFAULT_SAMPLE, check_frames: int = 1,
                 rule: bool = False, mhz: float = ARTICLE_MHZ,
                 progress: FrameProgress | None = None, engine: str = "batched",
                 kernels: str = registry.DEFAULT_KERNELS,
                 options: Options | None = None) -> SceneRun:
    """Draw every frame with the asm (`engine`, the kernel set `kernels`), time it (1 in k
    pass calls; every call of the first `check_frames` frames too, to measure the error;
    the timing `options`, memoized by default), and compare it with the twin."""
    options = options or Options()
    cam = geometry.camera(spec)
    background = hardware.draw(cam, geometry.object_centre(spec, cam))
    thread = software_thread(spec, engine, load_scene(kernels), trace=True)
    timer = SoftwareTimer(thread.program, k, check_frames, options)
    rules = RuleTable(SoftwareThread(spec, thread.program, trace=True), options) if rule \
        else None
    frames, mismatches, rule_rows, pixels = [], [], [], []
    start = time.perf_counter()
    for index in range(spec.frames):
        work = geometry.frame(spec, index, cam)
        screen, zbuf = (a.copy() for a in background)

        def tick(done: int, total: int, index: int = index) -> None:
            if progress is not None:
                progress.update(index, done / total)

        drawn, _ = thread.draw(work, screen, zbuf, timer, tick)
        twin.draw(spec, work, screen, zbuf)
        frames.append(drawn)
        mismatches.append(int(np.count_nonzero(drawn != screen)))
        pixels.append(work.pixels)
        if rules is not None:
            rule_rows.append(rules.frame(work))
        if progress is not None:
            progress.frame_done(index)
    if progress is not None:
        progress.close()
    return SceneRun(spec, frames, mismatches,
                    Budget(tuple(timer.frames), k, mhz, options.memo),
                    rule_rows if rule else None, thread.steps,
                    time.perf_counter() - start, pixels, engine, kernels)


def run(args: argparse.Namespace) -> int:
    spec = spec_from_args(args)
    animation.check_path(args.out, args.sheet)
    k = parse_sample(args.sample) or DEFAULT_SAMPLE
    mhz = parse_mhz(args.mhz)
    every = args.check_sample or spec.frames * spec.width * spec.height <= AUTO_CHECK_PIXELS
    check = spec.frames if every else 1
    label = f"pentsim scene {spec.texture} {spec.width}x{spec.height}"
    done = render_scene(spec, k, check, args.report, mhz,
                        FrameProgress(label, spec.frames), args.engine, args.kernels,
                        Options(memo=not args.no_memo))
    animation.write(args.out, [to_rgb888(f, "565") for f in done.frames], args.sheet)
    print(summary_text(done, args.out))
    if args.report:
        print()
        print(report_text(done))
    if any(done.mismatches):
        print("error: the asm and its twin disagree: this is a bug in pentsim or the "
              "kernels", file=sys.stderr)
        return EXIT_MISMATCH
    return 0


# ---- text -------------------------------------------------------------------------------------
def _describe(spec: geometry.SceneSpec) -> str:
    light = f"lighting effect #{spec.lighting}" if spec.lighting else "no lighting"
    oct_ = f"{spec.octaves} octave{'s' * (spec.octaves > 1)}"
    variant = spec.kind.variant(spec.variant).describe
    texture = f"{spec.texture} ({variant})" if variant else spec.texture
    return (f"{spec.frames} frame{'s' * (spec.frames > 1)} {spec.width}x{spec.height}, "
            f"{texture}, {oct_}, {light}, object {spec.object_size} px")


def _rate_line(clocks: float, mhz: float) -> str:
    shares = ", ".join(f"{100 * budget_share(clocks, t, mhz):.1f}% of a {t} fps frame"
                       for t in TARGETS)
    return (f"at {mhz:g} MHz: {1e3 * clocks / (mhz * 1e6):.2f} ms = {fps(clocks, mhz):.1f} "
            f"fps; {shares}")


def summary_text(done: SceneRun, out: str) -> str:
    b, spec = done.budget, done.spec
    mean_px = sum(done.pixels) / len(done.pixels)
    lines = [f"{out}: {_describe(spec)} ({mean_px:,.0f} object pixels per frame on average)",
             f"software thread ({done.kernels} kernels): {done.steps:,} asm instructions "
             f"in {done.seconds:.1f} s on the {done.engine} engine; "
             f"exact twin: {sum(done.mismatches)} mismatching pixels in {spec.frames} "
             f"frame{'s' * (spec.frames > 1)}",
             f"frame budget: the software thread's clocks against the article's target, a "
             f"{ARTICLE_MHZ} MHz Pentium MMX at 30-60 fps",
             f"  ({ARTICLE_MHZ / 30:.2f} M clocks per 30 fps frame, {ARTICLE_MHZ / 60:.2f} M "
             "per 60 fps frame; the floor and sky are the 3-D card's and not counted)",
             f"  how: {how_timed(b.k, b.memo)}"]
    if b.k > 1:
        checked = b.checked
        which = "every frame" if len(checked) == len(b.frames) else \
            ", ".join(f"frame {f.index}" for f in checked) + " (--check-sample: every frame)"
        lines.append(f"  error of the estimate: {100 * b.error():+.2f}% against every call "
                     f"timed, on {which}" if checked else
                     "  error of the estimate: not measured (--check-sample measures it)")
    worst = b.worst
    lines.append(f"  clocks per frame: mean {b.mean_clocks:,.0f}, slowest {worst.clocks:,} "
                 f"(frame {worst.index}); {b.mean_clocks / mean_px:.1f} per object pixel")
    for mhz in dict.fromkeys((ARTICLE_MHZ, b.mhz)):
        lines.append(f"  mean {_rate_line(b.mean_clocks, mhz)}")
        lines.append(f"  slowest {_rate_line(worst.clocks, mhz)}")
    return "\n".join(lines)


def report_text(done: SceneRun) -> str:
    """The per-frame table, the clocks by routine, and the article's additive rule."""
    return "\n\n".join([frame_table(done), routine_table(done), rule_text(done)])


def frame_table(done: SceneRun) -> str:
    b = done.budget
    mhz_cols = list(dict.fromkeys((ARTICLE_MHZ, b.mhz)))
    head = (f"{'frame':>5} {'spans':>6} {'pixels':>7} {'instructions':>12} {'clocks':>11} "
            f"{'clk/px':>7} " + " ".join(f"{'fps@' + format(m, 'g'):>9}" for m in mhz_cols)
            + " " + " ".join(f"{str(t) + 'fps%':>7}" for t in TARGETS))
    checked = b.k > 1 and bool(b.checked)
    if checked:
        head += f" {'measured':>11} {'error':>7}"
    lines = ["per frame (clocks on the P55C model; fps and budget shares at "
             f"{ARTICLE_MHZ} MHz" + (f" and {b.mhz:g} MHz)" if b.mhz != ARTICLE_MHZ else ")"),
             head]
    for f in b.frames:
        c = f.clocks
        row = (f"{f.index:>5} {f.spans:>6} {f.pixels:>7} {f.instructions:>12,} {c:>11,} "
               f"{c / f.pixels if f.pixels else 0:>7.1f} "
               + " ".join(f"{fps(c, m):>9.1f}" for m in mhz_cols) + " "
               + " ".join(f"{100 * budget_share(c, t):>7.1f}" for t in TARGETS))
        if checked and f.measured is not None:
            row += f" {f.measured:>11,} {100 * (c - f.measured) / f.measured:>+6.2f}%"
        lines.append(row)
    return "\n".join(lines)


def routine_table(done: SceneRun) -> str:
    spec, b = done.spec, done.budget
    per_frame = b.routines()
    total = per_frame.sum()
    px = sum(done.pixels) / len(done.pixels)
    labels = routine_labels(spec.colour_routine, spec.lighting)
    width = max(len(x) for x in labels) + 2
    lines = ["clocks by routine (mean per frame; see pentsim/scene/budget.py for how they "
             "are charged)",
             f"  {'routine':<{width}}{'clocks':>11} {'share':>7} {'per px':>7}"]
    for label, clocks in zip(labels, per_frame, strict=True):
        lines.append(f"  {label:<{width}}{clocks:>11,.0f} {100 * clocks / total:>6.1f}% "
                     f"{clocks / px:>7.2f}")
        if label.startswith("SIMD_Octave_UV") and spec.octaves > 1:
            octave = clocks / spec.octaves
            lines.append(f"  {'  per octave (/ ' + str(spec.octaves) + ')':<{width}}"
                         f"{octave:>11,.0f} {100 * octave / total:>6.1f}% {octave / px:>7.2f}")
    lines.append(f"  {'total':<{width}}{total:>11,.0f} {100.0:>6.1f}% {total / px:>7.2f}")
    return "\n".join(lines)


def rule_text(done: SceneRun) -> str:
    if not done.rule:
        return "article's additive rule: not measured"
    spec, b = done.spec, done.budget
    octave = np.mean([r[0] for r in done.rule])
    texture = np.mean([r[1] for r in done.rule])
    rule = spec.octaves * octave + texture
    parts = b.routines()
    measured_tex = parts[ROUTINES.index("octave")] + parts[ROUTINES.index("texture")]
    rest = parts.sum() - measured_tex
    tex = spec.colour_routine
    return "\n".join([
        "the article's additive rule (octave clocks x octaves + texture clocks; each term "
        "per span length,",
        f"  timed warm on a span of that length: SIMD_Octave_UV with 1 octave, {tex}):",
        f"  rule: {spec.octaves} x {octave:,.0f} + {texture:,.0f} = {rule:,.0f} clocks per "
        "frame (mean)",
        f"  measured octave + texture in the frames: {measured_tex:,.0f} (the rule is "
        f"{100 * (rule - measured_tex) / measured_tex:+.1f}% off)",
        f"  what the rule leaves out (perspective set-up, Z-buffer, lighting, ftol, pass): "
        f"{rest:,.0f} = {100 * rest / parts.sum():.1f}% of the frame",
        f"  rule / whole frame: {rule / parts.sum():.2f}"])
