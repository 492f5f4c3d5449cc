"""The frame budget: the software thread's clocks per frame on the P55C model, and what
they mean at 233 MHz.

Only the software thread is timed (the asm of `asm/kernels/scene.asm`: the span set-up's
fast_ftol conversions and the scene passes); the hardware thread's floor and sky are the
3-D card's work. The article's context: a Pentium with MMX at 233 MHz, a frame every
1/30 s (the "30-60 frames per second required by future 3D applications"), so a 30 fps
frame has 233e6 / 30 = 7.77 M clocks, of which the procedural object takes its share.

How the clocks are estimated (`SoftwareTimer`): every call runs with a Trace. One full
P55C model (`pentsim.timing`, cold caches and an empty BTB at the first call, then
carrying its caches and predictor from call to call and frame to frame, as an animation
loop would) times every set-up call and every K-th scene-pass call (K = `--sample`);
the other pass calls replay their memory accesses into its data cache
(`pentsim.render.sampling.warm_data_cache`) so the next timed one sees the data cache a
full timing would have there. A frame's estimate is its timed calls' clocks plus its
untimed calls' instructions (known exactly: every call runs) times the clocks per
instruction of its timed pass calls (the run's first, cold call excluded when others
exist). With K = 1 every call is timed and the estimate is the model's measurement. The
error of K > 1 is measured by a second model that times every call of the first
`check_frames` frames (`pentsim scene` checks the first frame, or all with
--check-sample); on the frames it checks it costs what the sampling saves.

The model starts each call with an empty pipeline, so nothing carries from one call to
the next but caches and the BTB: the x87 -> MMX switch inside a triangle (its set-up
call, then its span calls) is not charged, nor the first x87 instruction after the
previous triangle's EMMS (38 and 58 clocks per triangle, some 600 a frame, next to a
few thousand per span).

The breakdown by routine charges each clock of a timed call to the routine of the
instruction that issued in it (from one issue to the next: a stall is charged to the
instruction before the one that waited, so a few clocks move across routine boundaries).
Routines: SIMD_Octave_UV (octave, all octaves), the _UV texture routines of the registry's
textures, perspSetup and
perspective_setup.asm, scanlineOut (the Z-buffer template), SIMD_Light and, for effect
#2, the memcpy16 that saves the turbulence (lighting), sceneSetup and _fast_ftol (ftol),
and the passes' own code (calls, passBegin's memset). Untimed calls are shared out in
the proportions of the timed ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

from pentsim.exec.machine import CallResult
from pentsim.kernels import registry
from pentsim.masm import Program
from pentsim.render.sampling import warm_data_cache
from pentsim.scene.geometry import Frame
from pentsim.timing import Options, make_model
from pentsim.timing.timeline import Timeline

MODEL = "full"
ARTICLE_MHZ = 233
TARGETS = (30, 60)  # fps budgets
ROUTINES = ("octave", "texture", "perspective set-up", "Z-buffer", "lighting", "ftol",
            "pass")
ROUTINE_LABELS = {
    "octave": "SIMD_Octave_UV (all octaves)",
    "texture": "texture ({tex})",
    "perspective set-up": "perspective set-up (perspSetup, perspective_setup)",
    "Z-buffer": "Z-buffer (scanlineOut: the article's sections #1-#4)",
    "lighting": "lighting (SIMD_Light{copy})",
    "ftol": "ftol (sceneSetup: fast_ftol x 10 per span)",
    "pass": "pass (its calls, passBegin's memset)",
}
PROC_ROUTINE = {
    "simd_octave_uv": "octave",
    **{f"{v.routine.lower()}_uv": "texture" for row in registry.rows() for v in row.variants},
    "perspsetup": "perspective set-up", "perspective_setup": "perspective set-up",
    "scanlineout": "Z-buffer",
    "simd_light": "lighting", "memcpy16": "lighting",
    "scenesetup": "ftol", "_fast_ftol": "ftol",
}


def fps(clocks: float, mhz: float = ARTICLE_MHZ) -> float:
    """Frames per second if a frame costs `clocks` at `mhz`."""
    return mhz * 1e6 / clocks if clocks else float("inf")


def budget_share(clocks: float, target_fps: float, mhz: float = ARTICLE_MHZ) -> float:
    """The fraction of a `target_fps` frame's clocks at `mhz` that `clocks` take."""
    return clocks * target_fps / (mhz * 1e6)


def routine_of(program: Program) -> np.ndarray:
    """The ROUTINES index of every instruction of `program` (by its PROC)."""
    pass_index = ROUTINES.index("pass")
    return np.array([ROUTINES.index(PROC_ROUTINE[i.proc.lower()])
                     if i.proc and i.proc.lower() in PROC_ROUTINE else pass_index
                     for i in program.instructions], dtype=np.int64)


def by_routine(timeline: Timeline, routine: np.ndarray) -> np.ndarray:
    """The timeline's clocks per routine: each issue slot owns the clocks up to the next
    one (the first also those before it), and a pair's go to its U instruction."""
    records = [r for r in timeline.records if r[2] == "U"]
    if not records:
        return np.zeros(len(ROUTINES), dtype=np.int64)
    clocks = np.array([r[3] for r in records] + [timeline.end], dtype=np.int64)
    owned = np.diff(clocks)
    owned[0] += clocks[0]
    which = routine[np.array([r[1].index for r in records])]
    return np.bincount(which, weights=owned, minlength=len(ROUTINES)).astype(np.int64)


@dataclass
class CallCost:
    """One call of the software thread: what it drew and what it cost."""

    kind: str  # "setup" or "span"
    pixels: int  # a span's Num_Pix (0 for a set-up call)
    records: int  # span records converted (a set-up call) or drawn (1)
    instructions: int
    clocks: int | None = None  # the sampling model's; None when not timed
    routines: np.ndarray | None = None  # its clocks per routine, when timed
    measured: int | None = None  # the checking model's (every call), when checking
    cold: bool = False  # the run's first call of its kind (cold caches, empty BTB)


@dataclass
class FrameCost:
    """One frame's calls, and the estimate of its clocks."""

    index: int
    spans: int
    pixels: int
    calls: list[CallCost] = field(default_factory=list)

    @property
    def instructions(self) -> int:
        return sum(c.instructions for c in self.calls)

    def _rate_pool(self) -> list[CallCost]:
        timed = [c for c in self.calls if c.kind == "span" and c.clocks is not None]
        warm = [c for c in timed if not c.cold]
        return warm or timed

    def _untimed_clocks(self) -> Fraction:
        pool = self._rate_pool()
        instr = sum(c.instructions for c in pool)
        untimed = sum(c.instructions for c in self.calls if c.clocks is None)
        return Fraction(sum(c.clocks for c in pool), instr) * untimed if instr else \
            Fraction(0)

    @property
    def clocks(self) -> int:
        """The estimate: timed calls' clocks plus the untimed calls' instructions at the
        timed pass calls' clocks per instruction (exact when every call was timed)."""
        timed = sum(c.clocks for c in self.calls if c.clocks is not None)
        return timed + round(self._untimed_clocks())

    @property
    def measured(self) -> int | None:
        """Every call timed (the checking model), or None when not checked."""
        if any(c.measured is None for c in self.calls):
            return None
        return sum(c.measured for c in self.calls)

    @property
    def timed_calls(self) -> int:
        return sum(c.clocks is not None for c in self.calls)

    def routines(self) -> np.ndarray:
        """The estimate by routine (float; sums to `clocks`)."""
        out = np.zeros(len(ROUTINES), dtype=np.float64)
        for c in self.calls:
            if c.routines is not None:
                out += c.routines
        pool = self._rate_pool()
        share = sum((c.routines for c in pool), np.zeros(len(ROUTINES)))
        if share.sum():
            out += float(self._untimed_clocks()) * share / share.sum()
        return out


class SoftwareTimer:
    """Times the software thread's calls on the P55C model as `SoftwareThread.draw`
    makes them (it is the draw's observer). `k`: time every k-th scene-pass call (1:
    all); `check_frames`: also time every call of the first so many frames with a second
    model, to measure the error (0: none)."""

    def __init__(self, program: Program, k: int = 1, check_frames: int = 0,
                 options: Options | None = None):
        if k < 1:
            raise ValueError(f"sample every k-th span call: k >= 1, not {k}")
        self.k = k
        self.model = make_model(MODEL, program, options)
        self.check_frames = check_frames if k > 1 else 0
        self.check_model = make_model(MODEL, program, options) if self.check_frames else None
        self.routine = routine_of(program)
        self.frames: list[FrameCost] = []
        self._spans_seen = 0
        self._kinds_seen: set[str] = set()

    def begin_frame(self, frame: Frame) -> None:
        self.frames.append(FrameCost(frame.index, frame.span_count, frame.pixels))

    def _cost(self, kind: str, result: CallResult, pixels: int, records: int,
              timed: bool) -> None:
        trace = result.trace
        if trace is None:
            raise ValueError("the software thread must run with trace=True to be timed")
        cost = CallCost(kind, pixels, records, result.steps,
                        cold=kind not in self._kinds_seen)
        self._kinds_seen.add(kind)
        if timed:
            timeline = self.model.run(trace)
            cost.clocks = timeline.clocks
            cost.routines = by_routine(timeline, self.routine)
        else:
            warm_data_cache(self.model, trace)
        if self.check_model is not None and len(self.frames) <= self.check_frames:
            cost.measured = self.check_model.run(trace).clocks
        elif self.k == 1:
            cost.measured = cost.clocks
        self.frames[-1].calls.append(cost)

    def setup(self, result: CallResult, records: int) -> None:
        self._cost("setup", result, 0, records, timed=True)

    def span(self, result: CallResult, pixels: int) -> None:
        timed = self._spans_seen % self.k == 0
        self._spans_seen += 1
        self._cost("span", result, pixels, 1, timed)


# ---- the numbers a report shows ------------------------------------------------------------
@dataclass(frozen=True)
class Budget:
    """A run's frames and how they fit a frame at `mhz`."""

    frames: tuple[FrameCost, ...]
    k: int
    mhz: float = ARTICLE_MHZ

    @property
    def clocks(self) -> np.ndarray:
        return np.array([f.clocks for f in self.frames], dtype=np.int64)

    @property
    def mean_clocks(self) -> float:
        return float(self.clocks.mean()) if self.frames else 0.0

    @property
    def worst(self) -> FrameCost:
        return max(self.frames, key=lambda f: f.clocks)

    @property
    def checked(self) -> list[FrameCost]:
        """The frames whose every call was timed too (all of them when k = 1)."""
        return [f for f in self.frames if f.measured is not None]

    def error(self) -> float | None:
        """(estimate - measured) / measured over the checked frames, None if there are
        none."""
        checked = self.checked
        total = sum(f.measured for f in checked)
        if not checked:
            return None
        return (sum(f.clocks for f in checked) - total) / total if total else 0.0

    def routines(self) -> np.ndarray:
        """Mean clocks per frame by routine."""
        return sum((f.routines() for f in self.frames), np.zeros(len(ROUTINES))) / \
            max(len(self.frames), 1)


class RuleTable:
    """The article's additive rule for a frame: "start out by adding in the amount of
    clocks required for the SIMD_Octave() function. Multiply this by the number of
    octaves of noise used. Then add in the appropriate clock value for marble, wood".

    Its terms are measured per span length, as the article's table gives them: for the
    first span of each length met, SIMD_Octave_UV with one octave and the scene's texture
    routine (on the turbulence of the scene's octaves) are each timed as the second of two
    identical calls on a fresh full model (warm, the steady state of a render, as a
    frame's spans mostly are), on that span's own coordinates (sceneSetup and perspSetup
    run first, untimed). A frame's rule is then the sum over its spans of
    octaves x octave(n) + texture(n); spans of 0 pixels call neither."""

    def __init__(self, thread, options: Options | None = None):
        self.thread = thread  # a SoftwareThread with trace=True
        self.options = options
        self.octave: dict[int, int] = {}
        self.texture: dict[int, int] = {}
        m = thread.machine
        self._turb, self._uv = m.address("turbulenceBuf"), m.address("uv_out")
        self._tex = thread.spec.colour_routine

    def _warm(self, entry: str, args: list[int], words: np.ndarray) -> int:
        model = make_model(MODEL, self.thread.program, self.options)
        m = self.thread.machine
        for _ in range(2):
            m.write(self._turb, words)
            timeline = model.run(m.call(entry, args).trace)
        return timeline.clocks

    def _measure(self, span: np.void) -> None:
        n = int(span["n"])
        aligned = (n + 3) & ~3
        thread, m = self.thread, self.thread.machine
        m.write(thread.records, thread.records_of(np.array([span])))
        m.call("sceneSetup", [thread.records, 1])
        m.call("perspSetup", [thread.records + thread.layout.ints, aligned])
        zeros = np.zeros(aligned, dtype=np.uint16)
        quads = aligned // 4
        self.octave[n] = self._warm("SIMD_Octave_UV", [self._uv, quads, self._turb, 1], zeros)
        m.write(self._turb, zeros)
        m.call("SIMD_Octave_UV", [self._uv, quads, self._turb, thread.spec.octaves])
        words = m.read(self._turb, 2 * aligned, dtype=np.uint16)
        words[0] = words[1]
        self.texture[n] = self._warm(self._tex, [self._uv, aligned], words)

    def frame(self, frame: Frame) -> tuple[int, int]:
        """(octave(n) summed over the frame's spans, texture(n) summed)."""
        octave = texture = 0
        for spans in frame.spans:
            for span in spans:
                n = int(span["n"])
                if n == 0:
                    continue
                if n not in self.octave:
                    self._measure(span)
                octave += self.octave[n]
                texture += self.texture[n]
        return octave, texture


def how_timed(k: int) -> str:
    """One line that says how the clocks were obtained."""
    if k == 1:
        return ("P55C full model, every call timed (the run's first call cold, then "
                "caches and BTB carried over)")
    return (f"P55C full model, every set-up call and 1 in {k} scene-pass calls timed, the "
            "others warming its data cache and scaled by instructions")


def routine_labels(colour_routine: str, effect: int) -> list[str]:
    copy = " and the turbulence copy" if effect == 2 else ""
    return [ROUTINE_LABELS[r].format(tex=colour_routine, copy=copy) for r in ROUTINES]


__all__ = ["ARTICLE_MHZ", "MODEL", "ROUTINES", "TARGETS", "Budget", "CallCost", "FrameCost",
           "RuleTable", "SoftwareTimer", "budget_share", "by_routine", "fps", "how_timed",
           "routine_labels", "routine_of"]
