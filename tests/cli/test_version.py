"""`pentsim --version` says which pentsim it is."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

import pentsim
from pentsim.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out == f"pentsim {pentsim.__version__}\n"
    assert re.fullmatch(r"\d+\.\d+\.\d+", pentsim.__version__)


def test_the_package_metadata_reads_the_same_version():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {
        "attr": "pentsim.__version__"}
