"""Cycle models over a Trace: the P55C/P54C U/V model (`full`) and simpler ones to compare."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from pentsim.exec.machine import DEFAULT_MAX_STEPS, CallResult, Machine, Trace
from pentsim.masm.program import Program
from pentsim.timing.memo import MemoModel
from pentsim.timing.operands import probes
from pentsim.timing.options import RULES, Options, Rule
from pentsim.timing.p55c import P55CModel
from pentsim.timing.simple import CountModel, PairingModel
from pentsim.timing.timeline import STALL_RULES, Issue, Stall, Timeline

MODELS = {"full": P55CModel, "pairing": PairingModel, "count": CountModel}


def make_model(name: str, program: Program, options: Options | None = None):
    """A fresh model (cold caches, empty BTB) of the given kind for `program`; the full
    model memoized unless `options.memo` is off (the same results, `pentsim.timing.memo`)."""
    if name == "full" and (options is None or options.memo):
        return MemoModel(program, options)
    return MODELS[name](program, options)


def time_trace(trace: Trace, model: str = "full", options: Options | None = None) -> Timeline:
    return make_model(model, trace.program, options).run(trace)


def time_call(program: Program, entry: str | None = None, model: str = "full",
              options: Options | None = None, warm: bool = False,
              regs: Mapping[str, int] | None = None,
              memory: Mapping[str | int, bytes] | None = None, args: Sequence[int] = (),
              max_steps: int = DEFAULT_MAX_STEPS,
              observe: Callable[[Machine], None] | None = None) -> tuple[Timeline, CallResult]:
    """Run `entry` with a Trace and time it: a first call (cold caches, empty BTB), or with
    `warm` the second of two calls on the same machine, the first warming the model.
    `observe` watches the call that is timed (`Machine.call`)."""
    machine = Machine(program, trace=True, probes=probes(program))
    for where, data in (memory or {}).items():
        machine.write(where, data)
    for name, value in (regs or {}).items():
        machine.set_register(name, value)
    timer = make_model(model, program, options)
    if warm:
        timer.run(machine.call(entry, args=args, max_steps=max_steps).trace)
    result = machine.call(entry, args=args, max_steps=max_steps, observe=observe)
    return timer.run(result.trace), result


__all__ = ["MODELS", "RULES", "STALL_RULES", "CountModel", "Issue", "MemoModel", "Options",
           "P55CModel", "PairingModel", "Rule", "Stall", "Timeline", "make_model", "time_call",
           "time_trace"]
