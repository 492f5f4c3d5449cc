"""tools/fit_trig: the FSIN/FCOS constants in pentsim/timing/classes.py are the medians the
tool derives from the measured P54C lines, so the rule and its derivation cannot drift."""

from __future__ import annotations

from pentsim.timing.classes import _TRIG_BIG, _TRIG_REDUCED
from tools import fit_trig


def test_constants_are_the_medians_of_the_measured_lines():
    lines = fit_trig.trig_lines()
    assert len(lines) == 20  # P54C-M 602-622, the zero-argument lines apart
    assert fit_trig.fit(lines) == (_TRIG_REDUCED, _TRIG_BIG)


def test_main_prints_the_leave_one_out_share(capsys):
    assert fit_trig.main() == 0
    out = capsys.readouterr().out
    assert "medians: REDUCED 7" in out and "left out, within 0.1 clock or 5 %:" in out
