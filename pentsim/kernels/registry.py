"""The texture registry: one row per texture, holding everything the rest of pentsim looks
up about it, so that no module compares texture names.

A row (`Texture`) names the asm colour routine of each variant and the coordinates the
routine takes, the pass entry per mode (`passes.asm`'s flat and perspective passes; the
every-pixel and division passes of `variants/variants.asm` and the lit, Z-buffered span
pass of `scene.asm` (`pentsim scene`) where they exist), the extra
pass arguments that select a variant, the tables its routines read, its exact numpy twin
and its float ideal, its octave count and view, and whether the article's clock table
measures it. The harness (`KernelMachine.pass_span`), the twins (`Scene.kind` hands the
row to `pentsim.reference.textures`), the clock table (`cycles.py`), the charts and
`pentsim render` read these rows.

The registry also names the kernel sets (`KernelSet`): the same routines and passes
written twice, "tuned" (asm/kernels/, the default) and "first" (asm/kernels/first/, as
first written, before they were scheduled for the U/V pipes). Both draw the same pixels;
they differ in clocks, and in the layout of some tables (`tables.Tables.images`).

A new texture is its asm (a colour routine and its passes, INCLUDEd by passes.asm), its
twin and ideal in `pentsim.reference`, and one `register(Texture(...))` here. The twins
never import this module: it points at them, not the other way round (DESIGN.md:
`pentsim.reference` stays apart from the simulator side).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from pentsim.kernels.tables import tables
from pentsim.masm.errors import PentsimError, did_you_mean
from pentsim.reference import textures as twins
from pentsim.reference.textures import Ideal, Twin

# The pass modes: passes.asm's Listing 1 and 2 passes and their ddu/ddv forms, the
# method variants of variants.asm (turbulence at every pixel; x87 division per pixel),
# and scene.asm's span pass (perspective, lighting, Z-buffer) of the mixed-rendering scene.
FLAT, PERSPECTIVE, EVERY, DIVIDE, SCENE = "flat", "perspective", "every", "divide", "scene"
REQUIRED_MODES = (FLAT, PERSPECTIVE)
COORDS = ("u", "v", "du", "dv")  # what a colour routine may take before alignPixNum

@dataclass(frozen=True)
class Variant:
    """One way of drawing a texture (wood's radius), or the only one (name "")."""

    name: str
    routine: str  # the colour routine its passes call, e.g. SIMD_Wood_Linear
    pass_args: tuple[int, ...] = ()  # appended to every pass call's arguments
    describe: str = ""  # how `pentsim render` names it ("linear radius")


@dataclass(frozen=True, eq=False)
class Texture:
    """One texture: what the harness calls, what the twins compute, what the charts show."""

    name: str
    variants: tuple[Variant, ...]
    passes: Mapping[str, str]  # mode (FLAT, PERSPECTIVE, EVERY, DIVIDE) -> entry
    routine_coords: tuple[str, ...]  # the routine's arguments before alignPixNum
    tables: tuple[str, ...]  # its own tables (tables.Tables.symbols), those of every kernel set
    twin: Twin
    ideal: Ideal
    octaves: int | None = None  # a fixed octave count (noise: 1); None: the scene's
    view_texels: float = 4.0  # texels across a render's width (4: four noise cells)
    clocked: bool = False  # measured by the article's clock table (cycles.py)

    @property
    def variant_names(self) -> tuple[str, ...]:
        """The names a user chooses from; () for a texture drawn one way."""
        return tuple(v.name for v in self.variants if v.name)

    def variant(self, name: str) -> Variant:
        """The variant `name` selects; a texture drawn one way ignores the name."""
        if not self.variant_names:
            return self.variants[0]
        for v in self.variants:
            if v.name == name:
                return v
        raise PentsimError(f"{self.name} has no variant {name!r}",
                           "variants: " + ", ".join(self.variant_names))

    def pass_entry(self, perspective: bool) -> str:
        return self.passes[PERSPECTIVE if perspective else FLAT]


@dataclass(frozen=True)
class KernelSet:
    """One version of the kernels: a program holding every routine and pass of the rows
    below, with the same names and calling conventions as every other set."""

    name: str
    listing: str  # the program, relative to asm/ (pentsim.listings.listing)
    describe: str


KERNEL_SETS = {k.name: k for k in (
    KernelSet("tuned", "kernels/passes.asm",
              "scheduled for the U/V pipes: software-pipelined loops, DWORD colour tables, "
              "no prefixes or MOVZX in the loops (the default)"),
    KernelSet("first", "kernels/first/passes.asm",
              "as first written, from the article's prose, before any scheduling"),
)}
DEFAULT_KERNELS = "tuned"


def kernel_set(name: str) -> KernelSet:
    """The kernel set `name`; an unknown one is the user's error."""
    try:
        return KERNEL_SETS[name.lower()]
    except KeyError:
        raise PentsimError(f"unknown kernel set {name!r}",
                           "kernel sets: " + ", ".join(KERNEL_SETS)) from None


_ROWS: dict[str, Texture] = {}


def register(row: Texture) -> Texture:
    """Add a row; a malformed one is refused here rather than failing inside a render."""
    if row.name in _ROWS:
        raise PentsimError(f"texture {row.name!r} is registered already")
    if row.name != row.name.lower():
        raise PentsimError(f"texture {row.name!r}: names are lower case")
    missing = [m for m in REQUIRED_MODES if m not in row.passes]
    if missing:
        raise PentsimError(f"texture {row.name!r}: no pass for {', '.join(missing)}")
    if not row.variants or (len(row.variants) > 1 and len(row.variant_names) != len(row.variants)):
        raise PentsimError(f"texture {row.name!r}: one unnamed variant, or named ones")
    unknown = [c for c in row.routine_coords if c not in COORDS]
    if unknown:
        raise PentsimError(f"texture {row.name!r}: unknown coordinates {', '.join(unknown)}",
                           "coordinates: " + ", ".join(COORDS))
    unwritten = [t for t in row.tables if t not in tables("565").symbols()]
    if unwritten:
        raise PentsimError(f"texture {row.name!r}: the harness writes no table "
                           f"{', '.join(unwritten)}", "add it to pentsim/kernels/tables.py")
    _ROWS[row.name] = row
    return row


def unregister(name: str) -> None:
    """Remove a row (for tests that register one of their own)."""
    del _ROWS[name]


def texture(name: str) -> Texture:
    """The row of `name`, in any case (`pentsim render WOOD`); an unknown name is the
    user's error."""
    try:
        return _ROWS[name.lower()]
    except KeyError:
        raise PentsimError(f"unknown texture {name!r}", did_you_mean(name.lower(), _ROWS)
                           or "textures: " + ", ".join(_ROWS)) from None


def names() -> tuple[str, ...]:
    """Every texture, in registration order."""
    return tuple(_ROWS)


def rows() -> tuple[Texture, ...]:
    return tuple(_ROWS.values())


def variant_names() -> tuple[str, ...]:
    """Every texture's variant names, in order (a scene of a texture drawn one way may
    name any of them: it is ignored)."""
    return tuple(dict.fromkeys(n for row in _ROWS.values() for n in row.variant_names))


def clocked() -> tuple[tuple[Texture, Variant], ...]:
    """The passes the article's clock table measures: (texture, variant), in order."""
    return tuple((row, v) for row in _ROWS.values() if row.clocked for v in row.variants)


# ---- the textures ----------------------------------------------------------------------------
_TURBULENCE_PASSES = {FLAT: "turbulencePassMMX", PERSPECTIVE: "turbulencePassPerspMMX"}
_GRAY = Variant("", "SIMD_Gray")

register(Texture("noise", (_GRAY,), _TURBULENCE_PASSES, (), ("grayTable",),
                 twins.gray_twin, twins.gray_ideal, octaves=1))
register(Texture("fbm", (_GRAY,), _TURBULENCE_PASSES, (), ("grayTable",),
                 twins.gray_twin, twins.gray_ideal))
register(Texture(
    "wood",
    (Variant("linear", "SIMD_Wood_Linear", (1,), "linear radius"),
     Variant("sqrt", "SIMD_Wood_Sqrt", (0,), "sqrt radius")),
    {FLAT: "woodPassMMX", PERSPECTIVE: "woodPassPerspMMX", EVERY: "woodPassEveryMMX",
     DIVIDE: "woodPassDivideMMX", SCENE: "woodScenePassMMX"},
    COORDS, ("woodTable", "sqrtTable", "sqrt10Table"), twins.wood, twins.wood_ideal,
    view_texels=2.0, clocked=True))  # about 14 rings from the centre to a corner
register(Texture(
    "marble", (Variant("", "SIMD_Marble"),),
    {FLAT: "marblePassMMX", PERSPECTIVE: "marblePassPerspMMX", EVERY: "marblePassEveryMMX",
     DIVIDE: "marblePassDivideMMX", SCENE: "marbleScenePassMMX"},
    ("u", "du"), ("MarbleTable",), twins.marble_twin, twins.marble_ideal,
    clocked=True))  # four stripes across
