"""Why a run stopped early: faults that are the program's (or the user's) to fix.

A fault raised inside an instruction knows only what went wrong; the runner adds which
instruction it was, its address and the nearest symbol before the user sees it.
"""

from __future__ import annotations

from pentsim.masm.errors import PentsimError


class ExecFault(PentsimError):
    """The simulated program did something the CPU would fault on (or pentsim cannot model)."""

    def __init__(self, message: str):
        super().__init__(message)
        self.where = ""

    def render(self) -> str:
        text = f"{self.where}: fault: {self.message}" if self.where else f"fault: {self.message}"
        return text + (f"\n  {self.hint}" if self.hint else "")


class StepLimit(ExecFault):
    """The run executed `max_steps` instructions without returning from the entry."""


class RanPastEnd(ExecFault):
    """Execution went past the last instruction of the code: a PROC without RET."""


class Halt(Exception):  # noqa: N818 - control flow, not an error
    """Raised by RET when it returns to the harness: the entry procedure has finished."""
