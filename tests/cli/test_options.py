"""Option values out of range are refused with the range, never truncated or ignored."""

from __future__ import annotations

import pytest

from pentsim.cli import main
from pentsim.exec import Machine
from pentsim.masm import assemble_text
from pentsim.masm.errors import PentsimError

LISTING = (".586\n.MMX\n.MODEL FLAT\n.DATA\nx0 DD 4 DUP(0)\n.CODE\nf PROC\n"
           "    mov eax, [esp+4]\n    ret\nf ENDP\nEND\n")


@pytest.fixture
def listing(tmp_path):
    path = tmp_path / "t.asm"
    path.write_text(LISTING)
    return str(path)


def _fails(argv: list[str], capsys) -> str:
    with pytest.raises(SystemExit) as e:  # argparse's own errors exit 2 too
        status = main(argv)
        raise SystemExit(status)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


@pytest.mark.parametrize("command", ["run", "report"])
@pytest.mark.parametrize("option,message", [
    ("eax=0x1ffffffff", "eax cannot hold 0x1ffffffff: it has 32 bits"),
    ("al=0x100", "al cannot hold 0x100: it has 8 bits"),
    ("al=-200", "al cannot hold -200: it has 8 bits"),
    ("ax=0x10000", "ax cannot hold 0x10000: it has 16 bits"),
    ("mm3=0x10000000000000000", "mm3 cannot hold 0x10000000000000000: it has 64 bits"),
    ("mm3=-0x8000000000000001", "mm3 cannot hold -9223372036854775809"),
    ("fpu_cw=0x10000", "fpu_cw cannot hold 0x10000: it has 16 bits"),
    ("esp=0x1000", "cannot set esp: the call sets ESP"),
    ("sp=16", "cannot set sp: the call sets ESP"),
])
def test_set_out_of_range(listing, capsys, command, option, message):
    err = _fails([command, listing, "--set", option], capsys)
    assert message in err
    if "hold" in message:
        assert "takes" in err  # and the range it takes


@pytest.mark.parametrize("value,stored", [("0xff", 0xFF), ("-128", 0x80), ("-1", 0xFF)])
def test_set_in_range_is_taken_as_written(value, stored):
    machine = Machine(assemble_text(LISTING, "t.asm"))
    machine.set_register("bh", int(value, 0))
    assert machine.state.gpr[3] == stored << 8


def test_arg_out_of_range(listing, capsys):
    err = _fails(["run", listing, "--arg", "0x1ffffffff"], capsys)
    assert "argument 1 cannot hold 0x1ffffffff: it has 32 bits" in err


@pytest.mark.parametrize("value", ["-0x10", "-10h", "-16"])
def test_a_negative_arg_in_any_spelling_reaches_the_program(listing, capsys, value):
    assert main(["run", listing, "--arg", value]) == 0
    assert "eax    fffffff0" in capsys.readouterr().out


@pytest.mark.parametrize("argv,message", [
    (["run", "{}", "--max-steps", "0"], "--max-steps: 0 is too small: give 1 or more"),
    (["run", "{}", "--max-steps", "-1"], "--max-steps: -1 is too small: give 1 or more"),
    (["report", "{}", "--timeline-limit", "-1"], "--timeline-limit: -1 is too small"),
    (["report", "{}", "--timeline-limit", "x"], "'x' is not a number"),
])
def test_counts_below_one(listing, capsys, argv, message):
    err = _fails([a.format(listing) for a in argv], capsys)
    assert message in err


def test_mem_on_a_code_symbol(listing, capsys):
    assert "f is code, not data" in _fails(["run", listing, "--mem", "f=90"], capsys)


def test_mem_with_no_bytes(listing, capsys):
    assert "--mem x0=: the value after '=' is missing" in _fails(
        ["run", listing, "--mem", "x0="], capsys)


def test_a_write_past_its_region_says_how_much_room_there_is():
    machine = Machine(assemble_text(LISTING, "t.asm"))
    with pytest.raises(PentsimError, match=r"17 bytes at x0 do not fit in its region "
                                           r"\(_DATA has 16 from there\)"):
        machine.write("x0", bytes(17))


def test_mem_longer_than_its_symbol_would_overwrite_the_next_one(tmp_path, capsys):
    path = tmp_path / "two.asm"
    path.write_text(".586\n.MODEL FLAT\n.DATA\na DD 0\nb DD 7\n.CODE\nf PROC\n    ret\n"
                    "f ENDP\nEND\n")
    err = _fails(["run", str(path), "--mem", "a=00 00 00 00 01"], capsys)  # 5th byte: b's
    assert "--mem a: 5 bytes, but a holds 4" in err


@pytest.mark.parametrize("option,message", [("--set", "al cannot hold 0x100"),
                                            ("--arg", "argument 1 cannot hold 0x1ffffffff")])
def test_the_batched_engine_refuses_them_too(listing, capsys, option, message):
    value = "al=0x100" if option == "--set" else "0x1ffffffff"
    assert message in _fails(["run", listing, "--engine", "batched", option, value], capsys)


def test_the_api_refuses_the_same_values():
    program = assemble_text(LISTING, "t.asm")
    with pytest.raises(PentsimError, match="al cannot hold 0x100"):
        program.run(regs={"al": 0x100})
    with pytest.raises(PentsimError, match="the call sets ESP"):
        program.run(regs={"esp": 0x1000})
    with pytest.raises(PentsimError, match="argument 2 cannot hold"):
        program.run(args=[1, 1 << 32])
    with pytest.raises(PentsimError, match="f is code"):
        program.run(memory={"f": b"\x90"})
