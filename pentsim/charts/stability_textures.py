"""Where the texture passes stop working: Num_Pix past turbulenceBuf, and octave sums that
outgrow their 16-bit lanes. Companion to `pentsim.charts.stability` (the article's
Z-buffer, perspective and fast_ftol methods), built the same way: each sweep runs the asm
(`asm/kernels/passes.asm` through `pentsim.kernels.harness`), tests/charts/
test_stability_textures.py asserts the breaking points derived by hand, and
tools/stability_texture_figures.py draws docs/stability_turbulence_overrun.png and
docs/stability_octave_overflow.png from these functions.

**Num_Pix > 1024.** Listing 1 declares `static unsigned __int16 turbulenceBuf[1024]` and
clears `alignPixNum = (Num_Pix + 3) & 0xFFFFFFFC` words of it (kept to 16 bits: its type is
unsigned __int16). From Num_Pix = 1025 (alignPixNum 1028) the memset, SIMD_Octave and the
texture routine write past the end. pentsim faults on any access outside every memory
region; passes.asm keeps turbulenceBuf alone in its own segment (_BSS, where MSVC puts such
a static), so the first word past it is unmapped and the memset's MOVQ faults there, naming
turbulenceBuf+0x800. (When it sat inside _DATA, followed by z_buffer, z_start, dz and
SIMD_Octave's constants, the overrun landed in them without a fault, and a colour word over
z_buffer sent scanlineOut into the Z-buffer template with a wild pointer; `overrun_case`
still lists anything an overrun changes, so a layout that regresses shows it.)

**Octave sums.** octave_quad.inc adds each octave into the buffer with PADDW, which wraps
(PADDSW would saturate at 7FFFh, PADDUSW at FFFFh). Octave o adds |n| >> (5 + o) with
|n| <= 5793 (0.707 in Q13), so N octaves add at most sum(5793 >> (5 + o)) <= 357, and
octaves from o = 8 add nothing (5793 >> 13 = 0): no octave count can reach 2^15, let alone
2^16. Amplitude is the start of that shift: `gain_program(s)` is passes.asm with octave 0
shifted by s instead of 5 (gain 2^(5 - s)); even s = 0 (32 times the design) stays under
sum(5793 >> o) = 11580 < 2^15. What does saturate is the texture routines' clamp: wood and
marble index with min(t, 255) (PSUBUSW/PSUBW), so turbulence above 255 flattens. The 16-bit
wrap itself is reached only by a buffer that already holds a large value (the routine adds
to what is there: `wrap_probe`), and its visible effect is a hard edge where the clamp
sees a small number instead of a large one.
"""

from __future__ import annotations

import atexit
import dataclasses
import re
import shutil
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

from pentsim.exec.faults import ExecFault
from pentsim.kernels.batched import BatchKernelMachine
from pentsim.kernels.harness import KernelMachine, load_passes
from pentsim.kernels.scene import Scene
from pentsim.kernels.tables import tables
from pentsim.listings import asm_root
from pentsim.masm import Program, assemble
from pentsim.masm.errors import PentsimError
from pentsim.reference import lanes, noise
from pentsim.reference import textures as tex_ref

TURB_WORDS = 1024  # passes.asm: turbulenceBuf DW TURB_WORDS DUP(0)
TURB_BYTES = 2 * TURB_WORDS
NOISE_MAX = 5793  # |noise| <= 0.7071 in Q13 (simd_octave.asm's header)
DESIGN_SHIFT = 5  # octave 0 adds |n| >> 5: Q13 noise -> Q8 turbulence
TEXTURE_CLAMP = 255  # wood_index.inc / marble_index.inc: min(t, 255)
OVERRUN_CENTRE = (0.3, 0.7)  # off the lattice lines, so the words past 1024 are not 0
# The textures the overrun study runs, one per flat pass ("noise" is fbm's pass with one
# octave fixed, which the study's `octaves` would contradict).
OVERRUN_TEXTURES = ("wood", "marble", "fbm")


def align_pix(num_pix: int) -> int:
    """Listing 1's alignPixNum: (Num_Pix + 3) & 0xFFFFFFFC, as an unsigned __int16."""
    return (int(num_pix) + 3) & 0xFFFC


# ---- programs: the amplitude variants -----------------------------------------------------
_SHIFT_LINE = re.compile(r"^(\s+mov\s+DWORD PTR octShift, )5(\s*)$", re.M)


def turbulence_isolated(program: Program) -> bool:
    """Whether turbulenceBuf is the only data in its segment (an overrun leaves every region)."""
    turb = _symbol(program, "turbulencebuf")
    for seg in program.segments:
        if seg.base <= turb.value < seg.base + len(seg.data):
            return seg.base == turb.value and len(seg.data) == turb.length
    return False


def _symbol(program: Program, name: str):
    for s in program.symbols.values():
        if s.name.lower() == name and s.kind == "data":
            return s
    raise PentsimError(f"the program has no data symbol {name}")


@cache
def _scratch() -> Path:
    folder = Path(tempfile.mkdtemp(prefix="pentsim-variants-"))
    atexit.register(shutil.rmtree, folder, True)
    return folder


def _variant(name: str, patches: dict[str, object]) -> Program:
    """Assemble passes.asm from a copy of asm/ with `patches` (file -> text function)."""
    root = _scratch() / name
    if not root.exists():
        for part in ("kernels", "article"):
            shutil.copytree(asm_root() / part, root / part)
        for relative, patch in patches.items():
            path = root / relative
            path.write_text(patch(path.read_text()))  # type: ignore[operator]
    return assemble(root / "kernels" / "passes.asm")


def gain_source(text: str, start_shift: int) -> str:
    """simd_octave.asm with octave 0 shifted right by `start_shift` instead of 5 (both
    entries): every octave's amplitude times 2^(5 - start_shift)."""
    if not 0 <= start_shift <= 15:
        raise PentsimError(f"start shift {start_shift}: PSRLW counts 0..15 keep a value")
    new, count = _SHIFT_LINE.subn(rf"\g<1>{start_shift}\g<2>", text)
    if count != 2:
        raise PentsimError("simd_octave.asm no longer sets octShift to 5 in both entries")
    return new


@cache
def gain_program(start_shift: int) -> Program:
    """passes.asm whose SIMD_Octave starts at shift `start_shift` (5: the design itself)."""
    if start_shift == DESIGN_SHIFT:
        return load_passes()
    return _variant(f"shift{start_shift}",
                    {"kernels/simd_octave.asm": lambda t: gain_source(t, start_shift)})


# ---- Num_Pix past turbulenceBuf --------------------------------------------------------------
@dataclass(frozen=True)
class OverrunCase:
    """One pass call with Num_Pix = `num_pix` on a fresh machine.

    `fault` is the simulator's message (None: the call returned); `nearest` the symbol it
    names; `corrupted` the data symbols outside turbulenceBuf whose bytes the call changed
    although a 1024-pixel pass leaves them alone (what an overrun silently overwrote).
    `matches_twin` compares the screen words with the exact numpy twin when it returned.
    """

    texture: str
    num_pix: int
    fault: str | None
    nearest: str | None
    corrupted: tuple[str, ...]
    matches_twin: bool | None

    @property
    def align(self) -> int:
        return align_pix(self.num_pix)

    @property
    def names_turbulence(self) -> bool:
        return self.nearest is not None and self.nearest.lower().startswith("turbulencebuf")


def _snapshot(km: KernelMachine) -> dict[str, bytes]:
    return {s.name: km.machine.read(s.name) for s in km.machine.program.symbols.values()
            if s.kind == "data" and s.length}


def _pass_args(texture: str, num_pix: int, octaves: int, screen: int) -> tuple[list[int], Scene]:
    scene = Scene(texture, TURB_WORDS, 1, octaves=octaves, centre=OVERRUN_CENTRE)
    span = scene.row_spans(0)[0]
    # (wood: SIMD_Wood_Sqrt, the scene's default variant)
    args = [*span.args(False), num_pix, screen, octaves,
            *scene.kind.variant(scene.variant).pass_args]
    return args, scene


def _run_pass(program: Program, texture: str, num_pix: int, octaves: int
              ) -> tuple[KernelMachine, dict[str, bytes], str | None, str | None]:
    km = KernelMachine("565", program)
    for name in ("z_buffer", "z_start", "dz"):
        km.machine.write(name, np.zeros(1, np.uint32))
    before = _snapshot(km)
    args, scene = _pass_args(texture, num_pix, octaves, km.screen)
    fault = nearest = None
    try:
        km.call(scene.kind.pass_entry(perspective=False), args)
    except ExecFault as e:
        fault = e.render()
        found = re.search(r"\(nearest: ([^)]*)\)", fault)
        nearest = found.group(1) if found else None
    return km, before, fault, nearest


_WRITTEN: dict[tuple[int, str, int], tuple[Program, frozenset[str]]] = {}


def _legitimately_written(program: Program, texture: str, octaves: int) -> frozenset[str]:
    """The data symbols a 1024-pixel pass writes (its scratch variables), once per program."""
    key = (id(program), texture, octaves)
    if key not in _WRITTEN:  # (Programs are not hashable; the entry keeps this one alive)
        km, before, fault, _ = _run_pass(program, texture, TURB_WORDS, octaves)
        if fault:
            raise PentsimError(f"a {TURB_WORDS}-pixel pass faulted: {fault}")
        after = _snapshot(km)
        _WRITTEN[key] = (program, frozenset(n for n in before if before[n] != after[n]))
    return _WRITTEN[key][1]


def overrun_case(num_pix: int, texture: str = "marble", program: Program | None = None,
                 octaves: int = 1) -> OverrunCase:
    """Run one `texture` pass (its flat pass: woodPassMMX, marblePassMMX or
    turbulencePassMMX) with Num_Pix = `num_pix`, from the coordinates of a 1024-pixel
    scanline of the texture's scene (centred at OVERRUN_CENTRE texels)."""
    if texture not in OVERRUN_TEXTURES:
        raise PentsimError(f"texture {texture!r}: one of {', '.join(OVERRUN_TEXTURES)}")
    if num_pix < 0:
        raise PentsimError(f"Num_Pix {num_pix}: a pixel count is not negative")
    program = program or load_passes()
    km, before, fault, nearest = _run_pass(program, texture, num_pix, octaves)
    after = _snapshot(km)
    allowed = _legitimately_written(program, texture, octaves) | {"turbulenceBuf"}
    corrupted = tuple(n for n in before if before[n] != after[n] and n not in allowed)
    matches = None
    if fault is None and num_pix <= TURB_WORDS:
        _, scene = _pass_args(texture, num_pix, octaves, 0)
        span = scene.row_spans(0)[0]
        span = dataclasses.replace(span, n=num_pix)
        want = tex_ref.scanline(scene, span, tables("565"))
        got = km.machine.read(km.screen, 2 * num_pix, dtype=np.uint16)
        matches = bool(np.array_equal(got, want))
    return OverrunCase(texture, int(num_pix), fault, nearest, corrupted, matches)


def overrun_sweep(sizes, texture: str = "marble", program: Program | None = None,
                  octaves: int = 1) -> list[OverrunCase]:
    return [overrun_case(n, texture, program, octaves) for n in sizes]


def first_fault(cases: list[OverrunCase]) -> int | None:
    """The first Num_Pix (in the order given) whose pass faulted."""
    return next((c.num_pix for c in cases if c.fault is not None), None)


# ---- octave sums -----------------------------------------------------------------------------
STRIP_SCENE = Scene("marble", 256, 256)
STRIP_ROWS = (0, 64, 128, 192)  # four scanlines spread over the marble render


def sum_bound(octaves: int, start_shift: int = DESIGN_SHIFT) -> int:
    """The largest turbulence word N octaves can make: sum of 5793 >> (start_shift + o).
    Every word added is |n| >> s (odd pixels) or (|n1| >> 1) + (|n3| >> 1) >> s (even ones),
    both at most 5793 >> s."""
    return sum(NOISE_MAX >> (start_shift + o) for o in range(octaves))


@dataclass(frozen=True)
class OctaveSums:
    """SIMD_Octave over the strip (STRIP_ROWS of STRIP_SCENE, 256 pixels each)."""

    octaves: int
    start_shift: int
    words: np.ndarray  # (rows, 256) uint16: the asm's buffer
    twin: np.ndarray  # the same from pentsim.reference.noise, shift generalised

    @property
    def peak(self) -> int:
        return int(self.words.max())

    @property
    def bound(self) -> int:
        return sum_bound(self.octaves, self.start_shift)

    @property
    def clamped(self) -> float:
        """The fraction of words the texture clamp changes (t > 255)."""
        return float((self.words > TEXTURE_CLAMP).mean())


def twin_octave(u: int, v: int, du: int, dv: int, quads: int, octaves: int,
                start_shift: int = DESIGN_SHIFT, buf: np.ndarray | None = None) -> np.ndarray:
    """pentsim.reference.noise.simd_octave with octave o shifted by start_shift + o (the
    reference's own for start_shift = 5): the noise of each pixel from `octave_noise`,
    the even-pixel averages, the floors and PADDW's wrap as octave_quad.inc does them."""
    t = tables("565")
    out = np.zeros(4 * quads, np.int64) if buf is None else np.asarray(buf, np.int64).copy()
    k = np.arange(quads, dtype=np.int64)
    for o in range(octaves):
        uo, vo, duo, dvo = (lanes.u32(int(x) << o) for x in (u, v, du, dv))
        n_a = noise.octave_noise(t, lanes.u32(uo + duo + k * lanes.u32(4 * duo)),
                                 lanes.u32(vo + dvo + k * lanes.u32(4 * dvo)))
        n_b = noise.octave_noise(t, lanes.u32(uo + 3 * duo + k * lanes.u32(4 * duo)),
                                 lanes.u32(vo + 3 * dvo + k * lanes.u32(4 * dvo)))
        a, b = lanes.abs16(n_a), lanes.abs16(n_b)
        h_a, h_b = lanes.psrlw(a, 1), lanes.psrlw(b, 1)
        h_prev = np.concatenate([np.zeros(1, np.int64), h_b[:-1]])
        words = np.stack([h_prev + h_a, a, h_a + h_b, b], axis=-1).reshape(-1)
        out = lanes.u16(out + lanes.psrlw(words, start_shift + o))
    return out.astype(np.uint16)


def _strip_spans():
    return [STRIP_SCENE.row_spans(y)[0] for y in STRIP_ROWS]


def octave_sums(octaves: int, start_shift: int = DESIGN_SHIFT,
                km: KernelMachine | None = None, bias: int = 0) -> OctaveSums:
    """Run SIMD_Octave (of `gain_program(start_shift)`) over the strip, into a buffer
    holding `bias` in every word (0: as the passes memset it)."""
    km = km or KernelMachine("565", gain_program(start_shift))
    words, twin = [], []
    for span in _strip_spans():
        quads = span.n // 4
        buf = np.full(4 * quads, bias, np.uint16)
        words.append(km.octave(span.u, span.v, span.du, span.dv, quads, octaves, buf))
        twin.append(twin_octave(span.u, span.v, span.du, span.dv, quads, octaves,
                                start_shift, buf))
    return OctaveSums(octaves, start_shift, np.array(words), np.array(twin))


@dataclass(frozen=True)
class WrapProbe:
    """SIMD_Octave into a buffer preset to `bias`, beside the sums from a cleared one."""

    bias: int
    words: np.ndarray  # what the asm left
    sums: np.ndarray  # the turbulence alone (bias 0)

    @property
    def wrapped(self) -> np.ndarray:
        """Where bias + sum passed FFFFh."""
        return self.bias + self.sums.astype(np.int64) > 0xFFFF

    def as_paddw(self) -> np.ndarray:
        return ((self.bias + self.sums.astype(np.int64)) & 0xFFFF).astype(np.uint16)

    def as_paddusw(self) -> np.ndarray:
        return np.minimum(self.bias + self.sums.astype(np.int64), 0xFFFF).astype(np.uint16)

    def as_paddsw(self) -> np.ndarray:
        signed = (self.bias ^ 0x8000) - 0x8000 + self.sums.astype(np.int64)
        return (np.clip(signed, -0x8000, 0x7FFF) & 0xFFFF).astype(np.uint16)


def wrap_probe(bias: int, octaves: int = 3, km: KernelMachine | None = None) -> WrapProbe:
    if not 0 <= bias <= 0xFFFF:
        raise PentsimError(f"bias {bias}: a 16-bit word, 0..65535")
    km = km or KernelMachine("565")
    preset = octave_sums(octaves, km=km, bias=bias)
    clear = octave_sums(octaves, km=km)
    return WrapProbe(bias, preset.words, clear.words)


# ---- what it looks like ----------------------------------------------------------------------
def gain_image(texture: str, start_shift: int, width: int = 192, height: int = 48,
               octaves: int = 3, engine: str = "batched") -> np.ndarray:
    """A `texture` render (wood or marble) whose turbulence is 2^(5 - start_shift) times
    the design's, drawn by the passes of `gain_program(start_shift)` on `engine` (batched
    or scalar: the same pixels): 16-bit pixels."""
    scene = Scene(texture, width, height, octaves=octaves)
    program = gain_program(start_shift)
    km = BatchKernelMachine(scene.fmt, program) if engine == "batched" else \
        KernelMachine(scene.fmt, program)
    result, _ = km.render(scene)
    return result.pixels


def wrapped_marble(bias: int, width: int = 192, height: int = 48, octaves: int = 3,
                   km: KernelMachine | None = None) -> np.ndarray:
    """The marble whose turbulence buffer held `bias` before SIMD_Octave added to it (no
    memset): SIMD_Octave, the pixel-0 copy and SIMD_Marble per scanline, all asm."""
    scene = Scene("marble", width, height, octaves=octaves)
    km = km or KernelMachine(scene.fmt)
    rows = []
    for y in range(height):
        span = scene.row_spans(y)[0]
        quads = (span.n + 3) // 4
        words = km.octave(span.u, span.v, span.du, span.dv, quads, octaves,
                          np.full(4 * quads, bias, np.uint16))
        words[0] = words[1]
        colours = km.texture("SIMD_Marble", [span.u, span.du, 4 * quads], words)
        rows.append(colours[:span.n])
    return np.array(rows)


__all__ = [
    "DESIGN_SHIFT", "NOISE_MAX", "STRIP_ROWS", "STRIP_SCENE", "TEXTURE_CLAMP", "TURB_BYTES",
    "TURB_WORDS", "OctaveSums", "OverrunCase", "WrapProbe", "align_pix", "first_fault",
    "gain_image", "gain_program", "gain_source", "octave_sums", "overrun_case",
    "overrun_sweep", "sum_bound", "turbulence_isolated", "twin_octave", "wrap_probe",
    "wrapped_marble",
]
