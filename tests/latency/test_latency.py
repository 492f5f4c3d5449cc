"""`pentsim latency`: forms as text, InstLatX-style microbenchmarks, the InstLatX reader.

Expected L and T come from the timing rules (docs/timing-rules.md) and the measured P54C
table (docs/data/), never from the model's output.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pentsim.cli import main
from pentsim.latency import instlat
from pentsim.latency.bench import bench_for, measure
from pentsim.latency.forms import parse_form, table_forms
from pentsim.masm.errors import PentsimError
from pentsim.timing import Options

MEASURED = Path(__file__).resolve().parents[2] / "docs/data/GenuineIntel000052C_P54C_InstLatX86.txt"


def _lt(text: str, cpu: str = "p55c") -> tuple[float | None, float | None]:
    r = measure(bench_for(parse_form(text)), Options(cpu=cpu))
    return r.latency, r.throughput


@pytest.mark.parametrize("form, cpu, expected", [
    # A 1-clock UV instruction chains at 1 and pairs with an independent copy (pair.classes).
    ("ADD r32, r32", "p55c", (1, 0.5)),
    # A load chasing its own address: 1 clock + AGI (agi); independent loads pair.
    ("MOV r32, [m32]", "p54c", (2, 0.5)),
    # PMULLW: latency 3, one multiplier, pipelined (mmx.multiply_latency, mmx.units).
    ("PMULLW mm, mm", "p55c", (3, 1)),
    # FADD: latency 3, one per clock; FMUL: one every 2 clocks (x87.latency).
    ("FADD st(i), st", "p55c", (3, 1)), ("FMUL st(i), st", "p55c", (3, 2)),
    # CMP writes only flags: no latency chain.
    ("CMP r32, r32", "p55c", (None, 0.5)),
    # P54C: the 66h prefix costs a decode clock and keeps the instruction in U.
    ("ADD r16, r16", "p54c", (2, 2)),
])
def test_measures_follow_the_rules(form: str, cpu: str, expected: tuple):
    assert _lt(form, cpu) == expected


def test_forms_are_read_as_masm_writes_them():
    f = parse_form("add R32, [m32 + 8]")
    assert f.mnemonic == "add" and [t.kind for t in f.operands] == ["r", "m"]
    assert f.operands[1].disp == 8
    assert parse_form("SETC r8").mnemonic == "setb"  # an alias
    with pytest.raises(PentsimError, match="cannot read the operand 'q32'"):
        parse_form("ADD r32, q32")
    with pytest.raises(PentsimError, match="unknown instruction 'ADDX'"):
        parse_form("ADDX r32, r32")


def test_table_forms_cover_every_family():
    texts = {str(f) for f in table_forms()}
    assert {"ADD r32, imm8", "PMULLW mm, m64", "FADD st, st(i)", "LODSD", "BSF r32, m32",
            "SHLD r32, r32, cl"} <= texts
    assert not any(t.startswith(("JMP", "JE ", "CALL", "RET")) for t in texts)


def test_within_is_a_tenth_of_a_clock_or_five_percent_above_two():
    assert instlat.within(1.0, 1.1) and not instlat.within(1.0, 1.15)
    assert instlat.within(40.0, 41.9) and not instlat.within(38.0, 41.08)
    assert not instlat.within(1.9, 2.0 * 1.0 + 0.11)


def test_reads_the_measured_p54c_file():
    lines = instlat.read(MEASURED)
    assert len(lines) > 400
    by_index = {m.index: m for m in lines}
    assert (by_index[72].name, by_index[72].latency, by_index[72].throughput) == \
        ("ADD r32, r32", 1.0, 0.5)
    assert by_index[128].latency is None and "no true dep" in by_index[128].note
    assert by_index[509].note.startswith("BW in L1D")


@pytest.mark.parametrize("name, reason", [
    ("MOV [m32], r32", "store to memory"), ("PUSH r32", "store to memory"),
    ("LOCK ADD [m8], r8", "LOCKed"), ("XCHG r32, [m32]", "LOCKed"),
    ("IDIV r8 12/ 7b ax upd", "does not name"), ("LODSD", "L2"), ("POPAD", "L2"),
])
def test_board_effects_are_excluded_with_their_reason(name: str, reason: str):
    bench, why = instlat.benchmark(name)
    assert bench is None and reason in why


@pytest.mark.parametrize("name, forms, extra", [
    ("IMUL r8 (ah)", ["IMUL ah"], {}),
    ("MOV r8,[m8]+MOV [m8],r8", ["MOV r8, [m8]", "MOV [m8], r8"], {}),
    ("FADD st, st(i), FXCH st(i)", ["FADD st, st(i)", "FXCH st(i)"], {}),
    (" 3x 0x66 NOP", ["NOP"], {"prefixes66": 3}),
    ("FDIV32 st(i), st", ["FDIV st(i), st"], {"precision": 24}),
])
def test_line_names_become_benchmarks(name: str, forms: list[str], extra: dict):
    bench, why = instlat.benchmark(name)
    assert why == "" and [str(f) for f in bench.unit] == [str(parse_form(t)) for t in forms]
    for key, value in extra.items():
        assert getattr(bench.setup, key) == value


def test_compare_and_report(tmp_path):
    path = tmp_path / "m.txt"
    path.write_text(
        "  72 X86   :ADD r32, r32                L:   5.99ns=  1.0c  T:   2.99ns=  0.50c\n"
        " 176 X86   :BT r16, r16                 L: [no true dep.]   T:  23.95ns=  4.00c\n"
        "  30 X86   :MOV [m32], r32              L: [memory dep.]    T:  45.40ns=  7.58c\n"
        " 587 X87   :FDIV80 (0.0l/x)             L:  35.92ns=  6.0c  T:  35.92ns=  6.00c\n")
    lines = instlat.compare(instlat.read(path), Options(cpu="p54c"))
    s = instlat.summarize(lines)
    assert (s.compared, s.both_within) == (3, 3)  # the store is excluded
    text = instlat.report(lines, "p54c")
    assert "3 forms compared" in text and "excluded: a store to memory" in text


def test_cli(capsys, tmp_path):
    assert main(["latency", "ADD r32, r32"]) == 0
    out = capsys.readouterr().out
    assert "ADD r32, r32" in out and "1.00" in out and "0.50" in out
    assert main(["latency"]) == 2
    assert "needs a FORM" in capsys.readouterr().err
    assert main(["latency", "--cpu", "p54c", "PADDB mm, mm"]) == 0
    assert "no MMX" in capsys.readouterr().out
    assert main(["latency", "--compare", str(tmp_path / "none.txt")]) == 2



def test_p54c_table_share():
    # Issue 9's target: at least 95 % of the compared lines of the measured P54C table within
    # 0.1 clock (or 5 % above 2 clocks) in both L and T, and every line left out says why.
    lines = instlat.compare(instlat.read(MEASURED), Options(cpu="p54c"))
    s = instlat.summarize(lines)
    assert s.both_within >= 0.95 * s.compared, (s.both_within, s.compared)
    assert all(x.reason for x in lines if x.result is None)


@pytest.mark.parametrize("argument", ["0.0", "1.0", "Pi/32", "Pi/8", "Pi/4", "Pi", "4Pi"])
@pytest.mark.parametrize("op", ["FSIN", "FCOS"])
def test_trig_arguments_come_back(op: str, argument: str):
    # "+ FADD" lines: FADD ST, ST(1) with the restore value gives the argument back (bit for
    # bit where the two addends' precision allows, always at pi/4, where the class of the
    # argument would change), so every copy computes f of an argument of the same class.
    from pentsim.exec.state import FNINIT_CW
    from pentsim.isa import f80
    from pentsim.timing.operands import trig_note as note
    x = instlat.trig_argument(argument)
    fx = (f80.sin if op == "FSIN" else f80.cos)(x, FNINIT_CW)[0]
    back = f80.add(fx, instlat._restore(x, fx), FNINIT_CW)[0]
    assert note(back) == note(x)
    if argument in ("Pi/4", "0.0"):
        assert back == x


def test_trig_pi_arguments_are_fldpi_scaled():
    # Pi/4 as a test builds it from FLDPI's 80-bit value (C90FDAA22168C235h, above pi), so
    # it lies above pi/4 and FSIN reduces it, as the measured 91 clocks (not 84) suggest.
    from pentsim.isa import elementary
    x = instlat.trig_argument("Pi/4")
    assert x & ((1 << 64) - 1) == 0xC90FDAA22168C235
    assert elementary.nearest_half_pi(x & ((1 << 64) - 1), (x >> 64) - 16383 - 63)[0] == 1


def test_trig_argument_the_tool_cannot_build_is_not_compared(tmp_path):
    # An InstLatX file with an argument that is neither a number nor kPi/d: the line is
    # listed with why, and the comparison goes on (no traceback).
    path = tmp_path / "m.txt"
    path.write_text(
        " 700 X87   :FSIN80 (abc) + FADD         L: 449.06ns= 75.0c  T: 450.05ns= 75.17c\n"
        " 701 X87   :FSIN80 (3Pi) + FADD         L: 449.06ns= 75.0c  T: 450.05ns= 75.17c\n")
    lines = instlat.compare(instlat.read(path), Options(cpu="p54c"))
    assert lines[0].result is None and "neither a number nor a multiple of Pi" in lines[0].reason
    assert lines[1].result is not None  # 3Pi: FLDPI's value times 3, rounded
