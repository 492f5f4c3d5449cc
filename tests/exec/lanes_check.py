"""Run one call through a Batch and through one scalar Machine per lane; list what differs.

The differential tests of the batched engine (tests/exec/test_batch_*.py) describe each
lane by its inputs (`Lane`: registers, a whole CpuState, memory, arguments), run them all
as one batch and each alone on a scalar `Machine`, and compare lane by lane: the steps or
the fault (its rendered text, which names the instruction, address and nearest symbol),
every register (GPRs, EFLAGS, the eight 80-bit registers, tags, TOP, CW, SW, the MMX state
behind the x87-after-MMX warning), every byte of every region, and the warnings.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from pentsim.exec import ExecFault, Machine
from pentsim.exec.batch import Batch, BatchResult
from pentsim.exec.machine import DEFAULT_MAX_STEPS
from pentsim.exec.state import CpuState
from pentsim.masm.program import Program


@dataclass
class Lane:
    """One lane's inputs."""

    regs: Mapping[str, int] = field(default_factory=dict)
    memory: Mapping[str | int, bytes] = field(default_factory=dict)
    args: Sequence[int] = ()
    cpu: CpuState | None = None  # a whole starting state (before `regs`)


@dataclass
class Outcome:
    """Both engines' results of one batch, and every difference found."""

    batch: Batch
    result: BatchResult
    faults: list[str | None]  # the scalar run's fault text per lane, or None
    differences: list[str]

    def report(self, limit: int = 8) -> str:
        head = f"{len(self.differences)} differences"
        return "\n".join([head, *self.differences[:limit]])


@dataclass
class _Scalar:
    """One lane's scalar run: its steps or fault, registers, region bytes, warnings."""

    steps: int | None
    fault: str | None
    fields: dict[str, object]
    regions: dict[str, bytes]
    warnings: list[str]


def _fields(cpu: CpuState) -> dict[str, object]:
    return {"gpr": list(cpu.gpr), "eflags": cpu.eflags(), "mant": list(cpu.mant),
            "sexp": list(cpu.sexp), "tags": list(cpu.tags), "top": cpu.top, "cw": cpu.cw,
            "sw": cpu.sw, "mmx_since": cpu.mmx_since}


def run_both(program: Program, entry: str | None, lanes: Sequence[Lane],
             max_steps: int = DEFAULT_MAX_STEPS, batch: Batch | None = None) -> Outcome:
    """Call `entry` for every lane in one batch and alone on a Machine each; compare."""
    batch = batch or Batch(program, len(lanes))
    _setup_batch(batch, lanes)
    args = [np.array([lane.args[k] for lane in lanes], np.int64)
            for k in range(len(lanes[0].args))]
    result = batch.call(entry, args, max_steps=max_steps)
    scalar = scalar_runs(program, entry, lanes, max_steps)
    differences = []
    for k, run in enumerate(scalar):
        differences += _compare_lane(batch, result, k, run)
    for name in scalar[0].regions:
        rows = batch.memory.region_named(name).rows()
        for k, run in enumerate(scalar):
            got, want = rows[k if len(rows) > 1 else 0], np.frombuffer(run.regions[name],
                                                                      np.uint8)
            if not np.array_equal(got, want):
                at = int(np.flatnonzero(got != want)[0])
                differences.append(f"lane {k}: memory {name}+{at:#x}: batch "
                                   f"{got[at:at + 8].tobytes().hex()}, scalar "
                                   f"{want[at:at + 8].tobytes().hex()}")
    warnings = {w for run in scalar for w in run.warnings}
    if set(result.warnings) != warnings:
        differences.append(f"warnings: batch {sorted(set(result.warnings))}, "
                           f"scalar {sorted(warnings)}")
    return Outcome(batch, result, [run.fault for run in scalar], differences)


def scalar_runs(program: Program, entry: str | None, lanes: Sequence[Lane],
                max_steps: int = DEFAULT_MAX_STEPS) -> list[_Scalar]:
    """Each lane alone on one scalar Machine, reset to its start before each lane."""
    m = Machine(program)
    start = [bytes(r.data) for r in m.memory.regions]
    out = []
    for lane in lanes:
        for region, data in zip(m.memory.regions, start):
            region.data[:] = data
        _reset(m.state)
        _setup_machine(m, lane)
        try:
            r = m.call(entry, lane.args, max_steps=max_steps)
            steps, fault = r.steps, None
        except ExecFault as e:
            steps, fault = None, e.render()
        out.append(_Scalar(steps, fault, _fields(m.state),
                           {r.name: bytes(r.data) for r in m.memory.regions},
                           list(m.state.warnings)))
    return out


def _reset(st: CpuState) -> None:
    fresh = CpuState()
    st.gpr[:], st.mant[:], st.sexp[:], st.tags[:] = fresh.gpr, fresh.mant, fresh.sexp, \
        fresh.tags
    st.flags, st.lazy, st.lazy_writes = fresh.flags, None, 0
    st.top, st.cw, st.sw, st.mmx_since = fresh.top, fresh.cw, fresh.sw, None
    st.warnings.clear()


def _setup_batch(batch: Batch, lanes: Sequence[Lane]) -> None:
    if any(lane.cpu is not None for lane in lanes):
        batch.set_cpu_states([copy.deepcopy(lane.cpu) if lane.cpu is not None else CpuState()
                              for lane in lanes])
    for where in lanes[0].memory:
        batch.write_lanes(where, np.array([np.frombuffer(bytes(lane.memory[where]), np.uint8)
                                           for lane in lanes]))
    for name in lanes[0].regs:
        batch.set_register(name, [lane.regs[name] for lane in lanes])


def _setup_machine(m: Machine, lane: Lane) -> None:
    if lane.cpu is not None:  # in place: the compiled closures hold these lists
        st, cpu = m.state, lane.cpu
        st.gpr[:], st.mant[:], st.sexp[:], st.tags[:] = cpu.gpr, cpu.mant, cpu.sexp, cpu.tags
        st.flags, st.lazy, st.lazy_writes = cpu.flags, cpu.lazy, cpu.lazy_writes
        st.top, st.cw, st.sw, st.mmx_since = cpu.top, cpu.cw, cpu.sw, cpu.mmx_since
    for where, data in lane.memory.items():
        m.write(where, data)
    for name, value in lane.regs.items():
        m.set_register(name, value)


def _compare_lane(batch: Batch, result: BatchResult, k: int, run: _Scalar) -> list[str]:
    out = []
    got_fault = result.faults.get(k)
    if run.fault is not None or got_fault is not None:
        text = got_fault.render().replace(f" [lane {k}]", "") if got_fault else None
        if text != run.fault:
            out.append(f"lane {k}: fault: batch {text!r}, scalar {run.fault!r}")
    elif int(result.steps[k]) != run.steps:
        out.append(f"lane {k}: steps: batch {int(result.steps[k])}, scalar {run.steps}")
    mine = _fields(batch.cpu_state(k))
    for name, value in run.fields.items():
        if mine[name] != value:
            out.append(f"lane {k}: {name}: batch {_show(mine[name])}, scalar {_show(value)}")
    return out


def _show(value) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(f"{v:#x}" for v in value) + "]"
    return f"{value:#x}" if isinstance(value, int) else repr(value)
