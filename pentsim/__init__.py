"""pentsim: a cycle-approximate Pentium MMX (P55C) simulator for MASM listings."""

from __future__ import annotations

from pathlib import Path

from pentsim.masm import MasmError, Program, assemble
from pentsim.masm.errors import PentsimError

__version__ = "0.1.0"  # the one place the version is written; pyproject.toml reads it


def load(path: str | Path) -> Program:
    """Assemble the listing at `path` (following INCLUDEs) into a runnable Program."""
    return assemble(path)


__all__ = ["MasmError", "PentsimError", "Program", "__version__", "load"]
