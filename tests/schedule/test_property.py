"""Properties over random straight-line programs (`programs.py`): every order the
dependence graph allows computes what the listing computes, the scheduler's result does
too, and each deliberately wrong dependence analysis (a mutant) is caught."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pentsim.schedule.access as access_module
import pentsim.schedule.deps as deps_module
from pentsim.masm import assemble
from pentsim.schedule.scheduler import Settings, schedule_listing
from pentsim.workload import Workload
from tests.schedule.programs import check_order, graph_of, random_listing, random_order, write

PROPERTY = settings(max_examples=30, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])


@PROPERTY
@given(rng=st.randoms(use_true_random=False))
def test_every_legal_order_computes_the_same(rng, tmp_path_factory):
    folder = tmp_path_factory.mktemp("orders")
    path = write(random_listing(rng), folder)
    graph = graph_of(assemble(path))
    for _ in range(3):
        order = random_order(graph, rng)
        verdict = check_order(path, order)
        assert verdict.ok, f"{order}: {verdict.summary()}\n{path.read_text()}"


@PROPERTY
@given(rng=st.randoms(use_true_random=False))
def test_the_scheduled_program_computes_the_same(rng, tmp_path_factory):
    """schedule_listing checks its own result; here the check runs again, independently,
    with other random inputs and every register and flag observable."""
    folder = tmp_path_factory.mktemp("sched")
    path = write(random_listing(rng), folder)
    s = schedule_listing(path, Workload(), Settings(convention="all", rename=True, width=4,
                                                    trials=8))
    if not s.changes:
        return
    from pentsim.schedule.verify import verify

    again = verify(s.program, s.scheduled, Workload(), "all", trials=16, seed=12345,
                   min_trials=16)
    assert again.ok, again.summary()
    assert s.after.end <= s.before.end


def _partial_as_whole(reg):
    """The timing model's view ("partial register = whole register") used for moving code:
    a write to AL would kill all of EAX."""
    if reg.kind == "gpr":
        return access_module.lanes_of(reg.full)
    return frozenset((reg.name,)) if reg.kind == "mmx" else frozenset()


INTEGER_ONLY = {"mmx": False, "x87": False}
MUTANTS = {  # name: (module, attribute, replacement, the programs to search)
    "memory never aliases": (deps_module, "may_alias", lambda *a: False, {}),
    "flags are not resources": (access_module, "flag_names", lambda mask: frozenset(), {}),
    "x87/MMX state ignored": (deps_module, "_fp_conflict", lambda a, b: False, {}),
    "every write is dead": (deps_module, "_write_live", lambda *a: False, {}),
    "partial register = whole register": (access_module, "register_resources",
                                          _partial_as_whole, INTEGER_ONLY),
}


@pytest.mark.parametrize("name", sorted(MUTANTS))
def test_each_mutant_of_the_dependence_analysis_is_caught(name, monkeypatch, tmp_path):
    """With the analysis broken in one way, some random program and some order the broken
    graph allows must end in another state (searched with fixed seeds, so the test is
    repeatable); the same search with the real analysis finds nothing (the property
    tests above)."""
    module, attribute, mutant, kinds = MUTANTS[name]
    monkeypatch.setattr(module, attribute, mutant)
    for seed in range(80):
        rng = random.Random(seed)
        path = write(random_listing(rng, **kinds), Path(tmp_path), f"p{seed}.asm")
        graph = graph_of(assemble(path))
        for _ in range(4):
            if not check_order(path, random_order(graph, rng)).ok:
                return
    pytest.fail(f"mutant '{name}' survived 80 programs")
