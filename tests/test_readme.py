"""The README's Python snippet runs as written, and times the input it ran."""

from __future__ import annotations

import contextlib
import inspect
import io
import os
import re
from pathlib import Path

from pentsim.exec.run import run
from pentsim.report.report import timed_report
from pentsim.timing import time_call

ROOT = Path(__file__).resolve().parents[1]


def _python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def test_the_python_snippet_runs_and_times_the_input_it_ran(monkeypatch):
    (snippet,) = [b for b in _python_blocks() if "pentsim.load(" in b]
    monkeypatch.chdir(ROOT)
    namespace: dict = {}
    with contextlib.redirect_stdout(io.StringIO()) as out:
        exec(compile(snippet, "README.md", "exec"), namespace)  # noqa: S102 - the README's own
    program, inputs = namespace["program"], namespace["inputs"]
    run_, call = namespace["run"], namespace["call"]
    # a first call with the snippet's inputs runs what `program.run` ran …
    assert time_call(program, memory=inputs)[1].steps == run_.steps
    # … and the snippet's warm call is not the one the listing's default (15 pixels) gives
    assert time_call(program, warm=True)[1].steps != call.steps
    assert time_call(program, memory=inputs, warm=True)[1].steps == call.steps
    assert out.getvalue().startswith("(whole run) ")
    assert os.fspath(namespace["program"].path).endswith("zbuf_scanline.asm")


def test_run_time_call_and_report_take_the_same_inputs():
    inputs = [p for name, p in inspect.signature(run).parameters.items()
              if name in ("entry", "regs", "memory", "args", "max_steps")]
    assert len(inputs) == 5
    for other in (time_call, timed_report):
        params = inspect.signature(other).parameters
        for p in inputs:
            assert p.name in params, (other.__name__, p.name)
            assert params[p.name].default == p.default, (other.__name__, p.name)
