"""The frame budget: the sampled estimate against every call timed, the breakdown by
routine, the additive rule's terms, and the 233 MHz arithmetic."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from pentsim.scene import budget, geometry, hardware
from pentsim.scene.software import SoftwareThread
from pentsim.timing.timeline import Timeline

from .scenes import small


def _timed(spec, program, k, check=False, frames=None) -> budget.Budget:
    cam = geometry.camera(spec)
    screen, zbuf = hardware.draw(cam, geometry.object_centre(spec, cam))
    thread = SoftwareThread(spec, program, trace=True)
    frames = frames or range(spec.frames)
    timer = budget.SoftwareTimer(program, k, len(frames) if check else 0)
    for index in frames:
        thread.draw(geometry.frame(spec, index, cam), screen, zbuf, timer)
    return budget.Budget(tuple(timer.frames), k)


def test_the_article_s_budget_arithmetic():
    assert budget.fps(233e6 / 30) == pytest.approx(30.0)
    assert budget.budget_share(233e6 / 60, 30) == pytest.approx(0.5)
    assert budget.budget_share(1e6, 60, mhz=100) == pytest.approx(0.6)
    assert budget.fps(2e6, mhz=166) == pytest.approx(83.0)


FRAMES = (0, 2)


@pytest.fixture(scope="module")
def every_call(program) -> budget.Budget:
    return _timed(small(lighting=2), program, 1, frames=FRAMES)


def test_every_call_timed_is_the_measurement(every_call):
    for f in every_call.frames:
        assert f.timed_calls == len(f.calls) and f.clocks == f.measured
        assert f.clocks == sum(c.clocks for c in f.calls)
        assert f.routines().sum() == pytest.approx(f.clocks)
        assert all(c.routines.sum() == c.clocks for c in f.calls)
    assert every_call.error() == 0.0


def test_every_routine_has_its_clocks(every_call):
    parts = dict(zip(budget.ROUTINES, every_call.routines(), strict=True))
    assert all(v > 0 for v in parts.values())
    assert parts["octave"] == max(parts.values())  # 3 octaves of noise dominate
    setups = [c for f in every_call.frames for c in f.calls if c.kind == "setup"]
    assert parts["ftol"] == pytest.approx(sum(c.clocks for c in setups) / len(FRAMES))


def test_no_lighting_costs_no_lighting_clocks(program):
    b = _timed(small(lighting=0), program, 1, frames=[0])
    assert b.routines()[budget.ROUTINES.index("lighting")] == 0


def test_the_sampled_estimate_and_its_measured_error(program, every_call):
    """1 in 8 pass calls timed: the checking model's measurement is the full one, and the
    estimate is within 3% of it (+0.7% on these frames)."""
    b = _timed(small(lighting=2), program, 8, check=True, frames=FRAMES)
    assert [f.measured for f in b.frames] == [f.clocks for f in every_call.frames]
    assert all(f.timed_calls < len(f.calls) for f in b.frames)
    assert b.error() is not None and abs(b.error()) < 0.03
    assert b.error() != 0.0


@dataclass(frozen=True)
class _Instr:
    index: int


def test_by_routine_charges_each_slot_to_the_clocks_before_the_next():
    routine = np.array([0, 1, 1, 3])
    records = [(0, _Instr(0), "U", 2, 1, None, (), None),  # issues at 2: owns 0..2 too
               (1, _Instr(1), "U", 4, 1, 2, (), None),
               (2, _Instr(3), "V", 4, 1, 1, (), None),  # paired: its U owns the slot
               (3, _Instr(2), "U", 9, 1, None, (), None)]
    timeline = Timeline("full", "p55c", records, end=11)
    got = budget.by_routine(timeline, routine)
    assert got.tolist() == [4, 5 + 2, 0, 0, 0, 0, 0]


def test_the_rule_table_times_each_length_once(program):
    spec = small()
    rule = budget.RuleTable(SoftwareThread(spec, program, trace=True))
    work = geometry.frame(spec, 0)
    octave, texture = rule.frame(work)
    lengths = {int(n) for n in work.lengths() if n}
    assert set(rule.octave) == lengths == set(rule.texture)
    assert octave == sum(rule.octave[int(n)] for n in work.lengths() if n)
    # more groups of four cost more, the same count of groups about the same
    assert rule.octave[max(lengths)] > 2 * rule.octave[min(lengths)]
    assert rule.frame(work) == (octave, texture)  # measured once, reused
