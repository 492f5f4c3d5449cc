"""`pentsim schedule`: reorder instructions inside basic blocks for fewer clocks, safely.

`scheduler.schedule_listing` is the entry point; its docstring lists the steps and the
module that does each (blocks, access, liveness, deps, beam, timer, rename, rewrite,
verify). `command.py` is the command line.
"""
