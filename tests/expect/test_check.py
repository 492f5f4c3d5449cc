"""`pentsim check` passes on the committed expectations and fails readably when one changes."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pentsim.cli import main
from pentsim.expect import assert_expectations, check

ROOT = Path(__file__).resolve().parents[2]
EXPECTATIONS = sorted((ROOT / "asm").rglob("*.expect.toml"))


def test_the_article_listings_have_expectations():
    names = {p.name for p in EXPECTATIONS}
    assert {"zbuf_part1.expect.toml", "zbuf_part2.expect.toml", "zbuf_part34.expect.toml",
            "fast_ftol.expect.toml", "fast_ftol_call.expect.toml"} <= names


@pytest.mark.parametrize("path", EXPECTATIONS, ids=lambda p: p.name)
def test_committed_expectations_hold(path):
    assert_expectations(path)


def _copy_with(tmp_path: Path, name: str, old: str, new: str) -> Path:
    src = ROOT / "asm" / "article"
    for f in src.iterdir():
        shutil.copy(f, tmp_path / f.name)
    toml = tmp_path / name
    text = toml.read_text()
    assert old in text
    toml.write_text(text.replace(old, new))
    return toml


def test_a_changed_expectation_fails_with_a_readable_diff(tmp_path, capsys):
    toml = _copy_with(tmp_path, "zbuf_part1.expect.toml", "clocks = 12 ", "clocks = 13 ")
    assert check(toml) == [f"{toml}: run 1 (full, warm): zbuf_section1: clocks expected 13, "
                           "got 12"]
    assert main(["check", str(toml)]) == 1
    assert "clocks expected 13, got 12" in capsys.readouterr().out


def test_a_missing_region_is_reported(tmp_path):
    toml = _copy_with(tmp_path, "zbuf_part1.expect.toml", "regions.zbuf_section1]",
                      "regions.zbuf_section9]")
    (diff,) = check(toml)
    assert "region 'zbuf_section9' did not execute" in diff


def test_a_bad_key_is_a_user_error(tmp_path, capsys):
    toml = _copy_with(tmp_path, "zbuf_part1.expect.toml", "paired = 6\npairing_pct",
                      "pared = 6\npairing_pct")
    assert main(["check", str(toml)]) == 2
    err = capsys.readouterr().err
    assert "zbuf_section1.pared (run 1): expected a field: one of instructions," in err
    assert "did you mean paired?" in err


def test_check_accepts_the_listing_itself(capsys):
    assert main(["check", str(ROOT / "asm/article/fast_ftol.asm")]) == 0
    assert "fast_ftol.expect.toml: ok" in capsys.readouterr().out
