"""Every stall reason code names the rules that cause it (what the HTML report cites).

The pairing of rule and code is checked against the ablation cases of
tests/timing/test_ablation.py, which were worked out from the rules: each case names the
stall reason that disappears when its rule is switched off, so that rule must be among the
code's rules. The codes themselves are the ones the README documents.
"""

from __future__ import annotations

import re
from pathlib import Path

from pentsim.timing import RULES, STALL_RULES
from tests.timing.test_ablation import CASES

README = Path(__file__).resolve().parents[2] / "README.md"


def test_every_code_names_known_rules():
    for code, rules in STALL_RULES.items():
        assert rules, code
        assert set(rules) <= set(RULES), code


def test_the_codes_are_the_documented_ones():
    text = README.read_text()
    listed = re.search(r"Stall reason codes: (.*?)\.\n", text, re.S).group(1)
    documented = re.findall(r"`([^`]+)`", listed)
    assert sorted(documented) == sorted(STALL_RULES)


def test_the_rule_an_ablation_removes_is_among_its_codes_rules():
    checked = 0
    for case in CASES:
        if case.reason is not None:
            assert case.rule in STALL_RULES[case.reason], (case.rule, case.reason)
            checked += 1
    assert checked >= 12
