"""A malformed expectation file is a message at its line, never a Python exception; `check`
goes through every file it is given."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pentsim.cli import main
from pentsim.expect import ExpectationError, NoExpectations, check

ROOT = Path(__file__).resolve().parents[2]
LISTING = ROOT / "asm" / "article" / "zbuf_part1.asm"


def _with_toml(tmp_path: Path, toml: str | bytes) -> Path:
    for f in LISTING.parent.glob("zbuf_*"):
        shutil.copy(f, tmp_path / f.name)
    path = tmp_path / "zbuf_part1.expect.toml"
    path.write_bytes(toml if isinstance(toml, bytes) else toml.encode())
    return path


CASES = [
    ('[[runs]]\nwarm = true\n[runs.regions.zbuf_section1]\nclocks = "many"\n', 4,
     'runs.regions.zbuf_section1.clocks (run 1): expected a whole number, 0 or more, '
     'got "many"'),
    ('[[runs]]\n[runs.regions.zbuf_section1]\npairing_pct = "NaN"\n', 3,
     'pairing_pct (run 1): expected a percentage, 0 to 100, got "NaN"'),
    ('[[runs]]\n[runs.regions.zbuf_section1]\npairing_pct = nan\n', 3,
     "pairing_pct (run 1): expected a percentage, 0 to 100, got nan"),
    ('[[runs]]\n[runs.regions.zbuf_section1]\ncpi = -1.0\n', 3,
     "cpi (run 1): expected a number, 0 or more, got -1.0"),
    ("[[runs]]\nregions = [1,2,3]\n", 2,
     "runs.regions (run 1): expected a table of regions ([runs.regions.NAME]), got [1, 2, 3]"),
    ("[[runs]]\n[runs.regions]\nzbuf_section1 = 5\n", 3,
     "runs.regions.zbuf_section1 (run 1): expected a table of fields"),
    ("[[runs]]\nwarm = 1\n", 2, "runs.warm (run 1): expected true or false, got 1"),
    ('[[runs]]\nmodel = "fast"\n', 2, 'runs.model (run 1): expected one of "count", "full", '
     '"pairing", got "fast"'),
    ('[[runs]]\ncpu = "p6"\n', 2, 'runs.cpu (run 1): expected one of "p54c", "p55c", got "p6"'),
    ("[[runs]]\nargs = [0x1ffffffff]\n", 2, "runs.args (run 1): expected a list of 32-bit "
     "integers, got [8589934591]"),
    ('[[runs]]\nargs = "x"\n', 2, "runs.args (run 1): expected a list of 32-bit integers"),
    ('[[runs]]\nno = ["agj"]\n', 2, 'runs.no (run 1): expected rule names from pentsim report '
     '--list-rules, got "agj"'),
    ("[[runs]]\n\n[[runs]]\nentry = 3\n", 4, "runs.entry (run 2): expected a procedure or "
     "label name (a string), got 3"),
    ('runs = "x"\n', 1, 'runs: expected one or more [[runs]] tables, got "x"'),
    ("file = 7\n[[runs]]\n", 1, "file: expected a file name (a string), got 7"),
    ("[[runs]]\nwarmth = true\n", 2, "runs.warmth (run 1): expected a key of [[runs]]"),
    ("[[runs]]\nclocks = = 3\n", 2, "invalid value"),
]


@pytest.mark.parametrize(("toml", "line", "message"), CASES, ids=[c[2][:40] for c in CASES])
def test_a_malformed_file_names_line_key_and_what_was_expected(tmp_path, toml, line, message):
    path = _with_toml(tmp_path, toml)
    with pytest.raises(ExpectationError) as e:
        check(path)
    text = e.value.render()
    assert text.startswith(f"{path}:{line}:"), text
    assert message in text


def test_a_file_that_is_not_utf8(tmp_path):
    path = _with_toml(tmp_path, b"[[runs]]\n# caf\xe9\n")
    with pytest.raises(ExpectationError) as e:
        check(path)
    assert e.value.render().startswith(f"{path}:2:6: error: byte 0xe9 is not UTF-8")


def test_a_utf8_bom_is_accepted(tmp_path):
    path = _with_toml(tmp_path, "\ufeff[[runs]]\nwarm = true\n"
                                "[runs.regions.zbuf_section1]\nclocks = 12\n")
    assert check(path) == []


def test_the_cli_prints_the_error_with_exit_2(tmp_path, capsys):
    path = _with_toml(tmp_path, '[[runs]]\n[runs.regions.zbuf_section1]\nclocks = "many"\n')
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "clocks (run 1): expected a whole number" in err and "Traceback" not in err


def test_check_goes_through_every_file_and_names_those_without_expectations(capsys):
    files = sorted(str(p) for p in (ROOT / "asm" / "article").glob("*.asm"))
    without = [f for f in files if not Path(f).with_suffix("").with_suffix(
        ".expect.toml").exists()]
    assert without, "the test needs a listing without expectations"
    assert main(["check", *files]) == 0
    out = capsys.readouterr().out
    for f in files:
        assert f"{Path(f).stem}.expect.toml" in out
    for f in without:
        assert f"{f}: no expectations" in out
    assert out.count(": ok") == len(files) - len(without)


def test_an_error_in_one_file_does_not_stop_the_others(tmp_path, capsys):
    bad = _with_toml(tmp_path, "[[runs]]\nwarm = 1\n")
    good = ROOT / "asm" / "article" / "fast_ftol.asm"
    assert main(["check", str(bad), str(good)]) == 2
    captured = capsys.readouterr()
    assert "fast_ftol.expect.toml: ok" in captured.out and "warm (run 1)" in captured.err


def test_a_listing_without_expectations_is_not_an_error():
    with pytest.raises(NoExpectations, match="no expectations"):
        check(ROOT / "asm" / "article" / "zbuf_scanline.asm")


def test_a_missing_expectation_file_named_directly_is_an_error(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nothing.expect.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err
