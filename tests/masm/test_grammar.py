"""The MASM the grammar must read, one feature per test; expected values worked out by hand."""

from __future__ import annotations

import pytest

from pentsim.masm import MasmError, assemble_text, parse_text
from pentsim.masm import ast as A
from pentsim.masm.layout import BASE, PAGE


def _program(data: str = "", code: str = ""):
    return assemble_text(f".586\n.MMX\n.MODEL FLAT\n.DATA\n{data}\n.CODE\nf PROC NEAR\n{code}\n"
                         "    ret\nf ENDP\nEND f\n", "t.asm")


def _data(data: str) -> bytes:
    p = _program(data)
    return bytes(p.segments[0].data)


def _ops(code: str, data: str = "v DD 0\nq DQ 0"):
    return _program(data, code).instructions[0].operands


@pytest.mark.parametrize("text, value", [
    ("0FFh", 255), ("1010b", 10), ("17o", 15), ("17q", 15), ("42", 42), ("42d", 42),
    ("'A'", 65), ("'AB'", 0x4142), ("2 + 3 * 4", 14), ("(2 + 3) * 4", 20), ("17 / 5", 3),
    ("17 MOD 5", 2), ("1 SHL 4", 16), ("256 SHR 4", 16), ("0F0h AND 3Ch", 0x30),
    ("0F0h OR 0Fh", 0xFF), ("0F0h XOR 0FFh", 0x0F), ("NOT 0", 0xFFFFFFFF), ("-3 + 5", 2),
    ("10 - 2 - 3", 5),
])
def test_constant_expressions(text, value):
    assert _data(f"x DD {text}") == (value & 0xFFFFFFFF).to_bytes(4, "little")


def test_equates_and_location_counter():
    p = _program("K EQU 3\nJ = K * 2\nJ = J + 1\na DB 1, 2, 3\nlen_a = $ - a\nb DB len_a, J")
    assert bytes(p.segments[0].data) == bytes([1, 2, 3, 3, 7])


@pytest.mark.parametrize("text, data", [
    ("DB 'hi', 0", b"hi\0"), ("DW 1, -1", b"\x01\x00\xff\xff"), ("DB 2 DUP(1, 2 DUP(9))",
     bytes([1, 9, 9, 1, 9, 9])), ("DD ?", bytes(4)), ("DQ 1", (1).to_bytes(8, "little")),
    ("DT 1", (1).to_bytes(10, "little")), ("DD 2.5", bytes.fromhex("00002040")),
    ("REAL4 -2.5", bytes.fromhex("000020c0")), ("REAL8 0.1", bytes.fromhex("9a9999999999b93f")),
    ("DQ 1.0", bytes.fromhex("000000000000f03f")),
    ("REAL10 1.0", bytes.fromhex("0000000000000080ff3f")), ("DWORD 7", b"\x07\0\0\0"),
])
def test_data_directives(text, data):
    assert _data(f"x {text}") == data


def test_align_pads_data():
    p = _program("a DB 1\nALIGN 8\nb DQ 2")
    assert p.symbols["b"].value == BASE + 8
    assert bytes(p.segments[0].data[:9]) == b"\x01" + bytes(7) + b"\x02"


def test_memory_spellings():
    ops = [_ops(c)[1] for c in ("mov eax, [esi]", "mov eax, [ebx+ecx*4+8]",
                                "mov eax, v[esi]", "mov eax, [ebx][esi]", "mov eax, DS:[esi-4]",
                                "mov eax, DWORD PTR [esi+8]", "mov eax, v+4")]
    shape = [(o.base and o.base.name, o.index and o.index.name, o.scale, o.disp, o.size)
             for o in ops]
    v = BASE
    assert shape == [("esi", None, 1, 0, 4), ("ebx", "ecx", 4, 8, 4), ("esi", None, 1, v, 4),
                     ("ebx", "esi", 1, 0, 4), ("esi", None, 1, 0xFFFFFFFC, 4),
                     ("esi", None, 1, 8, 4), (None, None, 1, v + 4, 4)]


def test_equate_index_like_fast_ftol():
    (op,) = _ops("fld DWORD PTR _d$[esp]", "_d$ = 4\nv DD 0")
    assert (op.base.name, op.disp, op.size) == ("esp", 4, 4)


def test_offset_is_an_immediate_address():
    assert _ops("mov eax, OFFSET q + 2")[1].value == BASE + 4 + 2


def test_case_insensitive_everywhere():
    a = _program("V dd 5", "MoVd Mm0, v\n PaDdD mm0, MM0").instructions
    b = _program("v DD 5", "movd mm0, V\n paddd mm0, mm0").instructions
    assert [i.encoding for i in a] == [i.encoding for i in b]


def test_code_follows_data_on_its_own_page():
    p = _program("v DD 0", "nop")
    assert [(s.name, s.base, s.is_code) for s in p.segments] == \
        [("_DATA", BASE, False), ("_TEXT", BASE + PAGE, True)]


def test_segment_proc_label_public_extern_end():
    p = assemble_text(
        ".586\nPUBLIC g\nEXTERN other:NEAR\n_DATA SEGMENT\nw DW 5\n_DATA ENDS\n"
        "_TEXT SEGMENT\ng PROC NEAR\nhere LABEL NEAR\n  jmp here\n  ret\ng ENDP\n"
        "_TEXT ENDS\nEND g\n")
    assert p.entry == "g"
    assert p.procs["g"].start == p.symbols["here"].value
    assert p.instructions[0].encoding == b"\xeb\xfe"  # jmp $ (short, -2)


def test_st_registers_and_implied_operands():
    texts = [i.text for i in _program(code="fld st(1)\nfadd\nfadd st(2)\nfxch\nfsubp")
             .instructions[:5]]
    assert texts == ["fld st(1)", "faddp st(1), st(0)", "fadd st(0), st(2)", "fxch st(1)",
                     "fsubp st(1), st(0)"]


def test_region_markers_become_statements():
    statements = parse_text("; PMMX-BEGIN loop\nnop\n; PMMX-END\n; just a comment\n")
    assert [type(s) for s in statements] == [A.RegionBegin, A.Instruction, A.RegionEnd]
    assert statements[0].name == "loop"


def test_regions_tag_instructions():
    p = _program(code="nop\n; PMMX-BEGIN r\nnop\n; PMMX-END\nnop")
    assert [i.regions for i in p.instructions[:3]] == [(), ("r",), ()]


def test_branch_relaxation_grows_only_far_jumps():
    far = "\n".join(["    add dword ptr [esi+1000], 1000"] * 20)  # 20 x 10 bytes
    p = _program(code=f"top:\n jnz near_\n jnz far_\nnear_:\n{far}\nfar_:\n jmp top")
    lengths = [i.length for i in p.instructions[:2]] + [p.instructions[-2].length]
    assert lengths == [2, 6, 5]  # short Jcc, near Jcc (0F 8x rel32), near JMP (E9 rel32)


def test_simplified_segments_as_masm_names_them():
    p = assemble_text(".DATA?\nb DD ?\n.CONST\nc DD 1\n.DATA\na DD 2\n.CODE\nf PROC\n ret\n"
                      "f ENDP\nEND\n")
    assert [s.name for s in p.segments] == ["_BSS", "CONST", "_DATA", "_TEXT"]


def test_reserved_words_are_not_labels():
    with pytest.raises(MasmError, match="nop is a reserved word"):
        assemble_text(".CODE\nnop:\n ret\nEND\n")


def test_same_register_as_base_and_index():
    (op,) = _ops("lea ecx, [ebx+ebx*2]")[1:]
    assert (op.base.name, op.index.name, op.scale) == ("ebx", "ebx", 2)


# ---- distance operators (issue 9, defect 3) -------------------------------------------------
# Encodings by hand from the SDM's Jcc/JMP/CALL/LOOP pages: rel8 forms EB/7x/E2, rel32 forms
# E9/0F 8x/E8; the displacement counts from the end of the instruction.


def test_short_forces_the_rel8_form():
    p = _program(code="top:\n jz SHORT top\n jmp SHORT top\n loop short top\n jecxz SHORT top")
    assert [i.encoding.hex() for i in p.instructions[:4]] == ["74fe", "ebfc", "e2fa", "e3f8"]
    assert [str(i.operands[0]) for i in p.instructions[:4]] == ["short top"] * 4


def test_near_ptr_forces_the_rel32_form():
    p = _program(code="top:\n jmp NEAR PTR top\n jnz near ptr top\n call NEAR PTR top")
    assert [i.encoding.hex() for i in p.instructions[:3]] == \
        ["e9fbffffff", "0f85f5ffffff", "e8f0ffffff"]


def test_forced_forms_round_trip():
    from pentsim.masm.listing import to_source

    p = _program(code="top:\n jz SHORT top\n jmp near ptr top\n jmp top")
    again = assemble_text(to_source(p))
    assert [i.encoding for i in again.instructions] == [i.encoding for i in p.instructions]


@pytest.mark.parametrize("code, message", [
    ("top:\n jmp FAR PTR top", "far jumps and calls are not supported in flat user code"),
    ("top:\n call SHORT top", "invalid operands for CALL"),
    ("top:\n loop NEAR PTR top", "invalid operands for LOOP"),
    (" mov eax, SHORT 5", "SHORT applies only to a jump or call target"),
    (" jmp SHORT eax", "SHORT needs a code label"),
])
def test_distance_errors(code, message):
    with pytest.raises(MasmError, match=message):
        _program(code=code)


def test_short_out_of_range_is_an_error():
    far = "\n".join(["    add dword ptr [esi+1000], 1000"] * 20)  # 200 bytes
    with pytest.raises(MasmError, match="JMP target is out of range") as e:
        _program(code=f" jmp SHORT far_\n{far}\nfar_:")
    assert "SHORT reaches only -128..127 bytes" in e.value.hint


# ---- byte and word immediates with their high bits all ones (issue 9, defect 3) -------------


@pytest.mark.parametrize("code, encoding", [
    ("and dh, NOT 80h", "80e67f"),  # NOT 80h = 0FFFFFF7Fh: its low byte
    ("mov al, -200", "b038"),  # -200 = 0FFFFFF38h
    ("mov ax, NOT 8000h", "66b8ff7f"),
    ("and byte ptr [esi], NOT 1", "8026fe"),
    ("mov al, -128", "b080"),
    ("mov al, 255", "b0ff"),
])
def test_immediates_take_their_low_bits_when_the_rest_is_all_ones(code, encoding):
    assert _program(code=code).instructions[0].encoding.hex() == encoding


@pytest.mark.parametrize("code, bits", [
    ("mov al, 256", 8), ("mov al, -257", 8), ("mov ax, 65536", 16), ("mov ax, -65537", 16),
    ("and dh, NOT 80000h", 8),
])
def test_real_overflows_stay_errors(code, bits):
    with pytest.raises(MasmError, match=f"does not fit in {bits} bits"):
        _program(code=code)


# ---- prefixes and string instructions -------------------------------------------------------


def test_string_operand_forms_become_the_sized_mnemonic():
    p = _program(code="movs dword ptr [edi], dword ptr [esi]\n lods byte ptr ds:[esi]\n"
                      " stos word ptr es:[edi]\n cmpsb\n rep scas dword ptr [edi]")
    assert [i.mnemonic for i in p.instructions[:5]] == ["movsd", "lodsb", "stosw", "cmpsb",
                                                          "scasd"]
    assert [i.encoding.hex() for i in p.instructions[:5]] == ["a5", "ac", "66ab", "a6",
                                                                "f3af"]
    movsd = p.instructions[0]
    assert [(o.size, o.base.name) for o in movsd.operands] == [(4, "edi"), (4, "esi")]
    assert p.instructions[4].rep == "repe" and p.instructions[4].text == "repe scasd"


@pytest.mark.parametrize("code, message", [
    ("movs dword ptr [edi], dword ptr [ebx]", r"MOVS addresses memory only at \[EDI\], \[ESI\]"),
    ("lods byte ptr [esi+1]", r"LODS addresses memory only at \[ESI\]"),
    ("lods byte ptr fs:[esi]", r"LODS addresses memory only at \[ESI\]"),
    ("movs dword ptr [edi], word ptr [esi]", "MOVS needs one operand size"),
    ("lods [esi]", "LODS needs one operand size"),
    ("movsb byte ptr [edi], byte ptr [esi]", "MOVSB takes no operands"),
    ("rep add eax, ebx", "REP cannot precede ADD"),
    ("repne movsb", "REPNE cannot precede MOVSB"),
    ("lock add eax, ebx", "LOCK cannot precede ADD with these operands"),
    ("lock mov dword ptr [esi], eax", "LOCK cannot precede MOV"),
])
def test_string_and_prefix_errors(code, message):
    with pytest.raises(MasmError, match=message):
        _program(code=code)
