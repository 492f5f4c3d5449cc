"""The batched engine beside the scalar engine and unicorn, in one process, on the texture
passes and on a 640x480 3-octave marble frame.

Every workload is a frame drawn by `asm/kernels/passes.asm`'s passes, one call per span:

- batched: the whole frame, every scanline a lane of one batch (`BatchKernelMachine`);
- scalar: the pass calls of a sample of the frame's rows on `KernelMachine` (every K-th row,
  `--scalar-rows` of them; the whole frame at 22 s would only repeat the same rate);
- unicorn: the same sample's calls under unicorn (32-bit, the program's bytes and tables
  at their own addresses), counted with pentsim's instruction counts for those calls.

Each prints simulated instructions per second (instructions / wall time, the best of
`--repeat` runs, the engines interleaved so that they share the machine's load), the
ratios, and the batch's fallback: the share of lane-steps it ran lane by lane through the
scalar closures (the project wants it under 1 % on the texture passes), and how many
lanes' EFLAGS a rule without an array form computed lane by lane. The frame's pixels
from the batch are checked against the scalar engine's on the sampled rows and against the
exact twin. The frame line also gives the batched render's asm time and CPU time, against
the targets of issue 10 (at most 1.5 s of asm, at least 15x the scalar engine).

    python -m tools.bench_batch [--repeat R] [--scalar-rows N] [--size WxH] [--no-unicorn]
"""

from __future__ import annotations

import argparse
import struct
import time
from dataclasses import dataclass

import numpy as np

from pentsim.exec.compile import RETURN_SENTINEL
from pentsim.exec.machine import STACK_TOP
from pentsim.kernels.batched import BatchKernelMachine
from pentsim.kernels.harness import KernelMachine, pass_call, pass_memory
from pentsim.kernels.scene import Scene
from pentsim.reference import textures

FRAME_TARGET_S, FRAME_MOONSHOT_S, RATIO_TARGET, FALLBACK_LIMIT = 1.5, 0.5, 15.0, 0.01
PASSES = [("marble", False, False), ("marble", True, False), ("wood", False, False),
          ("wood", True, False), ("noise", False, False), ("fbm", True, False),
          ("marble", False, True)]  # (texture, perspective, zbuffer)


@dataclass
class Timing:
    instructions: int = 0
    seconds: float = float("inf")
    cpu: float = float("inf")

    def keep_best(self, instructions: int, seconds: float, cpu: float) -> None:
        self.instructions = instructions
        self.seconds, self.cpu = min(self.seconds, seconds), min(self.cpu, cpu)

    @property
    def rate(self) -> float:
        return self.instructions / self.seconds if self.seconds else 0.0


def _sample(scene: Scene, rows: int) -> list[int]:
    step = max(1, scene.height // rows)
    return list(range(0, scene.height, step))[:rows]


def _calls(scene: Scene, ys: list[int], km: KernelMachine) -> list[tuple[dict, str, list]]:
    """(memory, entry, args) of every pass call of rows `ys`, in order (KernelMachine's)."""
    out = []
    for y in ys:
        for span in scene.row_spans(y):
            z = km.zrow + 2 * span.x0 if scene.zbuffer else 0
            out.append((pass_memory(span, z),
                        *pass_call(scene, span, km.screen + 2 * span.x0)))
    return out


def run_scalar(scene: Scene, ys: list[int], km: KernelMachine) -> tuple[int, np.ndarray]:
    """The sampled rows on the scalar engine: instructions, and their pixels."""
    pixels = np.zeros((len(ys), scene.width), np.uint16)
    steps0 = km.steps
    background = scene.background() if scene.zbuffer else None
    zbuf = scene.initial_zbuf() if scene.zbuffer else None
    for k, y in enumerate(ys):
        if background is not None:
            km.machine.write(km.screen, background[y])
            km.machine.write(km.zrow, zbuf[y])
        for span in scene.row_spans(y):
            z = km.zrow + 2 * span.x0 if zbuf is not None else 0
            km.pass_span(scene, span, km.screen + 2 * span.x0, z)
        pixels[k] = km.machine.read(km.screen, 2 * scene.width, dtype=np.uint16)
    return km.steps - steps0, pixels


class UnicornPasses:
    """A KernelMachine's memory (segments, tables, stack, buffers) mapped into unicorn."""

    def __init__(self, km: KernelMachine):
        import unicorn as uc

        self.uc, self.km = uc, km
        self.mu = mu = uc.Uc(uc.UC_ARCH_X86, uc.UC_MODE_32)
        mapped: set[int] = set()
        for region in km.machine.memory.regions:
            first, last = region.base // 0x1000, (region.end + 0xFFF) // 0x1000
            for page in range(first, last):
                if page not in mapped:
                    mu.mem_map(page * 0x1000, 0x1000)
                    mapped.add(page)
            mu.mem_write(region.base, bytes(region.data))
        mu.mem_map(RETURN_SENTINEL & ~0xFFF, 0x1000)
        self.fninit()

    def fninit(self) -> None:
        """unicorn starts with FPCW 0, not FNINIT's 0x037F: run FNINIT once (DB E3)."""
        stub = 0x00200000
        self.mu.mem_map(stub, 0x1000)
        self.mu.mem_write(stub, b"\xdb\xe3")
        self.mu.emu_start(stub, stub + 2)

    def call(self, memory: dict, entry: str, args: list[int]) -> None:
        from unicorn import x86_const as X

        m = self.km.machine
        for name, value in memory.items():
            self.mu.mem_write(m.address(name), struct.pack("<I", value & 0xFFFFFFFF))
        words = [RETURN_SENTINEL, *(a & 0xFFFFFFFF for a in args)]
        esp = STACK_TOP - 4 * len(words)
        self.mu.mem_write(esp, struct.pack(f"<{len(words)}I", *words))
        self.mu.reg_write(X.UC_X86_REG_ESP, esp)
        start = m.program.instructions[m.entry_index(entry)].address
        self.mu.emu_start(start, RETURN_SENTINEL)


def _timed(fn):
    c, t = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t, time.process_time() - c


def bench(scene: Scene, rows: int, repeat: int, unicorn: bool) -> dict:
    """Time the three engines on `scene`, interleaved, best of `repeat`."""
    km = KernelMachine(scene.fmt)
    bk = BatchKernelMachine(scene.fmt)
    ys = _sample(scene, rows)
    calls = _calls(scene, ys, km)
    times = {"scalar": Timing(), "batched": Timing(), "unicorn": Timing()}
    engine = UnicornPasses(km) if unicorn else None
    batched = scalar_pixels = None
    for _ in range(repeat):
        scalar0 = bk.scalar_steps
        flags0 = bk.batch.state.flag_fallbacks if bk.batch is not None else 0
        (batched, _), wall, cpu = _timed(lambda: bk.render(scene))
        times["batched"].keep_best(batched.steps, wall, cpu)
        fallback = (bk.scalar_steps - scalar0) / batched.steps if batched.steps else 0.0
        flags = bk.batch.state.flag_fallbacks - flags0
        (steps, scalar_pixels), wall, cpu = _timed(lambda: run_scalar(scene, ys, km))
        times["scalar"].keep_best(steps, wall, cpu)
        if engine is not None:
            _, wall, cpu = _timed(lambda: [engine.call(*c) for c in calls])
            times["unicorn"].keep_best(steps, wall, cpu)
    exact, _ = textures.render(scene)
    assert batched is not None and scalar_pixels is not None
    return {"times": times, "fallback": fallback, "flags": flags, "rows": len(ys),
            "agree": bool(np.array_equal(batched.pixels[ys], scalar_pixels)),
            "twin": int(np.count_nonzero(batched.pixels != exact))}


def _describe(scene: Scene) -> str:
    parts = [f"{scene.texture} {scene.width}x{scene.height}", f"{scene.pass_octaves} oct"]
    if scene.perspective:
        parts.append("perspective")
    if scene.zbuffer:
        parts.append("Z-buffer")
    return ", ".join(parts)


def report(name: str, scene: Scene, out: dict, unicorn: bool) -> None:
    t = out["times"]
    print(f"{name}: {_describe(scene)}; scalar and unicorn on {out['rows']} of "
          f"{scene.height} rows")
    for engine in ("scalar", "batched", "unicorn"):
        if engine == "unicorn" and not unicorn:
            continue
        x = t[engine]
        print(f"  {engine:<8} {x.rate:>14,.0f} instructions/s  ({x.instructions:>11,} in "
              f"{x.seconds:7.3f} s wall, {x.cpu:7.3f} s CPU)")
    ratio = t["batched"].rate / t["scalar"].rate
    line = f"  batched / scalar {ratio:6.1f}x"
    if unicorn:
        line += f"   unicorn / batched {t['unicorn'].rate / t['batched'].rate:6.2f}x"
    print(line)
    print(f"  fallback (lane by lane): {100 * out['fallback']:.3f} % of lane-steps, "
          f"{out['flags']} EFLAGS evaluations; pixels: "
          f"{'same as scalar' if out['agree'] else 'DIFFER from scalar'} on the sampled "
          f"rows, {out['twin']} differ from the twin")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3, help="best of R runs (default 3)")
    parser.add_argument("--scalar-rows", type=int, default=24, metavar="N",
                        help="rows the scalar engine and unicorn run (default 24)")
    parser.add_argument("--size", default="256x128", metavar="WxH",
                        help="the texture-pass frames (default 256x128)")
    parser.add_argument("--no-unicorn", action="store_true", help="leave unicorn out")
    args = parser.parse_args()
    unicorn = not args.no_unicorn
    w, h = (int(x) for x in args.size.lower().split("x"))
    ok = True
    for texture, perspective, zbuffer in PASSES:
        scene = Scene(texture, w, h, octaves=3, perspective=perspective, zbuffer=zbuffer)
        out = bench(scene, min(args.scalar_rows, h), args.repeat, unicorn)
        report("texture pass", scene, out, unicorn)
        ok &= out["fallback"] < FALLBACK_LIMIT and out["agree"] and not out["twin"]
    frame = Scene("marble", 640, 480, octaves=3)
    out = bench(frame, args.scalar_rows, args.repeat, unicorn)
    report("frame", frame, out, unicorn)
    t = out["times"]
    ratio = t["batched"].rate / t["scalar"].rate
    print(f"frame: the asm of the 640x480 3-octave marble took {t['batched'].seconds:.3f} s "
          f"wall ({t['batched'].cpu:.3f} s CPU) on the batched engine: target "
          f"{FRAME_TARGET_S} s, moonshot {FRAME_MOONSHOT_S} s; {ratio:.1f}x the scalar engine "
          f"(target {RATIO_TARGET:.0f}x)")
    ok &= t["batched"].seconds <= FRAME_TARGET_S and ratio >= RATIO_TARGET
    ok &= out["agree"] and not out["twin"]
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
