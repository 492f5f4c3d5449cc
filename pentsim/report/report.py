"""One timed call as an object a user keeps: text, JSON, the HTML page, and Jupyter's view.

`Program.report()` (and so `pentsim.load(path).report(warm=True)`) returns a `Report`; in a
notebook it displays as the interactive page, since `_repr_html_` returns it in an iframe.
`pentsim report --html` writes the same page. Registers are recorded per step for the page's
step mode (bounded by `step_limit`), unless `steps=False`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pentsim.exec.machine import DEFAULT_MAX_STEPS, CallResult
from pentsim.masm.errors import PentsimError
from pentsim.masm.program import Program
from pentsim.report import html
from pentsim.report.data import Summary, summaries
from pentsim.report.schema import report_json
from pentsim.report.steps import DEFAULT_LIMIT, StateRecorder, StepStates
from pentsim.report.text import report_text
from pentsim.timing import Options, time_call
from pentsim.timing.timeline import Timeline


@dataclass
class Report:
    """A timed call of `program` and how it was timed."""

    program: Program
    timeline: Timeline
    options: Options = field(default_factory=Options)
    warm: bool = False
    entry: str | None = None
    states: StepStates | None = None  # registers per step, for the page's step mode
    warnings: tuple[str, ...] = ()
    call: CallResult | None = None

    @property
    def summaries(self) -> list[Summary]:
        """The whole run, then each region that executed."""
        return summaries(self.timeline)

    def text(self, timeline_limit: int | None = None) -> str:
        return report_text(self.program.path, self.timeline, self.warm,
                           sorted(self.options.disabled), timeline_limit)

    def json(self) -> dict:
        """The `pentsim.report/1` document."""
        return report_json(self.timeline, self.warm)

    def html(self) -> str:
        """The self-contained HTML page."""
        return html.html_page(self)

    def save(self, path: str | Path) -> Path:
        """Write the HTML page to `path`."""
        out = Path(path)
        try:
            out.write_text(self.html(), encoding="utf-8")
        except OSError as e:
            raise PentsimError(f"cannot write {out}: {e.strerror}") from None
        return out

    def __str__(self) -> str:
        return self.text()

    def _repr_html_(self) -> str:
        return html.iframe(self.html())


def timed_report(program: Program, entry: str | None = None, model: str = "full",
                 options: Options | None = None, warm: bool = False,
                 regs: Mapping[str, int] | None = None,
                 memory: Mapping[str | int, bytes] | None = None, args: Sequence[int] = (),
                 max_steps: int = DEFAULT_MAX_STEPS, steps: bool = True,
                 step_limit: int = DEFAULT_LIMIT) -> Report:
    """Time one call as `time_call` does (a first call, or with `warm` the second) and keep
    what a report shows; with `steps`, record the registers of up to `step_limit`
    instructions."""
    options = options or Options()
    recorder = StateRecorder(step_limit) if steps else None
    timeline, call = time_call(program, entry, model, options, warm, regs, memory, args,
                               max_steps, observe=recorder)
    return Report(program, timeline, options, warm, entry,
                  recorder.states if recorder else None, tuple(call.warnings), call)
