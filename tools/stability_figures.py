"""Draw the stability figures, docs/stability_*.png, from the sweeps in pentsim.charts.stability.

Each figure shows where one of the article's methods stops working, from runs of the
listings on pentsim; tests/charts/test_stability.py asserts the same breaking points. The
sweeps here are larger than the tests' (finer steps, more scenes) but use the same scenes.

    python -m tools.stability_figures [--out DIR] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

from pentsim.charts import pyplot
from pentsim.charts import stability as st

ROOT = Path(__file__).resolve().parents[1]
NEW, OLD, FIXED = "#d62728", "#1f77b4", "#7f7f7f"
METHOD_COLORS = {"affine": "#d62728", "resetup8": "#2ca02c", "resetup16": "#17becf",
                 "resetup32": "#9467bd", "quadratic": "#ff7f0e"}


def _save(fig, out: Path, name: str) -> Path:
    path = out / f"stability_{name}.png"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    pyplot().close(fig)
    return path


# ---- fast_ftol --------------------------------------------------------------------------
def ftol_figure(out: Path) -> Path:
    plt = pyplot()
    fig, ((ax_a, ax_b), (ax_c, ax_d)) = plt.subplots(2, 2, figsize=(13, 8.5))
    xs = np.arange(-4 * 32, 4 * 32 + 1) / 32
    s = st.ftol_sweep(xs)
    ax_a.step(s.x, s.nearest, where="mid", color=NEW, label="fast_ftol (FISTP, round to even)")
    ax_a.step(s.x, s.chop, where="mid", color=OLD, ls="--", label="C (long) cast: c_ftol.asm")
    halves = st.ftol_sweep(np.arange(-8, 9) / 2)
    ax_a.plot(halves.x, halves.nearest, "o", color=NEW, ms=5, label="fast_ftol at halves")
    ax_a.plot(halves.x, halves.chop, "s", mfc="none", color=OLD, ms=7, label="C at halves")
    first = st.ftol_first_difference(float(st.float32_neighbours(0.5, 16)[0]), 32)
    ax_a.set(title=f"fast_ftol vs C truncation (asm, 1/32 steps)\nfirst positive difference: "
             f"{first:.9g} (the float32 after 0.5)", xlabel="x (float32)",
             ylabel="integer result")
    ax_a.legend(fontsize=8, loc="upper left")
    ax_a.grid(alpha=0.3)
    ax_b.plot(s.x, s.nearest - s.x, color=NEW, label="fast_ftol - x: within +-0.5")
    ax_b.plot(s.x, s.chop - s.x, color=OLD, ls="--", label="C - x: toward zero, within +-1")
    ax_b.set(title="conversion error", xlabel="x", ylabel="result - x")
    ax_b.legend(fontsize=8)
    ax_b.grid(alpha=0.3)
    ulps = 6
    edges = st.ftol_range_edges()
    for ax, centre, valid_edge, invalid_edge in (
            (ax_c, 2.0**31, edges.largest_valid, edges.first_invalid_above),
            (ax_d, -(2.0**31), edges.smallest_valid, edges.first_invalid_below)):
        e = st.ftol_sweep(st.float32_neighbours(centre, ulps))
        k = np.arange(-ulps, ulps + 1)
        ok = ~e.nearest_invalid
        ax.plot(k[ok], e.nearest[ok] / 2**31, "o", color=OLD, mfc="none",
                label="converted (IE clear)")
        ax.plot(k[~ok], e.nearest[~ok] / 2**31, "o", color=NEW,
                label="80000000h with IE: integer indefinite")
        ax.plot(k, e.x / 2**31, "+", color=FIXED, label="x / 2^31")
        ax.set(title=f"near {'+' if centre > 0 else '-'}2^31: last valid {valid_edge:.0f}, "
               f"first indefinite {invalid_edge:.0f}",
               xlabel=f"float32 steps from {'+' if centre > 0 else '-'}2^31 (ulp 128 inside, "
                      "256 outside)", ylabel="result / 2^31", ylim=(-1.25, 1.25))
        ax.axhline(0, color=FIXED, lw=0.5)
        ax.legend(fontsize=8, loc="center left")
        ax.grid(alpha=0.3)
    ax_d.annotate("-2^31 itself converts: the same bits as the\nindefinite, told apart only "
                  "by the IE flag", (0, -1), (0.5, -0.5), fontsize=8,
                  arrowprops={"arrowstyle": "->"})
    fig.tight_layout()
    return _save(fig, out, "ftol")


# ---- Z-buffer past 16 bits --------------------------------------------------------------
def zbuf_wrap_figure(out: Path) -> Path:
    plt = pyplot()
    fig = plt.figure(figsize=(13, 7))
    grid = fig.add_gridspec(2, 2, height_ratios=(3, 1.3), width_ratios=(2, 1))
    ax_a, ax_z, ax_b = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1]), \
        fig.add_subplot(grid[1, :])
    s = st.zbuffer_wrap_sweep(0x7FC00000, 0x8000, 256, 16384)
    i = np.arange(len(s.z))
    first = s.first_wrong()
    for ax in (ax_a, ax_z):
        ax.plot(i, s.z / 65536, color=FIXED, lw=2, label="intended Z (unbounded)")
        ax.plot(i, s.saturated, color=OLD, ls="--",
                label="a saturating pack of the whole Z (clamps at 32767): not what runs")
        ax.plot(i, s.depth, ".", color=NEW, ms=4,
                label="template's 16-bit Z (asm: PSRAD 16 + PACKSSDW, never saturates)")
        ax.plot(i, s.c_depth, "x", color="k", ms=3, label="article's C z_buffer(), 32-bit long")
        ax.axvline(first, color=NEW, lw=0.8, ls=":")
        ax.grid(alpha=0.3)
    ax_a.axhline(s.surface, color="#2ca02c", lw=1, label=f"surface in the Z-buffer ({s.surface})")
    ax_a.annotate(f"pixel {first}: Z = 32768.0 = 80000000h\nwraps to -32768, the nearest depth",
                  (first, -32768), (first + 15, -26000), fontsize=8,
                  arrowprops={"arrowstyle": "->"})
    ax_a.set(title="Z-buffer template, Z = 32704.0 + i/2 (16.16): the dword wraps at 2^31",
             ylabel="depth")
    ax_a.legend(fontsize=8, loc="center left")
    ax_z.set(title="zoom: the top of the int16 range", ylim=(32690, 32840), xlim=(100, 160),
             xlabel="pixel")
    rows = [("ideal (unbounded Z)", s.ideal_drawn), ("template (asm)", s.drawn),
            ("article's C z_buffer()", s.c_drawn)]
    ax_b.imshow(np.array([r for _, r in rows], float), aspect="auto", cmap="Reds",
                interpolation="nearest", vmin=0, vmax=1.4)
    ax_b.set_yticks(range(len(rows)), [n for n, _ in rows], fontsize=8)
    ax_b.set(title="drawn over the surface at 16384 (dark = drawn: every one of these pixels "
             "is behind it)", xlabel="pixel")
    fig.tight_layout()
    return _save(fig, out, "zbuf_wrap")


def end_pixels_figure(out: Path) -> Path:
    plt = pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(13, 4.2))
    dzs = np.arange(0, 0x18001, 0x200)
    s = st.end_pixel_sweep(dzs)
    for j, offset in ((1, 0.0), (2, 2.0)):
        ax_a.step(dzs / 65536, s.per_pixel[:, j] + offset, where="post", color=OLD,
                  label="per-pixel Z (article's C z_buffer())" if j == 1 else None)
        ax_a.step(dzs / 65536, s.template[:, j] + offset + 0.04, where="post", color=NEW,
                  ls="--", label="template (asm): constant Z" if j == 1 else None)
    ax_a.set_yticks([0, 1, 2, 3], ["pixel 5 hidden", "pixel 5 drawn", "pixel 6 hidden",
                                   "pixel 6 drawn"])
    first = s.first_difference()
    ax_a.axvline(first[0] / 65536, color=FIXED, ls=":")
    ax_a.set(title=f"end pixels, documented scene: first end pixel at Z = "
             f"{st.END_Z >> 16}.0, surface at {st.END_SURFACE}\nfirst differs at dz = "
             f"{first[0] / 65536} (pixel {4 * st.END_GROUPS + first[1]})",
             xlabel="dz (depth units per pixel)")
    ax_a.legend(fontsize=8, loc="center right")
    ax_a.grid(alpha=0.3)
    coarse = np.arange(0, 0x20001, 0x1000)
    rate = st.end_pixel_mismatch_rate(coarse, scenes=200)
    ax_b.plot(coarse / 65536, 100 * rate, "o-", color=NEW, ms=3)
    ax_b.set(title="random scenes (200): end-pixel Z fraction uniform, surface 1-3 units "
             "behind", xlabel="dz (depth units per pixel)",
             ylabel="end-pixel decisions that differ (%)")
    ax_b.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, out, "zbuf_end_pixels")


# ---- 10.22 wrapping ---------------------------------------------------------------------
def uv_wrap_figure(out: Path) -> Path:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(10, 4.8))
    scenes = [(0.0, 2.0, 1 / 64, "u=0, du=2, ddu=1/64"), (500.0, 1.0, 0.0, "u=500, du=1"),
              (0.0, -4.0, 0.0, "u=0, du=-4")]
    for (u, du, ddu, label), color in zip(scenes, (NEW, OLD, "#2ca02c")):
        s = st.uv_wrap_sweep(u, du, ddu)
        ax.plot(s.pixels, s.exact, color=color, lw=1, ls=":")
        ax.plot(s.pixels, s.u, ".", color=color, ms=3,
                label=f"{label}: wraps at pixel {s.first_wrap()}")
    ax.axhspan(-512, 512, color=FIXED, alpha=0.12, label="10.22 range [-512, 512) texels")
    ax.set(title="perspective_setup.asm: U in 10.22 (dots: asm, dotted: unbounded) wraps by "
           "1024 texels", xlabel="pixel (tracked: 4k+1, 4k+3)", ylabel="U (texels)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    return _save(fig, out, "uv_wrap")


# ---- perspective ------------------------------------------------------------------------
LENGTHS = np.arange(4, 257, 4)
SLOPES = np.geomspace(0.001, 0.3, 14)


def perspective_figure(out: Path) -> Path:
    plt = pyplot()
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(14, 5))
    scene = st.SpanScene(1.0, 0.01)
    grid = st.perspective_grid(LENGTHS, [scene.g])
    for m, method in enumerate(st.PERSPECTIVE_METHODS):
        ax_a.plot(LENGTHS, grid[m, 0], ".-", ms=3, color=METHOD_COLORS[method],
                  label=st.METHOD_LABELS[method])
    fine = np.linspace(1, 256, 400)
    ax_a.plot(fine, st.affine_error_bound(scene, fine), color="k", lw=0.7, ls=":",
              label="affine, closed form (a/g)(1 - 1/sqrt(1+gL))^2")
    ax_a.axhline(1.0, color=FIXED, lw=1)
    aff = st.breaking_length("affine", scene, LENGTHS)
    quad = st.breaking_length("quadratic", scene, LENGTHS)
    ax_a.set(yscale="log", xlabel="span length L (pixels)",
             ylabel="max |U - exact| (texels, tracked pixels)",
             title=f"U = x/(1 + 0.01x): affine exceeds 1 texel at L = {aff}, quadratic at "
                   f"L = {quad}")
    ax_a.legend(fontsize=8)
    ax_a.grid(alpha=0.3, which="both")
    full = st.perspective_grid(LENGTHS, SLOPES)
    for m, method in enumerate(st.PERSPECTIVE_METHODS):
        breaks = []
        for j in range(len(SLOPES)):
            over = np.flatnonzero(full[m, j] > 1.0)
            breaks.append(LENGTHS[over[0]] if len(over) else np.nan)
        ax_b.plot(SLOPES, breaks, "o-", ms=4, color=METHOD_COLORS[method],
                  label=st.METHOD_LABELS[method])
    curve = [st.affine_breaking_length(st.SpanScene(1.0, g)) for g in SLOPES]
    ax_b.plot(SLOPES, curve, color="k", lw=0.7, ls=":", label="affine, closed form")
    ax_b.set(xscale="log", yscale="log", ylim=(3, 300), xlabel="depth slope g (1/w grows by "
             "a fraction g per pixel)", ylabel="first span length over 1 texel (pixels)",
             title="breaking length vs depth slope, a = 1 texel/pixel at the far end\n"
                   "(no point: within a texel up to 256 pixels)")
    ax_b.legend(fontsize=8)
    ax_b.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return _save(fig, out, "perspective")


def ripple_figure(out: Path) -> Path:
    plt = pyplot()
    fig, (ax_a, ax_b) = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    scene = st.SpanScene(1.0, 0.01)
    for method in ("affine", "resetup32", "resetup16", "resetup8", "quadratic"):
        pixels, err = st.perspective_error(method, scene, 128)
        ax_a.plot(pixels, err, ".-", ms=3, lw=0.8, color=METHOD_COLORS[method],
                  label=st.METHOD_LABELS[method])
    ax_a.set(ylabel="U - exact (texels)", title="error along a 128-pixel span, U = x/(1 + "
             "0.01x): re-setup zeroes the error every N pixels and it grows again")
    ax_a.legend(fontsize=8, loc="lower left")
    ax_a.grid(alpha=0.3)
    r = st.ripple(scene, 128, 16)
    mid = (r.pixels[1:] + r.pixels[:-1]) / 2
    ax_b.plot(mid, r.exact_step, color="k", lw=1, label="exact texel step dU/dx")
    ax_b.step(mid, r.step, where="mid", color=METHOD_COLORS["resetup16"],
              label="texel step, exact re-setup every 16 px (asm)")
    for b in range(16, 128, 16):
        ax_b.axvline(b, color=FIXED, lw=0.5, ls=":")
    ax_b.set(xlabel="pixel", ylabel="texels per pixel",
             title="the ripple: the step is constant inside a sub-span and jumps at each "
                   "re-setup")
    ax_b.legend(fontsize=8)
    ax_b.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, out, "perspective_ripple")


# ---- EMMS ---------------------------------------------------------------------------------
def emms_figure(out: Path) -> Path:
    plt = pyplot()
    counts = range(0, 9)
    cases = st.emms_sweep(counts)
    fig, ax = plt.subplots(figsize=(12, 3.4))
    rows = [("no EMMS: 1st FLD/FSTP", False, "first"), ("no EMMS: 2nd FLD/FSTP", False,
                                                        "second"),
            ("EMMS: 1st FLD/FSTP", True, "first"), ("EMMS: 2nd FLD/FSTP", True, "second")]
    by = {(c.n_mmx, c.emms): c for c in cases}
    cells = np.zeros((len(rows), len(counts)))
    for r, (_, emms, which) in enumerate(rows):
        for k, n in enumerate(counts):
            c = by[(n, emms)]
            value = c.first_value if which == "first" else c.second_value
            good = value == st.X87_VALUE
            cells[r, k] = 0 if good else 1
            text = f"{value:g}" if good else f"{int(getattr(c, which)):08X}h\nNaN"
            if which == "first":
                text += f"\n{c.clocks} clk"
            ax.text(k, r, text, ha="center", va="center", fontsize=7)
    ax.imshow(cells, cmap="Reds", vmin=0, vmax=2.2, aspect="auto")
    ax.set_yticks(range(len(rows)), [name for name, _, _ in rows], fontsize=8)
    ax.set_xticks(range(len(counts)), [str(n) for n in counts])
    warned = sum(bool(c.warnings) for c in cases)
    ax.set(xlabel="MMX instructions before the x87 code",
           title=f"FLD 1.5 / FSTP after MMX code: without EMMS the first value is the real "
                 f"indefinite (pentsim warns: {warned} of {len(cases)} runs); clocks: P55C full "
                 "model, warm")
    return _save(fig, out, "emms")


FIGURES: dict[str, Callable[[Path], Path]] = {
    "ftol": ftol_figure, "zbuf_wrap": zbuf_wrap_figure, "zbuf_end_pixels": end_pixels_figure,
    "uv_wrap": uv_wrap_figure, "perspective": perspective_figure,
    "perspective_ripple": ripple_figure, "emms": emms_figure,
}


def draw_figures(figures: dict[str, Callable[[Path], Path]], description: str,
                 argv: list[str] | None = None) -> int:
    """The figure scripts' command line: --out DIR, --only NAME…; prints what it wrote."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--out", type=Path, default=ROOT / "docs",
                        help="directory for the PNGs (default docs/)")
    parser.add_argument("--only", nargs="+", choices=sorted(figures), metavar="NAME",
                        help="draw only these: " + ", ".join(figures))
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.only or figures:
        print(f"wrote {figures[name](args.out)}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return draw_figures(FIGURES, __doc__.splitlines()[0], argv)


if __name__ == "__main__":
    sys.exit(main())
