"""Draw docs/stability_turbulence_overrun.png and docs/stability_octave_overflow.png from the
sweeps in pentsim.charts.stability_textures (tests/charts/test_stability_textures.py
asserts the same breaking points).

    python -m tools.stability_texture_figures [--out DIR] [--only NAME ...]
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pentsim.charts import pyplot
from pentsim.charts import stability_textures as st
from pentsim.kernels import registry
from pentsim.kernels.harness import KernelMachine, load_passes
from pentsim.render.image import to_rgb888
from tools.stability_figures import draw_figures

OK, SILENT, WILD, NAMED = "#2ca02c", "#ff7f0e", "#d62728", "#1f77b4"
FIXED = "#7f7f7f"


def _save(fig, out: Path, name: str) -> Path:
    path = out / f"stability_{name}.png"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    pyplot().close(fig)
    return path


# ---- Num_Pix past turbulenceBuf -----------------------------------------------------------
OVERRUN_SIZES = (1020, 1023, 1024, 1025, 1026, 1028, 1029, 1032, 1033, 1036, 1040, 1100,
                 2000, 4096, 65532, 65533)


def _status(c: st.OverrunCase) -> tuple[str, str]:
    if c.fault is None:
        return (OK, "ok") if not c.corrupted else (SILENT, "returned,\nno fault")
    if c.names_turbulence:
        kind = "read" if "read of" in c.fault else "write"
        return NAMED, f"{kind}\nfault at\nturbBuf\n+0x800"
    return WILD, ("overwrote,\nthen fault\nelsewhere" if c.corrupted else "fault\nelsewhere")


def overrun_figure(out: Path) -> Path:
    plt = pyplot()
    program = load_passes()
    rows = [(f"{registry.texture(texture).pass_entry(False)}, turbulenceBuf\nalone in _BSS",
             st.overrun_sweep(OVERRUN_SIZES, texture, program))
            for texture in ("marble", "fbm")]
    fig = plt.figure(figsize=(15, 7.6))
    grid = fig.add_gridspec(2, 1, height_ratios=(1.2, 1))
    ax, mem = fig.add_subplot(grid[0]), fig.add_subplot(grid[1])
    for r, (_, cases) in enumerate(rows):
        for k, c in enumerate(cases):
            colour, text = _status(c)
            ax.add_patch(plt.Rectangle((k - 0.47, r - 0.45), 0.94, 0.9, color=colour,
                                       alpha=0.75))
            ax.text(k, r, text, ha="center", va="center", fontsize=6.5)
    ax.set_xlim(-0.5, len(OVERRUN_SIZES) - 0.5)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xticks(range(len(OVERRUN_SIZES)),
                  [f"{n}\n({st.align_pix(n)})" for n in OVERRUN_SIZES], fontsize=7)
    ax.set_yticks(range(len(rows)), [name for name, _ in rows], fontsize=8)
    ax.set_xlabel("Num_Pix (alignPixNum = (Num_Pix + 3) & 0FFFCh, an unsigned __int16)")
    first = st.first_fault(rows[-1][1])
    ax.set_title(f"Num_Pix past the 1024-word turbulenceBuf: first fault naming turbulenceBuf "
                 f"at Num_Pix = {first} (alignPixNum 1028): turbulenceBuf is alone in its "
                 "segment,\nso the memset's first word past it faults (inside _DATA the "
                 "overrun silently overwrote z_buffer and SIMD_Octave's constants)",
                 fontsize=9)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c, alpha=0.75) for c in (OK, SILENT, WILD,
                                                                          NAMED)]
    ax.legend(handles, ["ok (matches the twin)", "returned: neighbours silently overwritten",
                        "neighbours overwritten, then a fault at an unrelated address",
                        "fault names turbulenceBuf+0x800"],
              fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.32), ncol=4)
    _memory_map(mem, program)
    fig.tight_layout()
    return _save(fig, out, "turbulence_overrun")


def _memory_map(ax, program) -> None:
    """What lies after turbulenceBuf (nothing mapped, when it is alone in its segment), and
    how far each Num_Pix's memset reaches (2 * alignPixNum bytes from its start)."""
    symbols = sorted((s for s in program.symbols.values() if s.kind == "data"),
                     key=lambda s: s.value)
    turb = next(s for s in symbols if s.name == "turbulenceBuf")
    end = turb.value + turb.length
    shown = [s for s in symbols if end <= s.value < end + 0x90]
    colours = ["#c7e9c0", "#fdd0a2", "#c6dbef", "#dadaeb"]
    for i, s in enumerate(shown):
        width = min(s.length, end + 0x90 - s.value)
        ax.barh(0, width, left=s.value - end, color=colours[i % 4], edgecolor="k", lw=0.5)
        ax.text(s.value - end + width / 2, 0, s.name, rotation=90, ha="center", va="center",
                fontsize=7)
    for n, colour in ((1025, WILD), (1029, SILENT), (1033, "#9467bd"), (1040, "k")):
        reach = 2 * st.align_pix(n) - st.TURB_BYTES
        ax.axvline(reach, color=colour, lw=1.5, ls="--", label=f"Num_Pix {n}: memset and "
                   f"SIMD_Octave write {reach} bytes past the end")
    title = "turbulenceBuf is alone in its segment: nothing follows it, so the first byte " \
        "past it faults" if st.turbulence_isolated(program) else \
        "what an overrun writes: the variables that follow turbulenceBuf"
    ax.set(xlim=(-4, 0x90), ylim=(-0.6, 0.9), yticks=[], title=title,
           xlabel="bytes past the end of turbulenceBuf")
    ax.legend(fontsize=7, loc="upper right")


# ---- octave sums ------------------------------------------------------------------------------
GAIN_SHIFTS = (5, 4, 3, 2, 1, 0)
STRIP_SHIFTS = (5, 4, 3, 2, 0)
WRAP_BIAS = 0xFFFF - 99
STRIP_W, STRIP_H = 320, 56


def octave_figure(out: Path) -> Path:
    plt = pyplot()
    fig = plt.figure(figsize=(14, 13))
    grid = fig.add_gridspec(3, 2, height_ratios=(1, 0.04, 1.7))
    ax_n, ax_g = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    km = KernelMachine("565")
    counts = np.arange(1, 13)
    sums = [st.octave_sums(int(n), km=km) for n in counts]
    ax_n.plot(counts, [s.peak for s in sums], "o-", color="#d62728",
              label="largest word on the strip (asm = twin)")
    ax_n.plot(counts, [s.bound for s in sums], "s--", color=FIXED, ms=4,
              label="bound: sum of 5793 >> (5 + o)")
    _limits(ax_n)
    ax_n.set(xlabel="octaves", ylabel="turbulence word (Q8)", yscale="log",
             title="more octaves: each adds half the last, octave 8 on adds 0;\nthe sum stays "
                   "under 357, 7 bits below where PADDW would wrap")
    ax_n.legend(fontsize=7, loc="center right")
    gains = [2 ** (5 - s) for s in GAIN_SHIFTS]
    peaks = {n: [] for n in (1, 3)}
    clamped = {n: [] for n in (1, 3)}
    for shift in GAIN_SHIFTS:
        machine = KernelMachine("565", st.gain_program(shift))
        for n in (1, 3):
            s = st.octave_sums(n, shift, km=machine)
            peaks[n].append(s.peak)
            clamped[n].append(100 * s.clamped)
    for n, colour in ((1, "#1f77b4"), (3, "#d62728")):
        ax_g.plot(gains, peaks[n], "o-", color=colour, label=f"{n} octave(s): largest word")
        ax_g.plot(gains, [st.sum_bound(n, s) for s in GAIN_SHIFTS], ":", color=colour,
                  label=f"{n} octave(s): bound")
    _limits(ax_g)
    ax_g.set(xscale="log", yscale="log", xlabel="amplitude gain 2^(5 - s) (octave 0 shifted by "
             "s instead of 5)", ylabel="turbulence word (Q8)",
             title="larger amplitude: the textures' clamp at 255 acts from 2x (3 octaves);\n"
                   "even 32x stays under 2^15: the shift cannot reach PADDW's wrap")
    twin = ax_g.twinx()
    for n, colour in ((1, "#1f77b4"), (3, "#d62728")):
        twin.plot(gains, clamped[n], "x--", color=colour, alpha=0.6,
                  label=f"{n} octave(s): % of words clamped")
    twin.set(ylabel="words above 255 (%)", ylim=(0, 105))
    lines, labels = ax_g.get_legend_handles_labels()
    more, more_labels = twin.get_legend_handles_labels()
    ax_g.legend(lines + more, labels + more_labels, fontsize=7, loc="upper left")
    _strips(fig, grid[2, :])
    fig.tight_layout()
    return _save(fig, out, "octave_overflow")


def _limits(ax) -> None:
    for value, label, colour in ((255, "texture clamp min(t, 255)", "#2ca02c"),
                                 (2**15, "2^15: PADDSW would saturate", "#9467bd"),
                                 (2**16, "2^16: PADDW wraps", "k")):
        ax.axhline(value, color=colour, lw=1, ls="-.", label=label)
    ax.set_ylim(80, 2**17)
    ax.grid(alpha=0.3, which="both")


def _strips(fig, cell) -> None:
    """Marble and wood (3 octaves) at each gain, and the marble whose buffer wrapped."""
    sub = cell.subgridspec(len(STRIP_SHIFTS) + 1, 2, hspace=0.3, wspace=0.04)
    for col, texture in enumerate(("marble", "wood")):
        for r, shift in enumerate(STRIP_SHIFTS):
            ax = fig.add_subplot(sub[r, col])
            pixels = st.gain_image(texture, shift, STRIP_W, STRIP_H)
            ax.imshow(to_rgb888(pixels, "565"), interpolation="nearest")
            ax.set_axis_off()
            gain = 2 ** (5 - shift)
            ax.set_title(f"{texture}, 3 octaves, amplitude x{gain}"
                         + (" (the design)" if gain == 1 else ""), fontsize=8)
    ax = fig.add_subplot(sub[len(STRIP_SHIFTS), 0])
    ax.imshow(to_rgb888(st.wrapped_marble(WRAP_BIAS, STRIP_W, STRIP_H), "565"),
              interpolation="nearest")
    ax.set_axis_off()
    ax.set_title(f"marble, buffer preset to {WRAP_BIAS} (not cleared): PADDW wraps where "
                 "t >= 100: hard edges", fontsize=8)
    ax = fig.add_subplot(sub[len(STRIP_SHIFTS), 1])
    ax.set_axis_off()
    ax.text(0, 0.5, "Saturation (the clamp) flattens: as the gain grows, more of the\n"
                    "turbulence is clamped to 255 and the marble turns back into its\n"
                    "plain sine stripes, shifted by 10 * 255 / 4 entries; wood into\n"
                    "plain rings. A wrap (left) cuts instead of flattening.",
            fontsize=8, va="center")


FIGURES: dict[str, Callable[[Path], Path]] = {
    "turbulence_overrun": overrun_figure, "octave_overflow": octave_figure,
}


def main(argv: list[str] | None = None) -> int:
    return draw_figures(FIGURES, __doc__.splitlines()[0], argv)


if __name__ == "__main__":
    sys.exit(main())
