"""scene.asm assembled once per session (it takes about a second)."""

from __future__ import annotations

import pytest

from pentsim.scene.software import load_scene


@pytest.fixture(scope="session")
def program():
    return load_scene()
