"""The text a schedule writes: marks, comments, line endings, and the laid-out program."""

from __future__ import annotations

from pentsim.masm import assemble
from pentsim.schedule import rewrite
from pentsim.schedule.blocks import find_blocks
from pentsim.schedule.rename import Rename, renamed
from pentsim.schedule.rewrite import BlockChange, moved_from, renamed_mark

TEXT = (".586\r\n.MMX\r\n.MODEL FLAT\r\n.DATA\r\nq DQ 0\r\n.CODE\r\nf PROC\r\n"
        "    movq mm0, q      ; load\r\n"
        "; a comment line stays where it is\r\n"
        "    movq mm1, mm2    ; copy  ; moved from line 3\r\n"
        "    paddw mm0, mm0\r\n"
        "    ret\r\nf ENDP\r\nEND\r\n")


def _setup(tmp_path):
    path = tmp_path / "t.asm"
    path.write_bytes(TEXT.encode("latin-1"))
    program = assemble(path)
    block = next(b for b in find_blocks(program) if b.size == 4)
    return path, program, block


def test_lines_trade_places_comments_and_crlf_stay(tmp_path):
    path, program, block = _setup(tmp_path)
    instrs = tuple(program.instructions[block.start:block.end])
    change = BlockChange((block,), (1, 0, 2, 3), (), instrs, (0, 0))
    text = rewrite.rewrite([change])[str(path)]
    lines = text.split("\r\n")
    assert lines[7] == "    movq mm1, mm2    ; copy  ; moved from line 10"  # old mark replaced
    assert lines[8] == "; a comment line stays where it is"
    assert lines[9] == "    movq mm0, q      ; load  ; moved from line 8"
    assert text.count("\r\n") == TEXT.count("\r\n") and "\n" not in text.replace("\r\n", "")
    assert moved_from(lines[9]) == 8 and moved_from(lines[10]) is None


def test_a_rename_is_written_and_marked(tmp_path):
    path, program, block = _setup(tmp_path)
    instrs = list(program.instructions[block.start:block.end])
    for p in (0, 2):
        instrs[p] = renamed(instrs[p], "mm0", "mm3")
    change = BlockChange((block,), (0, 1, 2, 3), (Rename("mm0", "mm3", (0, 2)),),
                         tuple(instrs), (0, 0))
    lines = rewrite.rewrite([change])[str(path)].split("\r\n")
    assert lines[7] == "    movq mm3, q      ; load  ; renamed MM0 to MM3"
    assert lines[10] == "    paddw mm3, mm3  ; renamed MM0 to MM3"
    assert renamed_mark(lines[10]) and not renamed_mark(lines[8])
    variant = rewrite.apply(program, [change])
    assert variant.instructions[block.start].text == "movq mm3, qword ptr q"
    assert [i.address for i in variant.instructions] == \
        [i.address for i in program.instructions]


def test_write_tree_keeps_the_include_layout(tmp_path):
    src = tmp_path / "src"
    (src / "inc").mkdir(parents=True)
    (src / "inc" / "part.inc").write_text("    nop\n")
    (src / "main.asm").write_text(".586\n.MODEL FLAT\n.CODE\nf PROC\nINCLUDE inc/part.inc\n"
                                  "    ret\nf ENDP\nEND\n")
    program = assemble(src / "main.asm")
    main = rewrite.write_tree(program, {}, tmp_path / "out")
    assert main == tmp_path / "out" / "main.asm"
    assert (tmp_path / "out" / "inc" / "part.inc").read_text() == "    nop\n"
    assert len(assemble(main).instructions) == 2
