"""What the assembler accepts as a listing file, and what it says about anything else."""

from __future__ import annotations

import pytest

from pentsim.cli import main
from pentsim.masm import MasmError, assemble, assemble_text

TEXT = (".586\r\n.MODEL FLAT\r\n.DATA\r\ns DB 'é', 0\r\n.CODE\r\nf PROC\r\n    ret\r\n"
        "f ENDP\r\nEND\r\n")


def _write(tmp_path, data: bytes, name: str = "t.asm"):
    path = tmp_path / name
    path.write_bytes(data)
    return path


@pytest.mark.parametrize("encoded", [
    TEXT.encode("utf-8"),
    b"\xef\xbb\xbf" + TEXT.encode("utf-8"),
    TEXT.encode("utf-16"),  # with its byte-order mark
    TEXT.encode("utf-16-le"),
    TEXT.encode("utf-16-be"),
], ids=["utf-8", "utf-8 with BOM", "utf-16 BOM", "utf-16-le", "utf-16-be"])
def test_utf8_with_a_bom_and_utf16_assemble_as_utf8_does(tmp_path, encoded):
    program = assemble(_write(tmp_path, encoded))
    assert [i.text for i in program.instructions] == ["ret"]
    # the string's bytes are those of the UTF-8 file, as MASM would emit them
    assert program.data_items[0].data == "é".encode() + b"\0"


def test_a_directory_is_named_as_one(tmp_path, capsys):
    folder = tmp_path / "adir.asm"
    folder.mkdir()
    with pytest.raises(MasmError, match="adir.asm is a directory, not a listing"):
        assemble(folder)
    assert main(["parse", str(folder)]) == 2
    assert "is a directory" in capsys.readouterr().err


def test_an_include_of_a_directory_says_where(tmp_path):
    (tmp_path / "sub").mkdir()
    path = _write(tmp_path, b".586\nINCLUDE sub\nEND\n")
    with pytest.raises(MasmError) as e:
        assemble(path)
    assert "sub is a directory" in e.value.message and e.value.loc.line == 2


@pytest.mark.parametrize("data", [
    b"\x7fELF\x02\x01\x01\x00" + bytes(range(256)) * 4,
    bytes(range(1, 32)) * 40,
], ids=["with NULs", "control characters"])
def test_a_binary_file_gets_a_short_escaped_excerpt(tmp_path, capsys, data):
    path = _write(tmp_path, data)
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert "is not a text file (it starts b'" in err
    assert err.isprintable() or set(err) - set(map(chr, range(32, 127))) <= {"\n"}
    assert len(err) < 300


def test_text_after_end_is_ignored_with_a_warning(tmp_path, capsys):
    path = _write(tmp_path, (TEXT + "; a comment\n\nnot MASM at all ((\n").encode())
    assert main(["run", str(path)]) == 0
    err = capsys.readouterr().err
    assert f"warning: {path}:12:1: text after END is ignored" in err


def test_comments_after_end_need_no_warning(tmp_path):
    program = assemble(_write(tmp_path, (TEXT + "; notes\n\n").encode()))
    assert program.warnings == []


def test_an_error_line_never_shows_raw_control_characters(tmp_path):
    path = _write(tmp_path, b".586\n.CODE\nmov eax, \x1b[31m\nEND\n")
    with pytest.raises(MasmError) as e:
        assemble(path)
    assert "\x1b" not in e.value.render() and "\\x1b" in e.value.render()


@pytest.mark.parametrize("name,reason", [("a\0b.inc", "no file can have that name"),
                                         ("a" * 5000 + ".inc", "File name too long")])
def test_an_include_of_a_name_no_file_can_have(tmp_path, name, reason):
    # given as text (a file holding a NUL is refused before INCLUDEs are looked at)
    with pytest.raises(MasmError) as e:
        assemble_text(".586\nINCLUDE " + name + "\nEND\n", str(tmp_path / "t.asm"))
    assert e.value.loc.line == 2 and reason in e.value.message
    assert "\0" not in e.value.render() and len(e.value.message) < 250


def test_a_nul_byte_far_into_a_file_is_an_error_at_its_place(tmp_path):
    path = _write(tmp_path, b".586\n" + b"; a comment\n" * 1000 + b"mov eax,\0 1\nEND\n")
    with pytest.raises(MasmError) as e:
        assemble(path)
    assert (e.value.loc.line, e.value.loc.column) == (1002, 9)
    assert "a NUL byte is not MASM text" in e.value.render()


def test_a_file_name_too_long_for_the_system_is_a_message(capsys):
    assert main(["parse", "x" * 5000 + ".asm"]) == 2
    err = capsys.readouterr().err
    assert "File name too long" in err and len(err) < 300
