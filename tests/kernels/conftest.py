"""Shared fixtures: one KernelMachine per pixel format for the whole session (assembling
passes.asm takes about a second; every test reuses the machines, as a renderer would)."""

from __future__ import annotations

import pytest

from pentsim.kernels.harness import KernelMachine, load_passes
from pentsim.kernels.tables import FORMATS


@pytest.fixture(scope="session")
def machines() -> dict[str, KernelMachine]:
    program = load_passes()
    return {fmt: KernelMachine(fmt, program) for fmt in FORMATS}


@pytest.fixture(scope="session")
def km(machines) -> KernelMachine:
    return machines["565"]
