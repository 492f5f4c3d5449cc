"""`pentsim render`: its options, its output, its user errors (on a parser built here; the
lead wires `add_parser` into pentsim/cli.py)."""

from __future__ import annotations

import argparse
import io

import numpy as np
import pytest
from PIL import Image

from pentsim.masm.errors import PentsimError
from pentsim.render import command


def _run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="pentsim")
    command.add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.handler(args)


@pytest.mark.parametrize("options", [
    [], ["--variant", "linear", "--format", "555"], ["--perspective", "quadratic"],
    ["--zbuffer", "--lighting", "2"], ["--lighting", "1", "--reference", "ideal"],
])
def test_render_wood(tmp_path, capsys, options):
    out, diff = tmp_path / "w.png", tmp_path / "d.png"
    status = _run(["render", "wood", "--size", "20x6", "--out", str(out), "--diff", str(diff),
                   *options])
    text = capsys.readouterr().out
    assert status == 0, text
    assert Image.open(out).size == (20, 6) and Image.open(diff).size == (20, 6)
    if "--reference" not in options:
        assert "exact twin: 0 mismatching pixels of 120" in text
    assert "float ideal: PSNR" in text


@pytest.mark.parametrize("texture", ["noise", "fbm", "marble"])
def test_render_the_other_textures(tmp_path, capsys, texture):
    out = tmp_path / f"{texture}.png"
    assert _run(["render", texture, "--size", "9x4", "--octaves", "2", "--out", str(out),
                 "--reference", "exact"]) == 0
    text = capsys.readouterr().out
    assert "0 mismatching pixels" in text and "ideal" not in text
    assert np.asarray(Image.open(out)).shape == (4, 9, 3)


def test_both_kernel_sets_draw_the_same_image(tmp_path, capsys):
    """--kernels first draws with asm/kernels/first/ and says so; the PNG is the tuned
    kernels' byte for byte, and both match the twin."""
    images = {}
    for kernels in ("tuned", "first"):
        out = tmp_path / f"{kernels}.png"
        argv = ["render", "wood", "--size", "12x3", "--zbuffer", "--out", str(out)]
        assert _run([*argv, "--kernels", kernels] if kernels == "first" else argv) == 0
        text = capsys.readouterr().out
        assert f"asm ({kernels} kernels)" in text and "0 mismatching pixels of 36" in text
        images[kernels] = out.read_bytes()
    assert images["tuned"] == images["first"]


@pytest.mark.parametrize("argv,message", [
    (["render", "wod"], "unknown texture 'wod'"),
    (["render", "wood", "--size", "20"], "write WIDTHxHEIGHT"),
    (["render", "wood", "--size", "0x5"], "each side must be 1.."),
    (["render", "wood", "--size", "9999x5"], "each side must be 1.."),
    (["render", "wood", "--octaves", "0"], "a whole number 1.."),
    (["render", "wood", "--octaves", "x"], "a whole number 1.."),
])
def test_user_errors(argv, message):
    with pytest.raises(PentsimError, match=message):
        _run(argv)


def test_unknown_texture_suggests():
    with pytest.raises(PentsimError) as e:
        _run(["render", "marbel"])
    assert "did you mean marble?" in e.value.render()


def test_unwritable_output(tmp_path):
    with pytest.raises(PentsimError, match="cannot write"):
        _run(["render", "noise", "--size", "4x1", "--out", str(tmp_path / "no" / "x.png")])


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_appears_only_after_a_second():
    quiet = io.StringIO()
    progress = command.Progress("r", quiet, after=3600)
    progress(5, 10)
    progress.close()
    assert quiet.getvalue() == ""
    log, tty = io.StringIO(), _Tty()
    for stream in (log, tty):
        progress = command.Progress("r", stream, after=0)
        for row in range(1, 101):
            progress(row, 100)
        progress.close()
    assert log.getvalue().count("\n") == 11  # 0%, 10%, ... 100%: a line each
    assert tty.getvalue().count("\r") == 100 and tty.getvalue().endswith("\n")


def test_a_mismatch_is_reported_and_fails(tmp_path, capsys, monkeypatch):
    """If the twin disagreed (a bug), the command says so and exits 1."""
    real = command.textures.render

    def off_by_one(scene):
        pixels, zbuf = real(scene)
        pixels = pixels.copy()
        pixels[0, 0] ^= 1
        return pixels, zbuf

    monkeypatch.setattr(command.textures, "render", off_by_one)
    status = _run(["render", "marble", "--size", "8x2", "--out", str(tmp_path / "m.png"),
                   "--reference", "exact"])
    captured = capsys.readouterr()
    assert status == command.EXIT_MISMATCH
    assert "exact twin: 1 mismatching pixels of 16" in captured.out
    assert "this is a bug" in captured.err
