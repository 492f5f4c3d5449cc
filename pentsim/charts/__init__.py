"""Charts and stability sweeps: where the article's methods and pentsim's own models trade
accuracy for speed, drawn from runs of the listings on the simulator.

`stability` holds the sweeps that find where a method breaks (the tests in tests/charts/
assert those points, tools/stability_figures.py draws them); `simulator` charts the
simulator's configurations (wall time per instruction against cycle error) and registers
the `pentsim chart` command. Neither is imported here, so `import pentsim.charts` stays
cheap, and matplotlib is loaded only when a figure is drawn (`pyplot`).
"""

from __future__ import annotations

from pentsim.masm.errors import PentsimError


def pyplot():
    """matplotlib.pyplot on the Agg backend (files only, no display), or a user error."""
    try:
        import matplotlib
    except ImportError:
        raise PentsimError("drawing charts needs matplotlib",
                           "install it with: python3 -m pip install matplotlib") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


__all__ = ["pyplot"]
