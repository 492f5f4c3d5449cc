"""The functional core: machine state, the interpreter, and the Trace it can record."""

from pentsim.exec.faults import ExecFault, StepLimit
from pentsim.exec.machine import Machine, MemAccess, Trace, TraceRecord
from pentsim.exec.memory import MemoryFault
from pentsim.exec.run import Run, run

__all__ = ["ExecFault", "Machine", "MemAccess", "MemoryFault", "Run", "StepLimit", "Trace",
           "TraceRecord", "run"]
