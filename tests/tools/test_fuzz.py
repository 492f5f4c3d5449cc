"""The fuzzer, run as the suite runs it: 10,000 mutated listings and 1,000 command lines,
no traceback, no hang, and no invalid option value accepted. Marked `fuzz` (skip with
`-m "not fuzz"`); CI runs it.

Replay a failure with `python3 -m tools.fuzz --seed SEED --only N` (the message says
which). `python3 -m tools.fuzz --benchmark` runs 100,000 cases over every listing.
"""

from __future__ import annotations

import pytest

from tools import fuzz

SEED = 2026
pytestmark = pytest.mark.fuzz


def test_mutated_listings_give_messages_not_tracebacks():
    outcome = fuzz.Outcome()
    fuzz.fuzz_listings(10_000, SEED, True, outcome)
    assert outcome.cases == 10_000
    assert (outcome.tracebacks, outcome.hangs) == (0, 0), "\n".join(outcome.failures)
    # the mutations leave enough listings intact that the later stages are reached too
    assert outcome.assembled > 2_000 and outcome.ran > 1_000


def test_random_command_lines_give_messages_not_tracebacks(tmp_path):
    outcome = fuzz.Outcome()
    fuzz.fuzz_command_lines(1_000, SEED, outcome, tmp_path)
    assert (outcome.tracebacks, outcome.hangs) == (0, 0), "\n".join(outcome.failures)
    assert outcome.ran > 100  # some command lines are valid and succeed


def test_a_traceback_is_counted_and_replayable(monkeypatch):
    """The harness itself: a crash in the code under test is caught, counted and named."""
    def crash(_top, _outcome):
        raise IndexError("boom")
    monkeypatch.setattr(fuzz, "listing_case", crash)
    outcome = fuzz.Outcome()
    fuzz.fuzz_listings(3, SEED, True, outcome)
    assert outcome.tracebacks == 3
    assert "IndexError: boom" in outcome.failures[0] and f"seed {SEED}" in outcome.failures[0]


def test_an_invalid_value_accepted_silently_is_counted(monkeypatch, tmp_path):
    """Command lines with a value from the invalid range must fail; one that succeeds is
    counted like a traceback (the CLI here is replaced by one that accepts everything)."""
    monkeypatch.setattr(fuzz.cli, "main", lambda argv: 0)
    outcome = fuzz.Outcome()
    fuzz.fuzz_command_lines(200, SEED, outcome, tmp_path)
    assert outcome.tracebacks > 0
    assert "an invalid value was accepted without a word" in outcome.failures[0]


def test_a_hang_is_counted(monkeypatch):
    monkeypatch.setattr(fuzz, "TIME_LIMIT", 0.05)

    def spin(_top, _outcome):
        while True:
            pass
    monkeypatch.setattr(fuzz, "listing_case", spin)
    outcome = fuzz.Outcome()
    fuzz.fuzz_listings(2, SEED, True, outcome)
    assert outcome.hangs == 2 and outcome.tracebacks == 0


def test_a_range_of_cases_is_the_same_cases_as_in_the_whole_run(monkeypatch):
    """--first N --cases M runs cases N..N+M-1 of the seed: a run split over processes
    covers exactly the cases of one run."""
    made: list[bytes] = []
    mutate = fuzz.mutate

    def recorded(data, rng):
        made.append(out := mutate(data, rng))
        return out

    monkeypatch.setattr(fuzz, "mutate", recorded)
    fuzz.fuzz_listings(6, 5, True, fuzz.Outcome())
    whole, made[:] = made[:], []
    fuzz.fuzz_listings(3, 5, True, fuzz.Outcome(), first=3)
    assert made == whole[3:] and whole[:3] != whole[3:]
