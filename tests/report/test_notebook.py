"""docs/report_notebook.ipynb runs top to bottom in a fresh kernel and shows the page inline.

The notebook is executed with nbclient, as Jupyter would run it; its kernel imports this
checkout's pentsim (PYTHONPATH). The displayed report must be the HTML view (an iframe
holding the page), and the ablation cell must print clocks that the rule's own cost
explains: switching store.early off saves exactly the "store data not ready" clocks.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import pentsim
from pentsim.timing import Options

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "docs" / "report_notebook.ipynb"


def test_the_example_notebook_executes_and_shows_the_page(monkeypatch):
    nbformat = pytest.importorskip("nbformat", reason="pip install '.[test]' for nbformat")
    nbclient = pytest.importorskip("nbclient", reason="pip install '.[test]' for nbclient")
    monkeypatch.setenv("PYTHONPATH", str(ROOT))
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    shown = [o for o in outputs if o.output_type == "execute_result"]
    assert "text/html" in shown[0].data and shown[0].data["text/html"].startswith("<iframe")
    assert "pentsim cycle report" in shown[0].data["text/html"]
    printed = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    program = pentsim.load(ROOT / "asm/article/zbuf_part2.asm")
    whole = program.report(warm=True, steps=False).summaries[0]
    without = program.report(warm=True, steps=False,
                             options=Options(disabled=frozenset({"store.early"})))
    assert f"{whole.clocks} clocks with the rule, {without.summaries[0].clocks} without" \
        in printed
    assert whole.clocks - without.summaries[0].clocks == whole.stalls["store data not ready"]
