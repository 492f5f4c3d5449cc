"""`pentsim chart scene`: fps at 233 MHz against the object's screen size, per texture and
octave count, and the answer to the article's question: how big can a procedurally
textured object be at 30 fps on a 233 MHz Pentium MMX?

A curve is too many frames to simulate (a 400-pixel cube is about 3 M instructions a
frame, and a curve has a hundred sizes), so each (texture, octaves) gets a span cost
model fitted to timed spans, and the sizes are drawn from the geometry alone:

1. Calibrate: draw CALIBRATION_POSES frames of the scene at each CALIBRATION_SIZES object
   size with the asm, timed on the P55C model as `pentsim scene --sample K` times them
   (every set-up call and 1 in CALIBRATION_K scene-pass calls; `pentsim.scene.budget`),
   and check each frame against the twin.
2. Fit: a scene pass's clocks are a least-squares fit over the timed passes of
   a + b q + c e + d [e > 0] + f [n = 0], where n is its pixels, q = ceil(n / 4) its
   groups of four (the octave, texture and lighting loops run over them) and e = n mod 4
   its end pixels (the Z-buffer's section #4); a set-up call's clocks are s + t r for r
   records (ten fast_ftol each). These are the loops of the code, not a guess at its
   shape; the fit's residual is in the CSV.
3. Predict: for every size on the grid and POSES poses of the turn, rasterise the frame
   (`pentsim.scene.geometry`, the same spans the asm would draw) and sum the model over
   its spans and triangles. A curve point is the slowest pose (a frame budget must hold
   for every frame); the mean pose is in the CSV.
4. Check: for the CHECKS (texture, octaves, size) of the curves drawn, among them one
   near marble's 30 fps answer, draw the slowest pose with the asm and time every call
   (no sampling), and compare with the prediction (CSV rows `check`, markers on the
   chart).

The answer for a curve is the largest size on the grid whose slowest frame fits 1/30 s
(and 1/60 s) at 233 MHz: 7.77 M (3.88 M) clocks of the software thread. Screen 640x480
by default, the article's resolution; the texture is drawn as `pentsim scene` draws it
(perspective pass, lighting effect #1, Z-buffer; the batched engine, whose clocks are the
scalar engine's). The curves are over one kernel set (`--kernels`, the tuned kernels by
default); the (texture, octaves) in COMPARE (`--compare`) get a second curve, calibrated
the same way over the other set (by default marble with 3 octaves over the kernels as
first written, asm/kernels/first/scene.asm: what the tuning bought). Deterministic.
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pentsim.charts import pyplot
from pentsim.inputs import whole_number
from pentsim.kernels import registry
from pentsim.masm.errors import PentsimError
from pentsim.render.command import MAX_OCTAVES, parse_size
from pentsim.scene import geometry, hardware, twin
from pentsim.scene.batched import software_thread
from pentsim.scene.budget import (
    ARTICLE_MHZ,
    TARGETS,
    CallCost,
    FrameCost,
    SoftwareTimer,
    budget_share,
    fps,
)
from pentsim.scene.software import load_scene

SIZE = (640, 480)
TEXTURES = geometry.textures()
OCTAVES = (1, 2, 3, 4, 5)
LIGHTING = 1
SIZE_STEP = 4
POSES = 12
CALIBRATION_SIZES = (64, 160)
CALIBRATION_POSES = (1,)
CALIBRATION_K = 4
CHECKS = (("marble", 3, 48), ("marble", 3, 128), ("marble", 3, 352), ("wood", 3, 48),
          ("wood", 3, 128))
COMPARE = (("marble", 3),)  # curves also drawn over the other kernel set
CSV_NAME, PNG_NAME = "scene_chart.csv", "scene_chart.png"
CSV_COLUMNS = ("kind", "texture", "octaves", "kernels", "object_size", "pose", "spans",
               "pixels",
               "clocks", "clocks_mean", "fps_233", "fps_233_mean", "share_30fps",
               "share_60fps", "measured_clocks", "error_pct", "note")
Progress = Callable[[str], None]


def features(n: np.ndarray) -> np.ndarray:
    """The span model's columns for spans of n pixels: 1, groups, end pixels, [e > 0],
    [n = 0]."""
    n = np.asarray(n, dtype=np.int64)
    e = n % 4
    return np.column_stack([np.ones(len(n)), -(-n // 4), e, e > 0, n == 0]).astype(float)


@dataclass(frozen=True)
class CostModel:
    """Clocks of a scene pass by its pixels, and of a set-up call by its records."""

    span: np.ndarray  # coefficients of `features`
    setup: np.ndarray  # s, t
    residual_pct: float  # RMS of (fit - timed) / timed over the calibration passes
    samples: int

    def frame_clocks(self, frame: geometry.Frame) -> float:
        spans = features(frame.lengths()) @ self.span if frame.span_count else 0.0
        setups = sum(self.setup[0] + self.setup[1] * len(s) for s in frame.spans)
        return float(np.sum(spans) + setups)


def fit(calls: Sequence[CallCost]) -> CostModel:
    """Least squares over the timed calls (see the module docstring)."""
    passes = [c for c in calls if c.kind == "span" and c.clocks is not None and not c.cold]
    setups = [c for c in calls if c.kind == "setup" and c.clocks is not None and not c.cold]
    if len(passes) < 5 or len(setups) < 2:
        raise PentsimError("too few timed calls to fit the span cost model",
                           "calibrate with larger objects or more poses")
    x = features(np.array([c.pixels for c in passes]))
    y = np.array([c.clocks for c in passes], dtype=float)
    span, *_ = np.linalg.lstsq(x, y, rcond=None)
    r = np.array([c.records for c in setups], dtype=float)
    s = np.array([c.clocks for c in setups], dtype=float)
    setup, *_ = np.linalg.lstsq(np.column_stack([np.ones(len(r)), r]), s, rcond=None)
    residual = float(np.sqrt(np.mean(((x @ span - y) / y) ** 2)))
    return CostModel(span, setup, 100.0 * residual, len(passes))


@dataclass
class Drawn:
    """Frames drawn and timed by the asm, and their pixels that differ from the twin."""

    frames: list[FrameCost] = field(default_factory=list)
    mismatches: int = 0

    @property
    def calls(self) -> list[CallCost]:
        return [c for f in self.frames for c in f.calls]


def draw_and_time(spec: geometry.SceneSpec, poses: Sequence[int], k: int,
                  progress: Progress | None = None,
                  kernels: str = registry.DEFAULT_KERNELS) -> Drawn:
    """Draw `poses` of `spec` with the asm over the kernel set `kernels` (the batched
    engine), timed (1 in k passes), each compared with the twin."""
    cam = geometry.camera(spec)
    background = hardware.draw(cam, geometry.object_centre(spec, cam))
    thread = software_thread(spec, "batched", load_scene(kernels), trace=True)
    timer = SoftwareTimer(thread.program, k)
    out = Drawn()
    for pose in poses:
        if progress is not None:
            progress(f"{spec.texture}, {spec.octaves} octave{'s' * (spec.octaves > 1)}, "
                     f"{spec.object_size} px, pose {pose}, {kernels} kernels")
        work = geometry.frame(spec, pose, cam)
        screen, zbuf = (a.copy() for a in background)
        drawn, _ = thread.draw(work, screen, zbuf, timer)
        twin.draw(spec, work, screen, zbuf)
        out.mismatches += int(np.count_nonzero(drawn != screen))
    out.frames = timer.frames
    return out


@dataclass(frozen=True)
class Curve:
    texture: str
    octaves: int
    kernels: str  # the kernel set (registry.KERNEL_SETS)
    sizes: np.ndarray
    worst: np.ndarray  # clocks of the slowest pose per size
    mean: np.ndarray
    worst_pose: np.ndarray
    spans: np.ndarray  # of the slowest pose
    pixels: np.ndarray  # mean object pixels per frame
    model: CostModel

    def answer(self, target: float, mhz: float = ARTICLE_MHZ) -> int | None:
        """The largest size whose slowest frame fits a `target` fps frame at `mhz`."""
        fits = self.sizes[self.worst <= mhz * 1e6 / target]
        return int(fits.max()) if len(fits) else None

    @property
    def label(self) -> str:
        first = ", as first written" if self.kernels != registry.DEFAULT_KERNELS else ""
        return f"{self.texture}, {self.octaves} octave{'s' * (self.octaves > 1)}{first}"


@dataclass(frozen=True)
class Check:
    """A prediction beside the asm's frame with every call timed."""

    texture: str
    octaves: int
    size: int
    pose: int
    pixels: int
    predicted: int
    measured: int
    kernels: str = registry.DEFAULT_KERNELS

    @property
    def error_pct(self) -> float:
        return 100.0 * (self.predicted - self.measured) / self.measured


@dataclass(frozen=True)
class SceneChart:
    curves: list[Curve]
    checks: list[Check]
    mismatches: int
    width: int
    height: int


def _geometry(width: int, height: int, sizes: Sequence[int], texture: str,
              poses: int) -> dict[int, list[geometry.Frame]]:
    out = {}
    for size in sizes:
        spec = geometry.SceneSpec(width=width, height=height, frames=poses,
                                  object_size=size, texture=texture)
        cam = geometry.camera(spec)
        out[size] = [geometry.frame(spec, pose, cam) for pose in range(poses)]
    return out


def chart_scene(out: Path, size: tuple[int, int] = SIZE, textures: Sequence[str] = TEXTURES,
                octaves: Sequence[int] = OCTAVES, sizes: Sequence[int] | None = None,
                poses: int = POSES, calibration: Sequence[int] | None = None,
                checks: Sequence[tuple[str, int, int]] | None = None,
                progress: Progress | None = None, kernels: str = registry.DEFAULT_KERNELS,
                compare: Sequence[tuple[str, int]] = COMPARE
                ) -> tuple[Path, Path, SceneChart]:
    """Calibrate, predict and check every curve over the kernel set `kernels`, and the
    `compare` (texture, octaves) over the other set too; write the CSV and the PNG in
    `out`. `calibration` and `checks` default to CALIBRATION_SIZES and CHECKS (a check
    runs if its curve is drawn over `kernels` and its size fits)."""
    width, height = size
    calibration = calibration or CALIBRATION_SIZES
    checks_asked = CHECKS if checks is None else checks
    largest = geometry.max_object_size(width)
    grid = list(sizes) if sizes is not None else \
        list(range(2 * SIZE_STEP, min(largest, height) + 1, SIZE_STEP))
    curves, checks, mismatches = [], [], 0
    for texture in textures:
        frames = _geometry(width, height, grid, texture, poses)
        for n_oct in octaves:
            sets = [kernels] + [other_kernels(kernels)] * ((texture, n_oct) in compare)
            for kset in sets:
                calls: list[CallCost] = []
                for cal in calibration:
                    spec = geometry.SceneSpec(width=width, height=height, frames=poses,
                                              object_size=cal, texture=texture,
                                              octaves=n_oct, lighting=LIGHTING)
                    drawn = draw_and_time(spec, CALIBRATION_POSES, CALIBRATION_K, progress,
                                          kset)
                    calls += drawn.calls
                    mismatches += drawn.mismatches
                curve = _curve(texture, n_oct, kset, frames, fit(calls))
                curves.append(curve)
                if kset != kernels:
                    continue  # the checks are the main set's curves'
                for cs in (s for t, o, s in checks_asked if (t, o) == (texture, n_oct)):
                    if cs <= largest:
                        check, bad = _check(curve, width, height, cs, poses, progress)
                        checks.append(check)
                        mismatches += bad
    chart = SceneChart(curves, checks, mismatches, width, height)
    try:
        out.mkdir(parents=True, exist_ok=True)
        csv_path, png_path = out / CSV_NAME, out / PNG_NAME
        write_csv(chart, csv_path)
        draw(chart, png_path)
    except OSError as e:
        raise PentsimError(f"cannot write in {out}: {e.strerror}") from None
    return png_path, csv_path, chart


def other_kernels(kernels: str) -> str:
    """The kernel set a comparison curve is drawn over: the one that is not `kernels`."""
    return next(k for k in registry.KERNEL_SETS if k != kernels)


def _curve(texture: str, n_oct: int, kernels: str, frames: dict[int, list[geometry.Frame]],
           model: CostModel) -> Curve:
    sizes = np.array(sorted(frames))
    clocks = np.array([[model.frame_clocks(f) for f in frames[s]] for s in sizes])
    worst_pose = clocks.argmax(axis=1)
    return Curve(texture, n_oct, kernels, sizes, clocks.max(axis=1), clocks.mean(axis=1),
                 worst_pose,
                 np.array([frames[s][p].span_count for s, p in zip(sizes, worst_pose,
                                                                  strict=True)]),
                 np.array([np.mean([f.pixels for f in frames[s]]) for s in sizes]), model)


def _check(curve: Curve, width: int, height: int, size: int, poses: int,
           progress: Progress | None) -> tuple[Check, int]:
    """Draw the slowest pose at `size` with every call timed; the prediction beside it
    (and the pixels that differ from the twin)."""
    spec = geometry.SceneSpec(width=width, height=height, frames=poses, object_size=size,
                              texture=curve.texture, octaves=curve.octaves,
                              lighting=LIGHTING)
    cam = geometry.camera(spec)
    predicted = [curve.model.frame_clocks(geometry.frame(spec, p, cam)) for p in range(poses)]
    pose = int(np.argmax(predicted))
    drawn = draw_and_time(spec, (pose,), 1, progress, curve.kernels)
    timed = drawn.frames[0]
    return Check(curve.texture, curve.octaves, size, pose, timed.pixels,
                 round(predicted[pose]), timed.clocks, curve.kernels), drawn.mismatches


def write_csv(chart: SceneChart, path: Path) -> None:
    with path.open("w", newline="") as fh:
        out = csv.DictWriter(fh, CSV_COLUMNS, restval="", lineterminator="\n")
        out.writeheader()
        for c in chart.curves:
            curve = {"texture": c.texture, "octaves": c.octaves, "kernels": c.kernels}
            for i, s in enumerate(c.sizes):
                w = c.worst[i]
                out.writerow({**curve, "kind": "curve", "object_size": s,
                              "pose": c.worst_pose[i], "spans": c.spans[i],
                              "pixels": f"{c.pixels[i]:.0f}", "clocks": f"{w:.0f}",
                              "clocks_mean": f"{c.mean[i]:.0f}", "fps_233": f"{fps(w):.2f}",
                              "fps_233_mean": f"{fps(c.mean[i]):.2f}",
                              "share_30fps": f"{budget_share(w, 30):.4f}",
                              "share_60fps": f"{budget_share(w, 60):.4f}"})
            for t in TARGETS:
                a = c.answer(t)
                out.writerow({**curve, "kind": "answer",
                              "object_size": a if a is not None else "",
                              "note": f"largest object at {t} fps, {ARTICLE_MHZ} MHz "
                                      "(slowest pose)"})
            m = c.model
            terms = zip(m.span, ("", "groups", "end px", "[end px]", "[empty]"), strict=True)
            out.writerow({**curve, "kind": "model", "spans": m.samples,
                          "error_pct": f"{m.residual_pct:.2f}",
                          "note": "span clocks = " + " + ".join(f"{v:.1f} {name}".rstrip()
                                                                 for v, name in terms)
                          + f"; set-up = {m.setup[0]:.1f} + {m.setup[1]:.1f} records"})
        for k in chart.checks:
            out.writerow({"kind": "check", "texture": k.texture, "octaves": k.octaves,
                          "kernels": k.kernels, "object_size": k.size,
                          "pose": k.pose, "pixels": k.pixels, "clocks": k.predicted,
                          "measured_clocks": k.measured, "error_pct": f"{k.error_pct:.2f}",
                          "note": "prediction vs every call timed"})


def draw(chart: SceneChart, path: Path) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 6.4))
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, max(len(OCTAVES), 1)))
    styles = dict(zip(dict.fromkeys(c.texture for c in chart.curves),
                      ("-", "--", ":", "-."), strict=False))
    for c in chart.curves:
        a30, a60 = c.answer(30), c.answer(60)
        label = f"{c.label}: 30 fps up to {a30 or '-'} px, 60 fps up to {a60 or '-'} px"
        colour = colours[(c.octaves - 1) % len(colours)]
        first = c.kernels != registry.DEFAULT_KERNELS
        ax.plot(c.sizes, [fps(w) for w in c.worst], "-." if first else styles[c.texture],
                color=colour, lw=1.1 if first else 1.6, label=label)
        for a in (a30, a60):
            if a is not None:
                ax.plot([a], [fps(c.worst[c.sizes == a][0])], "|", color=colour, ms=9,
                        mew=1.5)
    for k in chart.checks:
        ax.plot([k.size], [fps(k.measured)], "o", mfc="none", color="k", ms=7)
    if chart.checks:
        ax.plot([], [], "o", mfc="none", color="k", label="checks: the slowest pose drawn, "
                                                          "every call timed")
    for t in TARGETS:
        ax.axhline(t, color="crimson", lw=1, ls=":")
        ax.text(ax.get_xlim()[0], t, f" {t} fps", color="crimson", va="bottom", fontsize=8)
    ax.set_yscale("log")
    ax.set(xlabel=f"object size on a {chart.width}x{chart.height} screen (diameter of its "
                  "bounding sphere, pixels)",
           ylabel=f"frames per second at {ARTICLE_MHZ} MHz (slowest pose of the turn)",
           title="How big can a procedurally textured object be at 30 fps on a "
                 f"{ARTICLE_MHZ} MHz Pentium MMX?\n(the software thread on pentsim's P55C "
                 "model: perspective, lighting #1, Z-buffer, fast_ftol set-up)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def answers_text(chart: SceneChart) -> str:
    lines = [f"How big can a procedurally textured object be at 30 fps on a {ARTICLE_MHZ} MHz "
             f"Pentium MMX? ({chart.width}x{chart.height}, slowest pose of the turn)"]
    width = max((len(c.label) for c in chart.curves), default=0) + 1
    for c in chart.curves:
        a30, a60 = c.answer(30), c.answer(60)
        lines.append(f"  {c.label:<{width}} 30 fps: up to {a30 or '-'} px   60 fps: up to "
                     f"{a60 or '-'} px   (fit residual {c.model.residual_pct:.1f}%)")
    for k in chart.checks:
        lines.append(f"  check {k.texture}, {k.octaves} octaves, {k.size} px (pose {k.pose}): "
                     f"predicted {k.predicted:,} clocks, every call timed {k.measured:,} "
                     f"({k.error_pct:+.1f}%)")
    return "\n".join(lines)


# ---- the command ------------------------------------------------------------------------------
def _command(args: argparse.Namespace) -> int:
    def progress(what: str) -> None:
        print(f"pentsim chart scene: drawing {what}", file=sys.stderr, flush=True)

    png, csv_path, chart = chart_scene(Path(args.out), parse_size(args.size),
                                       _textures(args.textures), _octaves(args.octaves),
                                       poses=whole_number(args.poses, "--poses", 1, 360),
                                       progress=progress, kernels=args.kernels,
                                       compare=_compare(args.compare))
    print(answers_text(chart))
    print(f"wrote {png}")
    print(f"wrote {csv_path} (the data the chart is drawn from)")
    if chart.mismatches:
        print(f"error: {chart.mismatches} pixels differ between the asm and its twin",
              file=sys.stderr)
        return 1
    return 0


def _textures(text: str) -> tuple[str, ...]:
    names = tuple(t.strip().lower() for t in text.split(",") if t.strip())
    bad = [t for t in names if t not in TEXTURES]
    if bad or not names:
        raise PentsimError(f"--textures {text!r}: a comma-separated list of "
                           f"{', '.join(TEXTURES)}")
    return names


def _octaves(text: str) -> tuple[int, ...]:
    parts = [t.strip() for t in text.split(",") if t.strip()]
    if not parts or not all(p.isdigit() and 1 <= int(p) <= MAX_OCTAVES for p in parts):
        raise PentsimError(f"--octaves {text!r}: a comma-separated list of octave counts "
                           f"1..{MAX_OCTAVES}")
    return tuple(int(p) for p in parts)


def _compare(text: str) -> tuple[tuple[str, int], ...]:
    """--compare: "none", or a comma-separated list of TEXTURE:OCTAVES."""
    if text.strip().lower() == "none":
        return ()
    out = []
    for part in (t.strip().lower() for t in text.split(",") if t.strip()):
        texture, _, octaves = part.partition(":")
        if texture not in TEXTURES or not octaves.isdigit() or \
                not 1 <= int(octaves) <= MAX_OCTAVES:
            raise PentsimError(f"--compare {text!r}: none, or a comma-separated list of "
                               f"TEXTURE:OCTAVES ({', '.join(TEXTURES)}; 1..{MAX_OCTAVES} "
                               "octaves), e.g. marble:3")
        out.append((texture, int(octaves)))
    return tuple(out)


def add_scene_chart_parser(charts: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register `scene` under `pentsim chart` (pass this to
    `pentsim.charts.simulator.add_parser` as one of its `more`)."""
    p = charts.add_parser(
        "scene", help="fps at 233 MHz against object size, per texture and octave count",
        description="For marble and wood with 1-5 octaves, fit the clocks of the scene's "
                    "span calls on the P55C model from timed frames, predict the slowest "
                    "frame of a turn for every object size from the geometry, check the "
                    "prediction against fully timed frames, and chart fps at 233 MHz "
                    "against object size with the 30 and 60 fps lines and the largest "
                    "size that fits each. Writes scene_chart.png and the CSV it is drawn "
                    "from.")
    p.add_argument("--out", default="docs", metavar="DIR",
                   help="directory for scene_chart.png and .csv (default docs/)")
    p.add_argument("--size", default=f"{SIZE[0]}x{SIZE[1]}", metavar="WxH",
                   help=f"screen (default {SIZE[0]}x{SIZE[1]}, the article's resolution)")
    p.add_argument("--textures", default=",".join(TEXTURES), metavar="LIST",
                   help=f"textures to draw (default {','.join(TEXTURES)})")
    p.add_argument("--octaves", default=",".join(map(str, OCTAVES)), metavar="LIST",
                   help=f"octave counts to draw (default {','.join(map(str, OCTAVES))})")
    p.add_argument("--poses", default=str(POSES), metavar="N",
                   help=f"poses of the turn per size; a point is the slowest (default {POSES})")
    p.add_argument("--kernels", default=registry.DEFAULT_KERNELS,
                   choices=tuple(registry.KERNEL_SETS),
                   help="the kernel set of the curves and checks: tuned (default) or first "
                        "(as first written)")
    default = ",".join(f"{t}:{o}" for t, o in COMPARE)
    p.add_argument("--compare", default=default, metavar="LIST",
                   help="TEXTURE:OCTAVES curves drawn over the other kernel set too, or "
                        f"none (default {default}: what the tuning bought)")
    p.set_defaults(handler=_command)
    return p
