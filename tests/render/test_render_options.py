"""`pentsim render` checks its options before it draws: a bad output path or an option
that the texture ignores is an error at once, not after the render."""

from __future__ import annotations

import argparse

import pytest
from PIL import Image

from pentsim.masm.errors import PentsimError
from pentsim.render import command


def _run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="pentsim")
    command.add_parser(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.handler(args)


@pytest.fixture
def no_render(monkeypatch):
    """Fail the test if the render starts: these errors must come before it."""
    def render(*_args, **_kw):
        raise AssertionError("the render started before the options were checked")
    monkeypatch.setattr(command, "render", render)


@pytest.mark.parametrize("name,message", [
    ("missing_dir/x.png", "the folder .*missing_dir does not exist"),
    ("x.xyz", "extension '.xyz' names no image format"),
    ("x", "no extension names no image format"),
    (".", "is a directory"),
])
@pytest.mark.parametrize("option", ["--out", "--diff"])
def test_a_bad_output_path_fails_before_the_render(tmp_path, no_render, name, message, option):
    target = str(tmp_path / name) if name != "." else str(tmp_path)
    with pytest.raises(PentsimError, match=message):
        _run(["render", "noise", "--size", "4x1", option, target])


@pytest.mark.parametrize("suffix,format_", [(".jpg", "JPEG"), (".bmp", "BMP"),
                                            (".PNG", "PNG")])
def test_the_extension_chooses_the_format(tmp_path, suffix, format_):
    out = tmp_path / f"x{suffix}"
    assert _run(["render", "noise", "--size", "4x2", "--out", str(out),
                 "--reference", "exact"]) == 0
    assert Image.open(out).format == format_


@pytest.mark.parametrize("texture", ["noise", "fbm", "marble"])
def test_variant_applies_to_wood_only(no_render, texture):
    with pytest.raises(PentsimError, match=f"--variant linear does not apply to {texture}"):
        _run(["render", texture, "--variant", "linear"])


def test_check_sample_needs_sample(tmp_path, no_render):
    with pytest.raises(PentsimError, match="give --sample too"):
        _run(["render", "wood", "--size", "4x1", "--check-sample",
              "--out", str(tmp_path / "w.png")])
